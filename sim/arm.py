"""One hand in MuJoCo: a 6-DOF arm beside the table that grasps the rope from above.

The arm is ours, written in MJCF with capsule links: base yaw, shoulder and elbow pitch, and a
spherical wrist (roll, pitch, roll), so that a hand pointing straight down reaches the whole
central table top with the wrist and forearm above it.  Gravity is compensated by the joint
controllers (``gravcomp`` as actuator force) and every joint has a position servo.

Grasping is an honest attachment: one inactive ``<connect>`` per free rope vertex body, switched
on by :meth:`Hand.grasp` only when the fingertip site ``grip`` is at that vertex.

Inverse kinematics is damped least squares on :func:`mujoco.mj_jacSite`; the controller follows
Cartesian paths with joint-space position targets and never writes the arm's ``qpos`` while
running.

The pieces are MJCF snippets (:class:`ArmXML`) for the rope world's ``build_mjcf``: the body
tree, the actuators, and the ``<equality>`` (grasp constraints) and ``<contact>`` sections.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

GRIP = "grip"
PREFIX = "arm_"
JOINTS = tuple(f"{PREFIX}j{i}" for i in range(1, 7))
HAND_BODY = f"{PREFIX}hand"
DOWN = np.array([0.0, 0.0, -1.0])
# IK cost of each joint's motion.  Hand-down poses never need the forearm roll (j4 = 0 solves them
# all), and near the wrist singularity (j5 = 0, forearm vertical) an unweighted solver would swap
# yaw between j4 and j6 and flip the wrist; so j4 is made expensive.
JOINT_WEIGHTS = (1.0, 1.0, 1.0, 0.05, 1.0, 1.0)


@dataclass(frozen=True)
class Link:
    """One revolute joint and the capsule link it moves (frame: joint at the body origin)."""

    axis: tuple[float, float, float]
    offset: float  # m, along the parent's z axis from the parent joint to this joint
    length: float  # m, capsule from this joint along +z
    radius: float  # m
    mass: float  # kg
    limits: tuple[float, float]  # rad
    damping: float  # N m s / rad, joint friction of the gearbox
    armature: float  # kg m^2, reflected rotor inertia
    kp: float  # N m / rad
    kv: float  # N m s / rad
    torque: float  # N m, motor limit (servo plus gravity compensation)


def _default_links() -> tuple[Link, ...]:
    # Pitch axes are -x so that positive angles bend the arm forward (towards +y at zero yaw).
    # Masses are those of a light aluminium arm of 1 m reach (about 12 kg moving).
    pitch = (-1.0, 0.0, 0.0)
    roll = (0.0, 0.0, 1.0)
    return (
        Link(roll, 0.10, 0.20, 0.055, 4.0, (-2.9, 2.9), 8.0, 0.15, 2500.0, 160.0, 150.0),  # base yaw
        Link(pitch, 0.20, 0.50, 0.045, 3.0, (-1.2, 2.2), 8.0, 0.15, 2500.0, 160.0, 150.0),  # shoulder
        Link(pitch, 0.50, 0.40, 0.035, 2.0, (-0.3, 2.9), 4.0, 0.08, 1200.0, 60.0, 80.0),  # elbow
        Link(roll, 0.40, 0.10, 0.030, 0.8, (-3.0, 3.0), 1.0, 0.03, 250.0, 8.0, 20.0),  # forearm roll
        Link(pitch, 0.10, 0.06, 0.028, 0.6, (-2.2, 2.2), 1.0, 0.03, 250.0, 8.0, 20.0),  # wrist pitch
        Link(roll, 0.06, 0.02, 0.030, 0.3, (-6.0, 6.0), 0.5, 0.01, 120.0, 3.0, 10.0),  # flange roll
    )


@dataclass(frozen=True)
class ArmParams:
    base: tuple[float, float, float] = (0.0, -0.55, 0.0)  # base on the table-top plane, beside the table
    links: tuple[Link, ...] = field(default_factory=_default_links)
    palm: tuple[float, float, float] = (0.022, 0.022, 0.015)  # half sizes of the palm box, m
    palm_mass: float = 0.3  # kg
    finger_length: float = 0.05  # m, palm bottom to the grip point
    finger_thickness: float = 0.006  # m
    finger_gap: float = 0.010  # m, clear gap between the finger pads (the rope passes through it)
    pad_half_length: float = 0.012  # m, along the rope: the pads hold about 2.4 cm of it
    home: tuple[float, ...] = (0.0, 0.35, 1.9, 0.0, 0.9, 0.0)  # rad, comfortable posture, hand down
    park: tuple[float, ...] = (0.0, -0.6, 2.6, 0.0, 1.14, 0.0)  # rad, folded back, out of the camera's view
    rope: str = "rope"  # name of the rope flexcomp
    rope_vertices: int = 81  # 0: no rope, no grasp constraints
    rope_pinned: tuple[int, ...] = (0, 1)  # pinned vertices have no body of their own
    rope_radius: float = 0.003  # m
    grasp_solref: tuple[float, float] = (0.01, 1.0)  # stiff, critically damped attachment


@dataclass(frozen=True)
class ArmXML:
    worldbody: str
    actuator: str
    equality: str
    contact: str

    def sections(self) -> tuple[str, ...]:
        """The top-level ``<equality>`` and ``<contact>`` sections (``build_mjcf``'s ``sections``)."""
        return tuple(
            f"<{tag}>{body}</{tag}>" for tag, body in (("equality", self.equality), ("contact", self.contact)) if body
        )


def vertex_body(params: ArmParams, i: int) -> str:
    return f"{params.rope}_{i}"


def grasp_constraint(i: int) -> str:
    return f"{PREFIX}grasp_{i}"


def free_vertices(params: ArmParams) -> list[int]:
    return [i for i in range(params.rope_vertices) if i not in params.rope_pinned]


def _hand_xml(p: ArmParams) -> str:
    """Palm, two finger pads either side of the site's x axis (the rope runs along it between
    them), and the grip site between their tips.

    Only the fingers collide (with the rope and the table): the rest of the arm stays above the
    rope and must not drag over it.
    """
    px, py, pz = p.palm
    reach = 2 * pz + p.finger_length  # flange to grip point
    side = (p.finger_gap + p.finger_thickness) / 2
    # The pads end 1 mm below the grip point: they embrace the rope without touching the table.
    half = (p.finger_length + 0.001) / 2
    fingers = "".join(
        f'<geom name="{PREFIX}finger_{n}" type="box" pos="0 {s * side} {2 * pz + half}" '
        f'size="{p.pad_half_length} {p.finger_thickness / 2} {half}" mass="0.03" rgba="0.2 0.2 0.2 1" '
        f'contype="1" conaffinity="1" condim="3" friction="0.9"/>'
        for n, s in (("l", 1), ("r", -1))
    )
    return (
        f'<body name="{HAND_BODY}" pos="0 0 {p.links[-1].length}" gravcomp="1">'
        f'<geom name="{PREFIX}palm" type="box" size="{px} {py} {pz}" pos="0 0 {pz}" mass="{p.palm_mass}" '
        f'rgba="0.3 0.3 0.35 1" contype="0" conaffinity="0"/>'
        f"{fingers}"
        f'<site name="{GRIP}" pos="0 0 {reach}" size="0.004" rgba="0 1 0 1"/>'
        f"</body>"
    )


def _links_xml(p: ArmParams) -> str:
    """The serial chain, innermost body last in the loop so that each link wraps its child."""
    inner = _hand_xml(p)
    for k in range(len(p.links) - 1, -1, -1):
        link = p.links[k]
        axis = " ".join(map(str, link.axis))
        inner = (
            f'<body name="{PREFIX}link{k + 1}" pos="0 0 {link.offset}" gravcomp="1">'
            f'<joint name="{JOINTS[k]}" type="hinge" axis="{axis}" range="{link.limits[0]} {link.limits[1]}" '
            f'limited="true" damping="{link.damping}" armature="{link.armature}" actuatorgravcomp="true" '
            f'actuatorfrcrange="{-link.torque} {link.torque}"/>'
            f'<geom type="capsule" fromto="0 0 0 0 0 {link.length}" size="{link.radius}" mass="{link.mass}" '
            f'rgba="0.75 0.75 0.78 1" contype="0" conaffinity="0"/>'
            f"{inner}</body>"
        )
    return inner


def arm_xml(params: ArmParams | None = None) -> ArmXML:
    """MJCF snippets of the arm: ``worldbody`` body tree, ``actuator``, ``equality``, ``contact``."""
    p = params or ArmParams()
    if len(p.links) != 6:
        raise ValueError("the arm has six joints")
    base = " ".join(map(str, p.base))
    worldbody = (
        f'<body name="{PREFIX}base" pos="{base}">'
        f'<geom name="{PREFIX}pedestal" type="cylinder" size="0.08 {p.links[0].offset / 2}" '
        f'pos="0 0 {p.links[0].offset / 2}" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>'
        f"{_links_xml(p)}</body>"
    )
    # inheritrange: the servo set-points are bounded by the joint limits
    actuator = "".join(
        f'<position name="{PREFIX}a{k + 1}" joint="{j}" kp="{link.kp}" kv="{link.kv}" inheritrange="1"/>'
        for k, (j, link) in enumerate(zip(JOINTS, p.links))
    )
    # Anchor at the vertex centre; the hand-side anchor is written at grasp time (Hand.grasp).
    solref = " ".join(map(str, p.grasp_solref))
    equality = "".join(
        f'<connect name="{grasp_constraint(i)}" body1="{vertex_body(p, i)}" body2="{HAND_BODY}" '
        f'anchor="0 0 0" active="false" solref="{solref}"/>'
        for i in free_vertices(p)
    )
    return ArmXML(worldbody=worldbody, actuator=actuator, equality=equality, contact="")


def scene_mjcf(arm: ArmXML, table_half: float = 0.4, timestep: float = 0.004) -> str:
    """A bare table with the arm, without rope (the arm must be built with ``rope_vertices=0``)."""
    if arm.equality:
        raise ValueError("grasp constraints need a rope: build the arm with rope_vertices=0")
    return f"""<mujoco model="arm on a table">
  <compiler angle="radian"/>
  <option timestep="{timestep}" integrator="discrete"/>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="table" type="box" size="{table_half} {table_half} 0.02" pos="0 0 -0.02"/>
    {arm.worldbody}
  </worldbody>
  <actuator>{arm.actuator}</actuator>
</mujoco>"""


# --------------------------------------------------------------------------- kinematics


def _ids(model: mujoco.MjModel, joints: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """qpos addresses, dof addresses and joint ids of the named hinge joints."""
    jid = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joints])
    if (jid < 0).any():
        raise KeyError(f"missing joints among {joints}")
    return model.jnt_qposadr[jid], model.jnt_dofadr[jid], jid


