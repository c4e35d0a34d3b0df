"""The knot library: named crossing states, each with where it comes from.

The paper's states (crossing-states.md §5) and common knots tied in an open
rope. Each entry is checked realizable when it is read; every command takes
these names wherever it takes a state.
"""

from __future__ import annotations

from dataclasses import dataclass

from knotasp.notation import NotationError, State, parse_state


@dataclass(frozen=True)
class Knot:
    name: str
    state: str  # ASCII form
    description: str
    source: str


_LEFT_OVERHAND = "1u- 2l- 3u- 1l- 2u- 3l-"
_RIGHT_OVERHAND_SHIFTED = "4u+ 5l+ 6u+ 4l+ 5u+ 6l+"

LIBRARY: dict[str, Knot] = {
    knot.name: knot
    for knot in (
        Knot(
            "fig1",
            "1u- 2l- 3l+ 4u+ 5u- 1l- 2u- 5l- 4l+ 3u+",
            "the knotted rope of Fig. 1, a slip knot (5 crossings)",
            "paper, Sec. II, Fig. 1 and 3(a)",
        ),
        Knot(
            "overhand",
            _LEFT_OVERHAND,
            "overhand knot, left-handed (all crossings -)",
            "paper, Sec. VI, Fig. 11(a): the case study",
        ),
        Knot(
            "overhand-right",
            "1u+ 2l+ 3u+ 1l+ 2u+ 3l+",
            "overhand knot, right-handed: the mirror image of `overhand`",
            "mirror of Fig. 11(a)",
        ),
        Knot(
            "fig7",
            "1l- 2u- 3l- 1u- 2l- 3u-",
            "overhand knot as the knotting objective of Fig. 7",
            "paper, Sec. V, Fig. 7",
        ),
        Knot(
            "figure-eight",
            "1u+ 2l- 3u- 1l+ 4u+ 3l- 2u- 4l+",
            "figure-eight knot (4_1, alternating, writhe 0)",
            "Gauss code 1 2 3 1 4 3 2 4, signs from planarity",
        ),
        Knot(
            "double-overhand",
            "1u- 2l- 3u- 4l- 5u- 1l- 2u- 3l- 4u- 5l-",
            "double overhand knot (closes to the cinquefoil 5_1, left-handed)",
            "the (2,5) torus-knot diagram cut open",
        ),
        Knot(
            "bowknot",
            "1u+ 1l+ 2l+ 3u+ 4u- 5l- 6u- 7u+ 8u+ 9l+ 10u+ 8l+ 9u+ 10l+ 11l+ 3l+ 4l- 5u- 6l- 7l+ 2u+ 11u+",
            "bowknot (11 crossings)",
            "paper, Sec. V, Fig. 8, with the C_1^{u+} lost from the seed text restored",
        ),
        Knot(
            "granny",
            f"{_LEFT_OVERHAND} 4u- 5l- 6u- 4l- 5u- 6l-",
            "two overhand knots in a row, same handedness (granny-like)",
            "overhand # overhand",
        ),
        Knot(
            "square",
            f"{_LEFT_OVERHAND} {_RIGHT_OVERHAND_SHIFTED}",
            "two overhand knots in a row, opposite handedness (square-like)",
            "overhand # overhand-right",
        ),
    )
}


def resolve_state(text: str) -> State:
    """A library name or a state in ASCII or paper form."""
    name = text.strip()
    if name in LIBRARY:
        return parse_state(LIBRARY[name].state)
    if name.replace("-", "_").isidentifier() and name not in ("E_l", "E_r") and not name.startswith("E_l"):
        raise NotationError(f"unknown example {name!r}; the library has: {', '.join(LIBRARY)}")
    return parse_state(text)
