"""The command line as users and outside checks see it (interfaces.md)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from knotasp.cli import main


def run(capsys, *args):
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


def test_default_solve_is_fig4_with_111_plans(capsys):
    status, out, _ = run(capsys, "solve", "--horizon", "12")
    assert status == 0
    assert "14 states, 32 transitions, 111 plans within horizon 12" in out
    assert "S1   E_l-C_1^{u-}-C_2^{l-}-C_3^{l+}-C_4^{u+}-C_5^{u-}" in out
    plan_lines = [line for line in out.splitlines() if line.strip().split(".")[0].isdigit()]
    assert len(plan_lines) == 111 and plan_lines[-1].strip().endswith("-> S11")


def test_console_script_on_a_fresh_install(tmp_path):
    script = Path(sys.executable).with_name("knotasp")  # installed next to this Python
    done = subprocess.run(
        [str(script), "solve", "--horizon", "12"], capture_output=True, text=True, check=True, cwd=tmp_path
    )  # away from the source tree
    assert "14 states, 32 transitions, 111 plans" in done.stdout
    bad = subprocess.run([str(script), "solve", "1u+"], capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr


def test_solve_json_contract(capsys):
    status, out, _ = run(capsys, "solve", "fig1", "--json")
    data = json.loads(out)
    assert status == 0
    assert data["counts"] == {"states": 14, "transitions": 32, "plans": 111}
    assert (data["identity"], data["count"]) == ("shape", "typed")
    assert data["states"][0] == {
        "id": "S1",
        "state": "1u- 2l- 3l+ 4u+ 5u- 1l- 2u- 5l- 4l+ 3u+",
        "crossings": 5,
        "paper": "E_l-C_1^{u-}-C_2^{l-}-C_3^{l+}-C_4^{u+}-C_5^{u-}-C_1^{l-}-C_2^{u-}-C_5^{l-}-C_4^{l+}-C_3^{u+}-E_r",
    }
    ids = {s["id"] for s in data["states"]}
    for t in data["transitions"]:
        assert set(t) >= {"from", "to", "op", "crossings", "end"}
        assert t["from"] in ids and t["to"] in ids
        assert (t["end"] in ("left", "right")) == (t["op"] == "UO_IV")
    assert {"from": "S1", "to": "S2", "op": "UO_II", "crossings": [4, 5], "end": None} in data["transitions"]
    for plan in data["plans"]:
        assert plan["steps"][0]["from"] == "S1" and plan["steps"][-1]["to"] == "S11"
        for a, b in zip(plan["steps"], plan["steps"][1:]):
            assert a["to"] == b["from"]


def test_graph_json_has_no_plans(capsys):
    status, out, _ = run(capsys, "graph", "fig1", "--json")
    data = json.loads(out)
    assert status == 0 and "plans" not in data
    assert data["counts"] == {"states": 14, "transitions": 32}


def test_case_study_json(capsys):
    status, out, _ = run(capsys, "solve", "overhand", "--one-hand", "--fix-left", "--json")
    (plan,) = json.loads(out)["plans"]
    assert status == 0
    assert [(s["op"], s["crossings"], s["end"]) for s in plan["steps"]] == [
        ("UO_IV", [3], "right"),
        ("UO_IV", [2], "right"),
        ("UO_IV", [1], "right"),
    ]


def test_knotting_prints_crossing_operations(capsys):
    status, out, _ = run(capsys, "solve", "E_l-E_r", "--goal", "fig7", "--one-hand", "--json")
    data = json.loads(out)
    assert status == 0 and data["knotting"]
    assert data["states"][0]["id"] == "S0" and data["states"][0]["state"] == "E_l-E_r"
    assert all(s["op"] == "CO_IV" for p in data["plans"] for s in p["steps"])


def test_dot_file(capsys, tmp_path):
    dot = tmp_path / "fig4.dot"
    status, _, _ = run(capsys, "graph", "--dot", str(dot))
    text = dot.read_text()
    assert status == 0 and text.startswith("digraph") and text.count("->") == 32


def test_no_plan_within_horizon_exits_1(capsys):
    status, _, err = run(capsys, "solve", "fig1", "--ops", "UO_IV", "--horizon", "3")
    assert status == 1 and "no plan within horizon 3" in err


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["solve", "1u+ 2u+ 2l+"], "crossing 1 appears once"),
        (["solve", "1u+ 1u+"], "crossing 1 is upper twice"),
        (["solve", "1u+ 1l-"], "crossing 1 has two signs"),
        (["solve", "1u+ 2u+ 1l+ 2l+"], "not realizable"),
        (["solve", "1u+ ### 1l+"], "cannot read token '###'"),
        (["solve", "trefoil"], "unknown example 'trefoil'"),
        (["graph", "fig1", "--goal", "1u+"], "crossing 1 appears once"),
        (["solve", "--ops", "UO_V"], "unknown operation 'UO_V'"),
        (["solve", "--ops", "CO_IV"], "give its uncrossing form UO_IV"),
        (["solve", "--horizon", "0"], "must be at least 1"),
        (["solve", "--horizon", "ten"], "expected a whole number"),
        (["solve", "--one-hand", "--ops", "UO_II"], "--one-hand allows type-IV operations only"),
        (["solve", "--identity", "mirror"], "invalid choice: 'mirror'"),
        (["fly"], "invalid choice: 'fly'"),
        (["solve", "--dot", "/nonexistent/dir/x.dot"], "/nonexistent/dir/x.dot"),
        (["simulate", "ravel", "overhand", "--set", "pull_mos=1"], "not NAME=VALUE for a runner parameter"),
        (["trials", "ravel", "overhand", "--set", "max_steps=2.5"], "max_steps is a whole number, got '2.5'"),
        (["trials", "tie", "fig7", "--set", "pull_most=-1"], "pull_most is a finite number of at least 0"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, words):
    status, out, err = run(capsys, *args)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("knotasp: error: ") and words in err
