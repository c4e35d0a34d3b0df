"""How often the world holds a laid state and the eye reads it right.

    MUJOCO_GL=egl python benchmarks/scene_rates.py [--random 50] [--seed 0] [--settle 2.0] [--save DIR]

Runs the paper's states (fig1, overhand, fig7, bowknot) and seeded random states
with 1..8 crossings; prints per-state lines and the rates: held (true ==
requested), eye right (perceived == true), ambiguous (no state, and where), wrong
(a state that is not the true one: must stay 0), time per perception frame
(render + perceive) and the real-time factor of stepping, also for the default
0.8 m rope alone (states with up to 5 crossings; ``benchmarks/realtime.py`` times
that rope more carefully).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

import numpy as np
from knotasp.sim.eye import perceive
from knotasp.sim.scene import drawing_for
from knotasp.sim.truth import true_state
from knotasp.sim.world import RopeWorld, WorldParams, sized_for

from knotasp.drawing import DrawingError
from knotasp.examples import resolve_state
from knotasp.notation import State
from knotasp.random_states import random_curve_state

PAPER = ("fig1", "overhand", "fig7", "bowknot")


def run_one(name: str, state: State, settle: float, save: str | None = None, base: WorldParams | None = None) -> dict:
    try:
        drawing, params = drawing_for(state, sized_for(state.size, base))
    except DrawingError as why:
        return {"name": name, "held": False, "right": False, "ambiguous": [str(why)], "frame": 0.0, "rt": 0.0}
    world = RopeWorld(params)
    world.lay(drawing)
    rt = world.settle(settle)
    start = time.perf_counter()
    rgb, depth = world.render()
    seen = perceive(rgb, depth, world.camera)
    frame = time.perf_counter() - start
    truth = true_state(world.vertices())
    if save:
        # The frames, for tuning the eye offline (the truth is for scoring only).
        cam = world.camera
        np.savez_compressed(
            f"{save}/{name}.npz",
            rgb=rgb,
            depth=depth,
            position=cam.position,
            fovy=cam.fovy,
            requested=state.relabelled().ascii(),
            true=truth.ascii(),
        )
    world.close()
    return {
        "name": name,
        "held": truth == state.relabelled(),
        "right": seen.state == truth,
        "ambiguous": seen.ambiguous,
        "frame": frame,
        "rt": rt,
        "default_rope": params == (base or WorldParams()),
        "requested": state.relabelled().ascii(),
        "true": truth.ascii(),
        "perceived": seen.state.ascii() if seen.state else None,
    }


def summary(label: str, rows: list[dict]) -> str:
    n = len(rows)
    held = sum(r["held"] for r in rows)
    right = sum(r["right"] for r in rows)
    amb = sum(bool(r["ambiguous"]) for r in rows)
    wrong = sum(r.get("perceived") is not None and not r["right"] for r in rows)
    frame = np.mean([r["frame"] for r in rows if r["frame"] > 0])
    rt = [r["rt"] for r in rows if r["rt"] > 0]
    default = [r["rt"] for r in rows if r["rt"] > 0 and r.get("default_rope")]
    on_default = f" (default rope: mean {np.mean(default):.1f}, min {min(default):.1f})" if default else ""
    return (
        f"{label}: held {held}/{n} ({100 * held / n:.0f}%), eye right {right}/{n} ({100 * right / n:.0f}%), "
        f"ambiguous {amb}, wrong {wrong}, {frame * 1000:.0f} ms per perception frame, "
        f"real-time factor mean {np.mean(rt):.1f} min {min(rt):.1f}{on_default}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--settle", type=float, default=2.0)
    parser.add_argument("--timestep", type=float, help="try another timestep than WorldParams' (for evaluation)")
    parser.add_argument("--save", metavar="DIR", help="save every frame (rgb, depth, camera, truth) as DIR/<name>.npz")
    args = parser.parse_args()
    if args.save:
        os.makedirs(args.save, exist_ok=True)
    base = replace(WorldParams(), timestep=args.timestep) if args.timestep else WorldParams()
    paper = [run_one(name, resolve_state(name), args.settle, args.save, base) for name in PAPER]
    rng = np.random.default_rng(args.seed)
    randoms = []
    for k in range(args.random):
        n = 1 + k % 8
        randoms.append(run_one(f"random{k}({n})", random_curve_state(n, rng).state, args.settle, args.save, base))
    for r in paper + randoms:
        flag = "ok " if r["held"] and r["right"] else "BAD"
        print(f"{flag} {r['name']:>14}: held={r['held']} eye={r['right']} rt={r['rt']:.1f} {r['ambiguous'] or ''}")
        if not (r["held"] and r["right"]):
            for key in ("requested", "true", "perceived"):
                print(f"      {key:<10} {r.get(key)}")
    print(summary("paper states", paper))
    print(summary("random states", randoms))


if __name__ == "__main__":
    main()
