"""The rope world and the eye: laid states hold, the camera reads them, and it says so
when it cannot. Runs in well under three minutes on two cores."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

pytest.importorskip("mujoco")
pytest.importorskip("cv2")

from knotasp.sim.eye import perceive  # noqa: E402
from knotasp.sim.scene import scene_report  # noqa: E402
from knotasp.sim.truth import passage_arcs, true_state  # noqa: E402
from knotasp.sim.world import Camera, RopeWorld, WorldParams, chord_walk, sized_for  # noqa: E402

from knotasp.drawing import Crossing, Drawing, draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State  # noqa: E402
from knotasp.polyline import resample, self_crossings  # noqa: E402
from knotasp.random_states import random_curve_state  # noqa: E402

pytestmark = pytest.mark.sim


def random_state(seed: int):
    return random_curve_state(1 + seed % 8, np.random.default_rng(seed)).state


def seen_by_camera(world: RopeWorld):
    """What the eye reads from the world's camera now."""
    rgb, depth = world.render()
    return perceive(rgb, depth, world.camera)


@pytest.mark.parametrize("name", ["fig1", "overhand"])
def test_paper_scene(name: str, tmp_path) -> None:
    frame = tmp_path / "frame.png"
    report = scene_report(name, settle=2.0, frame_path=frame)
    assert report["requested"] == resolve_state(name).relabelled().ascii()
    assert report["true"] == report["requested"]
    assert report["perceived"] == report["true"]
    assert report["ambiguous"] == []
    assert frame.stat().st_size > 10_000


@pytest.mark.parametrize("seed", [1, 3, 5])
def test_random_scene(seed: int) -> None:
    report = scene_report(random_state(seed), settle=2.0)
    assert report["true"] == report["requested"]
    assert report["perceived"] == report["true"]


def test_camera_round_trip() -> None:
    camera = RopeWorld().camera
    xy = np.array([[0.1, -0.05], [-0.2, 0.15]])
    u, v = camera.to_pixel(xy, z=0.01).T
    back = camera.to_table(u, v, camera.position[2] - 0.01)
    assert np.allclose(back[:, :2], xy)
    assert np.allclose(back[:, 2], 0.01)


def test_true_state_reads_heights() -> None:
    state = resolve_state("fig7")
    drawing = draw_curve(state)
    lifted = np.column_stack([drawing.points, drawing.heights(0.006)])
    assert true_state(lifted) == state.relabelled()
    flipped = lifted.copy()
    flipped[:, 2] = 0.006 - flipped[:, 2]  # every crossing the other way up: part and sign change
    other = [f"{p.label}{'l' if p.upper else 'u'}{'-' if p.sign > 0 else '+'}" for p in state.relabelled()]
    assert true_state(flipped).ascii() == " ".join(other)


def test_passage_arcs_lie_where_the_rope_crosses_itself() -> None:
    """A rope that runs 2 m, up 1, back 1 and down 2 crosses itself once, 1 m and 5 m along it."""
    rope = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, -1.0, 0.0]])
    assert passage_arcs(rope) == pytest.approx((1.0, 5.0))
    assert passage_arcs(rope[:3]) == ()


def test_shallow_crossing_is_ambiguous() -> None:
    # Laid flat (no lift) and not settled, both strands meet at one height.
    world = RopeWorld(WorldParams(lift=0.0))
    world.lay(draw_curve(resolve_state("overhand")))
    seen = seen_by_camera(world)
    assert seen.state is None
    assert any("depth difference" in why for why in seen.ambiguous), seen.ambiguous


def test_occluded_rope_is_ambiguous() -> None:
    drawing = draw_curve(resolve_state("overhand"))
    x, y = drawing.crossings[1].position
    box = (
        f'<geom type="box" size="0.03 0.03 0.005" pos="{x} {y} 0.1" rgba="0.5 0.5 0.5 1" contype="0" conaffinity="0"/>'
    )
    world = RopeWorld(bodies=(box,))
    world.lay(drawing, settle=0.5)
    seen = seen_by_camera(world)
    assert seen.state is None
    assert seen.ambiguous and "loose ends" in seen.ambiguous[0]


