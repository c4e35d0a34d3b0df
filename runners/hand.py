"""The hand's acts on the rope seen: grasp a point of a view, carry it, drag it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from knotasp.runners.faults import Unreachable
from knotasp.runners.observe import Observation
from knotasp.runners.params import RunnerParams
from knotasp.runners.rig import ArmWorld
from knotasp.runners.technique import Move, StepFailed

from knotasp.polyline import distance_to_segment


@dataclass
class Manipulator:
    """Grasps where the camera saw the rope (never where the simulator has it), carries, lets go.

    Its sensors notice the faults of :mod:`runners.faults`: the controller's refusal of a target
    (asked again, then beside it) and the grasp sensor read before letting
    go (a rope that slipped out is grasped again and carried on; ``slipped`` says the last carry
    did not get there after all)."""

    world: ArmWorld
    params: RunnerParams
    look: Callable[[str], Observation]  # one look at the rope after a missed grasp
    say: Callable[[str], None]
    slipped: bool = False  # the rope slipped out of the hand during the last carry
    refused: str | None = None  # why the controller refused the last grasp target, if it did

    def __post_init__(self) -> None:
        self.world.say = self.say  # the rig's camera check reports what it notices here

    def pick(self, xy: np.ndarray, top: float, along: np.ndarray) -> bool:
        """Come down on the rope seen at ``xy`` with its top ``top`` m high, fingers ``along``;
        a target the controller refuses is asked for once more (its IK started afresh) before
        the grasp point is given up: the arm has not moved, so nothing else changes."""
        z = max(top - self.world.params.radius, self.world.params.radius)
        self.refused = None
        for again in (False, True):
            try:
                return self.world.pick(xy, float(np.arctan2(along[1], along[0])), z)
            except Unreachable as why:
                self.world.faults.notice("unreachable")
                self.refused = str(why)
                self.say(f"{why}; {'giving this grasp point up' if again else 'asking again'}")
        return False

    def grasp_place(self, seen: Observation, xy: np.ndarray) -> tuple[np.ndarray, float]:
        """The rope seen nearest ``xy`` that the hand can take, and its top: not the rope the
        clamp holds (the fingers would close on it and miss), only rope lying over it, whose top
        is higher than halfway from the held rope's (2 radii) to rope on it (4).  The held rope
        reaches half an edge past the clamped edge: the first free vertex is a whole edge past
        it, and the fingers must come within the grasp's reach of a free vertex."""
        a, b = self.world.clamped_edge()
        rope = seen.skeleton
        near = distance_to_segment(rope[:, :2], a, b + 0.5 * (b - a)) < self.params.clamp_keep
        return seen.snap(xy, allowed=~near | (rope[:, 2] >= 3.0 * self.world.params.radius))

    def _fallen(self, seen: Observation, lost: np.ndarray) -> tuple[np.ndarray, float]:
        """Where to grasp again a rope that slipped out of the hand at ``lost``, and its top.

        It fell from the fingers straight down, often across the strand it was being carried
        over, and then on top of it: of the rope seen within ``regrasp_reach`` of ``lost``, the
        top-most if it lies a rope radius higher than the rest (a crossing), else the nearest."""
        p, r = self.params, self.world.params.radius
        xy, top = self.grasp_place(seen, lost)
        near = seen.skeleton[np.linalg.norm(seen.skeleton[:, :2] - lost, axis=1) < p.regrasp_reach]
        if len(near) and near[:, 2].max() > top + r:
            k = int(np.argmax(near[:, 2]))
            return near[k, :2].copy(), float(near[k, 2])
        return xy, top

    def _unheld(self) -> int:
        """Read the grasp sensor at the end of a carry (1, counted as a retry, if the rope slipped out)."""
        self.slipped = not self.world.holding()
        if self.slipped:
            self.world.faults.notice("slip")
            self.say("grasp sensor: the rope slipped out of the hand on the way")
        return int(self.slipped)

    def _missed(self, failure: str) -> StepFailed:
        if self.refused is not None:
            return self.world.faults.stop("unreachable", f"{failure}: {self.refused}")
        return StepFailed(failure)

    def drag(self, xy: np.ndarray, top: float, along: np.ndarray, shift: np.ndarray, failure: str) -> None:
        """Take the rope seen at ``xy`` (fingers ``along``) and drag it by ``shift`` on the table."""
        if not self.pick(xy, top, along):
            raise self._missed(failure)
        self.world.carry([shift], lift=0.0)
        self._unheld()
        self.world.let_go()

    def carry(self, move: Move, clear: Observation, now: Observation) -> int:
        """Grasp the rope at arc ``move.at`` of the ``clear`` view where it is seen ``now``, carry
        it through ``move.path``, let go and rise; returns the grasps missed (and slips).

        A miss means a pad came down on the rope and may have pushed it: the hand rises, looks again
        and tries beside it along the rope (inwards only, at an end).  A rope that slipped out on
        the way (the grasp sensor: the controller stops the carry there) is looked at again,
        grasped again where the hand lost it (the hand knows where it was) and carried on to where
        the move meant to put it."""
        p = self.params
        at, path = move.at, move.path
        steps = (0.0, p.grasp_shift, -p.grasp_shift, 2 * p.grasp_shift, -2 * p.grasp_shift)
        margin = p.end_margin
        shifts = [d for d in steps if margin <= at + d <= clear.length - margin or d == 0.0]
        for k, shift in enumerate(shifts[: p.max_retries]):
            if k > 0:
                self.say("grasp missed; looking again and trying beside it")
                seen = self.look("after a missed grasp")
                now = seen if seen.skeleton is not None and len(seen.skeleton) else now
            tangent = clear.tangent(at + shift, p.tangent_reach)
            xy, top = self.grasp_place(now, clear.point(at + shift))
            if self.pick(xy, top, tangent):
                break
        else:
            raise self._missed("the hand could not grasp the rope")
        turns = move.leg_turns(xy, tangent)
        if move.heading is not None:
            # Held beside the planned place, the end is carried to the planned places shifted back
            # along ``heading`` by as much, so that it goes where it was planned to.
            offset = clear.point(at) - clear.point(at + shift) + shift * move.heading
            path = [q + offset for q in path]
        for regrasp in range(p.max_retries + 1):
            self.world.carry(path, lift=move.lift, turns=turns, glide=move.glide)
            if not self._unheld():
                self.world.let_go()
                return k + regrasp
            lost = self.world.grip_position()[:2]  # where the hand was when the rope slipped out
            self.world.let_go()
            if regrasp == p.max_retries:
                break
            seen = self.look("after the rope slipped out of the hand")
            if seen.skeleton is None or not len(seen.skeleton):
                break
            again, top = self._fallen(seen, lost)
            self.say("grasping it again where it slipped out and carrying it on")
            if not self.pick(again, top, tangent):
                break
            targets = [xy + q for q in path]  # where the held point was to go, on the table
            nearest = int(np.argmin([np.linalg.norm(t - again) for t in targets]))
            path, turns, xy = [t - again for t in targets[nearest:]], turns[nearest:], again
        return k + regrasp + 1
