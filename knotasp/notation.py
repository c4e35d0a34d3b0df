"""Crossing states: the sequence of passages through crossings from E_l to E_r.

Two written forms are understood: the ASCII form (``1u- 2l- 3l+``) used
throughout the project and the paper form (``E_l-C_1^{u-}-C_2^{l-}-E_r``).
Validation here covers well-formedness; realizability lives in
:mod:`knotasp.planar` because it needs the planar map.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass

EMPTY_NAMES = ("", "E_l-E_r", "E_l - E_r", "el-er")
_ASCII_TOKEN = re.compile(r"^(\d+)([ul])([+-])$")
_PAPER_TOKEN = re.compile(r"^([CD])_\{?(\d+)\}?\^\{?([ul])([+-])\}?$")


class NotationError(ValueError):
    """A crossing state that cannot be read or is not well formed."""


@dataclass(frozen=True, order=True)
class Passage:
    """One passage of the rope through crossing ``label``."""

    label: int
    part: str  # "u" (upper) or "l" (lower)
    sign: int  # +1 right-hand helix, -1 left-hand helix

    @property
    def upper(self) -> bool:
        return self.part == "u"

    def ascii(self) -> str:
        return f"{self.label}{self.part}{'+' if self.sign > 0 else '-'}"

    def paper(self, letter: str = "C") -> str:
        label = str(self.label) if self.label < 10 else f"{{{self.label}}}"
        return f"{letter}_{label}^{{{self.part}{'+' if self.sign > 0 else '-'}}}"


@dataclass(frozen=True)
class State:
    """A crossing state: passages in order from the left end to the right end."""

    passages: tuple[Passage, ...]

    def __hash__(self) -> int:
        # Computed once: states are keys of every graph and plan table, and hashing
        # the passages one by one each time cost more than the search on big graphs.
        try:
            return self.__dict__["_hash"]
        except KeyError:
            value = hash(self.passages)
            object.__setattr__(self, "_hash", value)
            return value

    def __len__(self) -> int:
        return len(self.passages)

    def __iter__(self):
        return iter(self.passages)

    def __str__(self) -> str:
        return self.ascii()

    @property
    def crossings(self) -> tuple[int, ...]:
        """Crossing labels in order of first appearance."""
        return tuple(dict.fromkeys(p.label for p in self.passages))

    @property
    def size(self) -> int:
        """Number of crossings."""
        return len(self.passages) // 2

    def sign(self, label: int) -> int:
        return next(p.sign for p in self.passages if p.label == label)

    def ascii(self) -> str:
        return " ".join(p.ascii() for p in self.passages) or "E_l-E_r"

    def paper(self, letters: dict[int, str] | None = None) -> str:
        """Paper form; ``letters`` may mark some labels as dividing points ``D``."""
        letters = letters or {}
        inner = [p.paper(letters.get(p.label, "C")) for p in self.passages]
        return "-".join(["E_l", *inner, "E_r"])

    def relabelled(self) -> State:
        """Crossings renumbered 1, 2, ... in order of first appearance."""
        return self.renamed({label: i for i, label in enumerate(self.crossings, start=1)})

    def renamed(self, labels: dict[int, int]) -> State:
        """The same passages with crossing ``c`` called ``labels[c]``."""
        return State(tuple(Passage(labels[p.label], p.part, p.sign) for p in self.passages))

    def reversed(self) -> State:
        """The same rope walked from E_r; reversing both strands keeps each sign."""
        return State(tuple(reversed(self.passages)))

    def turned_over(self) -> State:
        """The rope seen from the back: upper and lower swap, signs stay."""
        flip = {"u": "l", "l": "u"}
        return State(tuple(Passage(p.label, flip[p.part], p.sign) for p in self.passages))

    def switched(self, label: int) -> State:
        """Crossing ``label`` switched where it lies (its lower strand laid over the upper): its
        parts swap and its sign changes (unlike :meth:`turned_over`, the view is not mirrored)."""
        flip = {"u": "l", "l": "u"}
        return State(tuple(Passage(p.label, flip[p.part], -p.sign) if p.label == label else p for p in self.passages))

    def without(self, labels: set[int]) -> State:
        """The passages of the other crossings, in order (a sub-word, not a move)."""
        return State(tuple(p for p in self.passages if p.label not in labels))


def parse_tokens(text: str) -> list[Passage]:
    """Read the ASCII or paper form into passages without checking well-formedness."""
    text = text.strip().strip("$").strip()
    if text in EMPTY_NAMES:
        return []
    if text.startswith("E_l") or text.startswith("C_") or text.startswith("D_"):
        return _parse_paper(text)
    return [_ascii_token(tok) for tok in text.replace(",", " ").split()]


def _ascii_token(tok: str) -> Passage:
    match = _ASCII_TOKEN.match(tok)
    if not match:
        raise NotationError(f"cannot read token {tok!r}: expected <crossing><u|l><+|->, e.g. '3l+'")
    label, part, sign = match.groups()
    if int(label) < 1:
        raise NotationError(f"cannot read token {tok!r}: crossing labels start at 1")
    return Passage(int(label), part, 1 if sign == "+" else -1)


def _parse_paper(text: str) -> list[Passage]:
    tokens = [t.strip() for t in re.split(r"\s*-\s*(?=[CDE]_)", text.replace(" ", ""))]
    if tokens[:1] != ["E_l"] or tokens[-1:] != ["E_r"] or len(tokens) < 2:
        raise NotationError(f"cannot read {text!r}: the paper form runs from E_l to E_r")
    passages = []
    for tok in tokens[1:-1]:
        match = _PAPER_TOKEN.match(tok)
        if not match:
            raise NotationError(f"cannot read token {tok!r}: expected C_<i>^{{u|l +|-}}, e.g. 'C_3^{{l+}}'")
        _, label, part, sign = match.groups()
        if int(label) < 1:
            raise NotationError(f"cannot read token {tok!r}: crossing labels start at 1")
        passages.append(Passage(int(label), part, 1 if sign == "+" else -1))
    return passages


def check_well_formed(passages: list[Passage]) -> State:
    """Every crossing exactly twice, once upper and once lower, one sign."""
    counts = Counter(p.label for p in passages)
    for label, count in counts.items():
        mine = [p for p in passages if p.label == label]
        tokens = " and ".join(p.ascii() for p in mine)
        if count == 1:
            raise NotationError(f"crossing {label} appears once ({tokens}); it needs an upper and a lower passage")
        if count > 2:
            raise NotationError(
                f"crossing {label} appears {count} times ({tokens}); a crossing is passed exactly twice"
            )
        if mine[0].part == mine[1].part:
            which = "upper" if mine[0].upper else "lower"
            raise NotationError(f"crossing {label} is {which} twice ({tokens}); one passage must be u, the other l")
        if mine[0].sign != mine[1].sign:
            raise NotationError(f"crossing {label} has two signs ({tokens}); both passages carry the crossing's sign")
    return State(tuple(passages))


def parse_state(text: str) -> State:
    """Parse and check a state (well formed and realizable) or raise NotationError."""
    from knotasp.planar import check_realizable

    state = check_well_formed(parse_tokens(text))
    check_realizable(state)
    return state
