"""One technique per operation kind: a plan step and a view of the rope in, the next hand move out."""

from __future__ import annotations

from knotasp.runners.technique import Context, StepFailed, Technique
from knotasp.runners.techniques.ao_iii import SlideAcross
from knotasp.runners.techniques.co_iv import CrossEnd
from knotasp.runners.techniques.uo_i import Unkink
from knotasp.runners.techniques.uo_ii import SlideOff
from knotasp.runners.techniques.uo_iv import UncrossEnd

TECHNIQUES: dict[str, type[Technique]] = {
    "UO_I": Unkink,
    "UO_II": SlideOff,
    "AO_III": SlideAcross,
    "UO_IV": UncrossEnd,
    "CO_IV": CrossEnd,
}


def technique_for(op: str, context: Context) -> Technique:
    """The technique that executes steps of operation ``op``."""
    if op not in TECHNIQUES:
        raise StepFailed(f"{op} is not executed by this runner")
    return TECHNIQUES[op](context)
