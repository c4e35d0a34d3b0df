"""A polyline in the plane: arc length, point and tangent at an arc length, intersections.

Written once for the drawing, the runner's view of the rope and the moves made on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

PARALLEL = 1e-12  # |cross product| below which a line and a piece count as parallel
BOX_SLACK = 1e-9  # m by which pieces' bounding boxes are widened before they are compared


def arc_length(points: np.ndarray) -> np.ndarray:
    """Arc length from the first point at every point of the polyline ``points``."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def resample(points: np.ndarray, count: int) -> np.ndarray:
    """``count`` points evenly spaced by arc length along the polyline."""
    arc = arc_length(points)
    targets = np.linspace(0.0, arc[-1], count)
    return np.column_stack([np.interp(targets, arc, column) for column in points.T])


def self_crossings(points: np.ndarray) -> list[tuple[float, float, float]]:
    """Every crossing of two non-adjacent pieces as (parameter on the earlier piece, parameter on
    the later one, in index units, and the cross product of their directions)."""
    a, d = points[:-1], np.diff(points, axis=0)
    i, j = _overlapping_pieces(points)
    denom = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
    # Relative, not absolute, parallelism test: the first drawings have tiny segments.
    ok = np.abs(denom) > 1e-9 * np.linalg.norm(d[i], axis=1) * np.linalg.norm(d[j], axis=1)
    safe = np.where(ok, denom, 1.0)
    w = a[j] - a[i]
    s = (w[:, 0] * d[j, 1] - w[:, 1] * d[j, 0]) / safe
    t = (w[:, 0] * d[i, 1] - w[:, 1] * d[i, 0]) / safe
    hit = np.nonzero(ok & (s >= 0) & (s < 1) & (t >= 0) & (t < 1))[0]
    return [(i[k] + s[k], j[k] + t[k], float(denom[k])) for k in hit]


def _overlapping_pieces(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``i < j - 1`` of pieces whose bounding boxes overlap, in ``np.triu_indices``
    order: only these can cross.  A sweep over the boxes sorted by their left edge finds them
    without comparing all pairs; the boxes are widened by a hair so that rounding cannot drop a
    crossing at a piece's end."""
    low = np.minimum(points[:-1], points[1:]) - BOX_SLACK
    high = np.maximum(points[:-1], points[1:]) + BOX_SLACK
    order = np.argsort(low[:, 0], kind="stable")
    count = len(order)
    # Sorted piece k overlaps in x every later sorted piece up to ``last[k]`` (exclusive).
    last = np.searchsorted(low[order, 0], high[order, 0], side="right")
    later = np.maximum(last - np.arange(count) - 1, 0)
    one = np.repeat(np.arange(count), later)
    other = one + 1 + np.arange(len(one)) - np.repeat(np.cumsum(later) - later, later)
    i, j = np.minimum(order[one], order[other]), np.maximum(order[one], order[other])
    keep = (j - i >= 2) & (low[i, 1] <= high[j, 1]) & (low[j, 1] <= high[i, 1])
    i, j = i[keep], j[keep]
    first = np.lexsort((j, i))
    return i[first], j[first]


def turned(v: np.ndarray, angle: float) -> np.ndarray:
    """Plane vectors ``v`` (one, or rows of them) turned by ``angle`` rad anticlockwise."""
    c, s = np.cos(angle), np.sin(angle)
    return np.asarray(v) @ np.array([[c, s], [-s, c]])


def bearing(v: np.ndarray) -> float:
    """Angle (rad, anticlockwise from +x) of the plane vector ``v``."""
    return float(np.arctan2(v[1], v[0]))


def unit(angle: float) -> np.ndarray:
    """The plane unit vector at ``angle`` rad anticlockwise from +x."""
    return np.array([np.cos(angle), np.sin(angle)])


def distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance in the plane of each of ``points`` (rows) to the segment from ``a`` to ``b``."""
    d = b - a
    t = np.clip((points - a) @ d / max(float(d @ d), 1e-18), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * d), axis=1)


def perpendicular(v: np.ndarray) -> np.ndarray:
    """``v`` turned a quarter turn anticlockwise."""
    return np.array([-v[1], v[0]])


@dataclass(frozen=True, eq=False)
class Polyline:
    """Points in the plane joined by straight pieces, measured by arc length from the first."""

    points: np.ndarray  # (k, 2), m

    @cached_property
    def arc(self) -> np.ndarray:
        """Arc length at every point."""
        return arc_length(self.points)

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    def point(self, s: float) -> np.ndarray:
        """The point at arc length ``s`` (clipped to the polyline)."""
        s = float(np.clip(s, 0.0, self.length))
        return np.array([np.interp(s, self.arc, self.points[:, 0]), np.interp(s, self.arc, self.points[:, 1])])

    def tangent(self, s: float, reach: float) -> np.ndarray:
        """Unit tangent at arc ``s`` by a central difference over ``reach`` either side (over the
        last 2 ``reach`` near an end)."""
        s = float(np.clip(s, reach, max(self.length - reach, reach)))
        d = self.point(s + reach) - self.point(s - reach)
        return d / (np.linalg.norm(d) + 1e-12)

    def line_crossings(self, a: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where the line a + t d crosses each piece: ``t`` along d, ``r`` along the piece (0 to 1
        inside it), and whether the two are not parallel."""
        p, e = self.points[:-1], np.diff(self.points, axis=0)
        denominator = d[0] * e[:, 1] - d[1] * e[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((p[:, 0] - a[0]) * e[:, 1] - (p[:, 1] - a[1]) * e[:, 0]) / denominator
            r = ((p[:, 0] - a[0]) * d[1] - (p[:, 1] - a[1]) * d[0]) / denominator
        return t, r, np.abs(denominator) > PARALLEL

    def ray_hit(self, a: np.ndarray, d: np.ndarray, allowed: np.ndarray, start: float) -> float | None:
        """Arc length of the first piece, among those starting at an ``allowed`` point, that the
        ray from ``a`` along ``d`` crosses further than ``start`` (in lengths of d); None if none."""
        t, r, valid = self.line_crossings(a, d)
        hit = valid & (t > start) & (r >= 0) & (r < 1) & allowed[:-1]
        if not hit.any():
            return None
        k = int(np.flatnonzero(hit)[np.argmin(t[hit])])
        return float(self.arc[k] + r[k] * (self.arc[k + 1] - self.arc[k]))

    def segment_hits(self, a: np.ndarray, b: np.ndarray, skip: np.ndarray) -> int:
        """How many pieces (not those starting at a ``skip`` point) the segment a-b crosses."""
        t, r, valid = self.line_crossings(a, b - a)
        return int((valid & (t >= 0) & (t <= 1) & (r >= 0) & (r < 1) & ~skip[:-1]).sum())
