"""The crossing-state graph: states reachable by the allowed operations.

States are explored breadth-first with their original labels, one clingo
call per batch of states of a level (``BATCH_STATES``) that gives every
successor of every state of it (:class:`knotasp.solver.Transitions`);
identical successors are merged before the next level. The graph shown to users
merges the states that the chosen identity calls the same and counts
transitions as ``(from, to)`` pairs or ``(from, type, to)`` triples; states are
numbered as in crossing-states.md §4.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from knotasp.identity import Key, identity_key
from knotasp.notation import State
from knotasp.operations import Step
from knotasp.solver import BATCH_STATES, Codes, Decoder, Edge, Setting, Transitions, codes, signs_of

if TYPE_CHECKING:
    from concurrent.futures import Future

# A level of at least this many batches is shared with a second process (both cores): below
# it, starting the process and sending the states cost more than the second core gives.
SHARED_BATCHES = 2
HELPER_SHARE = 0.55  # of a shared level's batches: about what balances the two (docs/benchmarks.md)
Found = list[list[tuple[Step, Codes]]]  # the successors of each state of a batch


class GraphTooLarge(RuntimeError):
    """Exploration stopped at the state limit; ``explored`` holds what was expanded so far."""

    def __init__(self, message: str, explored: Explored):
        super().__init__(message)
        self.explored = explored


@dataclass
class Explored:
    """Every state reachable from ``start`` (original labels) and its successors."""

    start: State
    successors: dict[State, list[tuple[Step, State]]] = field(default_factory=dict)
    atoms: int = 0  # ground atoms of the transition program over all batches
    expanded: int = 0  # states grounded (atoms / expanded: atoms a state)

    def edges(self, keep: set[State] | None = None) -> list[Edge]:
        return [
            (step, a, b)
            for a, out in self.successors.items()
            for step, b in out
            if keep is None or (a in keep and b in keep)
        ]

    def coreachable(self, goals: Iterable[State]) -> set[State]:
        """States from which some goal can be reached."""
        return set(self._distances(goals, self._predecessors()))

    def _predecessors(self) -> dict[State, set[State]]:
        back: dict[State, set[State]] = {}
        for a, out in self.successors.items():
            for _, b in out:
                back.setdefault(b, set()).add(a)
        return back

    @staticmethod
    def _distances(
        sources: Iterable[State], neighbours: dict[State, set[State]], limit: int | None = None
    ) -> dict[State, int]:
        """Steps from the nearest source along ``neighbours``, up to ``limit``."""
        dist = dict.fromkeys(sources, 0)
        queue = deque(dist)
        while queue:
            state = queue.popleft()
            if limit is not None and dist[state] >= limit:
                continue
            for other in neighbours.get(state, ()):
                if other not in dist:
                    dist[other] = dist[state] + 1
                    queue.append(other)
        return dist

    def within(self, goals: Iterable[State], horizon: int) -> set[State]:
        """The states a plan of at most ``horizon`` steps from the start to a goal can visit:
        those whose distance from the start plus their distance to a goal is at most ``horizon``."""
        forward = {a: {b for _, b in out} for a, out in self.successors.items()}
        start = self._distances([self.start], forward, horizon)
        goal = self._distances(goals, self._predecessors(), horizon)
        return {s for s, d in start.items() if s in goal and d + goal[s] <= horizon}


_helper_program: Transitions | None = None  # the second process's own transition program


def _start_helper(setting: Setting, signs: dict[int, int]) -> None:
    global _helper_program
    _helper_program = Transitions(setting, signs)


def _expand_in_helper(batches: list[list[Codes]], grasps: bool) -> tuple[list[Found], int]:
    assert _helper_program is not None
    before = _helper_program.atoms
    return [_helper_program.expand(batch, grasps) for batch in batches], _helper_program.atoms - before


class Helper:
    """A second process with its own clingo that expands every other batch of a large level."""

    def __init__(self, setting: Setting, signs: dict[int, int]):
        import multiprocessing  # only for a second process: the imports cost a plain solve 10 %
        from concurrent.futures import ProcessPoolExecutor

        # fork: the child starts with the package imported and the program text made
        context = multiprocessing.get_context("fork")
        self.pool = ProcessPoolExecutor(1, mp_context=context, initializer=_start_helper, initargs=(setting, signs))

    def submit(self, batches: list[list[Codes]], grasps: bool) -> Future:
        return self.pool.submit(_expand_in_helper, batches, grasps)

    def close(self) -> None:
        self.pool.shutdown()


def _expanded(
    program: Transitions, batches: Sequence[list[Codes]], grasps: bool, helper: Helper | None
) -> Iterator[tuple[list[Codes], Found]]:
    """Each batch with its successors, in batch order; with ``helper``, its share of them is done there."""
    if helper is None or len(batches) < SHARED_BATCHES:
        for batch in batches:
            yield batch, program.expand(batch, grasps)
        return
    # The helper takes HELPER_SHARE of the batches, spread over the level: this process also
    # merges and decodes every successor, so it expands fewer.
    theirs = [i for i in range(len(batches)) if int((i + 1) * HELPER_SHARE) > int(i * HELPER_SHARE)]
    future = helper.submit([batches[i] for i in theirs], grasps)
    ours = set(range(len(batches))) - set(theirs)
    mine = {i: program.expand(batches[i], grasps) for i in sorted(ours)}
    found, atoms = future.result()
    program.atoms += atoms
    program.expanded += sum(len(batches[i]) for i in theirs)
    sent = dict(zip(theirs, found))
    steps: dict[Step, Step] = {}  # the helper's steps arrive as copies: one object a step
    for i, batch in enumerate(batches):
        if i in mine:
            yield batch, mine.pop(i)
        else:
            yield batch, [[(steps.setdefault(step, step), path) for step, path in out] for out in sent.pop(i)]


def explore(
    start: State,
    setting: Setting,
    max_states: int = 100_000,
    progress: Callable[[int, int], None] | None = None,
    batch_states: int = BATCH_STATES,
    grasps: bool = False,
    processes: int = 1,
) -> Explored:
    """Breadth-first search of every state reachable from ``start``, a level (or batch) per clingo call.

    With ``grasps``, every step carries its grasps (the planner asks for them only for plan steps).
    ``processes=2`` shares every level of two batches or more with a second process (both cores);
    the graph, its order and its counts are the same.
    """
    explored = Explored(start)
    signs = signs_of(start)
    program, decode = Transitions(setting, signs), Decoder(signs)
    helper: Helper | None = None
    seen: dict[Codes, State] = {codes(start): start}
    frontier = [codes(start)]
    try:
        while frontier:
            following: list[Codes] = []
            batches = [frontier[first : first + batch_states] for first in range(0, len(frontier), batch_states)]
            if processes > 1 and helper is None and len(batches) >= SHARED_BATCHES:
                helper = Helper(setting, signs)
            for batch, found in _expanded(program, batches, grasps, helper):
                for path, out_found in zip(batch, found):
                    out = []
                    for step, new in out_found:
                        state = seen.get(new)
                        if state is None:
                            if len(seen) >= max_states:
                                explored.atoms, explored.expanded = program.atoms, program.expanded
                                raise GraphTooLarge(
                                    f"more than {max_states} states are reachable from {start.ascii()} "
                                    f"({len(explored.successors)} expanded); raise --max-states or restrict --ops",
                                    explored,
                                )
                            state = seen[new] = decode(new)
                            following.append(new)
                        out.append((step, state))
                    explored.successors[seen[path]] = out
                if progress:
                    progress(len(explored.successors), len(seen))
            frontier = following
    finally:
        if helper is not None:
            helper.close()
    explored.atoms, explored.expanded = program.atoms, program.expanded
    return explored


@dataclass(frozen=True)
class Transition:
    source: int  # index into Graph.states
    target: int
    step: Step  # read in the direction of the user's problem


@dataclass
class Graph:
    """States in number order; numbers start at 1 (unknotting) or 0 (knotting)."""

    identity: str
    count: str
    first_number: int
    states: list[State] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)
    index: dict[Key, int] = field(default_factory=dict)
    # The key of every explored state kept, computed once (reports look states up often).
    keys: dict[State, Key] = field(default_factory=dict, repr=False)

    def name(self, i: int) -> str:
        return f"S{i + self.first_number}"

    def find(self, state: State) -> int | None:
        key = self.keys.get(state)
        if key is None:
            key = self.keys[state] = identity_key(state, self.identity)
        return self.index.get(key)

    def name_of(self, state: State) -> str:
        i = self.find(state)
        return self.name(i) if i is not None else "?"


def build_graph(explored: Explored, goals: set[State], identity: str, count: str, knotting: bool) -> Graph:
    """Merge states under ``identity``, keep those on a path to a goal, number them.

    Unknotting: breadth-first from the start (S1) along the transitions in
    successor order. Knotting: the exploration ran from the knot; number from
    the straight rope (S0) along the reversed transitions, read as crossing
    operations and ordered by the crossings they create.
    """
    keep = explored.coreachable(goals)
    keys = {state: identity_key(state, identity) for state in explored.successors if state in keep}

    # Class edges: the first member's own transitions first, so that numbering
    # follows the state that was reached first, then those of other members.
    members: dict[Key, list[State]] = {}
    for state, k in keys.items():
        members.setdefault(k, []).append(state)
    out: dict[Key, list[tuple[Step, Key]]] = {k: [] for k in members}
    for k, states in members.items():
        for state in states:
            for step, succ in explored.successors[state]:
                if succ in keep and (ks := keys[succ]) != k:
                    if knotting:
                        out[ks].append((step.inverted(), k))
                    else:
                        out[k].append((step, ks))
    if knotting:
        root = keys[next(g for g in goals if g in keep)]

        def order(edge: tuple[Step, Key]) -> tuple:
            return (edge[0].crossings, edge[0].sort_key)
    else:
        root = keys[explored.start]

        def order(edge: tuple[Step, Key]) -> tuple:
            return edge[0].sort_key

    graph = Graph(identity, count, first_number=0 if knotting else 1, keys=keys)
    graph.index[root] = 0
    graph.states.append(members[root][0])
    queue, counted = deque([root]), set()
    while queue:
        k = queue.popleft()
        for step, succ in sorted(out[k], key=order):
            if succ not in graph.index:
                graph.index[succ] = len(graph.states)
                graph.states.append(members[succ][0])
                queue.append(succ)
            ident = (k, succ) if count == "pairs" else (k, step.type, succ)
            if ident not in counted:
                counted.add(ident)
                graph.transitions.append(Transition(graph.index[k], graph.index[succ], step))
    return graph
