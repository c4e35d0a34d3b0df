"""Success-rate trials: the interval, the log that survives a crash, and Ray agreeing with local processes."""

import csv
import json

import numpy as np
import pytest
from knotasp.runners.trials import wilson

from knotasp.cli import main


def test_wilson_interval_of_19_in_20() -> None:
    low, high = wilson(19, 20)
    assert low == pytest.approx(0.7639, abs=1e-4) and high == pytest.approx(0.9911, abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_ray_and_local_processes_give_the_same_trials(tmp_path, capsys, monkeypatch) -> None:
    """Each seed run twice, once per engine: the same report but for the wall time (determinism)."""
    pytest.importorskip("ray")
    # Ray's workers put the driver's folder on their path: from the checkout they would import
    # the source folder ``knotasp/`` instead of the installed package.
    monkeypatch.chdir(tmp_path)
    outcomes = {}
    for engine in ("ray", "local"):
        report, table = tmp_path / f"{engine}.json", tmp_path / f"{engine}.csv"
        args = ["trials", "tie", "fig7", "--trials", "2", "--first-seed", "1", "--workers", "2", "--engine", engine]
        assert main([*args, "--json", str(report), "--csv", str(table)]) == 0
        data = json.loads(report.read_text())
        assert data["summary"][0]["trials"] == 2
        with open(table) as f:
            assert [int(row["seed"]) for row in csv.DictReader(f)] in ([1, 2], [2, 1])  # as they finished
        outcomes[engine] = [{k: v for k, v in t.items() if k != "wall_seconds"} for t in data["trials"]]
    assert outcomes["ray"] == outcomes["local"]
    assert any(t["success"] for t in outcomes["local"])  # the trials ran: fig7 ties on these seeds
    assert "tie fig7: " in capsys.readouterr().out


def test_a_runner_parameter_set_on_the_command_line_reaches_the_trials_runner(tmp_path, capsys) -> None:
    """``--set max_steps=0``: the runner looks at the laid knot and stops before its first step."""
    pytest.importorskip("mujoco")
    report = tmp_path / "trials.json"
    args = ["trials", "ravel", "overhand", "--trials", "1", "--workers", "1", "--set", "max_steps=0"]
    assert main([*args, "--json", str(report)]) == 0
    (trial,) = json.loads(report.read_text())["trials"]
    assert trial["settings"] == {"max_steps": 0}
    assert trial["message"] == "stopped after 0 steps" and trial["steps"] == [] and not trial["success"]
    assert "ravel overhand: 0/1" in capsys.readouterr().out


def test_a_trial_start_is_bent_turned_and_moved_but_keeps_its_state() -> None:
    from knotasp.runners.demos import placed
    from knotasp.runners.trials import TRIAL_START, trial_params

    from knotasp.drawing import curve_matches, draw_curve
    from knotasp.examples import resolve_state

    state = resolve_state("overhand")
    starts = []
    for seed in (0, 1):
        params = trial_params(seed)
        drawing = draw_curve(state, length=params.length, radius=params.radius)
        start = placed(drawing, seed, TRIAL_START, params).points
        assert curve_matches(start, state, exact=True) is not None
        view = params.half_view
        assert np.abs(start).max() <= view - TRIAL_START.margin
        starts.append(start[0] - drawing.points[0])
    assert np.linalg.norm(starts[0] - starts[1]) > 0.01  # each seed lays its own start


def test_a_trial_start_keeps_its_strands_apart() -> None:
    """Seed 110's bend, at full amplitude, lays two strands of the overhand 2 mm apart (centre
    lines: the ropes overlap), and the laid rope settles into a tangle there; the bend is halved
    until they keep ``GAP`` between them."""
    from knotasp.runners.demos import GAP, placed
    from knotasp.runners.trials import TRIAL_START, trial_params

    from knotasp.drawing import curve_clearance, draw_curve
    from knotasp.examples import resolve_state

    state, params = resolve_state("overhand"), trial_params(110)
    drawing = draw_curve(state, length=params.length, radius=params.radius)
    start = placed(drawing, 110, TRIAL_START, params).points
    assert curve_clearance(start, state, params.radius) >= GAP
