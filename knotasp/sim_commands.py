"""The simulator's commands: ``draw``, ``scene``, ``simulate`` and ``trials``.

Every input is checked before any simulation starts (seeds, ranges, output paths, whether
the state can be laid on the simulated rope), so that bad input costs a second, not a run.
"""

from __future__ import annotations

import argparse
import ctypes.util
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from knotasp.examples import resolve_state
from knotasp.notation import State
from knotasp.operations import parse_ops
from knotasp.usage import UsageError

if TYPE_CHECKING:
    from knotasp.runners.params import Setting

MODES = ("ravel", "tie", "convert")  # the demos of runners/demos.py
STARTS = ("arc", "anyhow")  # how a tie lays its straight rope (runners/demos.py)

MAX_CROSSINGS = 8  # the most the world lays: 1.25 m of rope on 1 cm edges in the camera's 0.61 m view
EGL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri"  # Debian's names; MuJoCo renders offscreen through EGL


# --- argument types: refused by the parser, before anything runs -----------------------------


def _number(text: str, kind: type, expected: str) -> float:
    """``text`` as an int or a float, or the argparse error that says what was expected."""
    try:
        return kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{expected}, got {text!r}") from None


def seed(text: str) -> int:
    value = _number(text, int, "a seed is a whole number")
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is 0 or more, got {value}")
    return value


def count(text: str) -> int:
    value = _number(text, int, "expected a whole number")
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def seconds(text: str) -> float:
    value = _number(text, float, "expected seconds")
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"seconds must be 0 or more, got {text}")
    return value


FAULT_KINDS = ("slip", "drop-frame", "depth-burst", "unreachable")  # as runners/faults.py (no simulator import here)


def fault_kinds(text: str) -> tuple[str, ...]:
    kinds = tuple(dict.fromkeys(k.strip() for k in text.split(",") if k.strip()))
    unknown = [k for k in kinds if k not in FAULT_KINDS]
    if unknown or not kinds:
        got = f"unknown fault {unknown[0]!r}" if unknown else f"no fault in {text!r}"
        raise argparse.ArgumentTypeError(f"{got}: the faults are {', '.join(FAULT_KINDS)}")
    return kinds


def rate(text: str) -> float:
    value = _number(text, float, "expected faults per step")
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"a fault rate is more than 0 per step, got {text}")
    return value


def runner_setting(text: str) -> Setting:
    from knotasp.runners.params import parse_setting  # a dataclass module: no simulator import

    try:
        return parse_setting(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def add_runner_options(parser: argparse.ArgumentParser) -> None:
    """``--faults``, ``--fault-rate`` and ``--set``: what the hand meets and how the runner is tuned."""
    parser.add_argument("--faults", type=fault_kinds, default=(), metavar="KINDS",
                        help=f"inject hardware faults (comma-separated: {','.join(FAULT_KINDS)})")  # fmt: skip
    parser.add_argument("--fault-rate", type=rate, default=1.0, metavar="R",
                        help="expected faults of each kind per plan step (default 1)")  # fmt: skip
    parser.add_argument("--set", type=runner_setting, action="append", default=[], metavar="NAME=VALUE",
                        help="set a runner parameter (runners/params.py), e.g. --set pull_most=0.05")  # fmt: skip


def add_start_option(parser: argparse.ArgumentParser) -> None:
    """``--start``: how a tie's straight rope is laid."""
    parser.add_argument("--start", choices=STARTS, default="arc",
                        help="a tie's straight rope: the open arc (default) or a smooth curve of the seed's, "
                             "bending either way (anyhow)")  # fmt: skip


def tie_start(args: argparse.Namespace) -> str:
    """The ``--start`` asked for, refused for a demo that lays its knot rather than a straight rope."""
    if args.start != "arc" and args.mode != "tie":
        raise UsageError(f"--start is a tie option: a {args.mode} lays its knot")
    return args.start


def output(path: str | None, suffixes: tuple[str, ...], what: str) -> None:
    """Refuse an output path whose suffix the command does not write or whose folder is missing or read-only."""
    if path is None:
        return
    if Path(path).suffix.lower() not in suffixes:
        raise UsageError(f"{path}: {what} are {' or '.join(suffixes)}")
    folder = Path(path).parent
    if not folder.is_dir():
        raise UsageError(f"{path}: no folder {folder}")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"{path}: folder {folder} is not writable")


