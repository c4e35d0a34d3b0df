"""An operation is one file: its rules and its declaration (name, inverse, order) in encodings/operations/."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import clingo
import pytest

from knotasp.examples import resolve_state
from knotasp.operations import operations
from knotasp.solver import Setting, Transitions, _path_facts, codes, encoding_text, signs_of

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"


def readme_operation() -> str:
    return re.search(r"```lp\n(% uo_iv2\.lp.*?)```", README.read_text(), re.S).group(1)


def test_built_in_operations_are_read_from_their_files():
    found = {name: (op.inverse, op.order, op.encoding) for name, op in operations().items()}
    assert found == {
        "UO_I": ("CO_I", 0, "operations/uo_i.lp"),
        "UO_II": ("CO_II", 1, "operations/uo_ii.lp"),
        "UO_IV": ("CO_IV", 2, "operations/uo_iv.lp"),
        "AO_III": ("AO_III", 4, "operations/ao_iii.lp"),
    }


def test_an_operation_file_dropped_into_a_copy_of_the_package_is_built_in(tmp_path):
    """The README's uo_iv2.lp in the operations folder of a copy of the package: no Python edit."""
    package = tmp_path / "knotasp"
    shutil.copytree(ROOT / "knotasp", package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "encodings", package / "encodings", ignore=shutil.ignore_patterns("__pycache__"))
    (package / "encodings" / "operations" / "uo_iv2.lp").write_text(readme_operation())
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    command = [sys.executable, "-m", "knotasp.cli", "solve", "overhand", "--ops", "UO_IV,UO_IV2"]
    command += ["--identity", "labels"]
    done = subprocess.run(command, capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "ops UO_IV,UO_IV2;" in done.stdout  # ordered by the file's operation/3 fact
    assert "12 plans within horizon 12" in done.stdout  # as with --encoding uo_iv2.lp (test_extra_encodings)
    assert "UO_IV2(1,2,left) [b E_l:1u- front along]" in done.stdout
    # The installed package itself is unchanged: the shipped defaults do not know UO_IV2.
    assert "UO_IV2" not in operations()


SETTINGS = [
    Setting(("UO_I", "UO_II", "UO_IV", "AO_III")),
    Setting(("UO_IV",), fixed=("left",), one_hand=True),
    Setting(("UO_I", "UO_II", "UO_IV"), fixed=("left", "right"), knotting=True),
    Setting(("UO_IV",), one_hand=True, knotting=True),
]


def ground_messages(program: str) -> list[str]:
    messages: list[str] = []
    ctl = clingo.Control(logger=lambda _code, message: messages.append(message))  # warnings on
    ctl.add("base", [], program)
    ctl.ground([("base", [])])
    return messages


@pytest.mark.parametrize("setting", SETTINGS, ids=lambda s: ",".join(s.ops) + ("+constraints" if s.fixed else ""))
@pytest.mark.parametrize("grasps", [False, True], ids=["explore", "grasps"])
def test_the_transition_program_grounds_without_warnings(setting, grasps):
    state = resolve_state("fig1")
    program = Transitions(setting, signs_of(state)).program + ("report_grasps.\n" if grasps else "")
    assert ground_messages(program + _path_facts(0, codes(state))) == []


def test_the_planning_frame_grounds_without_warnings():
    facts = "start(0). goal(1). edge(0,0,1). option(0,g(0,0)). grasp_type(g(0,0),b). grasp_side(g(0,0),front).\n"
    messages: list[str] = []
    ctl = clingo.Control(logger=lambda _code, message: messages.append(message))
    ctl.add("base", [], encoding_text("plan.lp") + encoding_text("best.lp") + "\n#program base.\n" + facts)
    parts = [("base", []), ("check", [clingo.Number(0)]), ("step", [clingo.Number(1)]), ("check", [clingo.Number(1)])]
    ctl.ground(parts)
    assert messages == []


def test_a_misspelt_predicate_is_caught():
    """What the tests above guard against: a body atom that no rule defines is reported."""
    state = resolve_state("fig1")
    program = Transitions(Setting(("UO_IV",)), signs_of(state)).program
    typo = "move(O,b,seg(P,Q),along,S) :- terminal(O,P,Q,_,S), segmnet(P,Q,S).\n"
    messages = ground_messages(program + typo + _path_facts(0, codes(state)))
    assert any("does not occur in any rule head" in m and "segmnet(" in m for m in messages)


def test_every_shipped_file_that_excludes_grasps_says_so():
    """grasps.lp makes the candidate grasps only when some file says excludes_grasps."""
    encodings = ROOT / "encodings"
    for path in [*encodings.glob("*.lp"), *encodings.glob("operations/*.lp")]:
        rules = [line for line in path.read_text().splitlines() if not line.lstrip().startswith("%")]
        if any(re.match(r"\s*(co_)?excluded\(", line) and ":-" in line for line in rules):
            assert "excludes_grasps." in rules, path.name
    assert "excludes_grasps." in (encodings / "one_hand.lp").read_text().splitlines()
