"""The two demonstrations behind ``knotasp simulate``: ravel a knot, tie one (interfaces.md).

    from knotasp.examples import resolve_state
    from knotasp.runners.demos import simulate
    report = simulate("ravel", resolve_state("overhand"), fix_left=True, seed=0, video="docs/ravel_overhand.gif")

The start is laid in the world from a drawing of the state (with small seeded shape noise);
everything after that is done by the arm, decided from the camera images only.  The true final
state (from the simulator's vertices) is reported for scoring and never used to decide.
"""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import cv2
import numpy as np
from knotasp.runners.execute import Frame, Runner, RunResult, first_plan
from knotasp.runners.faults import Faults, FaultStop
from knotasp.runners.interrupt import Stopped, stoppable
from knotasp.runners.params import PARAMS, RunnerParams
from knotasp.runners.rig import ArmWorld
from knotasp.runners.techniques.co_iv import kink_turns_left
from knotasp.sim.truth import true_state
from knotasp.sim.world import WorldParams

from knotasp.drawing import Drawing, curve_clearance, draw_curve
from knotasp.notation import State, parse_state
from knotasp.polyline import turned
from knotasp.solver import Setting

STRAIGHT = parse_state("E_l-E_r")
NOISE = 0.004  # m, amplitude of the seeded smooth shape noise of the laid start
# m between strands' centre lines away from crossings, at least, in a laid start: a rope radius of
# bare table between them, so that no two touch as the rope settles (and make a crossing there).
GAP = 0.009


@dataclass(frozen=True)
class StartVariation:
    """How a seed varies the start it lays, the crossing state kept (each drawn uniformly up to
    its bound): the drawing bent along its normals, turned about its centre and moved."""

    bend: float = NOISE  # m, amplitude of the smooth bend (loops grow and shrink with it)
    turn: float = 0.0  # rad, largest turn of the whole drawing
    shift: float = 0.0  # m, largest move of the drawing along each table axis
    margin: float = 0.015  # m the drawing keeps from the edges of the camera's view (the rope: 3 mm)
    gap: float = GAP  # m the bent strands keep between them away from crossings
    anyhow: bool = False  # a tie's straight rope laid as a curve of the seed's (anyhow_rope), not the arc


def placed(drawing: Drawing, seed: int, start: StartVariation, params: WorldParams) -> Drawing:
    """``drawing`` bent (:func:`noisy`), turned and moved as the seed draws within ``start``.

    A user lays the rope where the camera sees it: bend, turn and move are halved together until
    the rope lies ``start.margin`` inside the view (``drawing`` itself if it never does)."""
    rng = np.random.default_rng(20_000 + seed)
    angle, move = rng.uniform(-1, 1) * start.turn, rng.uniform(-1, 1, 2) * start.shift
    half = params.half_view - start.margin
    for scale in 0.5 ** np.arange(6):
        bent = noisy(drawing, seed, scale * start.bend, start.gap)
        centre = bent.points.mean(axis=0)
        points = turned(bent.points - centre, scale * angle) + centre + scale * move
        if np.abs(points).max() <= half:
            return replace(bent, points=points)
    return drawing


def noisy(drawing: Drawing, seed: int, amplitude: float = NOISE, gap: float = GAP) -> Drawing:
    """The drawing bent by a smooth random offset along its normals, halved until the
    crossing state is unchanged and the strands keep ``gap`` m apart away from crossings (or
    the drawing's own clearance, if less): the noise must not change what is laid, and strands
    bent onto each other settle into a crossing of their own."""
    rng = np.random.default_rng(seed)
    points = drawing.points
    arc = drawing.arc / max(drawing.arc[-1], 1e-9)
    tangent = np.gradient(points, axis=0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True) + 1e-12
    waves = rng.normal(size=(3, 2))
    offset = sum(a * np.sin(np.pi * (k + 1) * arc + b) for k, (a, b) in enumerate(waves))
    offset[0] = 0.0  # the clamped end stays where the clamp is
    least = min(gap, drawing.clearance)
    for _ in range(6):
        bent = points + (amplitude * offset)[:, None] * normal
        clear = curve_clearance(bent, drawing.state, drawing.radius) if drawing.state.size else np.inf
        if clear is not None and clear >= least:
            return replace(drawing, points=bent)
        amplitude /= 2
    return drawing


