"""How much faster than real time the rope world steps, for the default rope.

    MUJOCO_GL=egl python benchmarks/realtime.py [--settle 2.0] [--random 15] [--seed 0] [--repeat 3] [--timestep S]

The default rope is ``WorldParams()`` (0.8 m, 81 vertices, 5 ms steps), the rope every
state with up to 5 crossings is laid on. For the straight rope, the paper's fig1,
overhand and fig7 and seeded random states with 1 to 5 crossings, the script lays
the state and times ``RopeWorld.settle`` (one ``mj_step`` call, single thread) from
the moment of laying, the hardest part (strands still finding their contacts). Each
state is timed ``--repeat`` times and the best run is kept, which removes most of the
noise of other processes on the machine; the load average is printed so the numbers
can be judged, and the factor by this process's CPU time is shown next to the
wall-clock one. Also shown per state: contacts, constraint rows and solver iterations
per step, and where the time of a step goes (MuJoCo's timers).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from knotasp.sim.world import RopeWorld, WorldParams  # noqa: E402

from knotasp.drawing import draw_curve  # noqa: E402
from knotasp.examples import resolve_state  # noqa: E402
from knotasp.notation import State  # noqa: E402
from knotasp.random_states import random_curve_state  # noqa: E402

PAPER = ("E_l-E_r", "fig1", "overhand", "fig7")
TIMERS = {
    "collision": mujoco.mjtTimer.mjTIMER_POS_COLLISION,
    "make": mujoco.mjtTimer.mjTIMER_POS_MAKE,
    "solve": mujoco.mjtTimer.mjTIMER_CONSTRAINT,
    "step": mujoco.mjtTimer.mjTIMER_STEP,
}


def time_state(state: State, settle: float, repeat: int, params: WorldParams) -> dict:
    """Best real-time factor over ``repeat`` settles of ``state`` on the rope of ``params``, and step statistics."""
    drawing = draw_curve(state, length=params.length, radius=params.radius)
    world = RopeWorld(params)
    best, cpu = 0.0, 0.0
    for _ in range(repeat):
        world.lay(drawing)
        start = time.process_time()
        best = max(best, world.settle(settle))
        # CPU time of this process too: other jobs on the machine slow the wall clock, not it.
        cpu = max(cpu, settle / max(time.process_time() - start, 1e-9))
    # One more pass, step by step, for the statistics (not timed as a whole).
    world.lay(drawing)
    m, d = world.model, world.data
    contacts, rows, iterations = [], [], []
    for _ in range(int(round(settle / params.timestep))):
        mujoco.mj_step(m, d)
        contacts.append(d.ncon)
        rows.append(d.nefc)
        iterations.append(int(d.solver_niter[0]))
    ms = {k: d.timer[t].duration / max(d.timer[t].number, 1) * 1000 for k, t in TIMERS.items()}
    world.close()
    return {
        "rt": best,
        "cpu": cpu,
        "contacts": float(np.mean(contacts)),
        "rows": float(np.mean(rows)),
        "iterations": float(np.mean(iterations)),
        "most_iterations": max(iterations),
        **ms,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settle", type=float, default=2.0)
    parser.add_argument("--random", type=int, default=15, help="random states, 1 to 5 crossings in turn")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--timestep", type=float, help="try another timestep than WorldParams' (for evaluation)")
    args = parser.parse_args()
    states = [(name, resolve_state(name)) for name in PAPER]
    rng = np.random.default_rng(args.seed)
    for k in range(args.random):
        n = 1 + k % 5
        states.append((f"random{k}({n})", random_curve_state(n, rng).state))
    p = replace(WorldParams(), timestep=args.timestep) if args.timestep else WorldParams()
    print(f"default rope: {p.length} m, {p.vertices} vertices, timestep {p.timestep} s; settle {args.settle} s")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    start = time.perf_counter()
    rows = []
    for name, state in states:
        r = time_state(state, args.settle, args.repeat, p)
        rows.append(r)
        print(
            f"{name:>14}: {r['rt']:5.1f}x real time (CPU time {r['cpu']:4.1f}x)  {r['step']:.3f} ms/step "
            f"(collision {r['collision']:.3f}, "
            f"make {r['make']:.3f}, solve {r['solve']:.3f})  contacts {r['contacts']:.0f}, rows {r['rows']:.0f}, "
            f"solver iterations {r['iterations']:.2f} (max {r['most_iterations']})"
        )
    factors = np.array([r["rt"] for r in rows])
    cpu = np.array([r["cpu"] for r in rows])
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(
        f"real-time factor over {len(rows)} states: mean {factors.mean():.1f}, min {factors.min():.1f}, "
        f"max {factors.max():.1f}; below 5x: {int((factors < 5).sum())}  ({time.perf_counter() - start:.0f} s wall)"
    )
    print(f"by CPU time of this process: mean {cpu.mean():.1f}, min {cpu.min():.1f}, max {cpu.max():.1f}")


if __name__ == "__main__":
    main()
