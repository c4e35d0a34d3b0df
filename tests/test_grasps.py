"""Grasp points, approach sides and unit motions (encodings/grasps.lp, paper section IV-V)."""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import pytest

from knotasp.examples import resolve_state
from knotasp.graph import explore
from knotasp.grasps import Grasp, default_grasp, parse_grasps, rank
from knotasp.notation import State, parse_state
from knotasp.patterns import (
    CANONICAL,
    canonical_states,
    configuration_words,
    format_pattern_table,
    instances,
    pattern_table,
    patterns,
    target_words,
)
from knotasp.random_states import random_state
from knotasp.solver import Setting, Transitions, codes, plans, signs_of, successors

ALL_OPS = Setting(("UO_I", "UO_II", "UO_IV", "AO_III"))
EMPTY = parse_state("")


def grasps_of(state: State, setting: Setting = ALL_OPS) -> dict[str, list[Grasp]]:
    return {str(step): parse_grasps(step.grasps) for step, _ in successors(state, setting)}


def held_part(grasp: Grasp, crossing: int) -> str:
    """Which part of ``crossing`` is held: the part of an a-grasp, else the held segment's end there."""
    if grasp.part is not None:
        return grasp.part[0]
    assert grasp.segment is not None
    parts = {n.part for n in grasp.segment if n.label == crossing}
    assert len(parts) == 1, (grasp, crossing)
    return parts.pop()


# ---- The pattern table --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def table() -> list[dict]:
    return pattern_table()


def test_every_pattern_is_a_grasp_the_rules_allow(table):
    """Each row, re-derived from its example state, is among the successors' grasps."""
    for row in table:
        step_text, state = row["instance"], parse_state(row["example"])
        found = {
            (g.type, target_words(g, step, state, after), g.side, g.motion)
            for step, after in successors(state, ALL_OPS)
            if str(step) == step_text
            for g in parse_grasps(step.grasps)
        }
        assert (row["type"], row["target"], row["side"], row["motion"]) in found, row


def test_pattern_count_per_operation(table):
    """18 patterns (the paper draws 17; docs/grasp-patterns.md explains the difference)."""
    counts: dict[str, int] = {}
    for p in patterns(table):
        counts[p["operation"]] = counts.get(p["operation"], 0) + 1
    assert counts == {"UO_I": 3, "UO_II": 4, "UO_IV": 5, "AO_III": 6}
    assert len(format_pattern_table(patterns(table)).splitlines()) == 2 + 18


@pytest.mark.parametrize("operation", list(CANONICAL))
def test_mirror_image_and_end_give_the_same_patterns(operation):
    by_config: dict[str, set] = {}
    for state, _ in canonical_states(operation):
        for step, after in instances(operation, state):
            key = configuration_words(step, state, after)
            found = {(g.type, target_words(g, step, state, after), g.side, g.motion) for g in parse_grasps(step.grasps)}
            assert by_config.setdefault(key, found) == found, (key, str(step), state.ascii())


# ---- What the rules refuse ----------------------------------------------------------------------


def terminal_grasps(state: State, end: str) -> list[Grasp]:
    crossing = (state.passages[0] if end == "left" else state.passages[-1]).label
    node = "el" if end == "left" else "er"
    step = f"UO_IV({crossing},{end})"
    return [g for g in grasps_of(state)[step] if g.type == "b" and g.segment and node in g.segment]


@pytest.mark.parametrize("text", ["1u+ 2u+ 2l+ 1l+", "1l- 2l- 2u- 1u-", "fig1", "overhand", "bowknot"])
def test_uo_iv_never_grasps_the_terminal_segment_from_the_back(text):
    """Fig. 2(d-2): a lower terminal segment is pinned under the other strand (no back
    approach), an upper one would sweep the other strand into a hand from the back."""
    state = resolve_state(text)
    for end in ("left", "right"):
        last = state.passages[0] if end == "left" else state.passages[-1]
        grasps = terminal_grasps(state, end)
        assert all(g.side == "front" for g in grasps)
        if last.upper:  # up-end crossing: the terminal segment itself, from the front
            assert [(g.side, g.motion) for g in grasps] == [("front", "along")]
        else:  # down-end crossing: the lower terminal segment is not grasped at all
            assert grasps == []


