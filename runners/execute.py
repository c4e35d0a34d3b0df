"""Executing a crossing-state plan with camera feedback (Wakamatsu et al. 2004, Sec. VI).

Per step: look; the step's technique turns the view into a hand move (grasp point on the OBSERVED
rope, motion from the observed tangent there); the hand grasps, carries, lets go; look again.
The distance a move needs is unknown, so moves are repeated, each from a fresh look, until the
eye reports a changed state or the bound is reached.  A changed state that is the plan's next one
(compared relabelled: the camera cannot know labels) moves on; any other is re-planned from.

The runner never reads the simulator's vertex positions; the only exception is inside
``ArmWorld.pick``, which lets the hand catch the rope vertex nearest its fingertip.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from knotasp.runners import corrections
from knotasp.runners.foresight import FAR, Foresight
from knotasp.runners.hand import Manipulator
from knotasp.runners.model import ModelRope
from knotasp.runners.observe import Observation
from knotasp.runners.params import PARAMS, RunnerParams
from knotasp.runners.rig import ArmWorld
from knotasp.runners.technique import Attempt, Context, Move, StepFailed, Technique
from knotasp.runners.techniques import technique_for
from knotasp.sim.hypotheses import neighbours

from knotasp.notation import State
from knotasp.operations import Step
from knotasp.planner import NoPlan, Problem, solve
from knotasp.solver import Plan, Setting

Frame = tuple[np.ndarray, str]  # camera image and the caption written on it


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


def first_plan(problem: Problem) -> Plan:
    """The planner's first (shortest) plan for ``problem``; :class:`NoPlan` if it has none.
    E_l is clamped in the world: the runner's settings say so (``Setting.clamped``), so no plan
    moves it."""
    plans = solve(problem).plans
    if not plans:
        raise NoPlan(f"no plan from {problem.start.ascii()} to {problem.goal.ascii()} within {problem.horizon} steps")
    return plans[0]


def in_goal_labels(plan: Plan, goal: State) -> Plan:
    """``plan`` with its crossing-making part in the goal's labels: the CO technique finds a
    crossing's dividing points by its label in the goal, and a plan that first goes down (a
    convert) names crossings by the state it starts from.  Renamed from the first CO step on, by
    where each crossing lies in the last state, which is the goal relabelled; CO steps only add
    crossings, so every crossing they meet is in the last state."""
    first = next((k for k, step in enumerate(plan.steps) if step.op.startswith("CO_")), None)
    last = plan.states[-1]
    if first is None or last.relabelled() != goal.relabelled():
        return plan
    names = {p.label: g.label for p, g in zip(last.passages, goal.passages)}
    steps = (*plan.steps[:first], *(step.renamed(names) for step in plan.steps[first:]))
    return replace(plan, steps=steps, states=(*plan.states[:first], *(s.renamed(names) for s in plan.states[first:])))


@dataclass
class Runner:
    """Executes plans in ``world`` towards ``goal``, re-planning with ``setting`` when surprised."""

    world: ArmWorld
    setting: Setting
    goal: State
    identity: str = "shape"
    params: RunnerParams = PARAMS
    progress: Callable[[str], None] | None = None
    between_steps: Callable[[ArmWorld, int], None] | None = None  # tests: an unexpected event
    dividing: dict[tuple[int, str], float] | None = None  # tying: D_i^u, D_i^l as fractions of the rope
    frames: list[Frame] = field(default_factory=list)
    candidates: tuple[State, ...] = ()  # the states a view may show now (see expect)
    current: State | None = None  # the state the rope was last seen in (see expect)

    def __post_init__(self) -> None:
        self.context = Context(self.params, self.goal, self.world.camera, self.say, self.dividing)
        self.hand = Manipulator(self.world, self.params, lambda caption: self.look(caption, attempts=1), self.say)
        self.foresight = None
        if self.params.rollouts:  # the model's hand carries at the arm's carrying speed
            world = self.world
            model = ModelRope(world.params, self.params, world.camera, world.motion.carry_speed)
            self.foresight = Foresight(model, self.steps_left, self.say)

    # --- looking ---------------------------------------------------------------------------

    def say(self, text: str) -> None:
        if self.progress is not None:
            self.progress(text)

    def look(self, caption: str, record: StepRecord | None = None, attempts: int | None = None) -> Observation:
        """A view of the rope (the one place the runner perceives): if the eye is unsure, let the
        rope settle longer and look again; the last unclear view (``state`` None) after ``attempts``."""
        p = self.params
        for attempt in range(p.looks if attempts is None else attempts):
            settle = p.settle + p.settle_more * attempt
            obs, rgb = self.world.look(settle, self.candidates, self.current)
            seen = obs.state.ascii() if obs.state is not None else "unclear: " + "; ".join(obs.ambiguous)
            self.frames.append((rgb, f"{caption} | seen {seen}"))
            if obs.state is not None:
                return obs
            if record is not None:
                record.retries += 1
            self.say(f"eye unsure ({seen}); settling")
        return obs

    def expect(self, *states: State) -> None:
        """The eye decides views it is unsure of only between ``states`` and the states one
        uncrossing move from them: what the rope can have become since the last clear view."""
        self.candidates = tuple(dict.fromkeys(x for s in states for x in (s, *neighbours(s))))
        self.current = states[0]  # the first is the state the rope was last seen in

    def clear_look(self, caption: str) -> Observation:
        obs = self.look(caption, attempts=self.params.max_retries)
        if obs.state is None:
            raise StepFailed(f"the eye could not read the rope: {'; '.join(obs.ambiguous)}")
        return obs

    # --- planning --------------------------------------------------------------------------

    def plan_from(self, state: State) -> Plan:
        """The first plan from ``state`` to the goal: an unknotting or knotting one, or, from a
        state no such plan passes (a kink of the wrong sign), a convert that undoes it first."""
        return in_goal_labels(first_plan(Problem(state, self.goal, self.setting, identity=self.identity)), self.goal)

    def steps_left(self, state: State) -> int:
        """Steps of the plan the runner would take from ``state`` (foresight ranks moves by it)."""
        if self.reached(state):
            return 0
        try:
            return len(self.plan_from(state).steps)
        except NoPlan:
            return FAR

    def reached(self, state: State) -> bool:
        return state.relabelled() == self.goal.relabelled()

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
        p = self.params
        technique = technique_for(step.op, self.context)
        predicted = expected.relabelled() if expected is not None else None
        carried, pulled, unclear, stuck = 0.0, 0.0, 0, 0
        doubted = False  # a reading of no change after the last move has been doubted once
        clear = obs
        put: tuple[np.ndarray, np.ndarray] | None = None  # where and which way a whole move left the end
        left: list[float] = []  # what the technique has left to do (Technique.remaining), per clear view

        def shortening() -> bool:  # what is left got shorter over the last few clear views
            n = p.shortening_views
            return len(left) > n and left[-1 - n] - left[-1] > p.shortening

        # A long end may slide out slowly but surely: the bound is stretched for it.
        while carried < p.bound or (shortening() and carried < p.bound_stretch * p.bound):
            corrected = self.correct(step, state, technique, clear, obs, pulled, unclear, put) if unclear else None
            if corrected is not None:
                record.retries += corrected
            else:
                attempt = Attempt(record.increments, shortening(), stale=unclear > 0)
                move = self.next_move(technique, step, state, clear, attempt)
                if self.foresight is not None and self.foresight.prediction is not None:
                    # What the model predicts is a state the view may well show: one more for the eye.
                    self.expect(*(x for x in (record.before, expected, self.foresight.prediction) if x is not None))
                record.retries += self.hand.carry(move, clear, obs)
                doubted = False
                if move.whole:  # remember where the end went (unless it slipped out), to draw it on from there
                    put = None if self.hand.slipped else move.put_down(clear)
                record.increments += 1
                carried += p.increment
                if not move.whole:  # a whole move carries the end bodily: it draws no rope along itself
                    pulled += move.length
            obs = self.look(caption, record, attempts=p.looks_in_step)
            if self.foresight is not None:
                self.foresight.check(obs.state)
            # An inferred reading (the one candidate state that explains the view) decides a
            # change only if it is the plan's prediction, never the goal. One that finds the rope
            # as it was is a view of no change, but after a crossing move only once the end has
            # been drawn clear: the end lies where the new crossing is to be, and the reading may
            # have walked through it.
            inferred = obs.touching and obs.state != record.before
            doubt = obs.touching and not inferred and step.op.startswith("CO") and not doubted
            doubted |= doubt
            if obs.state is None or doubt or (inferred and (obs.state != predicted or self.reached(obs.state))):
                # Mid-change the eye may stay unsure; the rope slides along itself, so the last
                # clear view still says where to hold it.
                unclear += 1
                stuck += not self.unsure_away(step, state, technique, clear, obs)
                if stuck > p.max_unclear or unclear > p.max_unclear_away:
                    raise StepFailed(f"{step}: the eye stayed unsure: {'; '.join(obs.ambiguous)}")
                continue
            clear, unclear, stuck, pulled = obs, 0, 0, 0.0
            if obs.state != record.before:
                record.after = obs.state
                return record, obs
            if (rest := technique.remaining(step, state, obs)) is not None:
                left.append(rest)
        raise StepFailed(f"{step}: no change of state after {carried:.2f} m")

    def unsure_away(self, step: Step, state: State, technique: Technique, clear: Observation, now: Observation) -> bool:
        """Whether the eye is unsure only of rope away from the crossing the step works at (a long
        end pulled through lies beside other rope further on): the move still acts where the last
        clear view showed, so such views count against the larger ``max_unclear_away``, not
        against ``max_unclear``."""
        crossing, spot = technique.end_crossing(step, state, clear), now.unsure_at()
        if crossing is None or spot is None:
            return False
        return bool(np.linalg.norm(spot - clear.point(crossing)) > self.params.unsure_away)

    def next_move(self, technique: Technique, step: Step, state: State, clear: Observation, attempt: Attempt) -> Move:
        """The technique's move, or with foresight the best of its candidates in the model rope."""
        if self.foresight is None:
            return technique.next_move(step, state, clear, attempt)
        return self.foresight.choose(technique.candidates(step, state, clear, attempt), clear, self.first_move)

    def first_move(self, state: State, view: Observation) -> Move | None:
        """The first move of the plan the runner would take from ``state``, seen as ``view``."""
        try:
            plan = self.plan_from(state)
            step = plan.steps[0]
            return technique_for(step.op, self.context).next_move(step, plan.states[0], view, Attempt(0))
        except (NoPlan, StepFailed, IndexError):
            return None

    def correct(self, step: Step, state: State, technique: Technique, clear: Observation, now: Observation,
                pulled: float, unclear: int, put: tuple[np.ndarray, np.ndarray] | None) -> int | None:  # fmt: skip
        """The corrective move for a view the eye could not (or should not) decide, and its retries
        (None: none applies, the step's own move is made again).  ``unclear`` views in a row so
        far, ``pulled`` m of rope drawn along itself since the ``clear`` one."""
        end = step.end or "right"  # E_l is clamped: a step that names no end leaves E_r free
        if now.out_of_view and now.state is None:
            return corrections.bring_into_view(self.hand, now, self.world.camera)
        if now.touching and now.state is not None and self.reached(now.state):
            return corrections.part_tip(self.hand, end, now)
        if step.end is None and clear.passage_arcs:
            # A strand slid across others (UO_II, AO_III) leaves the free end where it lay: a
            # three-branch junction is then most likely that end against a strand beyond its last
            # crossing.  The slide is not made again from the last clear view (the strand has moved).
            last = clear.passage_arcs[-1] if end == "right" else clear.passage_arcs[0]
            return corrections.free_end(self.hand, end, last, clear, now, 0.0) if unclear % 2 == 1 else 0
        if unclear % 2 == 1 and (crossing := technique.end_crossing(step, state, clear)) is not None:
            return corrections.free_end(self.hand, end, crossing, clear, now, pulled)
        if put is not None:
            return corrections.draw_on(self.hand, now, *put)
        return None

    def run(self, plan: Plan) -> RunResult:
        """Execute ``plan``, re-planning when surprised; ``self.result`` is the record so far
        (a run stopped from outside still has it)."""
        result = self.result = RunResult(False, None)
        plan = in_goal_labels(plan, self.goal)
        self.expect(plan.states[0])
        obs = self.clear_look("start")
        k, relooks = 0, 0
        while True:
            if self.reached(obs.state):
                result.success, result.final = True, obs.state
                result.message = "goal reached"
                return result
            if k >= len(plan.steps) or obs.state != plan.states[k].relabelled():
                if result.replans >= self.params.max_replans:
                    result.final, result.message = obs.state, "too many re-plans"
                    return result
                self.say(f"re-planning from {obs.state.ascii()}")
                try:
                    plan, k = self.plan_from(obs.state), 0
                except NoPlan as why:
                    # A state no plan leaves may be a misreading (the crossings of a tight knot
                    # lie close): look once more, after a longer settle, before giving up.
                    looking = relooks < self.params.max_relooks
                    again = self.look("no plan from what was seen: looking again") if looking else None
                    relooks += 1
                    if again is None or again.state is None or again.state == obs.state or again.touching:
                        result.final, result.message = obs.state, str(why)
                        return result
                    obs = again
                    continue
                result.replans += 1
            if len(result.steps) >= self.params.max_steps:
                result.final, result.message = obs.state, f"stopped after {self.params.max_steps} steps"
                return result
            step = plan.steps[k]
            caption = f"step {len(result.steps) + 1}: {step}"
            self.say(f"{caption} on {obs.state.ascii()}")
            self.expect(obs.state, plan.states[k + 1])
            self.world.new_step()  # the fault schedule (runners/faults.py) counts in steps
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
                self.expect(obs.state)
                obs = self.clear_look("after an outside event")