def folder(path: str | None) -> None:
    if path is not None and not (Path(path).is_dir() and os.access(path, os.W_OK)):
        raise UsageError(f"{path}: not a writable folder")


def layable(text: str) -> State:
    """The state named by ``text``, refused if the simulated rope cannot be laid in it."""
    state = resolve_state(text)
    if state.size > MAX_CROSSINGS:
        raise UsageError(
            f"{text} has {state.size} crossings; the simulated rope is laid with at most {MAX_CROSSINGS} "
            "(1.25 m of rope in the camera's 0.61 m view)"
        )
    return state


def simulator() -> None:
    """Fail early, in one line, where the ``sim`` extra or the EGL driver is missing."""
    os.environ.setdefault("MUJOCO_GL", "egl")  # read when mujoco is imported: set before it
    try:
        import cv2  # noqa: F401
        import mujoco  # noqa: F401

        from knotasp import drawing  # noqa: F401
    except ImportError as error:
        raise UsageError(
            f"this command needs the simulator extras ({error.name} is missing): pip install 'knotasp[sim]'"
        ) from None
    if os.environ["MUJOCO_GL"] == "egl" and ctypes.util.find_library("EGL") is None:
        raise UsageError(f"offscreen rendering needs the EGL driver (MUJOCO_GL=egl): apt-get install {EGL_PACKAGES}")


# --- the commands ---------------------------------------------------------------------------


def add_parsers(sub, positive: Callable[[str], int]) -> None:
    """The simulator's sub-commands on the ``knotasp`` parser."""
    draw = sub.add_parser("draw", help="draw a crossing state as a rope picture")
    draw.add_argument("state", help="state (ASCII or paper form) or library name")
    draw.add_argument("-o", "--output", required=True, help="PNG file to write")
    scene = sub.add_parser("scene", help="lay a state on the simulated table and read it back with the camera")
    scene.add_argument("state", help="state (ASCII or paper form) or library name")
    scene.add_argument("--settle", type=seconds, default=2.0, help="simulated seconds to let the rope settle")
    scene.add_argument("-o", "--output", help="save the camera frame (PNG)")
    scene.add_argument("--json", action="store_true", help="print one JSON object")
    simulate = sub.add_parser("simulate", help="ravel, tie or convert a knot with the simulated arm and camera")
    simulate.add_argument(
        "mode", choices=MODES, help="ravel STATE to E_l-E_r, tie STATE from E_l-E_r, or convert STATE to GOAL"
    )
    simulate.add_argument("state", help="state (ASCII or paper form) or library name")
    simulate.add_argument("goal", nargs="?", help="what a convert makes of STATE")
    simulate.add_argument("--fix-left", action="store_true", help="the left end is clamped (the case study)")
    simulate.add_argument("--fix-right", action="store_true", help="the planner leaves the right end where it is")
    simulate.add_argument("--ops", help="comma-separated operations the planner may use (default UO_IV, one hand)")
    simulate.add_argument("--seed", type=seed, default=0, help="seed of the initial shape noise")
    simulate.add_argument("--video", metavar="FILE", help="save the camera view as .mp4 or .gif")
    simulate.add_argument("--json", action="store_true", help="print one JSON object")
    simulate.add_argument("--max-wall", type=seconds, metavar="SECONDS", help="stop the run after this long")
    add_start_option(simulate)
    add_runner_options(simulate)
    trials = sub.add_parser("trials", help="success rates of simulated demos over seeded random ropes")
    trials.add_argument("mode", choices=MODES, help="the demo")
    trials.add_argument("knot", help="knot to ravel or tie (library name or state); comma-separated for several")
    trials.add_argument("goal", nargs="?", help="goal of a convert")
    trials.add_argument("--trials", type=positive, default=20, help="trials per knot (default 20)")
    trials.add_argument("--first-seed", type=seed, default=0, help="first seed (1000-1019 is held out)")
    trials.add_argument("--workers", type=positive, default=os.cpu_count() or 1, help="processes at once")
    trials.add_argument("--engine", choices=("local", "ray"), default="local", help="where trials run")
    trials.add_argument("--address", help="Ray cluster address (ray.init(address=...)); default a local instance")
    trials.add_argument("--json", metavar="FILE", help="every trial and the summary, rewritten as trials finish")
    trials.add_argument("--csv", metavar="FILE", help="one row per trial, appended as trials finish")
    trials.add_argument("--plot", metavar="FILE", help="success rate per knot with its 95%% interval (.png/.svg)")
    trials.add_argument("--videos", metavar="DIR", help="save every trial's camera view in DIR")
    trials.add_argument("--max-wall", type=seconds, metavar="SECONDS", help="stop (and fail) a trial after this long")
    add_start_option(trials)
    add_runner_options(trials)


