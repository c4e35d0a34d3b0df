"""A planning problem end to end: explore, build the graph, enumerate plans.

Unknotting problems are searched forwards. Knotting problems (a goal with
more crossings than the start) are searched the paper's way: uncrossing
operations from the goal back to the start, and the plans are read backwards
as crossing operations.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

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
    plan_count: int | None = None  # with count_only: how many plans there are, none of them made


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
        raise NoPlan(
            f"{search_goal.ascii()} cannot be reached from {search_start.ascii()} "
            f"with {','.join(problem.setting.ops)} (under identity {problem.identity})"
        )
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
