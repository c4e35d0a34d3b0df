"""CO_IV(i) with one hand (Sec. V): the end laid over, or tucked under, the other strand at the
goal's dividing points, from the side that gives crossing i the goal's sign (docs/runner.md, Tying)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from knotasp.runners.observe import Observation
from knotasp.runners.route import Table
from knotasp.runners.technique import Attempt, Move, StepFailed, Technique

from knotasp.notation import State
from knotasp.operations import Step
from knotasp.polyline import perpendicular

Across = Callable[[float], np.ndarray]  # arc length -> the unit direction the end crosses the strand there
Legs = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]  # place -> short of it, past it, rope not met


# The side of a kink's strand, in units of the crossing direction m, on which the end's tip must
# lie for the kink to be closed (``CrossEnd.kink_place``): a tucked tip lies where m points, a led
# end comes from the other side.
TUCKED, LED = 1.0, -1.0


def kink_turns_left(step: Step, after: State) -> bool:
    """Whether a rope must bend anticlockwise, walked from E_l, for the kink that ``step`` makes
    with E_r (``after``: the state it leads to) to be closed: the tip lies on the ``TUCKED`` or
    ``LED`` side of m = -sign * perp(t), and perp(t) is t's left."""
    if step.op != "CO_IV" or step.end != "right":
        return False
    (c,) = step.crossings
    end = [q for q in after.passages if q.label == c][-1]  # the end's passage: the later one
    return (TUCKED if end.part == "l" else LED) * -end.sign > 0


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
        inside = any(min(s_l, s_u) < a < max(s_l, s_u) for a in obs.passage_arcs)
        if abs(tip - s_u) > abs(tip - s_l):
            strand = self.tuck_place(obs, state, (c, "u"), s_u, across, outward, at) if inside else (
                self.kink_place(obs, c, self.kink_strand(s_u, obs, outward), TUCKED, across, outward))  # fmt: skip
            return self.tuck_under(obs, tip, strand, across, outward, done, kink=not inside)
        if inside:
            # Over a strand inside the knot: where the end's line from its last crossing meets the
            # stretch of D_i^l, across it and on, laid down gliding so the trailed piece lies taut.
            # The end is not turned: turned inside a knot, the held piece curls the rope behind it.
            beyond = min(abs(tip - s_u), p.beyond_inside) + p.increment * done
            x_at, way = self.clear_place(obs, state, (c, "l"), across, beyond, outward, at)
            x, m = obs.point(x_at), across(x_at)
            path = [q - start for q in (*way, x - p.approach * m, x + p.approach * m, x + beyond * m)]
            return Move(at, path, lift=p.cross_lift, glide=True, whole=True)
        # A kink (no passage between D_i^l and D_i^u): the end, turned to lead, is carried across the
        # strand a little before D_i^l and on by the rope the goal has beyond D_i^u, as far as the
        # camera's view allows; the rope it trails closes the loop.
        before = max([0.0, *(a for a in obs.passage_arcs if a < s_l)])
        x_at = s_l - p.kink_back * (s_l - before)
        placed = self.kink_place(obs, c, x_at, LED, across, outward)
        x, m = obs.point(placed), across(s_l if placed == x_at else placed)  # the drawing's way where it fits
        beyond = min(abs(tip - s_u), self.room(x, m) - p.view_margin) + p.increment * done
        path = [x - p.approach * m - start, x + p.approach * m - start, x + beyond * m - start]
        return Move(at, path, lift=p.cross_lift, heading=outward * m)

    def tuck_under(self, obs: Observation, tip: float, s_u: float, across: Across, outward: float, done: int,
                   kink: bool) -> Move:  # fmt: skip
        """A down-end CO_IV: the end laid off D_i^u's strand pointing at it, then that strand, where
        it is nearest the tip, carried over the tip (as the paper says, the upper part is grasped).
        A kink's end is laid deep and its strand carried far, so that the end comes out long
        enough to be led through the loop after; the strand over it is too light to hold it while
        the end is drawn out further (docs/runner.md, Tying)."""
        p = self.params
        far, near, carry = (p.kink_tuck_far, p.kink_tuck_near, p.kink_tuck_carry) if kink else (
            p.tuck_far, p.tuck_near, p.tuck_carry)  # fmt: skip
        if done % 2 == 0:
            at = tip - outward * p.tuck_hold
            a, m, start = obs.point(s_u), across(s_u), obs.point(at)
            # Led round the rope in its way: carried straight over it, the end would lie on it
            # (straight as before where no way round is found).
            way = self.table(obs, at, outward).way(start, a + far * m) or [a + far * m]
            path = [q - start for q in (*way, a + near * m)]
            return Move(at, path, lift=p.tuck_lift, heading=-outward * m)
        window = np.linspace(s_u - p.tuck_window, s_u + p.tuck_window, 41)
        held = float(window[np.argmin([np.linalg.norm(obs.point(a) - obs.point(tip)) for a in window])])
        return Move(held, [(carry + p.tuck_more * (done // 2)) * across(held)], lift=p.cross_lift)

    def kink_place(self, obs: Observation, c: int, wanted: float, side: float, across: Across,
                   outward: float) -> float:  # fmt: skip
        """Where kink ``c`` takes its strand: ``wanted`` if the end's tip lies at least ``kink_side``
        on the ``side`` of that strand's line that its crossing is made from (``TUCKED`` or
        ``LED``), else the nearest such place with ``kink_loop`` of rope on to the tip. The rope the end trails closes
        the loop, and a dragged end lays its rope where it is pulled taut: the loop can only be
        closed where the rope already bends round towards that side (docs/runner.md, Tying)."""
        p = self.params
        tip_arc = obs.length if outward > 0 else 0.0
        tip = obs.point(tip_arc)

        def fits(s: float) -> bool:
            return side * float((tip - obs.point(s)) @ across(s)) >= p.kink_side

        if fits(wanted):
            return wanted
        if (tip_arc - wanted) * outward < p.kink_loop:  # the knot so far has used the rest of the rope
            fixed_end = obs.length - tip_arc
            end = abs(tip_arc - max(obs.passage_arcs, key=lambda a: a * outward, default=fixed_end))
            raise StepFailed(f"the end is too short for kink {c}: {end * 100:.0f} cm of rope past the knot's last "
                             f"crossing, and the kink's loop needs {p.kink_loop * 100:.0f} cm")  # fmt: skip
        far = tip_arc - outward * p.kink_loop
        arcs = np.arange(min(wanted, far), max(wanted, far), p.place_step)
        # The fixed end's side of ``wanted`` is not searched: the strand needs its reach from there.
        places = [float(s) for s in arcs if (s - wanted) * outward >= 0 and fits(s)]
        if not places:
            raise StepFailed(f"the rope nowhere bends the way kink {c} needs: its end cannot come at the strand from "
                             "the side the crossing's sign needs (lay the rope bending the other way)")  # fmt: skip
        return min(places, key=lambda s: abs(s - wanted))

    def kink_strand(self, s_u: float, obs: Observation, outward: float) -> float:
        """Where a down-end kink's upper strand is taken: at D_i^u, or further from the fixed end
        if the rope back to it is shorter than ``kink_reach`` (the strand could not be carried over
        the tip). Which place a kink's passage has on the rope does not change the state."""
        p = self.params
        if outward > 0:
            before = max([0.0, *(a for a in obs.passage_arcs if a < s_u)])
            return max(s_u, before + p.kink_reach)
        after = min([obs.length, *(a for a in obs.passage_arcs if a > s_u)])
        return min(s_u, after - p.kink_reach)

    def tuck_place(self, obs: Observation, state: State, point: tuple[int, str], wanted: float, across: Across,
                   outward: float, at: float) -> float:  # fmt: skip
        """Where a down-end crossing inside the knot takes its strand: the place on the stretch of
        ``point`` nearest the drawing's (``wanted``) from which the tip's straight way there, and the
        rope it trails taut from the end's last crossing, meet no other rope (a dragged end lays its
        rope where it is pulled taut, not along the hand's way); ``wanted`` if there is none (the
        tip is then led round the rope)."""
        p, rope = self.params, obs.rope
        last = obs.symbol_arc(len(state) - 1 if outward > 0 else 0)
        start, origin = obs.point(at), obs.point(last + outward * p.around_place)  # the trailed rope's start
        own = (obs.arc - last) * outward > -p.own_piece

        def clear(s: float) -> bool:
            a, m = obs.point(s), across(s)
            far, near = a + p.tuck_far * m, a + p.tuck_near * m
            other = own | (np.abs(obs.arc - s) < p.around_place)
            legs = ((start, far, own), (far, near, other), (origin, near, own))
            return not any(rope.segment_hits(x, y, skip) for x, y, skip in legs)

        if clear(wanted):
            return wanted
        lo, hi = self.stretch(point, state, obs)
        places = [float(s) for s in np.arange(lo, hi, p.place_step) if clear(s)]
        return min(places, key=lambda s: abs(s - wanted)) if places else wanted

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

    def table(self, obs: Observation, at: float, outward: float) -> Table:
        """The rope in the way of the end held at arc ``at``, and the part of the view it may use."""
        p, camera = self.params, self.context.camera
        moving = (obs.arc - at) * outward > -p.route_own
        return Table(obs.rope, moving, camera.position[:2], camera.half_view - p.view_margin, p.route_clearance,
                     p.route_spacing)  # fmt: skip

    def room(self, x: np.ndarray, direction: np.ndarray) -> float:
        """How far (m) from ``x`` along ``direction`` the camera's view reaches."""
        camera = self.context.camera
        offset = x - camera.position[:2]
        reach = [(np.sign(d) * camera.half_view - o) / d for o, d in zip(offset, direction) if abs(d) > 1e-9]
        return float(min(reach))

    def clear_place(self, obs: Observation, state: State, point: tuple[int, str], across: Across, beyond: float,
                    outward: float, at: float) -> tuple[float, list[np.ndarray]]:  # fmt: skip
        """Where the end held at ``at`` crosses for ``point``, and the waypoints on the table it is
        led through before it turns across there: where its line from its last crossing meets the
        stretch of ``point``, if that lead and the carry across meet no other rope; else the place
        nearest the drawing's that such a lead reaches without meeting rope; else the nearest that
        a lead round the rope reaches (``led_round``); else the nearest with the fewest rope met."""
        p = self.params
        lo, hi = self.stretch(point, state, obs)
        last = obs.symbol_arc(len(state) - 1 if outward > 0 else 0)  # the end's last crossing
        own = (obs.arc - last) * outward > -p.own_piece  # the end's own piece
        origin, rope = obs.point(last), obs.rope

        def legs(s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            """Short of the place at arc ``s``, past it, and the rope not counted as met there."""
            x, m = obs.point(s), across(s)
            return x - p.approach * m, x + beyond * m, own | (np.abs(obs.arc - s) < p.around_place)

        def hits(s: float) -> int | None:
            short, far, other = legs(s)
            if (short - origin) @ across(s) <= 0:
                return None  # the lead would come at it from the wrong side
            return rope.segment_hits(origin, short, other) + rope.segment_hits(short, far, other)

        lead = outward * obs.tangent(last, p.tangent_reach)
        ahead = rope.ray_hit(origin, lead, (obs.arc >= lo) & (obs.arc <= hi), p.lead_start)
        if ahead is not None and hits(ahead) == 0:
            return ahead, []
        wanted = self.dividing_arc(point, state, obs)
        arcs = np.arange(lo, hi, p.place_step)
        places = [(h, abs(s - wanted), float(s)) for s in arcs if (h := hits(s)) is not None]
        if places and min(places)[0] == 0:
            return min(places)[2], []
        routed = self.led_round(obs, arcs, wanted, legs, at, outward)
        if routed is not None:
            return routed
        if not places:
            raise StepFailed(f"no place on the rope for {point} that the end can reach from the right side")
        return min(places)[2], []

    def led_round(self, obs: Observation, arcs: np.ndarray, wanted: float, legs: Legs, at: float,
                  outward: float) -> tuple[float, list[np.ndarray]] | None:  # fmt: skip
        """The place among ``arcs`` nearest ``wanted`` that the end reaches round the rope: drawn
        out first along its own line (through under a strand that lies over it, not dragging that
        strand aside), then by a way that passes over no rope to short of the place, from where
        the carry across meets no rope but the strand there (``legs``, as ``clear_place`` has them)."""
        p = self.params
        start, tip = obs.point(at), obs.length if outward > 0 else 0.0
        out = start + p.route_lead * outward * obs.tangent(tip, p.tangent_reach)
        table = self.table(obs, at, outward)
        if obs.rope.segment_hits(start, out, table.moving):
            return None
        found = []
        for s in arcs:
            short, far, other = legs(s)
            if obs.rope.segment_hits(short, far, other):
                continue
            way = table.way(out, short)
            if way is not None:
                found.append((abs(s - wanted), float(s), [out, *way[:-1]]))
        if not found:
            return None
        _, s, way = min(found, key=lambda f: f[0])
        return s, way
