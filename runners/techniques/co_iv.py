"""CO_IV(i) with one hand (Sec. V): the end laid over, or tucked under, the other strand at the
goal's dividing points, from the side that gives crossing i the goal's sign (docs/runner.md, Tying)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.technique import Attempt, Move, StepFailed, Technique

from knotasp.notation import State
from knotasp.operations import Step
from knotasp.polyline import perpendicular

Across = Callable[[float], np.ndarray]  # arc length -> the unit direction the end crosses the strand there


class CrossEnd(Technique):
    """The end's piece crosses the other strand (tangent t in arc order) along
    m = -sign * outward * perp(t): cross(upper, lower) of the arc-order tangents is the sign.
    A move that leaves the state unchanged is made again from the new view, a centimetre further."""

    def candidates(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> list[Move]:
        """The own move alone: rolled-out variants of it made the tie worse (docs/runner.md,
        session 15), so a tie's CO steps are not chosen by foresight."""
        return [self.next_move(step, state, obs, attempt)]

    def next_move(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> Move:
        dividing = self.context.dividing
        if dividing is None:
            raise StepFailed("CO steps need the goal's dividing points")
        p, done = self.params, attempt.done
        (c,) = step.crossings
        outward = 1.0 if step.end == "right" else -1.0  # arc direction from the crossing towards the end
        tip = obs.symbol_arc(len(state) if outward > 0 else -1)
        s_u, s_l = (self.dividing_arc((c, part), state, obs) for part in ("u", "l"))
        sign = self.context.goal.sign(c)

        def across(s: float) -> np.ndarray:
            return -sign * outward * perpendicular(obs.tangent(s, p.tangent_reach))

        at = tip - outward * p.tip_hold
        start = obs.point(at)
        if abs(tip - s_u) > abs(tip - s_l):
            return self.tuck_under(obs, tip, s_u, across, outward, done)
        if any(min(s_l, s_u) < a < max(s_l, s_u) for a in obs.passage_arcs):
            # Over a strand inside the knot: where the end's line from its last crossing meets the
            # stretch of D_i^l, across it and on, laid down gliding so the trailed piece lies taut.
            # The end is not turned: turned inside a knot, the held piece curls the rope behind it.
            beyond = min(abs(tip - s_u), p.beyond_inside) + p.increment * done
            x_at = self.clear_place(obs, state, (c, "l"), across, beyond, outward)
            x, m = obs.point(x_at), across(x_at)
            path = [x - p.approach * m - start, x + p.approach * m - start, x + beyond * m - start]
            return Move(at, path, lift=p.cross_lift, glide=True, whole=True)
        # A kink (no passage between D_i^l and D_i^u): the end, turned to lead, is carried across the
        # strand a little before D_i^l and on by the rope the goal has beyond D_i^u, as far as the
        # camera's view allows; the rope it trails closes the loop.
        before = max([0.0, *(a for a in obs.passage_arcs if a < s_l)])
        x, m = obs.point(s_l - p.kink_back * (s_l - before)), across(s_l)
        beyond = min(abs(tip - s_u), self.room(x, m) - p.view_margin) + p.increment * done
        path = [x - p.approach * m - start, x + p.approach * m - start, x + beyond * m - start]
        return Move(at, path, lift=p.cross_lift, heading=outward * m)

    def tuck_under(self, obs: Observation, tip: float, s_u: float, across: Across, outward: float, done: int) -> Move:
        """A down-end CO_IV: the end laid off D_i^u's strand pointing at it, then that strand, where
        it is nearest the tip, carried over the tip (as the paper says, the upper part is grasped)."""
        p = self.params
        if done % 2 == 0:
            at = tip - outward * p.tuck_hold
            a, m, start = obs.point(s_u), across(s_u), obs.point(at)
            path = [a + p.tuck_far * m - start, a + p.tuck_near * m - start]
            return Move(at, path, lift=p.tuck_lift, heading=-outward * m)
        near = np.linspace(s_u - p.tuck_window, s_u + p.tuck_window, 41)
        held = float(near[np.argmin([np.linalg.norm(obs.point(a) - obs.point(tip)) for a in near])])
        return Move(held, [(p.tuck_carry + p.tuck_more * (done // 2)) * across(held)], lift=p.cross_lift)

    def dividing_arc(self, point: tuple[int, str], state: State, obs: Observation) -> float:
        """Arc on the observed rope of the goal's dividing point ``point``: between the nearest
        passages either side that the rope already has (or its ends), where the goal's drawing puts
        it between them (a plan over dividing points keeps the goal's labels and order)."""
        dividing = self.context.dividing
        assert dividing is not None
        anchors = [(0.0, 0.0), *((dividing[(q.label, q.part)], obs.symbol_arc(i))
                                 for i, q in enumerate(state.passages)), (1.0, obs.length)]  # fmt: skip
        fractions, arcs = zip(*anchors)
        return float(np.interp(dividing[point], fractions, arcs))

    def stretch(self, point: tuple[int, str], state: State, obs: Observation) -> tuple[float, float]:
        """The arcs between which the dividing point ``point`` may lie: the passages (or ends) that
        flank it in the goal, kept clear of them."""
        dividing = self.context.dividing
        assert dividing is not None
        f = dividing[point]
        fractions = [dividing[(q.label, q.part)] for q in state.passages]
        before = [obs.symbol_arc(i) for i, g in enumerate(fractions) if g < f]
        after = [obs.symbol_arc(i) for i, g in enumerate(fractions) if g > f]
        return max([0.0, *before]) + self.params.flank, min([*after, obs.length]) - self.params.flank

    def room(self, x: np.ndarray, direction: np.ndarray) -> float:
        """How far (m) from ``x`` along ``direction`` the camera's view reaches."""
        camera = self.context.camera
        offset = x - camera.position[:2]
        reach = [(np.sign(d) * camera.half_view - o) / d for o, d in zip(offset, direction) if abs(d) > 1e-9]
        return float(min(reach))

    def clear_place(self, obs: Observation, state: State, point: tuple[int, str], across: Across, beyond: float,
                    outward: float) -> float:  # fmt: skip
        """Where the end crosses for ``point``: where its line from its last crossing meets the
        stretch of ``point``, if that lead and the carry across meet no other rope; otherwise the
        place nearest the drawing's that such a lead reaches."""
        p = self.params
        lo, hi = self.stretch(point, state, obs)
        last = obs.symbol_arc(len(state) - 1 if outward > 0 else 0)  # the end's last crossing
        own = (obs.arc - last) * outward > -p.own_piece  # the end's own piece
        origin, rope = obs.point(last), obs.rope

        def hits(s: float) -> int | None:
            x, m = obs.point(s), across(s)
            short, far = x - p.approach * m, x + beyond * m
            if (short - origin) @ m <= 0:
                return None  # the lead would come at it from the wrong side
            other = own | (np.abs(obs.arc - s) < p.around_place)
            return rope.segment_hits(origin, short, other) + rope.segment_hits(short, far, other)

        lead = outward * obs.tangent(last, p.tangent_reach)
        ahead = rope.ray_hit(origin, lead, (obs.arc >= lo) & (obs.arc <= hi), p.lead_start)
        if ahead is not None and hits(ahead) == 0:
            return ahead
        wanted = self.dividing_arc(point, state, obs)
        places = [(h, abs(s - wanted), float(s)) for s in np.arange(lo, hi, p.place_step) if (h := hits(s)) is not None]
        if not places:
            raise StepFailed(f"no place on the rope for {point} that the end can reach from the right side")
        return min(places)[2]
