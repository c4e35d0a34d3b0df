"""Pictures of a state graph, laid out like the paper's Figs. 4 and 9.

Graphviz lays the states out in levels by number of crossings; every node
shows its S-number and a small drawing of the rope (from
:mod:`knotasp.drawing`), every edge its operation. A chosen plan can be drawn
bold.
"""

from __future__ import annotations

import base64
import os
import re
import tempfile
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from knotasp.graph import Graph
from knotasp.notation import State
from knotasp.solver import Plan

HIGHLIGHT = "#d62728"


class PictureError(RuntimeError):
    """The picture could not be made (missing Graphviz, unknown format)."""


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


def _thumbnail(drawing, labels: bool, path: Path) -> bool:
    """A small picture of a node's rope drawing; False when there is none."""
    try:
        import matplotlib
    except ImportError:
        raise PictureError("graph pictures need matplotlib: pip install 'knotasp[sim]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from knotasp.drawing import plot_rope

    if drawing is False:
        return False
    fig, ax = plt.subplots(figsize=(1.8, 1.8))
    plot_rope(ax, drawing, labels=labels, small=True)
    ax.set_axis_off()
    fig.subplots_adjust(0, 0, 1, 1)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def _plan_edges(graph: Graph, plan: Plan | None) -> set[tuple[int, int]]:
    if plan is None:
        return set()
    names = [graph.find(s) for s in plan.states]
    return set(zip(names, names[1:]))


def render(
    graph: Graph,
    path: str,
    plan: Plan | None = None,
    progress: Callable[[str], None] | None = None,
) -> None:
    """Write the graph as PNG or SVG (by the file's suffix) to ``path``."""
    try:
        import graphviz
    except ImportError:
        raise PictureError("graph pictures need the Graphviz binding: pip install 'knotasp[sim]'") from None
    fmt = Path(path).suffix.lstrip(".").lower()
    if fmt not in ("png", "svg"):
        raise PictureError(f"cannot write {path}: pictures are .png or .svg")
    bold = _plan_edges(graph, plan)
    on_plan = {i for edge in bold for i in edge}
    with tempfile.TemporaryDirectory() as folder:
        dot = graphviz.Digraph(
            format=fmt, graph_attr={"rankdir": "TB", "nodesep": "0.25", "ranksep": "0.6", "fontname": "Helvetica"}
        )
        dot.attr("node", shape="box", style="rounded", fontname="Helvetica", fontsize="14", margin="0.05")
        dot.attr("edge", fontname="Helvetica", fontsize="10", color="#555555", arrowsize="0.6")
        levels: dict[int, list[str]] = {}
        drawings = _drawings(graph.states, progress)
        for i, state in enumerate(graph.states):
            picture = Path(folder) / f"s{i}.png"
            name = graph.name(i)
            colour = HIGHLIGHT if i in on_plan else "#333333"
            if _thumbnail(drawings[i], state.size <= 6, picture):
                label = (
                    f'<<TABLE BORDER="0" CELLSPACING="0"><TR><TD><IMG SRC="{picture}"/></TD></TR>'
                    f"<TR><TD><B>{name}</B></TD></TR></TABLE>>"
                )
            else:
                label = f"{name}\n{state.ascii()}"
            dot.node(name, label=label, color=colour, penwidth="3" if i in on_plan else "1")
            levels.setdefault(state.size, []).append(name)
        for size in sorted(levels, reverse=graph.first_number == 1):
            with dot.subgraph() as level:
                level.attr(rank="same")
                for name in levels[size]:
                    level.node(name)
        for t in graph.transitions:
            highlighted = (t.source, t.target) in bold
            dot.edge(
                graph.name(t.source),
                graph.name(t.target),
                label=str(t.step),
                color=HIGHLIGHT if highlighted else "#555555",
                penwidth="3" if highlighted else "1",
                fontcolor=HIGHLIGHT if highlighted else "#333333",
            )
        try:
            data = dot.pipe()
        except graphviz.ExecutableNotFound:
            raise PictureError("graph pictures need Graphviz's dot program (apt-get install graphviz)") from None
        if fmt == "svg":  # embed the node pictures: the temporary files go away
            data = _embed_images(data.decode()).encode()
    Path(path).write_bytes(data)


def _embed_images(svg: str) -> str:
    def inline(match: re.Match) -> str:
        encoded = base64.b64encode(Path(match.group(2)).read_bytes()).decode()
        return f'{match.group(1)}="data:image/png;base64,{encoded}"'

    return re.sub(r'(xlink:href|href)="([^"]+\.png)"', inline, svg)
