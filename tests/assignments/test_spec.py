"""Reading an assignment file: every mistake is found at once and named by its key, before anything runs."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import pytest

from vdlab.assignments import load_assignment, parse_assignment
from vdlab.errors import InputError
from vdlab.params.vehicle import library_path

LIBRARY = library_path() / "assignments"
UNITS = sorted(LIBRARY.glob("*.toml"))

BASE = {
    "assignment": {"id": "t1", "title": "Test"},
    "vehicle": {"base": "compact_hatchback", "vary": {"general.mass": {"relative": "10 %"}}},
    "maneuvers": [{"key": "coast", "name": "coast_down_test", "values": {"speed_high": "90 km/h",
                                                                       "speed_low": "70 km/h"}}],
    "questions": [
        {"id": "v", "text": "top speed", "answer": "theory.max_speed", "unit": "km/h", "tolerance": "2 %"},
        {"id": "c", "kind": "choice", "text": "axle", "choices": ["front", "rear"],
         "answer": "theory.first_locking_axle(friction=0.8)"},
        {"id": "s", "text": "coast", "answer": "sim.coast.coast_time", "unit": "s", "tolerance": "0.2 s"},
        {"id": "w", "kind": "text", "text": "why?"},
    ],
}


def changed(**edits):
    raw = copy.deepcopy(BASE)
    for dotted, value in edits.items():
        node = raw
        *head, last = dotted.split("__")
        for part in head:
            node = node[int(part)] if part.isdigit() else node[part]
        if value is None:
            del node[int(last) if last.isdigit() else last]
        else:
            node[int(last) if last.isdigit() else last] = value
    return raw


def problems(raw) -> str:
    with pytest.raises(InputError) as info:
        parse_assignment(raw)
    return "\n".join(str(p) for p in info.value.problems)


@pytest.mark.parametrize("path", UNITS, ids=lambda p: p.stem)
def test_the_course_units_of_the_library_are_valid(path):
    a = load_assignment(path)
    assert a.questions and a.total_points > 0
    assert len({q.id for q in a.questions}) == len(a.questions)


def test_a_valid_file_reads_with_its_tolerances():
    a = parse_assignment(BASE)
    v, c, s, w = a.questions
    assert (v.tolerance, v.relative, v.unit) == (pytest.approx(0.02), True, "km/h")
    assert (s.tolerance, s.relative) == (pytest.approx(0.2), False)
    assert c.choices == ("front", "rear") and w.answer is None
    assert a.total_points == 3.0


@pytest.mark.parametrize("edits, expected", [
    ({"assignment__id": "../x"}, "assignment.id"),
    ({"assignment__colour": "red"}, "unknown key 'colour'"),
    ({"vehicle__base": "no_such_car"}, "vehicle.base"),
    ({"vehicle__base": "/etc/passwd"}, "beside the assignment"),
    ({"vehicle__vary": {"general.mas": {"relative": "10 %"}}}, "did you mean 'general.mass'"),
    ({"vehicle__vary": {"general.mass": {"relativ": "10 %"}}}, "unknown rule 'relativ'"),
    ({"vehicle__vary": {"general.mass": {"relative": "10 kg"}}}, "vehicle.vary.general.mass.relative"),
    ({"vehicle__vary": {"general.mass": {"range": ["1500 kg", "1200 kg"]}}}, "low < high"),
    ({"vehicle__vary": {"general.mass": {"factor": [0.8]}}}, "expected [low, high]"),
    ({"vehicle__vary": {"tire.front.model": {"relative": "10 %"}}}, "only 'choices'"),
    ({"maneuvers__0__name": "no_such_test"}, "unknown maneuver"),
    ({"maneuvers__0__values": {"speed_high": "90 kg"}}, "speed_high"),
    ({"questions__0__unit": "bananas"}, "questions.v.unit"),
    ({"questions__0__tolerance": None}, "questions.v.tolerance: missing"),
    ({"questions__0__tolerance": "2 kg"}, "questions.v.tolerance"),
    ({"questions__0__unit": "s"}, "cannot be given in s"),
    ({"questions__0__answer": "theory.max_speed + vehicle.general.mass"}, "units do not match"),
    ({"questions__2__answer": "sim.lap.coast_time"}, "no maneuver with key 'lap'"),
    ({"questions__2__answer": "sim.coast.lap_time"}, "unknown metric 'lap_time'"),
    ({"questions__1__answer": "'middle'"}, "not one of the choices"),
    ({"questions__1__choices": ["front"]}, "two or more"),
    ({"questions__3__answer": "theory.max_speed"}, "collected, not graded"),
    ({"questions__0__kind": "essay"}, "expected one of numeric, choice, text"),
    ({"questions__1__id": "v"}, "expected a new id"),
    ({"questions": []}, "1 to 100"),
])
def test_each_mistake_is_named_by_its_key(edits, expected):
    assert expected in problems(changed(**edits))


def test_every_problem_is_reported_at_once():
    text = problems(changed(assignment__colour="red", questions__0__unit="bananas",
                            vehicle__vary={"general.mas": {"relative": "10 %"}}))
    assert "colour" in text and "bananas" in text and "general.mas" in text


def test_a_vehicle_file_beside_the_assignment(tmp_path):
    import vdlab

    vdlab.load_vehicle("sports_car").save(tmp_path / "mine.toml")
    raw = changed(vehicle__base="mine.toml")
    (tmp_path / "a.toml").write_text(Path(LIBRARY / "unit1_numerical.toml").read_text().replace(
        'base = "compact_hatchback"', 'base = "mine.toml"'))
    a = load_assignment(tmp_path / "a.toml")
    assert a.vehicle.name == vdlab.load_vehicle("sports_car").name
    assert parse_assignment(raw, base_dir=tmp_path).vehicle_name == "mine.toml"


def test_the_library_files_parse_as_plain_toml_too():
    for path in UNITS:
        assert "assignment" in tomllib.loads(path.read_text())
