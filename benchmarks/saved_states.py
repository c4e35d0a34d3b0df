"""The rope of a trial saved where a ravel first meets a state, and the runner's run from there.

    MUJOCO_GL=egl python benchmarks/saved_states.py capture --state "1u- 1l-" --seeds 0,4 --dir /tmp/kinks
    MUJOCO_GL=egl python benchmarks/saved_states.py replay --state "1u- 1l-" --seeds 0,4 --dir /tmp/kinks \
        [--set pull_most=0.05 ...]

``capture`` runs the ravel of ``--knot`` on each seed's trial rope and start (``knotasp trials``)
until its first step planned from ``--state`` (compared relabelled), and saves the simulator's
whole state there (``mj_getState``) as ``DIR/SEED.npy``.  ``replay`` sets that state in a fresh
world of the same seed and lets the runner of today's code go from ``--state`` to the straight
rope (with ``--first-step``, through its first step only: did it reach the planned state), so
that one hard step can be tried on the ropes trials really reach, many times, without the steps
before it, with the runner's parameters as ``--set`` gives them.  Each line gives the
true final state, the steps' increments and retries, and the wall and simulated time; a seed
whose ravel never meets the state is reported and skipped.  ``free_end_m`` is the true length
of rope from the first step's end to its nearest crossing at the saved state: an end longer
than the loop it must be laid in is the failure docs/runner.md, session 29, measures.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from knotasp.runners.demos import STRAIGHT, placed  # noqa: E402
from knotasp.runners.execute import Runner, first_plan  # noqa: E402
from knotasp.runners.params import RunnerParams, with_settings  # noqa: E402
from knotasp.runners.rig import ArmWorld  # noqa: E402
from knotasp.runners.trials import TRIAL_START, trial_params  # noqa: E402
from knotasp.sim.truth import passage_arcs, true_state  # noqa: E402

from knotasp.drawing import draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State  # noqa: E402
from knotasp.planner import Problem  # noqa: E402
from knotasp.polyline import arc_length  # noqa: E402
from knotasp.sim_commands import runner_setting  # noqa: E402
from knotasp.solver import Setting  # noqa: E402

RAVEL = Setting(("UO_IV",), fixed=("left",), one_hand=True)
SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


class Reached(Exception):
    """The ravel is about to execute a step planned from the state looked for (or, replaying
    one step, has executed it)."""


def trial_world(knot: State, seed: int) -> ArmWorld:
    params = trial_params(seed)
    world = ArmWorld(params)
    drawing = draw_curve(knot, length=params.length, radius=params.radius)
    world.lay(placed(drawing, seed, TRIAL_START, params), settle=1.0)  # as runners.demos.simulate lays it
    return world


def capture(knot: State, state: State, seed: int, path: Path) -> str:
    world = trial_world(knot, seed)
    runner = Runner(world, RAVEL, STRAIGHT, "shape")
    original = runner.execute_step

    def execute_step(step, planned, obs, caption, expected=None):
        if planned.relabelled() == state.relabelled():
            saved = np.empty(mujoco.mj_stateSize(world.model, SPEC))
            mujoco.mj_getState(world.model, world.data, saved, SPEC)
            np.save(path, saved)
            raise Reached
        return original(step, planned, obs, caption, expected)

    runner.execute_step = execute_step
    plan = first_plan(Problem(knot, STRAIGHT, RAVEL, identity="shape"))
    try:
        result = runner.run(plan)
    except Reached:
        return f"saved at {state.ascii()} (true {true_state(world.vertices()).ascii()})"
    finally:
        world.close()
    return f"never met {state.ascii()}: {result.message}"


def free_end(vertices: np.ndarray, end: str) -> float:
    """True length (m) of rope from the end ``end`` ("left" or "right") to its nearest crossing
    in the table's projection: how far a step on that end must take it (0 if none)."""
    arcs = passage_arcs(vertices)
    if not arcs:
        return 0.0
    return float(arc_length(vertices[:, :2])[-1] - arcs[-1]) if end == "right" else arcs[0]


def _stop(world: ArmWorld, steps: int) -> None:
    raise Reached


def replay(knot: State, state: State, seed: int, path: Path, params: RunnerParams, first_step: bool = False) -> dict:
    world = trial_world(knot, seed)
    mujoco.mj_setState(world.model, world.data, np.load(path), SPEC)
    mujoco.mj_forward(world.model, world.data)
    runner = Runner(world, RAVEL, STRAIGHT, "shape", params=params)
    start, simulated = time.perf_counter(), world.data.time
    plan = runner.plan_from(state)
    end = free_end(world.vertices(), plan.steps[0].end or "right")
    goal = plan.states[1] if first_step else STRAIGHT
    if first_step:  # the run ends when the first step does: with the planned state or another
        runner.between_steps = _stop
    try:
        result = runner.run(plan)
    except Reached:
        result = runner.result
    true = true_state(world.vertices())
    row = {
        "seed": seed,
        "success": true.relabelled() == goal.relabelled(),
        "true": true.ascii(),
        "seen": result.steps[-1].after.ascii() if result.steps and result.steps[-1].after else None,
        "free_end_m": round(end, 3),
        "message": result.message,
        "steps": [(r.step.op, r.increments, r.retries) for r in result.steps],
        "wall_s": round(time.perf_counter() - start, 1),
        "simulated_s": round(world.data.time - simulated, 1),
    }
    world.close()
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("capture", "replay"))
    parser.add_argument("--knot", default="overhand")
    parser.add_argument("--state", default="1u- 1l-")
    parser.add_argument("--seeds", default="0")
    parser.add_argument("--dir", default="saved_states")
    parser.add_argument("--json", action="store_true", help="one JSON object per seed")
    parser.add_argument("--first-step", action="store_true", help="replay: stop after the first step")
    parser.add_argument("--set", type=runner_setting, action="append", default=[], metavar="NAME=VALUE",
                        help="replay: set a runner parameter (runners/params.py), e.g. pull_most=0.05")  # fmt: skip
    args = parser.parse_args()
    knot, state, folder = resolve_state(args.knot), resolve_state(args.state), Path(args.dir)
    params = with_settings(tuple(args.set))
    folder.mkdir(parents=True, exist_ok=True)
    done, replayed = 0, 0
    for seed in (int(s) for s in args.seeds.split(",")):
        path = folder / f"{seed}.npy"
        if args.mode == "capture":
            print(f"seed {seed}: {capture(knot, state, seed, path)}", flush=True)
            continue
        if not path.exists():
            print(f"seed {seed}: no saved state in {path}", flush=True)
            continue
        row = replay(knot, state, seed, path, params, args.first_step)
        replayed += 1
        done += row["success"]
        print(json.dumps(row) if args.json else f"seed {seed}: {row}", flush=True)
    if args.mode == "replay":
        reached = "the first step's planned state" if args.first_step else "the straight rope"
        print(f"{done} of {replayed} replayed seeds reached {reached} (true state)")


if __name__ == "__main__":
    main()
