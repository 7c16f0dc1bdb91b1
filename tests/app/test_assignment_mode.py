"""The app's assignment mode, below the browser: the student's variant, locked parameters refused by the
server, answers read as the checker reads them (no key shown), and an export the checker grades."""

from __future__ import annotations

import json

import pytest

from vdlab.app.assignment_screen import EXPORT_FORMAT, check_answer, export_payload, load_mode
from vdlab.assignments.grading import grade_answer
from vdlab.assignments.keys import answer_key
from vdlab.assignments.variants import Student, make_variant
from vdlab.errors import InputError
from vdlab.params.vehicle import library_path

UNIT1 = library_path() / "assignments" / "unit1_numerical.toml"


@pytest.fixture(scope="module")
def mode():
    return load_mode(UNIT1, "st07")


def test_the_mode_gives_the_students_own_variant(mode):
    same = make_variant(mode.assignment, Student("st07"))
    assert mode.variant.values == same.values
    assert mode.variant.vehicle.data.general.mass == same.vehicle.data.general.mass


def test_only_the_editable_parameters_may_change(mode):
    assert mode.is_editable("resistances.drag_coefficient")
    assert not mode.is_editable("general.mass")
    assert not mode.is_editable("suspension.fl.spring_rate")
    problems = mode.locked_problems({"general.mass": 900.0, "resistances.frontal_area": 2.1})
    assert [p.path for p in problems] == ["general.mass"]
    assert "locked by the assignment 'unit1-numerical'" in problems[0].message


@pytest.mark.parametrize("qid, text, kind, words", [
    ("top_speed", "200 km/h", "ok", "read as 200 km/h"),
    ("top_speed", "55.5 m/s", "ok", "read as 199.8 km/h"),
    ("top_speed", "200 kg", "error", "expected km/h"),
    ("top_speed", "200,5", "error", "use a decimal point"),
    ("top_speed", "", "empty", "no answer"),
    ("lock_first", "Rear", "ok", "read as rear"),
    ("lock_first", "middle", "error", "answer one of: front, rear"),
    ("coast_why", "because of the wheels", "ok", "4 words"),
])
def test_answers_are_read_as_the_checker_reads_them(mode, qid, text, kind, words):
    got_kind, message = check_answer(mode.assignment.question(qid), text)
    assert got_kind == kind and words in message


def test_the_feedback_never_tells_the_key(mode):
    key = answer_key(mode.assignment, mode.variant)
    q = mode.assignment.question("top_speed")
    wrong = f"{key.entries['top_speed'].value * 1.5:.4g} km/h"
    kind, message = check_answer(q, wrong)
    assert kind == "ok" and f"{key.entries['top_speed'].value:.3g}" not in message


def test_the_export_is_graded_by_the_checker(mode, tmp_path):
    from vdlab.assignments.batch import check_all

    key = answer_key(mode.assignment, mode.variant)
    answers = {"top_speed": f"{key.entries['top_speed'].value:.6g} km/h", "lock_first": "front", "bogus": "1",
               "coast_why": "wheel inertia"}
    payload = export_payload(mode, answers, runs=[{"label": "run-1", "maneuver": "coast_down_test"}])
    assert payload["format"] == EXPORT_FORMAT and "bogus" not in payload["answers"]
    folder = tmp_path / "subs"
    folder.mkdir()
    (folder / "st07.json").write_text(json.dumps(payload))
    report = check_all(mode.assignment, folder, {"st07": key}, tmp_path / "grades")
    status = {g.question: g.status for g in report.grades}
    assert status["top_speed"] == "right" and status["coast_why"] == "collected"
    assert status["lock_first"] == grade_answer(mode.assignment.question("lock_first"),
                                                key.entries["lock_first"].value, "front")[0]


def test_a_bad_student_id_or_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="--student"):
        load_mode(UNIT1, "../x")
    with pytest.raises(InputError):
        load_mode(tmp_path / "missing.toml", "s1")
