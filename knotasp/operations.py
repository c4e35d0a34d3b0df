"""The registry of operations: names, their encodings, and how steps are named.

The semantics of every operation is in ``encodings/operations/<name>.lp``;
this module only knows their names, their order (crossing-states.md §4) and
the name of the inverse used when a knotting plan is printed forwards.
Adding an operation: write its ``.lp`` file and add a line here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import clingo


@dataclass(frozen=True)
class Operation:
    name: str  # as written by users: "UO_II"
    inverse: str  # the name of the step when a plan is read backwards
    order: int  # successor order for numbering states

    @property
    def atom(self) -> str:
        return self.name.lower()

    @property
    def encoding(self) -> str:
        return f"operations/{self.atom}.lp"


OPERATIONS: dict[str, Operation] = {
    op.name: op
    for op in (
        Operation("UO_I", "CO_I", 0),
        Operation("UO_II", "CO_II", 1),
        Operation("UO_IV", "CO_IV", 2),
        Operation("AO_III", "AO_III", 4),
    )
}
DEFAULT_OPS = ("UO_I", "UO_II", "UO_IV")
ENDS = ("left", "right")


def inverse_name(name: str) -> str:
    """CO_x for UO_x, also for operations a user adds in an extra encoding."""
    if name in OPERATIONS:
        return OPERATIONS[name].inverse
    swap = {"UO_": "CO_", "CO_": "UO_"}
    return swap[name[:3]] + name[3:] if name[:3] in swap else name


class OperationError(ValueError):
    """An operation name that is not registered."""


def parse_ops(text: str) -> tuple[str, ...]:
    names = [name.strip().upper() for name in text.split(",") if name.strip()]
    if not names:
        raise OperationError("--ops needs at least one operation, e.g. UO_II,UO_IV")
    for name in names:
        if name not in OPERATIONS:
            inverses = {op.inverse: op.name for op in OPERATIONS.values()}
            hint = f" (give its uncrossing form {inverses[name]})" if name in inverses else ""
            raise OperationError(f"unknown operation {name!r}{hint}; known operations: {', '.join(OPERATIONS)}")
    return tuple(sorted(set(names), key=lambda n: OPERATIONS[n].order))


@dataclass(frozen=True)
class Step:
    """One operation instance: ``UO_IV(3, right)``, ``UO_II(4, 5)``, ``AO_III(1, 2, 3)``."""

    op: str
    crossings: tuple[int, ...]
    end: str | None = None
    # Feasible grasps as ASP terms of encodings/grasps.lp: for this step, for its
    # inverse (a CO step when a knotting plan is read forwards), and the lay/4
    # atoms saying which dividing point a CO step lays across which. They are
    # not part of the step's identity.
    grasps: tuple[str, ...] = field(default=(), compare=False)
    co_grasps: tuple[str, ...] = field(default=(), compare=False)
    lays: tuple[str, ...] = field(default=(), compare=False)

    @classmethod
    def from_symbol(cls, symbol: clingo.Symbol) -> Step:
        crossings = tuple(a.number for a in symbol.arguments if a.type == clingo.SymbolType.Number)
        ends = [a.name for a in symbol.arguments if a.type == clingo.SymbolType.Function]
        return cls(symbol.name.upper(), crossings, ends[0] if ends else None)

    @property
    def type(self) -> str:
        """Left and right type-IV moves are one type when counting transitions."""
        return self.op

    @property
    def sort_key(self) -> tuple:
        order = OPERATIONS[self.op].order if self.op in OPERATIONS else 99
        end = ENDS.index(self.end) if self.end in ENDS else 0
        return (order + end, self.crossings)

    def inverted(self) -> Step:
        """The same instance read backwards (UO_x becomes CO_x)."""
        return Step(inverse_name(self.op), self.crossings, self.end, self.co_grasps, self.grasps, self.lays)

    def __str__(self) -> str:
        args = [str(c) for c in self.crossings] + ([self.end] if self.end else [])
        return f"{self.op}({','.join(args)})"
