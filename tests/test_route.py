"""A carry's way round the rope (runners/route.py): straight where that passes over no rope, else
round it and clear of it, and no way where the rope closes the place off."""

from __future__ import annotations

import numpy as np
from knotasp.runners.route import Table

from knotasp.polyline import Polyline, distance_to_segment


def table(points: np.ndarray, clearance: float = 0.02) -> Table:
    rope = Polyline(points)
    return Table(rope, np.zeros(len(points), dtype=bool), np.zeros(2), 0.25, clearance, 0.015)


def bar(half: float = 0.1) -> np.ndarray:
    """A straight rope along x from -half to half m."""
    return np.column_stack([np.linspace(-half, half, 41), np.zeros(41)])


def test_a_straight_way_that_passes_over_no_rope_is_kept() -> None:
    start, goal = np.array([-0.1, -0.05]), np.array([0.1, -0.08])
    assert table(bar()).way(start, goal) == [goal]


def test_a_way_across_the_rope_goes_round_its_end_clear_of_it() -> None:
    rope = bar()
    start, goal = np.array([0.02, -0.05]), np.array([0.0, 0.05])
    way = table(rope).way(start, goal)
    assert way is not None and np.allclose(way[-1], goal)
    legs = list(zip([start, *way], way))
    assert all(Polyline(rope).segment_hits(a, b, np.zeros(len(rope), dtype=bool)) == 0 for a, b in legs)
    assert min(float(distance_to_segment(rope, a, b).min()) for a, b in legs[1:-1]) >= 0.02 - 1e-9
    assert max(abs(q[0]) for q in way) > 0.1  # round one of the rope's ends


def test_there_is_no_way_into_a_ring_of_rope() -> None:
    angle = np.linspace(0.0, 2 * np.pi, 120)
    ring = 0.08 * np.column_stack([np.cos(angle), np.sin(angle)])
    assert table(ring).way(np.array([0.0, -0.15]), np.array([0.0, 0.0])) is None
