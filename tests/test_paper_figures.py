"""The figures of the paper that the planner must reproduce (crossing-states.md §5)."""

import pytest

from knotasp.examples import resolve_state
from knotasp.graph import Graph
from knotasp.notation import parse_state
from knotasp.planner import Problem, solve
from knotasp.solver import Setting, successors

EMPTY = parse_state("E_l-E_r")
UO_I, UO_II, UO_IV, AO_III = "UO_I", "UO_II", "UO_IV", "AO_III"


def fig1_graph(ops, identity, count) -> Graph:
    return solve(Problem(resolve_state("fig1"), EMPTY, Setting(ops), identity, count), with_plans=False).graph


@pytest.mark.parametrize(
    ("ops", "identity", "count", "states", "transitions"),
    [
        ((UO_I, UO_II, UO_IV), "shape", "typed", 14, 32),  # paper Fig. 4: 14 / 32
        ((UO_II, UO_IV), "labels", "pairs", 16, 32),
        ((UO_II, UO_IV, AO_III), "labels", "pairs", 21, 44),
        ((UO_I, UO_II, UO_IV), "labels", "pairs", 18, 37),
        ((UO_I, UO_II, UO_IV, AO_III), "labels", "pairs", 26, 61),
        ((UO_I, UO_II, UO_IV), "relabel", "pairs", 17, 36),
        ((UO_I, UO_II, UO_IV, AO_III), "relabel", "pairs", 25, 60),
    ],
)
def test_fig1_table(ops, identity, count, states, transitions):
    graph = fig1_graph(ops, identity, count)
    assert (len(graph.states), len(graph.transitions)) == (states, transitions)


def test_fig1_with_ao_iii_gives_21_states_and_55_not_the_papers_69_transitions():
    """The paper prints 21 states and 69 transitions once AO_III is added. We get
    its 21 states but 55 transitions. No consistent reading reproduces 69: states
    identified up to reversal, turning over or mirroring, counting operations
    instead of state pairs, counting plans, a looser Reidemeister III (any
    triangle), and typos in the start state were all tried (crossing-states.md
    §5). We keep the rules as stated rather than bend them to hit 69."""
    graph = fig1_graph((UO_I, UO_II, UO_IV, AO_III), "shape", "typed")
    assert len(graph.states) == 21
    assert len(graph.transitions) == 55


@pytest.mark.parametrize(
    ("ops", "plans"),
    [((UO_I, UO_II, UO_IV), 111), ((UO_II, UO_IV), 62), ((UO_I, UO_II, UO_IV, AO_III), 210), ((UO_IV,), 32)],
)
def test_fig1_plan_counts(ops, plans):
    result = solve(Problem(resolve_state("fig1"), EMPTY, Setting(ops), horizon=12))
    assert len(result.plans) == plans
    assert all(p.states[0] == resolve_state("fig1") and p.states[-1] == EMPTY for p in result.plans)


@pytest.mark.parametrize(
    ("identity", "overhand"),
    [("shape", "1u- 2l- 3u- 1l- 2u- 3l-"), ("labels", "1u- 2l- 5u- 1l- 2u- 5l-")],  # Fig. 1's labels kept
)
def test_overhand_is_s10_of_fig4(identity, overhand):
    graph = fig1_graph((UO_I, UO_II, UO_IV), identity, "typed")
    assert graph.name_of(parse_state(overhand)) == "S10"
    assert graph.name_of(EMPTY) == "S11"


def test_case_study_single_one_handed_fixed_left_plan():
    """Fig. 12: three right-end UO_IV, S10 -> S7 -> S5 -> S11 in Fig. 4."""
    setting = Setting((UO_IV,), fixed=("left",), one_hand=True)
    result = solve(Problem(resolve_state("overhand"), EMPTY, setting))
    assert len(result.plans) == 1
    (plan,) = result.plans
    assert [str(s) for s in plan.steps] == ["UO_IV(3,right)", "UO_IV(2,right)", "UO_IV(1,right)"]
    fig4 = fig1_graph((UO_I, UO_II, UO_IV), "shape", "typed")
    assert [fig4.name_of(s) for s in plan.states] == ["S10", "S7", "S5", "S11"]


def test_case_study_needs_the_fixture():
    """Without the fixed end the one hand has 2^3 = 8 type-IV plans."""
    result = solve(Problem(resolve_state("overhand"), EMPTY, Setting((UO_IV,), one_hand=True)))
    assert len(result.plans) == 8


def bowknot_tying():
    problem = Problem(EMPTY, resolve_state("bowknot"), Setting((UO_IV,)), "labels", "pairs")
    return solve(problem)


def test_bowknot_tying_graph_44_states_75_transitions_2048_plans():
    result = bowknot_tying()
    assert (len(result.graph.states), len(result.graph.transitions), len(result.plans)) == (44, 75, 2048)
    assert result.graph.name_of(EMPTY) == "S0" and result.graph.name_of(resolve_state("bowknot")) == "S43"
    assert all(step.op == "CO_IV" for plan in result.plans for step in plan.steps)


USUAL_ORDER = ["S0", "S2", "S7", "S11", "S13", "S20", "S26", "S31", "S38", "S41", "S43"]


def test_bowknot_usual_tying_order_is_co_iv_chain_with_one_co_ii():
    """Paper: S0 -> S2 -> S7 -> S11 -> S13 -> S20 -> S26 -> S31 -> S38 (by CO_II) -> S41 -> S43."""
    graph = bowknot_tying().graph
    number = {graph.name(i): i for i in range(len(graph.states))}
    for a, b in zip(USUAL_ORDER, USUAL_ORDER[1:]):
        steps = [t.step for t in graph.transitions if (t.source, t.target) == (number[a], number[b])]
        if a == "S31":
            assert steps == []  # not a type-IV transition: the one CO_II step
            back = successors(graph.states[number[b]], Setting((UO_II, UO_IV)))
            assert [str(s) for s, after in back if graph.name_of(after) == "S31"] == ["UO_II(6,7)"]
        else:
            assert len(steps) == 1 and steps[0].op == "CO_IV"


def test_bowknot_usual_tying_order_is_a_plan_with_uo_ii_and_uo_iv():
    type_iv = bowknot_tying().graph
    problem = Problem(EMPTY, resolve_state("bowknot"), Setting((UO_II, UO_IV)), "labels", "pairs")
    orders = {tuple(type_iv.name_of(s) for s in plan.states) for plan in solve(problem).plans}
    assert tuple(USUAL_ORDER) in orders


def test_fig7_knotting_plans_from_the_straight_rope():
    """Fig. 7: from E_l-E_r to the overhand objective; CO_IV(1), CO_IV(2), CO_IV(3) is one plan."""
    goal = resolve_state("fig7")
    result = solve(Problem(EMPTY, goal, Setting((UO_I, UO_II, UO_IV))))
    assert result.plans
    assert all(p.states[0] == EMPTY and p.states[-1] == goal for p in result.plans)
    assert all(step.op.startswith("CO_") for p in result.plans for step in p.steps)
    by_ops = {tuple((s.op, s.crossings) for s in p.steps): p for p in result.plans}
    plan = by_ops[(("CO_IV", (1,)), ("CO_IV", (2,)), ("CO_IV", (3,)))]
    # After CO_IV(1) the rope is E_l-C_1^{l-}-C_1^{u-}-E_r (the D points not yet crossed).
    assert plan.states[1].ascii() == "1l- 1u-"
    assert plan.states[2].ascii() == "1l- 2u- 1u- 2l-"
