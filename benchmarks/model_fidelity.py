"""How far the hand's model rope can be trusted: every candidate of a step's first move rolled
out in the model (``knotasp.runners.model``), then made by the arm in the world from the same
saved rope, and the two states compared.

    MUJOCO_GL=egl python benchmarks/model_fidelity.py --state "1u- 1l-" --seeds 0,3 [--set model_timestep=0.005]

For each seed, ``STATE`` is laid on that seed's trial rope and start (``knotasp trials``), the
runner looks, and the first step of its plan (ravel, E_l clamped, UO_IV) gives the candidates
(``Technique.candidates``).  The model is laid from that view only.  A move agrees when the
model's state is the world's true state after the move (both None-free and equal relabelled);
"seen" is what the eye then read.  The summary counts the agreements, and the moves that
reached the plan's next state in the world.  ``--set`` sets runner parameters (the model's own
among them) as ``knotasp simulate --set`` does.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from knotasp.runners.demos import STRAIGHT, placed  # noqa: E402
from knotasp.runners.execute import Runner  # noqa: E402
from knotasp.runners.params import RunnerParams, with_settings  # noqa: E402
from knotasp.runners.rig import ArmWorld  # noqa: E402
from knotasp.runners.technique import Attempt  # noqa: E402
from knotasp.runners.techniques import technique_for  # noqa: E402
from knotasp.runners.trials import TRIAL_START, trial_params  # noqa: E402
from knotasp.sim.truth import true_state  # noqa: E402

from knotasp.drawing import draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State  # noqa: E402
from knotasp.sim_commands import runner_setting  # noqa: E402
from knotasp.solver import Setting  # noqa: E402

RAVEL = Setting(("UO_IV",), fixed=("left",), one_hand=True)
STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # the saved world rope, to make each move from


def text(state: State | None) -> str | None:
    return state.ascii() if state is not None else None


def probe(state: State, seed: int, runner_params: RunnerParams) -> list[dict]:
    """The rows of one seed: per candidate, the model's state, the world's and the eye's."""
    params = trial_params(seed)
    world = ArmWorld(params)
    world.lay(placed(draw_curve(state, length=params.length, radius=params.radius), seed, TRIAL_START, params), 1.0)
    runner = Runner(world, RAVEL, STRAIGHT, params=runner_params)
    plan = runner.plan_from(state)
    runner.expect(plan.states[0])
    obs = runner.clear_look("start")
    step = plan.steps[0]
    moves = technique_for(step.op, runner.context).candidates(step, plan.states[0], obs, Attempt(0))
    model = runner.foresight.model  # the runner's own model rope
    model.lay(obs)
    saved = np.empty(mujoco.mj_stateSize(world.model, STATE))
    mujoco.mj_getState(world.model, world.data, saved, STATE)
    rows = []
    for k, move in enumerate(moves):
        start = time.perf_counter()
        predicted = model.roll_out(move, obs)
        rolled = time.perf_counter() - start
        mujoco.mj_setState(world.model, world.data, saved, STATE)
        mujoco.mj_forward(world.model, world.data)
        runner.hand.carry(move, obs, obs)
        seen = runner.look("after the move", attempts=2).state
        truth = true_state(world.vertices())
        agree = predicted.state is not None and predicted.state.relabelled() == truth.relabelled()
        rows.append({"seed": seed, "move": k + 1, "length": round(move.length, 3), "lift": move.lift,
                     "model": text(predicted.state) or predicted.why, "world": truth.ascii(), "seen": text(seen),
                     "agree": agree, "next": truth.relabelled() == plan.states[1].relabelled(),
                     "rollout_s": round(rolled, 2)})  # fmt: skip
        print(" | ".join(str(v) for v in rows[-1].values()), flush=True)
    world.close()
    model.close()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--state", default="1u- 1l-", help="the state laid (a library name or crossing notation)")
    parser.add_argument("--seeds", default="0,3", help="comma-separated trial seeds")
    parser.add_argument("--json", help="write the rows and the summary here")
    parser.add_argument("--set", type=runner_setting, action="append", default=[], metavar="NAME=VALUE",
                        help="set a runner parameter (runners/params.py), e.g. --set model_timestep=0.005")  # fmt: skip
    args = parser.parse_args()
    runner_params = with_settings(tuple(args.set))
    state = resolve_state(args.state)
    print("seed | move | length m | lift m | model | world | seen | agree | next state | rollout s")
    rows = [row for seed in map(int, args.seeds.split(",")) for row in probe(state, seed, runner_params)]
    agree = sum(r["agree"] for r in rows)
    summary = {"state": state.ascii(), "moves": len(rows), "agree": agree,
               "world_next": sum(r["next"] for r in rows)}  # fmt: skip
    print(f"model state == world true state for {agree} of {len(rows)} moves; "
          f"{summary['world_next']} moves reached the plan's next state in the world")  # fmt: skip
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
