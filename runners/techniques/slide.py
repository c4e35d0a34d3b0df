"""What UO_II and AO_III share: a strand of the crossing region held from the front and slid
across a place on the other strands (the other side of a bigon, the opposite corner of a triangle)."""

from __future__ import annotations

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.technique import Attempt, Move, Technique, front_grasp, node_index

from knotasp.notation import State
from knotasp.operations import Step
from knotasp.polyline import perpendicular


class SlideStrand(Technique):
    """The held segment carried across ``target`` (perpendicular to itself, lifted over the other
    strands if it is an upper part, dragged under them on the table if a lower one) and on past it;
    a centimetre further at every try that left the state unchanged."""

    def target(self, step: Step, state: State, obs: Observation) -> np.ndarray:
        """The place on the table the held strand must be carried across."""
        raise NotImplementedError

    def next_move(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> Move:
        p = self.params
        grasp = front_grasp(step)
        first, last = (node_index(n, state) for n in grasp.segment)
        at = obs.symbol_arc(first) + (grasp.position or 0.5) * (obs.symbol_arc(last) - obs.symbol_arc(first))
        held = obs.point(at)
        gap = self.target(step, state, obs) - held
        m = perpendicular(obs.tangent(at, p.tangent_reach))
        m = m if m @ gap >= 0 else -m  # across the held strand, towards the target
        upper = grasp.part == "upper" or (grasp.part is None and state.passages[max(first, 0)].part == "u")
        reach = abs(float(m @ gap)) + p.slide_beyond + p.increment * attempt.done
        return Move(at, [reach * m], lift=p.slide_lift if upper else 0.0, glide=upper)
