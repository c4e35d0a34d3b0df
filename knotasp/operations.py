"""The registry of operations, read from the operation files, and how steps are named.

The semantics of every operation is in ``encodings/operations/<name>.lp``;
each file also declares ``operation(Name, Inverse, Order)``: its name, the
name of its inverse (used when a knotting plan is printed forwards) and its
place in the successor order (crossing-states.md §4). Adding an operation is
adding its file: nothing here names one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import clingo

from knotasp import encodings

if TYPE_CHECKING:
    from knotasp.grasps import Grasp

DEFAULT_OPS = ("UO_I", "UO_II", "UO_IV")
ENDS = ("left", "right")
# The encodings are package data next to their __init__ (importlib.resources would cost an import).
ENCODINGS = Path(encodings.__file__).parent
UNKNOWN_ORDER = 99  # operations a user's file adds without declaring operation/3 come last


@dataclass(frozen=True)
class Operation:
    name: str  # as written by users: "UO_II"
    inverse: str  # the name of the step when a plan is read backwards
    order: int  # successor order for numbering states
    encoding: str = ""  # the file, relative to the encodings folder

    @property
    def atom(self) -> str:
        return self.name.lower()


def declared_operations(text: str, encoding: str = "") -> list[Operation]:
    """The ``operation(Name, Inverse, Order)`` facts of an encoding."""
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], text)
    ctl.ground([("base", [])])
    return [
        Operation(a.arguments[0].name.upper(), a.arguments[1].name.upper(), a.arguments[2].number, encoding)
        for a in (atom.symbol for atom in ctl.symbolic_atoms.by_signature("operation", 3))
    ]


@cache
def operations() -> dict[str, Operation]:
    """The built-in operations: every file in ``encodings/operations/``, in successor order."""
    folder = ENCODINGS / "operations"
    found = [
        op
        for f in folder.iterdir()
        if f.name.endswith(".lp")
        for op in declared_operations(f.read_text(), f"operations/{f.name}")
    ]
    return {op.name: op for op in sorted(found, key=lambda op: (op.order, op.name))}


def inverse_name(name: str) -> str:
    """CO_x for UO_x, also for operations a user adds in an extra encoding without declaring it."""
    if name in operations():
        return operations()[name].inverse
    swap = {"UO_": "CO_", "CO_": "UO_"}
    return swap[name[:3]] + name[3:] if name[:3] in swap else name


class OperationError(ValueError):
    """An operation name that is not registered."""


def parse_ops(text: str) -> tuple[str, ...]:
    names = [name.strip().upper() for name in text.split(",") if name.strip()]
    if not names:
        raise OperationError("--ops needs at least one operation, e.g. UO_II,UO_IV")
    known = operations()
    for name in names:
        if name not in known:
            inverses = {op.inverse: op.name for op in known.values() if op.inverse != op.name}
            hint = f" (give its uncrossing form {inverses[name]})" if name in inverses else ""
            raise OperationError(f"unknown operation {name!r}{hint}; known operations: {', '.join(known)}")
    return tuple(sorted(set(names), key=lambda n: known[n].order))


@dataclass(frozen=True)
class Step:
    """One operation instance: ``UO_IV(3, right)``, ``UO_II(4, 5)``, ``AO_III(1, 2, 3)``."""

    op: str
    crossings: tuple[int, ...]
    end: str | None = None
    # Feasible grasps (encodings/grasps.lp), best first: for this step and for
    # its inverse (a CO step when a knotting plan is read forwards; swapped by
    # inverted()). Filled in only for the steps of plans. Not part of the
    # step's identity, nor is its place in the successor order.
    grasps: tuple[Grasp, ...] = field(default=(), compare=False)
    co_grasps: tuple[Grasp, ...] = field(default=(), compare=False)
    order: int = field(default=UNKNOWN_ORDER, compare=False)

    @classmethod
    def from_symbol(cls, symbol: clingo.Symbol, order: int | None = None) -> Step:
        crossings = tuple(a.number for a in symbol.arguments if a.type == clingo.SymbolType.Number)
        ends = [a.name for a in symbol.arguments if a.type == clingo.SymbolType.Function]
        name = symbol.name.upper()
        if order is None:
            op = operations().get(name)
            order = op.order if op else UNKNOWN_ORDER
        return cls(name, crossings, ends[0] if ends else None, order=order)

    @property
    def type(self) -> str:
        """Left and right type-IV moves are one type when counting transitions."""
        return self.op

    @property
    def sort_key(self) -> tuple:
        end = ENDS.index(self.end) if self.end in ENDS else 0
        return (self.order + end, self.crossings)

    def inverted(self) -> Step:
        """The same instance read backwards (UO_x becomes CO_x)."""
        return Step(inverse_name(self.op), self.crossings, self.end, self.co_grasps, self.grasps, self.order)

    def renamed(self, labels: dict[int, int]) -> Step:
        """The same instance with crossing ``c`` (in the step and in its grasps) called ``labels[c]``."""
        return replace(
            self,
            crossings=tuple(labels[c] for c in self.crossings),
            grasps=tuple(g.renamed(labels) for g in self.grasps),
            co_grasps=tuple(g.renamed(labels) for g in self.co_grasps),
        )

    def __str__(self) -> str:
        args = [str(c) for c in self.crossings] + ([self.end] if self.end else [])
        return f"{self.op}({','.join(args)})"
