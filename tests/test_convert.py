"""Convert plans: down by UO steps from the start, up by CO steps to the goal.

Every step is replayed through the encodings: a UO step is a successor of its
state in the search from the start, a CO step the inverse of a successor of
the state it makes in the search from the goal; the last state is the goal.
"""

import json
from dataclasses import replace
from functools import cache

import pytest

from knotasp.cli import main
from knotasp.examples import resolve_state
from knotasp.identity import identity_key
from knotasp.notation import State
from knotasp.operations import DEFAULT_OPS, Step
from knotasp.planner import NoPlan, Problem, Result, solve
from knotasp.solver import Setting, successors

DEFAULT = Setting(DEFAULT_OPS)
ONE_HAND = Setting(("UO_IV",), one_hand=True)


@cache
def _successors(state: State, setting: Setting) -> dict[tuple[Step, State], Step]:
    """The successors of ``state`` (each transition mapped to its step, which carries its grasps)."""
    return {(step, after): step for step, after in successors(state, setting)}


def replay(result: Result) -> None:
    """Every step of every plan is a transition the encodings give, with the grasps they give."""
    setting, goal = result.problem.setting, result.problem.goal
    down, up = replace(setting, knotting=False), replace(setting, knotting=True)
    for plan in result.plans:
        assert plan.states[0] == result.problem.start
        for step, before, after in zip(plan.steps, plan.states, plan.states[1:]):
            if step.op.startswith("UO_"):
                found = _successors(before, down).get((step, after))
                assert found is not None, f"{before} -{step}-> {after} is no UO transition"
                assert step.grasps == found.grasps
            else:
                found = _successors(after, up).get((step.inverted(), before))
                assert found is not None, f"{after} -{step.inverted()}-> {before} is no UO transition"
                assert step.grasps == found.co_grasps  # the grasps of the CO step, from the inverse step rules
        assert identity_key(plan.states[-1], "shape") == identity_key(goal, "shape")
        assert plan.states[-1].relabelled() == goal.relabelled()  # not even turned over


def ops(plan) -> list[str]:
    return [step.op[:2] for step in plan.steps]


def convert(start: str, goal: str, setting: Setting = DEFAULT, **options) -> Result:
    result = solve(Problem(resolve_state(start), resolve_state(goal), setting, **options))
    assert result.kind == "convert"
    return result


