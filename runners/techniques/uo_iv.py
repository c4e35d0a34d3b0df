"""UO_IV with one hand: a rope end taken back out of its crossing (docs/runner.md, UO_IV)."""

from __future__ import annotations

import numpy as np
from knotasp.runners.corrections import square_up
from knotasp.runners.observe import Observation
from knotasp.runners.params import RunnerParams
from knotasp.runners.technique import Attempt, Move, Technique, front_grasp, passage_index, variants

from knotasp.notation import State
from knotasp.operations import Step
from knotasp.polyline import bearing, turned, unit


def terminal(step: Step, state: State) -> int:
    """Symbol index of the passage of the step's crossing nearest the step's end."""
    ends = [i for i, p in enumerate(state.passages) if p.label == step.crossings[0]]
    return ends[-1] if step.end == "right" else ends[0]


def before_end(step: Step, state: State) -> int:
    """Symbol index of the passage met just before the end's own on the way to the end."""
    end = terminal(step, state)
    return end - 1 if step.end == "right" else end + 1


def kink(step: Step, state: State) -> bool:
    """Whether the step's end leaves a loop of its own crossing (the passage before the end's is
    the crossing's other one)."""
    previous = before_end(step, state)
    return 0 <= previous < len(state) and state.passages[previous].label == step.crossings[0]


