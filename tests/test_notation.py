"""Reading, printing and validating crossing states (crossing-states.md §1)."""

import pytest

from knotasp.drawing import curve_matches, draw_curve
from knotasp.examples import LIBRARY, resolve_state
from knotasp.graph import build_graph, explore
from knotasp.notation import NotationError, check_well_formed, parse_state, parse_tokens
from knotasp.planar import PlanarMap, is_realizable
from knotasp.random_states import state_of_curve
from knotasp.solver import Setting

FIG1_PAPER = "E_l-C_1^{u-}-C_2^{l-}-C_3^{l+}-C_4^{u+}-C_5^{u-}-C_1^{l-}-C_2^{u-}-C_5^{l-}-C_4^{l+}-C_3^{u+}-E_r"


def test_paper_form_reads_as_the_ascii_form():
    assert parse_state(FIG1_PAPER) == resolve_state("fig1")
    assert resolve_state("fig1").paper() == FIG1_PAPER


def test_two_digit_labels_round_trip():
    bowknot = resolve_state("bowknot")
    assert "C_{10}^{u+}" in bowknot.paper()
    assert parse_state(bowknot.paper()) == bowknot
    assert parse_state(bowknot.ascii()) == bowknot


@pytest.mark.parametrize("text", ["", "E_l-E_r", "  E_l-E_r  "])
def test_empty_state(text):
    state = parse_state(text)
    assert state.size == 0 and state.ascii() == "E_l-E_r" and state.paper() == "E_l-E_r"


@pytest.mark.parametrize("name", list(LIBRARY))
def test_examples_are_realizable_with_n_plus_one_faces(name):
    state = resolve_state(name)
    assert len(PlanarMap(state).faces) == state.size + 1


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("1u+ 2u+ 2l+", "crossing 1 appears once (1u+)"),
        ("1u+ 1u+", "crossing 1 is upper twice"),
        ("1u+ 1l-", "crossing 1 has two signs (1u+ and 1l-)"),
        ("1u+ 1l+ 1u+", "crossing 1 appears 3 times"),
        ("1u+ 2u+ 1l+ 2l+", "crossings 1, 2 alone"),
        ("1u+ 2x+ 1l+", "cannot read token '2x+'"),
        ("trefoil", "unknown example 'trefoil'"),
        ("hello world", "cannot read token 'hello'"),
        ("1u+ 1l+ banana", "cannot read token 'banana'"),
        ("0u+ 0l+", "crossing labels start at 1"),
        ("E_l-C_1^{u+}-C_1^{q+}-E_r", "cannot read token 'C_1^{q+}'"),
        ("E_l-C_1^{u+}-C_1^{l+}", "runs from E_l to E_r"),
    ],
)
def test_refusals_name_the_offending_token_or_crossing(text, words):
    with pytest.raises(NotationError) as error:
        resolve_state(text)
    assert words in str(error.value)
    assert "\n" not in str(error.value)


def _unchecked(text):
    """Well formed, but realizability not yet checked."""
    return check_well_formed(parse_tokens(text))


def test_non_planar_sequence_is_refused_but_another_sign_pattern_is_drawn():
    assert not is_realizable(_unchecked("1u+ 2u+ 1l+ 2l+"))
    assert is_realizable(_unchecked("1u+ 2l+ 1l+ 2u+"))


def test_bowknot_restorations_of_the_lost_symbol():
    """The seed text lost C_1^{u+}. Six placements are planar; the four named in
    crossing-states.md §5 (after E_l, 1l+, 7u+, 9l+) give the paper's 44 states
    and 75 transitions, the other two do not."""
    lost = resolve_state("bowknot").ascii().split()[1:]  # the seed text, without C_1^{u+}
    figures = {}
    for i in range(len(lost) + 1):
        state = _unchecked(" ".join(lost[:i] + ["1u+"] + lost[i:]))
        if is_realizable(state):
            explored = explore(state, Setting(("UO_IV",)))
            graph = build_graph(explored, {parse_state("")}, "labels", "pairs", knotting=True)
            figures[lost[i - 1] if i else "E_l"] = (len(graph.states), len(graph.transitions))
    assert len(figures) == 6
    assert {after for after, fig in figures.items() if fig == (44, 75)} == {"E_l", "1l+", "7u+", "9l+"}


@pytest.mark.parametrize("label", [1, 2, 3])
def test_a_crossing_switched_where_it_lies_reads_as_the_switched_state(label):
    """Laying the lower strand of one crossing of a drawn curve over its upper one gives
    ``State.switched``: the parts swap and the sign changes (the view is not mirrored)."""
    state = resolve_state("fig7").relabelled()
    drawing = draw_curve(state)
    upper_first = curve_matches(drawing.points, state, exact=True)
    k = label - 1  # intersection k, by its earlier parameter, is crossing k + 1 of a relabelled state
    swapped = [not up if i == k else up for i, up in enumerate(upper_first)]
    assert state_of_curve(drawing.points, swapped) == state.switched(label).relabelled()
    assert state.switched(label).sign(label) == -state.sign(label)
