"""The knot library: every named knot is a realizable state with the expected shape."""

import json

import pytest

from knotasp.cli import main
from knotasp.examples import LIBRARY, resolve_state
from knotasp.identity import identity_key
from knotasp.planar import is_realizable


@pytest.mark.parametrize("name", list(LIBRARY))
def test_every_library_knot_is_realizable(name):
    assert is_realizable(resolve_state(name))


def writhe(name: str) -> int:
    state = resolve_state(name)
    return sum(state.sign(c) for c in state.crossings)


def test_handedness_and_crossing_numbers():
    assert writhe("overhand") == -3 and writhe("overhand-right") == 3
    assert writhe("figure-eight") == 0 and resolve_state("figure-eight").size == 4
    assert writhe("double-overhand") == -5
    assert writhe("granny") == -6 and writhe("square") == 0
    # Two different knots in a row, not the same one relabelled or seen from the back.
    assert identity_key(resolve_state("granny"), "shape") != identity_key(resolve_state("square"), "shape")


def test_overhand_and_its_mirror_are_different_states_but_fig7_is_the_overhand():
    assert identity_key(resolve_state("overhand"), "shape") != identity_key(resolve_state("overhand-right"), "shape")
    assert identity_key(resolve_state("overhand"), "shape") == identity_key(resolve_state("fig7"), "shape")


def test_library_command_lists_every_knot(capsys):
    assert main(["library", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert [k["name"] for k in listed] == list(LIBRARY)
    assert all(k["source"] and k["description"] for k in listed)


@pytest.mark.parametrize("name", ["granny", "square", "figure-eight", "double-overhand"])
def test_commands_accept_library_names(capsys, name):
    assert main(["graph", name, "--one-hand", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["states"][0]["state"] == resolve_state(name).ascii()


@pytest.mark.sim
@pytest.mark.parametrize("name", list(LIBRARY))
def test_every_library_knot_is_drawn_held_by_the_world_and_recognised_by_the_eye(name, tmp_path):
    pytest.importorskip("mujoco")
    from knotasp.sim.scene import scene_report

    from knotasp.drawing import draw_png

    state = resolve_state(name)
    draw_png(state, tmp_path / f"{name}.png")
    report = scene_report(state)
    assert report["true"] == report["requested"] == state.relabelled().ascii()
    assert report["perceived"] == report["true"], report["ambiguous"]
