"""A carry's way on the table round the rope: the held end, lifted only a little, drags the rope it
trails behind it, so a way that passes over other rope lays the end over it (a crossing no step
planned). The way is a shortest path over a grid of table points clear of the rope, pulled taut."""

from __future__ import annotations

import heapq
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from knotasp.polyline import Polyline, distance_to_segment

NEIGHBOURS = [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)]


@dataclass(frozen=True)
class Table:
    """The rope seen on the table, and the square of it a carry may use."""

    rope: Polyline
    moving: np.ndarray  # (k,) bool over the rope's points: the held end's own piece, not in the way
    centre: np.ndarray  # (2,) m: the middle of the square
    half: float  # m: half its side
    clearance: float  # m a way keeps from rope that is in the way
    spacing: float  # m between the grid's points

    @cached_property
    def still(self) -> np.ndarray:
        """The points of the rope in the way."""
        return self.rope.points[~self.moving]

    def clear(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the segment a-b keeps ``clearance`` from every point of rope in the way."""
        return not len(self.still) or float(distance_to_segment(self.still, a, b).min()) >= self.clearance

    def way(self, start: np.ndarray, goal: np.ndarray) -> list[np.ndarray] | None:
        """Waypoints (table xy, the last is ``goal``) from ``start`` to ``goal`` that pass over no
        rope in the way: straight if that does, else round it, ``clearance`` off and inside the
        square; None if there is no such way."""
        if not self.rope.segment_hits(start, goal, self.moving):
            return [goal]  # a straight way that passes over no rope is kept as it is
        nodes = self._grid()
        free = self._free(nodes)
        begin, end = self._nearest_clear(nodes, free, start), self._nearest_clear(nodes, free, goal)
        if begin is None or end is None:
            return None
        came = self._search(nodes.shape[:2], free, begin, end)
        if came is None:
            return None
        cells = [end]
        while cells[-1] != begin:
            cells.append(came[cells[-1]])
        points = [start, *(nodes[c] for c in reversed(cells)), goal]
        return self._taut(points)

    def _grid(self) -> np.ndarray:
        ticks = np.arange(-self.half, self.half + 1e-9, self.spacing)
        x, y = np.meshgrid(self.centre[0] + ticks, self.centre[1] + ticks, indexing="ij")
        return np.stack([x, y], axis=-1)

    def _free(self, nodes: np.ndarray) -> np.ndarray:
        """Which grid points keep ``clearance`` from the rope in the way."""
        if not len(self.still):
            return np.ones(nodes.shape[:2], dtype=bool)
        flat = nodes.reshape(-1, 2)
        nearest = np.min(np.linalg.norm(flat[:, None, :] - self.still[None, :, :], axis=2), axis=1)
        return (nearest >= self.clearance).reshape(nodes.shape[:2])

    def _nearest_clear(self, nodes: np.ndarray, free: np.ndarray, xy: np.ndarray) -> tuple[int, int] | None:
        """The free grid point nearest ``xy`` that a segment passing over no rope reaches (``xy``
        itself, the held point or a place beside a strand, may lie closer to rope than the clearance)."""
        distance = np.linalg.norm(nodes - xy, axis=2)
        for flat in np.argsort(distance, axis=None)[:25]:
            cell = np.unravel_index(flat, distance.shape)
            if free[cell] and not self.rope.segment_hits(xy, nodes[cell], self.moving):
                return int(cell[0]), int(cell[1])
        return None

    def _search(self, shape: tuple[int, int], free: np.ndarray, begin: tuple[int, int],
                end: tuple[int, int]) -> dict[tuple[int, int], tuple[int, int]] | None:  # fmt: skip
        """Dijkstra over the free grid points, 8-connected (a step between two points each
        ``clearance`` from rope cannot pass over it while the spacing is under twice that)."""
        best, came, queue = {begin: 0.0}, {}, [(0.0, begin)]
        while queue:
            cost, cell = heapq.heappop(queue)
            if cell == end:
                return came
            if cost > best[cell]:
                continue
            for di, dj in NEIGHBOURS:
                nxt = (cell[0] + di, cell[1] + dj)
                if not (0 <= nxt[0] < shape[0] and 0 <= nxt[1] < shape[1]) or not free[nxt]:
                    continue
                step = cost + float(np.hypot(di, dj))
                if step < best.get(nxt, np.inf):
                    best[nxt], came[nxt] = step, cell
                    heapq.heappush(queue, (step, nxt))
        return None

    def _taut(self, points: list[np.ndarray]) -> list[np.ndarray]:
        """The way through ``points`` with every corner dropped that a clear segment cuts."""
        out, k = [], 0
        while k < len(points) - 1:
            far = next(j for j in range(len(points) - 1, k, -1) if j == k + 1 or self.clear(points[k], points[j]))
            out.append(points[far])
            k = far
        return out
