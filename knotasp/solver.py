"""The clingo driver: states as facts, successors of many states at once, and plan search.

Two programs, both in ``encodings/``. The transition program (state, faces,
one file per operation, constraints) gives every successor of every state of
a batch in one answer: the whole semantics of the operations. The planning
frame (``plan.lp``) searches the transitions found that way, incrementally
over horizons 1..N (Potassco's incmode pattern written out in Python), for
all plans.

A state crosses into ASP as its path of node codes (``path(S,A,B)``: 0 is
E_l, 1 is E_r, 2C the upper and 2C+1 the lower passage of crossing C) and
comes back the same way: each successor as the links that differ from its
state (``relink(O,S,A,B)``), every other passage keeping its successor.
"""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterable, Sequence
from contextlib import suppress
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

import clingo

from knotasp.grasps import Grasp, rank
from knotasp.notation import Passage, State
from knotasp.operations import ENCODINGS, Step, declared_operations, operations


def solved(result: clingo.SolveResult) -> clingo.SolveResult:
    """``result``, after stopping the program if a Ctrl-C came during the solve: clingo takes it as
    an interrupt of the search and returns, so it is raised again for Python's own handler."""
    if result.interrupted:
        signal.raise_signal(signal.SIGINT)
    return result


TRANSITION = ("state.lp", "faces.lp", "grasps.lp", "transition.lp")
Codes = tuple[int, ...]  # a state's passages as node codes, from E_l to E_r (ends left out)
BATCH_STATES = 100  # states grounded together in one clingo call: more saves no time and costs memory
# (clingo keeps every symbol it ever made, and each state id in a batch makes its own)


@cache
def encoding_text(name: str) -> str:
    return (ENCODINGS / name).read_text()


@dataclass(frozen=True)
class Setting:
    """Which operations may be used and under which constraints."""

    ops: tuple[str, ...]
    fixed: tuple[str, ...] = ()  # "left", "right"
    one_hand: bool = False
    knotting: bool = False  # steps are searched as UO but executed as their CO inverse
    extra: tuple[str, ...] = ()  # paths of the user's own encodings (operations, constraints)
    clamped: tuple[str, ...] = ()  # ends no operation moves, the rope beside them still grasped (a tie's clamp)

    def program(self) -> str:
        known = operations()
        files = [*TRANSITION, *(known[name].encoding for name in self.ops)]
        if self.fixed:
            files.append("fixed_ends.lp")
        if self.fixed or self.clamped:
            files.append("clamped_ends.lp")
        if self.one_hand:
            files.append("one_hand.lp")
        facts = "".join(f"fixed({end}).\n" for end in self.fixed)
        facts += "".join(f"clamped({end}).\n" for end in self.clamped)
        facts += "knotting.\n" if self.knotting else ""
        if self.extra:  # the user's rules may exclude grasps or read the candidates (grasps.lp)
            facts += "make_candidates.\n"
        texts = [encoding_text(f) for f in files] + [user_encoding(path) for path in self.extra]
        return "\n".join(texts) + "\n" + facts

    def order(self) -> dict[str, int]:
        """Successor order of every operation this setting may use, the user's included."""
        found = {name: op.order for name, op in operations().items()}
        for path in self.extra:
            found |= {op.name: op.order for op in declared_operations(user_encoding(path))}
        return found


class EncodingError(ValueError):
    """A user's encoding that cannot be read or parsed."""


@cache
def user_encoding(path: str) -> str:
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise EncodingError(f"cannot read encoding {path}: {error.strerror}") from None
    import clingo.ast  # only for users' files: the shipped program needs no parser of its own

    try:
        clingo.ast.parse_string(text, lambda _: None, logger=lambda _code, _msg: None)
    except RuntimeError:
        messages: list[str] = []
        with suppress(RuntimeError):
            clingo.ast.parse_string(text, lambda _: None, logger=lambda _code, msg: messages.append(msg))
        first = messages[0].strip().splitlines()[0] if messages else "syntax error"
        raise EncodingError(f"encoding {path}: {first.replace('<string>', path)}") from None
    return text


def codes(state: State) -> Codes:
    return tuple(2 * p.label + (p.part == "l") for p in state.passages)


class Decoder:
    """Node codes back into states, each passage made once (signs never change in a search)."""

    def __init__(self, signs: dict[int, int]):
        self.passages = {2 * c + k: Passage(c, "ul"[k], sign) for c, sign in signs.items() for k in (0, 1)}

    def __call__(self, path: Codes) -> State:
        passages = self.passages
        return State(tuple(passages[c] for c in path))


def _path_facts(s: int, path: Codes) -> str:
    """One fact with a pool of the state's links: half the text of a fact a link, parsed twice as fast."""
    chain = (0, *path, 1)
    return "path(" + ";".join(f"{s},{a},{b}" for a, b in zip(chain, chain[1:])) + ")."


