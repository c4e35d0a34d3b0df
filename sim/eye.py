"""The eye: the crossing state of the rope from the top camera's RGB and depth images only.

Pipeline: colour threshold (OpenCV, HSV) -> rope mask -> skeleton (scikit-image)
-> skeleton graph (ends, junctions, strands between them) -> trace from the left
end through every junction straight on -> at each crossing, the strand whose
surface is higher next to the crossing (depth image) is upper, and the sign is
read from the traced directions.

The left end E_l is known physically: it is held by the blue clamp (a marked
fixture, see ``sim.world``); the skeleton end nearest the blue blob is E_l.

The eye never guesses: whenever a step is not clear-cut it returns no state and
says what and where (see :class:`Perception`).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import cv2
import numpy as np
from knotasp.sim.world import Camera
from skimage.morphology import skeletonize

from knotasp.notation import Passage, State
from knotasp.polyline import arc_length

# HSV ranges (OpenCV: hue 0..180) of the rope (orange) and the clamp marker (blue).
ROPE_HSV = ((0, 120, 60), (22, 255, 255))
CLAMP_HSV = ((100, 120, 60), (130, 255, 255))
MIN_HEIGHT_GAP = 0.0015  # m: upper and lower strands closer than this are not told apart
# Where the rope top at a junction stays below this many times a single rope's top, no strand lies
# on another there (one rope on the table is one diameter high, a crossing two): strands touch.
TOUCH_HEIGHT = 1.5
# A crossing's upper strand lies on the lower: the rope top at its centre stands about two ropes
# high, or rope stands on rope beside the centre. A strand pressed against another rides part-way up
# it and crosses nothing. Of the four-branch junctions of session 33's 777 ravel frames, the 1,473
# within 1.5 rope widths of a true crossing stood 1.84-2.6 times one rope's top; the 364 two widths or
# more from any, 1.26-2.21 (median 1.44, 18 of them 1.8 or more). A tie's shallow crossing stood 1.85.
CROSSING_TOP = 1.8
PLACE_REACH = 1.5  # rope widths from a junction's centre within which rope on rope makes it a crossing
# m: the project's ropes are 0.8 m or longer (a rig fact, like the clamp colour). Seen much
# shorter, most of the rope is hidden, off the table or out of view, and what is seen says
# nothing about the state (a simulation that blew up leaves the clamped stub only).
MIN_ROPE_LENGTH = 0.3  # skeleton pixels undercount diagonal runs, and some rope may be hidden: a loose bound


@dataclass(frozen=True)
class SeenCrossing:
    position: np.ndarray  # (2,) table coordinates, m
    pixel: np.ndarray  # (2,) column, row
    label: int  # relabelled, in order of first appearance
    sign: int
    flat: bool = False  # its strands' heights were not told apart: which is on top is a story's


# What the eye may be unsure of (:attr:`Unsure.kind`).
HIDDEN = "hidden rope"  # no rope, rope in pieces, out of view, too little of it, no clamp
END_UNKNOWN = "left end unknown"  # two rope ends, but which one the clamp holds is not clear
LOOSE_ENDS = "loose ends"  # the skeleton has not the rope's two ends
THREE_BRANCH = "three-branch junction"  # a rope end against or on a strand, or a strand hidden there
UNCOVERED = "uncovered rope"  # the walk from E_l left some rope out
SHALLOW = "shallow crossing"  # which branch continues which is not clear from the directions
FLAT = "flat crossing"  # upper and lower strands not told apart by the depth image
TWO_IN_ONE = "two crossings in one junction"  # rope lies on rope at two places in it, not as two crossings
TOUCHING = "touching strands"  # strands that touch can be followed in ways that read differently
CIRCLE = "closed loop"  # a loop of rope without a junction, or a walk in a circle
OTHER = "unclear"  # raised with a detail only (callers outside the eye)


@dataclass(frozen=True)
class Unsure:
    """What the eye could not decide and where: the runner acts on this, never on the text."""

    kind: str  # one of the kinds above (HIDDEN, THREE_BRANCH, ...)
    where: tuple[float, float] | None  # table xy (m) of the place, None if it has none
    detail: str  # the same in words, for people

    def __str__(self) -> str:
        return self.detail


@dataclass(frozen=True)
class Perception:
    state: State | None
    ambiguous: list[str] = field(default_factory=list)  # the details of ``unsure``, for people
    crossings: tuple[SeenCrossing, ...] = ()
    unsure: Unsure | None = None  # set when ``state`` is None


class Ambiguous(Exception):
    """A step of the pipeline that cannot be decided from the images; ``unsure`` says what and where."""

    def __init__(self, kind: str, detail: str | None = None, where: np.ndarray | None = None) -> None:
        if detail is None:  # Ambiguous("why"): a detail alone
            kind, detail = OTHER, kind
        super().__init__(detail)
        xy = None if where is None else (round(float(where[0]), 4), round(float(where[1]), 4))
        self.unsure = Unsure(kind, xy, detail)


class Uncovered(Ambiguous):
    """A walk from E_l that reached a rope end without passing every piece of rope."""


def near(xy: np.ndarray) -> str:
    """A table place in words: "near (x, y) m"."""
    return f"near ({xy[0]:.3f}, {xy[1]:.3f}) m"


# --- masks and skeleton ------------------------------------------------------------------


def colour_mask(rgb: np.ndarray, hsv_range: tuple[tuple[int, int, int], tuple[int, int, int]]) -> np.ndarray:
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    mask = cv2.inRange(hsv, np.array(hsv_range[0]), np.array(hsv_range[1]))
    # Close pinholes (specular spots) so the skeleton has no small cycles.
    return cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)) > 0


_RING = [(-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1)]


# --- skeleton graph ----------------------------------------------------------------------


@dataclass
class Junction:
    centre: np.ndarray  # (row, col)
    region: np.ndarray  # bool mask of the pixels taken as this junction
    twin: bool = False  # one of two crossings that the skeleton made one (:func:`split_two_in_one`)
    band: Band | None = None  # two strands side by side that it joins, touching (:func:`join_bands`)


@dataclass
class Strand:
    """A skeleton path between two junctions or ends; ``ends[i]`` is a junction index or None (rope end)."""

    path: np.ndarray  # (k, 2) ordered (row, col)
    ends: tuple[int | None, int | None]
    seen: bool = True  # False: drawn straight between two crossings the skeleton made one, not seen


@dataclass
class SkeletonGraph:
    junctions: list[Junction]
    strands: list[Strand]

    def ports(self, junction: int | None) -> list[tuple[int, int]]:
        """(strand, side) pairs that meet ``junction`` (None: the loose ends); side 0 is the start of the path."""
        return [(k, side) for k, s in enumerate(self.strands) for side in (0, 1) if s.ends[side] == junction]

    def leaving(self, port: tuple[int, int]) -> np.ndarray:
        """Path pixels of the port's strand, starting at the port."""
        path = self.strands[port[0]].path
        return path if port[1] == 0 else path[::-1]

    def other_side(self, port: tuple[int, int]) -> tuple[int, int]:
        return port[0], 1 - port[1]


def skeleton_graph(skeleton: np.ndarray, merge: float) -> SkeletonGraph:
    """Junctions: skeleton pixels with crossing number >= 3, grown by ``merge`` px so that
    the two branch points of one X are one junction. Strands: what is left, each a path."""
    # Branch pixels: three or more skeleton neighbours. Staircase corners also qualify;
    # they become junctions with two branches, which ``prune`` dissolves again.
    count_kernel = np.ones((3, 3), np.float32)
    count_kernel[1, 1] = 0.0
    neighbours = cv2.filter2D(skeleton.astype(np.float32), -1, count_kernel, borderType=cv2.BORDER_CONSTANT)
    branch = (skeleton & (neighbours >= 3)).astype(np.uint8)
    size = 2 * int(np.ceil(merge)) + 1
    grown = cv2.dilate(branch, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))) > 0
    count, labels = cv2.connectedComponents(grown.astype(np.uint8), connectivity=8)
    junctions = []
    for j in range(1, count):
        region = labels == j
        junctions.append(Junction(np.argwhere(region & (branch > 0)).mean(axis=0), region))
    rest = skeleton & ~grown
    count, pieces = cv2.connectedComponents(rest.astype(np.uint8), connectivity=8)
    strands = []
    for k in range(1, count):
        path = _order_path(np.argwhere(pieces == k))
        if path is None:
            pixel = np.argwhere(pieces == k)[0][::-1]
            raise Ambiguous(CIRCLE, f"closed loop of rope without a junction near pixel {pixel}")
        strands.append(Strand(path, _strand_ends(labels, path)))
    return SkeletonGraph(junctions, strands)


