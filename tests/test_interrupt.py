"""A simulate run stopped by its user still writes its report and its video (issue 18)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("mujoco")


def test_ctrl_c_during_simulate_keeps_report_and_video(tmp_path) -> None:
    video = tmp_path / "ravel.gif"
    command = [sys.executable, "-m", "knotasp.cli", "simulate", "ravel", "overhand", "--fix-left", "--json"]
    env = os.environ | {"MUJOCO_GL": "egl"}
    run = subprocess.Popen(
        [*command, "--video", str(video)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    time.sleep(15)  # laid, settled and looked at: the run is inside its first step
    run.send_signal(signal.SIGINT)
    out, err = run.communicate(timeout=120)
    assert run.returncode == 130, err
    report = json.loads(out)
    assert report["stopped"] == {"by": "SIGINT", "exit_status": 130}
    assert not report["success"] and report["message"] == "stopped: SIGINT"
    assert report["true_final"]  # the true state where it stopped is still read
    assert video.stat().st_size > 0
    assert err.strip().splitlines()[-1].startswith("knotasp: stopped: SIGINT")


def test_max_wall_bounds_a_run() -> None:
    command = [sys.executable, "-m", "knotasp.cli", "simulate", "ravel", "overhand", "--fix-left", "--json"]
    started = time.monotonic()
    run = subprocess.run(
        [*command, "--max-wall", "8"], capture_output=True, text=True, env=os.environ | {"MUJOCO_GL": "egl"}
    )
    assert run.returncode == 1, run.stderr
    assert json.loads(run.stdout)["stopped"]["by"] == "--max-wall 8 s reached"
    assert time.monotonic() - started < 60  # the bound holds, world set-up and report included