def site_yaw(data: mujoco.MjData, site: int) -> float:
    """Angle about the vertical of the site's x axis (the rope tangent between the fingers)."""
    r = data.site_xmat[site].reshape(3, 3)
    return float(np.arctan2(r[1, 0], r[0, 0]))


def down_quat(yaw: float) -> np.ndarray:
    """Orientation (w, x, y, z) with z pointing down and x at ``yaw`` about the vertical."""
    # Rz(yaw) * Rx(pi)
    return np.array([0.0, np.cos(yaw / 2), np.sin(yaw / 2), 0.0])


def _orientation_error(xmat: np.ndarray, yaw: float | None) -> tuple[np.ndarray, np.ndarray]:
    """World-frame rotation error of a site, and the projector of the rotational Jacobian.

    With no yaw only the z axis is constrained, so the rotation about it is left to the null space.
    """
    r = xmat.reshape(3, 3)
    if yaw is None:
        z = r[:, 2]
        axis = np.cross(z, DOWN)
        s, c = float(np.linalg.norm(axis)), float(z @ DOWN)
        if s < 1e-9:  # aligned (no error) or upside down (any horizontal axis will do)
            axis, s = r[:, 0], 1.0
        return axis / s * np.arctan2(s, c), np.eye(3) - np.outer(z, z)
    current, inverse, delta = np.zeros(4), np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(current, xmat.ravel())
    mujoco.mju_negQuat(inverse, current)
    mujoco.mju_mulQuat(delta, down_quat(yaw), inverse)
    err = np.zeros(3)
    mujoco.mju_quat2Vel(err, delta, 1.0)  # shortest rotation, world frame
    return err, np.eye(3)


