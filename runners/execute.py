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
    heading: np.ndarray | None = None  # turn the hand on the way so the held rope ends up along this
    glide: bool = False  # come down along the last leg, not straight down (ArmWorld.carry)
    whole: bool = False  # the end is carried all the way at once: an unsure view is met by drawing it on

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


def _line_crossings(a: np.ndarray, d: np.ndarray, line: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the line a + t d crosses each piece of the polyline ``line``: ``t`` along d, ``r``
    along the piece (0 to 1 inside it), and whether the two are not parallel."""
    p, e = line[:-1], line[1:] - line[:-1]
    denominator = d[0] * e[:, 1] - d[1] * e[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((p[:, 0] - a[0]) * e[:, 1] - (p[:, 1] - a[1]) * e[:, 0]) / denominator
        r = ((p[:, 0] - a[0]) * d[1] - (p[:, 1] - a[1]) * d[0]) / denominator
    return t, r, np.abs(denominator) > 1e-12


def _ray_hit(a: np.ndarray, d: np.ndarray, line: np.ndarray, allowed: np.ndarray) -> float | None:
    """Arc length (along ``line``) of the first piece of the polyline, among those starting at
    an ``allowed`` vertex, that the ray from ``a`` along ``d`` crosses (None if none)."""
    t, r, valid = _line_crossings(a, d, line)
    hit = valid & (t > 0.01) & (r >= 0) & (r < 1) & allowed[:-1]
    if not hit.any():
        return None
    k = int(np.flatnonzero(hit)[np.argmin(t[hit])])
    pieces = np.linalg.norm(np.diff(line, axis=0), axis=1)
    return float(pieces[:k].sum() + r[k] * pieces[k])


def _segment_hits(a: np.ndarray, b: np.ndarray, line: np.ndarray, skip: np.ndarray) -> int:
    """How many pieces of the polyline ``line`` (not those starting at a ``skip`` vertex) the
    segment a-b crosses."""
    t, r, valid = _line_crossings(a, b - a, line)
    return int((valid & (t >= 0) & (t <= 1) & (r >= 0) & (r < 1) & ~skip[:-1]).sum())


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
    max_retries: int = 4  # grasps tried per move; looks at an unclear rope before a step gives up
    max_unclear: int = 12  # corrective moves on unclear views in one step (a long pull may need many)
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

    def move_for(self, step: Step, state: State, obs: Observation, done: int, shortening: bool = False) -> Move:
        """The grasp point and carrying direction of ``step`` on the observed rope (``done``
        increments made; ``shortening``: the end seen beyond an uncrossing's crossing still
        gets shorter)."""
        if step.op == "CO_IV":
            return self._cross(step, state, obs, done)
        if step.op != "UO_IV":
            raise StepFailed(f"{step.op} is not executed by this runner")
        grasp = default_grasp(step.grasps)
        if grasp is None or grasp.segment is None:
            raise StepFailed(f"{step} carries no segment grasp")
        return self._uncross(step, grasp, state, obs, done, shortening)

    @staticmethod
    def terminal(step: Step, state: State) -> int:
        """Symbol index of the passage of an uncrossing's crossing nearest the step's end."""
        ends = [i for i, p in enumerate(state.passages) if p.label == step.crossings[0]]
        return ends[-1] if step.end == "right" else ends[0]

    def end_beyond(self, step: Step, state: State, obs: Observation) -> float:
        """Length (m) of the observed rope from an uncrossing's crossing to the step's end."""
        tip = obs.symbol_arc(len(state) if step.end == "right" else -1)
        return abs(tip - obs.symbol_arc(self.terminal(step, state)))

    def _uncross(self, step: Step, grasp: Grasp, state: State, obs: Observation, done: int,
                 shortening: bool) -> Move:  # fmt: skip
        """UO_IV with one hand: the end is taken back out of the crossing.

        Up-end crossing (the terminal segment on top): the planner's ALONG grasp.  The terminal
        segment is held just past the crossing, lifted and carried back along the crossing's
        tangent, in one move, by the length of the end seen beyond the hold (plus an increment
        more at every retry): the end trails the hand over the other strand.  If the view after
        it is unclear, the end is drawn on from where the hand left it (``draw_on``): carried
        again from the last clear view, it was dragged into new loops.

        Down-end crossing (the terminal segment underneath): the end must come out UNDER the other
        strand.  The rope is held just behind the crossing (on the segment leading into the end's
        passage) and drawn back along its axis one increment at a time, so the piece through the
        crossing is pulled, not pushed, and the tip slides out.  This departs from the planner's
        grasp (the upper strand carried ACROSS towards the end), which was tried first: lifted or
        not, the held strand drags the whole small knot, the end with it (docs/runner.md).
        When the end lies along the other strand (a shallow crossing) pulling only drags both; so
        after ``pulls`` increments, once the end seen beyond the crossing stops getting shorter
        (a long end slides out slowly but surely), the end is lifted and carried back as at an
        up-end crossing, which turns the crossing over or removes it (the state seen then is
        re-planned from).
        At a kink (the end leaves a loop of its own crossing, the last step of the case study)
        the first move depends on the loop.  If the loop is clearly longer than the end seen
        beyond the crossing (the pull is at most ``loop_share`` of it), the end is drawn out in
        one continuous pull from behind, by its length: the loop takes up the pushed rope.
        Otherwise the pull would push the whole loop, so the loop is turned over instead,
        mirrored across the end's line, which puts the end on top (the state seen is re-planned
        from).  Pulls in increments follow if the state did not change; every ``pulls`` of them
        that leave the end no shorter, the loop is turned over.  Carrying the end, or
        the loop along the end (the planner's ACROSS), dropped the rope in new loops."""
        right = step.end == "right"
        outward = 1.0 if right else -1.0  # arc direction from the crossing towards the step's end
        terminal = self.terminal(step, state)
        s0 = obs.symbol_arc(terminal)
        tip = obs.symbol_arc(len(state) if right else -1)  # the step's end
        previous = terminal - 1 if right else terminal + 1
        loop = 0 <= previous < len(state) and state.passages[previous].label == step.crossings[0]
        # The planner says which kind of crossing it is: ALONG at an up-end, ACROSS at a down-end.
        if grasp.motion == "along" or (done >= self.pulls and not loop and not shortening):
            # The planner's ALONG grasp of the terminal segment: held past the crossing, lifted
            # and carried back over it in one go by the length of the end seen beyond the hold.
            at = s0 + outward * min(self.near, 0.5 * abs(tip - s0))
            reach = abs(tip - at) + self.near + self.increment * (done % self.pulls)
            return Move(at, [-outward * reach * obs.tangent(s0)], lift=0.04, whole=True)
        behind = obs.symbol_arc(previous)
        hold = s0 - outward * min(self.near, 0.5 * abs(s0 - behind))  # just behind the crossing
        stalled = done >= self.pulls and done % self.pulls == 0 and not shortening
        if loop and (done == 0 or stalled):
            pull = abs(tip - s0) + self.near
            self.say(f"a kink: the end needs a pull of {pull:.2f} m, its loop is {abs(s0 - behind):.2f} m")
            if done == 0 and pull <= self.loop_share * abs(s0 - behind):
                # A kink whose loop is clearly longer than the end: the end is drawn back out
                # from under the crossing in one pull from behind, by its length, along its
                # own line; the loop takes up what the hand pushes.
                return Move(hold, [-outward * pull * obs.tangent(s0)], lift=0.0)
            # A kink at the end with the end underneath: turn the loop over (lift it at its far
            # side and lay it down mirrored across the end's line); the end is then on top and
            # the next, re-planned step draws it back over.  Also where ``pulls`` pulls have
            # left the end as long as it was: the pulls only drag the crossing along.
            at = 0.5 * (behind + s0)
            d = outward * obs.tangent(s0)  # along the end, out of the crossing
            v = obs.point(at) - obs.point(s0)
            mirrored = 2 * (v @ d) * d - v
            return Move(at, [mirrored - v], lift=0.1)
        return Move(hold, [-outward * self.increment * obs.tangent(hold)], lift=0.0)

    def dividing_arc(self, point: tuple[int, str], state: State, obs: Observation) -> float:
        """Arc length on the observed rope of the goal's dividing point ``point``: between the
        nearest passages on either side that the rope already has (or its ends), where the
        goal's drawing puts it between them.  (A plan over dividing points keeps the goal's
        labels and order, so the anchors run in the same order on both.)"""
        assert self.dividing is not None
        anchors = [(0.0, 0.0), *((self.dividing[(p.label, p.part)], obs.symbol_arc(i))
                                 for i, p in enumerate(state.passages)), (1.0, obs.length)]  # fmt: skip
        fractions, arcs = zip(*anchors)
        return float(np.interp(self.dividing[point], fractions, arcs))

    def _cross(self, step: Step, state: State, obs: Observation, done: int) -> Move:
        """CO_IV(i) with one hand (Sec. V): the end's piece is laid over, or under, the other
        strand at the dividing points, from the side that gives crossing i the goal's sign.

        The side follows from the sign: the end's piece crosses the other strand (tangent t in
        arc order) in the direction m = -sign * outward * perp(t), because cross(upper, lower)
        of the arc-order tangents is the sign.  A move that leaves the state unchanged is made
        again from the new view, a centimetre further."""
        if self.dividing is None:
            raise StepFailed("CO steps need the goal's dividing points")
        (c,) = step.crossings
        outward = 1.0 if step.end == "right" else -1.0  # arc direction from the crossing towards the end
        tip = obs.symbol_arc(len(state) if outward > 0 else -1)
        s_u, s_l = (self.dividing_arc((c, part), state, obs) for part in ("u", "l"))
        sign = self.goal.sign(c)

        def across(s: float) -> np.ndarray:
            return -sign * outward * _perpendicular(obs.tangent(s))

        at = tip - outward * 0.02  # the end is held 2 cm from its tip
        start = obs.point(at)
        if abs(tip - s_u) > abs(tip - s_l):
            return self._tuck_under(obs, tip, s_u, across, outward, done)
        if any(min(s_l, s_u) < a < max(s_l, s_u) for a in obs.passage_arcs):
            # Over a strand inside the knot: where the end's line from its last crossing meets
            # the stretch of D_i^l (clear_place), across it and 6 cm on, then laid down gliding
            # so that the piece it trails lies taut.  The end is not turned: turned inside a
            # knot, the held piece curls the rope behind it.
            beyond = min(abs(tip - s_u), 0.06) + self.increment * done
            x_at = self.clear_place(obs, state, (c, "l"), across, beyond, outward)
            x, m = obs.point(x_at), across(x_at)
            path = [x - 0.04 * m - start, x + 0.04 * m - start, x + beyond * m - start]
            return Move(at, path, lift=0.03, glide=True, whole=True)
        # A kink (no passage between D_i^l and D_i^u): the end, turned to lead, is carried across
        # the strand a little before D_i^l (towards the passage before it), and on by the rope the
        # goal has beyond D_i^u, as far as the camera's view allows; the rope it trails closes
        # the loop.
        before = max([0.0, *(a for a in obs.passage_arcs if a < s_l)])
        x, m = obs.point(s_l - 0.4 * (s_l - before)), across(s_l)
        beyond = min(abs(tip - s_u), self.room(x, m) - 0.04) + self.increment * done
        path = [x - 0.04 * m - start, x + 0.04 * m - start, x + beyond * m - start]
        return Move(at, path, lift=0.03, heading=outward * m)

    def _tuck_under(self, obs: Observation, tip: float, s_u: float, across: Callable[[float], np.ndarray],
                    outward: float, done: int) -> Move:  # fmt: skip
        """A down-end CO_IV (the end underneath).  As the paper says, the upper part is grasped:
        the end is first laid 3 cm off D_i^u's strand with its tip pointing at it, from the side
        it must come from; then that strand, where it is nearest the tip, is lifted and carried
        over the tip.  If the state did not change, the tip is laid again and the strand carried
        a centimetre further."""
        if done % 2 == 0:
            at = tip - outward * 0.015
            a, m, start = obs.point(s_u), across(s_u), obs.point(at)
            return Move(at, [a + 0.07 * m - start, a + 0.03 * m - start], lift=0.02, heading=-outward * m)
        near = np.linspace(s_u - 0.05, s_u + 0.05, 41)
        held = float(near[np.argmin([np.linalg.norm(obs.point(a) - obs.point(tip)) for a in near])])
        return Move(held, [(0.07 + 0.01 * (done // 2)) * across(held)], lift=0.03)

    def stretch(self, point: tuple[int, str], state: State, obs: Observation) -> tuple[float, float]:
        """The arcs of the observed rope between which the dividing point ``point`` may lie:
        the passages (or ends) that flank it in the goal, 2 cm clear of them."""
        assert self.dividing is not None
        f = self.dividing[point]
        fractions = [self.dividing[(p.label, p.part)] for p in state.passages]
        before = [obs.symbol_arc(i) for i, g in enumerate(fractions) if g < f]
        after = [obs.symbol_arc(i) for i, g in enumerate(fractions) if g > f]
        return max([0.0, *before]) + 0.02, min([*after, obs.length]) - 0.02

    def room(self, x: np.ndarray, direction: np.ndarray) -> float:
        """How far (m) from ``x`` along ``direction`` the camera's view reaches."""
        camera = self.world.camera
        offset = x - camera.position[:2]
        reach = [(np.sign(d) * camera.half_view - o) / d for o, d in zip(offset, direction) if abs(d) > 1e-9]
        return float(min(reach))

    def clear_place(self, obs: Observation, state: State, point: tuple[int, str],
                    across: Callable[[float], np.ndarray], beyond: float, outward: float) -> float:  # fmt: skip
        """Where on the observed rope the end crosses for the dividing point ``point``: on the
        stretch between the passages that flank it, where the end's piece, led on straight from
        its last crossing (as it runs there), meets the stretch, if that lead and the carry
        across (to 4 cm short of it, then along ``across`` and ``beyond`` on) meet no other rope;
        otherwise the place nearest the drawing's that such a lead reaches.  A place from the
        drawing alone could lie beside the end, or where the rope has a bend, and the piece
        trailed there would curl or drag the bend along."""
        lo, hi = self.stretch(point, state, obs)
        last = obs.symbol_arc(len(state) - 1 if outward > 0 else 0)  # the end's last crossing
        own = (obs.arc - last) * outward > -0.03  # the end's own piece
        origin, line = obs.point(last), obs.line

        def hits(s: float) -> int | None:
            x, m = obs.point(s), across(s)
            short, far = x - 0.04 * m, x + beyond * m
            if (short - origin) @ m <= 0:
                return None  # the lead would come at it from the wrong side
            other = own | (np.abs(obs.arc - s) < 0.03)
            return _segment_hits(origin, short, line, other) + _segment_hits(short, far, line, other)

        ahead = _ray_hit(origin, outward * obs.tangent(last), line, (obs.arc >= lo) & (obs.arc <= hi))
        if ahead is not None and hits(ahead) == 0:
            return ahead
        wanted = self.dividing_arc(point, state, obs)
        places = [(h, abs(s - wanted), float(s)) for s in np.arange(lo, hi, 0.01) if (h := hits(s)) is not None]
        if not places:
            raise StepFailed(f"no place on the rope for {point} that the end can reach from the right side")
        return min(places)[2]

    def pick(self, xy: np.ndarray, top: float, along: np.ndarray) -> bool:
        """Come down on the rope seen at ``xy`` with its top ``top`` m high, fingers ``along``."""
        z = max(top - self.world.params.radius, self.world.params.radius)
        return self.world.pick(xy, float(np.arctan2(along[1], along[0])), z)

    def drag(self, xy: np.ndarray, top: float, along: np.ndarray, shift: np.ndarray, record: StepRecord,
             failure: str) -> None:  # fmt: skip
        """Take the rope seen at ``xy`` (fingers ``along``) and drag it by ``shift`` on the table
        (a corrective move: it counts as a retry)."""
        if not self.pick(xy, top, along):
            raise StepFailed(failure)
        self.world.carry([shift], lift=0.0)
        self.world.let_go()
        record.retries += 1

    def carry(self, clear: Observation, at: float, now: Observation, path: list[np.ndarray], lift: float,
              record: StepRecord, heading: np.ndarray | None = None, glide: bool = False) -> None:  # fmt: skip
        """Grasp the rope at arc ``at`` of the ``clear`` view, where it is seen ``now`` (fingers
        along the tangent), carry it through the offsets ``path`` (turning the hand so that the
        tangent there ends along ``heading``), release it and rise.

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
            tangent = clear.tangent(at + shift)
            if self.pick(*now.snap(clear.point(at + shift)), tangent):
                break
        else:
            raise StepFailed("the hand could not grasp the rope")
        turn = 0.0
        if heading is not None:
            turn = float(np.arctan2(heading[1], heading[0]) - np.arctan2(tangent[1], tangent[0]))
            turn = (turn + np.pi) % (2 * np.pi) - np.pi
            # The held piece leads the end along ``heading``: held beside the planned place, it is
            # carried to the planned places shifted back along ``heading`` by as much, so the end
            # goes where it was planned to.
            offset = clear.point(at) - clear.point(at + shift) + shift * heading
            path = [p + offset for p in path]
        self.world.carry(path, lift=lift, turn=turn, glide=glide)
        self.world.let_go()

    def free_end(self, step: Step, state: State, clear: Observation, now: Observation, pulled: float,
                 record: StepRecord) -> None:  # fmt: skip
        """Push the end being pulled out sideways, off the strand it lies against.

        The eye cannot read a tip touching a strand, or two strands running side by side.  Where
        it is unsure (``Observation.unsure_at``), the nearest point of the end's part of the rope
        is held (from the last clear view, drawn back along the rope by what was pulled since;
        the tip if the eye gives no place) and pushed to the side with less rope."""
        right = step.end == "right"
        s0 = clear.symbol_arc(self.terminal(step, state)) - (pulled if right else -pulled)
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

    def part_tip(self, step: Step, now: Observation, record: StepRecord) -> None:
        """A reading that is the goal only once the eye freed the step's end from a strand it
        touches (``touching``) does not decide the goal, but it says where the end lies now:
        its tip is taken 2 cm back and laid 3 cm further from the nearest rope beyond its own
        last 6 cm (straight back along itself if it lies on that rope), so that the next view
        shows it clear of the strand or under it."""
        inward = -1.0 if step.end == "right" else 1.0  # arc direction from the tip into the rope
        tip = now.length if step.end == "right" else 0.0
        p = now.point(tip)
        rest = now.line[(now.arc - tip) * inward > 0.06]
        away = p - rest[np.argmin(np.linalg.norm(rest - p, axis=1))] if len(rest) else np.zeros(2)
        if np.linalg.norm(away) < 0.004:
            away = inward * now.tangent(tip)
        self.say("the end may touch a strand: laying its tip clear")
        self.carry(now, tip + inward * 0.02, now, [0.03 * away / np.linalg.norm(away)], 0.01, record)
        record.retries += 1

    def draw_on(self, now: Observation, put: np.ndarray, direction: np.ndarray, record: StepRecord) -> None:
        """After a whole move (a crossing move inside the knot, an up-end carried back) the
        eye may be unsure where the end lies against a strand; the move is not repeated from
        the last clear view (the knot has moved since).  The end is taken where the hand put it
        down and drawn on 2 cm the same way, which parts it from the strand and lays the piece
        it trails straight."""
        self.say("drawing the end on, clear of the strand it lies against")
        failure = "the hand could not grasp the end where it put it"
        self.drag(*now.snap(put), direction, 0.02 * direction, record, failure)

    def bring_into_view(self, now: Observation, record: StepRecord) -> None:
        """Draw rope that reaches the edge of the camera's view back in: the seen rope nearest
        the edge is held 4 cm inside it and drawn towards the middle of the table."""
        camera = self.world.camera
        xy = now.skeleton[:, :2] - camera.position[:2]
        edge = np.abs(xy).max(axis=1)
        inside = np.flatnonzero(edge < camera.half_view - 0.04)
        if not len(inside):
            raise StepFailed("the rope is out of the camera's view")
        k = inside[np.argmax(edge[inside])]
        near = xy[np.linalg.norm(xy - xy[k], axis=1) < 0.01]
        along = np.linalg.svd(near - near.mean(axis=0))[2][0]  # the rope's direction there
        self.say("drawing the rope back into the camera's view")
        inwards = -0.12 * xy[k] / np.linalg.norm(xy[k])
        failure = "the hand could not grasp the rope at the edge of the view"
        self.drag(now.skeleton[k, :2], float(now.skeleton[k, 2]), along, inwards, record, failure)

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
        put: tuple[np.ndarray, np.ndarray] | None = None  # where and which way a whole move left the end
        beyond: list[float] = []  # an uncrossing: the end's length seen beyond its crossing, per clear view

        def shortening() -> bool:  # the end seen beyond the crossing got 1 cm shorter in the last 2 views
            return len(beyond) >= 3 and beyond[-3] - beyond[-1] > 0.01

        # A long end may slide out slowly but surely: the bound is stretched (twice at most) for it.
        while carried < self.bound or (shortening() and carried < 2 * self.bound):
            if obs.out_of_view and obs.state is None:
                self.bring_into_view(obs, record)
            elif obs.touching and obs.state is not None and self.reached(obs.state):
                self.part_tip(step, obs, record)
            elif unclear % 2 == 1 and step.op == "UO_IV":
                self.free_end(step, state, clear, obs, pulled, record)
            elif unclear and put is not None:
                self.draw_on(obs, *put, record)
            else:
                move = self.move_for(step, state, clear, record.increments, shortening())
                self.carry(clear, move.at, obs, move.path, move.lift, record, move.heading, move.glide)
                if move.whole:  # remember where the end went, to draw it on from there
                    legs = [np.zeros(2), *move.path]
                    put = clear.point(move.at) + legs[-1], (legs[-1] - legs[-2]) / np.linalg.norm(legs[-1] - legs[-2])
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
                if unclear > self.max_unclear:
                    raise StepFailed(f"{step}: the eye stayed unsure: {'; '.join(obs.ambiguous)}")
                if obs.state == record.before:  # the same state: its geometry is the newer
                    clear, pulled = obs, 0.0
                continue
            clear, unclear, pulled = obs, 0, 0.0
            if obs.state != record.before:
                record.after = obs.state
                return record, obs
            if step.op == "UO_IV":
                beyond.append(self.end_beyond(step, state, obs))
        raise StepFailed(f"{step}: no change of state after {carried:.2f} m")

    def run(self, plan: Plan) -> RunResult:
        result = RunResult(False, None)
        obs = self.clear_look("start")
        k, relooks = 0, 0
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
                    # A state no plan leaves may be a misreading (the crossings of a tight knot
                    # lie close): look once more, after a longer settle, before giving up.
                    again = self.look("no plan from what was seen: looking again") if relooks < 2 else None
                    relooks += 1
                    if again is None or again.state is None or again.state == obs.state or again.touching:
                        result.final, result.message = obs.state, str(why)
                        return result
                    obs = again
                    continue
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