def test_cropped_view_is_ambiguous() -> None:
    world = RopeWorld(WorldParams(camera_fovy=8.0))
    world.lay(draw_curve(resolve_state("overhand")))
    seen = seen_by_camera(world)
    assert seen.state is None
    assert seen.ambiguous


def test_longer_rope_for_crowded_states() -> None:
    assert sized_for(5) == WorldParams()  # the paper's fig1 keeps the default rope
    lengths = [sized_for(n).length for n in range(5, 12)]
    assert lengths == sorted(lengths) and lengths[-1] == pytest.approx(1.43)
    for n in (6, 7, 8):
        p = sized_for(n)
        assert p.length / (p.vertices - 1) == pytest.approx(0.01)


def test_eye_fills_pinholes_and_drops_tiny_loops() -> None:
    from knotasp.sim import eye
    from skimage.morphology import skeletonize

    # A straight band 9 px wide with a 2x2 pinhole: one strand, two loose ends.
    rope = np.zeros((60, 200), bool)
    rope[25:34, 20:180] = True
    rope[29:31, 100:102] = False
    filled = eye.fill_pinholes(rope)
    assert filled[29:31, 100:102].all()
    graph = eye.prune(eye.skeleton_graph(skeletonize(filled), merge=4.5), spur=6.75, bridge=54.0)
    assert len(graph.strands) == 1 and graph.strands[0].ends == (None, None)
    # A real loop (a hole far bigger than the rope width) is kept.
    ring = np.zeros((200, 200), np.uint8)
    cv2 = pytest.importorskip("cv2")
    cv2.circle(ring, (100, 100), 60, 1, 9)
    assert not eye.fill_pinholes(ring > 0)[100, 100]


def test_rope_mostly_gone_is_ambiguous() -> None:
    # What a blown-up simulation leaves: the clamp and a stub of rope. No state is read from it.
    world = RopeWorld(WorldParams(length=0.1, vertices=11))
    world.lay(draw_curve(resolve_state("E_l-E_r"), length=0.1))
    seen = seen_by_camera(world)
    world.close()
    assert seen.state is None
    assert any("of rope in view" in why for why in seen.ambiguous), seen.ambiguous


# A 7-crossing state of the benchmark (random46, seed 0) whose laid rope used to blow up
# (QACC NaN): its strands started inside each other at the crossings.
CROWDED = "1u+ 2u- 3l- 4u- 5l- 6l+ 7u+ 2l- 3u- 4l- 1l+ 5u- 6u+ 7l+"


def self_penetration(world: RopeWorld) -> float:
    """Deepest overlap (m, >= 0) of two rope elements in the world's current contacts."""
    d = world.data
    depths = [-d.contact[i].dist for i in range(d.ncon) if d.contact[i].geom[0] < 0 and d.contact[i].geom[1] < 0]
    return max([0.0, *depths])


@pytest.mark.parametrize("name", ["overhand", "fig1", CROWDED])
def test_laid_rope_starts_clear_of_itself(name: str) -> None:
    state = resolve_state(name)
    params = sized_for(state.size)
    world = RopeWorld(params)
    world.lay(draw_curve(state, length=params.length))
    v = world.vertices()
    assert true_state(v) == state.relabelled()
    # Every edge its rest length (no snap at the first step) and no strand inside another:
    # each upper edge is lifted at both of its vertices, not only at the drawn crossing point.
    edges = np.linalg.norm(np.diff(v, axis=0), axis=1)
    assert np.allclose(edges, params.length / (params.vertices - 1), atol=1e-6)
    assert self_penetration(world) < 1e-4


def test_crowded_state_lays_stably_and_is_read() -> None:
    report = scene_report(CROWDED, settle=2.0)
    assert report["true"] == report["requested"]
    assert report["perceived"] == report["true"], report["ambiguous"]


