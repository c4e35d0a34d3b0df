"""Drawings of crossing states: verified crossing sequence, labels, clearance, angles."""

from __future__ import annotations

import numpy as np
import pytest

from knotasp.drawing import (
    Drawing,
    DrawingError,
    crossing_heights,
    draw_curve,
    draw_png,
    resample,
    rope_length_for,
)
from knotasp.examples import resolve_state
from knotasp.notation import State
from knotasp.random_states import random_curve_state, self_intersections, state_of_curve

PAPER = ["fig1", "overhand", "fig7", "bowknot"]
RANDOM = [(seed, 1 + seed % 8) for seed in range(30)]


def drawn_state(drawing: Drawing) -> State:
    """The state of the polyline, its upper strands read from ``drawing.crossings``."""
    hits = sorted(self_intersections(drawing.points))
    upper_first = []
    for s, t, _ in hits:
        crossing = min(drawing.crossings, key=lambda c: abs(min(c.upper_at, c.lower_at) - s))
        assert abs(max(crossing.upper_at, crossing.lower_at) - t) < 1e-6
        upper_first.append(crossing.upper_at < crossing.lower_at)
    return state_of_curve(drawing.points, upper_first)


def crossing_angles(drawing: Drawing) -> list[float]:
    """Angle (degrees, 0..90) between the two strands at every crossing."""
    p = drawing.points
    out = []
    for c in drawing.crossings:
        a, b = p[int(c.upper_at) + 1] - p[int(c.upper_at)], p[int(c.lower_at) + 1] - p[int(c.lower_at)]
        sine = abs(a[0] * b[1] - a[1] * b[0]) / (np.linalg.norm(a) * np.linalg.norm(b))
        out.append(float(np.degrees(np.arcsin(min(sine, 1.0)))))
    return out


def check(drawing: Drawing, state: State, length: float = 0.8, radius: float = 0.003) -> None:
    assert drawn_state(drawing) == state.relabelled()
    # Labels: crossings in order of first passage carry the state's labels in that order.
    firsts = sorted(drawing.crossings, key=lambda c: min(c.upper_at, c.lower_at))
    assert tuple(c.label for c in firsts) == state.crossings
    assert all(c.sign == state.sign(c.label) for c in drawing.crossings)
    assert drawing.arc[-1] == pytest.approx(length, rel=1e-6)
    assert drawing.clearance >= 2 * radius
    assert min(crossing_angles(drawing), default=90.0) >= 30.0
    # Lifting by ``heights`` puts the upper strand above the lower one at every crossing.
    z = drawing.heights(2 * radius)
    index = np.arange(len(z))
    for c in drawing.crossings:
        assert np.interp(c.upper_at, index, z) > np.interp(c.lower_at, index, z)


@pytest.mark.parametrize("name", PAPER)
def test_paper_states(name: str) -> None:
    state = resolve_state(name)
    length = rope_length_for(state.size)  # 0.8 m, and 1.43 m for the 11 crossings of the bowknot
    check(draw_curve(state, length=length), state, length=length)


@pytest.mark.parametrize(("seed", "n"), RANDOM)
def test_random_states(seed: int, n: int) -> None:
    state = random_curve_state(n, np.random.default_rng(seed)).state
    check(draw_curve(state), state)


def test_labels_survive_renumbering() -> None:
    state = State(tuple(p.__class__(p.label * 10, p.part, p.sign) for p in resolve_state("overhand").passages))
    drawing = draw_curve(state)
    assert {c.label for c in drawing.crossings} == {10, 20, 30}
    check(drawing, state)


def test_empty_state_is_a_straight_rope() -> None:
    drawing = draw_curve(resolve_state("E_l-E_r"))
    assert drawing.crossings == ()
    assert drawing.arc[-1] == pytest.approx(0.8)


def test_too_short_a_rope_is_refused() -> None:
    with pytest.raises(DrawingError, match="longer rope"):
        draw_curve(resolve_state("bowknot"), length=0.3)


def test_png(tmp_path) -> None:
    path = tmp_path / "fig1.png"
    draw_png(resolve_state("fig1"), path, title="fig1")
    assert path.stat().st_size > 10_000


def test_rope_length_grows_with_crossings() -> None:
    # 0.8 m for the paper's small states, more for crowded ones, 1.43 m for the bowknot.
    assert rope_length_for(3) == rope_length_for(5) == pytest.approx(0.8)
    lengths = [rope_length_for(n) for n in range(5, 12)]
    assert lengths == sorted(lengths)
    assert rope_length_for(8) == pytest.approx(1.25) and rope_length_for(11) == pytest.approx(1.43)


