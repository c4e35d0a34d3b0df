"""Timing of `solve` and `graph` on the paper's examples and on random states.

Run: python benchmarks/planner.py [--seeds 3] [--max-crossings 20] [--max-states 30000] [--processes 2]
Prints Markdown tables (seconds, states per second, ground atoms a state,
peak memory, and the ratio to a plain-Python breadth-first search of the
same graph measured in the same process, by wall time and by CPU time). Each random graph runs in a child
process of its own (one at a time) so that its peak memory is its own.
A measurement, not a test: nothing here asserts anything.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from collections import deque

from knotasp.examples import resolve_state
from knotasp.graph import GraphTooLarge
from knotasp.notation import State, parse_state
from knotasp.planner import Problem, solve
from knotasp.random_states import random_state
from knotasp.solver import Setting, transition_program_size

EMPTY = parse_state("")
DEFAULT = Setting(("UO_I", "UO_II", "UO_IV"))
ALL_OPS = ("UO_I", "UO_II", "UO_IV", "AO_III")

# ---- The plain-Python breadth-first search to compare with (benchmark only: the
# package itself never applies an operation in Python). A state is its tuple of
# (label, part); faces are traced as in knotasp/planar.py.

Word = tuple[tuple[int, str], ...]
Dart = tuple[int, int]


def small_faces(word: Word, signs: dict[int, int]) -> list[list[Dart]]:
    """Faces of two or three darts; dart (k, +1) runs along segment k (from passage k-1 to k)."""
    n = len(word)
    turn: dict[Dart, Dart] = {(0, 1): (0, 1), (n, -1): (n, -1)}
    at: dict[int, dict[str, int]] = {}
    for i, (label, part) in enumerate(word):
        at.setdefault(label, {})[part] = i
    for label, pos in at.items():
        oo, oi, uo, ui = (pos["u"] + 1, 1), (pos["u"], -1), (pos["l"] + 1, 1), (pos["l"], -1)
        ring = (oo, uo, oi, ui) if signs[label] > 0 else (oo, ui, oi, uo)
        for a, b in zip(ring, ring[1:] + ring[:1]):
            turn[a] = b
    seen: set[Dart] = set()
    found = []
    for k in range(n + 1):
        for start in ((k, 1), (k, -1)):
            cycle, dart = [], start
            while dart not in seen:
                seen.add(dart)
                cycle.append(dart)
                dart = turn[(dart[0], -dart[1])]
            if 2 <= len(cycle) <= 3:
                found.append(cycle)
    return found


def plain_successors(word: Word, signs: dict[int, int], ops: tuple[str, ...]) -> set[Word]:
    n = len(word)
    out: set[Word] = set()

    def drop(*labels: int) -> Word:
        return tuple(p for p in word if p[0] not in labels)

    if "UO_I" in ops:
        out.update(drop(word[i][0]) for i in range(n - 1) if word[i][0] == word[i + 1][0])
    if "UO_IV" in ops and n:
        out.update((drop(word[0][0]), drop(word[-1][0])))
    faces = small_faces(word, signs) if "UO_II" in ops or "AO_III" in ops else []
    for face in faces:
        ks = [k for k, _ in face]
        if any(not 0 < k < n for k in ks) or len(set(ks)) != len(ks):
            continue  # a side is a terminal segment, or the face runs both ways along one
        sides = [(word[k - 1], word[k]) for k in ks]
        kinds = sorted(a[1] + b[1] if a[1] == b[1] else "m" for a, b in sides)
        if len(face) == 2 and "UO_II" in ops and kinds == ["ll", "uu"]:
            i, j = sides[0][0][0], sides[0][1][0]
            if i != j and signs[i] == -signs[j]:
                out.add(drop(i, j))
        corners = {word[k - 1 if d > 0 else k][0] for k, d in face}
        if len(face) == 3 and "AO_III" in ops and kinds == ["ll", "m", "uu"] and len(corners) == 3:
            new = list(word)
            for k in ks:
                new[k - 1], new[k] = word[k], word[k - 1]
            out.add(tuple(new))
    return out


def plain_graph(state: State, ops: tuple[str, ...]) -> tuple[int, int]:
    """States and (from, to) pairs reachable from ``state`` (identity labels, count pairs)."""
    signs = {p.label: p.sign for p in state.passages}
    start = tuple((p.label, p.part) for p in state.passages)
    seen, queue, pairs = {start}, deque([start]), 0
    while queue:
        targets = plain_successors(queue.popleft(), signs, ops)
        pairs += len(targets)
        for target in targets:
            if target not in seen:
                seen.add(target)
                queue.append(target)
    return len(seen), pairs


def cpu_seconds() -> float:
    """CPU time of this process and of its finished children (the second process of --processes 2)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def graph_case(n: int, seed: int, max_states: int, processes: int = 1) -> dict:
    """`knotasp graph STATE --ops UO_I,UO_II,UO_IV,AO_III --identity labels --count pairs` and the plain search."""
    state = random_state(n, seed)
    problem = Problem(state, EMPTY, Setting(ALL_OPS), "labels", "pairs", max_states=max_states, processes=processes)
    started, cpu = time.perf_counter(), cpu_seconds()
    try:
        result = solve(problem, False)
    except GraphTooLarge as stopped:  # the rate and size over the states expanded before the limit
        part = stopped.explored
        return {
            "n": n,
            "seed": seed,
            "over": max_states,
            "expanded": part.expanded,
            "states_per_s": part.expanded / (time.perf_counter() - started),
            "atoms_per_state": part.atoms / part.expanded,
            "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        }
    asp_s, asp_cpu = time.perf_counter() - started, cpu_seconds() - cpu
    started, cpu = time.perf_counter(), cpu_seconds()
    plain_states, plain_pairs = plain_graph(state, ALL_OPS)
    plain_s, plain_cpu = time.perf_counter() - started, cpu_seconds() - cpu
    explored = result.explored
    return {
        "n": n,
        "seed": seed,
        "states": len(result.graph.states),
        "pairs": len(result.graph.transitions),
        "identical": (plain_states, plain_pairs) == (len(result.graph.states), len(result.graph.transitions)),
        "asp_s": asp_s,
        "plain_s": plain_s,
        "cpu_ratio": asp_cpu / plain_cpu,
        "atoms_per_state": explored.atoms / explored.expanded,
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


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


def all_ops_table(seeds: int, max_crossings: int, max_states: int, processes: int = 1) -> None:
    print("\nThe whole graph with all four operations (labels/pairs), each case in a child process,")
    print(f"against a plain-Python breadth-first search in the same process; over {max_states} states: skipped.\n")
    print("| crossings | seed | states | pairs | same counts | graph s | states/s | atoms a state | peak MiB |", end="")
    print(" plain s | ratio | CPU ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in range(4, max_crossings + 1, 2):
        for seed in range(seeds):
            command = [sys.executable, __file__, "--case", str(n), str(seed), "--max-states", str(max_states)]
            command += ["--processes", str(processes)]
            row = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)
            if "over" in row:  # stopped at the limit: the rate over the states expanded until then
                print(
                    f"| {n} | {seed} | > {row['over']} ({row['expanded']} expanded) | | | | "
                    f"{row['states_per_s']:.0f} | {row['atoms_per_state']:.0f} | {row['peak_mib']:.0f} | | | |",
                    flush=True,
                )
                continue
            print(
                f"| {n} | {seed} | {row['states']} | {row['pairs']} | {'yes' if row['identical'] else 'NO'} | "
                f"{row['asp_s']:.2f} | {row['states'] / row['asp_s']:.0f} | {row['atoms_per_state']:.0f} | "
                f"{row['peak_mib']:.0f} | {row['plain_s']:.2f} | {row['asp_s'] / row['plain_s']:.1f} | "
                f"{row['cpu_ratio']:.1f} |",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--max-crossings", type=int, default=20)
    parser.add_argument("--max-states", type=int, default=30_000, help="skip all-operation graphs larger than this")
    parser.add_argument("--only", choices=("paper", "random", "all-ops"), help="one table only")
    parser.add_argument("--processes", type=int, choices=(1, 2), default=1, help="explore with one or two processes")
    parser.add_argument("--case", type=int, nargs=2, metavar=("N", "SEED"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(graph_case(*args.case, args.max_states, args.processes)))
        return
    if args.only in (None, "paper"):
        paper_table()
    if args.only in (None, "random"):
        random_table(args.seeds, args.max_crossings)
    if args.only in (None, "all-ops"):
        all_ops_table(args.seeds, args.max_crossings, args.max_states, args.processes)


if __name__ == "__main__":
    main()