def test_chord_walk_runs_straight_past_the_end_of_the_curve() -> None:
    # A quarter circle shorter than the rope: the rest of the rope goes on straight, it must
    # not step back onto the curve and lay the tail over itself (it once did).
    angle = np.linspace(0.0, np.pi / 2, 200)
    curve = 0.1 * np.column_stack([np.cos(angle), np.sin(angle)])
    points, arcs = chord_walk(curve, 30, 0.01, arcs=True)
    assert np.allclose(np.linalg.norm(np.diff(points, axis=0), axis=1), 0.01)
    assert np.all(np.diff(arcs) > 0)
    gaps = np.linalg.norm(points[:, None] - points[None], axis=2) + np.eye(len(points))
    assert gaps.min() > 0.009  # no two vertices on top of each other
    tail = points[-5:]
    assert np.allclose(np.diff(tail, axis=0), tail[1] - tail[0])  # a straight line


def test_strands_touching_are_not_a_crossing() -> None:
    # A strand that comes back along the rope and touches it (an X in the mask, but one
    # rope high there) is no crossing; the eye used to refuse it as "too shallow".
    p = WorldParams()
    gap, curve = 2 * p.radius, 3.0  # centre-line distance at the touch, m; 1/m
    out = np.column_stack([np.linspace(-0.2, 0.15, 200), np.zeros(200)])
    radius = 0.5 * (gap + curve * 0.15**2)
    turn = np.linspace(-np.pi / 2, np.pi / 2, 60)[1:-1]
    bend = np.column_stack([0.15 + radius * np.cos(turn), radius + radius * np.sin(turn)])
    x = np.linspace(0.15, -0.3, 300)
    points = np.vstack([out, bend, np.column_stack([x, gap + curve * x**2])])
    world = RopeWorld(p)
    world.lay(Drawing(State(()), points, (), p.radius, gap), settle=1.0)
    assert true_state(world.vertices()) == State(())
    assert seen_by_camera(world).state == State(())


def test_two_bends_touching_at_their_apexes_are_no_crossing() -> None:
    # A camera frame of a ravel (trial seed 0, after UO_IV(2)): the end's hook touches the
    # loop where two bends meet at their apexes, )(, an X in the mask, one rope high.  Walked
    # as a crossing, the trace from E_l left two of the five pieces of rope out, and the eye
    # refused the view; the true state (simulator vertices) was 1u- 1l-.
    frame = np.load(os.path.join(os.path.dirname(__file__), "data", "kiss_view.npz"))
    camera = Camera(frame["camera"], WorldParams().camera_fovy, frame["rgb"].shape[1], frame["rgb"].shape[0])
    seen = perceive(frame["rgb"], frame["depth"], camera)
    assert seen.state == resolve_state("1u- 1l-"), seen.ambiguous


def test_rope_under_the_clamped_leg_is_not_wedged_into_the_table() -> None:
    # The clamp holds E_l's first edge rigid at a lying rope's height.  A strand pulled in under
    # that edge (figure-eight trial seed 112) was wedged 2.8 mm into the table and hidden there,
    # and the eye read the kink as the straight rope.  The clamp's jaw fills the table under the
    # held edge: a strand laid across it, under the leg, 8 mm from E_l, is pushed out of the table.
    p = WorldParams(length=0.5, vertices=51)
    across = 0.008  # m from E_l, between the two pinned vertices

    def arc(centre: tuple[float, float], r: float, a0: float, a1: float) -> np.ndarray:
        t = np.linspace(a0, a1, 30)
        return np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])

    # Out along +x, back round a loop, and down across the leg.
    corners = np.vstack([[[0.0, 0.0]], arc((0.12, 0.045), 0.045, -np.pi / 2, np.pi / 2),
                         arc((across + 0.03, 0.06), 0.03, np.pi / 2, np.pi), [[across, -0.12]]])  # fmt: skip
    points = resample(corners, 500)
    ((upper, lower, _),) = self_crossings(points)
    crossing = Crossing(1, np.array([across, 0.0]), upper, lower, 1)
    world = RopeWorld(p)
    world.lay(Drawing(State(()), points, (crossing,), p.radius, 0.01), settle=1.0)
    assert world.vertices()[2:, 2].min() > p.radius - 0.001
