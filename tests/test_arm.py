"""The one-handed arm: reach from above, honest grasp, lift and release of a rope vertex."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from knotasp.sim.arm import (  # noqa: E402
    GRIP,
    ArmController,
    ArmParams,
    Hand,
    arm_xml,
    scene_mjcf,
    solve_ik,
)
from knotasp.sim.world import ROPE, WorldParams, build_mjcf  # noqa: E402

pytestmark = pytest.mark.sim

VERTEX = 40  # the middle of the rope


def tilt_degrees(data: mujoco.MjData, site: int) -> float:
    """Angle between the grip site's z axis and straight down."""
    return float(np.degrees(np.arccos(np.clip(-data.site_xmat[site][8], -1.0, 1.0))))


@pytest.fixture(scope="module")
def bare() -> tuple[mujoco.MjModel, mujoco.MjData, ArmParams]:
    params = ArmParams(rope_vertices=0)
    model = mujoco.MjModel.from_xml_string(scene_mjcf(arm_xml(params)))
    return model, mujoco.MjData(model), params


def test_reaches_the_table_from_above(bare: tuple[mujoco.MjModel, mujoco.MjData, ArmParams]) -> None:
    model, data, params = bare
    arm = ArmController(model, data)
    arm.reset(params.home)
    lo, hi = model.jnt_range[arm.jid].T
    rng = np.random.default_rng(5)
    errors, tilts = [], []
    for _ in range(10):
        xy, yaw = rng.uniform(-0.3, 0.3, 2), rng.uniform(-np.pi, np.pi)
        assert arm.approach(xy, yaw, grasp_z=0.003)
        q = data.qpos[arm.qadr]
        errors.append(np.linalg.norm(data.site_xpos[arm.site] - [*xy, 0.003]))
        assert errors[-1] < 0.003
        tilts.append(tilt_degrees(data, arm.site))
        assert tilts[-1] < 5.0
        assert np.all(q >= lo - 1e-3) and np.all(q <= hi + 1e-3)
    print(
        f"\nreach, 10 points: max error {1000 * max(errors):.2f} mm, mean {1000 * np.mean(errors):.2f} mm, "
        f"max tilt {max(tilts):.2f} deg"
    )


def test_ik_respects_limits_and_leaves_the_simulation_alone(
    bare: tuple[mujoco.MjModel, mujoco.MjData, ArmParams],
) -> None:
    model, data, params = bare
    mujoco.mj_resetData(model, data)
    data.qpos[:6] = params.home
    mujoco.mj_forward(model, data)
    before = data.qpos.copy()
    site = model.site(GRIP).id
    check = mujoco.MjData(model)
    for target, yaw in (([0.3, 0.3, 0.003], 0.7), ([-0.3, -0.3, 0.003], None), ([0.0, 0.3, 0.15], -2.0)):
        q = solve_ik(model, data, target, True, yaw, q_rest=params.home, strict=True)
        assert np.all(q >= model.jnt_range[:6, 0]) and np.all(q <= model.jnt_range[:6, 1])
        check.qpos[:6] = q
        mujoco.mj_kinematics(model, check)
        assert np.linalg.norm(check.site_xpos[site] - target) < 1e-3
        assert tilt_degrees(check, site) < 0.5
    assert np.array_equal(data.qpos, before)
    out_of_reach = [0.0, 1.5, 0.003]
    with pytest.raises(RuntimeError):
        solve_ik(model, data, out_of_reach, strict=True)


def tangent_degrees(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Direction of the rope about the vertical at the grasped vertex."""
    a, b = (data.xpos[model.body(f"{ROPE}_{VERTEX + k}").id] for k in (-1, 1))
    return float(np.degrees(np.arctan2(b[1] - a[1], b[0] - a[0])))


@pytest.fixture(scope="module")
def rope_run() -> dict[str, float | bool]:
    """The arm beside the rope world: refuse, grasp, lift, release; with timings."""
    world = WorldParams()
    params = ArmParams(rope=ROPE, rope_vertices=world.vertices, rope_radius=world.radius)
    arm_snippets = arm_xml(params)
    xml = build_mjcf(world, (arm_snippets.worldbody,), (arm_snippets.actuator,), arm_snippets.sections())
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.mocap_pos[0] = [-0.38, 0.0, world.radius]  # the straight rope on the table, from x = -0.38
    mujoco.mj_forward(model, data)
    arm, hand = ArmController(model, data), Hand(params)
    arm.reset(params.home)
    mujoco.mj_step(model, data, nstep=250)  # let the rope settle on the table
    vertex = model.body(f"{ROPE}_{VERTEX}").id
    rest = data.xpos[vertex].copy()
    out: dict[str, float | bool] = {"rest_z": float(rest[2])}

    arm.move_to([*rest[:2], rest[2] + 0.02], yaw=0.0)
    out["refused_above"] = not hand.grasp(model, data, VERTEX)
    out["refused_pinned"] = not hand.grasp(model, data, 1)
    out["refused_neighbour"] = not hand.grasp(model, data, VERTEX + 3)
    out["descended"] = arm.move_to(rest, speed=0.05)
    out["accepted"] = hand.grasp(model, data, VERTEX)
    out["active"] = bool(data.eq_active[model.equality(f"arm_grasp_{VERTEX}").id])
    out["lifted"] = arm.lift(0.08)
    out["lift_z"] = float(data.xpos[vertex][2])
    out["lift_gap"] = float(np.linalg.norm(data.xpos[vertex] - data.site_xpos[arm.site]))
    out["moved"] = arm.translate(0.0, 0.05)
    out["moved_y"] = float(data.xpos[vertex][1] - rest[1])
    out["held_piece"] = len(hand.attached)
    before = tangent_degrees(model, data)
    out["rotated"] = arm.rotate_about_vertical(np.radians(30.0))
    out["turn"] = tangent_degrees(model, data) - before
    hand.release()
    arm.hold(1.5)
    out["dropped_z"] = float(data.xpos[vertex][2])
    return out


def test_grasp_needs_the_fingertip_at_the_vertex(rope_run: dict[str, float | bool]) -> None:
    assert rope_run["refused_above"] and rope_run["refused_pinned"] and rope_run["refused_neighbour"]
    assert rope_run["descended"] and rope_run["accepted"] and rope_run["active"]


def test_lifting_moving_turning_the_hand_carries_the_rope_and_release_drops_it(
    rope_run: dict[str, float | bool],
) -> None:
    assert rope_run["lifted"] and rope_run["moved"]
    assert rope_run["lift_z"] > rope_run["rest_z"] + 0.07
    assert rope_run["lift_gap"] < 0.005
    assert abs(rope_run["moved_y"] - 0.05) < 0.005
    assert rope_run["held_piece"] == 3  # the vertex and its neighbours between the pads
    assert rope_run["rotated"] and 20.0 < rope_run["turn"] < 31.0  # the held piece turns with the hand
    assert rope_run["dropped_z"] < 3 * WorldParams().radius
