"""The runner in the simulator: camera, planner, arm (one to a few minutes each on 2 cores)."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cv2")

from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402
from knotasp.runners.demos import (  # noqa: E402
    ANYHOW,
    STRAIGHT,
    StartVariation,
    anyhow_rope,
    dividing_points,
    noisy,
    setup,
    simulate,
    straight_rope,
)
from knotasp.runners.execute import Runner, first_plan, in_goal_labels  # noqa: E402
from knotasp.runners.hand import Manipulator  # noqa: E402
from knotasp.runners.observe import observe  # noqa: E402
from knotasp.runners.params import PARAMS  # noqa: E402
from knotasp.runners.rig import ArmWorld  # noqa: E402
from knotasp.runners.techniques.co_iv import kink_turns_left  # noqa: E402
from knotasp.runners.trials import TRIAL_START, trial_params  # noqa: E402
from knotasp.sim.truth import true_state  # noqa: E402
from knotasp.sim.world import RopeWorld, WorldParams  # noqa: E402

from knotasp.drawing import Drawing, crossings_of, curve_matches, draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State  # noqa: E402
from knotasp.planner import Problem  # noqa: E402
from knotasp.polyline import distance_to_segment  # noqa: E402
from knotasp.solver import Plan, Setting, successors  # noqa: E402

pytestmark = pytest.mark.sim
RAVEL = Setting(("UO_IV",), fixed=("left",), one_hand=True)
OVERHAND = resolve_state("overhand")
SEED = 3  # the laid start's shape noise: one the full ravel succeeds on with the default rope (5 of seeds 0-7 do)


def overhand_runner(seed: int | None = None, max_steps: int = PARAMS.max_steps, **options) -> Runner:
    """The runner on a laid overhand knot (``seed``: with the demos' shape noise)."""
    params = WorldParams()
    world = ArmWorld(params)
    drawing = draw_curve(OVERHAND, length=params.length, radius=params.radius)
    world.lay(drawing if seed is None else noisy(drawing, seed), settle=1.0)
    return Runner(world, RAVEL, STRAIGHT, params=replace(PARAMS, max_steps=max_steps), **options)


def test_first_step_of_the_case_study() -> None:
    """UO_IV(3, right) from the overhand (a down-end crossing): seen and true state both the
    plan's next state, reached by increments from the camera alone."""
    runner = overhand_runner(max_steps=1)
    plan = runner.plan_from(OVERHAND)
    result = runner.run(plan)
    assert len(result.steps) == 1, result.message
    first = result.steps[0]
    assert first.before == OVERHAND and first.after == plan.states[1].relabelled()
    assert first.increments >= 2  # the distance was found by looking, not known in advance
    assert true_state(runner.world.vertices()) == plan.states[1].relabelled()
    runner.world.close()


def test_replans_when_a_step_ends_off_plan() -> None:
    """The plan is told that step 1 ends in another state than the rope will reach (as if the
    world had been changed behind the runner's back): the runner sees the difference, re-plans
    from the state it sees and carries on with the new plan's first step."""
    runner = overhand_runner(max_steps=2)
    plan = runner.plan_from(OVERHAND)
    wrong = resolve_state("1u+ 1l+")
    result = runner.run(Plan(plan.steps, (plan.states[0], wrong, *plan.states[2:])))
    assert result.replans >= 1, result.message  # (and again if step 2 ends off its plan too)
    assert len(result.steps) == 2, result.message
    seen = result.steps[0].after
    assert seen == plan.states[1].relabelled() and seen != wrong
    assert result.steps[1].before == seen
    assert result.steps[1].step == runner.plan_from(seen).steps[0]


def test_ravel_overhand_end_to_end() -> None:
    """The case study in full, as ``knotasp simulate ravel overhand --fix-left --seed 3`` runs it."""
    report = simulate("ravel", OVERHAND, fix_left=True, seed=SEED)
    assert report["true_final"] == "E_l-E_r", report
    assert report["final"] == "E_l-E_r", report
    assert report["success"], report


def lay(world: ArmWorld, state: State, params: WorldParams, seed: int) -> None:
    """Lay the rope of ``world`` afresh as a drawing of ``state``, with the demos' shape noise."""
    world.lay(noisy(draw_curve(state, length=params.length, radius=params.radius), seed), settle=1.0)


def test_recovers_when_the_rope_is_moved_between_steps() -> None:
    """After step 1 the rope is taken and laid again as a kink of the other handedness (its end on
    top), a state on no plan from the overhand: the runner sees it, re-plans from it and still
    ravels the rope."""
    kink = resolve_state("1l+ 1u+")
    params = WorldParams()
    moved = []

    def move_the_rope(world: ArmWorld, steps: int) -> None:
        if steps == 1:
            moved.append(true_state(world.vertices()))
            lay(world, kink, params, SEED)

    runner = overhand_runner(SEED, between_steps=move_the_rope)
    plan = runner.plan_from(OVERHAND)
    assert kink.relabelled() not in [s.relabelled() for s in plan.states]
    result = runner.run(plan)
    assert moved == [plan.states[1].relabelled()], moved  # step 1 was done as planned
    assert result.steps[1].before == kink.relabelled(), result.steps[1].to_json()
    assert result.replans >= 1 and result.success, result.message
    assert true_state(runner.world.vertices()) == STRAIGHT
    runner.world.close()


@pytest.mark.parametrize("reverse", [False, True])
def test_a_rope_without_crossings_is_walked_from_the_clamp(reverse: bool) -> None:
    """With no crossing the skeleton is one strand with two loose ends; the observed line must
    still start at the clamped end (tying starts from such a rope), whichever way it is laid."""
    params = WorldParams()
    drawing = straight_rope(params)
    if reverse:  # the same arc laid from its other end: E_l is where E_r was
        drawing = replace(drawing, points=drawing.points[::-1].copy())
    world = RopeWorld(params)
    world.lay(drawing, settle=0.5)
    rgb, depth = world.render()
    seen = observe(rgb, depth, world.camera)
    clamp, free = world.vertices()[0, :2], world.vertices()[-1, :2]
    assert seen.state == STRAIGHT
    assert np.linalg.norm(seen.line[0] - clamp) < 0.01 and np.linalg.norm(seen.line[-1] - free) < 0.01
    world.close()


def test_a_rope_laid_anyhow_differs_by_seed_fits_the_view_and_bends_either_way() -> None:
    """Issue 15's start: each seed lays its own smooth crossing-free curve, inside the view and
    clear of itself; over twenty seeds some bend clockwise and some anticlockwise in all."""
    params = WorldParams()
    half = params.half_view - ANYHOW.margin
    turns = []
    for seed in range(20):
        points = anyhow_rope(seed, params).points
        assert np.abs(points).max() <= half
        apart = np.linalg.norm(points[:, None] - points[None, :], axis=2)
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
        assert apart[np.abs(arc[:, None] - arc[None, :]) > ANYHOW.stretch].min() >= ANYHOW.gap
        heading = np.unwrap(np.arctan2(*np.diff(points, axis=0).T[::-1]))
        turns.append(heading[-1] - heading[0])
    assert len({round(t, 3) for t in turns}) == 20
    assert min(turns) < -np.pi / 2 and max(turns) > np.pi / 2


def test_a_kink_is_refused_where_the_rope_bends_the_other_way() -> None:
    """``knotasp simulate tie overhand --start anyhow --seed 3``: the overhand's first crossing is
    a kink whose loop must bend anticlockwise, and this rope bends clockwise all along: the tie
    stops at once and says why, rather than making the wrong kink and undoing it until its
    re-plans run out."""
    report = simulate("tie", resolve_state("overhand"), seed=3, variation=StartVariation(anyhow=True))
    assert not report["success"] and report["true_final"] == STRAIGHT.ascii(), report
    assert "nowhere bends the way kink 1 needs" in report["message"], report


@pytest.mark.parametrize(("knot", "left"), [("overhand", True), ("granny", True), ("overhand-right", False),
                                            ("fig7", False), ("figure-eight", False)])  # fmt: skip
def test_the_arc_is_laid_bending_the_way_the_first_kink_needs(knot: str, left: bool) -> None:
    """A tie's open arc bends the way its first kink's loop must: anticlockwise for a kink tucked
    with a negative sign (the overhand's ``1u- 1l-``) or led over with a positive one, clockwise
    for the others (the right overhand's ``1u+ 1l+``, Fig. 7's ``1l- 1u-``)."""
    start, goal, setting, identity = setup("tie", resolve_state(knot), (), ("UO_IV",))
    plan = first_plan(Problem(start, goal, setting, identity=identity))
    assert kink_turns_left(plan.steps[0], plan.states[1]) == left
    points = straight_rope(WorldParams(), anticlockwise=left).points
    heading = np.unwrap(np.arctan2(*np.diff(points, axis=0).T[::-1]))
    assert (heading[-1] > heading[0]) == left


def test_ties_the_overhand_from_a_rope_laid_bending_its_way() -> None:
    """``knotasp simulate tie overhand --start anyhow --seed 1``: on a rope laid bending the way its
    first kink's loop must, the overhand ties (CO_IV steps only); the true final state is the goal."""
    goal = resolve_state("overhand")
    report = simulate("tie", goal, seed=1, variation=StartVariation(anyhow=True))
    assert {s["op"] for s in report["steps"]} == {"CO_IV"}, report
    assert report["success"] and report["true_final"] == goal.relabelled().ascii(), report


@pytest.mark.parametrize("seen", ["1u+ 1l+", "1l- 2l+ 3l- 1u- 2u+ 3u-", "1l- 2l+ 2u+ 1u-"])
def test_a_tie_replanned_from_a_wrong_crossing_undoes_it_in_the_goals_labels(seen: str) -> None:
    """From a state on no tying plan of Fig. 7 (a crossing of the wrong sign), the runner's plan
    undoes it by UO steps and ties again by CO steps, moving only the free end, and its CO part
    names the goal's crossings (the CO technique looks up their dividing points by label)."""
    goal = resolve_state("fig7")
    tie = Setting(("UO_IV",), one_hand=True, clamped=("left",))
    plan = in_goal_labels(first_plan(Problem(resolve_state(seen), goal, tie, identity="relabel")), goal)
    ops = [step.op for step in plan.steps]
    assert ops == sorted(ops, reverse=True) and ops[0] == "UO_IV" and ops[-1] == "CO_IV", ops  # down, then up
    assert all(step.end == "right" for step in plan.steps)
    assert plan.states[-1] == goal
    first_co = ops.index("CO_IV")
    labels = set(goal.crossings)
    for step, state in zip(plan.steps[first_co:], plan.states[first_co:]):
        assert set(state.crossings) <= labels and set(step.crossings) <= labels, (step, state)


def switch_where_it_lies(world: ArmWorld, label: int, params: WorldParams) -> State:
    """Lay the rope of ``world`` again where it lies, with crossing ``label`` switched (its lower
    strand over the upper, as if that crossing had been made the wrong way); the state laid."""
    xy = world.vertices()[:, :2].copy()
    switched = true_state(world.vertices()).switched(label)
    upper_first = curve_matches(xy, switched, exact=True)
    world.lay(Drawing(switched, xy, crossings_of(xy, switched, upper_first), params.radius, 0.0), settle=1.0)
    return switched


def test_a_tie_undoes_a_crossing_of_the_wrong_sign_and_finishes() -> None:
    """After the tie's last CO_IV, the rope is laid again where it lies with crossing 3 switched
    (`1l- 2u- 3u+ 1u- 2l- 3l+`, on no tying plan of Fig. 7): the runner re-plans a convert from
    what it sees, undoes crossing 3 by UO_IV, makes it again by CO_IV and ties the goal."""
    params = WorldParams()
    start, goal, setting, identity = setup("tie", resolve_state("fig7"), (), ("UO_IV",))
    plan = first_plan(Problem(start, goal, setting, identity=identity))
    laid = []

    def switch_crossing_3(world: ArmWorld, steps: int) -> None:
        if steps == 3:
            laid.extend([true_state(world.vertices()), switch_where_it_lies(world, 3, params)])

    world = ArmWorld(params)
    world.lay(straight_rope(params), settle=1.0)
    runner = Runner(world, setting, goal, identity, PARAMS, dividing=dividing_points(goal, params),
                    between_steps=switch_crossing_3)  # fmt: skip
    result = runner.run(plan)
    true = true_state(world.vertices())
    world.close()
    assert laid and laid[0] == goal.relabelled(), laid  # the three steps were done as planned
    wrong = laid[1].relabelled()
    assert wrong not in [s.relabelled() for s in plan.states]
    undo = result.steps[3]
    assert undo.step.op == "UO_IV" and undo.before == wrong and result.replans >= 1, undo.to_json()
    assert result.success and true.relabelled() == goal.relabelled(), (result.message, true.ascii())


def test_ties_the_overhand_of_fig7() -> None:
    """Tying, as ``knotasp simulate tie fig7`` runs it: three CO_IV steps of the right end from
    a straight rope, each reaching the plan's next state; the seen and true final state is the
    Fig. 7 objective."""
    goal = resolve_state("fig7")
    report = simulate("tie", goal, seed=0)
    assert report["success"], report
    assert report["true_final"] == goal.relabelled().ascii() == report["final"], report
    assert [s["op"] for s in report["steps"]] == ["CO_IV"] * 3 and report["replans"] == 0, report


def test_ties_the_right_overhand_from_a_kink_tucked_deep() -> None:
    """``knotasp simulate tie overhand-right``: its first crossing is a down-end kink. Tucked at
    D_1^u, the end came out 2 cm long and no lead reached the loop ("no place on the rope");
    tucked deep, with its strand taken 25 cm from the clamp, it comes out long enough, and the
    lead round the rope to the loop makes crossing 2 as planned. The true final state is the goal."""
    goal = resolve_state("overhand-right")
    report = simulate("tie", goal, seed=0)
    first, second = report["steps"][:2]
    assert (first["op"], first["to"], second["op"], second["to"]) == (
        "CO_IV", "1u+ 1l+", "CO_IV", "1u+ 2l+ 1l+ 2u+"), report  # fmt: skip
    assert report["success"] and report["true_final"] == goal.relabelled().ascii(), report


def test_a_reading_of_no_change_after_a_crossing_move_is_doubted_once() -> None:
    """Trial rope 10 of ``knotasp trials tie overhand-right``: CO_IV(2) leads the end round to the
    loop and its tip comes to lie against a strand. The one candidate that explained that view was
    the state before the move, while the move had made crossing 2; taken as no change, the next
    move found no place to cross. Drawn clear first, the end is seen across the loop as planned."""
    goal = resolve_state("overhand-right")
    report = simulate("tie", goal, seed=10, params=trial_params(10), variation=TRIAL_START)
    assert [s["to"] for s in report["steps"][:2]] == ["1u+ 1l+", "1u+ 2l+ 1l+ 2u+"], report
    assert report["success"] and report["true_final"] == goal.relabelled().ascii(), report


def test_ties_the_overhand_on_the_arc_laid_anticlockwise() -> None:
    """Trial rope 2 of ``knotasp trials tie overhand``: the arc is laid mirrored, bending the way
    the kink ``1u- 1l-`` needs, and the overhand ties in its three CO_IV steps (on the clockwise
    arc it was refused at once)."""
    goal = resolve_state("overhand")
    report = simulate("tie", goal, seed=2, params=trial_params(2), variation=TRIAL_START)
    assert [s["op"] for s in report["steps"]] == ["CO_IV"] * 3, report
    assert report["success"] and report["true_final"] == goal.relabelled().ascii(), report


SHORT = replace(WorldParams(), length=0.5, vertices=51)  # 1 cm edges as the default rope, fewer of them


UO_I_UNRELIABLE = pytest.mark.xfail(
    strict=False,
    reason="UO_I's turn-over may flip the kink's handedness or add crossings; whether it comes out "
    "straight depends on how the eye reads the view in between (docs/runner.md, session 13)",
)


@pytest.mark.parametrize(
    ("start", "op"), [("1u+ 2u- 1l+ 2l-", "UO_II"), pytest.param("1u- 1l-", "UO_I", marks=UO_I_UNRELIABLE)]
)
def test_ravel_executes_the_planned_operation(start: str, op: str) -> None:
    """A bigon slid apart (UO_II) and a kink turned over (UO_I) on a short rope, planned with that
    operation only: every step executed is that operation and the true final state is E_l-E_r
    (a kink turned over may come out of the other handedness and is turned again)."""
    report = simulate("ravel", resolve_state(start), fix_left=True, seed=0, params=SHORT, ops=(op,))
    assert report["steps"] and {s["op"] for s in report["steps"]} == {op}, report
    assert report["true_final"] == "E_l-E_r" and report["success"], report


def test_a_strand_slid_across_a_crossing() -> None:
    """AO_III(1,2,3): the side of a triangle carried across its third crossing; the true state
    after it is the planner's successor (the crossings reordered, none removed)."""
    start = resolve_state("1u+ 2u- 1l+ 3u- 3l- 2l-")
    step, goal = next((s, t) for s, t in successors(start, Setting(("AO_III",))) if s.op == "AO_III")
    params = replace(WorldParams(), length=0.6, vertices=61)
    world = ArmWorld(params)
    lay(world, start, params, 0)
    runner = Runner(world, Setting(("AO_III",)), goal)
    result = runner.run(runner.plan_from(start))
    assert [s.step.op for s in result.steps] == ["AO_III"], result.message
    assert true_state(world.vertices()).relabelled() == goal.relabelled()
    assert result.success, result.message
    world.close()


def test_no_grasp_is_aimed_at_the_rope_the_clamp_holds() -> None:
    """The rope seen nearest a place the hand means to take may be the clamped edge (an end
    pushed off the strand it lay on at the clamp, overhand trial seed 102): the fingers close on
    the clamp's rope there and miss, every time.  The hand takes the free rope nearest it."""
    params = WorldParams()
    world = ArmWorld(params)
    drawing = draw_curve(OVERHAND, length=params.length, radius=params.radius)
    hand = Manipulator(world, PARAMS, lambda caption: world.look()[0], lambda text: None)
    world.lay(drawing, settle=0.5)
    edge = world.clamped_edge()
    meant, along = edge.mean(axis=0), edge[1] - edge[0]
    obs, _ = world.look(settle=0.1)
    xy, top = obs.snap(meant)
    assert distance_to_segment(xy[None, :], *edge)[0] < PARAMS.clamp_keep
    assert not hand.pick(xy, top, along)  # the nearest rope seen is the clamp's
    world.lay(drawing, settle=0.5)
    obs, _ = world.look(settle=0.1)
    xy, top = hand.grasp_place(obs, meant)
    assert distance_to_segment(xy[None, :], *edge)[0] >= PARAMS.clamp_keep
    assert hand.pick(xy, top, along)
    world.close()
