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

# Run from a folder of its own: from the checkout, ``python -m`` would find the source folder
# ``knotasp/`` before the installed package (whose runners and sim live elsewhere in the tree).
SIMULATE = [sys.executable, "-m", "knotasp.cli", "simulate", "ravel", "overhand", "--fix-left", "--json"]
ENV = os.environ | {"MUJOCO_GL": "egl"}


def test_ctrl_c_during_simulate_keeps_report_and_video(tmp_path) -> None:
    video = tmp_path / "ravel.gif"
    pipe = subprocess.PIPE
    command = [*SIMULATE, "--video", str(video)]
    # As from a shell: Ctrl-C at its default, whatever the test process has done with it (a
    # process that finds SIGINT ignored takes itself for a trial worker and leaves it to its parent).
    default = lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)  # noqa: E731
    run = subprocess.Popen(command, cwd=tmp_path, env=ENV, stdout=pipe, stderr=pipe, text=True, preexec_fn=default)
    seen = []
    for line in run.stderr:  # progress: wait until the run is inside its first step
        seen.append(line)
        if line.startswith("step 1"):
            break
    run.send_signal(signal.SIGINT)
    out, err = run.communicate(timeout=300)
    assert run.returncode == 130, "".join(seen) + err
    report = json.loads(out)
    assert report["stopped"] == {"by": "SIGINT", "exit_status": 130}
    assert not report["success"] and report["message"] == "stopped: SIGINT"
    assert report["true_final"]  # the true state where it stopped is still read
    assert video.stat().st_size > 0
    assert err.strip().splitlines()[-1].startswith("knotasp: stopped: SIGINT")


def test_max_wall_bounds_a_run(tmp_path) -> None:
    started = time.monotonic()
    run = subprocess.run([*SIMULATE, "--max-wall", "8"], cwd=tmp_path, env=ENV, capture_output=True, text=True)
    assert run.returncode == 1, run.stderr
    assert json.loads(run.stdout)["stopped"]["by"] == "--max-wall 8 s reached"
    assert time.monotonic() - started < 120  # the bound holds, world set-up and report included
