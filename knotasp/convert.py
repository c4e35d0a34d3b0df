"""The bookkeeping of convert plans: two searches joined at the states both reach.

A convert plan goes down by UO steps from the start and up by CO steps to the
goal. Its transitions come from two searches (``graph.explore``): uncrossing
from the start, in the start's crossing labels, and uncrossing from the goal
(read backwards as CO steps, as for knotting), in the goal's labels. The two
label crossings independently, so they are joined over canonical states:
every state with its crossings numbered by first appearance, which is the
relabel identity. Shape identity would be wrong here: no operation turns the
rope over or swaps its ends, so a state seen from the back is another rope on
the table.

Each joined transition names its crossings in the canonical labels of its
larger state (the one that has them all). A plan found over the joined
transitions is renamed step by step into the start's labels: the crossings of
each step's source are matched with the plan's current state by first
appearance, and the crossings a CO step makes take fresh labels. Nothing here
applies an operation; every transition is one the encodings gave.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from knotasp.graph import Explored
from knotasp.notation import State
from knotasp.operations import Step
from knotasp.solver import Edge, Plan

DOWN, UP = "down", "up"


def first_appearance(state: State) -> dict[int, int]:
    """The canonical labels of ``state``: its crossings numbered 1, 2, ... along the rope."""
    return {label: i for i, label in enumerate(state.crossings, start=1)}


@dataclass
class Origin:
    """A joined transition as one search found it."""

    part: str  # DOWN: from the start's search; UP: from the goal's (executed as its CO inverse)
    step: Step  # the step that search found (an uncrossing one, for the up part too)
    state: State  # the state it was found from, in that search's labels
    labels: dict[int, int]  # that search's labels to the canonical ones of the larger state
    source: State  # the transition's source and target in those canonical labels
    target: State


@dataclass
class Joined:
    """The transitions of both searches over canonical states, each once."""

    start: State  # in its own labels: plans are renamed into them
    origins: dict[Edge, Origin] = field(default_factory=dict)  # the first search to give each
    parts: dict[Edge, set[str]] = field(default_factory=dict)
    renamings: dict[tuple[State, Edge], tuple[Step, State, dict[int, int]]] = field(default_factory=dict, repr=False)

    def add(self, part: str, explored: Explored) -> None:
        for a, out in explored.successors.items():
            for step, b in out:
                # The down part keeps the direction of its search; the up part is read backwards.
                source, target, shown = (a, b, step) if part == DOWN else (b, a, step.inverted())
                larger = a if a.size >= b.size else b
                labels = first_appearance(larger)
                key = (shown.renamed(labels), source.relabelled(), target.relabelled())
                if key not in self.origins:
                    self.origins[key] = Origin(part, step, a, labels, source.renamed(labels), target.renamed(labels))
                self.parts.setdefault(key, set()).add(part)

    def part(self, edge: Edge) -> str:
        """DOWN or UP, or "" for a transition both searches give (it may come in either part)."""
        parts = self.parts[edge]
        return next(iter(parts)) if len(parts) == 1 else ""

    def explored(self, down: Explored, up: Explored) -> Explored:
        """The joined transitions as one search from the start, for the graph and the horizon."""
        combined = Explored(self.start.relabelled())
        for step, a, b in self.origins:
            combined.successors.setdefault(a, []).append((step, b))
            combined.successors.setdefault(b, [])
        combined.successors.setdefault(combined.start, [])
        combined.atoms, combined.expanded = down.atoms + up.atoms, down.expanded + up.expanded
        return combined

    def with_grasps(self, edge: Edge, grasped: Step) -> Edge:
        """``edge`` with the grasps of its origin's step (``grasped``, as its search gave them)."""
        origin = self.origins[edge]
        shown = grasped if origin.part == DOWN else grasped.inverted()  # a CO step is grasped as such
        return (shown.renamed(origin.labels), edge[1], edge[2])

    def step_from(self, state: State, edge: Edge) -> tuple[Step, State, dict[int, int]]:
        """``edge`` taken from ``state`` (in a plan's labels): its step, the state it makes, the renaming.

        The crossings a CO step makes are called by the next numbers above every label the plan has
        used so far: the start's, and those made before, which a convert plan's up part never removes.
        """
        found = self.renamings.get((state, edge))
        if found is None:
            origin = self.origins[edge]
            labels = dict(zip(origin.source.crossings, state.crossings))  # the same passages: the same order
            fresh = max((*self.start.crossings, *state.crossings), default=0) + 1
            for label in origin.target.crossings:
                if label not in labels:
                    labels[label], fresh = fresh, fresh + 1
            found = self.renamings[state, edge] = (edge[0].renamed(labels), origin.target.renamed(labels), labels)
        return found

    def renamed(self, plan: Plan) -> Plan:
        """A plan over canonical states in the start's labels (each step renamed from where the plan is)."""
        state, steps, states, grasps = self.start, [], [self.start], []
        for n, edge in enumerate(zip(plan.steps, plan.states, plan.states[1:])):
            step, state, labels = self.step_from(state, edge)
            steps.append(step)
            states.append(state)
            if plan.grasps:
                grasps.append(plan.grasps[n].renamed(labels))
        return replace(plan, steps=tuple(steps), states=tuple(states), grasps=tuple(grasps))
