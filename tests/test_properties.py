"""Properties of the operations over random realizable states from random plane curves."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotasp.graph import explore
from knotasp.notation import parse_state
from knotasp.planar import is_realizable
from knotasp.planner import Problem, solve
from knotasp.random_states import random_state
from knotasp.solver import Setting, plans, successors

ALL_OPS = Setting(("UO_I", "UO_II", "UO_IV", "AO_III"))
UNCROSSING = Setting(("UO_I", "UO_II", "UO_IV"))
EMPTY = parse_state("")
checks = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
states = st.builds(random_state, st.integers(1, 6), st.integers(0, 2**32 - 1))
small_states = st.builds(random_state, st.integers(1, 4), st.integers(0, 2**32 - 1))


@checks
@given(states)
def test_every_successor_of_a_realizable_state_is_realizable(state):
    for step, after in successors(state, ALL_OPS):
        assert is_realizable(after), (state.ascii(), str(step), after.ascii())
        removed = {c for c in state.crossings if c not in after.crossings}
        assert len(removed) == {"UO_I": 1, "UO_II": 2, "UO_IV": 1, "AO_III": 0}[step.op]
        assert removed == (set() if step.op == "AO_III" else set(step.crossings))


@checks
@given(states)
def test_every_uncrossing_step_is_undone_by_its_crossing_operation(state):
    for step, after in successors(state, UNCROSSING):
        problem = Problem(after, state, Setting((step.op,)), identity="labels", horizon=1)
        back = [p for p in solve(problem).plans if p.steps == (step.inverted(),)]
        assert len(back) == 1 and back[0].states[-1] == state


@checks
@given(states)
def test_ao_iii_twice_on_the_same_triangle_is_the_identity(state):
    for step, after in successors(state, Setting(("AO_III",))):
        again = [b for s, b in successors(after, Setting(("AO_III",))) if s == step]
        assert again == [state]


@checks
@given(small_states)
def test_every_plan_replays_to_its_goal(state):
    replayed: dict = {}  # each state's successors, asked of the solver once
    for plan in solve(Problem(state, EMPTY, ALL_OPS, identity="labels", horizon=6)).plans:
        current = state
        for step, expected in zip(plan.steps, plan.states[1:]):
            if current not in replayed:
                replayed[current] = dict(successors(current, ALL_OPS))
            current = replayed[current][step]
            assert current == expected
        assert current == EMPTY


@checks
@given(small_states)
def test_union_of_plans_is_the_graph_when_it_has_no_cycle(state):
    explored = explore(state, UNCROSSING)  # uncrossing only: every step removes crossings
    horizon = state.size  # the longest plan removes one crossing per step
    used = {
        (s, a, b)
        for p in plans(explored.edges(), state, {EMPTY}, horizon)
        for s, a, b in zip(p.steps, p.states, p.states[1:])
    }
    assert used == set(explored.edges())
