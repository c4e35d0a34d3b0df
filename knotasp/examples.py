"""Built-in crossing states from the paper (crossing-states.md §5)."""

from __future__ import annotations

from knotasp.notation import NotationError, State, parse_state

EXAMPLES: dict[str, tuple[str, str]] = {
    "fig1": ("1u- 2l- 3l+ 4u+ 5u- 1l- 2u- 5l- 4l+ 3u+", "Fig. 1: the knotted rope with 5 crossings"),
    "overhand": ("1u- 2l- 3u- 1l- 2u- 3l-", "Fig. 11: the overhand knot of the case study"),
    "bowknot": (
        "1u+ 1l+ 2l+ 3u+ 4u- 5l- 6u- 7u+ 8u+ 9l+ 10u+ 8l+ 9u+ 10l+ 11l+ 3l+ 4l- 5u- 6l- 7l+ 2u+ 11u+",
        "Fig. 8: the bowknot (with the C_1^{u+} lost from the seed text restored)",
    ),
    "fig7": ("1l- 2u- 3l- 1u- 2l- 3u-", "Fig. 7: the overhand objective of the knotting example"),
}


def resolve_state(text: str) -> State:
    """A built-in example name or a state in ASCII or paper form."""
    name = text.strip()
    if name in EXAMPLES:
        return parse_state(EXAMPLES[name][0])
    if name.isidentifier() and name not in ("E_l", "E_r"):
        raise NotationError(f"unknown example {name!r}; built-in examples: {', '.join(EXAMPLES)}")
    return parse_state(text)
