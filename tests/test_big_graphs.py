"""Exploring and planning on graphs of many states: batches, limits, and the planning frame's restriction."""

import pytest

from knotasp.cli import main
from knotasp.examples import resolve_state
from knotasp.graph import explore
from knotasp.notation import parse_state
from knotasp.planner import Problem, solve
from knotasp.random_states import random_state
from knotasp.solver import Setting, count_plans, plans, successors

EMPTY = parse_state("")
ALL_OPS = Setting(("UO_I", "UO_II", "UO_IV", "AO_III"))


def steps(found) -> list[list[str]]:
    return [[str(s) for s in p.steps] for p in found]


@pytest.mark.parametrize("batch", [1, 7, 100])
def test_the_batch_size_changes_nothing(batch):
    state = random_state(8, 1)
    whole = explore(state, ALL_OPS)
    assert len(whole.successors) == 395  # as the plain-Python search of benchmarks/planner.py finds
    batched = explore(state, ALL_OPS, batch_states=batch)
    assert {s: [(str(step), b) for step, b in out] for s, out in batched.successors.items()} == {
        s: [(str(step), b) for step, b in out] for s, out in whole.successors.items()
    }


def test_two_processes_find_the_same_graph_in_the_same_order():
    state = random_state(8, 1)
    alone = explore(state, ALL_OPS, batch_states=10, processes=1)
    shared = explore(state, ALL_OPS, batch_states=10, processes=2)  # levels of 20 states or more are shared
    assert [(s, [(str(step), b) for step, b in out]) for s, out in shared.successors.items()] == [
        (s, [(str(step), b) for step, b in out]) for s, out in alone.successors.items()
    ]
    assert (shared.atoms, shared.expanded) == (alone.atoms, alone.expanded)


def test_a_batch_gives_each_state_the_successors_it_has_alone():
    state = random_state(8, 2)
    explored = explore(state, ALL_OPS)
    for source in list(explored.successors)[:20]:
        alone = [(str(step), b) for step, b in successors(source, ALL_OPS)]
        assert [(str(step), b) for step, b in explored.successors[source]] == alone


@pytest.mark.parametrize("horizon", [2, 3, 4, 5, 8])
def test_the_planning_frame_over_the_states_within_the_horizon_finds_every_plan(horizon):
    start = resolve_state("fig1")
    explored = explore(start, Setting(("UO_I", "UO_II", "UO_IV", "AO_III")))
    goals = {EMPTY}
    within = explored.within(goals, horizon)
    assert within < explored.coreachable(goals) or horizon >= 8
    every = plans(explored.edges(explored.coreachable(goals)), start, goals, horizon)
    assert steps(plans(explored.edges(within), start, goals, horizon)) == steps(every)
    assert every or horizon < 3


def test_max_states_stops_with_one_line(capsys):
    assert main(["graph", "fig1", "--max-states", "5"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "more than 5 states are reachable" in err and "--max-states" in err


COUNTED = [
    Problem(resolve_state("fig1"), EMPTY, ALL_OPS, horizon=6),  # AO_III: the graph has cycles
    Problem(resolve_state("fig1"), EMPTY, ALL_OPS),
    Problem(EMPTY, resolve_state("bowknot"), Setting(("UO_IV",), one_hand=True), "labels", "pairs"),  # knotting
    Problem(resolve_state("overhand"), EMPTY, Setting(("UO_IV",), ("left",), True)),
    Problem(resolve_state("fig1"), EMPTY, ALL_OPS, horizon=2),  # none that short
]


@pytest.mark.parametrize("problem", COUNTED, ids=lambda p: f"{p.start.size}-{p.goal.size}-h{p.horizon}")
def test_the_plan_count_is_the_number_of_plans_enumerated(problem):
    counted = solve(problem, count_only=True)
    assert counted.plans == []  # none made
    assert counted.plan_count == len(solve(problem).plans)


def test_count_plans_of_a_start_that_is_a_goal():
    assert count_plans([], EMPTY, {EMPTY}, 3) == len(plans([], EMPTY, {EMPTY}, 3)) == 1


def test_solve_count_plans_prints_the_count(capsys):
    assert main(["solve", "fig1", "--count-plans"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[1] == "14 states, 32 transitions" and out.endswith("\n111 plans within horizon 12\n")
    assert main(["solve", "fig1", "--count-plans", "--json"]) == 0
    assert '"plans": 111' in capsys.readouterr().out
    assert main(["solve", "fig1", "--count-plans", "--horizon", "2"]) == 1
    assert main(["graph", "fig1", "--count-plans"]) == 2


def test_graph_with_two_processes_prints_the_same(capsys):
    state = random_state(10, 1).ascii()  # 517 states: its larger levels are shared
    printed = []
    for processes in ("1", "2"):
        assert main(["graph", state, "--ops", "UO_I,UO_II,UO_IV,AO_III", "--processes", processes]) == 0
        printed.append(capsys.readouterr().out)
    assert printed[0] == printed[1] and "states" in printed[0]
