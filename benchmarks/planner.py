"""Timing of `solve` and `graph` on the paper's examples and on random states.

Run: python benchmarks/planner.py [--seeds 3] [--max-crossings 20]
Prints Markdown tables (seconds, states per second, ground program size).
A measurement, not a test: nothing here asserts anything.
"""

from __future__ import annotations

import argparse
import statistics
import time

from knotasp.examples import resolve_state
from knotasp.notation import State, parse_state
from knotasp.planner import Problem, solve
from knotasp.random_states import random_state
from knotasp.solver import Setting, transition_program_size

EMPTY = parse_state("")
DEFAULT = Setting(("UO_I", "UO_II", "UO_IV"))

PAPER_CASES = [
    ("fig1, Fig. 4 (shape/typed)", Problem(resolve_state("fig1"), EMPTY, DEFAULT)),
    (
        "fig1 + AO_III (shape/typed)",
        Problem(resolve_state("fig1"), EMPTY, Setting(("UO_I", "UO_II", "UO_IV", "AO_III"))),
    ),
    ("overhand, one hand, left fixed", Problem(resolve_state("overhand"), EMPTY, Setting(("UO_IV",), ("left",), True))),
    ("fig7 knotting (UO_I, UO_II, UO_IV)", Problem(EMPTY, resolve_state("fig7"), DEFAULT)),
    (
        "bowknot tying, one hand (labels/pairs)",
        Problem(EMPTY, resolve_state("bowknot"), Setting(("UO_IV",), one_hand=True), "labels", "pairs"),
    ),
    (
        "bowknot tying, UO_II + UO_IV (labels/pairs)",
        Problem(EMPTY, resolve_state("bowknot"), Setting(("UO_II", "UO_IV")), "labels", "pairs"),
    ),
]


def timed(problem: Problem, with_plans: bool) -> tuple[float, int, int, int]:
    started = time.perf_counter()
    result = solve(problem, with_plans=with_plans)
    seconds = time.perf_counter() - started
    return seconds, len(result.explored.successors), len(result.graph.transitions), len(result.plans)


def paper_table() -> None:
    print("| example | graph s | solve s | states | transitions | plans |")
    print("|---|---|---|---|---|---|")
    for name, problem in PAPER_CASES:
        graph_s, *_ = timed(problem, False)
        solve_s, _, transitions, plans = timed(problem, True)
        states = len(solve(problem, with_plans=False).graph.states)
        print(f"| {name} | {graph_s:.3f} | {solve_s:.3f} | {states} | {transitions} | {plans} |", flush=True)


def random_table(seeds: int, max_crossings: int) -> None:
    print("\nRandom realizable states from random plane curves (labels/pairs, median over seeds).")
    print("graph: UO_I, UO_II, UO_IV; solve: UO_IV only, horizon = crossings (2^n plans).\n")
    print("| crossings | ground atoms | ground rules | explored states | graph s | states/s | solve UO_IV s | plans |")
    print("|---|---|---|---|---|---|---|---|")
    for n in range(4, max_crossings + 1, 2):
        rows = []
        for seed in range(seeds):
            state: State = random_state(n, seed)
            atoms, rules = transition_program_size(state, DEFAULT)
            graph_s, explored, _, _ = timed(Problem(state, EMPTY, DEFAULT, "labels", "pairs"), False)
            if n <= 12:
                solve_s, _, _, plans = timed(
                    Problem(state, EMPTY, Setting(("UO_IV",)), "labels", "pairs", horizon=n), True
                )
            else:
                solve_s, plans = float("nan"), 0
            rows.append((atoms, rules, explored, graph_s, explored / graph_s, solve_s, plans))
        med = [statistics.median(col) for col in zip(*rows)]
        solve_cell = f"{med[5]:.2f}" if n <= 12 else "(2^n plans: skipped)"
        print(
            f"| {n} | {med[0]:.0f} | {med[1]:.0f} | {med[2]:.0f} | {med[3]:.2f} | {med[4]:.0f} | "
            f"{solve_cell} | {med[6]:.0f} |",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--max-crossings", type=int, default=20)
    args = parser.parse_args()
    paper_table()
    random_table(args.seeds, args.max_crossings)


if __name__ == "__main__":
    main()
