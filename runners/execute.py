"""Executing a crossing-state plan with camera feedback (Wakamatsu et al. 2004, Sec. VI).

Per step: look; find the grasp point on the OBSERVED rope; take the unit-motion axes from the
observed tangent there; come down from the front (above); grasp; move one increment; release;
park; look again.  The distance a move needs is unknown, so increments are repeated (each from a
fresh look, re-grasping where the rope now is) until the eye reports a changed state or the
bound is reached.  A changed state that is the plan's next one (compared relabelled: the camera
cannot know labels) moves on; any other state is re-planned from with the same setting.

The runner never reads the simulator's vertex positions; the only exception is inside
``ArmWorld.pick``, which lets the hand catch the rope vertex nearest its fingertip.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.rig import ArmWorld

from knotasp.grasps import Grasp, default_grasp
from knotasp.notation import State
from knotasp.operations import Step
from knotasp.planner import NoPlan, Problem, solve
from knotasp.solver import Plan, Setting

Frame = tuple[np.ndarray, str]  # camera image and the caption written on it


@dataclass(frozen=True)
class Move:
    """One increment: where to grasp (arc length on the observed line), which way to carry."""

    at: float
    path: list[np.ndarray]  # (2,) offsets (m) on the table through which the held point is carried
    lift: float  # m: carry it this high on the way (over the strands it passes)

    @property
    def length(self) -> float:
        return float(sum(np.linalg.norm(b - a) for a, b in zip([np.zeros(2), *self.path], self.path)))


@dataclass
class StepRecord:
    step: Step
    before: State
    after: State | None = None
    increments: int = 0
    retries: int = 0

    def to_json(self) -> dict:
        return {
            "op": self.step.op,
            "crossings": list(self.step.crossings),
            "end": self.step.end,
            "from": self.before.ascii(),
            "to": self.after.ascii() if self.after is not None else None,
            "increments": self.increments,
            "retries": self.retries,
        }


@dataclass
class RunResult:
    success: bool
    final: State | None
    steps: list[StepRecord] = field(default_factory=list)
    replans: int = 0
    message: str = ""

    @property
    def retries(self) -> int:
        return sum(s.retries for s in self.steps)


class StepFailed(RuntimeError):
    def __init__(self, message: str, record: StepRecord | None = None) -> None:
        super().__init__(message)
        self.record = record  # what the failed step did before giving up


def _index(node: str, state: State) -> int:
    """Symbol index in ``state`` of an ASP node: -1 for E_l, len(state) for E_r."""
    if node == "el":
        return -1
    if node == "er":
        return len(state)
    label, part = node[2:-1].split(",")
    return next(i for i, p in enumerate(state.passages) if p.label == int(label) and p.part == part)


def _perpendicular(v: np.ndarray) -> np.ndarray:
    return np.array([-v[1], v[0]])


@dataclass
class Runner:
    """Executes plans in ``world`` towards ``goal``, re-planning with ``setting`` when surprised."""

    world: ArmWorld
    setting: Setting
    goal: State
    identity: str = "shape"
    increment: float = 0.02  # m per increment: small enough not to overshoot the next state
    bound: float = 0.5  # m pulled in one step before giving up (the longest end is about this)
    near: float = 0.03  # m from a crossing at which the rope is held: the 2.4 cm pads must miss the other strand
    pulls: int = 12  # increments of pulling a down-end before lifting the end instead
    loop_share: float = 0.85  # a kink's end is pulled out in one go if that pull is this share of its loop or less
    max_replans: int = 4
    max_steps: int = 12  # steps (planned or re-planned) in one run before giving up
    max_retries: int = 4  # failed grasps / unclear images per step
    progress: Callable[[str], None] | None = None
    between_steps: Callable[[ArmWorld, int], None] | None = None  # tests: an unexpected event
    dividing: dict[tuple[int, str], float] | None = None  # tying: D_i^u, D_i^l as fractions of the rope
    frames: list[Frame] = field(default_factory=list)

    # --- looking ---------------------------------------------------------------------------

    def say(self, text: str) -> None:
        if self.progress is not None:
            self.progress(text)

    def look(self, caption: str, record: StepRecord | None = None, attempts: int = 3) -> Observation:
        """A view of the rope: if the eye is unsure, let the rope settle longer and look again.

        Returns the last unclear observation (``state`` None) after ``attempts``."""
        for attempt in range(attempts):
            obs, rgb = self.world.look(settle=0.5 + 0.7 * attempt)
            seen = obs.state.ascii() if obs.state is not None else "unclear: " + "; ".join(obs.ambiguous)
            self.frames.append((rgb, f"{caption} | seen {seen}"))
            if obs.state is not None:
                return obs
            if record is not None:
                record.retries += 1
            self.say(f"eye unsure ({seen}); settling")
        return obs

    def clear_look(self, caption: str) -> Observation:
        obs = self.look(caption, attempts=self.max_retries)
        if obs.state is None:
            raise StepFailed(f"the eye could not read the rope: {'; '.join(obs.ambiguous)}")
        return obs

    # --- planning --------------------------------------------------------------------------

    def plan_from(self, state: State) -> Plan:
        result = solve(Problem(state, self.goal, self.setting, identity=self.identity))
        if not result.plans:
            raise NoPlan(f"no plan from {state.ascii()}")
        return result.plans[0]

    def reached(self, state: State) -> bool:
        return state.relabelled() == self.goal.relabelled()

    # --- one increment ---------------------------------------------------------------------

    def move_for(self, step: Step, state: State, obs: Observation, done: int) -> Move:
        """The grasp point and carrying direction of ``step`` on the observed rope."""
        if step.op == "CO_IV":
            return self._cross(step, state, obs, done)
        if step.op != "UO_IV":
            raise StepFailed(f"{step.op} is not executed by this runner")
        grasp = default_grasp(step.grasps)
        if grasp is None or grasp.segment is None:
            raise StepFailed(f"{step} carries no segment grasp")
        return self._uncross(step, grasp, state, obs, done)

    def _uncross(self, step: Step, grasp: Grasp, state: State, obs: Observation, done: int) -> Move:
        """UO_IV with one hand: the end is taken back out of the crossing.

        Up-end crossing (the terminal segment on top): the planner's ALONG grasp.  The terminal
        segment is held just past the crossing, lifted and carried back along the crossing's
        tangent, in one move, by the length of the end seen beyond the hold (plus an increment
        more at every retry): the end trails the hand over the other strand.

        Down-end crossing (the terminal segment underneath): the end must come out UNDER the other
        strand.  The rope is held just behind the crossing (on the segment leading into the end's
        passage) and drawn back along its axis one increment at a time, so the piece through the
        crossing is pulled, not pushed, and the tip slides out.  This departs from the planner's
        grasp (the upper strand carried ACROSS towards the end), which was tried first: lifted or
        not, the held strand drags the whole small knot, the end with it (docs/runner.md).
        When the end lies along the other strand (a shallow crossing) pulling only drags both; so
        after ``pulls`` increments the end is lifted and carried back as at an up-end crossing,
        which turns the crossing over or removes it (the state seen then is re-planned from).
        At a kink (the end leaves a loop of its own crossing, the last step of the case study)
        the first move depends on the loop.  If the loop is clearly longer than the end seen
        beyond the crossing (the pull is at most ``loop_share`` of it), the end is drawn out in
        one continuous pull from behind, by its length: the loop takes up the pushed rope.
        Otherwise the pull would push the whole loop, so the loop is turned over instead,
        mirrored across the end's line, which puts the end on top (the state seen is re-planned
        from).  Pulls in increments follow if the state did not change.  Carrying the end, or
        the loop along the end (the planner's ACROSS), dropped the rope in new loops."""
        right = step.end == "right"
        outward = 1.0 if right else -1.0  # arc direction from the crossing towards the step's end
        (c,) = step.crossings
        ends = [i for i, p in enumerate(state.passages) if p.label == c]
        terminal = ends[-1] if right else ends[0]
        s0 = obs.symbol_arc(terminal)
        tip = obs.symbol_arc(len(state) if right else -1)  # the step's end
        previous = terminal - 1 if right else terminal + 1
        loop = 0 <= previous < len(state) and state.passages[previous].label == c
        # The planner says which kind of crossing it is: ALONG at an up-end, ACROSS at a down-end.
        if grasp.motion == "along" or (done >= self.pulls and not loop):
            # The planner's ALONG grasp of the terminal segment: held past the crossing, lifted
            # and carried back over it in one go by the length of the end seen beyond the hold.
            at = s0 + outward * min(self.near, 0.5 * abs(tip - s0))
            reach = abs(tip - at) + self.near + self.increment * (done % self.pulls)
            return Move(at, [-outward * reach * obs.tangent(s0)], lift=0.04)
        behind = obs.symbol_arc(previous)
        hold = s0 - outward * min(self.near, 0.5 * abs(s0 - behind))  # just behind the crossing
        if loop and done == 0:
            pull = abs(tip - s0) + self.near
            if pull <= self.loop_share * abs(s0 - behind):
                # A kink whose loop is clearly longer than the end: the end is drawn back out
                # from under the crossing in one pull from behind, by its length, along its
                # own line; the loop takes up what the hand pushes.
                return Move(hold, [-outward * pull * obs.tangent(s0)], lift=0.0)
            # A kink at the end with the end underneath: turn the loop over (lift it at its far
            # side and lay it down mirrored across the end's line); the end is then on top and
            # the next, re-planned step draws it back over.
            at = 0.5 * (behind + s0)
            d = outward * obs.tangent(s0)  # along the end, out of the crossing
            v = obs.point(at) - obs.point(s0)
            mirrored = 2 * (v @ d) * d - v
            return Move(at, [mirrored - v], lift=0.1)
        return Move(hold, [-outward * self.increment * obs.tangent(hold)], lift=0.0)

    def _cross(self, step: Step, state: State, obs: Observation, done: int) -> Move:
        """CO_IV(i) with one hand (Sec. V): D_i^u is laid across D_i^l so that the crossing gets
        crossing i's sign in the goal.

        The dividing points are fractions of the rope length (``dividing``, from a drawing of the
        goal), found on the observed rope by arc length.  The rope is held a little past D_i^u
        towards the free end, lifted, brought to the side of D_i^l it must come from and carried
        over it, so that the rope it drags along is laid over D_i^l; the sign fixes from which
        side.  (Measured: this makes the crossing but often a kink as well; see docs/runner.md.)"""
        if self.dividing is None:
            raise StepFailed("CO steps need the goal's dividing points")
        (c,) = step.crossings
        right = step.end == "right"
        outward = 1.0 if right else -1.0
        s_u, s_l = (self.dividing[(c, part)] * obs.length for part in ("u", "l"))
        at = s_u + outward * self.near
        lower, t = obs.point(s_l), obs.tangent(s_l)
        sign = self.goal.sign(c)
        # The hand crosses the lower strand in the direction ``ahead``; the rope that ends up over
        # it is the part trailing the hand (seen in trials: the free end's side), which runs
        # towards E_r against the hand's motion: d_u = -ahead, and cross(-ahead, t) = sign.
        ahead = sign * _perpendicular(t)
        over = self.near + self.increment * done  # put down this far past the lower strand
        start = obs.point(at)
        path = [lower - 2 * self.near * ahead - start, lower + over * ahead - start]
        return Move(at, path, lift=0.06)

    def carry(self, clear: Observation, at: float, now: Observation, path: list[np.ndarray], lift: float,
              record: StepRecord) -> None:  # fmt: skip
        """Grasp the rope at arc ``at`` of the ``clear`` view, where it is seen ``now`` (fingers
        along the tangent), carry it through the offsets ``path``, release it and rise.

        A miss means a pad came down on the rope (a bend or a strand close by leaves it outside
        the gap) and may have pushed it: the hand rises, looks again and tries 1 and 2 cm either
        side along the rope (inwards only, at an end)."""
        shifts = [d for d in (0.0, 0.01, -0.01, 0.02, -0.02) if 0.01 <= at + d <= clear.length - 0.01 or d == 0.0]
        for k, shift in enumerate(shifts[: self.max_retries]):
            if k > 0:
                record.retries += 1
                self.say("grasp missed; looking again and trying beside it")
                seen = self.look("after a missed grasp", attempts=1)
                now = seen if seen.skeleton is not None and len(seen.skeleton) else now
            xy, top = now.snap(clear.point(at + shift))
            tangent = clear.tangent(at + shift)
            z = max(top - self.world.params.radius, self.world.params.radius)
            if self.world.pick(xy, float(np.arctan2(tangent[1], tangent[0])), z):
                break
        else:
            raise StepFailed("the hand could not grasp the rope")
        self.world.carry(path, lift=lift)
        self.world.let_go()

    def free_end(self, step: Step, state: State, clear: Observation, now: Observation, pulled: float,
                 record: StepRecord) -> None:  # fmt: skip
        """Push the end being pulled out sideways, off the strand it lies against.

        The eye cannot read a tip touching a strand, or two strands running side by side.  Where
        it is unsure (``Observation.unsure_at``), the nearest point of the end's part of the rope
        is held (from the last clear view, drawn back along the rope by what was pulled since;
        the tip if the eye gives no place) and pushed to the side with less rope."""
        right = step.end == "right"
        (c,) = step.crossings
        ends = [i for i, p in enumerate(state.passages) if p.label == c]
        s0 = clear.symbol_arc(ends[-1] if right else ends[0]) - (pulled if right else -pulled)
        lo, hi = (s0, clear.length - pulled - 0.01) if right else (pulled + 0.01, s0)
        arcs = np.linspace(lo, hi, 60) if hi > lo else np.array([hi])
        spot = now.unsure_at()
        s = hi if right else lo
        if spot is not None:
            s = float(arcs[np.argmin([np.linalg.norm(clear.point(a) - spot) for a in arcs])])
        at = clear.point(s)
        normal = _perpendicular(clear.tangent(s))
        crowd = [int((np.linalg.norm(now.skeleton[:, :2] - (at + k * 0.012 * normal), axis=1) < 0.008).sum())
                 for k in (1, -1)]  # fmt: skip
        side = normal if crowd[0] <= crowd[1] else -normal
        self.say("pushing the end off the strand it lies against")
        self.carry(clear, s, now, [0.015 * side], 0.01, record)
        record.retries += 1

    def bring_into_view(self, now: Observation, record: StepRecord) -> None:
        """Draw rope that reaches the edge of the camera's view back in: the seen rope nearest
        the edge is held 4 cm inside it and drawn towards the middle of the table."""
        camera = self.world.camera
        half = 0.5 * min(camera.width, camera.height) * camera.metres_per_pixel
        xy = now.skeleton[:, :2] - camera.position[:2]
        edge = np.abs(xy).max(axis=1)
        inside = np.flatnonzero(edge < half - 0.04)
        if not len(inside):
            raise StepFailed("the rope is out of the camera's view")
        k = inside[np.argmax(edge[inside])]
        near = xy[np.linalg.norm(xy - xy[k], axis=1) < 0.01]
        along = np.linalg.svd(near - near.mean(axis=0))[2][0]  # the rope's direction there
        self.say("drawing the rope back into the camera's view")
        z = max(float(now.skeleton[k, 2]) - self.world.params.radius, self.world.params.radius)
        grasp = now.skeleton[k, :2]
        if not self.world.pick(grasp, float(np.arctan2(along[1], along[0])), z):
            raise StepFailed("the hand could not grasp the rope at the edge of the view")
        self.world.carry([-0.12 * xy[k] / np.linalg.norm(xy[k])], lift=0.0)
        self.world.let_go()
        record.retries += 1

    # --- a step and a whole run ------------------------------------------------------------

    def execute_step(
        self, step: Step, state: State, obs: Observation, caption: str, expected: State | None = None
    ) -> tuple[StepRecord, Observation]:
        """Increments of ``step`` until the eye sees another state than ``state`` (the plan
        predicts ``expected``)."""
        record = StepRecord(step, obs.state)
        try:
            return self._increments(step, state, obs, caption, record, expected)
        except StepFailed as why:
            raise StepFailed(str(why), record) from why

    def _increments(
        self, step: Step, state: State, obs: Observation, caption: str, record: StepRecord, expected: State | None
    ) -> tuple[StepRecord, Observation]:
        predicted = expected.relabelled() if expected is not None else None
        carried, pulled, unclear = 0.0, 0.0, 0
        clear = obs
        while carried < self.bound:
            if obs.out_of_view and obs.state is None:
                self.bring_into_view(obs, record)
            elif unclear % 2 == 1 and step.op == "UO_IV":
                self.free_end(step, state, clear, obs, pulled, record)
            else:
                move = self.move_for(step, state, clear, record.increments)
                self.carry(clear, move.at, obs, move.path, move.lift, record)
                record.increments += 1
                carried += self.increment
                pulled += move.length
            obs = self.look(caption, record, attempts=2)
            if obs.state is None or (obs.touching and (obs.state != predicted or self.reached(obs.state))):
                # Mid-change (an end touching a strand, say) the eye may stay unsure: the rope
                # slides along itself, so the last clear view still says where to hold it.  A
                # reading that needed a touching end freed is good for where the rope is; it
                # decides that the state changed only if it is the plan's prediction, and never
                # that the goal is reached: in a tangle the freed "tip" may be none, and the
                # reading anything.
                unclear += 1
                if unclear > 2 * self.max_retries:
                    raise StepFailed(f"{step}: the eye stayed unsure: {'; '.join(obs.ambiguous)}")
                if obs.state == record.before:  # the same state: its geometry is the newer
                    clear, pulled = obs, 0.0
                continue
            clear, unclear, pulled = obs, 0, 0.0
            if obs.state != record.before:
                record.after = obs.state
                return record, obs
        raise StepFailed(f"{step}: no change of state after {carried:.2f} m")

    def run(self, plan: Plan) -> RunResult:
        result = RunResult(False, None)
        obs = self.clear_look("start")
        k = 0
        while True:
            if self.reached(obs.state):
                result.success, result.final = True, obs.state
                result.message = "goal reached"
                return result
            if k >= len(plan.steps) or obs.state != plan.states[k].relabelled():
                if result.replans >= self.max_replans:
                    result.final, result.message = obs.state, "too many re-plans"
                    return result
                self.say(f"re-planning from {obs.state.ascii()}")
                try:
                    plan, k = self.plan_from(obs.state), 0
                except NoPlan as why:
                    result.final, result.message = obs.state, str(why)
                    return result
                result.replans += 1
            if len(result.steps) >= self.max_steps:
                result.final, result.message = obs.state, f"stopped after {self.max_steps} steps"
                return result
            step = plan.steps[k]
            caption = f"step {len(result.steps) + 1}: {step}"
            self.say(f"{caption} on {obs.state.ascii()}")
            try:
                record, obs = self.execute_step(step, plan.states[k], obs, caption, plan.states[k + 1])
            except StepFailed as why:
                if why.record is not None:
                    result.steps.append(why.record)
                result.final, result.message = obs.state, str(why)
                return result
            result.steps.append(record)
            k += 1
            if self.between_steps is not None:
                self.between_steps(self.world, len(result.steps))
                obs = self.clear_look("after an outside event")
