"""UO_I(i) with one hand: a kink undone (Reidemeister I)."""

from __future__ import annotations

from knotasp.runners.observe import Observation
from knotasp.runners.technique import Attempt, Move, Technique, front_grasp, node_index, passage_index
from knotasp.runners.techniques.uo_iv import UncrossEnd

from knotasp.notation import State
from knotasp.operations import Step


class Unkink(Technique):
    """Not the planner's SWING (the loop turned over about a line in the table), which a hand that
    turns only about the vertical cannot make: carried over the crossing in projection, the loop
    twisted into a figure eight (docs/runner.md).  A kink next to a free end is taken out over that
    end, as UO_IV does at a kink (the state after it is the same); any other is pulled out by a
    tail, the planner's c grasp ALONG, away from the crossing in increments."""

    def end_of(self, step: Step, state: State) -> str | None:
        """The free end next to the kink, if there is one."""
        (c,) = step.crossings
        first, last = sorted(passage_index(state, c, part) for part in ("u", "l"))
        if last == len(state) - 1 and "right" not in self.context.fixed:
            return "right"
        if first == 0 and "left" not in self.context.fixed:
            return "left"
        return None

    def over_end(self, step: Step, state: State) -> tuple[UncrossEnd, Step] | None:
        end = self.end_of(step, state)
        if end is None:
            return None
        return UncrossEnd(self.context), Step("UO_IV", step.crossings, end, step.grasps)

    def remaining(self, step: Step, state: State, obs: Observation) -> float | None:
        found = self.over_end(step, state)
        return found[0].remaining(found[1], state, obs) if found else None

    def end_crossing(self, step: Step, state: State, obs: Observation) -> float | None:
        found = self.over_end(step, state)
        return found[0].end_crossing(found[1], state, obs) if found else None

    def next_move(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> Move:
        grasp = front_grasp(step)
        found = self.over_end(step, state)
        if found is not None:
            technique, as_uo_iv = found
            return technique.next_move(as_uo_iv, state, obs, attempt)
        p = self.params
        (c,) = step.crossings
        first, last = sorted(passage_index(state, c, part) for part in ("u", "l"))
        # The tail the planner holds (the one before the kink unless it holds the one after).
        after = grasp.segment is not None and min(node_index(n, state) for n in grasp.segment) >= last
        outward = 1.0 if after else -1.0
        hold = obs.symbol_arc(last if after else first) + outward * p.near
        return Move(hold, [outward * p.increment * obs.tangent(hold, p.tangent_reach)], lift=0.0)
