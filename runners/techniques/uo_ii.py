"""UO_II(i, j) with one hand: one strand of a bigon slid off the other (Reidemeister II undone)."""

from __future__ import annotations

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.technique import front_grasp, node_index
from knotasp.runners.techniques.slide import SlideStrand

from knotasp.notation import State
from knotasp.operations import Step


class SlideOff(SlideStrand):
    """The planner's front grasp (the uu side of the bigon, or the upper part held on it) carried
    across the bigon's other side, past its middle: the two crossings slide together and vanish."""

    def target(self, step: Step, state: State, obs: Observation) -> np.ndarray:
        grasp = front_grasp(step)
        held = {node_index(n, state) for n in grasp.segment}
        sides = [i for i, q in enumerate(state.passages) if q.label in step.crossings and i not in held]
        return obs.point(0.5 * (obs.symbol_arc(min(sides)) + obs.symbol_arc(max(sides))))