def test_overhand_to_figure_eight_json_mixes_uo_and_co_shortest_first(capsys):
    assert main(["solve", "overhand", "--goal", "figure-eight", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["kind"] == "convert" and not data["knotting"] and data["identity"] == "relabel"
    plans = data["plans"]
    assert data["counts"]["plans"] == len(plans) > 1
    lengths = [len(p["steps"]) for p in plans]
    assert lengths == sorted(lengths) and lengths[0] == 5
    for plan in plans:
        kinds = [s["op"][:2] for s in plan["steps"]]
        assert "UO" in kinds and "CO" in kinds
        assert kinds == sorted(kinds, reverse=True)  # all UO steps, then all CO steps
        assert plan["states"][0] == "1u- 2l- 3u- 1l- 2u- 3l-"
        assert plan["steps"][-1]["to"] == "S13" and all(s["grasp"] for s in plan["steps"])
    # A shared kink gives the shortest plans; the straight rope is a junction too.
    assert "E_l-E_r" in {state for p in plans for state in p["states"]}
    assert all(len(p["states"][2].split()) == 2 for p in plans if len(p["steps"]) == 5)  # one crossing


def test_overhand_to_figure_eight_replays():
    result = convert("overhand", "figure-eight")
    assert len(result.plans) == 256
    replay(result)


def test_crossing_labels_name_the_current_crossings():
    """The up part is renamed into the start's labels; the crossings it makes get fresh ones."""
    first = convert("overhand", "figure-eight").plans[0]
    steps = ["UO_IV(1,left)", "UO_IV(2,left)", "CO_IV(4,left)", "CO_IV(5,left)", "CO_IV(6,right)"]
    assert [str(s) for s in first.steps] == steps
    assert [s.ascii() for s in first.states] == [
        "1u- 2l- 3u- 1l- 2u- 3l-",
        "2l- 3u- 2u- 3l-",
        "3u- 3l-",
        "4l- 3u- 3l- 4u-",
        "5u+ 4l- 3u- 5l+ 3l- 4u-",
        "5u+ 4l- 3u- 5l+ 6u+ 3l- 4u- 6l+",
    ]


def test_mirror_overhand_converts_through_the_straight_rope():
    result = convert("overhand-right", "overhand")
    assert result.plans and all(ops(p) == ["UO"] * 3 + ["CO"] * 3 for p in result.plans)
    assert all(State(()) in p.states for p in result.plans)  # no kink is shared by mirror images
    replay(result)


def test_one_hand_convert():
    result = convert("overhand", "figure-eight", ONE_HAND)
    assert result.plans and {s.op for p in result.plans for s in p.steps} == {"UO_IV", "CO_IV"}
    replay(result)


def test_best_convert():
    (plan,) = convert("overhand", "figure-eight", best=True).plans
    assert plan.cost[0] == len(plan.steps) == 5 and len(plan.grasps) == 5
    assert all(grasp in step.grasps for grasp, step in zip(plan.grasps, plan.steps))


def test_fixed_end_convert():
    result = convert("granny", "square", replace(ONE_HAND, fixed=("left",)), horizon=6)
    assert result.plans and all("left" not in {s.end for s in p.steps} for p in result.plans)
    replay(result)


def test_a_clamped_end_turns_a_knotting_problem_into_a_convert():
    """The kink `1l- 1u-` is crossing 2 of the overhand knot, so the knotting search finds it, but
    the plans from it make crossing 1 with E_l. With E_l clamped (no operation moves it, the rope
    beside it may be grasped) the plan undoes the kink with E_r and ties again with E_r."""
    kink, overhand = resolve_state("1l- 1u-"), resolve_state("overhand")
    free = solve(Problem(kink, overhand, ONE_HAND, identity="relabel"))
    assert free.kind == "knotting" and all("left" in {s.end for s in p.steps} for p in free.plans)
    result = solve(Problem(kink, overhand, replace(ONE_HAND, clamped=("left",)), identity="relabel"))
    assert result.kind == "convert" and result.plans
    assert all({s.end for s in p.steps} == {"right"} and ops(p) == ["UO"] + ["CO"] * 3 for p in result.plans)
    replay(result)


def test_knotting_and_unknotting_keep_their_kind(capsys):
    assert main(["solve", "E_l-E_r", "--goal", "fig7", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["kind"] == "knotting" and data["knotting"]
    assert main(["solve", "overhand", "--one-hand"]) == 0
    assert "(unknotting; ops UO_IV; one hand;" in capsys.readouterr().out


def test_text_says_convert(capsys):
    assert main(["solve", "overhand-right", "--goal", "overhand", "--one-hand", "--horizon", "6"]) == 0
    out = capsys.readouterr().out
    assert "(convert; ops UO_IV; one hand; identity relabel" in out
    assert "  1. S1 -UO_IV(1,left) [b E_l:1u+ front along]-> S2 " in out


@pytest.mark.parametrize(
    ("argv", "status", "words"),
    [
        (["overhand", "--goal", "1u+ 2u+ 1l+ 2l+"], 2, "knotasp: error: "),  # a goal no rope can take
        (["overhand", "--goal", "figure-eight", "--horizon", "4"], 1, "knotasp: no plan within horizon 4"),
        (["overhand", "--goal", "figure-eight", "--ops", "UO_II"], 1, "uncrossing both reaches no common state"),
    ],
)
def test_bad_convert(argv, status, words, capsys):
    assert main(["solve", *argv]) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("knotasp: ") and words in err


def test_no_common_state_is_no_plan():
    with pytest.raises(NoPlan, match="no common state"):
        solve(Problem(resolve_state("overhand"), resolve_state("figure-eight"), Setting(("UO_II",))))


@pytest.mark.parametrize("setting", [DEFAULT, ONE_HAND], ids=["default ops", "one hand"])
def test_counting_convert_plans_gives_the_number_enumerated(setting: Setting) -> None:
    """`solve --count-plans` on a convert counts the plans the down-then-up frame enumerates."""
    start, goal = resolve_state("overhand"), resolve_state("figure-eight")
    problem = Problem(start, goal, setting)
    assert solve(problem, count_only=True).plan_count == len(solve(problem).plans) > 0