def _strand_ends(labels: np.ndarray, path: np.ndarray) -> tuple[int | None, int | None]:
    """The junctions next to the first and the last pixel of ``path`` (None: a rope end).

    A path of a pixel or two between two junctions may touch both at one extremity or at
    both; its two ends then get the two different junctions (read as one junction at both
    ends, the bridge of a shallow crossing was dropped as a pinhole loop and the crossing lost)."""

    def near(pixel: np.ndarray) -> list[int | None]:
        r, c = pixel
        window = labels[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2]
        return sorted(int(v) - 1 for v in np.unique(window) if v > 0) or [None]

    first, last = near(path[0]), near(path[-1])
    apart = [(a, b) for a in first for b in last if a != b or a is None]
    return apart[0] if apart else (first[0], last[0])


def _order_path(pixels: np.ndarray) -> np.ndarray | None:
    """Order the pixels of a thin open curve from one extremity to the other (None if closed)."""
    index = {tuple(p): i for i, p in enumerate(pixels)}
    neighbours = [[index[q] for q in _around(p) if q in index] for p in pixels]
    starts = [i for i, n in enumerate(neighbours) if len(n) <= 1]
    if not starts:
        return None
    order, seen = [starts[0]], {starts[0]}
    while True:
        ahead = [j for j in neighbours[order[-1]] if j not in seen]
        if not ahead:
            break
        # Prefer the 4-neighbour: staircases are walked pixel by pixel.
        nxt = min(ahead, key=lambda j: np.abs(pixels[j] - pixels[order[-1]]).sum())
        order.append(nxt)
        seen.add(nxt)
    return pixels[order]


def _around(p: np.ndarray) -> list[tuple[int, int]]:
    return [(p[0] + dy, p[1] + dx) for dy, dx in _RING]


# --- tracing -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Passage2D:
    junction: int
    entry: tuple[int, int]  # port the trace arrives by
    exit: tuple[int, int]  # port it leaves by
    crossing: bool = True  # False where two strands only touch (no crossing in the state)


def pixel_xy(rows_cols: np.ndarray) -> np.ndarray:
    """Image (row, col) to a right-handed (x right, y up) frame, in pixels."""
    return np.stack([rows_cols[..., 1], -rows_cols[..., 0]], axis=-1).astype(float)


def port_direction(graph: SkeletonGraph, port: tuple[int, int], reach: float) -> np.ndarray:
    """Unit vector (x right, y up) pointing away from the junction along the port's strand,
    measured over the strand's first ``reach`` px (not from the junction centre, which for
    a shallow crossing lies far from where the branches part)."""
    path = graph.leaving(port)
    v = pixel_xy(_pixel_at(path, reach) - path[0])
    if np.linalg.norm(v) < 1e-9:  # a one-pixel strand: fall back to the junction centre
        v = pixel_xy(path[0] - graph.junctions[graph.strands[port[0]].ends[port[1]]].centre)
    return v / (np.linalg.norm(v) + 1e-12)


def _pixel_at(path: np.ndarray, reach: float) -> np.ndarray:
    """The pixel of ``path`` at ``reach`` px of arc length along it (its last, if it is shorter)."""
    return path[min(int(np.searchsorted(arc_length(path), reach)), len(path) - 1)]


PAIR_REACHES = (1.0, 2.0, 3.0)  # multiples of ``reach`` tried in turn by :func:`pair_ports`
PAIR_MARGIN = 0.25  # the best pairing must be straighter than the next by this much (sum of cosines)
APEX_SPREAD = 2.0  # pair reaches (3 rope widths) at most between the two branches of one bend of a kiss
THROUGH = -1.0  # sum of cosines at most: two strands run on through a crossing, bending < 60 degrees on the whole


def pair_ports(
    graph: SkeletonGraph, junction: int, reach: float, where: np.ndarray
) -> dict[tuple[int, int], tuple[int, int]]:
    """Split the four ports of a crossing into the two straightest through-going strands.

    Directions are measured over ``reach`` px of each branch first; when that does not
    decide (a shallow crossing, or strands that run alongside each other out of it, so the
    first pixels of the branches still bend), over two and three times that reach, where
    the branches have parted. Only a clear-cut pairing is returned."""
    why = None
    for scale in PAIR_REACHES:
        try:
            return _pair_ports(graph, junction, scale * reach, where)
        except Ambiguous as error:
            if error.unsure.kind == THREE_BRANCH:
                raise
            why = why or error
    raise why


def _pair_ports(
    graph: SkeletonGraph, junction: int, reach: float, where: np.ndarray
) -> dict[tuple[int, int], tuple[int, int]]:
    """:func:`pair_ports` over one ``reach``; ``where`` is the junction's table xy."""
    ports = graph.ports(junction)
    if len(ports) != 4:
        kind = THREE_BRANCH if len(ports) == 3 else SHALLOW
        detail = f"skeleton junction {near(where)} has {len(ports)} branches, not the 4 of a crossing"
        raise Ambiguous(kind, detail, where)
    dirs = {p: port_direction(graph, p, reach) for p in ports}
    first = ports[0]
    options = []
    for partner in ports[1:]:
        rest = [p for p in ports[1:] if p != partner]
        bend = float(dirs[first] @ dirs[partner]) + float(dirs[rest[0]] @ dirs[rest[1]])
        options.append((bend, ((first, partner), (rest[0], rest[1]))))
    options.sort(key=lambda o: o[0])
    (bend, pairs), (runner_up, _) = options[0], options[1]
    if bend > THROUGH:
        raise Ambiguous(SHALLOW, f"crossing {near(where)}: the strands bend more than 60 degrees in it", where)
    if runner_up - bend < PAIR_MARGIN:
        raise Ambiguous(SHALLOW, f"crossing {near(where)}: too shallow to tell which branch continues which", where)
    table = {}
    for a, b in pairs:
        table[a], table[b] = b, a
    return table


def port_directions(graph: SkeletonGraph, junction: int, reach: float) -> dict[tuple[int, int], np.ndarray]:
    """The directions of the junction's ports over the reach where the branches have parted
    (the last of :data:`PAIR_REACHES`)."""
    return {p: port_direction(graph, p, PAIR_REACHES[-1] * reach) for p in graph.ports(junction)}


def ports_around(graph: SkeletonGraph, junction: int, reach: float) -> tuple[list, dict]:
    """The junction's ports in the order of their directions round it, and those directions."""
    dirs = port_directions(graph, junction, reach)
    return sorted(dirs, key=lambda p: float(np.arctan2(dirs[p][1], dirs[p][0]))), dirs


def touch_pairings(
    graph: SkeletonGraph, junction: int, reach: float, kiss: bool = False, either: bool = False
) -> list[dict[tuple[int, int], tuple[int, int]]]:
    """The ways the four ports of a junction where no strand lies on another can pair up.

    Each strand comes in and leaves on its own side, so its two ports are neighbours in the
    order round the junction (a crossing's alternate): the order of the places the branches
    pass ``reach`` px out, since two strands side by side leave in one direction and only where
    they lie tells which is on which side. Directions are taken where the branches have
    parted. One pairing if it is clear-cut and bends less than 60 degrees per strand;
    none if the junction looks like an X (a crossing pressed flat: read as a crossing, which
    the depth check refuses), unless ``kiss``: two bends touching at their apexes, )(, look
    like an X too; else both, and the trace decides (:func:`trace_rope`). With ``either``, an
    X-looking junction pairs both ways too (the candidate reader's stories, which the expected
    states decide)."""
    dirs = port_directions(graph, junction, reach)
    a, b, c, d = ports_round(graph, junction, graph.junctions[junction].centre, reach)

    def bend(pairs: tuple[tuple[tuple[int, int], tuple[int, int]], ...]) -> float:
        return sum(float(dirs[p] @ dirs[q]) for p, q in pairs)

    (straight, best), (_, other) = sorted(
        ((bend(pairs), pairs) for pairs in (((a, b), (c, d)), ((a, d), (b, c)))), key=lambda o: o[0]
    )
    crossing = bend(((a, c), (b, d)))
    # A kiss's bends each leave the junction by two branches side by side at its apex; where the
    # straighter pairing joins branches from the two ends of a long junction (strands pressed
    # together along a stretch), a loop pressed against a strand is as likely: both are asked for.
    kissing = kiss and all(_apart(graph, p, q) <= APEX_SPREAD * reach for p, q in best)
    if (straight <= -1.0 or kissing) and bend(other) - straight >= PAIR_MARGIN:
        options = [best]  # (the bends of a kiss are sharp: only the straighter one is asked for)
    elif crossing <= -1.0 and straight - crossing >= PAIR_MARGIN and not kiss and not either:
        options = []
    else:
        options = [best, other]
    return [{p: q for pair in pairs for p, q in (pair, pair[::-1])} for pairs in options]


def _apart(graph: SkeletonGraph, port: tuple[int, int], other: tuple[int, int]) -> float:
    """Pixels between the places where two ports' branches leave their junction."""
    return float(np.hypot(*(graph.leaving(port)[0] - graph.leaving(other)[0])))


