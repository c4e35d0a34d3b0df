"""The planar map of a crossing state, its faces, and the realizability test.

Vertices are the two ends and the crossings; edges are the ``2n + 1`` segments.
Segment ``k`` runs from passage ``k - 1`` to passage ``k`` (passage ``-1`` is
E_l, passage ``2n`` is E_r). A dart is ``(k, +1)`` along the walk or ``(k, -1)``
against it. The counter-clockwise order of the four half-edges at a crossing is
fixed by its sign (crossing-states.md §1), and faces are the cycles of
"reverse the dart, then turn to the next half-edge counter-clockwise".
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from knotasp.notation import NotationError, State

Dart = tuple[int, int]


@dataclass(frozen=True)
class PlanarMap:
    state: State

    @property
    def segments(self) -> int:
        return len(self.state) + 1

    def vertex(self, position: int) -> str | int:
        """The vertex at passage ``position``: a crossing label or an end."""
        if position < 0:
            return "E_l"
        if position >= len(self.state):
            return "E_r"
        return self.state.passages[position].label

    def tail(self, dart: Dart) -> str | int:
        k, direction = dart
        return self.vertex(k - 1 if direction > 0 else k)

    def head(self, dart: Dart) -> str | int:
        k, direction = dart
        return self.vertex(k if direction > 0 else k - 1)

    @cached_property
    def rotation(self) -> dict[Dart, Dart]:
        """Counter-clockwise successor of each half-edge (given as its outgoing dart)."""
        last = len(self.state)
        turn: dict[Dart, Dart] = {(0, 1): (0, 1), (last, -1): (last, -1)}
        positions: dict[int, dict[str, int]] = {}
        for pos, passage in enumerate(self.state.passages):
            positions.setdefault(passage.label, {})[passage.part] = pos
        for label, pos in positions.items():
            over_out, over_in = (pos["u"] + 1, 1), (pos["u"], -1)
            under_out, under_in = (pos["l"] + 1, 1), (pos["l"], -1)
            if self.state.sign(label) > 0:
                ring = [over_out, under_out, over_in, under_in]
            else:
                ring = [over_out, under_in, over_in, under_out]
            for a, b in zip(ring, ring[1:] + ring[:1]):
                turn[a] = b
        return turn

    def face_next(self, dart: Dart) -> Dart:
        k, direction = dart
        return self.rotation[(k, -direction)]

    @cached_property
    def faces(self) -> list[list[Dart]]:
        """Each face as its boundary cycle of darts."""
        seen: set[Dart] = set()
        faces = []
        for k in range(self.segments):
            for start in ((k, 1), (k, -1)):
                if start in seen:
                    continue
                cycle, dart = [], start
                while dart not in seen:
                    seen.add(dart)
                    cycle.append(dart)
                    dart = self.face_next(dart)
                faces.append(cycle)
        return faces

    @property
    def realizable(self) -> bool:
        """Genus 0: a connected map with V - E + F = 2, i.e. n + 1 faces."""
        return len(self.faces) == self.state.size + 1


def is_realizable(state: State) -> bool:
    return PlanarMap(state).realizable


def check_realizable(state: State) -> None:
    """Raise NotationError naming a smallest set of crossings that cannot be drawn."""
    if is_realizable(state):
        return
    culprits = set(state.crossings)
    for label in state.crossings:
        if len(culprits) > 2 and not is_realizable(state.without(culprits - {label})):
            culprits.discard(label)
    tokens = " ".join(p.ascii() for p in state.without(set(state.crossings) - culprits))
    faces = len(PlanarMap(state).faces)
    raise NotationError(
        f"not realizable: no plane drawing of the rope has this crossing sequence "
        f"({faces} faces where {state.size + 1} are needed); "
        f"crossings {', '.join(map(str, sorted(culprits)))} alone ({tokens}) already cannot be drawn"
    )