class Transitions:
    """The transition program of one setting, grounded and solved for batches of states.

    One clingo call per batch; its one answer holds every successor of every
    state in the batch, each instance's effect apart (no choice is made).
    """

    def __init__(self, setting: Setting, signs: dict[int, int]):
        self.program = setting.program() + "".join(f"sign({c},{g}).\n" for c, g in signs.items())
        self.order = setting.order()
        self.steps: dict[str, Step] = {}  # each instance read once
        self.grasps: dict[tuple[clingo.Symbol, clingo.Symbol | None], Grasp] = {}  # each grasp term read once
        self.atoms = 0  # ground atoms over all batches so far (benchmarks)
        self.expanded = 0  # states expanded so far

    def _step(self, instance: str) -> Step:
        step = self.steps.get(instance)
        if step is None:
            symbol = clingo.parse_term(instance)
            step = self.steps[instance] = Step.from_symbol(symbol, self.order.get(symbol.name.upper()))
        return step

    def _grasp(self, term: clingo.Symbol, lay: clingo.Symbol | None = None) -> Grasp:
        grasp = self.grasps.get((term, lay))
        if grasp is None:
            grasp = self.grasps[term, lay] = Grasp.from_symbol(term, lay)
        return grasp

    def _with_grasps(self, step: Step, terms: dict[str, list] | None) -> Step:
        """The step with its grasps read from the atoms shown for it."""
        if terms is None:
            return step
        lays = {atom.arguments[2]: atom for atom in terms["lay"]}
        grasps = sorted((self._grasp(a.arguments[2]) for a in terms["grasp"]), key=rank)
        co = [a.arguments[2] for a in terms["co_grasp"]]
        co_grasps = sorted((self._grasp(g, lays.get(g.arguments[1])) for g in co), key=rank)
        return replace(step, grasps=tuple(grasps), co_grasps=tuple(co_grasps))

    def expand(self, batch: Sequence[Codes], grasps: bool = False) -> list[list[tuple[Step, Codes]]]:
        """The successors of each state of ``batch`` in successor order; with ``grasps``, their steps carry them."""
        facts = "".join(_path_facts(s, path) for s, path in enumerate(batch))
        ctl = clingo.Control(["--warn=none"])
        ctl.add("base", [], self.program + ("report_grasps.\n" if grasps else "") + facts)
        ctl.ground([("base", [])])
        changes: list[dict[str, dict[int, int]]] = [{} for _ in batch]  # instance -> its relinks
        found: dict[tuple[int, str], dict[str, list]] = {}
        with ctl.solve(yield_=True) as handle:
            for model in handle:  # stratified: exactly one answer
                for atom in model.symbols(shown=True):
                    # relink(S,A,B,O) and successor(S,O) are many: read from their text (one call
                    # into clingo each instead of one per argument).
                    text = str(atom)
                    if text.startswith("relink("):
                        s, a, b, o = text[7:-1].split(",", 3)
                        changes[int(s)].setdefault(o, {})[int(a)] = int(b)
                    elif text.startswith("successor("):
                        s, o = text[10:-1].split(",", 1)
                        changes[int(s)].setdefault(o, {})
                    else:  # grasp(O,S,G), co_grasp(O,S,G), lay(O,S,From,Onto,Sign)
                        args = atom.arguments
                        key = (args[1].number, str(args[0]))
                        terms = found.setdefault(key, {"grasp": [], "co_grasp": [], "lay": []})
                        terms[atom.name].append(atom)
            solved(handle.get())
        self.atoms += int(ctl.statistics["problem"]["lp"]["atoms"])
        self.expanded += len(batch)
        out = []
        for s, (path, instances) in enumerate(zip(batch, changes)):
            links = dict(zip((0, *path), (*path, 1)))
            successors = []
            for instance, relinks in instances.items():
                new = links | relinks
                node, walk = new[0], []
                while node != 1:
                    walk.append(node)
                    node = new[node]
                step = self._step(instance)
                if grasps:
                    step = self._with_grasps(step, found.get((s, instance)))
                successors.append((step, tuple(walk)))
            successors.sort(key=lambda pair: pair[0].sort_key)
            out.append(successors)
        return out


def signs_of(state: State) -> dict[int, int]:
    return {p.label: p.sign for p in state.passages}


def successors(state: State, setting: Setting) -> list[tuple[Step, State]]:
    """Every operation instance applicable to ``state`` with the state it yields, with its grasps."""
    signs = signs_of(state)
    (found,) = Transitions(setting, signs).expand([codes(state)], grasps=True)
    decode = Decoder(signs)
    return [(step, decode(path)) for step, path in found]


