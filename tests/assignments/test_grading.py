"""Grading one answer: as a person writes it, in any unit of the right kind; everything else a clear status."""

from __future__ import annotations

import pytest

from vdlab.assignments.grading import grade_answer
from vdlab.assignments.spec import Partial, Question

SPEED = Question("v", "numeric", "top speed", 2.0, None, "km/h", 0.02, True, (Partial(0.05, True, 0.5),))
DIST = Question("d", "numeric", "distance", 1.0, None, "m", 0.5, False)
GRADE = Question("g", "numeric", "grade", 1.0, None, "%", 0.02, True)
AXLE = Question("a", "choice", "axle", 1.0, None, choices=("front", "rear"))
WHY = Question("w", "text", "why")


@pytest.mark.parametrize("q, key, text, status, credit", [
    (SPEED, 200.0, "200 km/h", "right", 1.0),
    (SPEED, 200.0, "203.9", "right", 1.0),  # a bare number is in the question's unit
    (SPEED, 200.0, "55.5 m/s", "right", 1.0),  # 199.8 km/h
    (SPEED, 200.0, "  2.0e2 km/h ", "right", 1.0),
    (SPEED, 200.0, "208 km/h", "partial", 0.5),  # +4 %
    (SPEED, 200.0, "215 km/h", "wrong", 0.0),  # +7.5 %
    (SPEED, 200.0, "200 kg", "wrong unit", 0.0),
    (SPEED, 200.0, "200,0 km/h", "unreadable", 0.0),
    (SPEED, 200.0, "abc", "unreadable", 0.0),
    (SPEED, 200.0, "nan", "unreadable", 0.0),
    (SPEED, 200.0, "1e999 km/h", "unreadable", 0.0),
    (SPEED, 200.0, "9**9**9", "unreadable", 0.0),
    (SPEED, 200.0, "", "missing", 0.0),
    (SPEED, 200.0, None, "missing", 0.0),
    (DIST, 40.0, "40.5 m", "right", 1.0),  # absolute tolerance
    (DIST, 40.0, "40.6 m", "wrong", 0.0),
    (DIST, 40.0, "4000 cm", "right", 1.0),
    (GRADE, 49.5, "49.5 %", "right", 1.0),
    (GRADE, 49.5, "0.495", "wrong", 0.0),  # a bare number is in % here: 0.495 %
    (AXLE, "front", "Front ", "right", 1.0),
    (AXLE, "front", "rear", "wrong", 0.0),
    (AXLE, "front", "both", "unreadable", 0.0),
    (WHY, None, "Because of the slip.", "collected", 0.0),
    (WHY, None, "", "missing", 0.0),
])
def test_grade_of_one_answer(q, key, text, status, credit):
    got_status, got_credit, message = grade_answer(q, key, text)
    assert (got_status, got_credit) == (status, credit), message
    if status in ("wrong unit", "unreadable"):
        assert message  # the student is told why


def test_wrong_unit_and_decimal_comma_messages_say_what_to_do():
    assert "expected km/h" in grade_answer(SPEED, 200.0, "200 kg")[2]
    assert "use a decimal point: 200.0 km/h" in grade_answer(SPEED, 200.0, "200,0 km/h")[2]
