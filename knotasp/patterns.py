"""The table of grasp patterns per operation and configuration, derived from the encodings.

Small canonical states put each operation in each local configuration (which
strand is on top, which comes first along the rope, the mirror image); the
grasps come from :func:`knotasp.solver.successors`, i.e. from
``encodings/grasps.lp``. This module only names what it finds: the
configuration of an instance and the role of each held segment are described
in words so that equal patterns in different states fall together.
"""

from __future__ import annotations

from itertools import pairwise

from knotasp.grasps import Grasp, Node, parse_grasps
from knotasp.notation import State, parse_state
from knotasp.operations import Step
from knotasp.solver import Setting, successors

ALL_OPS = Setting(("UO_I", "UO_II", "UO_IV", "AO_III"))

# One state per configuration; the mirror image (all signs flipped) is added.
# Kinks (crossings 3, 4, 5) sit on the segments between the crossings of the
# region that are not its sides, so that every segment adjoining a side leaves
# the region (as it does in a larger knot) instead of joining two sides.
CANONICAL: dict[str, tuple[str, ...]] = {
    "UO_I": ("1u+ 1l+", "1l+ 1u+"),
    # uu side first or second; the strands run through the bigon in the same
    # direction or in opposite directions.
    "UO_II": (
        "1u+ 2u- 3u+ 3l+ 1l+ 2l-",
        "1l+ 2l- 3u+ 3l+ 1u+ 2u-",
        "1u+ 2u- 3u+ 3l+ 2l- 1l+",
        "1l+ 2l- 3u+ 3l+ 2u- 1u+",
    ),
    # Crossing 1 at the left end entered over (up-end) and, at the right end,
    # left under (down-end); then the other way round.
    "UO_IV": ("1u+ 2u+ 2l+ 1l+", "1l+ 2l+ 2u+ 1u+"),
    # The three sides of the triangle (uu, ll, mixed) in each order along the rope.
    "AO_III": (
        "1u+ 2u+ 4u+ 4l+ 2l+ 3l+ 5u+ 5l+ 1l+ 3u+",
        "1u+ 2u+ 4u+ 4l+ 2l+ 3u- 5u+ 5l+ 1l+ 3l-",
        "1l+ 2l+ 4u+ 4l+ 2u+ 3u+ 5u+ 5l+ 1u+ 3l+",
        "1l+ 2l+ 4u+ 4l+ 2u+ 3l- 5u+ 5l+ 1u+ 3u-",
        "1l+ 2u+ 4u+ 4l+ 1u+ 3u+ 5u+ 5l+ 3l+ 2l+",
        "1u+ 2l+ 4u+ 4l+ 1l+ 3l+ 5u+ 5l+ 3u+ 2u+",
    ),
}

# The crossings of the region in every canonical state (the others are kinks).
REGION = {"UO_I": (1,), "UO_II": (1, 2), "UO_IV": (1,), "AO_III": (1, 2, 3)}

PASSAGE = {"u": "upper", "l": "lower"}


def mirror(state: State) -> State:
    """The mirror image: every crossing's sign flipped (realizable when the state is)."""
    return parse_state(" ".join(f"{p.label}{p.part}{'-' if p.sign > 0 else '+'}" for p in state))


def canonical_states(operation: str) -> list[tuple[State, bool]]:
    """The canonical states of an operation, each with a flag: is it a mirror image."""
    states = [parse_state(text) for text in CANONICAL[operation]]
    return [(s, False) for s in states] + [(mirror(s), True) for s in states]


def _nodes(state: State) -> list[Node]:
    return [Node("el"), *(Node.passage(p.label, p.part) for p in state), Node("er")]


def _segments(state: State) -> list[tuple[Node, Node]]:
    nodes = _nodes(state)
    return list(pairwise(nodes))


def _part(node: Node) -> str | None:
    return node.part


def _label(node: Node) -> int | None:
    return node.label


def segment_kind(segment: tuple[Node, Node]) -> str:
    """terminal, kink, uu, ll or mixed."""
    p, q = segment
    if "el" in segment or "er" in segment:
        return "terminal segment"
    if _label(p) == _label(q):
        return "kink segment"
    parts = {_part(p), _part(q)}
    return {frozenset("u"): "uu segment", frozenset("l"): "ll segment"}.get(frozenset(parts), "mixed segment")


def _region(step: Step) -> set[int]:
    return set(step.crossings)


def _levels(segment: tuple[Node, Node], region: set[int]) -> str:
    """How a segment meets the crossing region: 'upper', 'lower' or 'upper and lower'."""
    parts = sorted({PASSAGE[_part(n)] for n in segment if _label(n) in region}, reverse=True)
    return " and ".join(parts)


