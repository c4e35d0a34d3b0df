"""Reading a view by checking candidate states: the eye's readings of every three-branch junction,
kept only where exactly one candidate the runner expects explains the image.

A rope end against or on a strand skeletonises as a T: three branches, not a crossing's four.
Two stories explain a T, and the image alone rarely tells them apart at the millimetre that
matters: the tip stops at the strand (*touch*: the stem ends there, no crossing), or the tip
has just passed the strand's centre line (*cross*: a crossing whose stem ends right beyond it,
upper or lower as the depth image says).  Two strands that run side by side, touching, make one
skeleton strand between two Y junctions (a *band*): they pass each other along it without a
crossing, or cross along it, which the side each leaves it on tells (the plain eye already
reads a band on which no rope lies on rope as a touch, :func:`knotasp.sim.eye.join_bands`).
Every combination of stories over the bands and the T junctions is walked from E_l as the
plain eye walks (:func:`knotasp.sim.eye.walk_rope`); a combination whose walk leaves rope out does not
explain the image.  A crossing whose strands the depth image does not tell apart (a loop pulled
tight, a strand pressed into the one under it) is read with either on top; as two strands side
by side can look the same, such a reading may only confirm the state last seen.  The
runner knows which states are likely (the plan's next state, the state it came from and their
one-step neighbours): a candidate is accepted only if it explains the image and no other
candidate does.  Otherwise the eye stays unsure.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from knotasp.sim import eye
from knotasp.sim.world import Camera

from knotasp.notation import State
from knotasp.solver import Setting, successors

MAX_TEES = 3  # three-branch junctions read both ways at once (at most 4**3 walks)
GROOVE_RUN = 1.3  # rope widths of a branch whose breadth tells a groove (as far as its height is taken)
STRAIGHT_THROUGH = -0.5  # cosine: the two branches of a T's strand run on through it (120 degrees or more)
# What the plain eye is unsure of where a T junction may be read both ways.
READ_BOTH_WAYS = (eye.THREE_BRANCH, eye.LOOSE_ENDS, eye.UNCOVERED, eye.SHALLOW, eye.FLAT, eye.TOUCHING)
NEIGHBOUR_OPS = ("UO_I", "UO_II", "UO_IV", "AO_III")  # one-step neighbours of a candidate: any uncrossing move


@dataclass(frozen=True)
class Story:
    """How one three-branch junction is read: its stem (the rope end) touches or crosses the
    strand; or how two strands that run side by side (a band, ``stem`` None) pass each other:
    crossing along it or not."""

    junction: int
    stem: tuple[int, int] | None  # port of the stem's strand, in the graph the story is told on
    crosses: bool


def neighbours(state: State) -> list[State]:
    """The states one uncrossing move (UO_I, UO_II, UO_IV or AO_III) away from ``state``."""
    return [after for _, after in successors(state, Setting(NEIGHBOUR_OPS))]


def stems(graph: eye.SkeletonGraph, junction: int, view: eye.View) -> list[tuple[int, int]]:
    """The ports of a three-branch junction that may be a rope end: the other two run on
    straight through it, at one height (one strand, lying on the table or lifted over the tip).
    A branch whose skeleton runs in the groove between two ropes side by side (the rope end
    laid along the strand) is lower than any rope's top: with the other branch not lifted,
    the strand lies on the table."""
    ports = graph.ports(junction)
    if len(ports) != 3:
        return []
    dirs = {p: eye.port_direction(graph, p, 1.5 * view.width) for p in ports}
    heights = {p: eye.port_height(view, graph, p) for p in ports}
    broad, lying, run = eye.side_by_side(graph, view), eye.lying_top(graph, view), int(GROOVE_RUN * view.width)

    def groove(port: tuple[int, int]) -> bool:
        path = graph.leaving(port)
        return len(path) > 2 * run and broad(path[:run])

    out = []
    for stem in ports:
        a, b = (p for p in ports if p != stem)
        if None in (heights[a], heights[b]) or float(dirs[a] @ dirs[b]) > STRAIGHT_THROUGH:
            continue
        low, high = sorted((a, b), key=heights.get)
        on_table = groove(low) and heights[high] < lying + eye.MIN_HEIGHT_GAP
        if heights[high] - heights[low] < eye.MIN_HEIGHT_GAP or on_table:
            out.append(stem)
    return out


def tees(graph: eye.SkeletonGraph) -> list[int]:
    return [j for j in range(len(graph.junctions)) if len(graph.ports(j)) == 3]


def _touch(graph: eye.SkeletonGraph, touches: Sequence[Story], width: float) -> eye.SkeletonGraph:
    """The graph with the stems of ``touches`` ending where they meet their strand."""
    strands = list(graph.strands)
    for story in touches:
        k, side = story.stem
        ends = list(strands[k].ends)
        ends[side] = None
        strands[k] = eye.Strand(strands[k].path, (ends[0], ends[1]))
    return eye.prune_for(eye.SkeletonGraph(graph.junctions, strands), width)


def _cross(
    graph: eye.SkeletonGraph, crossings: Sequence[Story], width: float
) -> tuple[eye.SkeletonGraph, dict[int, eye.Pairing]]:
    """The graph with every stem of ``crossings`` going on through its junction into a tip
    (a one-pixel strand with a loose end, one rope ``width`` on, so that it has a direction),
    and the pairings that say so."""
    strands = list(graph.strands)
    forced: dict[int, eye.Pairing] = {}
    for story in crossings:
        j = story.junction
        a, b = (p for p in graph.ports(j) if p != story.stem)
        x, y = eye.port_direction(graph, story.stem, 1.5 * width)  # away from the junction, x right, y up
        tip = np.round(graph.junctions[j].centre + width * np.array([y, -x])).astype(int)[None, :]
        strands.append(eye.Strand(tip, (j, None)))
        beyond = (len(strands) - 1, 0)
        forced[j] = {story.stem: beyond, beyond: story.stem, a: b, b: a}
    return eye.SkeletonGraph(graph.junctions, strands), forced


@dataclass(frozen=True)
class Telling:
    """One combination of stories: the graph it gives, the pairings it forces at junctions, and
    the junctions it says are passed without a crossing (strands side by side)."""

    stories: tuple[Story, ...]
    graph: eye.SkeletonGraph
    forced: dict[int, eye.Pairing]
    touching: frozenset[int]
    twice: frozenset[int]  # bands whose strands cross at two places along them (not forced)


def _stories(seen: eye.RopeGraph) -> Iterator[Telling]:
    """Every way of reading the bands (left as the skeleton has them, or two strands side by
    side that cross along it or not) and then the T junctions (touch first, then cross on the
    graph left)."""
    graph, view = seen.graph, seen.view
    bands = eye.band_strands(graph, view)[:MAX_TEES]
    for readings in itertools.product(*([None, False, True] for _ in bands)):
        merged, told = graph, []
        for k, crosses in sorted(zip(bands, readings), reverse=True):  # later strands first: indices hold
            if crosses is not None:
                merged, band = eye.merge_band(merged, k, view)
                told.append((band, crosses))
        # Strands that only touch along a band lie one rope high all along it.
        if not any(band.stacked and not crosses for band, crosses in told):
            yield from _tee_stories(merged, view, told)


def _tee_stories(graph: eye.SkeletonGraph, view: eye.View, bands: Sequence[tuple[eye.Band, bool]]) -> Iterator[Telling]:
    """Every way of reading the T junctions of ``graph`` (none if there are too many), with the
    ``bands`` read as they say."""
    found = tees(graph)
    if len(found) > MAX_TEES:
        return
    # A stem whose tip shows beyond the strand went through it: it cannot merely touch.
    options = [
        [Story(j, s, False) for s in stems(graph, j, view) if not eye.tip_beyond(view, graph, j, s)] + [None]
        for j in found
    ]
    for touching in itertools.product(*options):
        touches = [story for story in touching if story is not None]
        touched = _touch(graph, touches, view.width) if touches else graph
        crossing = [[Story(j, s, True) for s in stems(touched, j, view)] for j in tees(touched)]
        for crossings in itertools.product(*crossing):
            crossed, forced = _cross(touched, crossings, view.width)
            # Strands that cross along a band where rope lies on rope at two places cross at
            # both, and keep their sides: the eye splits it into two crossings.
            twice = frozenset(band.junction for band, crosses in bands if crosses and band.twice)
            pairings = {
                band.junction: band.pairing(crossed, view.width, crosses)
                for band, crosses in bands
                if band.junction not in twice
            }
            if None in pairings.values():
                continue
            told = tuple(Story(band.junction, None, crosses) for band, crosses in bands)
            along = frozenset(band.junction for band, crosses in bands if not crosses)
            yield Telling((*told, *touches, *crossings), crossed, {**forced, **pairings}, along, twice)


@dataclass(frozen=True)
class Readings:
    """The readings of a view: the plain one if it is clear, else one per story that explains it."""

    traces: tuple[eye.Trace, ...]
    stories: tuple[tuple[Story, ...], ...]
    unsure: eye.Unsure | None  # what the plain eye was unsure of (None if it read the view)

    @property
    def states(self) -> set[State]:
        return {t.state.relabelled() for t in self.traces}


def readings(rgb: np.ndarray, depth: np.ndarray, camera: Camera) -> Readings:
    """The plain eye's reading, or (where it is unsure at a three-branch junction) every
    reading of the junctions that explains the image."""
    try:
        seen = eye.rope_graph(rgb, depth, camera)
    except eye.Ambiguous as why:
        return Readings((), (), why.unsure)
    try:
        return Readings((eye.walk_rope(seen.view, seen.graph, seen.clamp),), ((),), None)
    except eye.Ambiguous as why:
        first = why.unsure
    if first.kind not in READ_BOTH_WAYS:
        return Readings((), (), first)
    traces, told = [], []
    for telling in _stories(seen):
        try:
            walks = eye.every_walk(
                seen.view, telling.graph, seen.clamp, telling.forced, telling.touching, telling.twice
            )
        except eye.Ambiguous:
            continue
        traces += walks
        told += [telling.stories] * len(walks)
    return Readings(tuple(traces), tuple(told), first)


def only_fit(found: Readings, candidates: Sequence[State], current: State | None = None) -> eye.Trace | None:
    """The reading of ``found`` whose state is one of ``candidates``, if exactly one state is.

    Where only readings that put a flat crossing's strands one way round (a story: the depth
    refused to tell) give it, it must be ``current``, the state the rope was last seen in: a
    flat crossing may be a crossing pressed flat or two strands side by side, so such a reading
    may say that nothing changed, never what changed."""
    wanted = {c.relabelled() for c in candidates}
    fits = [t for t in found.traces if t.state.relabelled() in wanted]
    if len({t.state.relabelled() for t in fits}) != 1:
        return None
    fit = min(fits, key=lambda t: t.flat)
    if fit.flat and (current is None or fit.state.relabelled() != current.relabelled()):
        return None
    return fit


def read_with_candidates(
    rgb: np.ndarray, depth: np.ndarray, camera: Camera, candidates: Sequence[State], current: State | None = None
) -> eye.Perception:
    """The crossing state of the view if the plain eye reads it, or if exactly one of
    ``candidates`` explains it (:func:`only_fit`, ``current`` the state last seen); else no
    state, with what is unclear."""
    found = readings(rgb, depth, camera)
    trace = found.traces[0] if found.unsure is None else only_fit(found, candidates, current)
    if trace is not None:
        return eye.Perception(trace.state, [], trace.crossings)
    wanted = {c.relabelled() for c in candidates}
    count = len({t.state.relabelled() for t in found.traces if t.state.relabelled() in wanted})
    unsure = found.unsure
    detail = f"{unsure.detail} ({count} of the {len(wanted)} candidate states explain the view)"
    unsure = eye.Unsure(unsure.kind, unsure.where, detail)
    return eye.Perception(None, [detail], unsure=unsure)
