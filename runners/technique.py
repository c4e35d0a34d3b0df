"""The interface every technique has: the move it returns, what it is told, and how it fails."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.params import RunnerParams
from knotasp.sim.world import Camera

from knotasp.grasps import Grasp, Node, default_grasp
from knotasp.notation import State
from knotasp.operations import Step
from knotasp.polyline import bearing, turned


@dataclass(frozen=True)
class Move:
    """One hand move: where to grasp (arc length on the observed line), which way to carry."""

    at: float
    path: list[np.ndarray]  # (2,) offsets (m) on the table through which the held point is carried
    lift: float  # m: carry it this high on the way (over the strands it passes)
    heading: np.ndarray | None = None  # turn the hand on the last leg so the held rope ends up along this
    pivot: np.ndarray | None = None  # or turn it on every leg so the held rope keeps pointing away from here
    glide: bool = False  # come down along the last leg, not straight down (ArmWorld.carry)
    whole: bool = False  # the end is carried all the way at once: an unsure view is met by drawing it on

    @property
    def length(self) -> float:
        return float(sum(np.linalg.norm(b - a) for a, b in zip([np.zeros(2), *self.path], self.path)))

    def leg_turns(self, start: np.ndarray, along: np.ndarray) -> list[float]:
        """How far (rad, anticlockwise) the hand turns about the vertical on each leg of ``path``,
        from holding the rope at ``start`` along ``along``."""
        turns = [0.0] * len(self.path)
        if self.heading is not None:
            turns[-1] = _wrapped(bearing(self.heading) - bearing(along))
        elif self.pivot is not None:
            bearings = [bearing(start + q - self.pivot) for q in [np.zeros(2), *self.path]]
            turns = [_wrapped(b - a) for a, b in zip(bearings, bearings[1:])]
        return turns

    def put_down(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Where on the table the held point is put down, and the direction of the last leg."""
        legs = [np.zeros(2), *self.path]
        last = legs[-1] - legs[-2]
        return obs.point(self.at) + legs[-1], last / np.linalg.norm(last)


@dataclass(frozen=True)
class Attempt:
    """How far a step has got: the moves made, and whether what is left still shrinks."""

    done: int  # increments made in this step
    shortening: bool = False  # what is left (Technique.remaining) got shorter over the last clear views
    stale: bool = False  # the view is the last clear one, and the hand has moved the rope since


@dataclass(frozen=True)
class Context:
    """What a technique may know besides the step and the view."""

    params: RunnerParams
    goal: State
    camera: Camera
    say: Callable[[str], None]
    dividing: dict[tuple[int, str], float] | None = None  # tying: D_i^u, D_i^l as fractions of the rope


class StepFailed(RuntimeError):
    def __init__(self, message: str, record: object | None = None) -> None:
        super().__init__(message)
        self.record = record  # what the failed step did before giving up (a StepRecord)


class Technique:
    """Turns a plan step, its planned state, a clear view and the attempt into the next hand move."""

    def __init__(self, context: Context) -> None:
        self.context = context
        self.params = context.params

    def next_move(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> Move:
        raise NotImplementedError

    def candidates(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> list[Move]:
        """The moves worth trying in the model rope before one is made (``runners.foresight``):
        the technique's own move first, then that move turned and stretched.  After the first
        move of a step, only the own move: the increments go on with the move chosen."""
        move = self.next_move(step, state, obs, attempt)
        return [move] if attempt.done else [move, *variants(move, self.params)]

    def remaining(self, step: Step, state: State, obs: Observation) -> float | None:
        """Length (m) still to go, if the technique measures one (the runner watches it shrink)."""
        return None

    def end_crossing(self, step: Step, state: State, obs: Observation) -> float | None:
        """Arc of the crossing the step's end is taken out of, if it moves an end through one
        (on an unclear view the runner then pushes that end off the strand it may lie against)."""
        return None

    def inside_view(self, xy: np.ndarray) -> bool:
        """Whether ``xy`` on the table lies ``view_margin`` inside the edge of the camera's view."""
        camera = self.context.camera
        return bool(np.all(np.abs(xy - camera.position[:2]) <= camera.half_view - self.params.view_margin))


def _wrapped(angle: float) -> float:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def variants(move: Move, p: RunnerParams) -> list[Move]:
    """``move`` carried ``turn_angle`` either side of its way, and ``length_share`` shorter and longer."""
    heading = move.heading
    turns = [
        replace(move, path=[turned(q, a) for q in move.path], heading=None if heading is None else turned(heading, a))
        for a in (-p.turn_angle, p.turn_angle)
    ]
    stretches = [replace(move, path=[f * q for q in move.path]) for f in (1 - p.length_share, 1 + p.length_share)]
    return turns + stretches


def passage_index(state: State, label: int, part: str) -> int:
    """Symbol index in ``state`` of the passage ``part`` of crossing ``label``."""
    return next(i for i, p in enumerate(state.passages) if p.label == label and p.part == part)


def node_index(node: Node, state: State) -> int:
    """Symbol index in ``state`` of an ASP node: -1 for E_l, len(state) for E_r."""
    if node.label is None or node.part is None:
        return -1 if node == "el" else len(state)
    return passage_index(state, node.label, node.part)


def front_grasp(step: Step) -> Grasp:
    """The planner's preferred grasp of ``step`` that holds a segment from the front (the hand is above)."""
    grasp = default_grasp(step.grasps)
    if grasp is None or grasp.segment is None:
        raise StepFailed(f"{step} carries no segment grasp")
    if grasp.side == "back":
        raise StepFailed(f"{step}: the planner's grasp is from the back, which the hand above cannot reach")
    return grasp