def run_draw(args: argparse.Namespace) -> int:
    output(args.output, (".png",), "drawings")
    simulator()
    from knotasp import drawing

    state = resolve_state(args.state)
    try:
        drawing.draw_png(state, args.output, title=args.state if args.state != state.ascii() else None)
    except drawing.DrawingError as error:
        raise UsageError(str(error)) from None
    print(f"{state.ascii()}: drawn to {args.output}")
    return 0


def run_scene(args: argparse.Namespace) -> int:
    output(args.output, (".png",), "camera frames")
    state = layable(args.state)
    simulator()
    from knotasp import drawing
    from knotasp.sim import scene

    try:
        report = scene.scene_report(state, settle=args.settle, frame_path=args.output)
    except drawing.DrawingError as error:
        raise UsageError(str(error)) from None
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        print(f"requested  {report['requested']}")
        print(f"true       {report['true']}")
        print(f"perceived  {report['perceived'] if report['perceived'] is not None else '(not readable)'}")
        for reason in report["ambiguous"]:
            print(f"ambiguous  {reason}")
        print(f"{report['seconds']:.1f} s" + (f"; camera frame in {args.output}" if args.output else ""))
    return 0


def convert_goal(args: argparse.Namespace) -> State | None:
    """The GOAL a convert needs and the other modes refuse, checked as a state that can be laid."""
    if args.mode == "convert":
        if args.goal is None:
            raise UsageError("convert needs a GOAL after its STATE, e.g. convert overhand figure-eight")
        return layable(args.goal)
    if args.goal is not None:
        raise UsageError(f"{args.mode} takes no GOAL (got {args.goal!r}); only convert does")
    return None


def run_simulate(args: argparse.Namespace) -> int:
    output(args.video, (".gif", ".mp4"), "videos")
    state = layable(args.state)
    goal = convert_goal(args)
    ops = parse_ops(args.ops) if args.ops else ("UO_IV",)
    start = tie_start(args)
    if args.mode != "ravel" and (args.fix_left or args.fix_right):
        raise UsageError(
            f"--fix-left and --fix-right are ravel options: a {args.mode} moves the right end; E_l is clamped"
        )
    simulator()
    from knotasp.runners.demos import StartVariation, simulate
    from knotasp.runners.params import with_settings

    def show(message: str) -> None:  # progress on stderr, one line per event (stdout holds the report)
        print(message, file=sys.stderr, flush=True)

    report = simulate(
        args.mode, state, args.fix_left, args.seed, args.video, show, ops=ops, fix_right=args.fix_right,
        max_wall=args.max_wall, faults=args.faults, fault_rate=args.fault_rate, goal=goal,
        runner_params=with_settings(tuple(args.set)), variation=StartVariation(anyhow=start == "anyhow"),
    )  # fmt: skip
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        for n, step in enumerate(report["steps"], start=1):
            print(
                f"{n}. {step['op']}{tuple(step['crossings'])} {step.get('end') or ''}: {step['from']} -> {step['to']}"
            )
        print(
            f"{'success' if report['success'] else 'FAILED'}: observed {report['final']}, "
            f"true {report['true_final']}; {report['retries']} retries, {report['replans']} re-plans, "
            f"{report['sim_seconds']:.0f} s simulated in {report['wall_seconds']:.0f} s"
        )
        for kind in args.faults:
            f = report["faults"][kind]
            print(f"{kind}: {f['injected']} injected, {f['detected']} detected, {f['recovered']} recovered")
        if args.video:
            print(f"video: {args.video}")
    if report["stopped"]:
        print(f"knotasp: {report['message']}; the report and video cover the run so far", file=sys.stderr)
        return report["stopped"]["exit_status"]
    return 0 if report["success"] else 1


