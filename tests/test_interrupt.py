"""A simulate run stopped by its user still writes its report and its video (issue 18)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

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
    # process that finds SIGINT ignored, as a background job does, keeps it ignored).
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


def _descendants(pid: int) -> set[int]:
    """Every process below ``pid`` now (the trials' forkserver and its workers), from /proc."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parent = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(parent, []).append(int(stat.parent.name))
    found, todo = set(), [pid]
    while todo:
        below = children.get(todo.pop(), [])
        found.update(below)
        todo.extend(below)
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_sigterm_stops_background_trials_and_their_workers(tmp_path) -> None:
    """A ``trials`` run started as a background job (SIGINT ignored) and ended by SIGTERM, as a
    batch system ends it: it says so, exits 143, and leaves no worker running."""
    command = [sys.executable, "-m", "knotasp.cli", "trials", "ravel", "overhand", "--trials", "2", "--workers", "2"]
    ignore = lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)  # noqa: E731
    pipe = subprocess.PIPE
    run = subprocess.Popen(command, cwd=tmp_path, env=ENV, stdout=pipe, stderr=pipe, text=True, preexec_fn=ignore)
    deadline = time.monotonic() + 120
    while len(below := _descendants(run.pid)) < 3 and time.monotonic() < deadline:  # a forkserver, two workers
        time.sleep(0.5)
    assert len(below) >= 3, below
    time.sleep(5)  # the workers are inside their trials
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=120)
    assert run.returncode == 143, err
    assert "knotasp: stopped by SIGTERM after 0 of 2 trials" in err
    deadline = time.monotonic() + 30
    while any(_alive(p) for p in below) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not [p for p in below if _alive(p)]
