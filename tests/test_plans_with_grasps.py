"""Plans that say where to grasp, from which side and how to move (paper, sections IV and V)."""

import itertools
import json

from knotasp.cli import main
from knotasp.examples import resolve_state
from knotasp.notation import parse_state
from knotasp.planner import Problem, solve
from knotasp.solver import Setting

EMPTY = parse_state("")


def run_json(capsys, *args) -> dict:
    assert main(list(args) + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_case_study_grasps_the_upper_part_from_the_front(capsys):
    data = run_json(capsys, "solve", "overhand", "--one-hand", "--fix-left")
    (plan,) = data["plans"]
    assert [(s["op"], s["crossings"], s["end"]) for s in plan["steps"]] == [
        ("UO_IV", [3], "right"),
        ("UO_IV", [2], "right"),
        ("UO_IV", [1], "right"),
    ]
    for step in plan["steps"]:
        grasp, (crossing,) = step["grasp"], step["crossings"]
        assert grasp["side"] == "front" and grasp["position"] == 0.5
        upper = next(t for t in grasp["segment"] if t.startswith(f"{crossing}u"))  # held next to C^u
        assert upper and "E_l" not in grasp["segment"]  # never on the clamped terminal segment
        assert grasp["type"] == "b" or (grasp["type"], grasp["part"]) == ("a", "upper")


def test_up_end_and_down_end_crossings_follow_fig6(capsys):
    """Up-end: the terminal segment itself, drawn along; down-end: the upper strand, carried across."""
    steps = run_json(capsys, "solve", "overhand", "--one-hand", "--fix-left")["plans"][0]["steps"]
    # 1u- 2l- 3u- 1l- 2u- 3l-: the right end passes under 3 (down-end), then over 2 (up-end).
    assert (steps[0]["grasp"]["type"], steps[0]["grasp"]["motion"]) == ("a", "across")
    assert steps[1]["grasp"]["segment"] == ["2u-", "E_r"] and steps[1]["grasp"]["motion"] == "along"


def test_fig7_one_handed_knotting_grasps_dividing_points(capsys):
    data = run_json(capsys, "solve", "E_l-E_r", "--goal", "fig7", "--one-hand")
    by_order = {tuple(s["crossings"][0] for s in p["steps"]): p for p in data["plans"]}
    plan = by_order[(1, 2, 3)]
    for i, step in enumerate(plan["steps"], start=1):
        assert step["op"] == "CO_IV"
        assert step["grasp"] == {
            "type": "b",
            "point": f"{i}u-",
            "position": None,
            "side": "front",
            "motion": "across",
            "cross": f"{i}l-",
            "sign": -1,
        }
    dividing = {s["id"]: s["dividing"] for s in data["states"]}
    assert dividing["S0"] == "E_l-D_1^{l-}-D_2^{u-}-D_3^{l-}-D_1^{u-}-D_2^{l-}-D_3^{u-}-E_r"
    assert dividing[plan["steps"][0]["to"]] == "E_l-C_1^{l-}-D_2^{u-}-D_3^{l-}-C_1^{u-}-D_2^{l-}-D_3^{u-}-E_r"


def test_fig7_text_names_the_dividing_points(capsys):
    assert main(["solve", "E_l-E_r", "--goal", "fig7", "--one-hand"]) == 0
    out = capsys.readouterr().out
    assert "-CO_IV(1,left) [D_1^{u-} onto D_1^{l-} front across]-> S1" in out
    assert "S1  E_l-C_1^{l-}-D_2^{u-}-D_3^{l-}-C_1^{u-}-D_2^{l-}-D_3^{u-}-E_r" in out


def test_bowknot_one_handed_tying_graph(capsys):
    data = run_json(
        capsys, "solve", "E_l-E_r", "--goal", "bowknot", "--one-hand", "--identity", "labels", "--count", "pairs"
    )
    assert data["counts"] == {"states": 44, "transitions": 75, "plans": 2048}
    assert all(t["op"] == "CO_IV" for t in data["transitions"])
    assert all(s["grasp"]["side"] == "front" and s["grasp"]["point"] for p in data["plans"] for s in p["steps"])


def brute_force_cost(problem: Problem) -> tuple[int, int, int]:
    """The cheapest (steps, side changes, Type-A grasps) over every shortest plan and grasp choice."""
    every = solve(problem).plans
    shortest = min(len(p.steps) for p in every)
    best = None
    for plan in (p for p in every if len(p.steps) == shortest):
        options = [list(step.grasps) for step in plan.steps]
        for choice in itertools.product(*options):
            sides = [[g.side] if g.side != "either" else ["front", "back"] for g in choice]
            changes = min(sum(a != b for a, b in zip(s, s[1:])) for s in itertools.product(*sides))
            cost = (shortest, changes, sum(g.type == "a" for g in choice))
            best = cost if best is None else min(best, cost)
    return best


def test_best_plan_is_a_cheapest_plan_and_reports_its_cost(capsys):
    for args, problem in [
        (["solve", "fig1"], Problem(resolve_state("fig1"), EMPTY, Setting(("UO_I", "UO_II", "UO_IV")))),
        (
            ["solve", "overhand", "--fix-left"],
            Problem(resolve_state("overhand"), EMPTY, Setting(("UO_I", "UO_II", "UO_IV"), ("left",))),
        ),
        (
            ["solve", "E_l-E_r", "--goal", "figure-eight"],
            Problem(EMPTY, resolve_state("figure-eight"), Setting(("UO_I", "UO_II", "UO_IV")), "labels"),
        ),
    ]:
        data = run_json(capsys, *args, "--best")
        (plan,) = data["plans"]
        cost = plan["cost"]
        assert (cost["steps"], cost["side_changes"], cost["type_a_grasps"]) == brute_force_cost(problem)
        assert len(plan["steps"]) == cost["steps"]


def test_best_text_reports_the_cost(capsys):
    assert main(["solve", "overhand", "--one-hand", "--fix-left", "--best"]) == 0
    assert "(cost: 3 steps, 0 side changes, 2 Type-A grasps)" in capsys.readouterr().out