def straight_rope(params: WorldParams, anticlockwise: bool = False) -> Drawing:
    """E_l-E_r laid as an open arc that fits the camera's view (a straight 0.8 m rope does not).

    E_l is up and to the left, the rope runs clockwise and E_r is at the bottom; the arc is
    open towards the lower left and a little off the view's centre, so that the loop of a
    knot made near E_l, and the end led out of it, stay in view.  ``anticlockwise``: the arc's
    mirror image across the view's vertical midline (E_l up and to the right), for a goal whose
    first kink's loop must bend that way (``co_iv.kink_turns_left``)."""
    radius = 0.18  # m: the arc's radius, the rope spans 255 degrees of it at 0.8 m
    centre = np.array([0.1, -0.1])
    t = np.radians(154.0) - np.linspace(0.0, params.length / radius, 400)
    points = centre + radius * np.column_stack([np.cos(t), np.sin(t)])
    if anticlockwise:  # the camera looks down on the view's centre: x = 0 is its vertical midline
        points = points * np.array([-1.0, 1.0])
    return Drawing(STRAIGHT, points, (), params.radius, clearance=radius)


@dataclass(frozen=True)
class AnyhowCurve:
    """How a straight rope laid anyhow is drawn: its curvature is a constant plus two smooth
    waves along it, each amplitude drawn uniformly up to its bound; E_l anywhere near the view's
    middle, pointing any way. Drawn again until the curve lies in the view and keeps clear of itself."""

    curvature: tuple[float, float, float] = (7.0, 5.0, 5.0)  # 1/m: bounds of the constant, then of each wave
    tightest: float = 0.09  # m: the smallest radius of a bend (a user does not lay a rope in a curl)
    gap: float = 0.04  # m the curve keeps from itself, away from a point's own stretch
    stretch: float = 0.1  # m of rope either side of a point that is its own stretch
    clamp_within: float = 0.2  # m from the view's middle, along each axis, at which E_l lies
    margin: float = 0.03  # m the curve keeps from the edges of the camera's view
    draws: int = 500  # curves drawn at most before giving up


ANYHOW = AnyhowCurve()


def anyhow_rope(seed: int, params: WorldParams, curve: AnyhowCurve = ANYHOW) -> Drawing:
    """E_l-E_r laid as the smooth crossing-free curve of ``seed``, bending either way or both
    (issue 15: a rope laid anyhow; which way it bends decides where a kink's loop can be closed)."""
    rng = np.random.default_rng(30_000 + seed)
    half = params.half_view - curve.margin
    s = np.linspace(0.0, params.length, 321)
    step = s[1] - s[0]
    own = np.abs(s[:, None] - s[None, :]) <= curve.stretch
    for _ in range(curve.draws):
        start, heading = rng.uniform(-1, 1, 2) * curve.clamp_within, rng.uniform(-np.pi, np.pi)
        amplitude, phase = rng.uniform(-1, 1, 3) * np.array(curve.curvature), rng.uniform(0, 2 * np.pi, 3)
        bend = amplitude[0] + sum(amplitude[k] * np.cos(np.pi * k * s / params.length + phase[k]) for k in (1, 2))
        angle = heading + np.concatenate([[0.0], np.cumsum(bend[:-1] * step)])
        points = start + np.concatenate([[[0.0, 0.0]], np.cumsum(step * np.column_stack(
            [np.cos(angle), np.sin(angle)])[:-1], axis=0)])  # fmt: skip
        if np.abs(points).max() > half or np.abs(bend).max() > 1.0 / curve.tightest:
            continue
        apart = np.linalg.norm(points[:, None] - points[None, :], axis=2)
        if apart[~own].min() >= curve.gap:
            return Drawing(STRAIGHT, points, (), params.radius, clearance=curve.gap)
    raise ValueError(f"no rope laid anyhow fits the camera's view for seed {seed}")


