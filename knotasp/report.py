"""Output of graphs and plans: human-readable text, JSON (interfaces.md), DOT."""

from __future__ import annotations

import json

from knotasp.graph import Graph, Transition
from knotasp.operations import Step
from knotasp.planner import Result
from knotasp.solver import Plan


def _step_json(step: Step) -> dict:
    return {"op": step.op, "crossings": list(step.crossings), "end": step.end}


def _transition_json(graph: Graph, t: Transition) -> dict:
    return {"from": graph.name(t.source), "to": graph.name(t.target), **_step_json(t.step)}


def _plan_json(graph: Graph, plan: Plan) -> dict:
    steps = []
    for step, a, b in zip(plan.steps, plan.states, plan.states[1:]):
        steps.append({**_step_json(step), "from": graph.name_of(a), "to": graph.name_of(b)})
    return {"steps": steps, "states": [s.ascii() for s in plan.states]}


def to_json(result: Result, with_plans: bool) -> str:
    graph, problem = result.graph, result.problem
    counts = {"states": len(graph.states), "transitions": len(graph.transitions)}
    out: dict = {"counts": counts}
    if with_plans:
        counts["plans"] = len(result.plans)
    out.update(
        {
            "start": problem.start.ascii(),
            "goal": problem.goal.ascii(),
            "knotting": problem.knotting,
            "ops": list(problem.setting.ops),
            "fixed": list(problem.setting.fixed),
            "one_hand": problem.setting.one_hand,
            "identity": graph.identity,
            "count": graph.count,
            "horizon": problem.horizon,
            "states": [
                {"id": graph.name(i), "state": s.ascii(), "paper": s.paper(), "crossings": s.size}
                for i, s in enumerate(graph.states)
            ],
            "transitions": [_transition_json(graph, t) for t in graph.transitions],
        }
    )
    if with_plans:
        out["plans"] = [_plan_json(graph, p) for p in result.plans]
    return json.dumps(out, indent=1)


def plan_line(graph: Graph, plan: Plan) -> str:
    """``S1 -UO_II(4,5)-> S2 -UO_IV(3,right)-> S5``."""
    parts = [graph.name_of(plan.states[0])]
    for step, state in zip(plan.steps, plan.states[1:]):
        parts.append(f"-{step}-> {graph.name_of(state)}")
    return " ".join(parts)


def to_text(result: Result, with_plans: bool) -> str:
    graph, problem = result.graph, result.problem
    kind = "knotting" if problem.knotting else "unknotting"
    lines = [
        f"{problem.start.ascii()}  ->  {problem.goal.ascii()}   ({kind}; ops {','.join(problem.setting.ops)}"
        + (f"; fixed {','.join(problem.setting.fixed)}" if problem.setting.fixed else "")
        + ("; one hand" if problem.setting.one_hand else "")
        + f"; identity {graph.identity}, count {graph.count})",
        f"{len(graph.states)} states, {len(graph.transitions)} transitions"
        + (f", {len(result.plans)} plans within horizon {problem.horizon}" if with_plans else ""),
        "",
        "states:",
    ]
    width = len(graph.name(len(graph.states) - 1))
    for i, state in enumerate(graph.states):
        lines.append(f"  {graph.name(i):<{width}}  {state.paper()}")
    lines += ["", "transitions:"]
    for t in graph.transitions:
        lines.append(f"  {graph.name(t.source):<{width}} -> {graph.name(t.target):<{width}}  {t.step}")
    if with_plans:
        lines += ["", "plans:"]
        digits = len(str(len(result.plans)))
        for n, plan in enumerate(result.plans, start=1):
            lines.append(f"  {n:>{digits}}. {plan_line(graph, plan)}")
    return "\n".join(lines)


def to_dot(graph: Graph) -> str:
    """Graphviz source: states ranked by crossing count, edges labelled by operation."""
    lines = ["digraph crossing_states {", "  rankdir=TB;", '  node [shape=box, fontname="Helvetica"];']
    by_size: dict[int, list[str]] = {}
    for i, state in enumerate(graph.states):
        name = graph.name(i)
        by_size.setdefault(state.size, []).append(name)
        lines.append(f'  {name} [label="{name}\\n{state.ascii()}"];')
    for names in by_size.values():
        lines.append("  { rank=same; " + " ".join(names) + " }")
    for t in graph.transitions:
        lines.append(f'  {graph.name(t.source)} -> {graph.name(t.target)} [label="{t.step}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
