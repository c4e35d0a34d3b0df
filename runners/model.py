"""The hand's model of the rope: a second simulated rope laid from a view, in which moves are tried.

Built from the observation only (the traced centre line and the seen state's crossings, upper
strands lifted as ``knotasp scene`` lays a drawing) with the nominal rope of the rig, never from
the world's vertices; it runs in a model and data of its own.  A move is rolled out by a bare
kinematic hand (a mocap point the held vertices are connected to), and the crossing state it
leaves is read from the model's own vertices: that is the hand's prediction of the move.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.params import RunnerParams
from knotasp.runners.technique import Move
from knotasp.sim.truth import passage_arcs, true_state
from knotasp.sim.world import ROPE, Camera, RopeWorld, WorldParams

from knotasp.drawing import Crossing, Drawing
from knotasp.notation import State

HAND = "model_hand"


def _grip(i: int) -> str:
    return f"model_grip_{i}"


def view_drawing(obs: Observation, radius: float) -> Drawing:
    """The seen rope as a drawing: its centre line, and each crossing of the seen state at the
    arc lengths where the eye found its two passages."""
    assert obs.state is not None and obs.line is not None
    index = np.arange(len(obs.line), dtype=float)
    at = {}
    for passage, arc in zip(obs.state.passages, obs.passage_arcs):
        at[passage.label, passage.part] = float(np.interp(arc, obs.arc, index))
    crossings = tuple(
        Crossing(p.label, obs.point(obs.passage_arcs[k]), at[p.label, "u"], at[p.label, "l"], p.sign)
        for k, p in enumerate(obs.state.passages)
        if p.part == "u"
    )
    return Drawing(obs.state, obs.line.copy(), crossings, radius, clearance=0.0)


@dataclass
class Rollout:
    """What a move did to the model rope: the state it left, None if the camera would not see it."""

    move: Move
    state: State | None
    why: str = ""  # why there is no state


class ModelRope:
    """A nominal rope of the rig's length, with a kinematic hand, for trying moves on."""

    def __init__(self, rig: WorldParams, params: RunnerParams, camera: Camera, speed: float) -> None:
        # The rig knows its rope's length, thickness and vertices, not its stiffness or friction;
        # its hand carries at ``speed`` (m/s), the arm's carrying speed (``rig.Motion``).
        nominal = WorldParams()
        self.world_params = replace(
            nominal, length=rig.length, radius=rig.radius, vertices=rig.vertices, timestep=params.model_timestep
        )
        self.params = params
        self.camera = camera
        self.speed = speed
        free = range(2, rig.vertices)  # vertices 0 and 1 are pinned in the clamp
        hand = f'<body name="{HAND}" mocap="true" pos="0 0 0.5"/>'
        equality = "".join(
            f'<connect name="{_grip(i)}" body1="{ROPE}_{i}" body2="{HAND}" anchor="0 0 0" active="false"/>'
            for i in free
        )
        self.world = RopeWorld(self.world_params, bodies=(hand,), sections=(f"<equality>{equality}</equality>",))
        model = self.world.model
        self.grips = {i: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, _grip(i)) for i in free}
        self.hand_mocap = int(model.body_mocapid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HAND)])
        self.start: np.ndarray | None = None  # the laid and settled rope (mjState), to roll out from

    def lay(self, obs: Observation) -> None:
        """Lay the model rope along the view and let it settle; every rollout starts from there."""
        w = self.world
        w.lay(view_drawing(obs, self.world_params.radius), settle=self.params.model_settle)
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self.start = np.empty(mujoco.mj_stateSize(w.model, spec))
        mujoco.mj_getState(w.model, w.data, self.start, spec)

    def roll_out(self, move: Move, obs: Observation, afresh: bool = True) -> Rollout:
        """Make ``move`` (planned on ``obs``) on the model rope laid from the view (``afresh``)
        or on the rope as the last rollout left it (``obs`` then its :meth:`view`)."""
        assert self.start is not None, "lay the model rope first"
        w, p = self.world, self.params
        if afresh:
            mujoco.mj_setState(w.model, w.data, self.start, mujoco.mjtState.mjSTATE_INTEGRATION)
            mujoco.mj_forward(w.model, w.data)
        verts = w.vertices()
        target = obs.point(move.at)
        held = min(self.grips, key=lambda i: float(np.linalg.norm(verts[i, :2] - target)))
        grip = [i for i in (held - 1, held, held + 1) if i in self.grips]  # the pads hold about 2 cm
        hand = verts[held].copy()
        for i in grip:
            e = self.grips[i]
            w.model.eq_data[e, 0:3] = 0.0
            w.model.eq_data[e, 3:6] = verts[i] - hand
            w.data.eq_active[e] = 1
        w.data.mocap_pos[self.hand_mocap] = hand
        w.data.mocap_quat[self.hand_mocap] = [1.0, 0.0, 0.0, 0.0]
        turns = move.leg_turns(target, obs.tangent(move.at, p.tangent_reach))  # as ArmWorld.carry turns
        waypoints = [hand + [0.0, 0.0, move.lift]]
        waypoints += [hand + [*np.asarray(q, dtype=float), move.lift] for q in move.path]
        last = np.asarray(move.path[-1], dtype=float)
        if move.lift > 0 and move.glide:
            leg = last - (np.asarray(move.path[-2], dtype=float) if len(move.path) > 1 else np.zeros(2))
            last = last + move.lift * leg / (np.linalg.norm(leg) + 1e-12)
        waypoints.append(hand + [*last, 0.0])
        position = hand
        for k, goal in enumerate(waypoints):  # up, the path's legs, down
            position = self._glide(position, goal, turns[k - 1] if 0 < k <= len(turns) else 0.0)
        for i in grip:
            w.data.eq_active[self.grips[i]] = 0
        w.settle(p.model_settle)
        verts = w.vertices()
        if not np.isfinite(verts).all():
            return Rollout(move, None, "unstable")
        # A rope the camera does not see whole cannot be read: as bad as a wrong state.
        if np.abs(verts[:, :2] - self.camera.position[:2]).max() > self.camera.half_view - p.seen_margin:
            return Rollout(move, None, "out of view")
        return Rollout(move, true_state(verts))

    def view(self) -> Observation:
        """The model rope as a clear view: its vertices' line, state and passages."""
        verts = self.world.vertices()
        xy = verts[:, :2]
        state = true_state(verts)
        heights = verts[:, 2] + self.world_params.radius
        return Observation(state, (), xy, passage_arcs(verts), heights, np.column_stack([xy, heights]))

    def _glide(self, start: np.ndarray, goal: np.ndarray, turn: float = 0.0) -> np.ndarray:
        """Move the hand from ``start`` to ``goal`` at the hand's speed, turning it by ``turn``
        rad about the vertical on the way, stepping the rope."""
        w = self.world
        quat = w.data.mocap_quat[self.hand_mocap].copy()
        yaw0 = 2.0 * float(np.arctan2(quat[3], quat[0]))
        steps = max(1, int(np.ceil(np.linalg.norm(goal - start) / self.speed / w.params.timestep)))
        for k in range(1, steps + 1):
            w.data.mocap_pos[self.hand_mocap] = start + (goal - start) * k / steps
            yaw = yaw0 + turn * k / steps
            w.data.mocap_quat[self.hand_mocap] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
            mujoco.mj_step(w.model, w.data)
        return goal

    def close(self) -> None:
        self.world.close()