def trace(
    graph: SkeletonGraph, start: tuple[int, int], pairing: dict[int, dict], touches: frozenset[int] = frozenset()
) -> list[Passage2D]:
    """Walk from the rope end ``start`` (a strand and its loose side) to the other rope end;
    the passages through ``touches`` (junctions where strands only touch) are not crossings."""
    port = start
    passages: list[Passage2D] = []
    used = {start[0]}
    while True:
        arrive = graph.other_side(port)
        junction = graph.strands[arrive[0]].ends[arrive[1]]
        if junction is None:
            break
        leave = pairing[junction][arrive]
        passages.append(Passage2D(junction, arrive, leave, junction not in touches))
        port = leave
        used.add(leave[0])
        if len(passages) > 2 * len(graph.junctions):
            raise Ambiguous(CIRCLE, "the trace from E_l runs in a circle")
    if len(used) != len(graph.strands):
        left_out = next(s for k, s in enumerate(graph.strands) if k not in used)
        where = left_out.path[len(left_out.path) // 2]
        detail = f"the trace from E_l covers {len(used)} of {len(graph.strands)} pieces of rope"
        raise Uncovered(UNCOVERED, detail, where)
    return passages


def _bridge(strands: list[Strand], junctions: list[Junction], bridge: float) -> bool:
    """A shallow crossing skeletonises as two branch points joined by a short bridge:
    merge two three-branch junctions joined by a strand shorter than ``bridge`` px."""
    degree = np.zeros(len(junctions), dtype=int)
    for st in strands:
        for end in st.ends:
            if end is not None:
                degree[end] += 1
    for k, st in enumerate(strands):
        a, b = st.ends
        if a is None or b is None or a == b or degree[a] != 3 or degree[b] != 3 or len(st.path) >= bridge:
            continue
        junctions[a] = Junction(st.path[len(st.path) // 2].astype(float), junctions[a].region | junctions[b].region)
        del strands[k]
        for i, other in enumerate(strands):
            strands[i] = Strand(other.path, tuple(a if e == b else e for e in other.ends))
        return True
    return False


def _round_a_hole(a: Strand, b: Strand, spur: float) -> bool:
    """Whether strands ``a`` and ``b`` join the same two junctions, both shorter than ``spur``
    px and within two pixels of each other: the skeleton's two ways round a pinhole (two
    strands lying side by side are a rope width apart)."""
    if set(a.ends) != set(b.ends) or len(a.path) >= spur or len(b.path) >= spur:
        return False
    gaps = np.abs(a.path[:, None, :] - b.path[None, :, :]).max(axis=2)
    return bool(gaps.min() <= 2)


def prune(graph: SkeletonGraph, spur: float, bridge: float) -> SkeletonGraph:
    """Drop skeleton spurs (short strands from a junction to nowhere) and tiny loops (pinholes),
    dissolve the junctions left with two branches and turn those left with one into rope
    ends, until nothing changes."""
    strands, junctions = list(graph.strands), list(graph.junctions)
    changed = True
    while changed:
        changed = False
        for k, s in enumerate(strands):
            loose = [side for side in (0, 1) if s.ends[side] is None]
            spurious = len(loose) == 1 and s.ends[1 - loose[0]] is not None
            # A pinhole in a blob: a junction back to itself, or one of two short strands
            # round a hole between the same two junctions.
            tiny_loop = s.ends[0] is not None and (
                s.ends[0] == s.ends[1] or any(i != k and _round_a_hole(s, o, spur) for i, o in enumerate(strands))
            )
            if (spurious or tiny_loop) and len(s.path) < spur:
                del strands[k]
                changed = True
                break
        if changed:
            continue
        for j in range(len(graph.junctions)):
            ports = [(k, side) for k, s in enumerate(strands) for side in (0, 1) if s.ends[side] == j]
            if len(ports) == 2 and ports[0][0] != ports[1][0]:
                strands = _join(strands, ports)
                changed = True
                break
            if len(ports) == 1:  # a forked rope end, its prongs pruned: a loose end again
                k, side = ports[0]
                ends = list(strands[k].ends)
                ends[side] = None
                strands[k] = Strand(strands[k].path, (ends[0], ends[1]))
                changed = True
                break
        if not changed:
            # Bridges last: a spur's fork (at a rope end near a crossing) is a three-branch
            # junction too, and must not be merged into the crossing before it is pruned.
            changed = _bridge(strands, junctions, bridge)
    return SkeletonGraph(junctions, strands)


def prune_for(graph: SkeletonGraph, width: float) -> SkeletonGraph:
    """:func:`prune` scaled to a rope ``width`` px wide: spurs under 0.75 widths, bridges under 6."""
    return prune(graph, spur=0.75 * width, bridge=6.0 * width)


def _join(strands: list[Strand], ports: list[tuple[int, int]]) -> list[Strand]:
    (ka, sa), (kb, sb) = ports
    a, b = strands[ka], strands[kb]
    path_a = a.path if sa == 1 else a.path[::-1]  # ends at the junction
    path_b = b.path if sb == 0 else b.path[::-1]  # starts at the junction
    joined = Strand(np.vstack([path_a, path_b]), (a.ends[1 - sa], b.ends[1 - sb]))
    return [s for i, s in enumerate(strands) if i not in (ka, kb)] + [joined]


# --- reading the state -------------------------------------------------------------------


@dataclass(frozen=True)
class View:
    """The images and what is derived from them once."""

    depth: np.ndarray
    camera: Camera
    width: float  # rope width in pixels, measured from the mask
    rope: np.ndarray | None = None  # the rope mask the skeleton was taken from

    def table_xy(self, row_col: np.ndarray) -> np.ndarray:
        return self.camera.to_table(row_col[1], row_col[0], self.camera.position[2])[:2]

    def where(self, row_col: np.ndarray) -> str:
        return near(self.table_xy(row_col))

    def height(self, pixels: np.ndarray) -> np.ndarray:
        """Surface height above the table of each pixel (depth is along the optical axis)."""
        return self.camera.position[2] - self.depth[pixels[:, 0], pixels[:, 1]]

    def top_near(self, centre: np.ndarray, radius: float) -> float:
        """Highest rope top (m) within ``radius`` pixels of the pixel ``centre`` (row, column)."""
        h, w = self.depth.shape
        r0, c0, k = int(round(centre[0])), int(round(centre[1])), int(np.ceil(radius))
        rows, cols = np.mgrid[max(r0 - k, 0) : min(r0 + k + 1, h), max(c0 - k, 0) : min(c0 + k + 1, w)]
        inside = (rows - centre[0]) ** 2 + (cols - centre[1]) ** 2 <= radius**2
        return float(self.height(np.column_stack([rows[inside], cols[inside]])).max())


def port_height(view: View, graph: SkeletonGraph, port: tuple[int, int]) -> float | None:
    """How high the port's strand is just beside its junction: its top surface over the first
    rope width of skeleton beyond it (the junction region is where the other strand lies;
    bridged shallow junctions are long, so measure from where the branches start, not from
    the centre); None if that piece of rope is not seen."""
    if not graph.strands[port[0]].seen:
        return None
    path = graph.leaving(port)
    arc = arc_length(path) if len(path) else np.zeros(0)
    near = path[(arc >= 0.3 * view.width) & (arc <= 1.3 * view.width)]
    return float(view.height(near).max()) if len(near) else None


def twin_height(view: View, graph: SkeletonGraph, port: tuple[int, int]) -> float | None:
    """How high the port's strand is where it leaves one of two crossings split from one junction
    (None for the piece drawn between them): the median rope top over its first rope width.  Its
    branch starts at the crossing's place, where the upper strand still lies high and the lower
    has just come out from under it (the highest pixel further on is often the upper's edge)."""
    if not graph.strands[port[0]].seen:
        return None
    path = graph.leaving(port)
    return float(np.median(view.height(path[arc_length(path) <= view.width])))


def lying_top(graph: SkeletonGraph, view: View) -> float:
    """The rope top (m) of rope lying on the table: the median over the skeleton, most of
    which is one rope on the table."""
    return float(np.median(view.height(np.vstack([st.path for st in graph.strands if st.seen]))))


def only_touching(view: View, graph: SkeletonGraph, junction: int) -> bool:
    """No strand lies on another at ``junction``: every branch lies flat beside it (one rope
    high, like the lowest, which lies on the table) and the rope top at its centre stays one
    rope high.  Where every branch is lifted, each strand lies on the other somewhere in the
    junction: two crossings close together (a clasp), not a touch."""
    heights = [port_height(view, graph, port) for port in graph.ports(junction)]
    if None in heights:
        return False
    low = min(heights)
    if low - lying_top(graph, view) >= MIN_HEIGHT_GAP:
        return False
    top = view.top_near(graph.junctions[junction].centre, view.width)
    return max(heights) - low < MIN_HEIGHT_GAP and top < TOUCH_HEIGHT * low


SIDE_BY_SIDE = 1.5  # times one rope's breadth: rope this broad is two strands touching along it
# Rope widths: a junction's own rope reaches this far beyond its branch points; a gap in the rope
# lying on rope up to twice this (one rope width) is the depth image's noise, not a second place.
STACK_REACH = 0.5
# Rope widths squared: one strand lying on one other covers w**2 / sin(angle) of it, 2 at the
# twists seen (1.6-2.1); a place more than this is rope on rope on rope, more than one crossing.
ONE_CROSSING_AREA = 3.0


def rope_on_rope(view: View, graph: SkeletonGraph, junction: int, lying: float) -> bool:
    """Whether one strand lies on another at the junction, as at a crossing: the rope top within a
    rope width of its centre stands ``CROSSING_TOP`` times the ``lying`` rope's top, or one of the
    places where rope lies on rope (:func:`lifted_places`) is within ``PLACE_REACH`` rope widths of it."""
    centre = graph.junctions[junction].centre
    if view.top_near(centre, view.width) >= CROSSING_TOP * lying:
        return True
    near = PLACE_REACH * view.width
    return any(np.linalg.norm(place - centre) <= near for place, _ in lifted_places(view, graph, junction, lying))


def lifted_places(view: View, graph: SkeletonGraph, junction: int, lying: float) -> list[tuple[np.ndarray, float]]:
    """The places (row, column) in ``junction`` where rope lies on rope, and their areas (px):
    pieces standing ``TOUCH_HEIGHT`` times the ``lying`` rope's top, each at least half a rope
    width square."""
    reach = int(np.ceil(STACK_REACH * view.width))
    rows, cols = np.nonzero(graph.junctions[junction].region)
    r0, c0 = max(rows.min() - reach, 0), max(cols.min() - reach, 0)
    window = np.s_[r0 : rows.max() + reach + 1, c0 : cols.max() + reach + 1]
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1, 2 * reach + 1))
    own = cv2.dilate(graph.junctions[junction].region[window].astype(np.uint8), disc) > 0
    heights = view.camera.position[2] - view.depth[window]
    lying_on = (view.rope[window] & (heights >= TOUCH_HEIGHT * lying)).astype(np.uint8)
    lying_on = cv2.morphologyEx(lying_on, cv2.MORPH_CLOSE, disc) > 0
    _, _, stats, centroids = cv2.connectedComponentsWithStats((own & lying_on).astype(np.uint8), connectivity=8)
    big = [k for k in range(1, len(stats)) if stats[k, cv2.CC_STAT_AREA] >= view.width**2 / 2]
    return [(np.array([centroids[k][1] + r0, centroids[k][0] + c0]), float(stats[k, cv2.CC_STAT_AREA])) for k in big]


def unread_lifts(trace: Trace, tips: np.ndarray) -> list[np.ndarray]:
    """The places (row, column) where rope lies on rope, ``TOUCH_HEIGHT`` times the lying rope's
    top over at least half a rope width square, that lie more than ``PLACE_REACH`` rope widths from
    every crossing of the trace's reading and from the rope's ``tips`` (rows, columns: a tip may
    rest on a strand it does not cross): each is a crossing the reading left out (a strand that
    crosses just where it comes out of a band of two strands side by side, read as a touch)."""
    view, graph = trace.view, trace.graph
    heights = view.camera.position[2] - view.depth
    lying_on = (view.rope & (heights >= TOUCH_HEIGHT * lying_top(graph, view))).astype(np.uint8)
    lying_on = cv2.morphologyEx(lying_on, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))  # single noisy pixels
    count, _, stats, centroids = cv2.connectedComponentsWithStats(lying_on, connectivity=8)
    explained = [graph.junctions[p.junction].centre for p in trace.passages if p.crossing] + list(tips)
    places = [np.array([centroids[k][1], centroids[k][0]]) for k in range(1, count)
              if stats[k, cv2.CC_STAT_AREA] >= view.width**2 / 2]  # fmt: skip
    return [x for x in places if all(np.linalg.norm(x - c) > PLACE_REACH * view.width for c in explained)]


