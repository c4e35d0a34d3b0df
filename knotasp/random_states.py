"""Random realizable crossing states made from random plane curves.

A smooth random curve is drawn through random control points; its
self-intersections become crossings with a random upper strand, and each sign
is read off the geometry. Cutting the curve where exactly ``n`` crossings are
complete gives a state with ``n`` crossings that is realizable by
construction (the curve is its drawing).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from knotasp.notation import Passage, State


@dataclass(frozen=True)
class CurveState:
    state: State
    points: np.ndarray  # (m, 2) polyline from E_l to E_r


def smooth_curve(control: np.ndarray, samples_per_span: int = 24) -> np.ndarray:
    """Catmull-Rom spline through the control points."""
    padded = np.vstack([2 * control[0] - control[1], control, 2 * control[-1] - control[-2]])
    u = np.linspace(0.0, 1.0, samples_per_span, endpoint=False)[:, None]
    pieces = []
    for i in range(1, len(padded) - 2):
        p0, p1, p2, p3 = padded[i - 1 : i + 3]
        pieces.append(
            0.5
            * (2 * p1 + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2 + (-p0 + 3 * p1 - 3 * p2 + p3) * u**3)
        )
    pieces.append(control[-1][None, :])
    return np.vstack(pieces)


def self_intersections(points: np.ndarray) -> list[tuple[float, float, float]]:
    """Parameters (in segment units) of every proper self-intersection: (s, t, cross)."""
    a, b = points[:-1], points[1:]
    d = b - a
    found = []
    for i in range(len(a) - 2):
        j = np.arange(i + 2, len(a))
        e = d[j]
        denom = d[i, 0] * e[:, 1] - d[i, 1] * e[:, 0]
        ok = np.abs(denom) > 1e-12
        w = a[j] - a[i]
        s = np.where(ok, (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / np.where(ok, denom, 1), -1)
        t = np.where(ok, (w[:, 0] * d[i, 1] - w[:, 1] * d[i, 0]) / np.where(ok, denom, 1), -1)
        hit = ok & (s >= 0) & (s < 1) & (t >= 0) & (t < 1)
        for k in np.nonzero(hit)[0]:
            found.append((i + s[k], j[k] + t[k], float(denom[k])))
    return found


def state_of_curve(points: np.ndarray, upper_first: list[bool]) -> State:
    """The crossing state of a plane curve, given which passage of each crossing is upper.

    ``upper_first[k]`` says whether the earlier passage of the k-th intersection
    (in order of its earlier parameter) is the upper one.
    """
    hits = sorted(self_intersections(points))
    events = []
    for k, (s, t, cross_early_late) in enumerate(hits):
        # cross(d_early, d_late) > 0; the sign is cross(d_upper, d_lower).
        sign = 1 if (cross_early_late > 0) == upper_first[k] else -1
        early, late = ("u", "l") if upper_first[k] else ("l", "u")
        events += [(s, k, early, sign), (t, k, late, sign)]
    events.sort()
    labels: dict[int, int] = {}
    passages = []
    for _, k, part, sign in events:
        labels.setdefault(k, len(labels) + 1)
        passages.append(Passage(labels[k], part, sign))
    return State(tuple(passages))


def random_curve_state(n: int, rng: np.random.Generator, max_tries: int = 1000) -> CurveState:
    """A random realizable state with exactly ``n`` crossings and a curve drawing it."""
    for _ in range(max_tries):
        control = rng.uniform(0.0, 1.0, size=(3 + n // 2 + int(rng.integers(0, 4)), 2))
        points = smooth_curve(control)
        hits = self_intersections(points)
        if len(hits) < n:
            continue
        # Cut just after the n-th crossing to be completed.
        ends = sorted(t for _, t, _ in hits)
        cut_at = ends[n - 1] + (ends[n] - ends[n - 1]) / 2 if len(ends) > n else len(points) - 1
        cut = int(np.floor(cut_at))
        frac = cut_at - cut
        if cut + 1 < len(points):
            points = np.vstack([points[: cut + 1], points[cut] + frac * (points[cut + 1] - points[cut])])
        hits = self_intersections(points)
        if len(hits) != n:
            continue
        state = state_of_curve(points, list(rng.random(n) < 0.5))
        return CurveState(state, points)
    raise RuntimeError(f"no curve with {n} crossings after {max_tries} tries")


def random_state(n: int, seed: int) -> State:
    return random_curve_state(n, np.random.default_rng(seed)).state