class IKError(RuntimeError):
    def __init__(self, message: str, q: np.ndarray) -> None:
        super().__init__(message)
        self.q = q


def solve_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    target_pos: Sequence[float],
    target_down: bool = True,
    yaw: float | None = None,
    *,
    joints: Sequence[str] = JOINTS,
    site: str = GRIP,
    q_init: np.ndarray | None = None,
    q_rest: Sequence[float] | None = None,
    weights: Sequence[float] | None = None,
    scratch: mujoco.MjData | None = None,
    iterations: int = 200,
    tol_pos: float = 1e-4,
    tol_rot: float = 1e-3,
    rot_weight: float = 0.5,
    damping: float = 0.01,
    null_gain: float = 0.05,
    max_step: float = 0.25,
    strict: bool = False,
) -> np.ndarray:
    """Joint angles (6,) putting ``site`` at ``target_pos``, z down (and x at ``yaw``) if asked.

    Damped least squares on ``mj_jacSite``, iterated on ``scratch`` (a copy of ``data``'s state),
    so the live simulation is untouched.  Joint limits clip every iterate; the null-space term pulls
    towards ``q_rest`` (the comfortable posture), which also picks the free rotation about the
    vertical when ``yaw`` is None.  ``weights`` scale each joint's share of the motion (default
    :data:`JOINT_WEIGHTS` for our arm).  With ``strict``, raises :class:`IKError` if not converged.
    """
    qadr, dadr, jid = _ids(model, joints)
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    work = scratch if scratch is not None else mujoco.MjData(model)
    work.qpos[:] = data.qpos
    work.mocap_pos[:], work.mocap_quat[:] = data.mocap_pos, data.mocap_quat
    lo, hi = model.jnt_range[jid, 0], model.jnt_range[jid, 1]
    q = np.clip(np.array(data.qpos[qadr] if q_init is None else q_init, dtype=float), lo, hi)
    rest = q.copy() if q_rest is None else np.asarray(q_rest, dtype=float)
    target = np.asarray(target_pos, dtype=float)
    if weights is None:
        weights = JOINT_WEIGHTS if tuple(joints) == JOINTS else np.ones(len(joints))
    w = np.asarray(weights, dtype=float)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    best, best_cost = q.copy(), np.inf
    for _ in range(iterations):
        work.qpos[qadr] = q
        mujoco.mj_kinematics(model, work)
        mujoco.mj_comPos(model, work)
        e_pos = target - work.site_xpos[sid]
        rows, errs = [jacp], [e_pos]
        mujoco.mj_jacSite(model, work, jacp, jacr, sid)
        e_rot = np.zeros(3)
        if target_down:
            e_rot, project = _orientation_error(work.site_xmat[sid], yaw)
            rows.append(rot_weight * project @ jacr)
            errs.append(rot_weight * e_rot)
        pos_err, rot_err = float(np.linalg.norm(e_pos)), float(np.linalg.norm(e_rot))
        cost = pos_err + rot_weight * rot_err
        if cost < best_cost:
            best, best_cost = q.copy(), cost
        if pos_err < tol_pos and rot_err < tol_rot:
            return q
        jac = np.vstack(rows)[:, dadr]
        err = np.concatenate(errs)
        pinv = w[:, None] * jac.T @ np.linalg.inv((jac * w) @ jac.T + damping**2 * np.eye(len(err)))
        dq = pinv @ err + (np.eye(len(q)) - pinv @ jac) @ (null_gain * (rest - q))
        norm = np.linalg.norm(dq)
        if norm > max_step:  # far targets: walk there instead of jumping across the workspace
            dq *= max_step / norm
        q = np.clip(q + dq, lo, hi)
    if strict:
        raise IKError(f"IK did not converge to {target} (residual {best_cost:.2e})", best)
    return best


