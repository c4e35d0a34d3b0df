"""A smooth plane drawing of any realizable crossing state, sized for a real rope.

Method: the planar map with two degree-2 vertices on every segment (so kinks and
double segments become a simple graph) is turned into a networkx
``PlanarEmbedding`` straight from our rotation system, drawn with straight lines
(Chrobak-Payne, ``combinatorial_embedding_to_pos``), then the walk through it is
resampled densely and relaxed: strands that are not joined at a crossing repel
each other, a Laplacian term smooths, and the curve is rescaled to the rope
length after every step. Each step is checked against the state and undone (with
a smaller step) if it would change the crossing sequence, so the result is
verified by construction and once more at the end.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import networkx as nx
import numpy as np
from networkx.algorithms.planar_drawing import triangulate_embedding

from knotasp.notation import Passage, State
from knotasp.planar import PlanarMap
from knotasp.polyline import Polyline, arc_length, resample, self_crossings
from knotasp.random_states import self_intersections, state_of_curve

TAIL_PULL = 3.0  # weight of the force that lengthens short tails (see Relaxer.tails)


class DrawingError(RuntimeError):
    """No drawing with the required clearance was found."""


@dataclass(frozen=True)
class Crossing:
    """A crossing of the drawing, with the polyline parameters (index units) of its passages."""

    label: int
    position: np.ndarray  # (2,) metres
    upper_at: float  # parameter of the upper passage along ``points``
    lower_at: float
    sign: int


@dataclass(frozen=True)
class Drawing:
    state: State  # as requested (original labels)
    points: np.ndarray  # (m, 2) metres, centred on the origin, from E_l to E_r
    crossings: tuple[Crossing, ...]
    radius: float
    clearance: float  # smallest distance between strands away from crossings, or between passages along it

    @property
    def arc(self) -> np.ndarray:
        """Arc length (metres) from E_l at every point."""
        return Polyline(self.points).arc

    def arc_at(self, parameter: float) -> float:
        """Arc length at a polyline parameter (index units)."""
        return float(np.interp(parameter, np.arange(len(self.points)), self.arc))

    @property
    def upper(self) -> np.ndarray:
        """Points on the lifted part of an upper strand (see :meth:`heights`)."""
        return self.heights(1.0) > 0.0

    def heights(self, lift: float, width: float | None = None) -> np.ndarray:
        """Height of each point: ``lift`` at every upper passage, 0 at every lower one,
        ramping linearly over ``width`` (arc length, metres; default three rope diameters)
        or less where passages are closer along the rope, so every crossing keeps its
        upper strand higher even when crossings crowd."""
        width = width if width is not None else 6.0 * self.radius
        marks = sorted(
            [(self.arc_at(c.upper_at), lift) for c in self.crossings]
            + [(self.arc_at(c.lower_at), 0.0) for c in self.crossings]
        )
        arcs, values = [], []
        for i, (at, value) in enumerate(marks):
            before = marks[i - 1][0] if i else -np.inf
            after = marks[i + 1][0] if i + 1 < len(marks) else np.inf
            if value > 0 and at - width > before:
                arcs.append(at - width)
                values.append(0.0)
            arcs.append(at)
            values.append(value)
            if value > 0 and at + width < after:
                arcs.append(at + width)
                values.append(0.0)
        if not arcs:
            return np.zeros(len(self.points))
        return np.interp(self.arc, arcs, values, left=0.0, right=0.0)


def crossing_heights(
    xy: np.ndarray, guide: np.ndarray, lift: float, step: float, pinned: int = 2
) -> tuple[np.ndarray, float]:
    """Heights of the vertices of a polyline (a rope's vertices, ``xy`` (n, 2)) that lift every
    upper strand by at least ``lift`` over the lower one *where they cross*, change by at most
    ``step`` from one vertex to the next and are as low as possible (0 = on the table; the
    first ``pinned`` vertices stay there: the clamp holds them). ``guide`` (n,) says which
    strand is upper at each crossing: the one higher there.

    A rope edge is straight, so at a crossing the heights of the two vertices of each edge
    count, interpolated; lifting only the drawn curve's crossing point (``Drawing.heights``)
    leaves an edge that crosses off its middle short of the lift, and the rope starts with
    its strands inside each other. Solved as a linear programme in which a steeper step
    (near the clamp, or between crowded crossings) costs more than lifting, and a shortfall
    of lift far more; returns the heights and the largest shortfall (0: every crossing has
    its lift).
    """
    from scipy.optimize import linprog  # the sim extra (like networkx above)

    n = len(xy)
    hits = self_intersections(xy)
    if not hits or lift <= 0:
        return np.zeros(n), 0.0
    k, e = len(hits), n - 1
    # Variables: n heights, k shortfalls of lift, e steepenings of a step (all >= 0).
    width = n + k + e
    rows = []
    for c, (s, t, _) in enumerate(hits):
        z_s, z_t = _interpolation_row(n, s), _interpolation_row(n, t)
        up, low = (z_s, z_t) if np.dot(z_s, guide) > np.dot(z_t, guide) else (z_t, z_s)
        row = np.zeros(width)
        row[:n] = low - up  # z_low - z_up - shortfall <= -lift
        row[n + c] = -1.0
        rows.append(row)
    i = np.arange(e)
    slope = np.zeros((2 * e, width))
    slope[i, i], slope[i, i + 1], slope[i, n + k + i] = 1.0, -1.0, -1.0  # z_i - z_i+1 - steep_i <= step
    slope[e + i, i], slope[e + i, i + 1], slope[e + i, n + k + i] = -1.0, 1.0, -1.0
    a_ub = np.vstack([np.array(rows), slope])
    b_ub = np.concatenate([np.full(k, -lift), np.full(2 * e, step)])
    cost = np.concatenate([np.ones(n), np.full(k, 100.0 * n), np.full(e, 3.0 * n)])
    bounds = [(0.0, 0.0)] * min(pinned, n) + [(0.0, None)] * (width - min(pinned, n))
    result = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if not result.success:
        raise DrawingError(f"no rope heights for the crossings: {result.message}")
    return np.clip(result.x[:n], 0.0, None), float(result.x[n : n + k].max())


def _interpolation_row(n: int, parameter: float) -> np.ndarray:
    """Weights of the vertices whose linear interpolation is the polyline at ``parameter``."""
    i = min(int(np.floor(parameter)), n - 2)
    row = np.zeros(n)
    row[i], row[i + 1] = 1.0 - (parameter - i), parameter - i
    return row


# --- combinatorial drawing -------------------------------------------------------------


def _node(pmap: PlanarMap, dart: tuple[int, int]) -> object:
    """Graph node at the far side of the half-edge leaving along ``dart``."""
    k, direction = dart
    return ("s", k, 0) if direction > 0 else ("s", k, 1)


def _vertex_node(pmap: PlanarMap, position: int) -> object:
    vertex = pmap.vertex(position)
    return vertex if isinstance(vertex, str) else ("c", vertex)


def planar_embedding(state: State) -> nx.PlanarEmbedding:
    """The subdivided planar map as a networkx embedding with OUR rotation system."""
    pmap = PlanarMap(state)
    emb = nx.PlanarEmbedding()
    for k in range(pmap.segments):
        tail, head = _vertex_node(pmap, k - 1), _vertex_node(pmap, k)
        first, second = ("s", k, 0), ("s", k, 1)
        emb.add_half_edge(first, tail)
        emb.add_half_edge(first, second, cw=tail)
        emb.add_half_edge(second, first)
        emb.add_half_edge(second, head, cw=first)
    emb.add_half_edge("E_l", ("s", 0, 0))
    emb.add_half_edge("E_r", ("s", pmap.segments - 1, 1))
    done: set[object] = set()
    for dart in pmap.rotation:
        centre = _vertex_node(pmap, dart[0] - 1 if dart[1] > 0 else dart[0])
        if centre in done or isinstance(centre, str):
            continue
        done.add(centre)
        ring = [dart]
        while pmap.rotation[ring[-1]] != dart:
            ring.append(pmap.rotation[ring[-1]])
        emb.add_half_edge(centre, _node(pmap, ring[0]))
        for previous, current in zip(ring, ring[1:]):
            # cw=previous puts ``current`` next counter-clockwise after ``previous``.
            emb.add_half_edge(centre, _node(pmap, current), cw=_node(pmap, previous))
    emb.check_structure()
    return emb


def walk_nodes(state: State) -> list[object]:
    """Graph nodes in the order the rope passes them, E_l to E_r."""
    pmap = PlanarMap(state)
    nodes: list[object] = ["E_l"]
    for k in range(pmap.segments):
        nodes += [("s", k, 0), ("s", k, 1), _vertex_node(pmap, k)]
    return nodes


def _proper_crossings(points: np.ndarray, edges: np.ndarray) -> bool:
    """Whether two edges without a common vertex cross (a straight-line drawing lost planarity)."""
    i, j = np.triu_indices(len(edges), k=1)
    apart = ~(np.isin(edges[i], edges[j]).any(axis=1))
    i, j = i[apart], j[apart]
    a, b = points[edges[i, 0]], points[edges[i, 1]]
    c, d = points[edges[j, 0]], points[edges[j, 1]]

    def side(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    return bool(np.any((side(a, b, c) * side(a, b, d) < 0) & (side(c, d, a) * side(c, d, b) < 0)))


def _vertex_edge_gaps(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Distance from every vertex to every edge (inf for the edges at that vertex)."""
    a, b = points[edges[:, 0]], points[edges[:, 1]]
    ab = b - a
    rel = points[:, None, :] - a[None, :, :]
    t = np.clip((rel * ab[None]).sum(axis=2) / ((ab * ab).sum(axis=1)[None] + 1e-12), 0.0, 1.0)
    dist = np.linalg.norm(rel - t[..., None] * ab[None], axis=2)
    vertex = np.arange(len(points))[:, None]
    incident = (edges[None, :, 0] == vertex) | (edges[None, :, 1] == vertex)
    return np.where(incident, np.inf, dist)


def _windings(points: np.ndarray, rings: np.ndarray) -> tuple[np.ndarray, float]:
    """For each vertex ``rings[:, 0]``, how often its neighbours ``rings[:, 1:]`` (in embedding
    order) wind around it, and the smallest angle between two of its edges: edges that
    sweep past each other change the winding, edges that fold onto each other close the angle."""
    arms = points[rings[:, 1:]] - points[rings[:, :1]]
    angle = np.arctan2(arms[..., 1], arms[..., 0])
    gaps = np.mod(np.roll(angle, -1, axis=1) - angle, 2.0 * np.pi)
    gaps = np.minimum(gaps, 2.0 * np.pi - gaps)
    return np.round(np.mod(np.roll(angle, -1, axis=1) - angle, 2.0 * np.pi).sum(axis=1) / (2.0 * np.pi)), float(
        gaps.min()
    )


def _keeps_rotation(points: np.ndarray, rings: list[np.ndarray], windings: list[np.ndarray], least: float) -> bool:
    for ring, winding in zip(rings, windings):
        turns, smallest = _windings(points, ring)
        if np.any(turns != winding) or smallest < least:
            return False
    return True


def relax_graph(points: np.ndarray, edges: np.ndarray, rings: list[np.ndarray], iterations: int = 400) -> np.ndarray:
    """Fruchterman-Reingold on a planar straight-line drawing, undoing any step that makes
    two edges cross or changes the order of the edges around a crossing vertex; such a
    motion keeps the rotation system, hence the crossing state, while the very uneven
    Chrobak-Payne grid drawing evens out."""
    points = (points - points.mean(axis=0)) / np.ptp(points, axis=0).max()
    windings = [_windings(points, ring)[0] for ring in rings]
    # Grid drawings start with thin angles: only forbid closing them further.
    least = min(np.radians(10.0), 0.5 * min(_windings(points, ring)[1] for ring in rings))
    # ... and keep vertices off the edges they are not on (else corner cutting could touch them).
    nearest = min(0.02, 0.5 * _vertex_edge_gaps(points, edges).min())
    k = 1.0 / np.sqrt(len(points))
    size = 0.05
    for _ in range(iterations):
        delta = points[:, None, :] - points[None, :, :]
        dist = np.linalg.norm(delta, axis=2) + np.eye(len(points))
        force = (k * k / dist**2)[:, :, None] * delta
        force = force.sum(axis=1)
        pull = points[edges[:, 1]] - points[edges[:, 0]]
        spring = np.linalg.norm(pull, axis=1, keepdims=True) * pull / k
        np.add.at(force, edges[:, 0], spring)
        np.add.at(force, edges[:, 1], -spring)
        step = force / (np.linalg.norm(force, axis=1, keepdims=True) + 1e-12)
        step *= np.minimum(np.linalg.norm(force, axis=1, keepdims=True), size)
        trial = points + step
        if (
            _proper_crossings(trial, edges)
            or not _keeps_rotation(trial, rings, windings, least)
            or _vertex_edge_gaps(trial, edges).min() < nearest
        ):
            size *= 0.5
            continue
        points, size = trial, min(size * 1.2, 0.05)
    return points


def tutte_positions(emb: nx.PlanarEmbedding, mirror: bool) -> dict[object, np.ndarray]:
    """Barycentric (Tutte) drawing: the biggest face on a circle, every other vertex at the
    mean of its neighbours in the internally triangulated embedding (planar by Floater's
    theorem). ``mirror`` walks the circle the other way round."""
    tri, outer = triangulate_embedding(emb, fully_triangulate=False)
    nodes = list(tri.nodes)
    number = {node: i for i, node in enumerate(nodes)}
    angles = np.linspace(0.0, 2.0 * np.pi, len(outer), endpoint=False) * (-1.0 if mirror else 1.0)
    fixed = {number[node]: (np.cos(a), np.sin(a)) for node, a in zip(outer, angles)}
    matrix = np.zeros((len(nodes), len(nodes)))
    rhs = np.zeros((len(nodes), 2))
    for node in nodes:
        i = number[node]
        if i in fixed:
            matrix[i, i], rhs[i] = 1.0, fixed[i]
            continue
        neighbours = [number[v] for v in tri.neighbors(node)]
        matrix[i, i] = len(neighbours)
        matrix[i, neighbours] -= 1.0
    solution = np.linalg.solve(matrix, rhs)
    return {node: solution[number[node]] for node in nodes}


def _cut_corners(points: np.ndarray, nodes: list[object]) -> np.ndarray:
    """The walk passes each crossing vertex twice; cutting the corner there by the same tiny
    distance on all four arms turns the touching into two chords of a convex quadrilateral,
    i.e. a proper crossing."""
    cut = 0.05 * np.linalg.norm(np.diff(points, axis=0), axis=1).min()
    out = [points[0]]
    for i in range(1, len(points) - 1):
        if nodes[i][0] != "c":
            out.append(points[i])
            continue
        for neighbour in (points[i - 1], points[i + 1]):
            arm = neighbour - points[i]
            out.append(points[i] + cut * arm / np.linalg.norm(arm))
    out.append(points[-1])
    return np.array(out)


def _rings(emb: nx.PlanarEmbedding, number: dict[object, int], degree: int) -> np.ndarray:
    """Rows (vertex, its neighbours in embedding order) of every vertex of ``degree``."""
    rows = [[number[v], *(number[u] for u in emb.neighbors_cw_order(v))] for v in emb.nodes]
    return np.array([row for row in rows if len(row) == degree + 1])


def coarse_polylines(state: State) -> list[np.ndarray]:
    """Straight-line drawings of the walk with our rotation system (a line for the empty
    state): the Tutte drawing and its graph-relaxed form, for the orientation that matches.

    Which way round networkx's face order runs is not documented, so both
    orientations of the outer circle are tried and those drawing the state are kept.
    """
    if state.size == 0:
        return [np.array([[0.0, 0.0], [1.0, 0.0]])]
    emb = planar_embedding(state)
    nodes = walk_nodes(state)
    order = list(emb.nodes)
    number = {node: i for i, node in enumerate(order)}
    edges = np.array([(number[u], number[v]) for u, v in emb.to_undirected().edges])
    rings = [_rings(emb, number, degree) for degree in (2, 4)]
    walk = [number[node] for node in nodes]
    found = []
    for mirror in (False, True):
        tutte = tutte_positions(emb, mirror)
        pos = np.array([tutte[node] for node in order])
        # The graph relaxation has a blind spot (it can let a strand graze a crossing);
        # the plain Tutte drawing, correct by Floater's theorem, is the other start.
        for points in (relax_graph(pos, edges, rings)[walk], pos[walk]):
            points = _cut_corners(points, nodes)
            if curve_matches(points, state) is not None:
                found.append(points)
    if not found:
        raise DrawingError(f"no straight-line drawing of {state.ascii()} found (is it realizable?)")
    return found


def densify(points: np.ndarray, per_segment: int) -> np.ndarray:
    """The same polyline with about ``per_segment`` points per rope segment (three coarse
    edges, see :func:`walk_nodes`), whatever its length, so that small loops get as many
    points as long strands. Tiny edges (the cut corners) stay whole: split, their pieces
    would be too short for the intersection test."""
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    pieces = np.clip(np.round(per_segment / 3 * lengths / np.median(lengths)), 1, per_segment).astype(int)
    out = [a + (b - a) * f for a, b, n in zip(points[:-1], points[1:], pieces) for f in np.arange(n) / n]
    return np.vstack([*out, points[-1]])


# --- verification ------------------------------------------------------------------------


def _upper_first(state: State, hits: list[tuple[float, float, float]]) -> list[bool] | None:
    """Upper assignment of each intersection if the curve's passages, parts and signs match the state."""
    events = sorted([(s, k) for k, (s, _, _) in enumerate(hits)] + [(t, k) for k, (_, t, _) in enumerate(hits)])
    if len(events) != len(state):
        return None
    first: dict[int, Passage] = {}
    upper_first = [False] * len(hits)
    for (_, k), passage in zip(events, state.passages):
        if k not in first:
            first[k] = passage
            upper_first[k] = passage.upper
            # cross(d_early, d_late) > 0 is + exactly when the early passage is upper.
            if (1 if (hits[k][2] > 0) == passage.upper else -1) != passage.sign:
                return None
        elif first[k].label != passage.label:
            return None
    return upper_first


def curve_matches(points: np.ndarray, state: State, exact: bool = False) -> list[bool] | None:
    """The upper assignment if ``points`` draws ``state`` (up to relabelling), else None.

    ``exact`` uses the reference ``random_states.self_intersections``; the
    vectorised ``polyline.self_crossings`` is used inside the relaxation loop.
    """
    if not exact:
        return _upper_first(state, sorted(self_crossings(points)))
    upper_first = _upper_first(state, sorted(self_intersections(points)))
    if upper_first is None or state_of_curve(points, upper_first) != state.relabelled():
        return None
    return upper_first


def curve_clearance(points: np.ndarray, state: State, radius: float) -> float | None:
    """How clear of itself a rope of ``radius`` drawn along ``points`` is, measured as
    :func:`draw_curve` measures its drawings (None if ``points`` does not draw ``state``)."""
    upper_first = curve_matches(points, state, exact=True)
    if upper_first is None:
        return None
    relaxer = Relaxer(state, float(arc_length(points)[-1]), 6.0 * radius)
    return relaxer.how_clear(relaxer.frame(points, upper_first))


def crossings_of(points: np.ndarray, state: State, upper_first: list[bool]) -> tuple[Crossing, ...]:
    """Crossings of a verified curve, carrying the state's own labels."""
    # Sorted by the earlier parameter, intersection k is crossing k + 1 of the relabelled state.
    label_of = {new: old for old, new in _relabelling(state).items()}
    found = []
    for k, (s, t, _) in enumerate(sorted(self_crossings(points))):
        upper, lower = (s, t) if upper_first[k] else (t, s)
        i = int(np.floor(s))
        position = points[i] + (s - i) * (points[i + 1] - points[i])
        label = label_of[k + 1]
        found.append(Crossing(label, position, upper, lower, state.sign(label)))
    return tuple(sorted(found, key=lambda c: c.label))


def _relabelling(state: State) -> dict[int, int]:
    return {label: i for i, label in enumerate(state.crossings, start=1)}


# --- relaxation --------------------------------------------------------------------------


def _to_length(points: np.ndarray, length: float) -> np.ndarray:
    centred = points - points.mean(axis=0)
    return centred * (length / arc_length(points)[-1])


def _nearest_other(arcs: np.ndarray, at: float) -> float:
    gaps = np.abs(arcs - at)
    gaps = gaps[gaps > 1e-12]
    return float(gaps.min()) if len(gaps) else np.inf


def passage_gap(passages: np.ndarray) -> float:
    """Smallest arc length between two passages (of any crossings) along the rope, and the
    smallest loop radius (loop arc / 2 pi) between the two passages of one crossing: passages
    closer than a diameter cannot be lifted apart, and a kink needs an open loop to hold."""
    every = np.sort(passages.ravel())
    if len(every) < 2:
        return np.inf
    loops = np.abs(passages[:, 0] - passages[:, 1]) / (2.0 * np.pi)
    return float(min(np.diff(every).min(), loops.min()))


@dataclass(frozen=True)
class Frame:
    """One accepted configuration of the relaxation and what is derived from it."""

    points: np.ndarray
    crossings: tuple[Crossing, ...]
    arc: np.ndarray  # arc length at every point
    passages: np.ndarray  # (n, 2) arc length of the upper and lower passage of each crossing

    # Point-to-point matrices, made once per frame: its forces and its clearance both need them.
    @cached_property
    def delta(self) -> np.ndarray:
        """(k, k, 2) vector from every point to every other."""
        return self.points[:, None, :] - self.points[None, :, :]

    @cached_property
    def chord(self) -> np.ndarray:
        """(k, k) distance in the plane between every two points."""
        return np.linalg.norm(self.delta, axis=2)

    @cached_property
    def along(self) -> np.ndarray:
        """(k, k) distance along the rope between every two points."""
        return np.abs(self.arc[:, None] - self.arc[None, :])


@dataclass(frozen=True)
class Relaxer:
    """Force-directed relaxation of a dense curve that must keep its crossing state.

    Distances along the rope are arc lengths, so the relaxation works while the
    point spacing is still uneven (the Laplacian term evens it out).
    """

    state: State
    length: float
    clearance: float  # wanted distance between strands away from crossings

    def frame(self, points: np.ndarray, upper_first: list[bool]) -> Frame:
        crossings = crossings_of(points, self.state, upper_first)
        arc = arc_length(points)
        index = np.arange(len(points))
        passages = np.array([[np.interp(c.upper_at, index, arc), np.interp(c.lower_at, index, arc)] for c in crossings])
        return Frame(points, crossings, arc, passages.reshape(-1, 2))

    def strand_pairs(self, frame: Frame, window: float) -> np.ndarray:
        """Pairs of points on different strands, except those within ``window`` of one crossing.

        Two points of one strand count as different strands when they are far
        apart along the rope, or when the rope folds back between them (a
        tight loop, which must stay open).
        """
        arc, chord = frame.along, frame.chord
        folded = (arc > 0.5 * self.clearance) & (chord < 0.5 * arc)
        pairs = (arc > 1.6 * self.clearance) | folded
        if not len(frame.passages):
            return pairs
        every = frame.passages.ravel()
        # Windows shrink where passages crowd, so a small bigon between two crossings
        # still repels its sides and the two crossings do not merge.
        upper, lower = (
            np.array([np.abs(frame.arc - at) < min(window, 0.45 * _nearest_other(every, at)) for at in column])
            for column in frame.passages.T
        )
        # A pair is near one crossing when one point is near its upper passage, the other near its lower.
        near = (upper.T.astype(np.int32) @ lower.astype(np.int32)) > 0
        return pairs & ~(near | near.T)

    def clearance_of(self, frame: Frame) -> float:
        """Smallest strand distance beyond 0.75 clearance of the crossings (where two
        square strands are a clearance apart)."""
        pairs = self.strand_pairs(frame, 0.75 * self.clearance)
        return float(frame.chord[pairs].min()) if pairs.any() else float("inf")

    def how_clear(self, frame: Frame) -> float:
        """How clear of itself the rope is: its strand distance away from crossings and the
        gaps between its passages (:func:`passage_gap`), whichever is smaller."""
        return min(self.clearance_of(frame), passage_gap(frame.passages))

    def repulsion(self, frame: Frame) -> np.ndarray:
        # Long reach, short window at crossings: the knot spreads over the table and
        # crossing arms are pushed square.
        reach = 3.0 * self.clearance
        pairs = self.strand_pairs(frame, 0.5 * self.clearance)
        delta = frame.delta
        dist = frame.chord + 1e-12
        push = np.where(pairs & (dist < reach), ((reach - dist) / reach) ** 2, 0.0)
        return (push[:, :, None] * delta / dist[:, :, None]).sum(axis=1)

    def inflation(self, frame: Frame) -> np.ndarray:
        """Push the points of every short loop (rope between the two passages of one
        crossing) away from the loop's centre: its points are too near their crossing
        to repel each other, and smoothing alone would close small kinks."""
        force = np.zeros_like(frame.points)
        circumference = np.pi * 3.0 * self.clearance
        want = circumference / (2.0 * np.pi)
        for upper, lower in frame.passages:
            start, end = sorted((upper, lower))
            loop = np.nonzero((frame.arc > start) & (frame.arc < end))[0]
            if len(loop) < 2 or end - start > circumference:
                continue
            out = frame.points[loop] - frame.points[loop].mean(axis=0)
            radius = np.linalg.norm(out, axis=1, keepdims=True) + 1e-12
            force[loop] += np.clip((want - radius) / want, 0.0, 1.0) * out / radius
        return force

    def tails(self, frame: Frame) -> np.ndarray:
        """Pull each end outward along the rope while its tail (rope between the end and
        the nearest crossing) is shorter than 3 clearances: a short tail slips off its
        crossing when the real rope settles."""
        force = np.zeros_like(frame.points)
        if not len(frame.passages):
            return force
        want = 3.0 * self.clearance
        for tail, end, inner in ((frame.passages.min(), 0, 3), (frame.arc[-1] - frame.passages.max(), -1, -4)):
            if tail >= want:
                continue
            out = frame.points[end] - frame.points[inner]
            points = frame.arc <= tail if end == 0 else frame.arc >= frame.arc[-1] - tail
            force[points] += (want - tail) / want * out / (np.linalg.norm(out) + 1e-12)
        return force

    def forces(self, frame: Frame) -> np.ndarray:
        points = frame.points
        spacing = frame.arc[-1] / (len(points) - 1)
        smooth = np.zeros_like(points)
        smooth[1:-1] = points[:-2] + points[2:] - 2.0 * points[1:-1]
        # A weak pull to the centre keeps the rope compact on the table.
        pull = -(points - points.mean(axis=0)) / self.length
        shape = 5.0 * self.inflation(frame) + TAIL_PULL * self.tails(frame)
        return self.repulsion(frame) + 2.0 * smooth / spacing + 0.3 * pull + shape

    def step(self, frame: Frame, size: float) -> np.ndarray:
        force = self.forces(frame)
        biggest = np.linalg.norm(force, axis=1).max()
        return _to_length(frame.points + force * (size / biggest if biggest > 0 else 0.0), self.length)

    def run(self, points: np.ndarray, iterations: int = 600) -> tuple[Frame, float]:
        upper_first = curve_matches(points, self.state)
        if upper_first is None:
            raise DrawingError("the initial drawing does not match the state")
        frame = self.frame(points, upper_first)
        clear = best = self.clearance_of(frame)
        since = 0
        spacing = self.length / (len(points) - 1)
        size = 0.3 * spacing
        for iteration in range(iterations):
            trial = self.step(frame, size)
            upper_first = curve_matches(trial, self.state)
            if upper_first is None:
                size *= 0.5  # the step changed the crossing sequence: undo, go slower
                if size < 1e-4 * spacing:
                    break
                continue
            frame, size = self.frame(trial, upper_first), min(size * 1.1, 0.3 * spacing)
            if iteration % 20 == 19:
                # Even spacing now and then lets rope slide through crossings into growing loops.
                frame = self.evened(frame, len(frame.points))
            clear = self.clearance_of(frame)
            if clear > 1.02 * best:
                best, since = clear, iteration
            if iteration > 100 and (clear >= self.clearance or iteration - since > 80):
                break  # clear enough, or no longer improving
        return frame, clear

    def evened(self, frame: Frame, count: int) -> Frame:
        """The curve resampled evenly by arc length, when that keeps the state."""
        even = _to_length(resample(frame.points, count), self.length)
        upper_first = curve_matches(even, self.state)
        return frame if upper_first is None else self.frame(even, upper_first)


def rope_length_for(crossings: int) -> float:
    """Rope length (m) that gives a state with ``crossings`` crossings room for open loops
    and well separated crossings: 0.8 m up to 5 crossings, 0.15 m more for each of the
    6th to 8th (on 0.8 m, 6 to 8 crossings crowd: strands settle alongside each other,
    crossings merge, some states cannot be drawn at all), 0.13 m per crossing beyond
    (the bowknot's 11 get 1.43 m), never less than the 1.25 m of 8."""
    if crossings <= 5:
        return 0.8
    if crossings <= 8:
        return 0.8 + 0.15 * (crossings - 5)
    return max(1.25, 0.13 * crossings)


def draw_curve(
    state: State,
    length: float = 0.8,
    radius: float = 0.003,
    clearance: float | None = None,
    spacing: float | None = None,
) -> Drawing:
    """A verified smooth drawing of ``state`` for a rope of ``length`` and ``radius`` (metres).

    ``clearance`` (default: three rope diameters) is the distance the relaxation
    aims for between strands away from crossings; a drawing that cannot keep at
    least one diameter raises :class:`DrawingError`. ``spacing`` (default: a
    diameter) is the distance between points of the result.
    """
    diameter = 2.0 * radius
    clearance = clearance if clearance is not None else 3.0 * diameter
    count = int(round(length / (spacing or diameter))) + 1
    per_segment = max(6, count // (len(state) + 1))
    best: tuple[float, Frame] | None = None
    # Relaxation can stall in a poor local arrangement: restart from the other straight-line
    # drawings and with a smaller clearance target before giving up.
    starts = coarse_polylines(state)
    attempts = [(target, start, density) for target in (1.0, 0.6, 0.4) for density in (1.0, 1.5) for start in starts]
    for scale, start, density in attempts:
        relaxer = Relaxer(state, length, scale * clearance)
        points = _to_length(densify(start, int(per_segment * density)), length)
        if curve_matches(points, state) is None:
            continue
        frame, _ = relaxer.run(points)
        frame = relaxer.evened(frame, count)
        clear = Relaxer(state, length, clearance).how_clear(frame)
        if curve_matches(frame.points, state, exact=True) is not None and (best is None or clear > best[0]):
            best = (clear, frame)
        if best is not None and best[0] >= diameter:
            break
    if best is None or best[0] < diameter:
        got = f"best {best[0] * 1000:.1f} mm" if best else "no drawing"
        raise DrawingError(
            f"no drawing of {state.ascii()} keeps a rope of {length} m and radius {radius} m "
            f"{diameter * 1000:.1f} mm clear of itself and its crossings that far apart ({got}); use a longer rope"
        )
    clear, frame = best
    return Drawing(state, frame.points, frame.crossings, radius, clear)


# --- picture -----------------------------------------------------------------------------


def plot_rope(ax, drawing: Drawing | None, labels: bool = True, small: bool = False) -> None:
    """Draw the rope on matplotlib axes: thick, the upper strand on top (a gap in the
    lower one) at every crossing, crossings labelled C_i with their sign, ends E_l, E_r.
    ``None`` is the straight rope; ``small`` is for thumbnails (state-graph nodes)."""
    if drawing is None:
        points, arc, crossings = np.array([[-40.0, 0.0], [40.0, 0.0]]), np.array([0.0, 80.0]), ()
    else:  # millimetres read better
        points, arc, crossings = drawing.points * 1000.0, drawing.arc * 1000.0, drawing.crossings
    width = 3 if small else 7
    rope = {"color": "#c8501e", "linewidth": width, "solid_capstyle": "round"}
    ax.plot(points[:, 0], points[:, 1], **rope, zorder=1)
    for crossing in crossings:
        # The upper strand near the crossing, drawn again over a white halo: the gap.
        near = np.abs(arc - drawing.arc_at(crossing.upper_at) * 1000.0) < 12.0
        ax.plot(points[near, 0], points[near, 1], color="white", linewidth=2.2 * width, solid_capstyle="butt", zorder=2)
        ax.plot(points[near, 0], points[near, 1], **rope, zorder=3)
        if labels:
            sign = "+" if crossing.sign > 0 else "-"
            ax.annotate(
                f"$C_{{{crossing.label}}}^{{{sign}}}$",
                crossing.position * 1000.0,
                xytext=(4, 4) if small else (9, 9),
                textcoords="offset points",
                fontsize=8 if small else 13,
                zorder=4,
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
            )
    for name, end in (("$E_l$", points[0]), ("$E_r$", points[-1])):
        ax.plot(*end, "o", color="black", markersize=3 if small else 6, zorder=4)
        if not small:
            ax.annotate(name, end, xytext=(6, -14), textcoords="offset points", fontsize=14, zorder=4)
    ax.set_aspect("equal")
    ax.margins(0.08)
    if drawing is None:  # a flat line: give the axes some height so it is not clipped away
        ax.set_ylim(-45.0, 45.0)


def draw_png(
    state: State, path: str | Path, title: str | None = None, drawing: Drawing | None = None
) -> Drawing | None:
    """Save a picture of the state's drawing (see :func:`plot_rope`); the straight rope has none."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if drawing is None and state.size:
        drawing = draw_curve(state, length=rope_length_for(state.size))
    fig, ax = plt.subplots(figsize=(7, 7))
    plot_rope(ax, drawing)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title or state.ascii(), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return drawing
