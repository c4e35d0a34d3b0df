"""Success rates of the simulated demos over seeds, with randomised rope and start.

Each trial draws the rope's stiffness (Young's modulus x0.7..1.4), its friction on itself
(0.7..1.1) and on the table (0.7..1.1), and its length (0.76..0.84 m) from its seed, and the
seed also bends the laid start by smooth noise (``runners.demos.noisy``).  Success is judged on
the TRUE final state (simulator vertices), as well as the perceived one.

    python benchmarks/trials.py ravel overhand --trials 20 --workers 2
    python benchmarks/trials.py tie fig7 --trials 20 --json /tmp/tie.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from knotasp.sim.world import WorldParams  # noqa: E402

from knotasp.examples import resolve_state  # noqa: E402


def trial_params(seed: int) -> WorldParams:
    rng = np.random.default_rng(10_000 + seed)
    base = WorldParams()
    return replace(
        base,
        young=base.young * float(rng.uniform(0.7, 1.4)),
        friction=float(rng.uniform(0.7, 1.1)),
        table_friction=float(rng.uniform(0.7, 1.1)),
        length=float(rng.uniform(0.76, 0.84)),
    )


def one_trial(mode: str, state: str, seed: int, videos: str | None = None) -> dict:
    from knotasp.runners.demos import simulate

    params = trial_params(seed)
    video = os.path.join(videos, f"{mode}_{state}_seed{seed}.gif") if videos else None
    try:
        report = simulate(mode, resolve_state(state), fix_left=True, seed=seed, params=params, video=video)
    except Exception as error:  # a crash is a failed trial, with its reason
        report = {"success": False, "message": f"{type(error).__name__}: {error}", "steps": [], "retries": 0,
                  "replans": 0, "wall_seconds": 0.0, "sim_seconds": 0.0, "final": None, "true_final": None}  # fmt: skip
    report |= {"seed": seed, "young": params.young, "friction": params.friction,
               "table_friction": params.table_friction, "length": params.length}  # fmt: skip
    return report


def summary(reports: list[dict]) -> dict:
    ok = [r for r in reports if r["success"]]
    return {
        "trials": len(reports),
        "successes": len(ok),
        "rate": len(ok) / max(len(reports), 1),
        "mean_steps": statistics.mean(len(r["steps"]) for r in reports) if reports else 0.0,
        "mean_retries": statistics.mean(r["retries"] for r in reports) if reports else 0.0,
        "mean_replans": statistics.mean(r["replans"] for r in reports) if reports else 0.0,
        "mean_wall_seconds": statistics.mean(r["wall_seconds"] for r in reports) if reports else 0.0,
        "mean_sim_seconds": statistics.mean(r["sim_seconds"] for r in reports) if reports else 0.0,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("ravel", "tie"))
    parser.add_argument("state", nargs="?", help="start (ravel) or goal (tie); default overhand / fig7")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1, help="parallel processes (the machine has 2 cores)")
    parser.add_argument("--json", help="write every trial's report and the summary here")
    parser.add_argument("--videos", metavar="DIR", help="save every trial's frames as DIR/<mode>_<state>_seed<N>.gif")
    args = parser.parse_args(argv)
    state = args.state or ("overhand" if args.mode == "ravel" else "fig7")
    seeds = range(args.first_seed, args.first_seed + args.trials)
    reports = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        futures = [pool.submit(one_trial, args.mode, state, seed, args.videos) for seed in seeds]
        for future in futures:
            r = future.result()
            reports.append(r)
            print(
                f"seed {r['seed']:3d}  {'ok  ' if r['success'] else 'FAIL'}  steps {len(r['steps'])}  "
                f"retries {r['retries']:2d}  replans {r['replans']}  wall {r['wall_seconds']:6.1f} s  "
                f"final {r['final']}  true {r['true_final']}  {r.get('message', '')}",
                flush=True,
            )
    total = summary(reports)
    print(json.dumps(total))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": total, "trials": reports}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
