"""Pictures of a state graph, laid out like the paper's Figs. 4 and 9.

The states stand in levels by number of crossings (:mod:`knotasp.layers` orders
each level); every node shows its S-number and a small drawing of the rope (from
:mod:`knotasp.drawing`), every edge its operation. A chosen plan can be drawn
bold. Drawn with matplotlib alone: no system Graphviz is needed.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from knotasp.graph import Graph
from knotasp.layers import layout
from knotasp.notation import State
from knotasp.solver import Plan
from knotasp.usage import UsageError

HIGHLIGHT = "#d62728"
EDGE = "#555555"
NODE_WIDTH, NODE_HEIGHT = 1.0, 1.15  # inches: a rope thumbnail and its S-number
COLUMN, LEVEL = 1.7, 2.0  # inches between node centres in a level, and between levels
PORT_GAP = 0.12  # inches between the edges leaving (or entering) one side of a node
LABEL_AT = 0.4  # an edge's label stands this far along it from its source (the middles crowd)
DPI = 110


class PictureError(UsageError):
    """The picture could not be made (missing matplotlib, unknown format): reported as bad input."""


def _drawing(state: State):
    """The rope drawing of a node (None for the straight rope, False if none was found)."""
    from knotasp.drawing import DrawingError, draw_curve, rope_length_for

    try:
        return draw_curve(state, length=rope_length_for(state.size)) if state.size else None
    except DrawingError:
        return False


def _drawings(states: list[State], progress: Callable[[str], None] | None):
    """Drawings of all nodes, found in parallel: this is most of a picture's time."""
    found = []
    with ProcessPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for i, drawing in enumerate(pool.map(_drawing, states)):
            if progress:
                progress(f"drawing states: {i + 1} of {len(states)}")
            found.append(drawing)
    return found


def _plan_edges(graph: Graph, plan: Plan | None) -> set[tuple[int, int]]:
    if plan is None:
        return set()
    names = [graph.find(s) for s in plan.states]
    return set(zip(names, names[1:]))


def _levels(graph: Graph) -> list[list[int]]:
    """Node indices per level, top first: the start state's level on top."""
    by_size: dict[int, list[int]] = {}
    for i, state in enumerate(graph.states):
        by_size.setdefault(state.size, []).append(i)
    return [by_size[size] for size in sorted(by_size, reverse=graph.first_number == 1)]


def _inches(column: float, level: int, levels: int, half: float) -> tuple[float, float]:
    return (column + half) * COLUMN, (levels - level - 0.5) * LEVEL


def _arrows(graph: Graph) -> dict[tuple[int, int], str]:
    """One arrow per pair of states, labelled with every operation between them (typed counts keep several)."""
    labels: dict[tuple[int, int], list[str]] = {}
    for t in graph.transitions:
        labels.setdefault((t.source, t.target), []).append(str(t.step))
    return {edge: "\n".join(names) for edge, names in labels.items()}


def _routes(
    graph: Graph, edges: list[tuple[int, int]]
) -> tuple[dict[int, tuple[float, float]], list[list[tuple[float, float]]]]:
    """Node centres, and each edge's points from source centre to target centre, in inches (y upwards)."""
    levels = _levels(graph)
    laid = layout(levels, edges)
    columns = [column for column, _ in laid.nodes.values()] + [c for bends in laid.bends.values() for c, _ in bends]
    half = max(-min(columns), max(columns)) + 0.5
    centres = {i: _inches(*where, len(levels), half) for i, where in laid.nodes.items()}
    routes = [
        [centres[a], *(_inches(*where, len(levels), half) for where in laid.bends.get(k, ())), centres[b]]
        for k, (a, b) in enumerate(edges)
    ]
    return centres, routes


def _ports(edges: list[tuple[int, int]], routes: list[list[tuple[float, float]]]) -> list[tuple[float, float]]:
    """Horizontal offsets where each edge leaves its source and enters its target.

    The edges at one side of a node are spread along it in the order of where they go next,
    so that they neither meet in one point nor cross at the node.
    """
    sides: dict[tuple[int, bool], list[tuple[float, int, int]]] = {}
    for k, ((source, target), route) in enumerate(zip(edges, routes)):
        ya, yb = route[0][1], route[-1][1]
        if abs(ya - yb) > 1e-9:
            sides.setdefault((source, yb < ya), []).append((route[1][0], k, 0))
            sides.setdefault((target, ya < yb), []).append((route[-2][0], k, 1))
    offsets = [[0.0, 0.0] for _ in routes]
    for ends in sides.values():
        ends.sort()
        for n, (_, k, end) in enumerate(ends):
            offsets[k][end] = (n - (len(ends) - 1) / 2) * PORT_GAP
    return [(a, b) for a, b in offsets]