def caption_frames(frames: list[Frame], size: int = 400, crop: int = 800) -> list[np.ndarray]:
    """Camera frames cropped to the middle of the table, scaled, with their caption written on."""
    out = []
    for rgb, caption in frames:
        h, w = rgb.shape[:2]
        y0, x0 = (h - crop) // 2, (w - crop) // 2
        image = cv2.resize(np.ascontiguousarray(rgb[y0 : y0 + crop, x0 : x0 + crop]), (size, size))
        step, _, seen = caption.partition(" | ")
        for row, text in enumerate((step, seen)):
            org = (6, 16 + 16 * row)
            cv2.putText(image, text[:52], org, cv2.FONT_HERSHEY_SIMPLEX, 0.42, (255, 255, 255), 3, cv2.LINE_AA)
            cv2.putText(image, text[:52], org, cv2.FONT_HERSHEY_SIMPLEX, 0.42, (20, 20, 20), 1, cv2.LINE_AA)
        out.append(image)
    return out


VIDEO_SUFFIXES = (".gif", ".mp4")


def write_video(frames: list[Frame], path: str, fps: float = 3.0) -> None:
    """A GIF, or an H.264 MP4 through the ffmpeg binary that the imageio-ffmpeg wheel ships."""
    images = caption_frames(frames)
    if not images:
        return
    if path.endswith(".gif"):
        import imageio.v2 as imageio

        imageio.mimsave(path, images, duration=1.0 / fps, loop=0)
        return
    import imageio_ffmpeg

    h, w = images[0].shape[:2]
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    command = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
               "-r", str(fps), "-i", "-", "-pix_fmt", "yuv420p", "-vcodec", "libx264", path]  # fmt: skip
    subprocess.run(command, input=b"".join(np.ascontiguousarray(i).tobytes() for i in images), check=True)


def setup(mode: str, state: State, fixed: tuple[str, ...], ops: tuple[str, ...],
          goal: State | None = None) -> tuple[State, State, Setting, str]:  # fmt: skip
    """Start, goal, planner setting and identity of a demo.

    Type-IV operations alone are planned as the paper's one hand (Fig. 6); with any other operation
    every grasp is planned and the techniques take the front-side ones (the hand is above).  A
    convert lays ``state`` and makes ``goal``: its plan goes down by UO steps and up by CO steps."""
    one_hand = ops == ("UO_IV",)
    # E_l is always clamped in the world (the eye finds it by the clamp): no plan may move it.
    # A tie is not planned with it fixed, which also refuses every grasp on its terminal segment
    # (on a rope with few crossings, most of the rope).
    if mode == "ravel":
        return state, STRAIGHT, Setting(ops, fixed=fixed, one_hand=one_hand, clamped=("left",)), "shape"
    if mode == "tie":
        return STRAIGHT, state, Setting(ops, one_hand=one_hand, clamped=("left",)), "labels"
    if mode == "convert" and goal is not None:
        return state, goal, Setting(ops, one_hand=one_hand, clamped=("left",)), "relabel"
    raise ValueError(f"unknown mode {mode!r} (or a convert without a goal): ravel, tie or convert")


