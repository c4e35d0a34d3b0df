"""The hand's acts on the rope seen: grasp a point of a view, carry it, drag it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.params import RunnerParams
from knotasp.runners.rig import ArmWorld
from knotasp.runners.technique import Move, StepFailed


@dataclass
class Manipulator:
    """Grasps where the camera saw the rope (never where the simulator has it), carries, lets go."""

    world: ArmWorld
    params: RunnerParams
    look: Callable[[str], Observation]  # one look at the rope after a missed grasp
    say: Callable[[str], None]

    def pick(self, xy: np.ndarray, top: float, along: np.ndarray) -> bool:
        """Come down on the rope seen at ``xy`` with its top ``top`` m high, fingers ``along``."""
        z = max(top - self.world.params.radius, self.world.params.radius)
        return self.world.pick(xy, float(np.arctan2(along[1], along[0])), z)

    def drag(self, xy: np.ndarray, top: float, along: np.ndarray, shift: np.ndarray, failure: str) -> None:
        """Take the rope seen at ``xy`` (fingers ``along``) and drag it by ``shift`` on the table."""
        if not self.pick(xy, top, along):
            raise StepFailed(failure)
        self.world.carry([shift], lift=0.0)
        self.world.let_go()

    def carry(self, move: Move, clear: Observation, now: Observation) -> int:
        """Grasp the rope at arc ``move.at`` of the ``clear`` view where it is seen ``now``, carry
        it through ``move.path``, let go and rise; returns the grasps missed.

        A miss means a pad came down on the rope and may have pushed it: the hand rises, looks again
        and tries beside it along the rope (inwards only, at an end)."""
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
            if self.pick(*now.snap(clear.point(at + shift)), tangent):
                break
        else:
            raise StepFailed("the hand could not grasp the rope")
        turn = 0.0
        if move.heading is not None:
            heading = move.heading
            turn = float(np.arctan2(heading[1], heading[0]) - np.arctan2(tangent[1], tangent[0]))
            turn = (turn + np.pi) % (2 * np.pi) - np.pi
            # Held beside the planned place, the end is carried to the planned places shifted back
            # along ``heading`` by as much, so that it goes where it was planned to.
            offset = clear.point(at) - clear.point(at + shift) + shift * heading
            path = [q + offset for q in path]
        self.world.carry(path, lift=move.lift, turn=turn, glide=move.glide)
        self.world.let_go()
        return k