def _edge_points(route: list[tuple[float, float]], ports: tuple[float, float]) -> np.ndarray:
    """A smooth line for an edge: from its source's side, through its bends, to its target's side."""
    (xa, ya), (xb, yb) = route[0], route[-1]
    if abs(ya - yb) < 1e-9:  # within a level (AO_III): an arc over the top, side to side
        ends = np.array([[xa, ya + NODE_HEIGHT / 2], [xb, yb + NODE_HEIGHT / 2]])
        rise = np.sin(np.linspace(0.0, np.pi, 24)) * 0.35 * LEVEL
        line = ends[0] + np.linspace(0.0, 1.0, 24)[:, None] * (ends[1] - ends[0])
        return line + np.c_[np.zeros(24), rise]
    out = -1.0 if yb < ya else 1.0
    points = np.array(
        [(xa + ports[0], ya + out * NODE_HEIGHT / 2), *route[1:-1], (xb + ports[1], yb - out * NODE_HEIGHT / 2)]
    )
    return _smooth(points)


def _smooth(points: np.ndarray, per_leg: int = 12) -> np.ndarray:
    """A Catmull-Rom curve through ``points`` (unchanged if there are only two)."""
    if len(points) < 3:
        return points
    padded = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    t = np.linspace(0.0, 1.0, per_leg, endpoint=False)[:, None]
    legs = []
    for p0, p1, p2, p3 in zip(padded, padded[1:], padded[2:], padded[3:]):
        legs.append(
            0.5
            * (2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t**2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t**3)
        )
    return np.vstack([*legs, points[-1]])


def _label_point(points: np.ndarray) -> np.ndarray:
    """Where an edge's label stands: ``LABEL_AT`` of the way along its first leg, in the gap below its source."""
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    leg = min(LEVEL - NODE_HEIGHT, arc[-1])  # the gap between two levels
    s = LABEL_AT * leg if len(points) > 2 else LABEL_AT * arc[-1]
    return np.array([np.interp(s, arc, points[:, 0]), np.interp(s, arc, points[:, 1])])


def render(
    graph: Graph,
    path: str,
    plan: Plan | None = None,
    progress: Callable[[str], None] | None = None,
) -> None:
    """Write the graph as PNG or SVG (by the file's suffix) to ``path``."""
    fmt = Path(path).suffix.lstrip(".").lower()
    if fmt not in ("png", "svg"):
        raise PictureError(f"cannot write {path}: pictures are .png or .svg")
    try:
        import matplotlib
    except ImportError:
        raise PictureError("graph pictures need matplotlib: pip install 'knotasp[sim]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch
    from matplotlib.path import Path as MplPath

    from knotasp.drawing import plot_rope

    bold = _plan_edges(graph, plan)
    on_plan = {i for edge in bold for i in edge}
    arrows = _arrows(graph)
    edges = list(arrows)
    centres, routes = _routes(graph, edges)
    width = max(x for route in routes for x, _ in route) + COLUMN / 2
    width = max(width, max(x for x, _ in centres.values()) + COLUMN / 2)
    height = len(_levels(graph)) * LEVEL
    fig = plt.figure(figsize=(width, height))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.set_axis_off()
    drawings = _drawings(graph.states, progress)
    for i, state in enumerate(graph.states):
        x, y = centres[i]
        ring = HIGHLIGHT if i in on_plan else "#333333"
        box = FancyBboxPatch(
            (x - NODE_WIDTH / 2, y - NODE_HEIGHT / 2),
            NODE_WIDTH,
            NODE_HEIGHT,
            boxstyle="round,pad=0,rounding_size=0.1",
            fc="white",
            ec=ring,
            lw=3 if i in on_plan else 1,
            zorder=2,
        )
        ax.add_patch(box)
        name = graph.name(i)
        if drawings[i] is False:  # no drawing found: the state in words
            ax.text(x, y, f"{name}\n{state.ascii()}", ha="center", va="center", fontsize=6, wrap=True, zorder=3)
            continue
        ax.text(x, y - NODE_HEIGHT / 2 + 0.12, name, ha="center", va="center", fontsize=11, weight="bold", zorder=3)
        inset = ax.inset_axes(
            (x - NODE_WIDTH / 2 + 0.05, y - NODE_HEIGHT / 2 + 0.25, NODE_WIDTH - 0.1, NODE_HEIGHT - 0.3),
            transform=ax.transData,
            zorder=3,
        )
        plot_rope(inset, drawings[i], labels=state.size <= 6, small=True)
        inset.set_axis_off()
    for edge, route, ports in zip(edges, routes, _ports(edges, routes)):
        points = _edge_points(route, ports)
        strong = edge in bold
        colour = HIGHLIGHT if strong else EDGE
        ax.add_patch(
            FancyArrowPatch(
                path=MplPath(points),
                arrowstyle="-|>,head_length=0.6,head_width=0.3",
                mutation_scale=10,
                color=colour,
                lw=2.5 if strong else 0.8,
                zorder=1,
            )
        )
        ax.text(
            *_label_point(points),
            arrows[edge],
            ha="center",
            va="center",
            fontsize=7,
            color=HIGHLIGHT if strong else "#333333",
            bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.85},
            zorder=4,
        )
    with matplotlib.rc_context({"svg.fonttype": "none"}):  # SVG text stays text: searchable, selectable
        fig.savefig(path, format=fmt, dpi=DPI)
    plt.close(fig)
