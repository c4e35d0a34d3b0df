"""The eye on frames recorded during manipulation: ravels of library knots, every camera look
saved with the simulator's true state, then every frame read again and scored.

    MUJOCO_GL=egl python benchmarks/eye_frames.py record /tmp/eye_frames --knots figure-eight,overhand-right \
        --seeds 0,1
    MUJOCO_GL=egl python benchmarks/eye_frames.py score /tmp/eye_frames
    MUJOCO_GL=egl python benchmarks/eye_frames.py keep /tmp/eye_frames --frames overhand-s0-0011.npz --to tests/data
    MUJOCO_GL=egl python benchmarks/eye_frames.py gaps /tmp/eye_frames

``record`` runs ``knotasp.runners.demos.simulate("ravel", knot, fix_left=True, seed)`` on the
trial rope, start and camera of each seed (``knotasp trials``), one run at a time, and saves its looks as
``DIR/<knot>-s<seed>-<n>.npz`` (``knotasp.sim.world.recording``) with the run's report as
``DIR/<knot>-s<seed>.json``.  ``score`` reads each frame with the plain eye (``perceive``) and
with the candidate reader (``knotasp.sim.hypotheses.read_with_candidates``), whose candidates
are what a runner knows: the eye's last clear reading in the same run and its one-step
neighbours (:func:`knotasp.sim.hypotheses.neighbours`), and as the runner reads it
(``knotasp.runners.observe``: the same candidates and the rope's length).  A reading is right if it is the true
state relabelled, unsure if it gives no state, and WRONG otherwise (must stay 0).  Where the
candidate reader gives no state, ``score`` counts where the true state was: a candidate that no
story reads, read along with another candidate, or not a candidate (a state the runner did not
expect).  ``gaps`` measures the simulator, not the eye: how far apart in height the two strands'
centre lines are at every true crossing of the frames (how flat a crossing can be pressed).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections import Counter
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from knotasp.sim.world import load_frame, recording  # noqa: E402

from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State, parse_state  # noqa: E402

KNOTS = "overhand,overhand-right,figure-eight,fig1,double-overhand"


def record(directory: Path, knots: list[str], seeds: list[int]) -> None:
    from knotasp.runners.demos import simulate
    from knotasp.runners.trials import TRIAL_START, trial_params

    for knot in knots:
        for seed in seeds:
            run = f"{knot}-s{seed}"
            start = time.perf_counter()
            with recording(directory, prefix=f"{run}-") as recorder:
                params = trial_params(seed)
                report = simulate("ravel", resolve_state(knot), True, seed, params=params, variation=TRIAL_START)
            (directory / f"{run}.json").write_text(json.dumps(report, indent=1))
            print(
                f"{run}: {recorder.count} frames, success={report['success']} true_final={report['true_final']} "
                f"({time.perf_counter() - start:.0f} s) {report['message'][:100]}",
                flush=True,
            )


def verdict(read: State | None, truth: State) -> str:
    if read is None:
        return "unsure"
    return "right" if read.relabelled() == truth.relabelled() else "WRONG"


def score(directory: Path, show: bool) -> None:
    from knotasp.runners.observe import observe
    from knotasp.sim.eye import perceive
    from knotasp.sim.hypotheses import neighbours, read_with_candidates, readings

    tallies = {"plain": Counter(), "candidates": Counter(), "one story": Counter(), "runner": Counter()}
    reasons: Counter = Counter()
    missed: Counter = Counter()  # why the candidate reader gave no state: where the true state was
    runs: dict[str, list[Path]] = {}
    for path in sorted(directory.glob("*-s*-*.npz")):
        runs.setdefault(path.name.rsplit("-", 1)[0], []).append(path)
    seconds = []
    for paths in runs.values():
        known: State | None = None  # the eye's last clear reading in the run: the runner's current state
        for path in paths:
            rgb, depth, camera, true = load_frame(path)
            truth = parse_state(true)
            start = time.perf_counter()
            plain = perceive(rgb, depth, camera)
            seconds.append(time.perf_counter() - start)
            candidates = [known, *neighbours(known)] if known is not None else []
            hyp = read_with_candidates(rgb, depth, camera, candidates, known) if candidates else plain
            stories = readings(rgb, depth, camera).states
            alone = next(iter(stories)) if len(stories) == 1 else None
            with np.load(path) as saved:  # the rig knows its rope's length
                length = float(np.linalg.norm(np.diff(saved["vertices"], axis=0), axis=1).sum())
            runner = observe(rgb, depth, camera, candidates, length, known).state
            readings_ = (("plain", plain.state), ("candidates", hyp.state), ("one story", alone), ("runner", runner))
            for name, read in readings_:
                tallies[name][verdict(read, truth)] += 1
            if plain.state is None:
                reasons[plain.unsure.kind if plain.unsure else "?"] += 1
            if hyp.state is None:
                candidate = truth.relabelled() in {c.relabelled() for c in candidates}
                read = truth.relabelled() in stories
                missed["read, with another candidate" if candidate and read else
                       "a candidate, read by no story" if candidate else "not a candidate"] += 1  # fmt: skip
            if plain.state is not None:
                known = plain.state
            elif hyp.state is not None:
                known = hyp.state
            if show and (plain.state is None or verdict(hyp.state, truth) != "right"):
                print(
                    f"{path.name}: true {truth.ascii()} | plain {verdict(plain.state, truth)} "
                    f"{plain.unsure} | candidates {verdict(hyp.state, truth)} {hyp.unsure}"
                )
    frames = sum(tallies["plain"].values())
    print(f"{len(runs)} runs, {frames} frames, {1000 * sum(seconds) / max(len(seconds), 1):.0f} ms per plain reading")
    for name, tally in tallies.items():
        print(
            f"{name:>10}: right {tally['right']}/{frames} ({100 * tally['right'] / max(frames, 1):.1f}%), "
            f"unsure {tally['unsure']} ({100 * tally['unsure'] / max(frames, 1):.1f}%), WRONG {tally['WRONG']}"
        )
    print("plain eye unsure, by kind:", dict(reasons.most_common()))
    print("candidate reader unsure, the true state:", dict(missed.most_common()))


def keep(directory: Path, names: list[str], target: Path) -> None:
    """Copy recorded frames to ``target`` (test data), each with ``previous``: the plain eye's
    last clear reading before it in its run (the state a runner would have)."""
    from knotasp.sim.eye import perceive

    target.mkdir(parents=True, exist_ok=True)
    for name in names:
        run, index = name.removesuffix(".npz").rsplit("-", 1)
        previous = None
        for path in sorted(directory.glob(f"{run}-*.npz")):
            if path.name.removesuffix(".npz").rsplit("-", 1)[1] >= index:
                break
            seen = perceive(*load_frame(path)[:3])
            previous = seen.state if seen.state is not None else previous
        with np.load(directory / name) as frame:
            fields = {k: frame[k] for k in frame.files}
        fields["previous"] = previous.ascii() if previous is not None else ""
        np.savez_compressed(target / name, **fields)
        print(f"{target / name}: true {fields['true']}, previous {fields['previous']}")


def gaps(directory: Path) -> None:
    """The height gap (mm) between the upper and the lower strand's centre line at every true
    crossing of the frames in ``directory``: its least value, percentiles and a count below 4 mm."""
    from knotasp.random_states import self_intersections

    found = []
    for path in sorted(directory.glob("*.npz")):
        with np.load(path) as frame:
            vertices = frame["vertices"]
        along = np.arange(len(vertices), dtype=float)
        for s, t, _ in self_intersections(vertices[:, :2]):
            found.append(abs(np.interp(s, along, vertices[:, 2]) - np.interp(t, along, vertices[:, 2])))
    mm = 1000 * np.array(found)
    if not len(mm):
        print("no crossings")
        return
    low, p1, p5, median = np.percentile(mm, [0, 1, 5, 50])
    print(f"{len(mm)} crossings: least {low:.2f} mm, 1% {p1:.2f}, 5% {p5:.2f}, median {median:.2f}; "
          f"below 4 mm: {int((mm < 4).sum())}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("record", "score", "keep", "gaps"))
    parser.add_argument("directory", type=Path)
    parser.add_argument("--knots", default=KNOTS, help="comma-separated library knots to ravel")
    parser.add_argument("--seeds", default="0,1", help="comma-separated seeds (develop below 1000)")
    parser.add_argument("--show", action="store_true", help="print every frame the plain eye is unsure of")
    parser.add_argument("--frames", default="", help="keep: comma-separated frame files to copy")
    parser.add_argument("--to", type=Path, default=Path("tests/data"), help="keep: where to copy them")
    args = parser.parse_args()
    if args.mode == "record":
        record(args.directory, args.knots.split(","), [int(s) for s in args.seeds.split(",")])
    elif args.mode == "keep":
        keep(args.directory, args.frames.split(","), args.to)
    elif args.mode == "gaps":
        gaps(args.directory)
    else:
        score(args.directory, args.show)


if __name__ == "__main__":
    main()
