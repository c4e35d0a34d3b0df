"""Success-rate trials of the simulated demos: one randomised rope per seed, run on an engine.

Each trial draws the rope's stiffness (Young's modulus x0.7..1.4), its friction on itself
(0.7..1.1) and on the table (0.7..1.1), and its length (0.76..0.84 m) from its seed; the seed
also bends, turns and moves the laid start (``TRIAL_START``, ``runners.demos.placed``) and seeds
the camera's pixel and depth noise. Success is judged on the TRUE final state (simulator vertices).
Seeds below 1000 are for development; 1000-1019 is held out.

Engines: ``local`` runs trials in processes on this machine; ``ray`` runs each trial as a Ray
task (``ray.init(address=...)``), so a cluster runs the same trials with nothing else changed.
Results stream back as trials finish, in whatever order they finish.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import statistics
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace

import numpy as np
from knotasp.runners.demos import StartVariation
from knotasp.runners.faults import KINDS
from knotasp.runners.interrupt import as_worker, ignore_interrupts
from knotasp.runners.params import Setting, with_settings
from knotasp.sim.world import WorldParams

HELD_OUT = range(1000, 1020)  # seeds never developed on
WILSON_Z = 1.96  # normal quantile of a 95% interval


@dataclass(frozen=True)
class TrialSpec:
    """One trial: a demo (``ravel``/``tie``/``convert``) of ``knot`` on the rope of ``seed``
    (a convert makes ``goal`` of ``knot``)."""

    mode: str
    knot: str
    seed: int
    fix_left: bool = True
    video_dir: str | None = None
    max_wall: float | None = None  # s: a trial still running then is stopped and fails
    faults: tuple[str, ...] = ()  # hardware faults injected (runners/faults.py)
    fault_rate: float = 1.0  # expected faults of each kind per plan step
    goal: str | None = None  # what a convert makes of ``knot``
    settings: tuple[Setting, ...] = ()  # runner parameters set for this trial (RunnerParams fields)
    start: str = "arc"  # a tie's straight rope: the open arc, or "anyhow" (runners.demos.anyhow_rope)

    @property
    def name(self) -> str:
        """What the trial works on, as reports and tables name it."""
        return self.knot if self.goal is None else f"{self.knot}->{self.goal}"

    @property
    def video(self) -> str | None:
        name = f"{self.mode}_{self.name}_seed{self.seed}.gif".replace(" ", "_").replace(">", "")
        return os.path.join(self.video_dir, name) if self.video_dir else None


# A user's rope lies anyhow: each seed bends the start by up to 12 mm, turns it by up to 15 degrees
# and moves it by up to 3 cm each way (the crossing state kept; runners.demos.placed).
TRIAL_START = StartVariation(bend=0.012, turn=math.radians(15.0), shift=0.03)
PIXEL_NOISE = 2.0  # 8-bit levels, standard deviation of the camera's pixel noise
DEPTH_NOISE = 0.001  # m, standard deviation of the depth camera's noise


def trial_params(seed: int) -> WorldParams:
    """The rope and camera of a seed: stiffness, friction and length drawn about the defaults;
    pixel and depth noise seeded by the seed."""
    rng = np.random.default_rng(10_000 + seed)
    base = WorldParams()
    return replace(
        base,
        young=base.young * float(rng.uniform(0.7, 1.4)),
        friction=float(rng.uniform(0.7, 1.1)),
        table_friction=float(rng.uniform(0.7, 1.1)),
        length=float(rng.uniform(0.76, 0.84)),
        pixel_noise=PIXEL_NOISE,
        depth_noise=DEPTH_NOISE,
        noise_seed=seed,
    )


def failed(spec: TrialSpec, message: str) -> dict:
    """The report of a trial that could not run to its end (a crash, a lost worker)."""
    return {
        "success": False,
        "message": message,
        "steps": [],
        "retries": 0,
        "replans": 0,
        "wall_seconds": 0.0,
        "sim_seconds": 0.0,
        "final": None,
        "true_final": None,
    } | _identity(spec)


def _identity(spec: TrialSpec) -> dict:
    params = trial_params(spec.seed)
    return {
        "mode": spec.mode,
        "knot": spec.name,
        "seed": spec.seed,
        "held_out": spec.seed in HELD_OUT,
        "young": params.young,
        "friction": params.friction,
        "table_friction": params.table_friction,
        "length": params.length,
        "settings": dict(spec.settings),
        "start": spec.start,
    }


def run_trial(spec: TrialSpec) -> dict:
    """Run one trial; never raises: a crash is a failed trial with its reason."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    as_worker()  # a local process or a Ray task: the interrupts are the parent's to act on
    from knotasp.runners.demos import simulate

    from knotasp.examples import resolve_state

    try:
        report = simulate(
            spec.mode,
            resolve_state(spec.knot),
            fix_left=spec.fix_left,
            seed=spec.seed,
            params=trial_params(spec.seed),
            video=spec.video,
            max_wall=spec.max_wall,
            variation=replace(TRIAL_START, anyhow=spec.start == "anyhow"),
            faults=spec.faults,
            fault_rate=spec.fault_rate,
            goal=resolve_state(spec.goal) if spec.goal is not None else None,
            runner_params=with_settings(spec.settings),
        )
    except Exception as error:  # noqa: BLE001 - any crash of the world or the runner fails this trial only
        return failed(spec, f"{type(error).__name__}: {error}")
    return report | _identity(spec)


