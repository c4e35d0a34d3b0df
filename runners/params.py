"""Every tuned number of the runner, with its unit, in one place that trials can vary."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace


@dataclass(frozen=True)
class RunnerParams:
    """The runner's budgets, the techniques' geometry and the corrective moves' sizes.

    Why each value is what it is (and what else was tried) is in docs/runner.md."""

    # --- budgets -------------------------------------------------------------------------------
    max_replans: int = 4  # re-plans in one run
    max_steps: int = 12  # steps (planned or re-planned) in one run
    max_retries: int = 4  # grasps tried per move; looks at an unclear rope before a run gives up
    max_unclear: int = 12  # corrective moves on unclear views in one step (a long pull may need many)
    unsure_away: float = 0.05  # m from the step's crossing beyond which an unclear view does not count in them
    max_unclear_away: int = 36  # unclear views in a row in one step, if the eye is unsure only of rope that far
    max_relooks: int = 2  # extra looks at a state no plan leaves (it may be a misreading)
    bound: float = 0.5  # m pulled in one step before giving up (the longest end is about this)
    bound_stretch: float = 3.0  # the bound is stretched to this many times while the end still shortens
    shortening: float = 0.02  # m the end must shorten by over the last ``shortening_views`` clear views
    shortening_views: int = 8  # clear views over which it is measured (squaring a crossing up shortens nothing)

    # --- looking -------------------------------------------------------------------------------
    settle: float = 0.5  # s the rope settles before the first look
    settle_more: float = 0.7  # s more settling at every further look at an unclear rope
    looks: int = 3  # looks at an unclear rope by default
    looks_in_step: int = 2  # looks after each move of a step
    tangent_reach: float = 0.01  # m either side over which a tangent is taken

    # --- grasping ------------------------------------------------------------------------------
    grasp_shift: float = 0.01  # m along the rope between the places tried after a missed grasp
    end_margin: float = 0.01  # m from a rope end inside which no grasp is tried
    regrasp_reach: float = 0.015  # m around where a rope slipped out of the hand in which it is grasped again
    clamp_keep: float = 0.003  # m (a rope radius) from the held rope's centre line: lying rope there is the clamp's

    # --- UO_IV: an end taken out of its crossing -----------------------------------------------
    increment: float = 0.02  # m per increment: small enough not to overshoot the next state
    pull_most: float = 0.02  # m a down-end is pulled back by at a time (less where less of it is left)
    kink_pull: float = 0.08  # m the same for a kink's end (it trails the rest of the rope)
    long_pull: float = 0.05  # m the same for an end that trails more than ``long_end`` behind its crossing
    long_end: float = 0.15  # m of down-end past its crossing beyond which it is pulled ``long_pull`` at a time
    kink_open: float = 0.5  # share of a kink's pull turned from back along its rope to straight out of its loop
    long_up_end: float = 0.11  # m of up-end past its crossing beyond which it is pulled back through, as a down-end
    short_up_end: float = 0.05  # m of up-end past its crossing below which its carry back is offered beside its swing
    pull_turn: float = 1.05  # rad at most that a down-end's pull is turned off its line to draw it clear of rope
    pull_turns: int = 3  # steps in which it is turned, each way
    pull_clear: float = 0.01  # m of table kept bare between the drawn piece and other rope, where it can be
    near: float = 0.03  # m from a crossing at which the rope is held: the 2.4 cm pads must miss the other strand
    pulls: int = 12  # increments of pulling a down-end before lifting the end instead
    square_angle: float = 50.0  # degrees: a pulled down-end whose crossing is shallower is squared up first
    square_share: float = 1.5  # times the shift that would lay the end's piece square across the other strand
    square_reach: float = 0.03  # m either side over which the crossing's strands' directions are taken
    up_end_lift: float = 0.04  # m an up-end is lifted while swung over its crossing
    swing_taut: float = 0.9  # share of its length from its crossing to which an up-end is drawn straight
    swing_low: float = 0.3  # share of a swing's radius next to the crossing where the end drags on the table
    swing_margin: float = 0.4  # rad at least between a swung end and either strand at its crossing
    swing_leg: float = 0.52  # rad of the swing per straight leg of the hand's way
    swing_ways: int = 7  # directions tried on each side of the end's own rope
    swing_room: float = 0.02  # m of bare table a swung end is laid with from other rope, where it can be
    turn_over_lift: float = 0.1  # m a loop is lifted while it is turned over

    # --- UO_II, AO_III: a strand slid across the other strands --------------------------------
    slide_beyond: float = 0.04  # m the held strand is carried past the place it must cross
    slide_lift: float = 0.02  # m an upper strand is lifted while carried over the others

    # --- CO_IV: an end laid across a strand (tying) --------------------------------------------
    tip_hold: float = 0.02  # m from its tip at which the end is held
    tuck_hold: float = 0.015  # m from its tip at which an end to be tucked under is held
    cross_lift: float = 0.03  # m the end (or a strand over a tucked end) is lifted while carried across
    tuck_lift: float = 0.02  # m the end is lifted while laid beside the strand that goes over it
    approach: float = 0.04  # m short of (and past) the strand at which a crossing carry turns across it
    beyond_inside: float = 0.06  # m at most that an end laid inside the knot is carried past its strand
    kink_back: float = 0.4  # share of the way back to the previous passage at which a kink's end crosses
    view_margin: float = 0.04  # m kept inside the camera's view at the end of a carry
    tuck_far: float = 0.07  # m off the strand at which the tip to be tucked is first laid
    tuck_near: float = 0.03  # m off the strand at which the tip to be tucked ends, pointing at it
    tuck_window: float = 0.05  # m either side of D_i^u searched for the strand's point nearest the tip
    tuck_carry: float = 0.07  # m the strand is carried over the tucked tip at first
    tuck_more: float = 0.01  # m further it is carried at every second try
    kink_tuck_far: float = 0.2  # m off the strand at which the tip of a down-end kink's end is first laid
    kink_tuck_near: float = 0.04  # m off it at which that tip ends
    kink_tuck_carry: float = 0.15  # m the strand is carried over it: the end comes out about 10 cm long
    kink_reach: float = 0.25  # m of rope at least between the fixed end and a down-end kink's strand
    kink_side: float = 0.02  # m at least that the tip lies off a kink's strand's line on the side it comes from
    kink_loop: float = 0.4  # m of rope at least between a kink's strand and the tip (its loop and the end out)
    flank: float = 0.02  # m kept clear of the passages that flank a dividing point
    own_piece: float = 0.03  # m before its last crossing from which rope counts as the end's own piece
    around_place: float = 0.03  # m either side of a crossing place not counted as rope the carry meets
    lead_start: float = 0.01  # m along the end's line before a strand it meets counts
    place_step: float = 0.01  # m between the places tried for a crossing inside the knot
    route_clearance: float = 0.02  # m a carry led round the rope keeps from it (runners/route.py)
    route_spacing: float = 0.015  # m between the table points such a way is found over (under twice the clearance)
    route_own: float = 0.05  # m of rope behind the held point that moves with the end, not in its way
    route_lead: float = 0.04  # m an end led round the rope is first drawn out along its own line

    # --- moves rolled out in the hand's model of the rope (runners/model.py) ------------------
    rollouts: bool = True  # choose a step's first move among candidates by rolling them out in the model
    model_settle: float = 0.5  # s the model rope settles when laid and after a rolled-out move
    model_timestep: float = 0.01  # s per step of the model rope: twice the world's, as faithful (docs/runner.md)
    seen_margin: float = 0.01  # m inside the view's edge the model rope must stay for the eye to see it whole
    turn_angle: float = 0.35  # rad either side of a pull's planned direction that is tried as well
    length_share: float = 0.3  # share of a move's planned length tried shorter and longer as well

    # --- corrective moves ----------------------------------------------------------------------
    push: float = 0.015  # m an end touching a strand is pushed sideways off it
    push_lift: float = 0.01  # m the pushed (or laid) end is lifted on the way
    crowd_offset: float = 0.012  # m either side of the end at which the rope seen is counted
    crowd_radius: float = 0.008  # m around those points within which seen rope counts
    tip_back: float = 0.02  # m from the tip at which a touching end is held to lay it clear
    tip_own: float = 0.06  # m of the end's own rope not counted as the strand it touches
    tip_lay: float = 0.03  # m the touching tip is laid away from that strand
    tip_parallel: float = 0.004  # m below which the tip counts as lying on the strand (laid back along itself)
    draw_on: float = 0.02  # m an end left against a strand by a whole move is drawn on
    edge_inside: float = 0.04  # m inside the edge of the view at which rope out of view is held
    edge_around: float = 0.01  # m around the held point over which the rope's direction is taken
    edge_draw: float = 0.04  # m the rope is drawn back towards the middle of the view (again while some is out)


PARAMS = RunnerParams()


Setting = tuple[str, float | int | bool]  # one field of RunnerParams set to a value


def parse_setting(text: str) -> Setting:
    """``NAME=VALUE`` for a field of :class:`RunnerParams`, the value read as the field's type;
    ValueError (one line) for an unknown field or a value of the wrong kind."""
    name, equals, value = (part.strip() for part in text.partition("="))
    kinds = {f.name: type(getattr(PARAMS, f.name)) for f in fields(RunnerParams)}
    if not equals or name not in kinds:
        raise ValueError(f"{text!r} is not NAME=VALUE for a runner parameter (runners/params.py), e.g. pull_most=0.05")
    kind = kinds[name]
    try:
        if kind is bool:
            if value.lower() not in ("true", "false"):
                raise ValueError
            return name, value.lower() == "true"
        number = kind(value)
    except ValueError:
        wanted = {bool: "true or false", int: "a whole number"}.get(kind, "a number")
        raise ValueError(f"{name} is {wanted}, got {value!r}") from None
    if not math.isfinite(number) or number < 0:
        raise ValueError(f"{name} is a finite number of at least 0, got {value!r}")
    return name, number


def with_settings(settings: tuple[Setting, ...], base: RunnerParams = PARAMS) -> RunnerParams:
    """``base`` with the fields ``settings`` name set to their values."""
    return replace(base, **dict(settings))
