"""The clingo driver: states as facts, successors, and incremental plan search.

Two programs, both in ``encodings/``. The transition program (state, faces,
one file per operation, constraints) gives every successor of one state: the
whole semantics of the operations. The planning frame (``plan.lp``) searches
the transitions found that way, incrementally over horizons 1..N
(Potassco's incmode pattern written out in Python), for all plans.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import suppress
from dataclasses import dataclass, replace
from functools import cache
from importlib import resources
from pathlib import Path

import clingo
import clingo.ast

from knotasp.notation import Passage, State
from knotasp.operations import OPERATIONS, Step

TRANSITION = ("state.lp", "faces.lp", "transition.lp", "grasps.lp")


@cache
def encoding_text(name: str) -> str:
    return resources.files("knotasp.encodings").joinpath(name).read_text()


@dataclass(frozen=True)
class Setting:
    """Which operations may be used and under which constraints."""

    ops: tuple[str, ...]
    fixed: tuple[str, ...] = ()  # "left", "right"
    one_hand: bool = False
    knotting: bool = False  # steps are searched as UO but executed as their CO inverse
    extra: tuple[str, ...] = ()  # paths of the user's own encodings (operations, constraints)

    def program(self) -> str:
        files = [f for f in TRANSITION if resources.files("knotasp.encodings").joinpath(f).is_file()]
        files += [OPERATIONS[name].encoding for name in self.ops]
        if self.fixed:
            files.append("fixed_ends.lp")
        if self.one_hand:
            files.append("one_hand.lp")
        facts = "".join(f"fixed({end}).\n" for end in self.fixed) + ("knotting.\n" if self.knotting else "")
        texts = [encoding_text(f) for f in files] + [user_encoding(path) for path in self.extra]
        return "\n".join(texts) + "\n#program base.\n" + facts


class EncodingError(ValueError):
    """A user's encoding that cannot be read or parsed."""


@cache
def user_encoding(path: str) -> str:
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise EncodingError(f"cannot read encoding {path}: {error.strerror}") from None
    try:
        clingo.ast.parse_string(text, lambda _: None, logger=lambda _code, _msg: None)
    except RuntimeError:
        messages: list[str] = []
        with suppress(RuntimeError):
            clingo.ast.parse_string(text, lambda _: None, logger=lambda _code, msg: messages.append(msg))
        first = messages[0].strip().splitlines()[0] if messages else "syntax error"
        raise EncodingError(f"encoding {path}: {first.replace('<string>', path)}") from None
    return text


def state_facts(state: State) -> str:
    """The path el -> passages -> er and the crossing signs."""
    nodes = ["el", *(f"p({p.label},{p.part})" for p in state.passages), "er"]
    links = "".join(f"init_next({a},{b}).\n" for a, b in zip(nodes, nodes[1:]))
    signs = "".join(f"sign({c},{state.sign(c)}).\n" for c in state.crossings)
    return links + signs


def _read_state(model: clingo.Model, signs: dict[int, int]) -> tuple[Step, State]:
    links: dict[str, str] = {}
    terms: dict[str, list[str]] = {"grasp": [], "co_grasp": [], "lay": []}
    step = None
    for atom in model.symbols(shown=True):
        if atom.name == "occ":
            step = Step.from_symbol(atom.arguments[0])
        elif atom.name == "next":
            links[str(atom.arguments[0])] = str(atom.arguments[1])
        elif atom.name == "lay":
            terms["lay"].append(str(atom))
        else:
            terms[atom.name].append(str(atom.arguments[1]))
    passages, node = [], "el"
    while (node := links[node]) != "er":
        label, part = node[2:-1].split(",")
        passages.append(Passage(int(label), part, signs[int(label)]))
    assert step is not None
    grasps, co_grasps, lays = (tuple(sorted(terms[k])) for k in ("grasp", "co_grasp", "lay"))
    return replace(step, grasps=grasps, co_grasps=co_grasps, lays=lays), State(tuple(passages))


def _transition_control(state: State, setting: Setting) -> clingo.Control:
    ctl = clingo.Control(["0", "--warn=none"])
    ctl.add("base", [], setting.program() + state_facts(state))
    ctl.ground([("base", []), ("step", [clingo.Number(1)])])
    return ctl


