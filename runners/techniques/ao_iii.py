"""AO_III(i, j, k) with one hand: a strand of a triangle slid across the crossing opposite it
(Reidemeister III): the crossings keep their number and change their order."""

from __future__ import annotations

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.technique import front_grasp, node_index
from knotasp.runners.techniques.slide import SlideStrand

from knotasp.notation import State
from knotasp.operations import Step


class SlideAcross(SlideStrand):
    """The planner's front grasp (a side of the triangle) carried across the triangle's third
    crossing, the one its segment does not end at."""

    def target(self, step: Step, state: State, obs: Observation) -> np.ndarray:
        grasp = front_grasp(step)
        ends = {state.passages[node_index(n, state)].label for n in grasp.segment if n not in ("el", "er")}
        (corner,) = [c for c in step.crossings if c not in ends] or [step.crossings[-1]]
        return obs.point(obs.symbol_arc(next(i for i, q in enumerate(state.passages) if q.label == corner)))