def two_ropes_broad(view: View, graph: SkeletonGraph, junction: int) -> bool:
    """Whether the rope at the junction's centre is two ropes broad: two strands that twist or
    hook round each other where they run side by side (where one crossing is, however shallow,
    the strands lie on each other there: one rope broad)."""
    if view.rope is None:
        return False
    reach = int(np.ceil(STACK_REACH * view.width))
    return _half_breadth(view.rope, graph.junctions[junction].centre, 4 * reach) >= SIDE_BY_SIDE * view.width / 2


SIDE_REACH = 2.0  # rope widths out of a band's end at which the side each strand leaves on is taken
SIDE_APART = 0.5  # rope widths: the two strands there lie at least this far apart across the band's way out


@dataclass(frozen=True)
class Band:
    """Two strands side by side, made one junction (:func:`merge_band`): where the shared stretch
    ended, and which way its ends point out of it."""

    junction: int
    ends: tuple[np.ndarray, np.ndarray]  # (row, column) of the stretch's two ends
    outward: tuple[np.ndarray, np.ndarray]  # unit (x right, y up): from each end away from the stretch
    stacked: bool  # rope lies on rope somewhere along it: the strands cannot merely touch
    twice: bool  # rope lies on rope at two places along it: if the strands cross, they cross at both

    def pairing(self, graph: SkeletonGraph, width: float, crosses: bool) -> Pairing | None:
        """How the four ports pair up if the strands cross along the stretch (each goes on at the
        other end on the other side) or not (each keeps its side); None if the sides are unclear."""
        ports = graph.ports(self.junction)
        by_end: tuple[list, list] = ([], [])
        for port in ports:
            start = graph.leaving(port)[0]
            by_end[int(np.argmin([np.hypot(*(start - end)) for end in self.ends]))].append(port)
        if len(ports) != 4 or len(by_end[0]) != 2:
            return None

        def offset(port: tuple[int, int], end: int) -> float:  # px to the left of the way out
            path = graph.leaving(port)
            there = pixel_xy(path[min(len(path) - 1, int(SIDE_REACH * width))] - self.ends[end])
            out = self.outward[end]
            return float(out[0] * there[1] - out[1] * there[0])

        # Each end's port to the left of the way out first; seen along the stretch from end 0 to
        # end 1, the left one at end 0 is on the right, at end 1 on the left.
        (a_left, a_right), (b_left, b_right) = (sorted(by_end[e], key=lambda q, e=e: -offset(q, e)) for e in (0, 1))
        apart = min(offset(a_left, 0) - offset(a_right, 0), offset(b_left, 1) - offset(b_right, 1))
        if apart < SIDE_APART * width:
            return None
        pairs = ((a_left, b_left), (a_right, b_right)) if crosses else ((a_left, b_right), (a_right, b_left))
        return {p: q for pair in pairs for p, q in (pair, pair[::-1])}


def side_by_side(graph: SkeletonGraph, view: View) -> Callable[[np.ndarray], bool]:
    """A test of whether the rope along a piece of skeleton is two ropes broad (two strands that
    touch along it), against the median breadth over the skeleton, most of which is one rope;
    never, without the rope mask."""
    if view.rope is None:
        return lambda path: False
    half = cv2.distanceTransform(view.rope.astype(np.uint8), cv2.DIST_L2, 5)  # px to the rope's edge

    def breadth(path: np.ndarray) -> float:
        return float(np.median(half[path[:, 0], path[:, 1]]))

    one_rope = breadth(np.vstack([st.path for st in graph.strands]))
    return lambda path: breadth(path) >= SIDE_BY_SIDE * one_rope


def band_strands(graph: SkeletonGraph, view: View) -> list[int]:
    """Strands between two different three-branch junctions where the rope is two ropes broad:
    where two strands run side by side, touching, the skeleton merges them into one between
    two Y junctions (a loop between two Y junctions is one rope broad)."""
    degree = {j: len(graph.ports(j)) for j in range(len(graph.junctions))}
    between = [
        k
        for k, st in enumerate(graph.strands)
        if None not in st.ends and st.ends[0] != st.ends[1] and degree[st.ends[0]] == degree[st.ends[1]] == 3
    ]
    broad = side_by_side(graph, view)
    return [k for k in between if broad(graph.strands[k].path)]


def merge_band(graph: SkeletonGraph, strand: int, view: View) -> tuple[SkeletonGraph, Band]:
    """The graph with the two Y junctions at the ends of ``strand`` made one junction of four
    branches (two strands side by side), centred where the merged rope is highest, so that
    a crossing hidden along it is measured there (:func:`strand_height`).  Rope lies on rope
    along it where its top, or the top at either Y, stands ``CROSSING_TOP`` times the lying rope:
    strands pressed side by side ride part-way up each other, 1.4-1.6 times."""
    path = graph.strands[strand].path
    a, b = graph.strands[strand].ends
    top = path[int(np.argmax(view.height(path)))].astype(float)
    lying = lying_top(graph, view)
    along = [*path, graph.junctions[a].centre, graph.junctions[b].centre]
    stacked = max(view.top_near(point, view.width) for point in along) >= CROSSING_TOP * lying
    junctions = list(graph.junctions)
    junctions[a] = Junction(top, junctions[a].region | junctions[b].region)
    strands = [
        Strand(st.path, tuple(a if e == b else e for e in st.ends)) for k, st in enumerate(graph.strands) if k != strand
    ]
    inward = [port_direction(graph, (strand, side), 1.5 * view.width) for side in (0, 1)]
    merged = SkeletonGraph(junctions, strands)
    twice = len(lifted_places(view, merged, a, lying)) > 1
    return merged, Band(a, (path[0], path[-1]), (-inward[0], -inward[1]), stacked, twice)