def _height_at(z: np.ndarray, parameter: float) -> float:
    i = min(int(np.floor(parameter)), len(z) - 2)
    return float(z[i] + (parameter - i) * (z[i + 1] - z[i]))


@pytest.mark.parametrize("name", ["overhand", "fig1"])
def test_crossing_heights_lift_every_crossing_between_vertices(name: str) -> None:
    # A rope of 1 cm straight edges: the upper edge must clear the lower one where they cross,
    # wherever along the edges that is (the drawing's own lift, at its crossing points only, did not).
    drawing = draw_curve(resolve_state(name))
    xy = resample(drawing.points, 81)
    guide = np.interp(np.linspace(0.0, drawing.arc[-1], 81), drawing.arc, drawing.heights(0.0066, width=0.025))
    step = 0.0066 * 0.4
    z, short = crossing_heights(xy, guide, lift=0.0066, step=step)
    assert short == pytest.approx(0.0, abs=1e-9)
    hits = self_intersections(xy)
    assert len(hits) == resolve_state(name).size
    for s, t, _ in hits:
        upper, lower = (s, t) if _height_at(guide, s) > _height_at(guide, t) else (t, s)
        assert _height_at(z, upper) - _height_at(z, lower) >= 0.0066 - 1e-9
    assert np.abs(np.diff(z)).max() <= step + 1e-9
    assert z[:2].tolist() == [0.0, 0.0] and z.min() >= 0.0  # the clamped edge lies on the table


def test_crossing_heights_report_a_crossing_they_cannot_lift() -> None:
    # The clamped first edge (held on the table) is meant to pass over a later strand: no lift
    # is possible there, and that is reported rather than hidden.
    xy = np.array([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0], [0.02, 0.01], [0.005, 0.01], [0.005, -0.01]])
    guide = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])  # the first edge is the upper strand
    z, short = crossing_heights(xy, guide, lift=0.0066, step=0.0026)
    assert short == pytest.approx(0.0066)
    assert z.max() == pytest.approx(0.0)  # nothing is raised for nothing


def test_polyline_measures_and_meets_lines() -> None:
    """The one polyline type: arc length, point and tangent at an arc length, ray and segment hits."""
    from knotasp.polyline import Polyline, self_crossings

    square = Polyline(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    assert square.length == pytest.approx(3.0)
    assert np.allclose(square.point(1.5), [1.0, 0.5]) and np.allclose(square.point(9.0), [0.0, 1.0])
    assert np.allclose(square.tangent(1.5, 0.1), [0.0, 1.0])
    everywhere = np.ones(4, dtype=bool)
    assert square.ray_hit(np.array([0.5, 0.5]), np.array([1.0, 0.0]), everywhere, 0.0) == pytest.approx(1.5)
    assert square.ray_hit(np.array([0.5, 0.5]), np.array([0.0, -1.0]), ~everywhere, 0.0) is None
    assert square.segment_hits(np.array([0.5, -1.0]), np.array([0.5, 2.0]), ~everywhere) == 2
    loop = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, -1.0]])
    ((s, t, _),) = self_crossings(loop)
    assert s == pytest.approx(0.5) and t == pytest.approx(3.5)


def test_self_crossings_finds_what_comparing_every_pair_of_pieces_finds() -> None:
    """The sweep over bounding boxes drops no crossing, also where pieces touch or run collinear
    (coordinates on a grid): the same hits, in the same order, as the test on all pairs."""
    from knotasp.polyline import self_crossings

    def every_pair(points: np.ndarray) -> list[tuple[float, float, float]]:
        a, d = points[:-1], np.diff(points, axis=0)
        found = []
        for i in range(len(a)):
            for j in range(i + 2, len(a)):
                denom = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
                if abs(denom) <= 1e-9 * np.linalg.norm(d[i]) * np.linalg.norm(d[j]):
                    continue
                w = a[j] - a[i]
                s = (w[0] * d[j, 1] - w[1] * d[j, 0]) / denom
                t = (w[0] * d[i, 1] - w[1] * d[i, 0]) / denom
                if 0 <= s < 1 and 0 <= t < 1:
                    found.append((i + s, j + t, float(denom)))
        return found

    rng = np.random.default_rng(0)
    for n in (3, 10, 60):
        for grid in (None, 0.5):
            walk = np.cumsum(rng.normal(size=(n, 2)), axis=0)
            points = walk if grid is None else np.round(walk / grid) * grid
            expected, found = every_pair(points), self_crossings(points)
            assert len(found) == len(expected)
            assert all(f == pytest.approx(e) for f, e in zip(found, expected))
            assert n < 60 or expected  # the long walks do cross
