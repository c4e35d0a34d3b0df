"""The cost of grounding the transition program, state by state, on a fixed set of states.

Run: python benchmarks/grounding.py [N SEED STATES]   (default: 12 1 1000)
The first STATES states of the graph of ``random_state(N, SEED)`` with all
four operations, in breadth-first order (found by the plain-Python search of
``planner.py``, so that no other clingo call is counted), are grounded and
solved in batches of ``BATCH_STATES``, as ``explore`` does; printed: ground
atoms a state and CPU milliseconds a state, next to two floors measured on the
same states: the plain search's successors, and clingo reading the same facts
with no rule at all (what any encoding that reads the states from facts pays).
CPU time on a shared machine varies by 20 % and more between runs; for a figure that does not, count instructions:

    valgrind --tool=callgrind --callgrind-out-file=/dev/null --collect-atstart=no \\
        --toggle-collect=clingo_control_add --toggle-collect=clingo_control_ground \\
        --toggle-collect=clingo_control_solve --toggle-collect='clingo_solve_handle_*' \\
        python benchmarks/grounding.py 12 1 300

("Collected" is the instructions inside clingo; divide by the states.)
A measurement, not a test.
"""

from __future__ import annotations

import sys
import time

import clingo
from planner import ALL_OPS, plain_successors  # benchmarks/planner.py, next to this file

from knotasp.notation import State
from knotasp.random_states import random_state
from knotasp.solver import BATCH_STATES, Setting, Transitions, _path_facts, signs_of


def first_states(state: State, count: int) -> list[tuple[tuple[int, str], ...]]:
    """The first ``count`` states of the graph in breadth-first order, as the plain search's words."""
    signs = {p.label: p.sign for p in state.passages}
    start = tuple((p.label, p.part) for p in state.passages)
    seen, order = {start}, [start]
    for word in order:
        if len(order) >= count:
            break
        for new in sorted(plain_successors(word, signs, ALL_OPS)):
            if new not in seen:
                seen.add(new)
                order.append(new)
    return order[:count]


def node_codes(word: tuple[tuple[int, str], ...]) -> tuple[int, ...]:
    """A plain search's word as the node codes the transition program reads."""
    return tuple(2 * label + (part == "l") for label, part in word)


def grounded(program: str, batch_states: list[tuple[int, ...]]) -> tuple[float, float]:
    """Ground atoms a state and CPU ms a state of ``program`` over the states, batch by batch."""
    atoms, started = 0, time.process_time()
    for first in range(0, len(batch_states), BATCH_STATES):
        batch = batch_states[first : first + BATCH_STATES]
        ctl = clingo.Control(["--warn=none"])
        ctl.add("base", [], program + "".join(_path_facts(s, p) for s, p in enumerate(batch)))
        ctl.ground([("base", [])])
        with ctl.solve(yield_=True) as handle:
            for model in handle:
                model.symbols(shown=True)
        atoms += int(ctl.statistics["problem"]["lp"]["atoms"])
    k = len(batch_states)
    return atoms / k, (time.process_time() - started) / k * 1000


def plain_ms(state: State, words: list[tuple[tuple[int, str], ...]]) -> float:
    """CPU ms a state of the plain search's successors of the same states."""
    signs = {p.label: p.sign for p in state.passages}
    started = time.process_time()
    for word in words:
        plain_successors(word, signs, ALL_OPS)
    return (time.process_time() - started) / len(words) * 1000


def main() -> None:
    n, seed, count = (int(a) for a in sys.argv[1:4]) if len(sys.argv) > 3 else (12, 1, 1000)
    state = random_state(n, seed)
    words = first_states(state, count)
    batch_states = [node_codes(word) for word in words]
    atoms, ms = grounded(Transitions(Setting(ALL_OPS), signs_of(state)).program, batch_states)
    _, facts_ms = grounded("#show.", batch_states)
    print(f"{len(batch_states)} states of random_state({n}, {seed}): {atoms:.0f} ground atoms a state, ", end="")
    print(f"{ms:.3f} ms CPU a state; the facts alone, no rule: {facts_ms:.3f} ms; ", end="")
    print(f"the plain search's successors: {plain_ms(state, words):.3f} ms")


if __name__ == "__main__":
    main()
