"""Hardware faults: their schedule, the checks that notice them, and a ravel that gets past them."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cv2")

from knotasp.runners.demos import simulate  # noqa: E402
from knotasp.runners.faults import KINDS, Faults, FaultStop, Unreachable, unreadable  # noqa: E402
from knotasp.runners.hand import Manipulator  # noqa: E402
from knotasp.runners.params import PARAMS  # noqa: E402
from knotasp.runners.rig import ArmWorld  # noqa: E402
from knotasp.sim.world import WorldParams  # noqa: E402

from knotasp import sim_commands  # noqa: E402
from knotasp.drawing import draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402

pytestmark = pytest.mark.sim
HEIGHT = WorldParams().camera_height


def test_the_cli_knows_the_same_kinds() -> None:
    assert sim_commands.FAULT_KINDS == KINDS


def test_at_rate_one_every_step_meets_each_kind_once() -> None:
    faults = Faults(("slip", "unreachable"), rate=1.0, seed=4)
    assert not faults.strike("slip")  # nothing before the first step
    for _ in range(3):
        faults.new_step()
        assert [faults.strike("slip") for _ in range(3)] == [True, False, False]
        assert faults.strike("unreachable") and not faults.strike("unreachable")
        assert not faults.strike("drop-frame")  # not enabled
    assert faults.injected == {"slip": 3, "drop-frame": 0, "depth-burst": 0, "unreachable": 3}


def test_a_rate_is_faults_per_step() -> None:
    def hits(rate: float, seed: int) -> list[int]:
        faults = Faults(("drop-frame",), rate=rate, seed=seed)
        out = []
        for _ in range(400):
            faults.new_step()
            out.append(sum(faults.strike("drop-frame") for _ in range(5)))
        return out

    assert set(hits(2.0, 0)) == {2}
    half = hits(0.5, 1)
    assert set(half) == {0, 1} and 160 < sum(half) < 240
    assert hits(0.5, 7) == hits(0.5, 7)  # seeded


def test_bad_faults_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown faults"):
        Faults(("wobble",))
    with pytest.raises(ValueError, match="more than 0"):
        Faults(("slip",), rate=0.0)


def test_a_stop_names_its_fault_and_is_not_counted_recovered() -> None:
    faults = Faults(("unreachable",))
    faults.notice("unreachable")
    faults.notice("unreachable")
    stop = faults.stop("unreachable", "the hand could not grasp the rope")
    assert isinstance(stop, FaultStop) and str(stop).startswith("unreachable: ")
    report = faults.report()
    assert report["stopped_by"] == "unreachable"
    assert report["unreachable"] == {"injected": 0, "detected": 2, "recovered": 1}


@pytest.fixture(scope="module")
def world():
    params = WorldParams()
    w = ArmWorld(params)
    w.lay(draw_curve(resolve_state("overhand"), length=params.length, radius=params.radius), settle=0.5)
    yield w
    w.close()


def test_spoiled_frames_are_noticed_from_their_pixels(world: ArmWorld) -> None:
    rgb, depth = world.render()
    assert unreadable(rgb, depth, HEIGHT) is None  # a good frame of the rope on the table
    faults = Faults(("drop-frame", "depth-burst"), seed=2)
    for share, what in ((1.0, "no frame"), (0.0, "black frame")):
        faults.empty_share = share
        kind, why = unreadable(*faults.spoil_frame(rgb, depth), HEIGHT)
        assert kind == "drop-frame" and what in why
    for _ in range(20):  # any size and place of a burst
        kind, why = unreadable(rgb, faults.burst(depth), HEIGHT)
        assert kind == "depth-burst", why
    noisy = depth + np.random.default_rng(0).normal(0.0, 0.001, depth.shape).astype(depth.dtype)
    assert unreadable(rgb, noisy, HEIGHT) is None  # the sensor's own noise is no burst


def test_a_look_takes_a_spoiled_picture_again(world: ArmWorld) -> None:
    world.faults = Faults(("drop-frame", "depth-burst"), rate=1.0)
    world.new_step()
    obs, _ = world.look(settle=0.1)  # a dropped frame, then a burst, then a good one
    assert obs.state == resolve_state("overhand")
    assert world.faults.injected == world.faults.detected == {**dict.fromkeys(KINDS, 0), "drop-frame": 1,
                                                               "depth-burst": 1}  # fmt: skip
    world.faults = Faults(("drop-frame",), rate=10.0)
    world.new_step()
    with pytest.raises(FaultStop, match="drop-frame: no readable frame in 5 pictures"):
        world.look(settle=0.1)
    assert world.faults.report()["stopped_by"] == "drop-frame"


def test_a_refused_target_is_asked_again_and_a_slip_is_felt(world: ArmWorld) -> None:
    said: list[str] = []
    world.faults = Faults(("unreachable", "slip"), rate=1.0)
    obs, _ = world.look(settle=0.1)
    hand = Manipulator(world, PARAMS, lambda caption: world.look()[0], said.append)
    xy, top = obs.snap(obs.point(0.5 * obs.length))
    world.new_step()
    with pytest.raises(Unreachable):  # the controller refuses, before the arm moves
        world.pick(xy, 0.0, top)
    world.new_step()
    assert hand.pick(xy, top, obs.tangent(0.5 * obs.length))  # refused once, then reached
    assert world.faults.detected["unreachable"] == 1 and "IK failure" in said[0]
    assert not world.carry([np.array([0.0, 0.03])])  # the rope slipped out on the way: stopped
    assert not world.holding() and world.faults.injected["slip"] == 1
    world.let_go()


def test_the_overhand_ravel_gets_past_camera_and_reach_faults_at_one_per_step() -> None:
    """``knotasp simulate ravel overhand --fix-left --seed 3 --faults drop-frame,depth-burst,unreachable``:
    every fault injected is noticed and got past, and the rope still ends straight.  (Slip is
    left out: the ravel does not yet get past it reliably, docs/runner.md "Faults".)"""
    kinds = ("drop-frame", "depth-burst", "unreachable")
    report = simulate("ravel", resolve_state("overhand"), fix_left=True, seed=3, faults=kinds, fault_rate=1.0)
    faults = report["faults"]
    for kind in kinds:
        counts = faults[kind]
        assert counts["injected"] >= 1 and counts["detected"] == counts["recovered"] == counts["injected"], faults
    assert faults["stopped_by"] is None
    assert report["true_final"] == "E_l-E_r" and report["success"], report