def join_bands(view: View, graph: SkeletonGraph) -> SkeletonGraph:
    """The graph with every band (:func:`band_strands`) whose strands cannot cross along it (no
    rope lies on rope there) made one junction: a touch, whose strands keep their sides
    (:meth:`Band.pairing`).  The bands left are read both ways by the candidate reader."""
    while True:
        for k in band_strands(graph, view):
            merged, band = merge_band(graph, k, view)
            if not band.stacked and band.pairing(merged, view.width, False) is not None:
                merged.junctions[band.junction] = replace(merged.junctions[band.junction], band=band)
                graph = merged
                break
        else:
            return graph


def split_two_in_one(
    view: View, graph: SkeletonGraph, skip: frozenset[int] = frozenset(), broad: frozenset[int] = frozenset()
) -> tuple[SkeletonGraph, dict[int, Pairing]]:
    """The graph with every four-branch junction that is two crossings in one (not in ``skip``)
    made two junctions, one at each place where rope lies on rope in a junction two ropes broad at
    its centre (or in ``broad``: two strands side by side along it), and the pairings that say how
    the strands pass them (:func:`_twin_branches`); the two pieces of rope between the places,
    which the skeleton merged, are drawn straight (not seen).  Raises :class:`Ambiguous`
    (TWO_IN_ONE) where rope lies on rope at two places or more but not as two crossings."""
    junctions, strands = list(graph.junctions), list(graph.strands)
    forced: dict[int, Pairing] = {}
    lying = lying_top(graph, view)
    for j in range(len(graph.junctions)):
        if j in skip or graph.junctions[j].band is not None or len(graph.ports(j)) != 4:
            continue
        if not (j in broad or two_ropes_broad(view, graph, j)):
            continue
        found = lifted_places(view, graph, j, lying)
        if len(found) < 2:
            continue
        places = [place for place, _ in found]
        branches = _twin_branches(graph, j, places, view.width)
        if branches is None or max(area for _, area in found) > ONE_CROSSING_AREA * view.width**2:
            where = view.table_xy(graph.junctions[j].centre)
            detail = f"junction {near(where)}: rope lies on rope at {len(places)} places in it, not two crossings"
            raise Ambiguous(TWO_IN_ONE, detail, where)
        second = len(junctions)
        pixels = np.argwhere(graph.junctions[j].region)
        nearer = pixels[np.hypot(*(pixels - places[1]).T) < np.hypot(*(pixels - places[0]).T)]
        region = np.zeros_like(graph.junctions[j].region)
        region[tuple(nearer.T)] = True
        junctions[j] = Junction(places[0], graph.junctions[j].region & ~region, twin=True)
        junctions.append(Junction(places[1], region, twin=True))
        between = np.round(np.linspace(*places, int(np.hypot(*(places[1] - places[0]))) + 2)).astype(int)
        forced[j], forced[second] = {}, {}
        for entry, exit_ in branches:
            k, side = exit_
            ends = list(strands[k].ends)
            ends[side] = second
            strands[k] = Strand(strands[k].path, (ends[0], ends[1]))
            strands.append(Strand(between, (j, second), seen=False))
            middle = len(strands) - 1
            forced[j].update({entry: (middle, 0), (middle, 0): entry})
            forced[second].update({(middle, 1): exit_, exit_: (middle, 1)})
    return SkeletonGraph(junctions, strands), forced


def _twin_branches(
    graph: SkeletonGraph, junction: int, places: list[np.ndarray], width: float
) -> list[tuple[tuple[int, int], tuple[int, int]]] | None:
    """How the two strands pass two crossings in one junction, one at each of two ``places``: for
    each, its branch beside the first place and its branch beside the second.  Each branch belongs
    to the place nearer it.  Each strand passes both crossings, so it comes in beside one place
    and leaves beside the other, by the branch next to its own round the junction (strands that
    cross twice part on the sides they came in on).  None unless two places each have two
    branches next to each other round the junction."""
    if len(places) != 2:
        return None
    around = ports_round(graph, junction, (places[0] + places[1]) / 2, 1.5 * width)
    place_of = {p: int(np.argmin([np.hypot(*(graph.leaving(p)[0] - c)) for c in places])) for p in around}
    first = [i for i, p in enumerate(around) if place_of[p] == 0]
    if len(first) != 2 or (first[1] - first[0]) not in (1, 3):
        return None
    branches = []
    for i in first:
        after = around[(i + 1) % 4]
        branches.append((around[i], after if place_of[after] == 1 else around[(i - 1) % 4]))
    return branches


def ports_round(graph: SkeletonGraph, junction: int, middle: np.ndarray, reach: float) -> list:
    """The junction's ports in order round ``middle`` (row, column), each where its branch is
    ``reach`` px out (the directions the branches leave in do not order them: two strands side
    by side leave in one direction, and two may leave so from the two ends of a long junction)."""

    def angle(port: tuple[int, int]) -> float:
        x, y = pixel_xy(_pixel_at(graph.leaving(port), reach) - middle)
        return float(np.arctan2(y, x))

    return sorted(graph.ports(junction), key=angle)


def _half_breadth(rope: np.ndarray, pixel: np.ndarray, radius: int) -> float:
    """Half the rope's breadth (px from its middle to its edge) at ``pixel`` (row, column), the
    most within 2 px of it, measured on the mask within ``radius`` px."""
    centre = np.round(pixel).astype(int)
    r0, c0 = np.maximum(centre - radius, 0)
    near = rope[r0 : centre[0] + radius + 1, c0 : centre[1] + radius + 1].astype(np.uint8)
    half = cv2.distanceTransform(near, cv2.DIST_L2, 5)
    at = centre - (r0, c0)
    return float(half[max(at[0] - 2, 0) : at[0] + 3, max(at[1] - 2, 0) : at[1] + 3].max())


# Rope widths past a T's centre, across its strand from the stem, where a tip gone through would
# show; how far (rope widths) from every skeleton strand rope there must lie to be that tip; and how
# far to either side of it (rope widths) the table must be bare for it to be one stub.
BEYOND = (1.0, 2.0)
OFF_STRANDS = 0.9
STUB_SIDE = 1.2

CLAMP_LEAD = 2.0  # rope widths over which a rope end is followed on into the clamp, and its direction taken
CLAMP_STUB = 4.0  # rope widths: a loose end this short at a junction by the clamp leaves the clamped end unknown


def tip_beyond(view: View, graph: SkeletonGraph, junction: int, stem: tuple[int, int]) -> bool:
    """A stub of rope lies on the far side of the strand, in line with the stem, that no skeleton
    strand explains: the tip went on under (or over) the strand, and only its stub, too short for
    the skeleton, shows.  A tip that touches the strand leaves the table bare there.  A stub is one
    rope wide with bare table beside it; rope there too is strands pressed into one blob, whose
    skeleton is sparse.  (Across a shallow T the far side lies on the strand itself.)"""
    if view.rope is None:
        return False
    x, y = port_direction(graph, stem, 1.5 * view.width)  # away from the junction, x right, y up
    across = view.width * np.array([y, -x])  # one rope width across the strand, in (row, col)
    side = STUB_SIDE * view.width * np.array([x, y])  # along the strand, in (row, col)
    probes = graph.junctions[junction].centre + np.outer(np.linspace(*BEYOND, 5), across)
    skeleton = np.vstack([st.path for st in graph.strands])

    def rope(point: np.ndarray) -> bool:
        r, c = np.round(point).astype(int)
        return bool(0 <= r < view.rope.shape[0] and 0 <= c < view.rope.shape[1] and view.rope[r, c])

    def stub(probe: np.ndarray) -> bool:
        return rope(probe) and not rope(probe + side) and not rope(probe - side)

    return any(stub(p) and np.hypot(*(skeleton - p).T).min() > OFF_STRANDS * view.width for p in probes)


def loose_ends(graph: SkeletonGraph) -> int:
    """Strand sides that end in no junction: rope ends (two, if the rope is seen whole)."""
    return sum(end is None for s in graph.strands for end in s.ends)


