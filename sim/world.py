"""The rope world: table, rope (a MuJoCo 4 1-D flexcomp rod), left-end clamp, top camera.

The MJCF is written here. The rope is defined straight in ``qpos0`` so that its
rest shape is straight (a real rope, not one bent at rest); :meth:`RopeWorld.lay`
then sets the curved pose through ``qpos``. Other bodies (the arm of the next
issue) are added as extra ``<worldbody>`` / ``<actuator>`` snippets given to
:func:`build_mjcf`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # no screen on these machines

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from knotasp.drawing import Drawing, arc_length, crossing_heights, resample, rope_length_for  # noqa: E402

ROPE = "rope"
CAMERA = "top"
CLAMP = "clamp"
ROPE_RGBA = (0.85, 0.30, 0.10, 1.0)  # orange: the eye thresholds this hue
CLAMP_RGBA = (0.10, 0.25, 0.90, 1.0)  # blue: marks the left end E_l for the eye


@dataclass(frozen=True)
class WorldParams:
    length: float = 0.8  # rope length, m
    radius: float = 0.003  # rope radius, m
    vertices: int = 81  # rope points (edges of 1 cm keep small loops round)
    young: float = 2e4  # Pa; soft (a cord): 2e5 springs back ~1 cm in 2 s and blurs crossings, 2e6 undoes them
    poisson: float = 0.3
    mass: float = 0.04  # kg, whole rope
    friction: float = 0.9  # rope on rope (a contact pair takes the larger of its two values)
    table_friction: float = 0.9  # rope on the table; 0.3 on rope with 1.0 on the table was tried
    #                              for the runner and made its pulls turn crossings over (docs/runner.md)
    timestep: float = 0.005  # s; stable here with the elliptic cone, and 5x real time with margin
    table_half: float = 0.4  # m, half side of the square table top
    camera_height: float = 0.8  # m above the table top
    camera_fovy: float = 42.0  # degrees: the view spans 0.61 m of table
    image_size: int = 800  # square images, pixels (0.77 mm each on the table)
    lift: float | None = None  # height of an upper strand at a crossing when laid (default 2.2 radii)
    pixel_noise: float = 0.0  # standard deviation of the Gaussian noise added to each RGB value, 8-bit levels
    depth_noise: float = 0.0  # m, standard deviation of the Gaussian noise added to each depth pixel
    noise_seed: int = 0  # seeds the camera noise (a world's images are then reproducible)

    @property
    def half_view(self) -> float:
        """Half the side (m) of the square of table the camera sees, from its centre."""
        return self.camera_height * float(np.tan(np.radians(self.camera_fovy) / 2))


def sized_for(crossings: int, base: WorldParams | None = None) -> WorldParams:
    """World parameters with enough rope for ``crossings`` crossings.

    Up to 5 crossings the default 0.8 m rope. Beyond, the rope of
    :func:`knotasp.drawing.rope_length_for`: 0.95 to 1.25 m on 1 cm edges for 6 to 8
    crossings, and (the bowknot's 11 crossings get 1.43 m) on 1.4 cm edges beyond 8, so
    the vertex count, hence the stepping cost, grows less than the rope.
    """
    base = base or WorldParams()
    length = rope_length_for(crossings)
    if length <= base.length:
        return base
    edge = 0.01 if crossings <= 8 else 0.014
    return replace(base, length=length, vertices=int(round(length / edge)) + 1)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera looking straight down at the table (image x = world x, image up = world y)."""

    position: np.ndarray  # (3,) world position of the optical centre
    fovy: float  # vertical field of view, degrees
    width: int
    height: int

    @property
    def focal(self) -> float:
        """Focal length in pixels."""
        return 0.5 * self.height / np.tan(np.radians(self.fovy) / 2.0)

    def to_table(self, u: np.ndarray, v: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """World coordinates (..., 3) of pixel column ``u``, row ``v`` at metric ``depth``."""
        u, v, depth = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(v, dtype=float), depth)
        x = (u + 0.5 - self.width / 2.0) / self.focal * depth
        y = -(v + 0.5 - self.height / 2.0) / self.focal * depth
        return np.stack([self.position[0] + x, self.position[1] + y, self.position[2] - depth], axis=-1)

    def to_pixel(self, xy: np.ndarray, z: float = 0.0) -> np.ndarray:
        """Pixel (column, row) of world points ``xy`` (..., 2) at height ``z``."""
        depth = self.position[2] - z
        u = (xy[..., 0] - self.position[0]) / depth * self.focal + self.width / 2.0 - 0.5
        v = -(xy[..., 1] - self.position[1]) / depth * self.focal + self.height / 2.0 - 0.5
        return np.stack([u, v], axis=-1)

    @property
    def metres_per_pixel(self) -> float:
        return self.position[2] / self.focal

    @property
    def half_view(self) -> float:
        """Half the side (m) of the square of table the camera sees, from its centre."""
        return 0.5 * min(self.width, self.height) * self.metres_per_pixel


def rope_xml(p: WorldParams) -> str:
    """The clamp (a mocap body holding the first rope edge) with the rope inside it."""
    spacing = p.length / (p.vertices - 1)
    rgba = " ".join(map(str, ROPE_RGBA))
    clamp = " ".join(map(str, CLAMP_RGBA))
    return f"""
    <body name="{CLAMP}" mocap="true" pos="0 0 {p.radius}">
      <!-- The marker reaches back from E_l, away from the rope, and stays lower than the rope's
           top: a strand that passes over or beside the end is never hidden by it (a taller block
           hid such a strand and cut it in two for the eye). -->
      <geom name="clamp_block" type="box" size="{0.6 * spacing} {1.7 * p.radius} {0.6 * p.radius}"
            pos="{-0.4 * spacing} 0 {-0.4 * p.radius}" rgba="{clamp}" contype="0" conaffinity="0"/>
      <!-- The jaw, unseen (group 3), fills the table under the two pinned vertices and a little
           past them: rope pulled along under the clamped leg jams there, as at a real clamp, and is
           not wedged into the table under the rigid leg.  It does not touch the rope it holds, and
           only the rope touches it (contact bit 2: the fingers collide on bit 1 only). -->
      <geom name="clamp_jaw" type="box" group="3" size="{1.1 * spacing} {1.7 * p.radius} {0.4 * p.radius}"
            pos="{0.1 * spacing} 0 {-0.6 * p.radius}" rgba="{clamp}" contype="2" conaffinity="2"/>
      <flexcomp name="{ROPE}" type="grid" dim="1" count="{p.vertices} 1 1" spacing="{spacing} 0.1 0.1"
                pos="{p.length / 2} 0 0" radius="{p.radius}" rgba="{rgba}" mass="{p.mass}">
        <edge equality="true"/>
        <elasticity young="{p.young}" poisson="{p.poisson}"/>
        <contact selfcollide="auto" condim="3" friction="{p.friction}" contype="3" conaffinity="3"/>
        <pin id="0 1"/>
      </flexcomp>
    </body>"""


def build_mjcf(
    p: WorldParams, bodies: tuple[str, ...] = (), actuators: tuple[str, ...] = (), sections: tuple[str, ...] = ()
) -> str:
    """The whole scene; ``bodies`` are extra worldbody snippets, ``actuators`` extra actuators,
    ``sections`` extra top-level sections (e.g. the arm's ``<equality>`` grasp constraints)."""
    h = p.table_half
    return f"""<mujoco model="knotasp rope world">
  <compiler angle="radian"/>
  <option timestep="{p.timestep}" integrator="discrete" cone="elliptic" gravity="0 0 -9.81"/>
  <visual>
    <global offwidth="{p.image_size}" offheight="{p.image_size}"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
    <map znear="0.05" zfar="3"/>
  </visual>
  <worldbody>
    <light name="sun" pos="0 0 2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5" castshadow="false"/>
    <geom name="table" type="box" size="{h} {h} 0.02" pos="0 0 -0.02" rgba="0.93 0.93 0.9 1"
          friction="{p.table_friction} 0.005 0.0001"/>
    <camera name="{CAMERA}" pos="0 0 {p.camera_height}" fovy="{p.camera_fovy}"/>
    {rope_xml(p)}
    {"".join(bodies)}
  </worldbody>
  <actuator>{"".join(actuators)}</actuator>{"".join(sections)}
</mujoco>"""


@dataclass
class RopeWorld:
    params: WorldParams = field(default_factory=WorldParams)
    bodies: tuple[str, ...] = ()
    actuators: tuple[str, ...] = ()
    sections: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        xml = build_mjcf(self.params, self.bodies, self.actuators, self.sections)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self._renderer: mujoco.Renderer | None = None
        self._noise = np.random.default_rng(self.params.noise_seed)
        flex = 0
        self._vert0 = self.model.flex_vertadr[flex]
        self._nvert = self.model.flex_vertnum[flex]
        self._slides = self._vertex_joints()
        mujoco.mj_forward(self.model, self.data)

    def _vertex_joints(self) -> dict[int, tuple[int, np.ndarray]]:
        """For every free rope vertex body ``rope_<i>``: qpos address of its slide joints and
        its rest position in the clamp frame (flexcomp vertex bodies are children of the clamp)."""
        found = {}
        for i in range(self.params.vertices):
            body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, f"{ROPE}_{i}")
            if body >= 0:
                found[i] = (int(self.model.jnt_qposadr[self.model.body_jntadr[body]]), self.model.body_pos[body].copy())
        return found

    @property
    def camera(self) -> Camera:
        cam = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA)
        size = self.params.image_size
        return Camera(self.data.cam_xpos[cam].copy(), float(self.model.cam_fovy[cam]), size, size)

    def vertices(self) -> np.ndarray:
        """Ground truth rope vertex positions (n, 3), E_l first. Not for the eye."""
        return self.data.flexvert_xpos[self._vert0 : self._vert0 + self._nvert].copy()

    def lay(self, drawing: Drawing, settle: float = 0.0) -> None:
        """Put the rope on the drawn curve, upper strands lifted over the crossings, and let it settle.

        The lift is decided on the rope's own vertices (:func:`knotasp.drawing.crossing_heights`):
        each edge is straight, so an upper edge must be lifted at both its vertices, or the
        strands start inside each other and the first steps throw them apart (crowded 7 and 8
        crossing states blew up so)."""
        p = self.params
        mujoco.mj_resetData(self.model, self.data)
        lift = p.lift if p.lift is not None else 2.2 * p.radius
        edge = p.length / (p.vertices - 1)
        # Ramps span at least 2.5 rope edges: the slope a soft rope takes lying over another.
        ramp = max(6 * p.radius, 2.5 * edge)
        flat, at = chord_walk(drawing.points, p.vertices, edge, arcs=True)
        # The drawing's own lift (at its crossing points) says which strand is upper.
        guide = np.interp(at, drawing.arc, drawing.heights(lift, width=ramp))
        for _ in range(8):
            z, _ = crossing_heights(flat, guide, lift, step=lift * edge / ramp)
            # Sloped edges reach less far across the table: walk again with the horizontal
            # part of each edge, and again lift for where the vertices then fall.
            across = np.sqrt(np.clip(edge**2 - np.diff(z) ** 2, (0.1 * edge) ** 2, None))
            moved, at = chord_walk(drawing.points, p.vertices, across, arcs=True)
            done = np.abs(moved - flat).max() < 1e-5
            flat = moved
            if done:
                break
        target = np.column_stack([flat, z])
        target[:, 2] += p.radius
        self.data.mocap_pos[0] = target[0]
        self.data.mocap_quat[0] = quat = _quat_x_to(target[1] - target[0])
        turn = np.zeros(9)
        mujoco.mju_quat2Mat(turn, quat)
        local = (target - target[0]) @ turn.reshape(3, 3)  # world -> clamp frame
        for i, (adr, rest) in self._slides.items():
            self.data.qpos[adr : adr + 3] = local[i] - rest
        mujoco.mj_forward(self.model, self.data)
        if settle > 0:
            self.settle(settle)

    def settle(self, seconds: float) -> float:
        """Step for ``seconds`` of simulated time; returns the real-time factor achieved."""
        import time

        start, steps = time.perf_counter(), int(round(seconds / self.params.timestep))
        mujoco.mj_step(self.model, self.data, nstep=steps)
        wall = time.perf_counter() - start
        return steps * self.params.timestep / wall if wall > 0 else float("inf")

    def render(self) -> tuple[np.ndarray, np.ndarray]:
        """RGB (h, w, 3) uint8 and metric depth (h, w) float images from the top camera, with the
        camera noise of the params; saved with the true state while :func:`recording`."""
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.params.image_size, self.params.image_size)
        r = self._renderer
        r.update_scene(self.data, camera=CAMERA)
        r.disable_depth_rendering()
        rgb = r.render().copy()
        r.enable_depth_rendering()
        depth = r.render().copy()
        r.disable_depth_rendering()
        rgb, depth = self._add_noise(rgb, depth)
        if _recorder is not None:
            _recorder.save(self, rgb, depth)
        return rgb, depth

    def _add_noise(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        # Single precision, in place: double-precision noise on 2.5 M values was 5% of a ravel's wall.
        if p.pixel_noise > 0:
            noisy = self._noise.standard_normal(rgb.shape, dtype=np.float32)
            noisy *= p.pixel_noise
            noisy += rgb
            rgb = np.clip(np.rint(noisy, out=noisy), 0, 255, out=noisy).astype(np.uint8)
        if p.depth_noise > 0:
            noise = self._noise.standard_normal(depth.shape, dtype=np.float32)
            noise *= p.depth_noise
            depth = (depth + noise).astype(depth.dtype)
        return rgb, depth

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


@dataclass
class FrameRecorder:
    """Saves camera looks as ``<directory>/<prefix><n>.npz``: the images, the camera, and the
    true state and vertices (for scoring the eye offline, never for the eye)."""

    directory: Path
    prefix: str = "frame"
    count: int = 0

    def save(self, world: RopeWorld, rgb: np.ndarray, depth: np.ndarray) -> Path:
        from knotasp.sim.truth import true_state

        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.directory / f"{self.prefix}{self.count:04d}.npz"
        camera = world.camera
        vertices = world.vertices()
        np.savez_compressed(
            path, rgb=rgb, depth=depth, camera=camera.position, fovy=camera.fovy,
            true=true_state(vertices).ascii(), vertices=vertices,
        )  # fmt: skip
        self.count += 1
        return path


_recorder: FrameRecorder | None = None


@contextmanager
def recording(directory: Path, prefix: str = "frame") -> Iterator[FrameRecorder]:
    """Within the block, every camera look of every world is saved (:class:`FrameRecorder`)."""
    global _recorder
    previous, _recorder = _recorder, FrameRecorder(Path(directory), prefix)
    try:
        yield _recorder
    finally:
        _recorder = previous


def load_frame(path: Path) -> tuple[np.ndarray, np.ndarray, Camera, str]:
    """RGB, depth, camera and true state (ASCII) of a frame saved by :class:`FrameRecorder`."""
    with np.load(path) as frame:
        rgb, depth = frame["rgb"], frame["depth"]
        fovy = float(frame["fovy"]) if "fovy" in frame else WorldParams().camera_fovy
        truth = str(frame["true"]) if "true" in frame else ""
        return rgb, depth, Camera(frame["camera"], fovy, rgb.shape[1], rgb.shape[0]), truth


def chord_walk(curve: np.ndarray, count: int, edge: float | np.ndarray, arcs: bool = False):
    """``count`` points along ``curve``, each exactly ``edge`` (straight line) from the last
    (``edge`` may also give each of the ``count - 1`` steps its own length); with ``arcs``,
    also the arc length along ``curve`` at each point, as ``(points, arcs)``.

    Equal arc steps would give shorter chords on bends; the rope's length constraints
    would then snap them back at the first step, violently on tight loops. Past the end
    of the curve the rope goes on straight.
    """
    steps = np.broadcast_to(np.asarray(edge, dtype=float), (count - 1,))
    dense = resample(curve, max(20 * count, len(curve)))
    spacing = arc_length(curve)[-1] / (len(dense) - 1)
    points, at = [dense[0]], [0.0]
    k = 0
    ended = False
    for edge in steps:
        far = np.linalg.norm(dense[k:] - points[-1], axis=1) >= edge
        if ended or not far.any():
            # Once past the end, straight on for good (searching the curve again from a point
            # beyond it would step back onto the curve and lay the tail over itself).
            ended = True
            direction = dense[-1] - dense[-2]
            points.append(points[-1] + edge * direction / np.linalg.norm(direction))
            at.append(at[-1] + edge)
            continue
        hit = int(np.argmax(far)) + k
        # Refine between the last point inside and the first outside the sphere.
        a, b = dense[hit - 1], dense[hit]
        lo, hi = 0.0, 1.0
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if np.linalg.norm(a + mid * (b - a) - points[-1]) < edge else (lo, mid)
        points.append(a + hi * (b - a))
        at.append((hit - 1 + hi) * spacing)
        k = hit
    return (np.array(points), np.array(at)) if arcs else np.array(points)


def _quat_x_to(direction: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) turning the x axis to ``direction`` about the vertical."""
    angle = np.arctan2(direction[1], direction[0])
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])
