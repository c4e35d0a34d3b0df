"""The down-end pull of UO_IV on a drawn view: its crossing squared up once the pulls have closed it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("cv2")

from knotasp.runners.corrections import square_up  # noqa: E402
from knotasp.runners.observe import Observation  # noqa: E402
from knotasp.runners.params import PARAMS  # noqa: E402
from knotasp.runners.technique import Attempt, Context  # noqa: E402
from knotasp.runners.techniques.uo_iv import UncrossEnd, pull_way  # noqa: E402
from knotasp.sim.world import Camera  # noqa: E402

from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State  # noqa: E402
from knotasp.operations import Step  # noqa: E402
from knotasp.planner import Problem, solve  # noqa: E402
from knotasp.polyline import resample  # noqa: E402
from knotasp.solver import Setting  # noqa: E402

KINK = resolve_state("1u- 1l-")
SHALLOW = np.radians(30.0)  # the loop comes back into the crossing 30 degrees off the upper strand


def kink_view(angle: float, end: float = 0.3) -> Observation:
    """A kink seen from above: E_l along +x to the crossing at the origin, a loop above it, and the
    end leaving the crossing ``angle`` rad below the upper strand's line, ``end`` m long."""
    d = np.array([np.cos(angle), -np.sin(angle)])
    loop = [(0.1, 0.0), (0.14, 0.06), (0.05, 0.1), tuple(-0.06 * d + [0.0, 0.0])]
    line = np.array([(-0.1, 0.0), (0.0, 0.0), *loop, (0.0, 0.0), tuple(end * d)])
    lengths = np.linalg.norm(np.diff(line, axis=0), axis=1)
    arcs = np.concatenate([[0.0], np.cumsum(lengths)])
    return Observation(KINK, (), line, (float(arcs[1]), float(arcs[-2])), np.zeros(len(line)))


def first_step(state: State = KINK) -> Step:
    """The first step of the one-hand ravel of ``state`` with E_l clamped."""
    result = solve(Problem(state, resolve_state("E_l-E_r"), Setting(("UO_IV",), fixed=("left",), one_hand=True)))
    return result.plans[0].steps[0]


def test_the_crossing_angle_is_read_from_the_view() -> None:
    obs = kink_view(SHALLOW)
    angle = obs.crossing_angle(obs.passage_arcs[1], obs.passage_arcs[0], PARAMS.square_reach)
    assert angle == pytest.approx(30, abs=1)


def test_squaring_up_moves_the_ends_piece_past_square_across_the_other_strand() -> None:
    obs = kink_view(SHALLOW)
    s0, other = obs.passage_arcs[1], obs.passage_arcs[0]
    move = square_up(obs, s0, other, 1.0, PARAMS)
    crossing, held = obs.point(s0), obs.point(move.at)
    assert move.at == pytest.approx(s0 + PARAMS.near)
    along = np.array([1.0, 0.0])  # the upper strand's direction
    assert abs(move.path[0] @ np.array([0.0, 1.0])) < 1e-9  # moved along the other strand only
    before, after = (held - crossing) @ along, (held + move.path[0] - crossing) @ along
    assert after == pytest.approx((1 - PARAMS.square_share) * before)  # past square, by half as much


@pytest.mark.parametrize(
    ("angle", "done", "stale", "squared"),
    [(30, 0, False, False), (30, 3, False, True), (80, 3, False, False), (30, 3, True, False)],
)
def test_a_kink_is_pulled_or_squared_up_and_nothing_else(angle: float, done: int, stale: bool, squared: bool) -> None:
    """A kink has one move at a time (nothing for foresight to choose): the pull from behind
    the crossing, or, once pulls have made the crossing shallow and the view is fresh, the squaring-up."""
    obs = kink_view(np.radians(angle))
    technique = UncrossEnd(Context(PARAMS, resolve_state("E_l-E_r"), None, lambda _: None))
    moves = technique.candidates(first_step(), KINK, obs, Attempt(done, stale=stale))
    assert len(moves) == 1
    (move,) = moves
    if squared:
        assert move.at > obs.passage_arcs[1]  # held on the end's piece, past the crossing
    else:
        assert move.at < obs.passage_arcs[1] and move.length == pytest.approx(PARAMS.kink_pull)


@pytest.mark.parametrize("end", [0.3, 0.01])
def test_a_kinks_pull_is_kink_pull_long_or_just_what_draws_the_tip_out(end: float) -> None:
    """A kink's pull is ``kink_pull`` long (4 cm here), but no longer than what brings the tip
    back to where the rope is held, ``near`` behind the crossing."""
    params = replace(PARAMS, kink_pull=0.04)
    obs = kink_view(np.radians(80), end)
    technique = UncrossEnd(Context(params, resolve_state("E_l-E_r"), None, lambda _: None))
    (move,) = technique.candidates(first_step(), KINK, obs, Attempt(1))
    assert move.length == pytest.approx(0.04 if end == 0.3 else end + params.near)