def test_the_lower_side_of_a_bigon_or_the_mixed_side_of_a_triangle_is_never_moved_directly():
    for text in ["fig1", "1u+ 2u- 3u+ 3l+ 1l+ 2l-", *CANONICAL["AO_III"]]:
        state = resolve_state(text)
        for step, _ in successors(state, ALL_OPS):
            if step.op in ("UO_II", "AO_III"):
                for g in parse_grasps(step.grasps):
                    if g.type in ("a", "b"):
                        assert g.side == "front" and {n.part for n in g.segment} == {"u"}, (step, g)


def test_no_crossing_point_is_grasped_and_twist_is_never_needed():
    for text in ["fig1", "bowknot"]:
        for grasps in grasps_of(resolve_state(text)).values():
            assert grasps
            for g in grasps:
                assert g.segment is not None and g.point is None
                assert g.motion in ("along", "across", "swing")


# ---- One hand, fixed end ------------------------------------------------------------------------


@pytest.mark.parametrize("text", ["fig1", "overhand", "bowknot", "1u+ 1l+", "1l- 1u-"])
def test_one_hand_grasps_the_upper_part_at_the_crossing_from_the_front(text):
    """Fig. 6(b): the terminal segment (up-end) or the upper strand (down-end), from the front."""
    state = resolve_state(text)
    for step, _ in successors(state, Setting(("UO_IV",), one_hand=True)):
        (crossing,) = step.crossings
        grasps = parse_grasps(step.grasps)
        assert grasps
        for g in grasps:
            assert g.side == "front"
            assert held_part(g, crossing) == "u"
            assert (g.type, g.motion) in {("b", "along"), ("a", "across")}
            if g.type == "b":  # up-end: the terminal segment itself
                assert "el" in g.segment or "er" in g.segment


def test_case_study_one_plan_front_grasps_on_the_upper_part():
    start = resolve_state("overhand")
    setting = Setting(("UO_IV",), fixed=("left",), one_hand=True)
    ((first, _),) = successors(start, setting)
    assert str(first) == "UO_IV(3,right)"
    found = plans(explore(start, setting, grasps=True).edges(), start, {EMPTY}, 12)
    assert len(found) == 1
    (plan,) = found
    assert [str(s) for s in plan.steps] == ["UO_IV(3,right)", "UO_IV(2,right)", "UO_IV(1,right)"]
    for step, source in zip(plan.steps, plan.states, strict=False):
        (crossing,) = step.crossings
        grasps = parse_grasps(step.grasps)
        assert grasps and all(g.side == "front" and held_part(g, crossing) == "u" for g in grasps)
        assert all("el" not in g.segment for g in grasps)  # the fixture holds the left terminal segment
        default = default_grasp(step.grasps)
        assert default is not None and default.to_json(source)["side"] == "front"
    # 1u- 1l-: the upper strand at 1 is held on the kink, not on the fixed left terminal segment.
    assert plan.steps[-1].grasps == (Grasp.from_term("g(a,part(upper,seg(p(1,u),p(1,l))),front,across)"),)


def test_fixed_end_excludes_its_terminal_segment_only():
    state = resolve_state("fig1")
    free = grasps_of(state)
    fixed = grasps_of(state, Setting(ALL_OPS.ops, fixed=("right",)))
    assert set(fixed) == set(free) - {"UO_IV(3,right)"}
    for step, grasps in fixed.items():
        assert [g for g in free[step] if "er" not in g.segment] == grasps


# ---- Crossing operations: the inverse step ------------------------------------------------------


def co_grasps(state: State, setting: Setting) -> dict[str, tuple[Grasp, ...]]:
    """CO grasps of every step: the grasps of the step read backwards."""
    return {str(step): step.inverted().grasps for step, _ in successors(state, setting)}


def test_co_iv_grasps_the_upper_dividing_point_and_lays_it_with_the_sign():
    """Fig. 7: CO_IV(1) grasps D_1^{u-} and crosses it on D_1^{l-} (a left-hand crossing)."""
    state = resolve_state("fig7")
    found = co_grasps(state, Setting(("UO_IV",), one_hand=True))
    assert set(found) == {"UO_IV(1,left)", "UO_IV(3,right)"}
    for op, (grasp,) in found.items():
        crossing = int(op[6])  # UO_IV(c,...)
        assert grasp.point == (crossing, "u") and grasp.cross == (crossing, "l")
        assert (grasp.type, grasp.side, grasp.motion, grasp.sign) == ("b", "front", "across", -1)
        json = grasp.to_json(state.without({crossing}))
        assert json["point"] == f"{crossing}u-" and json["cross"] == f"{crossing}l-" and json["sign"] == -1


