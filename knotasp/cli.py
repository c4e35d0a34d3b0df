"""The ``knotasp`` command line (interfaces.md)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable, Sequence

from knotasp.examples import LIBRARY, resolve_state
from knotasp.graph import GraphTooLarge
from knotasp.graph_picture import PictureError, render
from knotasp.identity import COUNTS, IDENTITIES
from knotasp.notation import NotationError
from knotasp.operations import DEFAULT_OPS, OperationError, parse_ops
from knotasp.patterns import format_pattern_table, pattern_table
from knotasp.planner import NoPlan, Problem, solve
from knotasp.report import to_dot, to_json, to_text
from knotasp.solver import EncodingError, Setting


class UsageError(Exception):
    """Bad input: one line on stderr, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line instead of usage + message
        raise UsageError(message)


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _planning_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("state", nargs="?", default="fig1", help="start state (ASCII or paper form) or example name")
    p.add_argument("--goal", default="E_l-E_r", help="goal state or example name (default E_l-E_r)")
    p.add_argument("--horizon", type=_positive, default=12, help="longest plan, in steps (default 12)")
    p.add_argument("--ops", help=f"comma-separated operations (default {','.join(DEFAULT_OPS)})")
    p.add_argument(
        "--identity",
        choices=IDENTITIES,
        help="when two states are the same (default: shape; labels for knotting, so that "
        "dividing points keep their labels)",
    )
    p.add_argument("--count", choices=COUNTS, default="typed", help="how transitions are counted")
    p.add_argument("--fix-left", action="store_true", help="the left end is clamped")
    p.add_argument("--fix-right", action="store_true", help="the right end is clamped")
    p.add_argument("--one-hand", action="store_true", help="one hand from the front: type-IV operations only")
    p.add_argument(
        "--encoding",
        metavar="FILE",
        action="append",
        default=[],
        help="also load your own ASP rules (a new operation, a constraint); repeatable",
    )
    p.add_argument("--max-states", type=_positive, default=100_000, help="stop exploring beyond this many states")
    p.add_argument(
        "--best",
        action="store_true",
        help="one cheapest plan: fewest steps, then fewest changes of grasp side, then fewest Type-A grasps",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--dot", metavar="FILE", help="also write the state graph as Graphviz DOT")
    p.add_argument("--png", metavar="FILE", help="also draw the state graph (levels by crossings, rope drawings)")
    p.add_argument("--svg", metavar="FILE", help="the same picture as SVG")
    p.add_argument(
        "--highlight-plan", metavar="N", type=_positive, help="draw plan N (as numbered by solve) bold in the picture"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="knotasp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _planning_options(sub.add_parser("solve", help="state graph and all plans up to a horizon"))
    _planning_options(sub.add_parser("graph", help="the crossing-state graph"))
    library = sub.add_parser("library", help="the named knots every command accepts")
    library.add_argument("--json", action="store_true", help="print one JSON array")
    draw = sub.add_parser("draw", help="draw a crossing state as a rope picture")
    draw.add_argument("state", help="state (ASCII or paper form) or library name")
    draw.add_argument("-o", "--output", required=True, help="PNG file to write")
    scene = sub.add_parser("scene", help="lay a state on the simulated table and read it back with the camera")
    scene.add_argument("state", help="state (ASCII or paper form) or library name")
    scene.add_argument("--settle", type=float, default=2.0, help="simulated seconds to let the rope settle")
    scene.add_argument("-o", "--output", help="save the camera frame (PNG)")
    scene.add_argument("--json", action="store_true", help="print one JSON object")
    simulate = sub.add_parser("simulate", help="ravel or tie a knot with the simulated arm and camera")
    simulate.add_argument("mode", choices=("ravel", "tie"), help="ravel STATE to E_l-E_r, or tie STATE from E_l-E_r")
    simulate.add_argument("state", help="state (ASCII or paper form) or library name")
    simulate.add_argument("--fix-left", action="store_true", help="the left end is clamped (the case study)")
    simulate.add_argument("--fix-right", action="store_true", help="the planner leaves the right end where it is")
    simulate.add_argument("--ops", help="comma-separated operations the planner may use (default UO_IV, one hand)")
    simulate.add_argument("--seed", type=int, default=0, help="seed of the initial shape noise")
    simulate.add_argument("--video", metavar="FILE", help="save the camera view as .mp4 or .gif")
    simulate.add_argument("--json", action="store_true", help="print one JSON object")
    patterns = sub.add_parser("patterns", help="the grasp patterns the encodings give, per operation")
    patterns.add_argument("--json", action="store_true", help="print one JSON array")
    return parser


def _problem(args: argparse.Namespace) -> Problem:
    if args.one_hand:
        if args.ops and parse_ops(args.ops) != ("UO_IV",):
            raise UsageError(f"--one-hand allows type-IV operations only; drop --ops {args.ops} or give --ops UO_IV")
        ops: tuple[str, ...] = ("UO_IV",)
    else:
        ops = parse_ops(args.ops) if args.ops else DEFAULT_OPS
    fixed = tuple(end for end, on in (("left", args.fix_left), ("right", args.fix_right)) if on)
    start, goal = resolve_state(args.state), resolve_state(args.goal)
    identity = args.identity or ("labels" if goal.size > start.size else "shape")
    setting = Setting(ops, fixed, args.one_hand, extra=tuple(args.encoding))
    setting.program()  # read the user's encodings now, so that a bad one is reported first
    return Problem(start, goal, setting, identity, args.count, args.horizon, args.max_states, best=args.best)


def _progress() -> Callable[[str], None]:
    """Progress on stderr for long work, only on a terminal and after a second."""
    started = time.monotonic()

    def show(message: str) -> None:
        if sys.stderr.isatty() and time.monotonic() - started > 1.0:
            print(f"\r{message}\033[K", end="", file=sys.stderr, flush=True)

    return show


def _run_planning(args: argparse.Namespace) -> int:
    with_plans = args.command == "solve" or args.highlight_plan is not None
    progress = _progress()
    result = solve(_problem(args), with_plans=with_plans, progress=progress)
    plan = None
    if args.highlight_plan is not None:
        if args.highlight_plan > len(result.plans):
            count = len(result.plans)
            raise UsageError(
                f"--highlight-plan {args.highlight_plan}: there {'is' if count == 1 else 'are'} "
                f"only {count} plan{'' if count == 1 else 's'}"
            )
        plan = result.plans[args.highlight_plan - 1]
    if args.dot:
        with open(args.dot, "w") as f:
            f.write(to_dot(result.graph))
    for path in (args.png, args.svg):
        if path:
            render(result.graph, path, plan, progress)
    if sys.stderr.isatty():
        print("\r\033[K", end="", file=sys.stderr)
    with_plans = args.command == "solve"
    print(to_json(result, with_plans) if args.json else to_text(result, with_plans))
    if with_plans and not result.plans:
        print(f"knotasp: no plan within horizon {args.horizon}", file=sys.stderr)
        return 1
    return 0


def _simulator():
    """The drawing and simulator modules, which need the ``sim`` extra."""
    try:
        from knotasp import drawing
        from knotasp.sim import scene
    except ImportError as error:
        raise UsageError(
            f"this command needs the simulator extras ({error.name} is missing): pip install 'knotasp[sim]'"
        ) from None
    return drawing, scene


def _run_draw(args: argparse.Namespace) -> int:
    drawing, _ = _simulator()
    state = resolve_state(args.state)
    try:
        drawing.draw_png(state, args.output, title=args.state if args.state != state.ascii() else None)
    except drawing.DrawingError as error:
        raise UsageError(str(error)) from None
    print(f"{state.ascii()}: drawn to {args.output}")
    return 0


def _run_scene(args: argparse.Namespace) -> int:
    drawing, scene = _simulator()
    try:
        report = scene.scene_report(resolve_state(args.state), settle=args.settle, frame_path=args.output)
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


def _run_simulate(args: argparse.Namespace) -> int:
    _simulator()
    from knotasp.runners.demos import simulate

    def show(message: str) -> None:  # progress on stderr, one line per event
        if not args.json or sys.stderr.isatty():
            print(message, file=sys.stderr, flush=True)

    ops = parse_ops(args.ops) if args.ops else ("UO_IV",)
    state = resolve_state(args.state)
    report = simulate(args.mode, state, args.fix_left, args.seed, args.video, show, ops=ops, fix_right=args.fix_right)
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
        if args.video:
            print(f"video: {args.video}")
    return 0 if report["success"] else 1


def _run_patterns(args: argparse.Namespace) -> int:
    rows = pattern_table()
    print(json.dumps(rows, indent=1) if args.json else format_pattern_table(rows))
    return 0


def _run_library(args: argparse.Namespace) -> int:
    rows = [(k, resolve_state(k.name)) for k in LIBRARY.values()]
    if args.json:
        print(
            json.dumps(
                [
                    {
                        "name": k.name,
                        "state": s.ascii(),
                        "paper": s.paper(),
                        "crossings": s.size,
                        "description": k.description,
                        "source": k.source,
                    }
                    for k, s in rows
                ],
                indent=1,
            )
        )
        return 0
    width = max(len(k.name) for k, _ in rows)
    for knot, state in rows:
        print(f"{knot.name:<{width}}  {state.size:>2} crossings  {knot.description}")
        print(f"{'':<{width}}  {state.ascii()}")
        print(f"{'':<{width}}  source: {knot.source}")
    return 0


COMMANDS = {
    "solve": _run_planning,
    "graph": _run_planning,
    "library": _run_library,
    "patterns": _run_patterns,
    "draw": _run_draw,
    "scene": _run_scene,
    "simulate": _run_simulate,
}


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except (UsageError, NotationError, OperationError, EncodingError, argparse.ArgumentTypeError) as error:
        print(f"knotasp: error: {error}", file=sys.stderr)
        return 2
    except PictureError as error:
        print(f"knotasp: error: {error}", file=sys.stderr)
        return 2
    except (NoPlan, GraphTooLarge) as error:
        print(f"knotasp: {error}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into head and the like
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
        return 0
    except OSError as error:
        print(f"knotasp: error: {error.filename or ''}: {error.strerror}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