def test_a_kinks_pull_is_turned_half_way_out_of_its_loop() -> None:
    """Pulled back along the rope at the hold, the hand would push the loop ahead of it together
    (it buckles into a new kink); the pull is turned ``kink_open`` of the way to straight out of
    the loop, away from its middle, and it still draws the end's piece back towards the hold."""
    obs = kink_view(np.radians(80))
    technique = UncrossEnd(Context(PARAMS, resolve_state("E_l-E_r"), None, lambda _: None))
    (move,) = technique.candidates(first_step(), KINK, obs, Attempt(1))
    s0, other = obs.passage_arcs[1], obs.passage_arcs[0]
    held = obs.point(move.at)
    way = move.path[0] / np.linalg.norm(move.path[0])
    back = -obs.tangent(move.at, PARAMS.tangent_reach)
    out = held - obs.line[(obs.arc > other) & (obs.arc < s0)].mean(axis=0)
    out /= np.linalg.norm(out)
    assert way @ out > back @ out  # further out of the loop than straight back
    assert way @ back > 0.0  # and still back along the rope
    straight = replace(PARAMS, kink_open=0.0)
    (pulled,) = UncrossEnd(Context(straight, resolve_state("E_l-E_r"), None, lambda _: None)).candidates(
        first_step(), KINK, obs, Attempt(1)
    )
    assert pulled.path[0] / np.linalg.norm(pulled.path[0]) == pytest.approx(back, abs=1e-6)


@pytest.mark.parametrize(("points", "long"), [(33, False), (40, True)])
def test_a_down_end_is_pulled_pull_most_unless_it_trails_long_end(points: int, long: bool) -> None:
    """An end whose crossing is not its own loop's (the overhand's last passage, ``3l-``) is
    pulled ``pull_most`` at a time while it is short; one that trails more than ``long_end``
    behind its crossing is pulled ``long_pull``."""
    knot = resolve_state("overhand")
    step = first_step(knot)
    assert step.end == "right" and knot.passages[-1].part == "l"
    line = np.array([(0.02 * k, 0.03 * (k % 2)) for k in range(points)])
    arcs = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    obs = Observation(knot, (), line, tuple(float(a) for a in arcs[4:34:5]), np.zeros(len(line)))
    assert (obs.length - obs.passage_arcs[-1] > PARAMS.long_end) == long
    technique = UncrossEnd(Context(PARAMS, resolve_state("E_l-E_r"), None, lambda _: None))
    (move,) = technique.candidates(step, knot, obs, Attempt(1, stale=True))
    assert len({PARAMS.pull_most, PARAMS.long_pull, PARAMS.kink_pull}) == 3
    assert move.length == pytest.approx(PARAMS.long_pull if long else PARAMS.pull_most)


def test_a_down_ends_pull_is_turned_off_rope_that_lies_beside_its_way() -> None:
    """The end comes in along +x to its crossing at the origin (the other strand along y) and goes
    on along +x; another strand's bend lies 5 mm beside the way back, 6 cm behind the crossing.
    Pulled straight back, the drawn piece would be laid against it; the pull is turned by the
    least of its steps that keeps ``pull_clear`` from it, away from it (to +y)."""
    corners = [(0.0, 0.15), (0.0, -0.1), (-0.06, -0.1), (-0.06, -0.005), (-0.15, -0.05), (-0.3, -0.05),
               (-0.3, 0.0), (0.0, 0.0), (0.3, 0.0)]  # fmt: skip
    line = resample(np.array(corners), 3000)
    arcs = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    other, s0 = 0.15, float(arcs[-1]) - 0.3
    obs = Observation(KINK, (), line, (other, s0), np.zeros(len(line)))
    length, hold = PARAMS.kink_pull, s0 - PARAMS.near
    way = pull_way(obs, s0, hold, other, 1.0, length, PARAMS)
    assert np.degrees(np.arctan2(way[1], -way[0])) == pytest.approx(np.degrees(PARAMS.pull_turn) / PARAMS.pull_turns)
    bend = np.array([-0.06, -0.005])
    chord = obs.point(hold) + length * np.array([-1.0, 0.0])  # where straight back would lay it
    assert _off_line(chord, bend) < PARAMS.pull_clear
    assert _off_line(obs.point(hold) + length * way, bend) >= PARAMS.pull_clear


def _off_line(through: np.ndarray, point: np.ndarray) -> float:
    """Distance (m) of ``point`` from the line through the origin and ``through``."""
    d = through / np.linalg.norm(through)
    return float(abs(d[0] * point[1] - d[1] * point[0]))


UP_KINK = resolve_state("1l+ 1u+")  # the same drawing with E_l's strand underneath: the end on top


def up_kink_view(end: float = 0.3) -> Observation:
    """``kink_view``'s drawing (the end 80 degrees below the strand, its own rope coming in from
    above on the left, the loop to the right), read with the end on top, densely traced as the eye
    traces a rope."""
    sparse = kink_view(np.radians(80.0), end)
    line = resample(sparse.line, 400)
    return Observation(UP_KINK, (), line, sparse.passage_arcs, np.zeros(len(line)))


