"""Per-student variants: the same everywhere, within the rules, independent of order, and valid vehicles."""

from __future__ import annotations

import hashlib

import pytest
from hypothesis import given, settings, strategies as st

from vdlab.assignments import parse_assignment
from vdlab.assignments.variants import Student, draw, make_variant, parse_roster
from vdlab.errors import InputError

RAW = {
    "assignment": {"id": "var-test", "seed": "2027"},
    "vehicle": {"base": "compact_hatchback", "digits": 3, "vary": {
        "general.mass": {"relative": "10 %"},
        "suspension.front.spring_rate": {"factor": [0.7, 1.3]},
        "resistances.drag_coefficient": {"range": [0.28, 0.34]},
        "brakes.abs_enabled": {"choices": [True, False]},
        "general.cg_to_front_axle": {"range": ["0.98 m", "1.10 m"]},
    }},
    "questions": [{"id": "q", "text": "m", "answer": "vehicle.general.mass", "unit": "kg", "tolerance": "1 %"}],
}
A = parse_assignment(RAW)
IDS = st.text(alphabet="abcdefghijklmnopqrstuvwxyz0123456789_-", min_size=1, max_size=20).filter(
    lambda s: s[0].isalnum())


def test_a_draw_is_the_sha256_of_the_documented_text():
    """The formula of the module docstring, computed here independently: any machine gives these numbers."""
    text = "vdlab-assignment\x1fvar-test\x1f2027\x1fs001\x1fgeneral.mass"
    expected = int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "big") / 2 ** 64
    assert draw(A, "s001", "general.mass") == expected
    v = make_variant(A, Student("s001"))
    assert v.values["general.mass"] == float(f"{1380 * (0.9 + 0.2 * expected):.2e}")


@settings(max_examples=40, deadline=None, derandomize=True)
@given(IDS)
def test_every_variant_is_within_its_rules_and_a_valid_car(student):
    v = make_variant(A, Student(student))
    assert 1380 * 0.9 * 0.995 <= v.values["general.mass"] <= 1380 * 1.1 * 1.005
    assert 25000 * 0.7 * 0.995 <= v.values["suspension.front.spring_rate"] <= 25000 * 1.3 * 1.005
    assert 0.28 * 0.995 <= v.values["resistances.drag_coefficient"] <= 0.34 * 1.005
    assert v.values["brakes.abs_enabled"] in (True, False)
    for value in (v.values["general.mass"], v.values["resistances.drag_coefficient"]):
        assert float(f"{value:.2e}") == value  # three significant digits, as the sheet prints them
    g = v.vehicle.data.general
    assert g.cg_to_front_axle + g.cg_to_rear_axle == pytest.approx(g.wheelbase)  # the coupled distance follows
    assert v.vehicle.data.general.mass == v.values["general.mass"]


def test_variants_do_not_depend_on_the_order_or_on_other_rules():
    fewer = parse_assignment({**RAW, "vehicle": {**RAW["vehicle"], "vary": {
        "resistances.drag_coefficient": {"range": [0.28, 0.34]}}}})
    for sid in ("s1", "s2", "anna.k"):
        assert make_variant(fewer, Student(sid)).values["resistances.drag_coefficient"] == \
            make_variant(A, Student(sid)).values["resistances.drag_coefficient"]
    reseeded = parse_assignment({**RAW, "assignment": {"id": "var-test", "seed": "2028"}})
    assert make_variant(reseeded, Student("s1")).values != make_variant(A, Student("s1")).values


def test_students_get_different_variants():
    masses = {make_variant(A, Student(f"s{i:03d}")).values["general.mass"] for i in range(30)}
    assert len(masses) >= 15  # 3 digits of 1242..1518 kg: about 28 values


def test_a_rule_that_gives_invalid_cars_is_refused_when_read():
    bad = {**RAW, "vehicle": {"base": "compact_hatchback", "vary": {"tire.front.model": {"choices": ["dugoff"]},
                                                                  "general.cg_height": {"range": ["0.5 m", "9 m"]}}}}
    with pytest.raises(InputError) as info:
        parse_assignment(bad)
    text = " ".join(str(p) for p in info.value.problems)
    assert "dugoff" in text
    assert "general.cg_height = 9" in text


def test_roster_problems_are_named_by_line():
    assert [s.id for s in parse_roster("id,name\na1,Ann\n\nb2,Bo\n")] == ["a1", "b2"]
    with pytest.raises(InputError, match="'id' column"):
        parse_roster("student,name\na,b\n")
    with pytest.raises(InputError) as info:
        parse_roster("id\na1\na1\n../x\n")
    text = " ".join(str(p) for p in info.value.problems)
    assert "line 3" in text and "twice" in text and "line 4" in text
    with pytest.raises(InputError, match="no student"):
        parse_roster("id\n")