class UncrossEnd(Technique):
    """Up-end (the terminal segment on top): swung about its crossing, over the other strand, or
    the planner's ALONG grasp, the end carried back over the crossing in one move; one longer
    than ``long_up_end`` is pulled back through as a down-end is.  Down-end: held just behind the
    crossing and pulled back along its axis in pulls (not the planner's grasp: carried ACROSS,
    the upper strand drags the whole knot), the crossing squared up again whenever the pulls have
    closed it; a kink's end the same way, in pulls alone."""

    def remaining(self, step: Step, state: State, obs: Observation) -> float:
        """Length (m) of the observed rope from the crossing to the step's end."""
        tip = obs.symbol_arc(len(state) if step.end == "right" else -1)
        return abs(tip - obs.symbol_arc(terminal(step, state)))

    def pull(self, step: Step, state: State, obs: Observation) -> float:
        """Length (m) of one pull of a down-end from behind its crossing: ``pull_most``,
        ``long_pull`` where the end trails more than ``long_end`` of rope behind it, ``kink_pull``
        at a kink (whose end trails the rest of the rope), or just what draws the tip out to where
        the rope is held (what longer pulls gain and cost: docs/runner.md, UO_IV)."""
        p, rest = self.params, self.remaining(step, state, obs)
        most = p.kink_pull if kink(step, state) else p.long_pull if rest > p.long_end else p.pull_most
        return min(most, rest + p.near)

    def end_crossing(self, step: Step, state: State, obs: Observation) -> float:
        return obs.symbol_arc(terminal(step, state))

    def next_move(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> Move:
        return self._moves(step, state, obs, attempt)[0]

    def candidates(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> list[Move]:
        """At a step's first move, at every whole carry and where a down-end's pulls have stalled:
        the usual move, the others of ``_moves`` and the variants of every move longer than a
        pull (turning or stretching a pull decides nothing)."""
        moves = self._moves(step, state, obs, attempt)
        if len(moves) == 1 and not moves[0].whole:  # a pull or a squaring-up: nothing to choose
            return moves
        if moves[0].whole and len(moves) > 1 and state.passages[terminal(step, state)].part == "l":
            # A stalled down-end is pulled on unless the lifted carry is predicted to gain: the
            # model has called a carry harmless that tangled the end in the world (seeds 11, 17).
            moves = [moves[-1], *moves[:-1]]
        if len(moves) > 1 and attempt.done % self.params.pulls:  # pulling on past a stall: the two alone
            return moves
        pull = self.pull(step, state, obs)
        return [*moves, *(v for m in moves if m.length > pull for v in variants(m, self.params))]

    def _moves(self, step: Step, state: State, obs: Observation, attempt: Attempt) -> list[Move]:
        """The usual next move first.  At a down-end's first move, also the end drawn out in one
        pull; where its pulls stall, the lifted carry and a pull more (not at a kink)."""
        front_grasp(step)  # the planner's grasp must be one the hand above can take
        p, done = self.params, attempt.done
        right = step.end == "right"
        outward = 1.0 if right else -1.0  # arc direction from the crossing towards the step's end
        end = terminal(step, state)
        s0 = obs.symbol_arc(end)
        tip = obs.symbol_arc(len(state) if right else -1)
        previous = before_end(step, state)
        loop = kink(step, state)
        up_end = state.passages[end].part == "u"  # the one-hand planner's ALONG grasp, b on the end
        # Held past the crossing, lifted and carried back over it by the end's length.
        at = s0 + outward * min(p.near, 0.5 * abs(tip - s0))
        reach = abs(tip - at) + p.near + p.increment * (done % p.pulls)
        carry = Move(at, [-outward * reach * obs.tangent(s0, p.tangent_reach)], lift=p.up_end_lift, whole=True)
        # An up-end, swung unless it meets other rope where the carry may not; a long one has no
        # face to be laid in, and is pulled back through along its own path like a down-end.
        if up_end and abs(tip - s0) <= p.long_up_end:
            found = self.swing(step, state, obs)
            if found is None:
                return [carry]
            swing, strands = found
            if strands:
                return [carry, swing]
            # Carried back, the end pushes its length of rope into its own rope: a long one curls
            # it into a kink, which the nominal model does not foresee (docs/runner.md, UO_IV).
            return [swing, carry] if abs(tip - s0) < p.short_up_end else [swing]
        behind = obs.symbol_arc(previous)
        other = obs.symbol_arc(passage_index(state, step.crossings[0], "l" if up_end else "u"))
        hold = s0 - outward * min(p.near, 0.5 * abs(s0 - behind))  # just behind the crossing
        length = self.pull(step, state, obs)
        pull = Move(hold, [length * pull_way(obs, s0, hold, other, outward, length, p, loop)], lift=0.0)
        shallow = obs.crossing_angle(s0, other, p.square_reach) < p.square_angle
        if done and shallow and not attempt.stale and abs(tip - s0) > 2 * p.near:
            pull = square_up(obs, s0, other, outward, p)  # the pulls closed the crossing: opened first
        if loop:
            return [pull]  # a kink: pulled through alone (docs/runner.md, UO_IV)
        if done >= p.pulls and not attempt.shortening:
            return [carry, pull]  # the pulls stalled: the end lifted out instead, or pulled on
        # The end drawn out in one pull from behind, along its line at the crossing.
        drawn = Move(hold, [-outward * (abs(tip - s0) + p.near) * obs.tangent(s0, p.tangent_reach)], lift=0.0)
        return [pull, drawn] if done == 0 else [pull]

    def swing(self, step: Step, state: State, obs: Observation) -> tuple[Move, int] | None:
        """An up-end held near its tip, drawn straight and swung about its crossing, over the other
        strand, onto the side its own rope comes from (carried back along itself, a long end pushed
        its own rope into new loops: docs/runner.md, UO_IV), with the number of strands it meets on
        the table on the way or lies across at the end; None where no way keeps in view.

        Of the ways between the other strand's arms and the end's own rope, kept ``swing_margin``
        from both and inside the camera's view, the one that passes over the fewest strands, then
        the shortest that lays the end ``swing_room`` clear of other rope: the further it goes, the
        tighter the end is bent back at the crossing."""
        p, right = self.params, step.end == "right"
        outward = 1.0 if right else -1.0
        s0, tip = obs.symbol_arc(terminal(step, state)), obs.symbol_arc(len(state) if right else -1)
        centre = obs.point(s0)
        at = tip - outward * min(p.tip_hold, 0.5 * abs(tip - s0))
        held = obs.point(at) - centre
        start = bearing(held)
        # Drawn straight along its chord first: a slack end would not follow the swing at the crossing.
        radius = max(p.swing_taut * abs(at - s0), float(np.linalg.norm(held)))
        while radius > p.near and not self.inside_view(centre + radius * unit(start)):
            radius -= p.increment
        other = obs.symbol_arc(passage_index(state, step.crossings[0], "l"))
        strand = obs.tangent(other, p.tangent_reach)
        own = bearing(-outward * obs.tangent(s0, p.tangent_reach))  # where the end's own rope comes in
        # The rope a swing may meet: all but the end's own piece and the two strands at the crossing.
        free = ((obs.arc - s0) * outward < -p.near) & (np.abs(obs.arc - other) > p.near)
        rest = obs.line[free] - centre

        # On the way the end rises from the crossing to the hand: it drags on the table only near the
        # crossing, over the other strand's arm there (which it must pass) and whatever else lies there.
        inner, low = min(p.near, 0.5 * radius), min(radius, max(p.swing_low * radius, 2 * p.near))
        passed = ~free | (np.abs(obs.arc - other) < low)

        def met(angle: float, reach: float, skip: np.ndarray) -> int:  # pieces the end meets at ``angle``
            u = unit(angle)
            return obs.rope.segment_hits(centre + inner * u, centre + reach * u, skip)

        swings: list[tuple[int, bool, float, float]] = []  # (strands met, crowded, angle swept, sense)
        for arm in (bearing(strand), bearing(-strand)):  # over the other strand's arm either way
            way = 1.0 if (own - arm) % (2 * np.pi) < np.pi else -1.0  # from the arm towards the own rope
            width = (way * (own - arm)) % (2 * np.pi)
            for share in np.linspace(0.0, 1.0, p.swing_ways) if width > 2 * p.swing_margin else ():
                target = arm + way * (p.swing_margin + share * (width - 2 * p.swing_margin))
                if not self.inside_view(centre + radius * unit(target)):
                    continue
                swept = (way * (target - start)) % (2 * np.pi)
                on_the_way = start + way * np.arange(p.swing_leg / 2, swept, p.swing_leg / 2)
                strands = sum(met(a, low, passed) for a in on_the_way) + met(target, radius, ~free)
                crowded = _clearance(rest, unit(target), radius) < p.swing_room
                swings.append((strands, crowded, swept, way))
        if not swings:
            return None
        strands, _, swept, way = min(swings)
        legs = max(1, int(np.ceil(swept / p.swing_leg)))
        straight = radius * unit(start)
        path = [turned(straight, way * swept * k / legs) - held for k in range(1, legs + 1)]
        if np.linalg.norm(straight - held) > p.tangent_reach:
            path.insert(0, straight - held)
        return Move(at, path, lift=p.up_end_lift, pivot=centre, whole=True), strands


def pull_way(obs: Observation, s0: float, hold: float, other: float, outward: float, length: float,
             p: RunnerParams, loop: bool = False) -> np.ndarray:  # fmt: skip
    """Unit direction in which a down-end held at arc ``hold`` is pulled ``length`` back through
    its crossing at arc ``s0`` (the other strand's passage at arc ``other``): back along the rope
    at the hold, turned by the least of ``pull_turns`` steps up to ``pull_turn`` either way that
    lays the drawn piece, from the crossing to where the hold ends up, ``pull_clear`` from other
    rope; straight back where none does.  Pulled straight on a curved piece, the drawn rope cuts
    across the loop behind the crossing and over what lies there (docs/runner.md, UO_IV).

    At a kink (``loop``) the pull is first turned ``kink_open`` of the way out of the loop, away
    from its middle: pulled along itself, the loop ahead of the hand is pushed together and
    buckles into a new kink, where pulled out of it, it is drawn taut."""
    back = -outward * obs.tangent(hold, p.tangent_reach)
    if loop:
        lo, hi = sorted((s0, other))
        out = obs.point(hold) - obs.line[(obs.arc > lo) & (obs.arc < hi)].mean(axis=0)
        turned_out = (1.0 - p.kink_open) * back + p.kink_open * out / np.linalg.norm(out)
        back = turned_out / np.linalg.norm(turned_out)
    behind = (obs.arc - s0) * outward
    # All rope but the end's piece being drawn and the other strand's arms at the crossing.
    rest = obs.line[((behind < -(2 * p.near + length)) | (behind > p.near)) & (np.abs(obs.arc - other) > p.near)]
    centre, held = obs.point(s0), obs.point(hold)
    for k in range(p.pull_turns + 1):
        for sense in (1.0, -1.0) if k else (1.0,):
            way = turned(back, sense * k * p.pull_turn / max(p.pull_turns, 1))
            chord = held + length * way - centre
            reach = float(np.linalg.norm(chord))
            if _clearance(rest - centre, chord / reach, reach) >= p.pull_clear:
                return way
    return back


def _clearance(rope: np.ndarray, direction: np.ndarray, length: float) -> float:
    """Distance (m) from the segment along ``direction`` from the origin, ``length`` long, to the
    nearest of the points ``rope``."""
    if not len(rope):
        return float("inf")
    along = np.clip(rope @ direction, 0.0, length)
    return float(np.min(np.linalg.norm(rope - along[:, None] * direction, axis=1)))