SWUNG = replace(PARAMS, long_up_end=1.0)  # every up-end here swung, however long


def test_a_long_up_end_is_pulled_back_through_its_crossing_from_behind() -> None:
    """An up-end longer than ``long_up_end`` has no face to be laid in: it is held just behind
    its crossing and pulled back along its own path, as a down-end is (``kink_pull`` at a time:
    this end leaves a loop of its own crossing)."""
    obs = up_kink_view()
    assert obs.length - obs.passage_arcs[1] > PARAMS.long_up_end
    technique = UncrossEnd(Context(PARAMS, resolve_state("E_l-E_r"), None, lambda _: None))
    move = technique.next_move(first_step(UP_KINK), UP_KINK, obs, Attempt(1))
    assert obs.passage_arcs[1] - move.at == pytest.approx(PARAMS.near)
    assert not move.whole and move.lift == 0.0 and move.length == pytest.approx(PARAMS.kink_pull)


def test_an_up_end_is_held_at_its_tip_and_swung_over_the_other_strand_clear_of_its_loop() -> None:
    """The end trails 0.3 m behind its crossing: carried back along itself it would be laid across
    its own loop. Swung about the crossing it goes over the other strand's free arm (E_l's, to the
    left) and is laid between that arm and its own rope, outside the loop, well clear of both."""
    obs = up_kink_view()
    camera = Camera(np.array([0.0, 0.0, 0.6]), 54.0, 800, 800)
    technique = UncrossEnd(Context(SWUNG, resolve_state("E_l-E_r"), camera, lambda _: None))
    step = first_step(UP_KINK)
    move = technique.next_move(step, UP_KINK, obs, Attempt(0))
    assert obs.length - move.at == pytest.approx(PARAMS.tip_hold)
    centre = obs.point(obs.passage_arcs[1])  # the crossing, at the origin
    held = obs.point(move.at) - centre
    way = np.array([held + q for q in move.path])
    angles = np.degrees(np.arctan2(way[:, 1], way[:, 0])) % 360
    assert np.all(np.diff(angles) < 0)  # clockwise: under the crossing's line, over E_l's arm (180 degrees)
    margin = np.degrees(PARAMS.swing_margin)
    assert 100 + margin <= angles[-1] <= 180 - margin  # between E_l's arm and the end's own rope
    radii = np.linalg.norm(way, axis=1)
    assert radii == pytest.approx(radii[0]) and radii[0] <= np.linalg.norm(held)  # about the crossing, in view
    assert np.all(np.abs(way + centre) <= camera.half_view - PARAMS.view_margin)
    assert move.lift == PARAMS.up_end_lift and move.whole


@pytest.mark.parametrize(("end", "carried"), [(0.3, False), (0.03, True)])
def test_only_a_short_up_end_is_offered_its_carry_back_beside_its_swing(end: float, carried: bool) -> None:
    """A swing that meets no rope is the own move. Carried back along itself, the end pushes its
    length of rope into its own: from ends of 10-11 cm that curled into a kink the model did not
    foresee, so the carry is a candidate only for an end shorter than ``short_up_end``."""
    obs = up_kink_view(end)
    camera = Camera(np.array([0.0, 0.0, 0.6]), 54.0, 800, 800)
    technique = UncrossEnd(Context(SWUNG, resolve_state("E_l-E_r"), camera, lambda _: None))
    moves = technique.candidates(first_step(UP_KINK), UP_KINK, obs, Attempt(0))
    assert moves[0].pivot is not None  # the swing first
    assert any(m.whole and m.pivot is None for m in moves) == carried


def test_a_swung_end_is_turned_with_the_swing_on_every_leg() -> None:
    """The hand keeps the held piece along the end as it swings (``Move.pivot``): on each leg it
    turns by the change of its bearing from the crossing; a move with a heading turns on the last
    leg only."""
    obs = up_kink_view()
    camera = Camera(np.array([0.0, 0.0, 0.6]), 54.0, 800, 800)
    technique = UncrossEnd(Context(SWUNG, resolve_state("E_l-E_r"), camera, lambda _: None))
    move = technique.next_move(first_step(UP_KINK), UP_KINK, obs, Attempt(0))
    centre, held = obs.point(obs.passage_arcs[1]), obs.point(move.at)
    turns = move.leg_turns(held, obs.tangent(move.at))
    way = [held - centre, *(held + q - centre for q in move.path)]
    bearings = np.unwrap([np.arctan2(v[1], v[0]) for v in way])
    assert np.sum(turns) == pytest.approx(bearings[-1] - bearings[0])
    assert all(t < 0 for t in turns[1:])  # clockwise, like the swing
    headed = replace(move, pivot=None, heading=np.array([0.0, 1.0]))
    assert headed.leg_turns(held, np.array([1.0, 0.0])) == [0.0] * (len(move.path) - 1) + [pytest.approx(np.pi / 2)]
