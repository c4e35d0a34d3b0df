"""Hardware faults injected into the world, and the checks by which the runner notices them.

Four kinds, each what a real rig does now and then:

- ``slip``: the rope slips out of the fingers part way through a carry;
- ``drop-frame``: the camera returns a black frame, or none at all;
- ``depth-burst``: a patch of the depth image gets a burst of invalid values (no return, or
  outliers beyond the physical range);
- ``unreachable``: the arm's controller refuses a grasp target (its IK finds no posture).

The schedule: at the start of every plan step the runner calls :meth:`Faults.new_step`; each
enabled kind then hits the next ``n`` acts of its kind in that step (slip: carries; drop-frame
and depth-burst: pictures; unreachable: grasps), ``n`` being the integer part of ``rate`` plus one
more with probability its fractional part.  At rate 1 every step meets each enabled kind once.

The runner never reads what was injected: it notices a fault only as a real robot would, by the
grasp sensor (the hand still holds rope or not), by an unreadable frame (:func:`unreadable`) and
by the controller's refusal (:class:`Unreachable`).  The counts of both sides are kept here for
the report only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from knotasp.runners.technique import StepFailed

KINDS = ("slip", "drop-frame", "depth-burst", "unreachable")


def parse_kinds(text: str) -> tuple[str, ...]:
    """``slip,drop-frame`` as a tuple of kinds; ValueError naming the unknown one."""
    kinds = tuple(k.strip() for k in text.split(",") if k.strip())
    if not kinds:
        raise ValueError(f"no fault kinds in {text!r}: choose from {', '.join(KINDS)}")
    for kind in kinds:
        if kind not in KINDS:
            raise ValueError(f"unknown fault {kind!r}: choose from {', '.join(KINDS)}")
    return tuple(dict.fromkeys(kinds))


class Unreachable(RuntimeError):
    """The arm's controller refused a target: no posture of the arm reaches it."""


class FaultStop(StepFailed):
    """A fault the runner could not recover from: the run fails with this message."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f"{kind}: {message}")
        self.kind = kind


@dataclass
class Faults:
    """Which faults the world injects, how often, and the counts of injected and noticed ones."""

    kinds: tuple[str, ...] = ()
    rate: float = 1.0  # expected faults of each enabled kind per plan step
    seed: int = 0
    slip_share: tuple[float, float] = (0.3, 0.7)  # share of the first leg of a carry at which the rope slips out
    burst_side: tuple[int, int] = (40, 120)  # pixels: side of the square patch a depth burst spoils
    burst_far: float = 3.0  # m: outliers of a burst are drawn up to this depth (0 is "no return")
    empty_share: float = 0.5  # share of dropped frames that are missing altogether (the rest are black)
    injected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    detected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    stopped_by: str | None = None  # the kind of a fault that ended the run

    def __post_init__(self) -> None:
        unknown = set(self.kinds) - set(KINDS)
        if unknown:
            raise ValueError(f"unknown faults {sorted(unknown)}: choose from {', '.join(KINDS)}")
        if not self.rate > 0:
            raise ValueError(f"a fault rate is more than 0 per step, got {self.rate}")
        self.rng = np.random.default_rng([self.seed, 18])  # its own stream: the rope's noise is untouched
        self.pending = dict.fromkeys(KINDS, 0)

    def new_step(self) -> None:
        """A plan step starts: draw how many acts each enabled kind spoils in it."""
        whole, part = divmod(self.rate, 1.0)
        for kind in self.kinds:
            self.pending[kind] = int(whole) + int(self.rng.random() < part)

    def strike(self, kind: str) -> bool:
        """Whether this act of ``kind`` goes wrong (it counts as injected)."""
        if self.pending.get(kind, 0) <= 0:
            return False
        self.pending[kind] -= 1
        self.injected[kind] += 1
        return True

    def notice(self, kind: str) -> None:
        """The runner noticed a fault of ``kind`` (by its own sensors)."""
        self.detected[kind] += 1

    def stop(self, kind: str, message: str) -> FaultStop:
        """The exception that ends the run for a fault of ``kind`` it could not get past."""
        self.stopped_by = kind
        return FaultStop(kind, message)

    # --- what the hardware does wrong --------------------------------------------------------

    def slip_at(self) -> float:
        return float(self.rng.uniform(*self.slip_share))

    def spoil_frame(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A dropped frame: none (empty images) or a black picture with no depth returns."""
        if self.rng.random() < self.empty_share:
            return np.zeros((0, 0, 3), np.uint8), np.zeros((0, 0), np.float32)
        return np.zeros_like(rgb), np.zeros_like(depth)

    def burst(self, depth: np.ndarray) -> np.ndarray:
        """The depth image with a square patch of no-return (0) and far outlier values."""
        out = depth.copy()
        h, w = out.shape
        side = int(self.rng.integers(self.burst_side[0], self.burst_side[1] + 1))
        r, c = int(self.rng.integers(0, h - side)), int(self.rng.integers(0, w - side))
        patch = self.rng.uniform(0.0, self.burst_far, (side, side))
        patch[self.rng.random((side, side)) < 0.5] = 0.0
        out[r : r + side, c : c + side] = patch
        return out

    def report(self) -> dict:
        """Per kind: injected, noticed, and recovered (noticed and the run went on past it)."""
        out: dict = {"kinds": list(self.kinds), "rate": self.rate, "stopped_by": self.stopped_by}
        for kind in KINDS:
            seen = self.detected[kind]
            recovered = seen - (1 if self.stopped_by == kind and seen else 0)
            out[kind] = {"injected": self.injected[kind], "detected": seen, "recovered": recovered}
        return out


@dataclass(frozen=True)
class FrameCheck:
    """What a readable frame of the top camera looks like, from the rig alone (not the scene)."""

    dark: float = 10.0  # mean 0-255 level below which a colour frame is black (the lit table is far brighter)
    above_table: float = 0.05  # m: at a look only rope lies in view, never higher than this above the table
    below_table: float = 0.005  # m: depth beyond the table top by more than this is no surface
    invalid_share: float = 0.0005  # share of depth pixels outside the physical range that spoils a frame
    reshoots: int = 4  # pictures taken again after an unreadable one before the look gives up
    wait: float = 0.0  # s held before the camera is asked again: none, the next frame comes at once (docs/runner.md)


FRAME_CHECK = FrameCheck()


def unreadable(rgb: np.ndarray | None, depth: np.ndarray | None, camera_height: float,
               check: FrameCheck = FRAME_CHECK) -> tuple[str, str] | None:  # fmt: skip
    """Why a frame cannot be read, as (fault kind, reason), or None if it can.

    ``camera_height`` (m above the table) bounds the depth any surface in view can have: the table
    is the farthest, the rope on it lies at most ``check.above_table`` nearer."""
    if rgb is None or depth is None or rgb.size == 0 or depth.size == 0:
        return "drop-frame", "the camera returned no frame"
    if float(rgb.mean()) < check.dark:
        return "drop-frame", "the camera returned a black frame"
    near, far = camera_height - check.above_table, camera_height + check.below_table
    bad = ~np.isfinite(depth) | (depth < near) | (depth > far)
    share = float(bad.mean())
    if share > check.invalid_share:
        return "depth-burst", f"{100 * share:.2f}% of the depth pixels are outside {near:.2f}-{far:.2f} m"
    return None
