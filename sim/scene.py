"""One scene: lay a requested state, let it settle, look at it; the JSON report of
``knotasp scene``.

    python -c "from knotasp.sim.scene import scene_report; print(scene_report('overhand'))"
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
from knotasp.sim.eye import CLAMP_HSV, ROPE_HSV, Perception, colour_mask, perceive
from knotasp.sim.truth import true_state
from knotasp.sim.world import RopeWorld, WorldParams, sized_for

from knotasp.drawing import Drawing, DrawingError, draw_curve
from knotasp.examples import resolve_state
from knotasp.notation import State


def drawing_for(state: State, params: WorldParams, longer: int = 2) -> tuple[Drawing, WorldParams]:
    """A verified drawing of ``state`` for the rope of ``params``; when none keeps the rope
    clear of itself, try up to ``longer`` times with a rope 20 % longer (same edge length),
    as one would take a longer cord. Raises :class:`DrawingError` when all fail."""
    for attempt in range(longer + 1):
        try:
            return draw_curve(state, length=params.length, radius=params.radius), params
        except DrawingError:
            if attempt == longer:
                raise
            edge = params.length / (params.vertices - 1)
            length = round(1.2 * params.length, 3)
            params = replace(params, length=length, vertices=int(round(length / edge)) + 1)
    raise AssertionError("unreachable")


def lay_state(state: State, params: WorldParams, settle: float) -> RopeWorld:
    """A world with the rope laid along a verified drawing of ``state`` and settled
    (a longer rope than ``params`` when the state cannot be drawn on it, see :func:`drawing_for`)."""
    drawing, params = drawing_for(state, params)
    world = RopeWorld(params)
    world.lay(drawing, settle=settle)
    return world


def scene_report(
    state: State | str, settle: float = 2.0, frame_path: str | Path | None = None, params: WorldParams | None = None
) -> dict:
    """Lay ``state`` (a State, ASCII/paper text or example name), settle ``settle`` s, perceive.

    Returns ``{"requested", "true", "perceived", "ambiguous", "seconds"}``; states are
    relabelled in order of first appearance. Saves the camera frame to ``frame_path``.
    ``params`` defaults to :func:`sized_for` the state (a longer rope beyond 5 crossings).
    """
    start = time.perf_counter()
    state = resolve_state(state) if isinstance(state, str) else state
    world = lay_state(state, params or sized_for(state.size), settle)
    rgb, depth = world.render()
    seen = perceive(rgb, depth, world.camera)
    truth = true_state(world.vertices())
    world.close()
    if frame_path is not None:
        save_frame(rgb, seen, world, frame_path)
    return {
        "requested": state.relabelled().ascii(),
        "true": truth.ascii(),
        "perceived": seen.state.ascii() if seen.state is not None else None,
        "ambiguous": seen.ambiguous,
        "seconds": round(time.perf_counter() - start, 3),
    }


def save_frame(rgb: np.ndarray, seen: Perception, world: RopeWorld, path: str | Path) -> None:
    """The camera frame cropped to the rope and enlarged, with the perceived crossing labels."""
    things = np.argwhere(colour_mask(rgb, ROPE_HSV) | colour_mask(rgb, CLAMP_HSV))
    (top, left), (bottom, right) = things.min(axis=0) - 40, things.max(axis=0) + 40
    top, left = max(int(top), 0), max(int(left), 0)
    zoom = 2.0
    image = np.ascontiguousarray(rgb[top : int(bottom), left : int(right), ::-1])  # OpenCV writes BGR
    image = cv2.resize(image, None, fx=zoom, fy=zoom, interpolation=cv2.INTER_CUBIC)
    ink, paper = (20, 20, 20), (255, 255, 255)
    for crossing in seen.crossings:
        u, v = ((world.camera.to_pixel(crossing.position) - (left, top)) * zoom).astype(int)
        text = f"C{crossing.label}{'+' if crossing.sign > 0 else '-'}"
        for colour, thick in ((paper, 4), (ink, 1)):
            cv2.putText(image, text, (u + 10, v - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.6, colour, thick, cv2.LINE_AA)
    caption = seen.state.ascii() if seen.state is not None else "ambiguous: " + "; ".join(seen.ambiguous)
    cv2.putText(image, caption[:90], (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv2.LINE_AA)
    cv2.imwrite(str(path), image)