def _progress_bar(done: int, total: int, successes: int) -> None:
    if sys.stderr.isatty():
        filled = round(30 * done / total)
        bar = "#" * filled + "." * (30 - filled)
        print(f"\r[{bar}] {done}/{total} trials, {successes} succeeded\033[K", end="", file=sys.stderr, flush=True)


def run_trials(args: argparse.Namespace) -> int:
    convert_goal(args)
    start = tie_start(args)
    output(args.json, (".json",), "trial reports")
    output(args.csv, (".csv",), "trial tables")
    output(args.plot, (".png", ".svg"), "plots")
    folder(args.videos)
    knots = [k.strip() for k in args.knot.split(",") if k.strip()]
    for knot in knots:
        layable(knot)
    if args.engine == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise UsageError("--engine ray needs Ray: pip install 'knotasp[cluster]'") from None
    elif args.address:
        raise UsageError("--address is for --engine ray")
    simulator()
    from knotasp.runners.interrupt import Stopped, stoppable
    from knotasp.runners.trial_log import TrialLog, plot, summaries
    from knotasp.runners.trials import TrialSpec, run

    seeds = range(args.first_seed, args.first_seed + args.trials)
    specs = [TrialSpec(args.mode, k, s, video_dir=args.videos, max_wall=args.max_wall, faults=args.faults,
                       fault_rate=args.fault_rate, goal=args.goal, settings=tuple(args.set), start=start)
             for k in knots for s in seeds]  # fmt: skip
    log = TrialLog(args.json, args.csv)
    status = 0
    try:
        with stoppable():
            for r in run(specs, args.engine, args.workers, args.address):
                log.add(r)
                _progress_bar(len(log.reports), len(specs), sum(x["success"] for x in log.reports))
                print(
                    f"{r['mode']} {r['knot']} seed {r['seed']:4d}  {'ok  ' if r['success'] else 'FAIL'}  "
                    f"steps {len(r['steps'])}  retries {r['retries']:2d}  replans {r['replans']}  "
                    f"wall {r['wall_seconds']:6.1f} s  true {r['true_final']}  {r.get('message', '')}",
                    flush=True,
                )
    except Stopped as stop:
        print(f"knotasp: stopped by {stop.reason} after {len(log.reports)} of {len(specs)} trials", file=sys.stderr)
        status = stop.exit_status
    if sys.stderr.isatty():
        print(file=sys.stderr)
    for s in summaries(log.reports):
        low, high = s["wilson_95"]
        print(
            f"{s['mode']} {s['knot']}: {s['successes']}/{s['trials']} "
            f"(95% interval {100 * low:.0f}-{100 * high:.0f}%), mean {s['mean_steps']:.1f} steps, "
            f"{s['mean_replans']:.2f} re-plans, {s['mean_wall_seconds']:.0f} s wall; "
            f"seeds {seeds[0]}-{seeds[-1]}{' (held out)' if s['held_out'] else ''}"
            + (f"; failed {s['failed_seeds']}" if s["failed_seeds"] else "")
        )
        if (f := s["foresight"])["chosen"]:
            print(
                f"  foresight: {f['rolled']} moves rolled out, {f['chosen']} made on a prediction, "
                f"{f['matched']} seen as predicted, {f['unseen']} unseen"
            )
        for kind in args.faults:
            f = s["faults"][kind]
            print(f"  {kind}: {f['injected']} injected, {f['detected']} detected, {f['recovered']} recovered")
    if args.plot and log.reports:
        plot(log.reports, args.plot)
    return status


COMMANDS = {"draw": run_draw, "scene": run_scene, "simulate": run_simulate, "trials": run_trials}