def with_grasps(pairs: Iterable[tuple[State, Step]], setting: Setting, signs: dict[int, int]) -> dict:
    """Each (state, step) of ``pairs`` mapped to the same step carrying its grasps (one clingo call a batch)."""
    states = list(dict.fromkeys(state for state, _ in pairs))
    program, out = Transitions(setting, signs), {}
    for first in range(0, len(states), BATCH_STATES):
        batch = states[first : first + BATCH_STATES]
        for state, found in zip(batch, program.expand([codes(s) for s in batch], grasps=True)):
            for step, _ in found:
                out[state, step] = step
    return out


def transition_program_size(state: State, setting: Setting) -> tuple[int, int]:
    """Atoms and rules of the ground transition program for ``state`` (for benchmarks)."""
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], Transitions(setting, signs_of(state)).program + _path_facts(0, codes(state)))
    ctl.ground([("base", [])])
    solved(ctl.solve())
    lp = ctl.statistics["problem"]["lp"]
    return int(lp["atoms"]), int(lp["rules"])


Edge = tuple[Step, State, State]


@dataclass(frozen=True)
class Plan:
    steps: tuple[Step, ...]
    states: tuple[State, ...]  # states[0] is the start, states[-1] the goal
    grasps: tuple[Grasp, ...] = ()  # with --best: the grasp chosen for each step
    cost: tuple[int, ...] = ()  # with --best: (steps, side changes, Type-A grasps)


def _plan_control(
    edges: Sequence[Edge], start: State, goals: set[State], best: bool, parts: Sequence[str] = ()
) -> clingo.Control:
    ids = {start: 0}
    for _, a, b in edges:
        ids.setdefault(a, len(ids))
        ids.setdefault(b, len(ids))
    facts = [f"start({ids[start]}).\n"] + [f"goal({ids[g]}).\n" for g in goals if g in ids]
    facts += [f"edge({e},{ids[a]},{ids[b]}).\n" for e, (_, a, b) in enumerate(edges)]
    program = encoding_text("plan.lp")
    if parts:  # a convert problem: down by UO steps, then up by CO steps
        program += encoding_text("convert.lp")
        facts += [f"{part}({e}).\n" for e, part in enumerate(parts) if part]
    if best:
        program += encoding_text("best.lp")
        for e, (step, _, _) in enumerate(edges):
            for k, grasp in enumerate(step.grasps):
                facts.append(f"option({e},g({e},{k})).\n")
                facts.append(f"grasp_type(g({e},{k}),{grasp.type}).\n")
                facts.append(f"grasp_side(g({e},{k}),{grasp.side}).\n")
    ctl = clingo.Control(["0", "--warn=none"] + (["--opt-mode=opt"] if best else []))
    ctl.add("base", [], program + "\n#program base.\n" + "".join(facts))
    ctl.ground([("base", []), ("check", [clingo.Number(0)])])
    return ctl


def _read_plan(model: clingo.Model, edges: Sequence[Edge], start: State) -> Plan:
    chosen, used, changes, type_a = [], {}, 0, 0
    for atom in model.symbols(shown=True):
        text = str(atom)  # occ(E,T) are many: read from the text, one call into clingo each
        if text.startswith("occ("):
            e, t = text[4:-1].split(",")
            chosen.append((int(t), int(e)))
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


def count_plans(edges: Sequence[Edge], start: State, goals: set[State], horizon: int, parts: Sequence[str] = ()) -> int:
    """How many plans ``plans`` would give, counted by clingo without reading any of them."""
    if start in goals:
        return 1
    ctl = _plan_control(edges, start, goals, best=False, parts=parts)
    total = 0
    for t in range(1, horizon + 1):
        ctl.ground([("step", [clingo.Number(t)]), ("check", [clingo.Number(t)])])
        ctl.assign_external(clingo.Function("query", [clingo.Number(t - 1)]), False)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)
        solved(ctl.solve())
        total += int(ctl.statistics["summary"]["models"]["enumerated"])
    return total


def plans(
    edges: Sequence[Edge],
    start: State,
    goals: set[State],
    horizon: int,
    progress: Callable[[int, int], None] | None = None,
    best: bool = False,
    parts: Sequence[str] = (),
) -> list[Plan]:
    """All plans of at most ``horizon`` transitions from ``start`` to a goal, shortest first.

    With ``best``, only one: a cheapest plan by ``best.lp`` at the first horizon
    that has any, with its grasps and its cost. With ``parts`` (one per edge:
    "down", "up" or "" for both), a convert problem: no UO step of the down part
    after a CO step of the up part (``convert.lp``).
    """
    ctl = _plan_control(edges, start, goals, best, parts)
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
            solved(handle.get())
        if progress:
            progress(t, len(found))
        if best and found:
            break
    return sorted(found, key=lambda p: (len(p.steps), [s.sort_key for s in p.steps]))