def simulate(
    mode: str,
    state: State,
    fix_left: bool = True,
    seed: int = 0,
    video: str | None = None,
    progress: Callable[[str], None] | None = None,
    params: WorldParams | None = None,
    runner_params: RunnerParams | None = None,
    ops: tuple[str, ...] = ("UO_IV",),
    fix_right: bool = False,
    max_wall: float | None = None,
    variation: StartVariation = StartVariation(),
    faults: tuple[str, ...] = (),
    fault_rate: float = 1.0,
    goal: State | None = None,
) -> dict:
    """Run a demo in the simulator and return the JSON report of ``knotasp simulate``.

    ``mode`` "ravel": lay ``state`` and ravel it to E_l-E_r. ``mode`` "tie": lay a straight
    rope and tie ``state`` (the goal) one-handed with CO_IV steps over dividing points.  ``mode``
    "convert": lay ``state`` and make ``goal`` of it, by UO steps down and CO steps up.
    E_l is always clamped (the eye finds E_l by the clamp), so the planner is asked for plans
    that leave it, and ``fix_left`` only matters for which plans the ravel planner may return;
    ``fix_right`` keeps the planner from moving E_r (it is not clamped in the world).  ``ops``
    are the operations the planner may use; ``variation`` how ``seed`` varies the laid start.
    Stopped by Ctrl-C, SIGTERM or after ``max_wall`` seconds, the run still reports (and films)
    what it did so far, with ``stopped`` saying why.  ``faults`` (kinds of :mod:`runners.faults`)
    are injected at ``fault_rate`` per plan step, seeded by ``seed``; the report's ``faults`` says
    how many were injected, noticed and got past.
    """
    from knotasp.planner import Problem

    wall = time.perf_counter()
    params = params or WorldParams()
    fixed = tuple(end for end, on in (("left", fix_left), ("right", fix_right)) if on)
    start, goal, setting, identity = setup(mode, state, fixed, ops, goal)
    plan = first_plan(Problem(start, goal, setting, identity=identity))  # NoPlan: before any world
    world = ArmWorld(params, Faults(faults, fault_rate, seed))
    if mode != "tie":
        drawing = draw_curve(start, length=params.length, radius=params.radius)
    elif variation.anyhow:
        drawing = anyhow_rope(seed, params)
    else:  # the arc bends the way the plan's first kink needs
        drawing = straight_rope(
            params, anticlockwise=bool(plan.steps) and kink_turns_left(plan.steps[0], plan.states[1])
        )
    world.lay(placed(drawing, seed, variation, params), settle=1.0)
    # Re-planning starts from a perceived state, whose labels are only the order of appearance.
    dividing = dividing_points(goal, params) if mode != "ravel" else None
    runner = Runner(world, setting, goal, "shape" if mode == "ravel" else "relabel", runner_params or PARAMS,
                    progress=progress, dividing=dividing)  # fmt: skip
    stopped: Stopped | None = None
    try:
        with stoppable(max_wall):
            try:
                result = runner.run(plan)
            except FaultStop as why:  # outside a step (a look between steps): the run ends here
                result = getattr(runner, "result", RunResult(False, None))
                result.message = str(why)
    except Stopped as stop:
        stopped, result = stop, getattr(runner, "result", RunResult(False, None))
        result.message = f"stopped: {stop.reason}"
    truth = true_state(world.vertices())
    if video is not None:
        write_video(runner.frames, video)
    world.close()
    success = result.success and truth.relabelled() == goal.relabelled()
    return {
        "success": success,
        "final": result.final.ascii() if result.final is not None else None,
        "true_final": truth.ascii(),
        "steps": [s.to_json() for s in result.steps],
        "retries": result.retries,
        "replans": result.replans,
        "message": result.message,
        "sim_seconds": round(world.sim_seconds, 2),
        "wall_seconds": round(time.perf_counter() - wall, 2),
        "stopped": None if stopped is None else {"by": stopped.reason, "exit_status": stopped.exit_status},
        "faults": world.faults.report(),
        "foresight": runner.foresight.report() if runner.foresight is not None else None,
    }


def dividing_points(goal: State, params: WorldParams) -> dict[tuple[int, str], float]:
    """Where each passage of ``goal`` lies along the rope, as a fraction of its length, from
    a drawing of the goal (the paper's dividing points D_i^u, D_i^l on the straight rope)."""
    drawing = draw_curve(goal, length=params.length, radius=params.radius)
    total = float(drawing.arc[-1])
    out = {}
    for c in drawing.crossings:  # labels of the drawing are the goal's own
        out[(c.label, "u")] = drawing.arc_at(c.upper_at) / total
        out[(c.label, "l")] = drawing.arc_at(c.lower_at) / total
    return out
