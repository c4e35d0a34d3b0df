"""The true crossing state of the simulated rope, from its 3-D vertex positions.

Used only to score the camera pipeline (``sim.eye``), never as its input.
"""

from __future__ import annotations

import numpy as np

from knotasp.notation import State
from knotasp.random_states import self_intersections, state_of_curve


def true_state(vertices: np.ndarray) -> State:
    """Crossing state of the rope projected on the table; the higher strand is upper.

    Relabelled in order of first appearance from E_l (vertex 0).
    """
    xy, z = vertices[:, :2], vertices[:, 2]
    upper_first = []
    for s, t, _ in sorted(self_intersections(xy)):
        upper_first.append(_height(z, s) > _height(z, t))
    return state_of_curve(xy, upper_first).relabelled()


def _height(z: np.ndarray, parameter: float) -> float:
    i = min(int(np.floor(parameter)), len(z) - 2)
    return float(z[i] + (parameter - i) * (z[i + 1] - z[i]))