# --------------------------------------------------------------------------- hand


class Hand:
    """The attachment grasp: the rope is held only if the fingertip is at the chosen vertex.

    Then every free vertex between the pads (the chosen one and its neighbours within
    :attr:`ArmParams.pad_half_length` along the fingers) is connected to the hand where it is, so
    the held piece turns with the hand as between real pads.
    """

    def __init__(self, params: ArmParams | None = None) -> None:
        self.params = params or ArmParams()
        self.tolerance = 1.5 * self.params.rope_radius + 0.002  # m, grip site to vertex centre
        self.held: int | None = None
        self.attached: list[int] = []  # vertices connected to the hand
        self._live: tuple[mujoco.MjData, list[int]] | None = None

    def _vertex_positions(self, model: mujoco.MjModel, data: mujoco.MjData) -> dict[int, np.ndarray]:
        body = {i: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, vertex_body(self.params, i)) for i in
                free_vertices(self.params)}  # fmt: skip
        return {i: data.xpos[b] for i, b in body.items() if b >= 0}

    def distance(self, model: mujoco.MjModel, data: mujoco.MjData, vertex_index: int) -> float:
        """Distance (m) from the grip site to the centre of rope vertex ``vertex_index``."""
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, vertex_body(self.params, vertex_index))
        if body < 0:
            raise KeyError(f"rope vertex {vertex_index} has no body (pinned or out of range)")
        return float(np.linalg.norm(data.xpos[body] - data.site(GRIP).xpos))

    def between_pads(self, model: mujoco.MjModel, data: mujoco.MjData) -> list[int]:
        """Free rope vertices whose centres are inside the space between the finger pads' tips."""
        p, site = self.params, data.site(GRIP)
        frame = site.xmat.reshape(3, 3)
        # Along the pads, across the gap (a rope pressed into a pad still counts), and height.
        bound = np.array([p.pad_half_length, p.finger_gap / 2 + 0.5 * p.rope_radius, self.tolerance])
        positions = self._vertex_positions(model, data)
        return [i for i, x in positions.items() if np.all(np.abs(frame.T @ (x - site.xpos)) <= bound)]

    def grasp(self, model: mujoco.MjModel, data: mujoco.MjData, vertex_index: int) -> bool:
        """Hold the rope at ``vertex_index`` if the grip site is within :attr:`tolerance` of it."""
        eq = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, grasp_constraint(vertex_index))
        if eq < 0 or self.distance(model, data, vertex_index) > self.tolerance:
            return False
        self.release()
        hand = model.body(HAND_BODY).id
        frame, origin = data.xmat[hand].reshape(3, 3), data.xpos[hand]
        attached = sorted({vertex_index, *self.between_pads(model, data)})
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, grasp_constraint(i)) for i in attached]
        for e in ids:
            # Attach where the vertex is now, in the hand frame: the rope does not jump into the
            # fingers.  (mj_setConst would recompute this anchor from qpos0: not while holding.)
            model.eq_data[e, 0:3] = 0.0
            model.eq_data[e, 3:6] = frame.T @ (data.xpos[model.eq_obj1id[e]] - origin)
            data.eq_active[e] = 1
        self.held, self.attached, self._live = vertex_index, attached, (data, ids)
        return True

    def release(self) -> None:
        if self._live is not None:
            data, ids = self._live
            data.eq_active[ids] = 0
        self.held, self.attached, self._live = None, [], None


