"""Moves chosen by foresight: each candidate move rolled out in the hand's model of the rope
(``runners.model``), and the one whose predicted state lies nearest the goal made."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from knotasp.runners.model import ModelRope
from knotasp.runners.observe import Observation
from knotasp.runners.technique import Move

from knotasp.notation import State

Follow = Callable[[State, Observation], Move | None]  # the move the runner would make next from a state seen so
FAR = 1_000  # steps to the goal from a state no plan leaves, or from a rope the camera would not see


@dataclass
class Foresight:
    """Rolls candidates out in ``model`` and ranks their predicted states by ``steps_left`` (the
    length of the plan from a state to the goal); counts how often a prediction came true."""

    model: ModelRope
    steps_left: Callable[[State], int]
    say: Callable[[str], None]
    rolled: int = 0  # moves rolled out
    chosen: int = 0  # moves made on a prediction
    matched: int = 0  # of those, predictions the next view agreed with
    unseen: int = 0  # of those, predictions the next view could not check (the eye unsure)
    prediction: State | None = None  # of the move just made, until the next clear view
    _left: dict[State, int] = field(default_factory=dict)

    def left(self, state: State | None) -> int:
        if state is None:
            return FAR
        key = state.relabelled()
        if key not in self._left:
            self._left[key] = self.steps_left(key)
        return self._left[key]

    def choose(self, moves: list[Move], obs: Observation, follow: Follow) -> Move:
        """The first of ``moves`` (the technique's order) predicted to get nearest the goal, in
        one move or, where the move leaves another state as far from it, in that move and the
        one ``follow`` makes next; if none gets nearer, the first (the technique's own)."""
        self.prediction = None
        if len(moves) == 1 or obs.state is None:
            return moves[0]
        self.model.lay(obs)
        here = obs.state.relabelled()
        now = self.left(here)
        rollouts = [self.model.roll_out(move, obs) for move in moves]
        self.rolled += len(rollouts)
        lefts = [self.left(r.state) for r in rollouts]
        worth = [(left, 1) for left in lefts]
        for k, r in enumerate(rollouts):
            if lefts[k] != now or r.state is None or r.state.relabelled() == here:
                continue
            self.model.roll_out(moves[k], obs)  # the rope as that move leaves it, to go on from
            view = self.model.view()
            then = follow(r.state, view)
            if then is not None:
                self.rolled += 1
                ahead = self.left(self.model.roll_out(then, view, afresh=False).state)
                worth[k] = (ahead, 2) if ahead < lefts[k] else worth[k]
        seen = Counter(r.state.ascii() if r.state is not None else r.why for r in rollouts)
        self.say("foresight: " + ", ".join(f"{n} x {s}" for s, n in seen.most_common()))
        best = min(range(len(moves)), key=lambda k: worth[k])
        if worth[best][0] >= now:
            # Nothing gains: the technique's own move.  A predicted loss is not trusted enough to
            # veto it: the model's rope is nominal, and a lifted move's ending is the part it gets
            # wrong most (docs/runner.md, Foresight).
            self.say("foresight: no move gets nearer the goal in the model; the technique's own move")
            return moves[0]
        self.prediction = rollouts[best].state
        self.chosen += 1
        ahead = " and the next move" if worth[best][1] == 2 else ""
        self.say(f"foresight: move {best + 1} of {len(moves)}{ahead} predicted to leave {self.prediction.ascii()}")
        return moves[best]

    def check(self, seen: State | None) -> None:
        """The view after a move: did the model predict what it shows?"""
        if self.prediction is not None:
            if seen is None:
                self.unseen += 1
            else:
                self.matched += int(seen.relabelled() == self.prediction.relabelled())
            self.prediction = None

    def report(self) -> dict:
        return {"rolled": self.rolled, "chosen": self.chosen, "matched": self.matched, "unseen": self.unseen}
