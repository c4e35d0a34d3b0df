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
from knotasp.identity import COUNTS, IDENTITIES
from knotasp.notation import NotationError
from knotasp.operations import DEFAULT_OPS, OperationError, parse_ops
from knotasp.patterns import format_pattern_table, pattern_table
from knotasp.planner import NoPlan, Problem, solve
from knotasp.report import to_dot, to_json, to_text
from knotasp.sim_commands import COMMANDS as SIMULATOR_COMMANDS
from knotasp.sim_commands import add_parsers as add_simulator_parsers
from knotasp.solver import EncodingError, Setting
from knotasp.usage import UsageError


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
        "--processes",
        type=int,
        choices=(1, 2),
        default=1,
        help="2: a second process explores part of every large level (both cores; the same graph)",
    )
    p.add_argument(
        "--best",
        action="store_true",
        help="one cheapest plan: fewest steps, then fewest changes of grasp side, then fewest Type-A grasps",
    )
    p.add_argument(
        "--count-plans",
        action="store_true",
        help="solve: only how many plans there are, counted without making them (for big graphs)",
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
    add_simulator_parsers(sub, _positive)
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
    return Problem(start, goal, setting, identity, args.count, args.horizon, args.max_states, args.best, args.processes)


def _progress() -> Callable[[str], None]:
    """Progress on stderr for long work, only on a terminal and after a second."""
    started = time.monotonic()

    def show(message: str) -> None:
        if sys.stderr.isatty() and time.monotonic() - started > 1.0:
            print(f"\r{message}\033[K", end="", file=sys.stderr, flush=True)

    return show


def _run_counting(args: argparse.Namespace) -> int:
    """``solve --count-plans``: the graph as ``graph`` prints it, and the number of plans."""
    if args.command != "solve" or args.best or args.highlight_plan is not None or args.dot or args.png or args.svg:
        raise UsageError("--count-plans goes with solve, without --best, --highlight-plan or pictures")
    result = solve(_problem(args), progress=_progress(), count_only=True)
    if sys.stderr.isatty():
        print("\r\033[K", end="", file=sys.stderr)
    if args.json:
        out = json.loads(to_json(result, False))
        out["counts"]["plans"] = result.plan_count
        print(json.dumps(out, indent=1))
    else:
        print(to_text(result, False) + f"\n\n{result.plan_count} plans within horizon {args.horizon}")
    if not result.plan_count:
        print(f"knotasp: no plan within horizon {args.horizon}", file=sys.stderr)
        return 1
    return 0


def _run_planning(args: argparse.Namespace) -> int:
    if args.count_plans:
        return _run_counting(args)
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
            from knotasp.graph_picture import render  # matplotlib and numpy: only for pictures

            render(result.graph, path, plan, progress)
    if sys.stderr.isatty():
        print("\r\033[K", end="", file=sys.stderr)
    with_plans = args.command == "solve"
    print(to_json(result, with_plans) if args.json else to_text(result, with_plans))
    if with_plans and not result.plans:
        print(f"knotasp: no plan within horizon {args.horizon}", file=sys.stderr)
        return 1
    return 0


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
    **SIMULATOR_COMMANDS,
}


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except (UsageError, NotationError, OperationError, EncodingError, argparse.ArgumentTypeError) as error:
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