def test_co_ii_lays_both_upper_points():
    state = resolve_state("1u+ 2u- 3u+ 3l+ 1l+ 2l-")
    grasps = co_grasps(state, Setting(("UO_II",)))["UO_II(1,2)"]
    assert [(g.point, g.cross, g.sign) for g in grasps] == [((1, "u"), (1, "l"), 1), ((2, "u"), (2, "l"), -1)]


def test_co_grasp_on_the_fixed_terminal_segment_is_excluded():
    """In 1u+ 1l+, CO_IV(1,right) would grasp D_1^u on the left terminal segment."""
    state = resolve_state("1u+ 1l+")
    assert co_grasps(state, Setting(("UO_IV",)))["UO_IV(1,right)"]
    assert co_grasps(state, Setting(("UO_IV",), fixed=("left",)))["UO_IV(1,right)"] == ()


# ---- Terms and JSON -----------------------------------------------------------------------------


def test_grasp_terms_and_json():
    state = resolve_state("overhand")
    grasp = Grasp.from_term("g(a,part(upper,seg(p(2,l),p(3,u))),front,across)")
    assert grasp == Grasp("a", "front", "across", segment=("p(2,l)", "p(3,u)"), part="upper")
    assert grasp.to_json(state) == {
        "type": "a",
        "segment": ["2l-", "3u-"],
        "part": "upper",
        "position": 0.5,
        "side": "front",
        "motion": "across",
        "cross": None,
        "sign": None,
    }
    terminal = Grasp.from_term("g(b,seg(p(3,u),er),either,along)")
    assert terminal.to_json(state)["segment"] == ["3u-", "E_r"]
    with pytest.raises(ValueError):
        Grasp.from_term("grasp(uo_i(1),x)")


def test_rank_prefers_front_then_either_then_back_and_b_then_c_then_a():
    terms = [
        "g(a,part(upper,seg(p(1,u),p(2,u))),front,across)",
        "g(c,seg(p(1,u),p(2,l)),either,along)",
        "g(b,seg(el,p(1,u)),back,along)",
        "g(b,seg(el,p(1,u)),front,along)",
        "g(c,seg(p(1,u),p(2,l)),front,along)",
    ]
    ordered = [(g.type, g.side) for g in sorted(map(Grasp.from_term, terms), key=rank)]
    assert ordered == [("b", "front"), ("c", "front"), ("a", "front"), ("c", "either"), ("b", "back")]


def test_docs_show_the_generated_pattern_table(table):
    from pathlib import Path

    docs = (Path(__file__).parents[1] / "docs" / "grasp-patterns.md").read_text()
    assert format_pattern_table(patterns(table)) in docs
    assert format_pattern_table(table) in docs


def readme_operation() -> str:
    """The README's uo_iv2.lp: an operation whose one move sweeps, so its held segment's lie decides."""
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    return re.search(r"```lp\n(% uo_iv2\.lp.*?)```", readme, re.S).group(1)


@pytest.mark.parametrize(
    "setting",
    [ALL_OPS, Setting(("UO_I", "UO_II", "UO_IV"), knotting=True)],
    ids=["unknotting", "knotting"],
)
def test_an_instance_has_a_grasp_exactly_when_its_candidates_say_so(setting):
    """Without candidates (nothing excludes a grasp, none reported) the same instances are blocked."""
    state = random_state(8, 1)
    states = [codes(s) for s in explore(state, setting).successors]
    signs = signs_of(state)
    found = []
    for made in ("", "make_candidates.\n"):
        program = Transitions(setting, signs)
        program.program += readme_operation() + made  # UO_IV2 as if built in
        found.append([[(str(step), path) for step, path in out] for out in program.expand(states)])
    assert found[0] == found[1]
    assert any("UO_IV2" in step for out in found[0] for step, _ in out)
    assert sum(len(out) for out in found[0]) > len(states)


def test_a_grasp_term_is_read_once_into_typed_nodes():
    grasp = Grasp.from_term("g(a,part(upper,seg(el,p(12,l))),front,across)")
    first, second = grasp.segment or ()
    assert (first, second) == ("el", "p(12,l)")  # nodes are their ASP text, and sort as it
    assert (first.label, first.part, first.is_end) == (None, None, True)
    assert (second.label, second.part, second.is_end) == (12, "l", False)
    copy = pickle.loads(pickle.dumps(grasp))  # as the second process of explore sends it
    assert copy == grasp and copy.segment is not None and copy.segment[1].label == 12
    with pytest.raises(ValueError, match="not a node"):
        Grasp.from_term("g(b,seg(x,p(1,u)),front,along)")
