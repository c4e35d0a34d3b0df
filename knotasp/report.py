"""Output of graphs and plans: human-readable text, JSON (interfaces.md), DOT."""

from __future__ import annotations

import json

from knotasp.graph import Graph, Transition
from knotasp.grasps import Grasp
from knotasp.notation import State
from knotasp.operations import Step
from knotasp.planner import Result
from knotasp.solver import Plan


def with_dividing_points(state: State, goal: State) -> str | None:
    """Paper form of a knotting state over the goal's dividing points (Fig. 7).

    The straight rope is divided by the goal's 2n passages into 2n + 1
    segments; passages already made into crossings are written C_i, the
    others D_i. Only defined while ``state`` is a sub-sequence of ``goal``.
    """
    made = iter(state.passages)
    current = next(made, None)
    for passage in goal.passages:
        if passage == current:
            current = next(made, None)
    if current is not None:
        return None
    done = set(state.crossings)
    return goal.paper({label: "C" if label in done else "D" for label in goal.crossings})


def _step_json(step: Step) -> dict:
    return {"op": step.op, "crossings": list(step.crossings), "end": step.end}


def chosen_grasp(plan: Plan, n: int) -> Grasp | None:
    """The grasp for step ``n``: the one ``--best`` chose, else the step's preferred one."""
    if plan.grasps:
        return plan.grasps[n]
    options = plan.steps[n].grasps
    return options[0] if options else None


def plan_steps(graph: Graph, plan: Plan) -> list[dict]:
    """The steps of a plan as in ``--json``: operation, states, the grasp and how many grasps are feasible."""
    steps = []
    for n, (step, a, b) in enumerate(zip(plan.steps, plan.states, plan.states[1:])):
        grasp = chosen_grasp(plan, n)
        steps.append(
            {
                **_step_json(step),
                "from": graph.name_of(a),
                "to": graph.name_of(b),
                "grasp": grasp.to_json(a) if grasp else None,
                "options": len(step.grasps),
            }
        )
    return steps


def _transition_json(graph: Graph, t: Transition) -> dict:
    return {"from": graph.name(t.source), "to": graph.name(t.target), **_step_json(t.step)}


def _plan_json(graph: Graph, plan: Plan) -> dict:
    out = {"steps": plan_steps(graph, plan), "states": [s.ascii() for s in plan.states]}
    if plan.cost:
        out["cost"] = dict(zip(("steps", "side_changes", "type_a_grasps"), plan.cost))
    return out


def _state_json(graph: Graph, i: int, result: Result) -> dict:
    state = graph.states[i]
    out = {"id": graph.name(i), "state": state.ascii(), "paper": state.paper(), "crossings": state.size}
    if result.kind == "knotting":  # the goal's dividing points name a knotting search's states only
        out["dividing"] = with_dividing_points(state, result.problem.goal)
    return out


def _paper_line(state: State, result: Result) -> str:
    if result.kind == "knotting":
        return with_dividing_points(state, result.problem.goal) or state.paper()
    return state.paper()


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
            "knotting": result.kind == "knotting",
            "kind": result.kind,
            "ops": list(problem.setting.ops),
            "fixed": list(problem.setting.fixed),
            "one_hand": problem.setting.one_hand,
            "identity": graph.identity,
            "count": graph.count,
            "horizon": problem.horizon,
            "states": [_state_json(graph, i, result) for i in range(len(graph.states))],
            "transitions": [_transition_json(graph, t) for t in graph.transitions],
        }
    )
    if with_plans:
        out["plans"] = [_plan_json(graph, p) for p in result.plans]
    return json.dumps(out, indent=1)


def _dividing(token: str) -> str:
    """``1u-`` as the dividing point ``D_1^{u-}``."""
    return f"D_{token[:-2]}^{{{token[-2:]}}}"


def grasp_text(grasp: dict) -> str:
    """``b 2u-:E_r front along``, ``a upper 2l-:3u- front across``, ``D_1^{u-} onto D_1^{l-} front across``."""
    if grasp.get("point"):
        held = f"{_dividing(grasp['point'])} onto {_dividing(grasp['cross'])}"
    else:
        held = " ".join([grasp["type"], *([grasp["part"]] if grasp.get("part") else []), ":".join(grasp["segment"])])
    return f"{held} {grasp['side']} {grasp['motion']}"


def plan_line(graph: Graph, plan: Plan) -> str:
    """``S1 -UO_II(4,5) [b 4u+:5u- front across]-> S2 ...``: states, steps and their grasps."""
    parts = [graph.name_of(plan.states[0])]
    for step, shown in zip(plan.steps, plan_steps(graph, plan)):
        grasp = f" [{grasp_text(shown['grasp'])}]" if shown["grasp"] else ""
        parts.append(f"-{step}{grasp}-> {shown['to']}")
    return " ".join(parts)


def to_text(result: Result, with_plans: bool) -> str:
    graph, problem = result.graph, result.problem
    lines = [
        f"{problem.start.ascii()}  ->  {problem.goal.ascii()}   ({result.kind}; ops {','.join(problem.setting.ops)}"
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
        lines.append(f"  {graph.name(i):<{width}}  {_paper_line(state, result)}")
    lines += ["", "transitions:"]
    for t in graph.transitions:
        lines.append(f"  {graph.name(t.source):<{width}} -> {graph.name(t.target):<{width}}  {t.step}")
    if with_plans:
        lines += ["", "plans:"]
        digits = len(str(len(result.plans)))
        for n, plan in enumerate(result.plans, start=1):
            cost = ""
            if plan.cost:
                cost = f"   (cost: {plan.cost[0]} steps, {plan.cost[1]} side changes, {plan.cost[2]} Type-A grasps)"
            lines.append(f"  {n:>{digits}}. {plan_line(graph, plan)}{cost}")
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
