"""UO_I(i) with one hand: a kink pulled straight (Reidemeister I undone)."""

from __future__ import annotations

from knotasp.runners.corrections import turn_over
from knotasp.runners.observe import Observation
from knotasp.runners.technique import Attempt, Move, Technique, front_grasp, node_index, passage_index

from knotasp.notation import State
from knotasp.operations import Step
from knotasp.polyline import perpendicular


class Unkink(Technique):
    """SWING (the planner's b grasp, the loop at its middle): the hand cannot turn about a
    horizontal line, so the loop is turned over by carrying its middle, lifted, over the crossing
    to its mirror image across the line through the crossing perpendicular to the loop (what the
    swing does to it in projection).  ALONG (a c grasp, a tail): the tail is pulled away from the
    crossing in increments and the loop runs out through it."""

    def next_move(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> Move:
        p = self.params
        grasp = front_grasp(step)
        (c,) = step.crossings
        first, last = sorted(passage_index(state, c, part) for part in ("u", "l"))
        s_first, s_last = obs.symbol_arc(first), obs.symbol_arc(last)
        crossing = obs.point(s_first)
        if grasp.motion == "swing":
            middle = 0.5 * (s_first + s_last)
            axis = perpendicular(obs.point(middle) - crossing)
            return turn_over(obs, middle, crossing, axis, p, extra=p.increment * attempt.done)
        # A tail: held next to the crossing and pulled away from it, the way the tail leaves it.
        before = max(node_index(n, state) for n in grasp.segment) <= first
        outward = -1.0 if before else 1.0
        hold = (s_first if before else s_last) + outward * p.near
        return Move(hold, [outward * p.increment * obs.tangent(hold, p.tangent_reach)], lift=0.0)