def free_touching_ends(
    graph: SkeletonGraph, view: View, wanted: int, where: Callable[[int], bool] | None = None
) -> SkeletonGraph | None:
    """Free up to ``wanted`` rope ends that touch another strand (None if there is none).

    A tip lying against a strand skeletonises as a T: a junction of three branches, and one
    loose end fewer than the rope's two.  The three-branch junctions (whose index passes
    ``where``) whose other two branches run straightest through them are taken as a strand
    with the tip against it: the third branch (the stem of the T) gets a loose end there, and
    ``prune`` rejoins the two.  Only where the depth image shows one rope's height at the
    junction: a tip that has slid a few millimetres under (or onto) the strand lifts it there,
    and that is a crossing."""
    candidates = []
    for j in range(len(graph.junctions)):
        ports = graph.ports(j)
        if len(ports) != 3 or (where is not None and not where(j)):
            continue
        dirs = {p: port_direction(graph, p, 1.5 * view.width) for p in ports}
        for stem in ports:
            a, b = (p for p in ports if p != stem)
            candidates.append((float(dirs[a] @ dirs[b]), j, stem))
    strands, used = list(graph.strands), set()
    for straight, j, (k, side) in sorted(candidates)[: wanted * 3]:
        if j in used or straight > -0.5 or len(used) >= wanted or not only_touching(view, graph, j):
            continue
        if tip_beyond(view, graph, j, (k, side)):
            continue
        used.add(j)
        ends = list(strands[k].ends)
        ends[side] = None
        strands[k] = Strand(strands[k].path, (ends[0], ends[1]))
    if not used:
        return None
    return prune_for(SkeletonGraph(graph.junctions, strands), view.width)


def strand_height(view: View, graph: SkeletonGraph, passage: Passage2D) -> float:
    """How high the passage's strand is just beside the crossing, on both sides; on the near
    side only where its other side starts much further from the crossing (two strands that run
    alongside from a crossing make one junction of their whole shared stretch, and the far
    end of that stretch says nothing of which lies on top); at one of two crossings split from
    one junction, on its seen side (:func:`twin_height`)."""
    ports = (passage.entry, passage.exit)
    centre = graph.junctions[passage.junction].centre
    if graph.junctions[passage.junction].twin:
        heights = [h for h in (twin_height(view, graph, port) for port in ports) if h is not None]
    else:
        seen = {port: port_height(view, graph, port) for port in ports}
        off = {port: float(np.hypot(*(graph.leaving(port)[0] - centre))) for port, h in seen.items() if h is not None}
        heights = [seen[port] for port in off if off[port] <= min(off.values()) + view.width]
    if not heights:
        where = view.table_xy(centre)
        raise Ambiguous(FLAT, f"crossing {near(where)}: no visible rope beside it to measure", where)
    return float(np.mean(heights))


def depth_pairing(view: View, graph: SkeletonGraph, junction: int, reach: float) -> dict | None:
    """Pair a crossing's four ports by height where their directions cannot (a shallow
    crossing, or strands bending in it): the upper strand's two branches rise to it, the lower
    strand's lie flat. Only if the two high ones stand clear of the two low ones, and lie
    opposite each other round the junction, as a crossing's strands alternate; else None."""
    ports = graph.ports(junction)
    heights = {p: port_height(view, graph, p) for p in ports}
    if len(ports) != 4 or None in heights.values():
        return None
    low_a, low_b, high_a, high_b = sorted(ports, key=heights.get)
    if heights[high_a] - heights[low_b] < MIN_HEIGHT_GAP:
        return None
    around, _ = ports_around(graph, junction, reach)
    if abs(around.index(high_a) - around.index(high_b)) != 2:
        return None
    return {high_a: high_b, high_b: high_a, low_a: low_b, low_b: low_a}


def passage_direction(graph: SkeletonGraph, passage: Passage2D, reach: float) -> np.ndarray:
    return port_direction(graph, passage.exit, reach) - port_direction(graph, passage.entry, reach)


MAX_FLAT = 2  # flat crossings read both ways at once by the candidate reader (4 readings at most)
# Rope widths from a crossing's centre, along each strand's line through it, where the lower
# strand has come out from under the upper one (half a width at a right angle) and the upper
# still lies on it: the heights there tell the two apart where the branches' heights do not.
LINE_NEAR = 0.7
LINE_FAR = 1.3
LINE_SAMPLES = 8  # points on each side; a side needs 3 of them on rope
# Rope widths: a strand's line is its direction this far out on its own branches; a shorter
# branch between two junctions makes them a cluster of crossings, where which branch continues
# which is as uncertain as which lies on top (fig1's default ravel, session 35).
LINE_BRANCH = 1.5


def line_heights(view: View, graph: SkeletonGraph, passage: Passage2D) -> tuple[float, float] | None:
    """The rope top on either side of the passage's crossing, along the straight line through
    its centre in the passage's direction (median over the rope pixels from ``LINE_NEAR`` to
    ``LINE_FAR`` widths out); None where a side leaves the rope (the strand bends away)."""
    direction = passage_direction(graph, passage, 1.5 * view.width)
    x, y = direction / max(float(np.linalg.norm(direction)), 1e-9)
    step = np.array([-y, x])  # (row, column) of the unit (x right, y up)
    centre = graph.junctions[passage.junction].centre
    out = np.linspace(LINE_NEAR, LINE_FAR, LINE_SAMPLES) * view.width
    sides = []
    for sign in (1.0, -1.0):
        pixels = np.round(centre + sign * out[:, None] * step).astype(int)
        inside = np.all((pixels >= 0) & (pixels < view.depth.shape), axis=1)
        pixels = pixels[inside]
        pixels = pixels[view.rope[pixels[:, 0], pixels[:, 1]]]
        if len(pixels) < 3:
            return None
        sides.append(float(np.median(view.height(pixels))))
    return sides[0], sides[1]


def upper_by_lines(
    view: View, graph: SkeletonGraph, a: Passage2D, b: Passage2D, clusters: bool = False
) -> Passage2D | None:
    """Which of a crossing's two passages is the upper one, told where the branches' heights
    are flat: rope lies on rope at the centre, and on both sides of it the upper strand's line
    stays ``MIN_HEIGHT_GAP`` higher than the lower's on either side (the lower has come out
    from under it; the upper still lies over it).  None if not both, if a line leaves the rope,
    or (unless ``clusters``) if a branch to another junction is shorter than ``LINE_BRANCH`` rope
    widths."""
    centre = graph.junctions[a.junction].centre
    if view.top_near(centre, view.width) < CROSSING_TOP * lying_top(graph, view):
        return None
    strands = [graph.strands[k] for k, _ in graph.ports(a.junction)]
    if not clusters and any(None not in st.ends and len(st.path) < LINE_BRANCH * view.width for st in strands):
        return None
    ha, hb = line_heights(view, graph, a), line_heights(view, graph, b)
    if ha is None or hb is None:
        return None
    if min(ha) - max(hb) >= MIN_HEIGHT_GAP:
        return a
    if min(hb) - max(ha) >= MIN_HEIGHT_GAP:
        return b
    return None


def read_states(
    view: View,
    graph: SkeletonGraph,
    passages: list[Passage2D],
    either: frozenset[int] = frozenset(),
    stories: bool = False,
) -> list[tuple[State, tuple[SeenCrossing, ...]]]:
    """The crossing state the walk's ``passages`` read, the upper strand at each crossing the
    higher one beside it, or where the branches are as high (each strand lifted by other rope
    beside it) the one whose line through the centre stays higher (:func:`upper_by_lines`; with
    ``stories``, the candidate reader's, which the expected states decide, at clusters of
    crossings too).  A crossing whose two strands the depth image does not tell apart either way
    is refused (FLAT), unless its junction is in ``either``: then it is read both ways, one
    reading each (at most ``MAX_FLAT`` such crossings)."""
    passages = [p for p in passages if p.crossing]
    visits: dict[int, list[int]] = {}
    for i, p in enumerate(passages):
        visits.setdefault(p.junction, []).append(i)
    orders: dict[int, list[tuple[int, int]]] = {}  # junction: the (upper, lower) passages it may have
    flat: Ambiguous | None = None
    for junction, (i, k) in visits.items():
        hi, hk = strand_height(view, graph, passages[i]), strand_height(view, graph, passages[k])
        if abs(hi - hk) >= MIN_HEIGHT_GAP:
            orders[junction] = [(i, k) if hi > hk else (k, i)]
            continue
        twin = graph.junctions[junction].twin
        upper = None if twin else upper_by_lines(view, graph, passages[i], passages[k], stories)
        if upper is not None:
            orders[junction] = [(i, k) if upper is passages[i] else (k, i)]
            continue
        where = view.table_xy(graph.junctions[junction].centre)
        gap = f"depth difference {abs(hi - hk) * 1000:.1f} mm below {MIN_HEIGHT_GAP * 1000:.1f} mm"
        flat = flat or Ambiguous(FLAT, f"crossing {near(where)}: {gap}", where)
        if junction not in either:
            raise flat
        orders[junction] = [(i, k), (k, i)]
    told = frozenset(j for j, options in orders.items() if len(options) > 1)
    if flat is not None and len(told) > MAX_FLAT:
        raise flat
    junctions = list(orders)
    return [
        _reading(view, graph, passages, dict(zip(junctions, chosen)), told)
        for chosen in itertools.product(*(orders[j] for j in junctions))
    ]


