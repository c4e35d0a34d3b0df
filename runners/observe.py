"""What the runner sees: the eye's crossing state plus the traced centre line of the rope.

``knotasp.sim.eye.perceive`` returns the state and the crossing positions, but not where each
passage lies along the rope, which the runner needs for segment midpoints and tangents.  So the
eye's trace (``eye.trace_rope``) is taken again and its strands are chained in trace order
(E_l first) into one polyline in table coordinates, with the arc length of every passage (the
junction centre where the trace goes through it).

The eye's walk is reused through ``eye.trace_rope``; where the eye is unsure, the candidate
reader's walk (``knotasp.sim.hypotheses``) is taken if exactly one expected state explains the view.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from knotasp.sim import eye, hypotheses
from knotasp.sim.world import Camera
from skimage.morphology import skeletonize

from knotasp.notation import State
from knotasp.polyline import Polyline, arc_length


@dataclass(frozen=True)
class Observation:
    """A camera view of the rope; ``line`` and ``passage_arcs`` are only set when ``state`` is."""

    state: State | None
    ambiguous: tuple[str, ...]
    line: np.ndarray | None = None  # (k, 2) table xy from E_l to E_r, m
    passage_arcs: tuple[float, ...] = ()  # arc length (m) of the i-th passage of ``state``
    heights: np.ndarray | None = None  # (k,) rope top surface above the table along ``line`` (depth image), m
    skeleton: np.ndarray | None = None  # (m, 3) every centre-line pixel seen: table x, y and rope top height
    touching: bool = False  # inferred where the plain eye was unsure: the one candidate that explains the view
    out_of_view: bool = False  # some rope reaches the edge of the image: part of it is not seen

    @cached_property
    def rope(self) -> Polyline:
        """The traced centre line as a polyline (arc length from E_l)."""
        assert self.line is not None
        return Polyline(self.line)

    @property
    def arc(self) -> np.ndarray:
        return self.rope.arc

    @property
    def length(self) -> float:
        return self.rope.length

    def symbol_arc(self, index: int) -> float:
        """Arc length of symbol ``index`` of the state path: -1 is E_l, len(state) is E_r."""
        if index < 0:
            return 0.0
        return self.length if index >= len(self.passage_arcs) else self.passage_arcs[index]

    def point(self, s: float) -> np.ndarray:
        return self.rope.point(s)

    def height(self, s: float) -> float:
        """Top of the rope above the table at arc ``s`` (from the depth image)."""
        return float(np.interp(float(np.clip(s, 0.0, self.length)), self.arc, self.heights))

    def unsure_at(self) -> np.ndarray | None:
        """Where the eye says it is unsure, read from its message (``View.where``: "near (x, y) m")."""
        found = re.findall(r"near \((-?[0-9.]+), (-?[0-9.]+)\) m", " ".join(self.ambiguous))
        return np.array([float(found[-1][0]), float(found[-1][1])]) if found else None

    def snap(self, xy: np.ndarray, allowed: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """The seen centre-line point nearest ``xy`` and the rope top height there, of those
        ``allowed`` (a mask over ``skeleton``; all if None or if it allows none)."""
        seen = self.skeleton
        if allowed is not None and allowed.any():
            seen = seen[allowed]
        k = int(np.argmin(np.linalg.norm(seen[:, :2] - xy, axis=1)))
        return seen[k, :2].copy(), float(seen[k, 2])

    def tangent(self, s: float, reach: float = 0.01) -> np.ndarray:
        """Unit tangent (towards E_r) at arc ``s`` over ``reach`` m either side (see Polyline.tangent)."""
        return self.rope.tangent(s, reach)

    def crossing_angle(self, s: float, other: float, reach: float) -> float:
        """Angle (degrees, 0 to 90) at which the rope at arcs ``s`` and ``other`` of one crossing
        meet, each direction taken over ``reach`` m either side."""
        return float(np.degrees(np.arccos(min(1.0, abs(self.tangent(s, reach) @ self.tangent(other, reach))))))


def _polyline(seen: eye.Trace) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """The trace as one polyline in table coordinates from E_l, the rope-top height along it,
    and the index in it of every crossing passage (its junction centre)."""
    graph, view = seen.graph, seen.view
    pieces = [graph.leaving(seen.start)]
    marks = []
    for p in seen.passages:
        pieces.append(graph.junctions[p.junction].centre[None, :])
        if p.crossing:
            marks.append(sum(len(x) for x in pieces) - 1)
        pieces.append(graph.leaving(p.exit))
    pixels = np.vstack(pieces)
    xy = np.stack([view.table_xy(rc) for rc in pixels.astype(float)])
    return xy, view.height(np.round(pixels).astype(int)), marks


def _skeleton(rope: np.ndarray, view: eye.View) -> np.ndarray:
    """Centre-line pixels of the rope colour mask, even when the eye cannot read a state from them."""
    pixels = np.argwhere(skeletonize(rope))
    camera = view.camera
    xy = camera.to_table(pixels[:, 1], pixels[:, 0], camera.position[2])[:, :2]
    return np.column_stack([xy, view.height(pixels)])


# m of the rope a walk may leave out (the rope under the clamp, the smoothing of the traced line;
# 3.0 cm at most over 109 right readings of recorded manipulation frames): the smallest curl of
# this rope, a loop whose hole just closes, is about 2*pi*(2 radii) = 3.8 cm of it.
UNSEEN_ROPE = 0.035
# m the same for a reading inferred from the candidate states, which may leave out a tip slid
# under a strand (6.1 cm at most over 136 right inferred readings of 1217 recorded frames); two
# strands merged into one skeleton strand along a band leave out the band's length (16 cm in
# the one wrong inferred reading of the kind, fig7 seed 3): docs/runner.md, session 28.
UNSEEN_INFERRED = 0.1


def observe(rgb: np.ndarray, depth: np.ndarray, camera: Camera, candidates: Sequence[State] = (),
            rope_length: float | None = None, current: State | None = None) -> Observation:  # fmt: skip
    """The eye's reading; where it is unsure, the one reading of its three-branch junctions,
    side-by-side strands and unclear crossings whose state is among the ``candidates`` the runner
    expects (``knotasp.sim.hypotheses.only_fit``; ``current``, the state last seen, is the only
    one a flat crossing may confirm), flagged ``touching``; else no state.

    Given the rope's ``rope_length`` (m, the rig knows its rope), a plain reading whose walk
    leaves more than ``UNSEEN_ROPE`` of it out is refused: the walk went straight through a
    tangle, past a curl or crossings it did not see.  An inferred reading may leave out a tip
    slid under a strand, up to ``UNSEEN_INFERRED``, not a strand hidden beside another; it is
    ``touching`` and decides nothing but the plan's prediction.  A reading of the straight rope
    where rope lies on rope away from its tips is refused too (:func:`knotasp.sim.eye.unread_lifts`)."""
    view = eye.View(depth, camera, 1.0)  # for heights only: the width is the trace's business
    rope = eye.colour_mask(rgb, eye.ROPE_HSV)
    skeleton = _skeleton(rope, view)
    out_of_view = bool(rope[0].any() or rope[-1].any() or rope[:, 0].any() or rope[:, -1].any())
    ambiguous: tuple[str, ...] = ()
    touching = False
    try:
        traced = eye.trace_rope(rgb, depth, camera)
    except eye.Ambiguous as why:
        # The reading is inferred, not seen: ``touching`` (the runner lets it decide a step only
        # as the plan's prediction, never the goal).
        ambiguous, touching = (str(why),), True
        fit = hypotheses.only_fit(hypotheses.readings(rgb, depth, camera), candidates, current) if candidates else None
        if fit is None:
            return Observation(None, ambiguous, skeleton=skeleton, out_of_view=out_of_view)
        traced = fit
    line, heights, marks = _polyline(traced)
    tips = camera.to_pixel(line[[0, -1]])[:, ::-1]  # (row, column) of E_l and E_r
    # The straight rope ends a run: it must not be read where rope lies on rope.  (Asked of every
    # reading, the rule refused views mid-step whose next looks read right, and tangled a ravel.)
    if not len(traced.state) and (lifts := eye.unread_lifts(traced, tips)):
        why = f"rope lies on rope {eye.near(traced.view.table_xy(lifts[0]))}, where the reading has no crossing"
        return Observation(None, (*ambiguous, why), skeleton=skeleton, out_of_view=out_of_view)
    line = _smooth(line)  # arc lengths on the smoothed line: the pixel staircase is longer
    arc = arc_length(line)
    if rope_length is not None and rope_length - arc[-1] > (UNSEEN_INFERRED if touching else UNSEEN_ROPE):
        why = f"the walk covers {arc[-1]:.3f} m of the {rope_length:.3f} m rope: it left rope out"
        return Observation(None, (*ambiguous, why), skeleton=skeleton, out_of_view=out_of_view)
    arcs = tuple(float(arc[m]) for m in marks)
    return Observation(traced.state, ambiguous, line, arcs, heights, skeleton, touching, out_of_view)


def _smooth(line: np.ndarray, window: int = 5) -> np.ndarray:
    """Average out the skeleton's pixel staircase (the ends are kept where they are)."""
    if len(line) <= 2 * window:
        return line
    kernel = np.ones(window) / window
    out = line.copy()
    half = window // 2
    for k in range(2):
        out[half:-half, k] = np.convolve(line[:, k], kernel, mode="valid")
    return out
