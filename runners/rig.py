"""The rope world with the one-handed arm in it, and the few physical acts the runner uses."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from knotasp.runners.faults import FRAME_CHECK, Faults, FrameCheck, Unreachable, unreadable
from knotasp.runners.observe import Observation, observe
from knotasp.sim.arm import GRIP, ArmController, ArmParams, Hand, arm_xml
from knotasp.sim.world import ROPE, RopeWorld, WorldParams

from knotasp.drawing import Drawing
from knotasp.notation import State


@dataclass(frozen=True)
class Motion:
    """How fast the arm moves (peaks of its minimum-jerk moves): slowly where it touches the rope,
    fast through free space, where it only costs time (docs/runner.md, session 21)."""

    safe: float = 0.06  # m above the rope for moves between grasps
    transit_speed: float = 0.8  # m/s to above a grasp point, the hand clear of the rope (a UR5e: about 1 m/s)
    transit_turn: float = 3.0  # rad/s the fingers turn on the way there, to lie along the rope
    descent_speed: float = 0.125  # m/s down onto the rope: the pads must not knock it away
    slow_height: float = 0.02  # m above the grasp height from which the hand comes down at descent_speed
    carry_speed: float = 0.05  # m/s with the rope in the hand (the model rope's hand moves so too)
    rise_speed: float = 0.3  # m/s up from the rope after letting go
    park_speed: float = 2.5  # rad/s joint speed to the park pose, out of the camera's view


class ArmWorld(RopeWorld):
    """A :class:`RopeWorld` whose model also holds the arm and its grasp constraints."""

    def __init__(
        self,
        params: WorldParams,
        faults: Faults | None = None,
        check: FrameCheck = FRAME_CHECK,
        motion: Motion = Motion(),
    ) -> None:
        self.motion = motion
        self.arm_params = ArmParams(rope=ROPE, rope_vertices=params.vertices, rope_radius=params.radius)
        arm = arm_xml(self.arm_params)
        super().__init__(params, (arm.worldbody,), (arm.actuator,), arm.sections())
        self.steps = 0  # physics steps taken, for sim_seconds
        self.controller = ArmController(self.model, self.data, step_fn=self._step)
        self.hand = Hand(self.arm_params)
        self.controller.reset(self.arm_params.park)
        self.faults = faults or Faults()  # none injected by default; the counts of noticed ones are kept
        self.check = check
        self.say = lambda text: None  # where the rig's own sensors report what they noticed

    def _step(self) -> None:
        mujoco.mj_step(self.model, self.data)
        self.steps += 1

    @property
    def sim_seconds(self) -> float:
        return self.steps * self.params.timestep

    def lay(self, drawing: Drawing, settle: float = 0.0) -> None:
        """Lay the rope (which resets the whole simulation), put the arm back to park, settle."""
        super().lay(drawing, settle=0.0)
        self.hand = Hand(self.arm_params)
        self.controller.reset(self.arm_params.park)
        if settle > 0:
            self.controller.hold(settle)

    # --- acts ----------------------------------------------------------------------------

    def park(self) -> None:
        self.controller.move_joints(self.arm_params.park, joint_speed=self.motion.park_speed)

    def new_step(self) -> None:
        """A plan step starts (the fault schedule counts in steps)."""
        self.faults.new_step()

    def picture(self) -> tuple[np.ndarray, np.ndarray]:
        """What the camera returns: the rendered frame, or a spoiled one when a fault strikes."""
        rgb, depth = self.render()
        if self.faults.strike("drop-frame"):
            rgb, depth = self.faults.spoil_frame(rgb, depth)
        elif self.faults.strike("depth-burst"):  # a dropped frame has no depth to spoil: the next one
            depth = self.faults.burst(depth)
        return rgb, depth

    def look(
        self, settle: float = 0.6, candidates: Sequence[State] = (), current: State | None = None
    ) -> tuple[Observation, np.ndarray]:
        """Park the arm (it hides the rope), let the rope come to rest, take a picture and read it
        (``candidates``: the states the runner expects, ``current`` the one it last saw, see
        :func:`observe`); one the camera spoiled (:func:`unreadable`: from the pixels alone) is
        taken again."""
        self.park()
        self.controller.hold(settle)
        for _ in range(self.check.reshoots + 1):
            rgb, depth = self.picture()
            spoiled = unreadable(rgb, depth, float(self.camera.position[2]), self.check)
            if spoiled is None:
                return observe(rgb, depth, self.camera, candidates, self.params.length, current), rgb
            kind, why = spoiled
            self.faults.notice(kind)
            self.say(f"unreadable frame ({why}); taking it again")
            self.controller.hold(self.check.wait)
        raise self.faults.stop(kind, f"no readable frame in {self.check.reshoots + 1} pictures ({why})")

    def grip_position(self) -> np.ndarray:
        return self.data.site(GRIP).xpos.copy()

    def clamped_edge(self) -> np.ndarray:
        """Table xy (2, 2) of the rope edge the clamp holds, its pinned vertices: where the rig's
        own fixture is, known without looking."""
        return self.vertices()[list(self.arm_params.rope_pinned), :2]

    def pick(self, xy: np.ndarray, yaw: float, z: float) -> bool:
        """Come down from above onto ``xy`` with the fingers along ``yaw`` and close on the rope.

        The vertex caught is the one nearest the fingertip: what closing fingers there would hold
        (the physics of the gripper, not perception).  Raises :class:`Unreachable` when the
        controller refuses the target, before the arm moves."""
        if self.faults.strike("unreachable"):
            raise Unreachable(f"IK failure: no posture reaches ({xy[0]:.3f}, {xy[1]:.3f}, {z:.3f}) m")
        m = self.motion
        self.controller.approach(
            xy, yaw, grasp_z=z, safe_height=m.safe, speed=m.transit_speed, descent_speed=m.descent_speed,
            turn_speed=m.transit_turn, slow_height=m.slow_height,
        )  # fmt: skip
        tip = self.grip_position()
        free = [i for i in range(self.params.vertices) if i not in self.arm_params.rope_pinned]
        verts = self.vertices()
        nearest = min(free, key=lambda i: float(np.linalg.norm(verts[i] - tip)))
        return self.hand.grasp(self.model, self.data, nearest)

    def carry(
        self, path: list[np.ndarray], lift: float = 0.0, turns: Sequence[float] = (), glide: bool = False
    ) -> bool:
        """Move the held rope through the offsets ``path`` (m, in the plane, from where it was
        grasped), ``lift`` m higher on the way, turning the hand by ``turns[k]`` rad about the
        vertical on leg ``k`` (none where ``turns`` is short), and put it down at the last one: straight down, or with
        ``glide`` on along the last leg as far again as it is high (the rope it trails is laid
        down taut instead of falling in a curl).  The controller watches the grasp sensor on the
        way and stops where the rope slipped out (False), not to sweep the empty fingers through it."""
        start, speed = self.controller.pos_cmd.copy(), self.motion.carry_speed
        ok = True
        if self.faults.strike("slip"):  # the rope slips out of the fingers part way along the first leg
            path = [self.faults.slip_at() * np.asarray(path[0], dtype=float), *path]
            turns = (0.0, *turns)
            slip_after = 0
        else:
            slip_after = -1
        if lift > 0:
            self.controller.move_to(start + [0.0, 0.0, lift], speed=speed)
        for k, shift in enumerate(path):
            turn = turns[k] if k < len(turns) else 0.0
            yaw = self.controller.yaw_cmd + turn if turn else None
            ok = self.controller.move_to(start + [shift[0], shift[1], lift], yaw, speed=speed) and ok
            if k == slip_after:
                self.hand.release()
            if not self.holding():
                return False
        if lift > 0:
            last = np.asarray(path[-1], dtype=float)
            leg = last - (np.asarray(path[-2], dtype=float) if len(path) > 1 else np.zeros(2))
            on = lift * leg / np.linalg.norm(leg) if glide and np.linalg.norm(leg) > 1e-9 else np.zeros(2)
            self.controller.move_to(start + [*(last + on), 0.0], speed=speed / 2)
        return ok

    def holding(self) -> bool:
        """The grasp sensor: whether the fingers still close on rope."""
        return self.hand.held is not None

    def let_go(self) -> None:
        """Open the hand and rise clear of the rope."""
        self.hand.release()
        self.controller.hold(0.1)
        self.controller.lift(self.motion.safe, speed=self.motion.rise_speed)
