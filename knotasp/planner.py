"""A planning problem end to end: explore, build the graph, enumerate plans.

Unknotting problems are searched forwards. Knotting problems (a goal with
more crossings than the start) are searched the paper's way: uncrossing
operations from the goal back to the start, and the plans are read backwards
as crossing operations. When that search does not reach the goal (the goal is
no sub-state of the start, or the start none of the goal), the problem is a
convert: both searches are made, joined at the states both reach
(:mod:`knotasp.convert`), and the plans go down by UO steps, then up by CO steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from knotasp.convert import DOWN, UP, Joined
from knotasp.graph import Explored, Graph, build_graph, explore
from knotasp.identity import identity_key
from knotasp.notation import State
from knotasp.solver import Plan, Setting, count_plans, plans, signs_of, with_grasps


class NoPlan(RuntimeError):
    """The goal cannot be reached (exit status 1)."""


@dataclass(frozen=True)
class Problem:
    start: State
    goal: State
    setting: Setting
    identity: str = "shape"
    count: str = "typed"
    horizon: int = 12
    max_states: int = 100_000
    best: bool = False  # one cheapest plan (encodings/best.lp) instead of all
    processes: int = 1  # 2: a second process expands part of every large level (explore)

    @property
    def knotting(self) -> bool:
        return self.goal.size > self.start.size


@dataclass
class Result:
    problem: Problem
    graph: Graph
    explored: Explored
    plans: list[Plan] = field(default_factory=list)
    convert: bool = False  # neither search alone reached the goal: plans mix UO and CO steps
    plan_count: int | None = None  # with count_only: how many plans there are, none of them made

    @property
    def kind(self) -> str:
        return "convert" if self.convert else "knotting" if self.problem.knotting else "unknotting"


def _reversed(plan: Plan) -> Plan:
    """A plan of the uncrossing search read backwards, as crossing operations."""
    steps = tuple(step.inverted() for step in reversed(plan.steps))
    return replace(plan, steps=steps, states=plan.states[::-1], grasps=plan.grasps[::-1])


def _grasped(edges: list, setting: Setting, start: State) -> list:
    """The edges with the grasps of their steps (one clingo call per batch of states)."""
    grasped = with_grasps(((a, step) for step, a, _ in edges), setting, signs_of(start))
    return [(grasped[a, step], a, b) for step, a, b in edges]


def _plans_with_grasps(found: list[Plan], setting: Setting, start: State) -> list[Plan]:
    """The plans with the grasps of their steps."""
    pairs = {(a, step) for plan in found for step, a in zip(plan.steps, plan.states)}
    grasped = with_grasps(pairs, setting, signs_of(start))
    return [replace(p, steps=tuple(grasped[a, step] for step, a in zip(p.steps, p.states))) for p in found]


def solve(
    problem: Problem,
    with_plans: bool = True,
    progress: Callable[[str], None] | None = None,
    count_only: bool = False,
) -> Result:
    """The state graph of ``problem`` and, if asked, all its plans within the horizon.

    With ``count_only`` (and ``with_plans``), only how many plans there are (``Result.plan_count``).
    """
    search_start, search_goal = (problem.goal, problem.start) if problem.knotting else (problem.start, problem.goal)
    report = progress or (lambda _: None)
    setting = replace(problem.setting, knotting=problem.knotting)
    explored = explore(
        search_start,
        setting,
        problem.max_states,
        progress=lambda done, seen: report(f"exploring: {done} states expanded, {seen} seen"),
        processes=problem.processes,
    )
    goal_key = identity_key(search_goal, problem.identity)
    goals = {s for s in explored.successors if identity_key(s, problem.identity) == goal_key}
    if not goals:
        return _convert(problem, explored, with_plans, report, count_only)
    graph = build_graph(explored, goals, problem.identity, problem.count, problem.knotting)
    result = Result(problem, graph, explored)
    if with_plans and count_only:
        edges = explored.edges(explored.within(goals, problem.horizon))
        result.plan_count = count_plans(edges, search_start, goals, problem.horizon)
    elif with_plans:
        # The planning frame grounds only the states a plan within the horizon can visit.
        edges = explored.edges(explored.within(goals, problem.horizon))
        if problem.best:  # the cheapest plan is chosen over the grasps of every step
            edges = _grasped(edges, setting, search_start)
            if problem.knotting:  # grasps are chosen for the CO steps that will be executed
                edges = [(replace(step, grasps=step.co_grasps), a, b) for step, a, b in edges]
        found = plans(
            edges,
            search_start,
            goals,
            problem.horizon,
            progress=lambda t, n: report(f"planning: horizon {t}, {n} plans"),
            best=problem.best,
        )
        if not problem.best:  # grasps only for the steps of the plans
            found = _plans_with_grasps(found, setting, search_start)
        if problem.knotting:
            found = sorted(
                (_reversed(p) for p in found),
                key=lambda p: (len(p.steps), [(s.crossings, s.sort_key) for s in p.steps]),
            )
        result.plans = found
    return result


def _convert(
    problem: Problem, explored: Explored, with_plans: bool, report: Callable[[str], None], count_only: bool = False
) -> Result:
    """Down from the start by UO steps, up to the goal by CO steps (``explored`` is the search already made).

    States are joined under relabel identity whatever ``problem.identity`` says (see knotasp.convert).
    """
    # The down part is an unknotting search from the start, the up part a knotting search from the goal:
    # each with its own grasp rules (encodings/grasps.lp, "inverse step" for the CO steps).
    settings = {part: replace(problem.setting, knotting=part == UP) for part in (DOWN, UP)}
    searched = {UP if problem.knotting else DOWN: explored}
    for part, origin in ((DOWN, problem.start), (UP, problem.goal)):
        if part not in searched:
            searched[part] = explore(
                origin,
                settings[part],
                problem.max_states,
                progress=lambda done, seen, part=part: report(f"exploring {part}: {done} expanded, {seen} seen"),
            )
    joined = Joined(problem.start)
    joined.add(DOWN, searched[DOWN])
    joined.add(UP, searched[UP])
    combined = joined.explored(searched[DOWN], searched[UP])
    start, goal = combined.start, problem.goal.relabelled()
    if start not in combined.coreachable([goal]):
        raise NoPlan(
            f"{problem.goal.ascii()} cannot be reached from {problem.start.ascii()} "
            f"with {','.join(problem.setting.ops)}: uncrossing both reaches no common state, not even E_l-E_r"
        )
    graph = build_graph(combined, {goal}, "relabel", problem.count, knotting=False)
    result = Result(problem, graph, combined, convert=True)
    if not with_plans:
        return result
    edges = combined.edges(combined.within([goal], problem.horizon))
    if count_only:
        result.plan_count = count_plans(edges, start, {goal}, problem.horizon, [joined.part(e) for e in edges])
        return result
    # The grasps of every transition within the horizon (--best chooses among them), asked of its own search.
    origins = [joined.origins[edge] for edge in edges]
    grasped = {
        part: with_grasps(((o.state, o.step) for o in origins if o.part == part), settings[part], signs_of(origin))
        for part, origin in ((DOWN, problem.start), (UP, problem.goal))
    }
    edges = [joined.with_grasps(edge, grasped[o.part][o.state, o.step]) for edge, o in zip(edges, origins)]
    found = plans(
        edges,
        start,
        {goal},
        problem.horizon,
        progress=lambda t, n: report(f"planning: horizon {t}, {n} plans"),
        best=problem.best,
        parts=[joined.part(edge) for edge in edges],
    )
    result.plans = sorted(
        map(joined.renamed, found), key=lambda p: (len(p.steps), [(s.sort_key, s.op) for s in p.steps])
    )
    return result
