"""Reading a view by checking candidate states: the eye's readings of every three-branch junction,
kept only where exactly one candidate the runner expects explains the image.

A rope end against or on a strand skeletonises as a T: three branches, not a crossing's four.
Two stories explain a T, and the image alone rarely tells them apart at the millimetre that
matters: the tip stops at the strand (*touch*: the stem ends there, no crossing), or the tip
has just passed the strand's centre line (*cross*: a crossing whose stem ends right beyond it,
upper or lower as the depth image says).  Every combination of stories over the T junctions is
walked from E_l as the plain eye walks (:func:`knotasp.sim.eye.walk_rope`); a combination
whose walk leaves rope out, or whose depth cannot be read, does not explain the image.  The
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
STRAIGHT_THROUGH = -0.5  # cosine: the two branches of a T's strand run on through it (120 degrees or more)
# What the plain eye is unsure of where a T junction may be read both ways.
READ_BOTH_WAYS = (eye.THREE_BRANCH, eye.LOOSE_ENDS, eye.UNCOVERED, eye.SHALLOW, eye.TOUCHING)
NEIGHBOUR_OPS = ("UO_I", "UO_II", "UO_IV", "AO_III")  # one-step neighbours of a candidate: any uncrossing move


@dataclass(frozen=True)
class Story:
    """How one three-branch junction is read: its stem (the rope end) touches or crosses the strand."""

    junction: int
    stem: tuple[int, int]  # port of the stem's strand, in the graph the story is told on
    crosses: bool


def neighbours(state: State) -> list[State]:
    """The states one uncrossing move (UO_I, UO_II, UO_IV or AO_III) away from ``state``."""
    return [after for _, after in successors(state, Setting(NEIGHBOUR_OPS))]


def stems(graph: eye.SkeletonGraph, junction: int, view: eye.View) -> list[tuple[int, int]]:
    """The ports of a three-branch junction that may be a rope end: the other two run on
    straight through it, at one height (one strand, lying on the table or lifted over the tip)."""
    ports = graph.ports(junction)
    if len(ports) != 3:
        return []
    dirs = {p: eye.port_direction(graph, p, 1.5 * view.width) for p in ports}
    heights = {p: eye.port_height(view, graph, p) for p in ports}
    out = []
    for stem in ports:
        a, b = (p for p in ports if p != stem)
        level = None not in (heights[a], heights[b]) and abs(heights[a] - heights[b]) < eye.MIN_HEIGHT_GAP
        if level and float(dirs[a] @ dirs[b]) <= STRAIGHT_THROUGH:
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


def _alongside(graph: eye.SkeletonGraph, view: eye.View) -> list[int]:
    """Strands between two different three-branch junctions: where two strands run side by
    side, touching, the skeleton merges them into one between two Y junctions."""
    degree = {j: len(graph.ports(j)) for j in range(len(graph.junctions))}
    return [
        k
        for k, st in enumerate(graph.strands)
        if None not in st.ends and st.ends[0] != st.ends[1] and degree[st.ends[0]] == degree[st.ends[1]] == 3
    ]


def _merge(graph: eye.SkeletonGraph, strand: int, view: eye.View) -> eye.SkeletonGraph:
    """The graph with the two Y junctions at the ends of ``strand`` made one junction of four
    branches (two strands side by side), centred where the merged rope is highest, so that
    a crossing hidden along it is measured (:func:`knotasp.sim.eye.only_touching`)."""
    path = graph.strands[strand].path
    a, b = graph.strands[strand].ends
    top = path[int(np.argmax(view.height(path)))].astype(float)
    junctions = list(graph.junctions)
    junctions[a] = eye.Junction(top, junctions[a].region | junctions[b].region)
    strands = [
        eye.Strand(st.path, tuple(a if e == b else e for e in st.ends))
        for k, st in enumerate(graph.strands)
        if k != strand
    ]
    return eye.SkeletonGraph(junctions, strands)


def _stories(seen: eye.RopeGraph) -> Iterator[tuple[tuple[Story, ...], eye.SkeletonGraph, dict[int, eye.Pairing]]]:
    """Every way of reading the T junctions (touch first, then cross on the graph left), with
    the graph and the forced pairings each gives; raises :class:`eye.Ambiguous` if too many."""
    graph, view = seen.graph, seen.view
    for merges in itertools.product(*([False, True] for _ in _alongside(graph, view)[:MAX_TEES])):
        merged = graph
        for k in sorted((k for k, m in zip(_alongside(graph, view), merges) if m), reverse=True):
            merged = _merge(merged, k, view)
        yield from _tee_stories(merged, view)


def _tee_stories(
    graph: eye.SkeletonGraph, view: eye.View
) -> Iterator[tuple[tuple[Story, ...], eye.SkeletonGraph, dict[int, eye.Pairing]]]:
    """Every way of reading the T junctions of ``graph`` (none if there are too many)."""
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
            yield (*touches, *crossings), crossed, forced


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
    for stories, graph, forced in _stories(seen):
        try:
            walks = eye.every_walk(seen.view, graph, seen.clamp, forced)
        except eye.Ambiguous:
            continue
        traces += walks
        told += [stories] * len(walks)
    return Readings(tuple(traces), tuple(told), first)


def only_fit(found: Readings, candidates: Sequence[State]) -> eye.Trace | None:
    """The reading of ``found`` whose state is one of ``candidates``, if exactly one state is."""
    wanted = {c.relabelled() for c in candidates}
    fits = [t for t in found.traces if t.state.relabelled() in wanted]
    return fits[0] if len({t.state.relabelled() for t in fits}) == 1 else None


def read_with_candidates(
    rgb: np.ndarray, depth: np.ndarray, camera: Camera, candidates: Sequence[State]
) -> eye.Perception:
    """The crossing state of the view if the plain eye reads it, or if exactly one of
    ``candidates`` explains it (:func:`readings`); else no state, with what is unclear."""
    found = readings(rgb, depth, camera)
    trace = found.traces[0] if found.unsure is None else only_fit(found, candidates)
    if trace is not None:
        return eye.Perception(trace.state, [], trace.crossings)
    wanted = {c.relabelled() for c in candidates}
    count = len({t.state.relabelled() for t in found.traces if t.state.relabelled() in wanted})
    unsure = found.unsure
    detail = f"{unsure.detail} ({count} of the {len(wanted)} candidate states explain the view)"
    unsure = eye.Unsure(unsure.kind, unsure.where, detail)
    return eye.Perception(None, [detail], unsure=unsure)
