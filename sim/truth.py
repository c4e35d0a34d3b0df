"""The true crossing state of the simulated rope, from its 3-D vertex positions.

Used only to score the camera pipeline (``sim.eye``), never as its input.
"""

from __future__ import annotations

import numpy as np

from knotasp.notation import State
from knotasp.polyline import arc_length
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


def passage_arcs(vertices: np.ndarray) -> tuple[float, ...]:
    """Arc length (m, from E_l along the projected rope) of every passage of the true state,
    in order along the rope."""
    xy = vertices[:, :2]
    arc = arc_length(xy)
    at = sorted(a for s, t, _ in self_intersections(xy) for a in (s, t))
    return tuple(float(np.interp(a, np.arange(len(xy), dtype=float), arc)) for a in at)


def _height(z: np.ndarray, parameter: float) -> float:
    i = min(int(np.floor(parameter)), len(z) - 2)
    return float(z[i] + (parameter - i) * (z[i + 1] - z[i]))