def run_local(specs: list[TrialSpec], workers: int) -> Iterator[dict]:
    """Trials in ``workers`` processes on this machine, yielded as they finish."""
    # Forked from a process with threads (Ray's, a renderer's) a worker may hang on a lock it copied:
    # workers start from a fresh server process instead.
    context = multiprocessing.get_context("forkserver")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=ignore_interrupts)
    try:
        futures = {pool.submit(run_trial, spec): spec for spec in specs}
        for future in as_completed(futures):
            try:
                yield future.result()
            except Exception as error:  # noqa: BLE001 - a worker process died: the trial failed
                yield failed(futures[future], f"worker lost: {type(error).__name__}: {error}")
    except BaseException:  # stopped (Ctrl-C, SIGTERM): the trials still running go with it
        pool.shutdown(wait=False, cancel_futures=True)
        for child in multiprocessing.active_children():
            child.terminate()
        raise
    pool.shutdown()


def run_ray(specs: list[TrialSpec], address: str | None, workers: int | None = None) -> Iterator[dict]:
    """Trials as Ray tasks (one per trial, on a cluster at ``address`` or a local instance)."""
    import ray

    if not ray.is_initialized():
        ray.init(
            address=address,
            num_cpus=workers if address is None else None,
            runtime_env={"env_vars": {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}},
            include_dashboard=False,
            logging_level="ERROR",
            log_to_driver=False,
        )
    task = ray.remote(num_cpus=1, max_retries=2)(run_trial)  # a lost worker's trial is tried again
    pending = {task.remote(spec): spec for spec in specs}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        spec = pending.pop(ready[0])
        try:
            yield ray.get(ready[0])
        except Exception as error:  # noqa: BLE001 - the task failed past its retries
            yield failed(spec, f"ray task lost: {type(error).__name__}: {error}")


def run(specs: list[TrialSpec], engine: str, workers: int, address: str | None = None) -> Iterator[dict]:
    """Trials on the named engine (``local`` or ``ray``), yielded as they finish."""
    if engine == "ray":
        return run_ray(specs, address, workers)
    return run_local(specs, workers)


def wilson(successes: int, trials: int, z: float = WILSON_Z) -> tuple[float, float]:
    """Wilson score interval of a success rate (95% by default)."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


def summary(reports: Iterable[dict]) -> dict:
    """Success rate with its Wilson interval, mean steps, re-plans and times, and the seeds that failed."""
    reports = list(reports)
    ok = [r for r in reports if r["success"]]
    low, high = wilson(len(ok), len(reports))

    def mean(key) -> float:
        return statistics.mean(key(r) for r in reports) if reports else 0.0

    return {
        "trials": len(reports),
        "successes": len(ok),
        "rate": len(ok) / max(len(reports), 1),
        "wilson_95": [low, high],
        "mean_steps": mean(lambda r: len(r["steps"])),
        "mean_retries": mean(lambda r: r["retries"]),
        "mean_replans": mean(lambda r: r["replans"]),
        "mean_wall_seconds": mean(lambda r: r["wall_seconds"]),
        "mean_sim_seconds": mean(lambda r: r["sim_seconds"]),
        "failed_seeds": sorted(r["seed"] for r in reports if not r["success"]),
        "held_out": bool(reports) and all(r["held_out"] for r in reports),
        "faults": fault_totals(reports),
        "foresight": foresight_totals(reports),
    }


def foresight_totals(reports: list[dict]) -> dict:
    """Moves rolled out in the model rope, moves made on a prediction, and how many of those
    predictions the next view confirmed or could not check, over all ``reports``."""
    counts = [r["foresight"] for r in reports if r.get("foresight")]
    return {key: sum(c[key] for c in counts) for key in ("rolled", "chosen", "matched", "unseen")}


def fault_totals(reports: list[dict]) -> dict:
    """Per fault kind: injected, detected and recovered over all ``reports``, and the trials a
    fault of that kind stopped (a crashed trial has no ``faults``)."""
    out = {}
    for kind in KINDS:
        counts = [r["faults"][kind] for r in reports if r.get("faults")]
        out[kind] = {key: sum(c[key] for c in counts) for key in ("injected", "detected", "recovered")}
        out[kind]["stopped"] = sum(1 for r in reports if (r.get("faults") or {}).get("stopped_by") == kind)
    return out
