"""The eye on camera frames recorded while the hand ravelled library knots
(``benchmarks/eye_frames.py``): views the plain eye cannot read, read by checking the states
a runner expects, and a view no image can decide, which stays unsure."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

pytest.importorskip("mujoco")
pytest.importorskip("cv2")

from knotasp.sim import eye  # noqa: E402
from knotasp.sim.hypotheses import neighbours, read_with_candidates, readings, stems, tees  # noqa: E402
from knotasp.sim.truth import true_state  # noqa: E402
from knotasp.sim.world import RopeWorld, WorldParams, load_frame, recording  # noqa: E402

from knotasp.drawing import draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State, parse_state  # noqa: E402

pytestmark = pytest.mark.sim

DATA = Path(__file__).parent / "data"


def frame(name: str) -> tuple[np.ndarray, np.ndarray, eye.Camera, State, State]:
    """A recorded frame: images, camera, true state and the state the runner knew before it."""
    rgb, depth, camera, true = load_frame(DATA / name)
    with np.load(DATA / name) as saved:
        previous = parse_state(str(saved["previous"]))
    return rgb, depth, camera, parse_state(true), previous


def rope_length(name: str) -> float:
    """The length of the rope a recorded frame shows (the rig knows its rope), from its vertices."""
    with np.load(DATA / name) as saved:
        return float(np.linalg.norm(np.diff(saved["vertices"], axis=0), axis=1).sum())


def expected(previous: State) -> list[State]:
    """What a runner expects after a move from ``previous``: it, or one move on."""
    return [previous, *neighbours(previous)]


# A rope end that the last move left lying against a strand (a T in the skeleton: three
# branches) in a figure-eight, a right overhand and the kink that ends an overhand ravel.
# The plain eye is unsure of each; one story of the T gives a state the runner expects.
HARD = ["figure-eight-s1-0030.npz", "overhand-right-s0-0008.npz", "overhand-s1-0014.npz"]


@pytest.mark.parametrize("name", HARD)
def test_a_rope_end_against_a_strand_is_read_by_checking_the_expected_states(name: str) -> None:
    rgb, depth, camera, truth, previous = frame(name)
    seen = read_with_candidates(rgb, depth, camera, expected(previous))
    assert seen.state is not None, seen.ambiguous
    assert seen.state.relabelled() == truth.relabelled()


@pytest.mark.parametrize("name", HARD)
def test_the_runner_observes_such_a_view_with_the_line_to_grasp_on(name: str) -> None:
    from knotasp.runners.observe import observe

    rgb, depth, camera, truth, previous = frame(name)
    plain = observe(rgb, depth, camera)
    assert plain.state is None or plain.touching  # without candidates: unsure, or a guess flagged as one
    seen = observe(rgb, depth, camera, expected(previous), rope_length(name))
    assert seen.state is not None and seen.state.relabelled() == truth.relabelled()
    assert seen.touching  # inferred, not seen: it may decide a step only as the plan's prediction
    assert len(seen.passage_arcs) == len(seen.state) and seen.length > 0.5  # a line to grasp on


def test_two_crossings_in_one_junction_are_refused() -> None:
    """A granny ravel (seed 1) pulled two crossings into one skeleton junction, where rope lies on
    rope at two places, one of them too big for one crossing: the eye refuses the junction
    (``split_two_in_one``) rather than read one crossing there, and so does the runner's reader."""
    rgb, depth, camera, truth, previous = frame("granny-s1-0043.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.TWO_IN_ONE
    seen = read_with_candidates(rgb, depth, camera, expected(previous), previous)
    assert seen.state is None or seen.state.relabelled() == truth.relabelled()


def test_a_curl_beside_close_crossings_is_not_walked_through() -> None:
    """A figure-eight ravel left a small curl and three crossings so close together that the
    plain eye once walked straight through them (two crossings read, five true): a bridge of two
    pixels between two of their branch points was taken for a pinhole, as at the shallow crossing
    of ``test_a_bridge_of_two_pixels_joins_the_two_branch_points_of_a_shallow_crossing``. Kept,
    it leaves a rope end against the curl's junction, three branches, and the eye is unsure; the
    runner's reader does not read the two-crossing state either."""
    rgb, depth, camera, truth, previous = frame("figure-eight-s0-0026.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.THREE_BRANCH
    seen = read_with_candidates(rgb, depth, camera, expected(previous), previous)
    assert seen.state is None or seen.state.relabelled() == truth.relabelled()


def test_an_inferred_reading_that_leaves_a_strand_out_is_refused() -> None:
    """The first swing of a fig7 ravel laid the end along a strand for 11 cm, touching it: the
    skeleton made the two strands one, and a story of the T where the end met the strand read
    the plan's next state, two crossings, where three are true. That walk left 16 cm of the rope
    out, far more than a tip slid under a strand, so the runner's eye is unsure."""
    from knotasp.runners.observe import UNSEEN_INFERRED, observe

    name = "fig7-s3-0064.npz"
    rgb, depth, camera, truth, previous = frame(name)
    told = read_with_candidates(rgb, depth, camera, expected(previous), previous).state
    assert told is not None and told.size < truth.size  # what the rule is for
    seen = observe(rgb, depth, camera, expected(previous), rope_length(name), previous)
    assert seen.state is None and "left rope out" in seen.ambiguous[-1]
    assert rope_length(name) - observe(rgb, depth, camera, expected(previous)).length > UNSEEN_INFERRED


def test_a_junction_whose_every_branch_is_lifted_is_no_touch() -> None:
    """A swing in a fig7 ravel laid the end's tip beside a crossing, on the strand next to it:
    two crossings and the tip in one junction of four branches. Each strand lies on the other
    somewhere inside it, so every branch is a rope higher than the table, level with the others:
    compared with the lowest branch it looked like strands touching, and the walk read the kink
    ``1l- 1u-`` for three crossings. Compared with the rope lying on the table, it is no touch."""
    name = "fig7-s6-0050.npz"
    rgb, depth, camera, truth, previous = frame(name)
    seen = eye.rope_graph(rgb, depth, camera)
    lifted = [j for j in range(len(seen.graph.junctions)) if len(seen.graph.ports(j)) == 4]
    lowest = [min(eye.port_height(seen.view, seen.graph, p) for p in seen.graph.ports(j)) for j in lifted]
    assert max(lowest) - eye.lying_top(seen.graph, seen.view) > eye.MIN_HEIGHT_GAP  # what the rule is for
    read = eye.perceive(rgb, depth, camera).state
    assert read is None or read.relabelled() == truth.relabelled()


def test_an_end_laid_along_a_strand_past_its_crossing_is_not_misread() -> None:
    """The first swing of a fig7 ravel laid the end across a strand and on along it, touching,
    for about a centimetre (two parallel skeleton strands between a crossing and a touch). The
    two leave the touch in one direction, so the order of their directions round it is noise,
    and the plain eye paired the touch the wrong way round until session 34; the places where
    the branches lie tell which is on which side."""
    rgb, depth, camera, truth, _ = frame("fig7-s8-0009.npz")
    read = eye.perceive(rgb, depth, camera).state
    assert read is None or read.relabelled() == truth.relabelled()


def test_an_end_lying_across_the_clamped_end_does_not_start_the_walk() -> None:
    """Figure-eight trial seed 83 (session 34): the right end's tip lies across the clamped end,
    just past the clamp. The skeleton makes a Y there, whose straightest pair is the clamped
    strand and the tip; freed as a tip against a strand, the third branch (the tail) ended 0.7
    rope widths from the clamp's marker, pointing into it, and the walk read the state from E_r.
    The clamped end's own tip lies 0.35 rope widths from the marker (median of 707 frames) but up
    to 1.8, so the gaps do not tell the two apart; with a loose stub at the clamp's junction the
    view does not say which branch is clamped, and the eye is unsure."""
    rgb, depth, camera, truth, previous = frame("figure-eight-s83-0009.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.THREE_BRANCH
    seen = read_with_candidates(rgb, depth, camera, expected(previous), previous)
    assert seen.state is None or seen.state.relabelled() == truth.relabelled()


@pytest.mark.xfail(strict=True, reason="a crossing just past a stretch of strands side by side is misread")
@pytest.mark.parametrize("name", ["overhand-s80-0011.npz", "figure-eight-s101-0024.npz"])
def test_a_crossing_just_past_strands_side_by_side_is_not_misread(name: str) -> None:
    """Overhand trial seed 80 (session 34): two strands lie side by side for 5 cm and cross 2.5 to
    4 rope widths past the junction where they part; the skeleton made one junction of the whole
    stretch, and the crossing is read at its middle, where the strands' heights give the wrong
    sign. Later frames of the run then confirmed the wrong state.  Figure-eight trial seed 101
    (session 37): one strand climbs the other along 2 cm side by side and stands highest 2 rope
    widths past the four-branch junction where they part; at the junction the rope top is 1.71
    lying ropes, under ``CROSSING_TOP``, and the junction is read as a touch."""
    rgb, depth, camera, truth, _ = frame(name)
    read = eye.perceive(rgb, depth, camera).state
    assert read is None or read.relabelled() == truth.relabelled()


@pytest.mark.xfail(strict=True, reason="a crossing of two is lost, and the view read as one kink")
def test_two_crossings_are_not_read_as_one_kink() -> None:
    """Double-overhand trial seed 1, a frame recorded on f6014d9 (session 43): right after a clear
    view of the true ``1u- 2l- 2u- 1l-`` the runner reads the kink ``1l- 1u-``, one of its
    expected states (a wrong reading; four more in the twelve ravels, docs/runner.md)."""
    from knotasp.runners.observe import observe

    name = "double-overhand-s1-0039.npz"
    rgb, depth, camera, truth, previous = frame(name)
    seen = observe(rgb, depth, camera, expected(previous), rope_length(name), previous).state
    assert seen is None or seen.relabelled() == truth.relabelled()


def test_the_runner_refuses_the_straight_rope_where_rope_lies_on_rope() -> None:
    """The last kink of overhand trial seed 117 (session 39): its strand crosses just past a band
    of two strands side by side, and the plain eye reads a touch, the straight rope (the trial
    ended "goal reached" on the true kink ``1u+ 1l+``).  The upper strand stands 2.5 lying ropes
    high there, and the runner's reading, which asks the straight rope to lie on itself nowhere
    but at its tips, is unsure."""
    from knotasp.runners.observe import observe

    name = "overhand-s117-0087.npz"
    rgb, depth, camera, truth, previous = frame(name)
    plain = eye.perceive(rgb, depth, camera).state
    assert plain is not None and plain.relabelled() != truth.relabelled()  # the plain eye's misreading
    seen = observe(rgb, depth, camera, expected(previous), rope_length(name), previous)
    assert seen.state is None and "rope lies on rope" in seen.ambiguous[-1]


def test_a_tip_just_under_a_strand_cannot_be_decided_and_stays_unsure() -> None:
    # The right end's tip is tucked under a strand (the strand lifted 3 mm over it). Whether
    # its last vertex is past the strand's centre line (a crossing: the true state) or short
    # of it (no crossing) is hidden under the strand: both stories explain the image, both
    # states are expected, and the eye says so rather than guess.
    rgb, depth, camera, truth, previous = frame("overhand-right-s0-0007.npz")
    found = readings(rgb, depth, camera)
    assert truth.relabelled() in found.states and len(found.states) == 2
    seen = read_with_candidates(rgb, depth, camera, expected(previous))
    assert seen.state is None
    assert seen.unsure.kind == eye.THREE_BRANCH
    assert np.hypot(*(np.array(seen.unsure.where) - (-0.042, 0.018))) < 0.01
    # With only one of the two stories expected, that one is taken.
    alone = read_with_candidates(rgb, depth, camera, [previous])
    assert alone.state is not None and alone.state.relabelled() == truth.relabelled()


def test_a_tip_whose_stub_shows_beyond_the_strand_is_not_read_as_touching_it() -> None:
    # The last kink of an overhand ravel, 1u- 1l-: the right end has gone under the strand
    # and 1.5 cm of it shows on the far side, too short for the skeleton, which sees a T. The
    # story "the end touches the strand" would make it the straight rope, which the runner
    # expects one move on: rope beyond the strand refutes it. The crossing's branches lie at one
    # height, but along the strand's line through it rope lies on rope on both sides, along
    # the end's it does not: the end has gone under, the state is unchanged.
    rgb, depth, camera, truth, previous = frame("overhand-s1-0071.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.THREE_BRANCH
    seen = eye.rope_graph(rgb, depth, camera)
    (tee,) = tees(seen.graph)
    assert any(eye.tip_beyond(seen.view, seen.graph, tee, stem) for stem in stems(seen.graph, tee, seen.view))
    assert parse_state("E_l-E_r").relabelled() not in readings(rgb, depth, camera).states
    assert read_with_candidates(rgb, depth, camera, expected(previous)).state.relabelled() == truth.relabelled()


def test_a_free_end_beside_the_clamp_is_told_from_the_clamped_end_by_which_runs_into_it() -> None:
    # The start of a figure-eight trial (seed 3): the right end has come to rest beside the
    # clamp, its tip as near the clamp's marker as the clamped end's, whose skeleton stops short
    # of the marker. The clamped end runs on into the clamp; the free one points away from it.
    rgb, depth, camera, truth, _ = frame("figure-eight-s3-start.npz")
    seen = eye.rope_graph(rgb, depth, camera)
    graph, clamp, width = seen.graph, seen.clamp, seen.view.width
    ends = graph.ports(None)
    gaps = eye.clamp_gaps(graph, ends, clamp)
    assert abs(gaps[0] - gaps[1]) < width  # nearness alone cannot tell them apart
    into = [port for port in ends if eye.leads_into_clamp(graph, port, clamp, width)]
    assert len(into) == 1 and eye.left_end(graph, clamp, width) == into[0]
    read = eye.perceive(rgb, depth, camera)
    assert read.state is not None and read.state.relabelled() == truth.relabelled()


def test_the_eye_says_what_and_where_it_is_unsure_of() -> None:
    rgb, depth, camera, _, _ = frame("overhand-s1-0014.npz")
    seen = eye.perceive(rgb, depth, camera)
    assert seen.unsure is not None and seen.unsure.kind == eye.THREE_BRANCH
    x, y = seen.unsure.where
    assert "near (" in seen.ambiguous[0] and f"{x:.3f}" in seen.ambiguous[0]


def test_the_world_records_every_look_with_its_true_state(tmp_path: Path) -> None:
    world = RopeWorld()
    world.lay(draw_curve(resolve_state("overhand")))
    with recording(tmp_path, prefix="look-") as recorder:
        rgb, depth = world.render()
    world.render()  # not recorded: the block has ended
    assert recorder.count == 1 and [p.name for p in tmp_path.iterdir()] == ["look-0000.npz"]
    saved_rgb, saved_depth, camera, true = load_frame(tmp_path / "look-0000.npz")
    assert np.array_equal(saved_rgb, rgb) and np.array_equal(saved_depth, depth)
    assert np.allclose(camera.position, world.camera.position)
    assert parse_state(true) == true_state(world.vertices())
    world.close()


def test_camera_noise_is_seeded_and_of_the_size_asked() -> None:
    params = WorldParams(pixel_noise=2.0, depth_noise=0.001, noise_seed=7)
    images = []
    for _ in range(2):
        world = RopeWorld(params)
        images.append(world.render())
        world.close()
    (rgb, depth), (rgb_again, depth_again) = images
    assert np.array_equal(rgb, rgb_again) and np.array_equal(depth, depth_again)
    clean = RopeWorld()
    _, depth_clean = clean.render()
    clean.close()
    table = slice(0, 100)  # a corner of the view with no rope in it
    assert np.std(depth[table, table] - depth_clean[table, table]) == pytest.approx(0.001, rel=0.05)


# Rope lying side by side with rope, touching, in the last kink of two ravels:
# - overhand-right-s2-0048 (1u+ 1l+): out of its crossing the two strands run side by side for
#   8 cm, and the skeleton makes them one strand between two Y junctions. Read as one junction
#   of the whole shared stretch, the strands cross along it if each leaves on the other side
#   from the one it came in on; which lies on top is measured at the end where they cross, not
#   8 cm away. The loop between the same two junctions is one rope broad: merged into a
#   junction instead, it gave the mirror kink.
# - overhand-s0-0046 (1u- 1l-): the tip curled back and laid along its own rope for a third of
#   a circle. The skeleton runs in the groove between the two, lower than a rope's top, so the
#   strand did not look level across the T; with the groove told by the rope's breadth, the tip
#   touching the strand is a story, and the only one that explains the view.
SIDE_BY_SIDE = ["overhand-right-s2-0048.npz", "overhand-s0-0046.npz"]


@pytest.mark.parametrize("name", SIDE_BY_SIDE)
def test_strands_side_by_side_are_read_by_the_sides_they_leave_on_and_the_groove_between(name: str) -> None:
    rgb, depth, camera, truth, previous = frame(name)
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.THREE_BRANCH
    assert readings(rgb, depth, camera).states == {truth.relabelled()}
    seen = read_with_candidates(rgb, depth, camera, expected(previous))
    assert seen.state is not None and seen.state.relabelled() == truth.relabelled()


def test_a_crossing_of_two_lifted_strands_is_read_along_their_lines_through_it(monkeypatch) -> None:
    # A figure-eight trial (seed 83, camera noise): in the knot's core each strand of a crossing
    # lies on other rope just beside it, so its branches stand as high as each other. Along each
    # strand's line through the centre, the upper one still lies on the lower on both sides,
    # the lower has come out from under it: that tells them apart, as the simulator has them.
    rgb, depth, camera, truth, _ = frame("figure-eight-s83-0018.npz")
    read = eye.perceive(rgb, depth, camera)
    assert read.state is not None and read.state.relabelled() == truth.relabelled()
    monkeypatch.setattr(eye, "upper_by_lines", lambda *_: None)  # the branches' heights alone
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.FLAT


def test_a_bridge_of_two_pixels_joins_the_two_branch_points_of_a_shallow_crossing() -> None:
    # The last kink of an overhand-right trial (seed 104) lies by the clamp, its strands meeting at
    # a shallow angle: the skeleton has two branch points a centimetre apart, joined by a bridge
    # of two pixels that touches both at one extremity and one at the other. Taken as a loop of
    # one junction back to itself, the bridge was pruned as a pinhole, the crossing dissolved,
    # and the kink read as the straight rope.
    rgb, depth, camera, truth, _ = frame("overhand-right-s104-0033.npz")
    read = eye.perceive(rgb, depth, camera)
    assert read.state is not None and read.state.relabelled() == truth.relabelled()


def test_a_short_strand_touching_two_junctions_gets_both() -> None:
    labels = np.zeros((5, 8), dtype=np.int32)
    labels[:, :3], labels[:, 5:] = 1, 2  # junctions 0 and 1, two pixels apart
    assert eye._strand_ends(labels, np.array([[2, 3], [2, 4]])) == (0, 1)
    labels[:, 5:] = 0
    labels[3:, 4:] = 2  # the first pixel touches both, the last only junction 0
    assert sorted(eye._strand_ends(labels, np.array([[2, 3], [1, 3]]))) == [0, 1]
    assert eye._strand_ends(labels, np.array([[0, 7]])) == (None, None)


def test_a_kink_pulled_flat_is_read_as_the_state_it_was_last_seen_in() -> None:
    # The last kink of a figure-eight ravel (1u+ 1l+) pulled tight: beside the crossing its two
    # strands lie 0.1 mm apart in depth, so the plain eye cannot say which is on top. Read either
    # way round, one reading is the state the runner last saw, and it confirms that nothing changed.
    rgb, depth, camera, truth, previous = frame("figure-eight-s1-0056.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.FLAT
    seen = read_with_candidates(rgb, depth, camera, expected(previous), previous)
    assert seen.state is not None and seen.state.relabelled() == truth.relabelled()
    # Not knowing the state last seen, the eye takes no flat reading (see the next test).
    assert read_with_candidates(rgb, depth, camera, expected(previous)).state is None


def test_a_shallow_crossing_is_read_as_a_crossing_by_checking_the_expected_states() -> None:
    # Figure-eight trial seed 1 (session 30): the last kink's strands meet nearly in line, and
    # over no reach do their branches pair straighter one way than the other, nor does the
    # depth pair them. Its strands must alternate round it, as a crossing's do; read so, one
    # expected state explains the view, the kink it is.
    rgb, depth, camera, truth, previous = frame("figure-eight-s1-0045.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.SHALLOW
    seen = read_with_candidates(rgb, depth, camera, expected(previous), previous)
    assert seen.state is not None and seen.state.relabelled() == truth.relabelled()


def test_strands_pressed_together_where_no_rope_lies_on_rope_touch() -> None:
    # The saved last kink of overhand-right trial seed 78 (session 33), pulled into a new loop.
    # Two strands pressed side by side make a four-branch junction whose rope top stays below
    # two ropes high, with no rope on rope by its centre: they touch. Read as a crossing, the
    # view was the new kink `1u+ 2u- 2l- 1l+`, wrong.
    rgb, depth, camera, truth, _ = frame("overhand-right-s78-0035.npz")
    seen = eye.rope_graph(rgb, depth, camera)
    view, graph = seen.view, seen.graph
    four = [j for j in range(len(graph.junctions)) if len(graph.ports(j)) == 4]
    lying = eye.lying_top(graph, view)
    assert any(not eye.only_touching(view, graph, j) and not eye.rope_on_rope(view, graph, j, lying) for j in four)
    read = eye.perceive(rgb, depth, camera)
    assert read.state is not None and read.state.relabelled() == truth.relabelled()


def test_two_strands_pressed_side_by_side_along_a_stretch_touch_and_keep_their_sides() -> None:
    # Overhand-right trial seed 1 (session 33), the last kink: out of its crossing the loop's two
    # sides lie pressed together for 5 cm, and the skeleton draws them as one strand between two
    # three-branch junctions (the eye was unsure there). Never two ropes high along it, the band
    # is a touch; each strand leaves it on the side it came in on. (Where strands cross along a
    # band, test frame overhand-right-s2-0048 above, the rope top reaches two ropes: no touch.)
    rgb, depth, camera, truth, _ = frame("overhand-right-s1-0015.npz")
    graph = eye.rope_graph(rgb, depth, camera).graph
    assert sum(junction.band is not None for junction in graph.junctions) == 1
    assert all(len(graph.ports(j)) != 3 for j in range(len(graph.junctions)))
    read = eye.perceive(rgb, depth, camera)
    assert read.state is not None and read.state.relabelled() == truth.relabelled()


def test_a_loop_pressed_against_a_strand_along_a_long_junction_is_not_guessed() -> None:
    # The square's default ravel (session 34): the right half's pull left a kink whose loop lies
    # pressed against the clamped end's strand, a junction five rope widths long with two branches
    # at each end. The straighter pairing of a kiss joined branches from its two ends and read
    # the kink before the overhand, wrong; a loop pressed against a strand pairs them the other
    # way, and nothing in the view tells the two apart. (Since the skeleton keeps a bridge of two
    # pixels between two branch points there, the plain eye is unsure of a rope end against the
    # junction before it pairs the long junction's branches.)
    rgb, depth, camera, truth, previous = frame("square-default-0031.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind in (eye.TOUCHING, eye.THREE_BRANCH)
    assert read_with_candidates(rgb, depth, camera, expected(previous), previous).state is None


def test_a_flat_crossing_never_says_what_changed() -> None:
    # Figure-eight trial seed 0: the plain eye misread an earlier frame (eight crossings, true
    # six), and here a crossing is flat. Two strands pressed side by side elsewhere, where no rope
    # lies on rope, touch (until session 33 they were a second flat crossing, and read either way
    # round the view fitted a state one move on from the misread one). The one reading left is the
    # true state, which is no candidate: the eye, whose last state was another, stays unsure.
    rgb, depth, camera, truth, previous = frame("figure-eight-s0-0098.npz")
    assert eye.perceive(rgb, depth, camera).unsure.kind == eye.FLAT
    assert readings(rgb, depth, camera).states == {truth.relabelled()}
    assert read_with_candidates(rgb, depth, camera, expected(previous), previous).state is None


@pytest.mark.parametrize(
    "name",
    [
        "square-s40-0041.npz",  # the hand twisted two strands round each other where they run side by side
        "granny-s1-0040.npz",  # a loop hooked round a strand: two bends, each lying on the other once
    ],
)
def test_two_crossings_that_the_skeleton_makes_one_junction_are_read_as_two(name: str) -> None:
    # Read as one crossing, the square's view gave four crossings for six; the rope lies on rope
    # at two places in that junction, one crossing at each.
    rgb, depth, camera, truth, _ = frame(name)
    seen = eye.rope_graph(rgb, depth, camera)
    graph, forced = eye.split_two_in_one(seen.view, seen.graph)
    assert len(graph.junctions) == len(seen.graph.junctions) + 1 and len(forced) == 2
    read = eye.perceive(rgb, depth, camera).state
    assert read is not None and read.relabelled() == truth.relabelled()
