"""Operations and constraints from the user's own encoding files (--encoding)."""

import re
from pathlib import Path

from knotasp.cli import main
from knotasp.examples import resolve_state
from knotasp.notation import parse_state
from knotasp.planner import Problem, solve
from knotasp.solver import Setting, successors

README = Path(__file__).resolve().parent.parent / "README.md"


def readme_encoding(tmp_path: Path) -> str:
    body = re.search(r"```lp\n(% uo_iv2\.lp.*?)```", README.read_text(), re.S).group(1)
    path = tmp_path / "uo_iv2.lp"
    path.write_text(body)
    return str(path)


def test_readme_operation_gives_plans_that_replay(tmp_path):
    setting = Setting(("UO_IV",), extra=(readme_encoding(tmp_path),))
    start = resolve_state("overhand")
    result = solve(Problem(start, parse_state(""), setting, identity="labels"))
    assert any(step.op == "UO_IV2" for plan in result.plans for step in plan.steps)
    assert len(result.plans) == 12  # 8 plans of UO_IV alone, 4 more with one UO_IV2
    for plan in result.plans:
        current = start
        for step, expected in zip(plan.steps, plan.states[1:]):
            current = dict(successors(current, setting))[step]
            assert current == expected
    two = [str(step) for step, _ in successors(start, setting) if step.op == "UO_IV2"]
    # The right end passes under crossing 3: a pinned lower terminal segment cannot be
    # drawn out (grasps.lp), so only the left end can do the two-crossing pull.
    assert two == ["UO_IV2(1,2,left)"]


def test_user_constraint_file(tmp_path, capsys):
    rule = tmp_path / "no_left.lp"
    rule.write_text("blocked(O,S) :- applicable(O,S), O = uo_iv(_,left).\n")
    assert main(["solve", "overhand", "--one-hand", "--encoding", str(rule), "--json"]) == 0
    assert "left" not in capsys.readouterr().out.split('"plans"')[1]


def test_bad_encoding_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.lp"
    bad.write_text("applicable(x\n")
    assert main(["solve", "--encoding", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.lp:2:1" in err and "syntax error" in err
    assert main(["solve", "--encoding", str(tmp_path / "none.lp")]) == 2
    assert "cannot read encoding" in capsys.readouterr().err