def _reading(
    view: View,
    graph: SkeletonGraph,
    passages: list[Passage2D],
    order: dict[int, tuple[int, int]],
    flat: frozenset[int],
) -> tuple[State, tuple[SeenCrossing, ...]]:
    """The state of ``passages`` (crossings only) with the (upper, lower) passage of each
    crossing junction as ``order`` gives it (the ``flat`` ones as a story tells it); the sign
    from the two strands' directions."""
    parts: dict[int, str] = {}
    signs: dict[int, int] = {}
    for junction, (upper, lower) in order.items():
        parts[upper], parts[lower] = "u", "l"
        d_u = passage_direction(graph, passages[upper], 1.5 * view.width)
        d_l = passage_direction(graph, passages[lower], 1.5 * view.width)
        signs[junction] = 1 if d_u[0] * d_l[1] - d_u[1] * d_l[0] > 0 else -1
    labels: dict[int, int] = {}
    out = []
    for i, p in enumerate(passages):
        labels.setdefault(p.junction, len(labels) + 1)
        out.append(Passage(labels[p.junction], parts[i], signs[p.junction]))
    seen = tuple(
        SeenCrossing(
            view.table_xy(graph.junctions[j].centre), graph.junctions[j].centre[::-1], label, signs[j], j in flat
        )
        for j, label in labels.items()
    )
    return State(tuple(out)), seen


def _components(mask: np.ndarray, least: int) -> list[np.ndarray]:
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    return [labels == k for k in range(1, count) if stats[k, cv2.CC_STAT_AREA] >= least]


def fill_pinholes(rope: np.ndarray, scale: float = 2.0, heights: np.ndarray | None = None) -> np.ndarray:
    """Fill holes in the rope mask smaller than ``scale`` rope widths squared: shading
    where the rope end meets the clamp, or where two strands touch. A real loop of rope
    encloses far more (the drawing keeps loops open several widths wide). With the rope-top
    ``heights`` (m, per pixel), a small hole is left open where the rope round it lies on
    rope at two places apart: the small eye between two crossings close together (a clasp),
    which filled would merge them into one junction."""
    inside = cv2.distanceTransform(rope.astype(np.uint8), cv2.DIST_L2, 3)
    width = 2.0 * float(np.percentile(inside[rope], 95)) if rope.any() else 0.0
    count, labels, stats, _ = cv2.connectedComponentsWithStats((~rope).astype(np.uint8), connectivity=4)
    filled = rope.copy()
    h, w = rope.shape
    grow = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * int(np.ceil(width)) + 1,) * 2)
    for k in range(1, count):
        x, y, bw, bh, area = stats[k]
        touches_border = x == 0 or y == 0 or x + bw == w or y + bh == h
        if touches_border or area >= scale * width * width:
            continue
        hole = labels == k
        if heights is not None and _between_crossings(hole, rope, heights, grow):
            continue
        filled[hole] = True
    return filled


def _between_crossings(hole: np.ndarray, rope: np.ndarray, heights: np.ndarray, grow: np.ndarray) -> bool:
    """The rope round ``hole`` lies on rope (TOUCH_HEIGHT times one rope's top) at two places apart."""
    ring = (cv2.dilate(hole.astype(np.uint8), grow) > 0) & rope
    if not ring.any():
        return False
    single = float(np.percentile(heights[ring], 20))
    lifted = ring & (heights >= TOUCH_HEIGHT * single)
    return cv2.connectedComponents(lifted.astype(np.uint8), connectivity=8)[0] - 1 >= 2


