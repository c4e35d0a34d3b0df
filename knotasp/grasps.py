"""Grasps of a step, read from the ASP terms of ``encodings/grasps.lp``.

The encoding decides which grasps realize an operation; this module only
reads its terms and renders them for the runner:

- ``g(Type, Target, Side, Motion)`` shown as ``grasp(O, S, G)`` (uncrossing
  and arranging steps) and as ``co_grasp(O, S, G)`` (the CO inverse of O, for
  knotting plans printed forwards); the driver reads each term once into a
  :class:`Grasp`, kept in ``Step.grasps`` and ``Step.co_grasps`` (swapped by
  ``Step.inverted``);
- ``lay(O, S, From, Onto, Sign)``: for a CO step, the dividing point the hand
  carries (``From``), the one it lays it across (``Onto``) and the sign of the
  crossing they make; the driver puts it into the CO grasp that holds
  ``From``.

Targets are ``seg(P, Q)`` (a segment, ends ``el``/``er``), ``part(Level,
seg(P, Q))`` (the upper or lower part of the crossing region held on that
segment) and ``point(C, u|l)`` (a dividing point D_C of a CO step).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import clingo

from knotasp.notation import Passage, State

SIDES = ("front", "either", "back")  # preference order for the default grasp
TYPES = ("b", "c", "a")
MOTIONS = ("along", "across", "swing", "twist")
ENDS = {"el": "E_l", "er": "E_r"}


class Node(str):
    """An ASP node of the state path, read once from its term: an end or a passage.

    It is the node's text as ASP writes it (``el``, ``er``, ``p(3,u)``), so nodes compare and
    sort as that text (the grasp preference of :func:`rank` depends on it), and it carries the
    passage's ``label`` and ``part`` (None for an end), so nothing parses the text again.
    """

    label: int | None
    part: str | None

    def __new__(cls, text: str, label: int | None = None, part: str | None = None) -> Node:
        node = super().__new__(cls, text)
        node.label, node.part = label, part
        return node

    def __getnewargs__(self) -> tuple:  # pickled with its passage
        return (str(self), self.label, self.part)

    @classmethod
    def passage(cls, label: int, part: str) -> Node:
        return cls(f"p({label},{part})", label, part)

    @classmethod
    def from_symbol(cls, symbol: clingo.Symbol) -> Node:
        if symbol.name == "p":
            label, part = symbol.arguments
            return cls.passage(label.number, part.name)
        if symbol.name not in ENDS or symbol.arguments:
            raise ValueError(f"not a node el, er or p(C,u|l): {symbol}")
        return cls(symbol.name)

    @property
    def is_end(self) -> bool:
        return self.label is None


def _point(symbol: clingo.Symbol) -> tuple[int, str]:
    """``point(C, u)`` or ``p(C, u)`` as (crossing, part)."""
    label, part = symbol.arguments
    return label.number, part.name


@dataclass(frozen=True)
class Grasp:
    """One grasp: what is held, from which side, and the unit motion."""

    type: str  # "a" (rigid part), "b" (target segment), "c" (adjoining segment)
    side: str  # "front", "back" or "either"
    motion: str  # "along", "across", "twist" or "swing"
    segment: tuple[Node, Node] | None = None  # the held segment (types a, b, c)
    part: str | None = None  # "upper" or "lower" (type a)
    point: tuple[int, str] | None = None  # the dividing point held (CO steps)
    cross: tuple[int, str] | None = None  # the dividing point it is laid across (CO steps)
    sign: int | None = None  # the sign of the crossing made (CO steps)
    position: float | None = 0.5  # along the held segment, from its first symbol

    @classmethod
    def from_symbol(cls, term: clingo.Symbol, lay: clingo.Symbol | None = None) -> Grasp:
        """Read ``g(Type,Target,Side,Motion)``; ``lay`` is the step's ``lay(.., From, Onto, Sign)`` atom."""
        if term.type != clingo.SymbolType.Function or term.name != "g" or len(term.arguments) != 4:
            raise ValueError(f"not a grasp term g(Type,Target,Side,Motion): {term}")
        kind, target, side, motion = term.arguments
        fields: dict = {"type": kind.name, "side": side.name, "motion": motion.name}
        if target.name == "seg":
            fields["segment"] = tuple(Node.from_symbol(a) for a in target.arguments)
        elif target.name == "part":
            level, seg = target.arguments
            fields["part"] = level.name
            fields["segment"] = tuple(Node.from_symbol(a) for a in seg.arguments)
        elif target.name == "point":
            fields["point"] = _point(target)
            fields["position"] = None  # a dividing point, not a place along a segment
        else:
            raise ValueError(f"unknown grasp target {target}")
        if lay is not None:
            held, onto, sign = lay.arguments[-3:]
            if fields.get("point") != _point(held):
                raise ValueError(f"{lay} does not lay the point grasped by {term}")
            fields["cross"] = _point(onto)
            fields["sign"] = sign.number
        return cls(**fields)

    @classmethod
    def from_term(cls, text: str, lay: str | None = None) -> Grasp:
        """The same from the text of the terms (for tests and users' scripts)."""
        return cls.from_symbol(clingo.parse_term(text), clingo.parse_term(lay) if lay is not None else None)

    def renamed(self, labels: dict[int, int]) -> Grasp:
        """The same grasp with crossing ``c`` called ``labels[c]`` (the state it acts on was renamed)."""

        def node(n: Node) -> Node:
            return n if n.label is None or n.part is None else Node.passage(labels[n.label], n.part)

        def point(p: tuple[int, str] | None) -> tuple[int, str] | None:
            return (labels[p[0]], p[1]) if p is not None else None

        segment = tuple(node(n) for n in self.segment) if self.segment is not None else None
        return replace(self, segment=segment, point=point(self.point), cross=point(self.cross))

    def symbol(self, node: Node, state: State) -> str:
        """An ASP node as the ASCII token of ``state`` (``3u-``), ``E_l`` or ``E_r``."""
        if node.label is None or node.part is None:
            return ENDS[node]
        return Passage(node.label, node.part, state.sign(node.label)).ascii()

    def _point_token(self, point: tuple[int, str], state: State) -> str:
        label, part = point
        sign = self.sign if self.sign is not None else state.sign(label)
        return Passage(label, part, sign).ascii()

    def to_json(self, state: State) -> dict:
        """The object the runner consumes; ``state`` is the state the step acts on (its signs)."""
        out: dict = {"type": self.type}
        if self.segment is not None:
            out["segment"] = [self.symbol(n, state) for n in self.segment]
        if self.part is not None:
            out["part"] = self.part
        if self.point is not None:
            out["point"] = self._point_token(self.point, state)
        out |= {"position": self.position, "side": self.side, "motion": self.motion}
        out["cross"] = self._point_token(self.cross, state) if self.cross is not None else None
        out["sign"] = self.sign
        return out


def rank(grasp: Grasp) -> tuple:
    """Preference for a default grasp: front, either, back; then b, c, a; then motion."""
    return (
        SIDES.index(grasp.side),
        TYPES.index(grasp.type),
        MOTIONS.index(grasp.motion),
        grasp.segment or (),
        grasp.point or (),
        grasp.part or "",
    )


def parse_grasps(grasps: tuple[Grasp | str, ...] | list[Grasp | str]) -> list[Grasp]:
    """The grasps of a step (``Step.grasps``, or their ASP terms), best first."""
    return sorted((g if isinstance(g, Grasp) else Grasp.from_term(g) for g in grasps), key=rank)


def default_grasp(grasps: tuple[Grasp | str, ...] | list[Grasp | str]) -> Grasp | None:
    """The preferred grasp of a step, or None when the step carries none."""
    found = parse_grasps(grasps)
    return found[0] if found else None