# --------------------------------------------------------------------------- control


StepFn = Callable[[], None]


def _min_jerk(s: float) -> float:
    return s**3 * (10 - 15 * s + 6 * s**2)


class ArmController:
    """Cartesian paths for the grip site, followed with joint-space position servos.

    Every control period the next waypoint is solved by IK (seeded by the previous solution) and
    sent to the position actuators, with a velocity feed-forward that cancels the servo damping
    (``ctrl = q + (kv + damping) / kp * qdot``), so the hand does not lag on the path.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arm_joint_names: Sequence[str] = JOINTS,
        *,
        site: str = GRIP,
        control_dt: float = 0.02,
        step_fn: StepFn | None = None,
    ) -> None:
        self.model, self.data, self.joints = model, data, tuple(arm_joint_names)
        self.qadr, self.dadr, self.jid = _ids(model, self.joints)
        self.site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
        self.site_name = site
        self.actuators = self._actuators(self.jid)
        kp = model.actuator_gainprm[self.actuators, 0]
        kv = -model.actuator_biasprm[self.actuators, 2]
        self.lead = (kv + model.dof_damping[self.dadr]) / kp  # s, velocity feed-forward
        self.substeps = max(1, int(round(control_dt / model.opt.timestep)))
        self.control_dt = self.substeps * model.opt.timestep
        self.step_fn = step_fn or (lambda: mujoco.mj_step(model, data))
        self.scratch = mujoco.MjData(model)
        self.rest = np.array(data.qpos[self.qadr])
        self.q_cmd = np.array(data.qpos[self.qadr])
        self.pos_cmd = data.site_xpos[self.site].copy()
        self.yaw_cmd = site_yaw(data, self.site)

    def _actuators(self, jid: np.ndarray) -> np.ndarray:
        by_joint = {
            int(self.model.actuator_trnid[a, 0]): a
            for a in range(self.model.nu)
            if self.model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
        }
        missing = [self.joints[k] for k, j in enumerate(jid) if int(j) not in by_joint]
        if missing:
            raise KeyError(f"no position actuator on {missing}")
        return np.array([by_joint[int(j)] for j in jid])

    def reset(self, q: Sequence[float]) -> None:
        """Put the arm at rest at ``q`` (the only place where the arm's qpos is written)."""
        self.data.qpos[self.qadr] = q
        self.data.qvel[self.dadr] = 0.0
        self.data.ctrl[self.actuators] = q
        mujoco.mj_forward(self.model, self.data)
        self.rest = np.array(q, dtype=float)
        self.q_cmd = np.array(q, dtype=float)
        self.pos_cmd = self.data.site_xpos[self.site].copy()
        self.yaw_cmd = site_yaw(self.data, self.site)

    def ik(self, target: np.ndarray, yaw: float, q_init: np.ndarray) -> np.ndarray:
        return solve_ik(
            self.model, self.data, target, True, yaw, joints=self.joints, site=self.site_name,
            q_init=q_init, q_rest=self.rest, scratch=self.scratch, iterations=50,
        )  # fmt: skip

    def _hold(self, q: np.ndarray, qdot: np.ndarray) -> None:
        # Bounded feed-forward: an IK jump must not turn into a torque spike.
        self.data.ctrl[self.actuators] = q + self.lead * np.clip(qdot, -3.0, 3.0)
        for _ in range(self.substeps):
            self.step_fn()

    def hold(self, seconds: float) -> None:
        """Keep the last command for ``seconds`` of simulated time."""
        for _ in range(int(round(seconds / self.control_dt))):
            self._hold(self.q_cmd, np.zeros(len(self.joints)))

    def error(self, target: np.ndarray, yaw: float) -> tuple[float, float]:
        """Position (m) and orientation (rad) error of the grip site now."""
        e_rot, _ = _orientation_error(self.data.site_xmat[self.site], yaw)
        return float(np.linalg.norm(target - self.data.site_xpos[self.site])), float(np.linalg.norm(e_rot))

    def move_to(
        self,
        target: Sequence[float],
        yaw: float | None = None,
        speed: float = 0.1,
        step_fn: StepFn | None = None,
        *,
        turn_speed: float = 0.8,
        tol: float = 0.003,
        tol_rot: float = np.radians(3.0),
        timeout: float | None = None,
    ) -> bool:
        """Move the grip site along a straight line to ``target``, hand down, at ``speed`` (m/s) peak.

        ``yaw`` (rad) turns the fingers on the way at ``turn_speed`` (rad/s) peak; None keeps the
        commanded yaw.  A ``step_fn`` given here replaces the controller's from now on.  Returns
        whether the site came within ``tol`` and ``tol_rot`` before ``timeout`` (s of sim time).
        """
        if step_fn is not None:
            self.step_fn = step_fn
        goal = np.asarray(target, dtype=float)
        start, yaw0 = self.pos_cmd.copy(), self.yaw_cmd
        yaw1 = yaw0 if yaw is None else float(yaw)
        # Minimum-jerk timing peaks at 1.875 x the mean speed.
        duration = 1.875 * max(np.linalg.norm(goal - start) / speed, abs(yaw1 - yaw0) / turn_speed)
        ticks = max(1, int(np.ceil(duration / self.control_dt)))
        q = self.q_cmd
        for k in range(1, ticks + 1):
            s = _min_jerk(k / ticks)
            q_next = self.ik(start + s * (goal - start), yaw0 + s * (yaw1 - yaw0), q)
            self._hold(q_next, (q_next - q) / self.control_dt)
            q = q_next
        self.q_cmd, self.pos_cmd, self.yaw_cmd = q, goal, yaw1
        return self._settle(lambda: self.error(goal, yaw1), tol, tol_rot, timeout)

    def _settle(
        self, error: Callable[[], tuple[float, float]], tol: float, tol_rot: float, timeout: float | None
    ) -> bool:
        """Hold the last command until the error is within tolerance and the arm is still."""
        zero = np.zeros(len(self.joints))
        for _ in range(int(np.ceil((2.0 if timeout is None else timeout) / self.control_dt))):
            pos_err, rot_err = error()
            if pos_err < tol and rot_err < tol_rot and np.abs(self.data.qvel[self.dadr]).max() < 0.02:
                return True
            self._hold(self.q_cmd, zero)
        pos_err, rot_err = error()
        return pos_err < tol and rot_err < tol_rot

    def move_joints(self, q: Sequence[float], joint_speed: float = 0.6, timeout: float | None = None) -> bool:
        """Joint-space move to ``q`` (e.g. :attr:`ArmParams.park`), ``joint_speed`` rad/s peak."""
        goal, start = np.asarray(q, dtype=float), self.q_cmd.copy()
        ticks = max(1, int(np.ceil(1.875 * np.abs(goal - start).max() / joint_speed / self.control_dt)))
        prev = start
        for k in range(1, ticks + 1):
            now = start + _min_jerk(k / ticks) * (goal - start)
            self._hold(now, (now - prev) / self.control_dt)
            prev = now
        self.q_cmd = goal
        self.scratch.qpos[:] = self.data.qpos
        self.scratch.qpos[self.qadr] = goal
        mujoco.mj_kinematics(self.model, self.scratch)
        self.pos_cmd = self.scratch.site_xpos[self.site].copy()
        self.yaw_cmd = site_yaw(self.scratch, self.site)

        def error() -> tuple[float, float]:  # joint error (rad) in the place of the position error
            return float(np.abs(self.data.qpos[self.qadr] - goal).max()), 0.0

        return self._settle(error, 0.003, 1.0, timeout)

    # ----------------------------------------------------------------- runner helpers

    def approach(
        self,
        grasp_xy: Sequence[float],
        yaw: float,
        grasp_z: float = 0.003,
        safe_height: float = 0.08,
        speed: float = 0.1,
        descent_speed: float | None = None,
        turn_speed: float = 0.8,
        slow_height: float | None = None,
    ) -> bool:
        """Go above ``grasp_xy`` at ``safe_height``, turned so that the rope tangent ``yaw`` runs
        between the pads, and descend vertically to ``grasp_z`` (the rope centre: one radius on a
        bare table), at ``descent_speed`` (half ``speed`` if None) over the last ``slow_height``
        m (all the way if None) and at ``speed`` above that.  The fingers turn at ``turn_speed``
        (rad/s) on the way.  The whole arm stays above the hand: the rope is approached from the
        front.

        The fingers are symmetric, so of ``yaw + k pi`` the one that unwinds the flange roll is used.
        """
        x, y = float(grasp_xy[0]), float(grasp_xy[1])
        yaw = self._unwound_yaw(np.array([x, y]), float(yaw))
        above = np.array([x, y, grasp_z + safe_height])
        if self.pos_cmd[2] < above[2]:  # leave the table vertically first
            self.move_to([*self.pos_cmd[:2], above[2]], speed=speed)
        self.move_to(above, yaw, speed=speed, turn_speed=turn_speed)
        if slow_height is not None and slow_height < safe_height:
            self.move_to([x, y, grasp_z + slow_height], speed=speed)
        return self.move_to([x, y, grasp_z], speed=speed / 2 if descent_speed is None else descent_speed)

    def _unwound_yaw(self, xy: np.ndarray, yaw: float) -> float:
        """Of ``yaw + k pi``, the finger yaw at ``xy`` leaving the last joint nearest mid-range.

        With the hand down, yaw changes with the base and flange joints only (rates from the
        rotational Jacobian), and the base angle to ``xy`` is that of the arm's vertical plane.
        """
        jacr = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, None, jacr, self.site)
        rate = jacr[2, self.dadr]
        axis = self.data.xanchor[self.jid[0], :2]
        turn = np.subtract(xy, axis), self.pos_cmd[:2] - axis
        base = np.angle(complex(*turn[0]) / complex(*turn[1]))  # base joint turn to face xy
        q6 = self.q_cmd[-1]
        lo, hi = self.model.jnt_range[self.jid[-1]]
        candidates = [yaw + k * np.pi for k in range(-4, 5)]
        nearby = [c for c in candidates if abs(c - self.yaw_cmd) <= 1.5 * np.pi]
        predicted = [q6 + (c - self.yaw_cmd - rate[0] * base) / rate[-1] for c in nearby]
        return nearby[int(np.argmin([abs(p - (lo + hi) / 2) for p in predicted]))]

    def lift(self, h: float, speed: float = 0.05) -> bool:
        return self.move_to(self.pos_cmd + [0.0, 0.0, h], speed=speed)

    def translate(self, dx: float, dy: float, speed: float = 0.05) -> bool:
        return self.move_to(self.pos_cmd + [dx, dy, 0.0], speed=speed)

    def rotate_about_vertical(self, angle: float, turn_speed: float = 0.5) -> bool:
        """Turn the hand (and what it holds) by ``angle`` rad about the vertical through the grip."""
        return self.move_to(self.pos_cmd, self.yaw_cmd + angle, turn_speed=turn_speed)