def find_rope(rgb: np.ndarray, heights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The rope mask (one piece, inside the image) and the clamp mask; ``heights`` (the rope
    top per pixel, from the depth image) keeps a clasp's small eye open (:func:`fill_pinholes`)."""
    rope, clamp = colour_mask(rgb, ROPE_HSV), colour_mask(rgb, CLAMP_HSV)
    pieces = _components(rope, 30)
    if not pieces:
        raise Ambiguous(HIDDEN, "no rope in view")
    if len(pieces) > 1:
        raise Ambiguous(HIDDEN, f"the rope is seen in {len(pieces)} pieces (something hides part of it)")
    if not clamp.any():
        raise Ambiguous(HIDDEN, "the left-end clamp is not in view, so E_l is unknown")
    rope = fill_pinholes(pieces[0], heights=heights)
    border = np.concatenate([rope[0], rope[-1], rope[:, 0], rope[:, -1]])
    if border.any():
        raise Ambiguous(HIDDEN, "the rope leaves the camera view")
    return rope, clamp


def left_end(graph: SkeletonGraph, clamp: np.ndarray, width: float, view: View | None = None) -> tuple[int, int]:
    """E_l: the loose end (strand and side) next to the clamp.  The side matters when one
    strand has both loose ends (no crossing): the walk must start at the clamped one."""
    loose = graph.ports(None)
    if len(loose) != 2:
        ends = [graph.leaving(port)[0] for port in loose[:6]]
        where = ", ".join(view.where(p) if view else f"pixel {p[::-1]}" for p in ends)
        raise Ambiguous(
            LOOSE_ENDS,
            f"the skeleton has {len(loose)} loose ends, not the rope's 2 (hidden, broken or touching rope): {where}",
            view.table_xy(ends[0]) if view and ends else None,
        )
    gaps = clamp_gaps(graph, loose, clamp)
    best = int(np.argmin(gaps))
    if gaps[best] > 3.0 * width:
        raise Ambiguous(END_UNKNOWN, "cannot tell which rope end is held by the clamp")
    if abs(gaps[0] - gaps[1]) >= width:
        return loose[best]
    # Both ends lie at the clamp (the free end has come to rest beside it): the clamped end is
    # the one that runs on into the clamp, since the clamp holds the rope along its axis.
    into = [port for port in loose if leads_into_clamp(graph, port, clamp, width)]
    if len(into) != 1:
        raise Ambiguous(END_UNKNOWN, "cannot tell which rope end is held by the clamp")
    return into[0]


def clamp_gaps(graph: SkeletonGraph, ports: list[tuple[int, int]], clamp: np.ndarray) -> list[float]:
    """Distance (px) from the rope end at each loose port to the nearest pixel of the clamp's marker."""
    marker = np.argwhere(clamp)
    return [float(np.hypot(*(marker - graph.leaving(port)[0]).T).min()) for port in ports]


def stub_at(graph: SkeletonGraph, junction: int, width: float) -> bool:
    """Whether a branch of ``junction`` is a loose end within CLAMP_STUB rope widths of it.

    At the clamp such a stub may be the free end's tip laid alongside the clamped end (a Y
    whose straightest pair is the clamped strand and the tip) or E_l itself beside a strand:
    the view does not say which branch continues which, so no end is freed there."""
    return any(
        None in graph.strands[k].ends and len(graph.strands[k].path) < CLAMP_STUB * width
        for k, _ in graph.ports(junction)
    )


def leads_into_clamp(graph: SkeletonGraph, port: tuple[int, int], clamp: np.ndarray, width: float) -> bool:
    """Whether the rope end at loose ``port``, carried straight on past its tip for up to
    CLAMP_LEAD rope widths, meets the clamp mask; its direction is taken over its last
    CLAMP_LEAD widths (:func:`port_direction`)."""
    if len(graph.leaving(port)) < 2:
        return False
    reach = CLAMP_LEAD * width
    inward = port_direction(graph, port, reach)  # x right, y up: from the tip into the rope
    onward = np.array([inward[1], -inward[0]])  # the other way, as (row, column)
    ahead = np.rint(graph.leaving(port)[0] + np.arange(1.0, reach)[:, None] * onward).astype(int)
    inside = np.all((ahead >= 0) & (ahead < clamp.shape), axis=1)
    return bool(clamp[ahead[inside, 0], ahead[inside, 1]].any())


@dataclass(frozen=True)
class Trace:
    """The rope as the eye traced it: its skeleton graph, the passages from E_l, and the
    crossing state read from them."""

    view: View
    graph: SkeletonGraph
    start: tuple[int, int]  # E_l: the strand that holds it and its side
    passages: list[Passage2D]
    state: State
    crossings: tuple[SeenCrossing, ...]

    @property
    def flat(self) -> bool:
        """Whether a story, not the depth image, says which strand is on top at a crossing."""
        return any(c.flat for c in self.crossings)


@dataclass(frozen=True)
class RopeGraph:
    """The rope as the skeleton shows it, before any walk: the view, the pruned skeleton graph
    (E_l freed where a strand lies against it at the clamp) and the clamp mask."""

    view: View
    graph: SkeletonGraph
    clamp: np.ndarray


def trace_rope(
    rgb: np.ndarray,
    depth: np.ndarray,
    camera: Camera,
    adjust: Callable[[SkeletonGraph, View], SkeletonGraph] | None = None,
) -> Trace:
    """Mask, skeleton, graph and the walk from E_l; raises :class:`Ambiguous`.

    ``adjust`` may rework the pruned skeleton graph (given the view, which knows the rope
    width) before the walk, e.g. to free a rope end that touches a strand."""
    seen = rope_graph(rgb, depth, camera)
    graph = adjust(seen.graph, seen.view) if adjust is not None else seen.graph
    return walk_rope(seen.view, graph, seen.clamp)


def rope_graph(rgb: np.ndarray, depth: np.ndarray, camera: Camera) -> RopeGraph:
    """Mask, skeleton and pruned skeleton graph of the rope; raises :class:`Ambiguous`."""
    rope, clamp = find_rope(rgb, camera.position[2] - depth)
    skeleton = skeletonize(rope)
    width = float(rope.sum()) / max(int(skeleton.sum()), 1)
    view = View(depth, camera, width, rope)
    seen_length = float(skeleton.sum()) * camera.metres_per_pixel
    if seen_length < MIN_ROPE_LENGTH:
        raise Ambiguous(
            HIDDEN,
            f"only {seen_length:.2f} m of rope in view, less than the {MIN_ROPE_LENGTH} m any rope here has: "
            "the rest is hidden or gone",
        )
    graph = prune_for(skeleton_graph(skeleton, merge=0.5 * width), width)
    if loose_ends(graph) < 2:
        # E_l is where the clamp is: a strand lying against the clamped end hides that end.
        marker = np.argwhere(clamp)

        def by_clamp(j: int) -> bool:  # asked only of three-branch junctions, as before
            beside = np.hypot(*(marker - graph.junctions[j].centre).T).min() < 2.0 * width
            return beside and not stub_at(graph, j, width)

        at_clamp = free_touching_ends(graph, view, 1, by_clamp)
        graph = at_clamp if at_clamp is not None else graph
    return RopeGraph(view, join_bands(view, graph), clamp)


Pairing = dict[tuple[int, int], tuple[int, int]]  # port -> the port the rope leaves a junction by


def walk_rope(view: View, graph: SkeletonGraph, clamp: np.ndarray, forced: dict[int, Pairing] | None = None) -> Trace:
    """The walk from E_l over ``graph`` and its reading; ``forced`` gives some junctions their
    pairing (a reading of a junction the eye cannot pair alone, :mod:`knotasp.sim.hypotheses`)."""
    forced = forced or {}
    graph, split = split_two_in_one(view, graph, frozenset(forced))
    forced = {**forced, **split}
    pairings = _pairings(view, graph, False, forced)
    start = left_end(graph, clamp, view.width, view)
    try:
        passages, (state, crossings) = _follow(view, graph, start, *pairings)
    except Uncovered:
        # Every walk left rope out: a flat X may be two bends that touch, )(, not a crossing
        # pressed flat (which the walk would cover and the depth check refuse).
        passages, (state, crossings) = _follow(view, graph, start, *_pairings(view, graph, True, forced))
    return Trace(view, graph, start, passages, state, crossings)


def every_walk(
    view: View,
    graph: SkeletonGraph,
    clamp: np.ndarray,
    forced: dict[int, Pairing],
    touching: frozenset[int] = frozenset(),
    broad: frozenset[int] = frozenset(),
) -> list[Trace]:
    """Every walk from E_l that covers the rope and can be read, strands that touch followed
    every way round (:func:`touch_pairings` with ``either``) and a flat crossing read both ways
    (:func:`read_states`); the forced junctions in ``touching`` are passed without a crossing,
    and those in ``broad`` are two strands side by side, two crossings if rope lies on rope at
    two places (:func:`split_two_in_one`).  Raises :class:`Ambiguous` if there is none."""
    # A crossing the skeleton shows may be read both ways where it is flat; one a story made
    # (``forced``: a rope end's tip through a strand, two strands crossing along a band) may not.
    graph, split = split_two_in_one(view, graph, frozenset(forced), broad)
    either = frozenset(range(len(graph.junctions))) - forced.keys()
    forced = {**forced, **split}
    start = left_end(graph, clamp, view.width, view)
    choices, touches = _pairings(view, graph, False, forced, either=True)
    walks, errors = _walks(view, graph, start, choices, touches | touching, either)
    if not walks:
        raise next((error for error in errors if not isinstance(error, Uncovered)), errors[0])
    return [Trace(view, graph, start, passages, state, crossings) for passages, (state, crossings) in walks]


def _pairings(
    view: View, graph: SkeletonGraph, kiss: bool, forced: dict[int, Pairing], either: bool = False
) -> tuple[dict[int, list[dict]], frozenset[int]]:
    """How the ports of every junction may pair up, and which junctions are touches."""
    width = view.width
    # The rope top of rope on the table, once per view (only a junction of four branches needs it).
    lying = lying_top(graph, view) if any(len(graph.ports(j)) == 4 for j in range(len(graph.junctions))) else 0.0
    # Four branches with one rope's height between them: strands touching, not crossing.
    choices: dict[int, list[dict]] = {j: [pairing] for j, pairing in forced.items()}
    touches = set()
    for j, junction in enumerate(graph.junctions):
        if j in forced:
            continue
        ports = graph.ports(j)
        if junction.band is not None:  # (its sides are clear: :func:`join_bands`)
            choices[j] = [junction.band.pairing(graph, width, crosses=False)]
            touches.add(j)
            continue
        # Strands pressed together without one lying on the other touch too.
        flat = len(ports) == 4 and (only_touching(view, graph, j) or not rope_on_rope(view, graph, j, lying))
        touch = touch_pairings(graph, j, 1.5 * width, kiss, either) if flat else []
        if touch:
            choices[j] = touch
            touches.add(j)
        elif ports:
            try:
                choices[j] = [pair_ports(graph, j, 1.5 * width, view.table_xy(junction.centre))]
            except Ambiguous:
                # The candidate reader reads a shallow crossing as a crossing (the expected
                # states decide): its strands alternate round it and run on through it.
                pairing = depth_pairing(view, graph, j, 1.5 * width)
                if pairing is None and either and len(ports) == 4:
                    pairing = through_pairing(graph, j, 1.5 * width)
                if pairing is None:
                    raise
                choices[j] = [pairing]
    return choices, frozenset(touches)


def through_pairing(graph: SkeletonGraph, junction: int, reach: float) -> Pairing | None:
    """The four ports of a junction paired as a crossing's strands, each with the port opposite
    it round the junction, if both strands then run on through it bending less than 60 degrees
    on the whole (else None: a clasp, two crossings the skeleton made one, pairs neighbours)."""
    (a, b, c, d), dirs = ports_around(graph, junction, reach)
    if float(dirs[a] @ dirs[c]) + float(dirs[b] @ dirs[d]) > THROUGH:
        return None
    return {a: c, c: a, b: d, d: b}


MAX_OPEN_TOUCHES = 3  # touches with two possible pairings tried together (2**3 walks at most)


def _follow(
    view: View, graph: SkeletonGraph, start: int, choices: dict[int, list[dict]], touches: frozenset[int]
) -> tuple[list[Passage2D], tuple[State, tuple[SeenCrossing, ...]]]:
    """The walk from E_l and its reading; where touching strands pair up two ways, every
    combination is walked and kept only if it covers the rope and can be read: all that
    remain must give one state."""
    walks, errors = _walks(view, graph, start, choices, touches)
    open_ = [j for j, options in choices.items() if len(options) > 1]
    if not walks:  # a walk refused for what it read outweighs one that left rope out
        raise next((error for error in errors if not isinstance(error, Uncovered)), errors[0])
    if len({reading[0] for _, reading in walks}) > 1:
        places = ", ".join(view.where(graph.junctions[j].centre) for j in open_)
        where = view.table_xy(graph.junctions[open_[0]].centre)
        raise Ambiguous(TOUCHING, f"strands touching {places} can be followed in ways that read differently", where)
    return walks[0]


def _walks(
    view: View,
    graph: SkeletonGraph,
    start: int,
    choices: dict[int, list[dict]],
    touches: frozenset[int],
    either: frozenset[int] | None = None,
) -> tuple[list, list[Ambiguous]]:
    """Every combination of the junctions' pairings walked from E_l: the walks that cover the
    rope and can be read, with their readings, and why the others cannot.  With ``either``, the
    candidate reader's walk: a flat crossing at a junction in it is read both ways
    (:func:`read_states`, with its ``stories``)."""
    open_ = [j for j, options in choices.items() if len(options) > 1]
    if len(open_) > MAX_OPEN_TOUCHES:
        where = view.table_xy(graph.junctions[open_[0]].centre)
        raise Ambiguous(TOUCHING, f"{len(open_)} places where strands touch and could part two ways", where)
    fixed = {j: options[0] for j, options in choices.items() if len(options) == 1}
    walks: list = []
    errors: list[Ambiguous] = []
    for combination in itertools.product(*(choices[j] for j in open_)):
        pairing = {**fixed, **dict(zip(open_, combination))}
        try:
            passages = trace(graph, start, pairing, touches)
            readings = read_states(view, graph, passages, either or frozenset(), either is not None)
            walks += [(passages, reading) for reading in readings]
        except Ambiguous as error:
            errors.append(error)
    return walks, errors


def perceive(rgb: np.ndarray, depth: np.ndarray, camera: Camera) -> Perception:
    """Crossing state (relabelled) from the top camera's RGB and depth images only."""
    try:
        seen = trace_rope(rgb, depth, camera)
    except Ambiguous as why:
        return Perception(None, [str(why)], unsure=why.unsure)
    return Perception(seen.state, [], seen.crossings)
