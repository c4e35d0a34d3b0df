"""A layered drawing of a directed graph, in the manner of Sugiyama, Tagawa and Toda (1981).

The layer of every node is given (in a state graph, its number of crossings). An edge
that spans several layers is cut into a chain through one dummy node per layer it
passes, so that it is routed between the nodes there; the nodes of each layer are
ordered by repeated barycentre sweeps to keep edges from crossing, then spaced evenly
about the middle. Pure Python, so that state-graph pictures need no system Graphviz.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

SWEEPS = 12  # down-and-up passes of the barycentre heuristic; small graphs settle in a few


@dataclass(frozen=True)
class Layout:
    """(column, layer) of every node, and the (column, layer) points each edge passes on the way."""

    nodes: dict[int, tuple[float, int]]
    bends: dict[int, list[tuple[float, int]]]  # by edge index; empty for edges between neighbouring layers


def _crossings(order: list[list[int]], links: Sequence[tuple[int, int]], layer_of: dict[int, int]) -> int:
    """Pairs of links between the same two neighbouring layers that cross."""
    place = {node: i for nodes in order for i, node in enumerate(nodes)}
    between: dict[int, list[tuple[int, int]]] = {}
    for a, b in links:
        between.setdefault(min(layer_of[a], layer_of[b]), []).append(
            (place[a], place[b]) if layer_of[a] < layer_of[b] else (place[b], place[a])
        )
    return sum(
        1
        for group in between.values()
        for i, (a1, b1) in enumerate(group)
        for a2, b2 in group[i + 1 :]
        if (a1 - a2) * (b1 - b2) < 0
    )


def _order(order: list[list[int]], links: Sequence[tuple[int, int]], layer_of: dict[int, int]) -> list[list[int]]:
    """The nodes of each layer in an order with few crossing links (barycentre sweeps, best kept)."""
    neighbours: dict[int, list[int]] = {node: [] for node in layer_of}
    for a, b in links:
        neighbours[a].append(b)
        neighbours[b].append(a)
    best, fewest = [list(nodes) for nodes in order], _crossings(order, links, layer_of)
    for sweep in range(SWEEPS):
        downwards = sweep % 2 == 0
        for r in range(1, len(order)) if downwards else range(len(order) - 2, -1, -1):
            place = {node: i / max(1, len(nodes) - 1) for nodes in order for i, node in enumerate(nodes)}
            toward = [[n for n in neighbours[node] if (layer_of[n] < r) == downwards] for node in order[r]]
            keys = {
                node: sum(place[n] for n in side) / len(side) if side else place[node]
                for node, side in zip(order[r], toward)
            }
            order[r].sort(key=keys.__getitem__)  # stable: ties keep the given order
        count = _crossings(order, links, layer_of)
        if count < fewest:
            best, fewest = [list(nodes) for nodes in order], count
    return best


def layout(layers: Sequence[Sequence[int]], edges: Sequence[tuple[int, int]]) -> Layout:
    """Lay out nodes given by layer (top first); ``edges`` within one layer are left to the caller."""
    order = [list(nodes) for nodes in layers]
    layer_of = {node: r for r, nodes in enumerate(order) for node in nodes}
    fresh = max(layer_of, default=-1) + 1
    links: list[tuple[int, int]] = []
    chains: dict[int, list[int]] = {}
    for k, (a, b) in enumerate(edges):
        ra, rb = layer_of[a], layer_of[b]
        if ra == rb:
            continue
        step = 1 if rb > ra else -1
        chain = []
        for r in range(ra + step, rb, step):  # one dummy node per layer passed
            order[r].append(fresh)
            layer_of[fresh] = r
            chain.append(fresh)
            fresh += 1
        chains[k] = chain
        path = [a, *chain, b]
        links.extend(zip(path, path[1:]))
    where: dict[int, tuple[float, int]] = {}
    for r, nodes in enumerate(_order(order, links, layer_of)):
        for i, node in enumerate(nodes):
            where[node] = (i - (len(nodes) - 1) / 2.0, r)
    real = {node: where[node] for nodes in layers for node in nodes}
    return Layout(real, {k: [where[d] for d in chain] for k, chain in chains.items() if chain})