def _target_segments(step: Step, state: State, after: State) -> list[tuple[Node, Node]]:
    """The target segments of the instance, in rope order.

    UO_I: the kink; UO_IV: the terminal segment; UO_II: the two sides of the
    bigon (they join the two crossings, both upper or both lower); AO_III: the
    three sides of the triangle, read off the step's effect (their two
    symbols swap, the other symbols keep their places).
    """
    region = _region(step)
    segments = _segments(state)
    if step.op == "UO_I":
        return [s for s in segments if _label(s[0]) == _label(s[1]) in region]
    if step.op == "UO_IV":
        end = "el" if step.end == "left" else "er"
        return [s for s in segments if end in s]
    if step.op == "UO_II":
        return [s for s in segments if {_label(n) for n in s} == region and _part(s[0]) == _part(s[1])]
    moved = _segments(after)
    return [(p, q) for (p, q), new in zip(segments, moved, strict=True) if new == (q, p)]


def target_words(grasp: Grasp, step: Step, state: State, after: State) -> str:
    """The role of the held segment in the operation, independent of labels and order."""
    region = _region(step)
    assert grasp.segment is not None
    seg = grasp.segment
    if grasp.type == "a":
        return f"{grasp.part} part of the crossing region"
    if grasp.type == "b":
        return f"the {segment_kind(seg)} ({_levels(seg, region)} at the region)"
    # c: name the target segment it adjoins and how it leaves the region.
    shared = next(n for n in seg if _label(n) in region)
    target = next(t for t in _target_segments(step, state, after) if shared in t and t != seg)
    return f"next to the {segment_kind(target)} ({_levels(seg, region)} at the region)"


def configuration_words(step: Step, state: State, after: State) -> str:
    """Which strand is on top, in which order the rope meets the region.

    Left or right end and mirror image are not part of the words: they give
    the same patterns (tests/test_grasps.py checks it).
    """
    targets = _target_segments(step, state, after)
    if step.op == "UO_I":
        first = next(p for p in state if p.label in step.crossings)
        return f"kink entered on the {PASSAGE[first.part]} passage"
    if step.op == "UO_IV":
        upper = _levels(targets[0], _region(step)) == "upper"
        return f"{'up' if upper else 'down'}-end crossing"
    kinds = ", ".join(segment_kind(t).split()[0] for t in targets)
    if step.op == "UO_II":
        (a, b), (c, d) = targets
        same = (_label(a), _label(b)) == (_label(c), _label(d))
        return f"bigon sides along the rope: {kinds}; strands {'parallel' if same else 'antiparallel'}"
    return f"triangle sides along the rope: {kinds}"


def instances(operation: str, state: State) -> list[tuple[Step, State]]:
    """The instances of ``operation`` on the designated region of a canonical state."""
    return [
        (step, after)
        for step, after in successors(state, ALL_OPS)
        if step.op == operation and step.crossings == REGION[operation]
    ]


def pattern_table() -> list[dict]:
    """One row per (operation, configuration, grasp pattern), with the first example state
    and operation instance that shows it."""
    rows: dict[tuple, dict] = {}
    for operation in CANONICAL:
        for state, _ in canonical_states(operation):
            for step, after in instances(operation, state):
                config = configuration_words(step, state, after)
                for grasp in parse_grasps(step.grasps):
                    row = {
                        "operation": operation,
                        "configuration": config,
                        "example": state.ascii(),
                        "instance": str(step),
                        "type": grasp.type,
                        "target": target_words(grasp, step, state, after),
                        "side": grasp.side,
                        "motion": grasp.motion,
                    }
                    key = tuple(v for k, v in row.items() if k not in ("example", "instance"))
                    rows.setdefault(key, row)
    return list(rows.values())


def patterns(rows: list[dict]) -> list[dict]:
    """The distinct grasp patterns: rows that differ only in configuration fall together."""
    found: dict[tuple, dict] = {}
    for row in rows:
        key = (row["operation"], row["type"], row["target"], row["side"], row["motion"])
        found.setdefault(key, {k: row[k] for k in ("operation", "type", "target", "side", "motion")})
    return list(found.values())


def format_pattern_table(rows: list[dict]) -> str:
    """Aligned text, one row per line, with a header."""
    if not rows:
        return ""
    columns = list(rows[0])
    widths = {c: max(len(c), *(len(str(r[c])) for r in rows)) for c in columns}
    lines = ["  ".join(c.ljust(widths[c]) for c in columns).rstrip()]
    lines.append("  ".join("-" * widths[c] for c in columns))
    lines += ["  ".join(str(r[c]).ljust(widths[c]) for c in columns).rstrip() for r in rows]
    return "\n".join(lines)


if __name__ == "__main__":
    table = pattern_table()
    print(format_pattern_table(table))
    print()
    print(format_pattern_table(patterns(table)))