def successors(state: State, setting: Setting) -> list[tuple[Step, State]]:
    """Every operation instance applicable to ``state`` with the state it yields."""
    ctl = _transition_control(state, setting)
    signs = {c: state.sign(c) for c in state.crossings}
    with ctl.solve(yield_=True) as handle:
        found = [_read_state(model, signs) for model in handle]
    return sorted(found, key=lambda pair: pair[0].sort_key)


def transition_program_size(state: State, setting: Setting) -> tuple[int, int]:
    """Atoms and rules of the ground transition program for ``state`` (for benchmarks)."""
    ctl = _transition_control(state, setting)
    ctl.solve()
    lp = ctl.statistics["problem"]["lp"]
    return int(lp["atoms"]), int(lp["rules"])


Edge = tuple[Step, State, State]


@dataclass(frozen=True)
class Plan:
    steps: tuple[Step, ...]
    states: tuple[State, ...]  # states[0] is the start, states[-1] the goal
    grasps: tuple[str, ...] = ()  # with --best: the grasp chosen for each step
    cost: tuple[int, ...] = ()  # with --best: (steps, side changes, Type-A grasps)


def _plan_control(edges: Sequence[Edge], start: State, goals: set[State], best: bool) -> clingo.Control:
    ids = {start: 0}
    for _, a, b in edges:
        ids.setdefault(a, len(ids))
        ids.setdefault(b, len(ids))
    facts = [f"start({ids[start]}).\n"] + [f"goal({ids[g]}).\n" for g in goals if g in ids]
    facts += [f"edge({e},{ids[a]},{ids[b]}).\n" for e, (_, a, b) in enumerate(edges)]
    program = encoding_text("plan.lp")
    if best:
        program += encoding_text("best.lp")
        for e, (step, _, _) in enumerate(edges):
            for k, text in enumerate(step.grasps):
                grasp = clingo.parse_term(text)
                facts.append(f"option({e},g({e},{k})).\n")
                facts.append(f"grasp_type(g({e},{k}),{grasp.arguments[0]}).\n")
                facts.append(f"grasp_side(g({e},{k}),{grasp.arguments[2]}).\n")
    ctl = clingo.Control(["0", "--warn=none"] + (["--opt-mode=opt"] if best else []))
    ctl.add("base", [], program + "\n#program base.\n" + "".join(facts))
    ctl.ground([("base", []), ("check", [clingo.Number(0)])])
    return ctl


def _read_plan(model: clingo.Model, edges: Sequence[Edge], start: State) -> Plan:
    chosen, used, changes, type_a = [], {}, 0, 0
    for atom in model.symbols(shown=True):
        if atom.name == "occ":
            chosen.append((atom.arguments[1].number, atom.arguments[0].number))
        elif atom.name == "use":  # use(g(E,K),T)
            used[atom.arguments[1].number] = atom.arguments[0].arguments[1].number
        elif atom.name == "side_change":
            changes += 1
        elif atom.name == "type_a":
            type_a += 1
    chosen.sort()
    path = [edges[e] for _, e in chosen]
    grasps = tuple(edges[e][0].grasps[used[t]] for t, e in chosen) if used else ()
    cost = (len(path), changes, type_a) if used else ()
    return Plan(tuple(s for s, _, _ in path), (start, *(b for _, _, b in path)), grasps, cost)


def plans(
    edges: Sequence[Edge],
    start: State,
    goals: set[State],
    horizon: int,
    progress: Callable[[int, int], None] | None = None,
    best: bool = False,
) -> list[Plan]:
    """All plans of at most ``horizon`` transitions from ``start`` to a goal, shortest first.

    With ``best``, only one: a cheapest plan by ``best.lp`` at the first horizon
    that has any, with its grasps and its cost.
    """
    ctl = _plan_control(edges, start, goals, best)
    if start in goals:
        return [Plan((), (start,), (), (0, 0, 0))] if best else [Plan((), (start,))]
    found: list[Plan] = []
    for t in range(1, horizon + 1):
        ctl.ground([("step", [clingo.Number(t)]), ("check", [clingo.Number(t)])])
        ctl.assign_external(clingo.Function("query", [clingo.Number(t - 1)]), False)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)
        with ctl.solve(yield_=True) as handle:
            for model in handle:
                plan = _read_plan(model, edges, start)
                if best:  # models improve until the last one, an optimum
                    found = [plan]
                else:
                    found.append(plan)
        if progress:
            progress(t, len(found))
        if best and found:
            break
    return sorted(found, key=lambda p: (len(p.steps), [s.sort_key for s in p.steps]))
