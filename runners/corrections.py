"""Corrective moves: the rope changed so that the eye cannot read it, or a step needs it first.

Each returns the retries it counts (every corrective move is one, and so is every missed grasp).
Why each exists is in docs/runner.md (What the runner does per operation)."""

from __future__ import annotations

import numpy as np
from knotasp.runners.hand import Manipulator
from knotasp.runners.observe import Observation
from knotasp.runners.params import RunnerParams
from knotasp.runners.technique import Move, StepFailed
from knotasp.sim.world import Camera

from knotasp.polyline import perpendicular


def turn_over(obs: Observation, at: float, pivot: np.ndarray, axis: np.ndarray, p: RunnerParams,
              extra: float = 0.0) -> Move:  # fmt: skip
    """A loop turned over: the rope at arc ``at`` lifted and laid down mirrored across the line
    through ``pivot`` along ``axis`` (and ``extra`` m further the same way)."""
    d = axis / np.linalg.norm(axis)
    v = obs.point(at) - pivot
    shift = 2 * (v @ d) * d - 2 * v
    if extra:
        shift = shift + extra * shift / (np.linalg.norm(shift) + 1e-12)
    return Move(at, [shift], lift=p.turn_over_lift)


def square_up(obs: Observation, s: float, other: float, outward: float, p: RunnerParams) -> Move:
    """The end's piece just past the crossing at arc ``s`` laid square across the other strand
    again (its passage at arc ``other``): held ``near`` m towards the end and moved
    ``square_share`` times the way that would put it square.  A down-end pulled through a
    crossing drags the other strand round into line with itself, and strands that touch along a
    line hold each other (docs/runner.md, UO_IV)."""
    at = s + outward * p.near
    across = obs.tangent(other, p.square_reach)
    shift = p.square_share * ((obs.point(s) - obs.point(at)) @ across) * across
    return Move(at, [shift], lift=p.push_lift)


def free_end(hand: Manipulator, end: str, crossing: float, clear: Observation, now: Observation,
             pulled: float) -> int:  # fmt: skip
    """Push the end being taken out of the crossing at arc ``crossing`` (of the ``clear`` view)
    sideways off the strand it lies against, towards the side with less rope.

    The point pushed is the one of the end's part of the rope (drawn back along the rope by what
    was ``pulled`` since) nearest where the eye is unsure, or the tip if it gives no place."""
    p = hand.params
    right = end == "right"
    s0 = crossing - (pulled if right else -pulled)
    lo, hi = (s0, clear.length - pulled - p.end_margin) if right else (pulled + p.end_margin, s0)
    lo, hi = np.clip([lo, hi], p.end_margin, clear.length - p.end_margin)  # never the clamped end
    arcs = np.linspace(lo, hi, 60) if hi > lo else np.array([hi])
    spot = now.unsure_at()
    s = hi if right else lo
    if spot is not None:
        s = float(arcs[np.argmin([np.linalg.norm(clear.point(a) - spot) for a in arcs])])
    at = clear.point(s)
    normal = perpendicular(clear.tangent(s, p.tangent_reach))
    seen = now.skeleton[:, :2]
    crowd = [int((np.linalg.norm(seen - (at + k * p.crowd_offset * normal), axis=1) < p.crowd_radius).sum())
             for k in (1, -1)]  # fmt: skip
    side = normal if crowd[0] <= crowd[1] else -normal
    hand.say("pushing the end off the strand it lies against")
    return hand.carry(Move(s, [p.push * side], p.push_lift), clear, now) + 1


def part_tip(hand: Manipulator, end: str, now: Observation) -> int:
    """Lay the tip of an end that may touch a strand clear of it: taken back from the tip and laid
    away from the nearest rope beyond the end's own last piece (straight back along itself if it
    lies on that rope), so that the next view shows it clear of the strand or under it."""
    p = hand.params
    inward = -1.0 if end == "right" else 1.0  # arc direction from the tip into the rope
    tip = now.length if end == "right" else 0.0
    x = now.point(tip)
    rest = now.line[(now.arc - tip) * inward > p.tip_own]
    away = x - rest[np.argmin(np.linalg.norm(rest - x, axis=1))] if len(rest) else np.zeros(2)
    if np.linalg.norm(away) < p.tip_parallel:
        away = inward * now.tangent(tip, p.tangent_reach)
    hand.say("the end may touch a strand: laying its tip clear")
    move = Move(tip + inward * p.tip_back, [p.tip_lay * away / np.linalg.norm(away)], p.push_lift)
    return hand.carry(move, now, now) + 1


def draw_on(hand: Manipulator, now: Observation, put: np.ndarray, direction: np.ndarray) -> int:
    """After a whole move the end is taken where the hand put it down and drawn on the same way,
    which parts it from a strand it lies against and lays the piece it trails straight (the move
    is not repeated from the last clear view: the knot has moved since)."""
    hand.say("drawing the end on, clear of the strand it lies against")
    failure = "the hand could not grasp the end where it put it"
    hand.drag(*hand.grasp_place(now, put), direction, hand.params.draw_on * direction, failure)
    return 1


def bring_into_view(hand: Manipulator, now: Observation, camera: Camera) -> int:
    """Draw rope that reaches the edge of the camera's view back in: the seen rope nearest the
    edge is held inside it and drawn a short way towards the middle of the table, and again at
    the next such view: the view cannot say how much rope is out, and a long draw where little
    is out pushes the rope between the hand and the knot into a loop."""
    p = hand.params
    xy = now.skeleton[:, :2] - camera.position[:2]
    edge = np.abs(xy).max(axis=1)
    inside = np.flatnonzero(edge < camera.half_view - p.edge_inside)
    if not len(inside):
        raise StepFailed("the rope is out of the camera's view")
    k = inside[np.argmax(edge[inside])]
    near = xy[np.linalg.norm(xy - xy[k], axis=1) < p.edge_around]
    along = np.linalg.svd(near - near.mean(axis=0))[2][0]  # the rope's direction there
    hand.say("drawing the rope back into the camera's view")
    inwards = -p.edge_draw * xy[k] / np.linalg.norm(xy[k])
    failure = "the hand could not grasp the rope at the edge of the view"
    hand.drag(now.skeleton[k, :2], float(now.skeleton[k, 2]), along, inwards, failure)
    return 1
