"""The assignment mode in Chromium: a student's own variant, the locked inputs read-only and refused, the
questions answered with units (read back as the checker reads them), a run, and the export the checker grades."""

from __future__ import annotations

import json

import pytest

from browser import SHOTS, open_page, pid, sync_api

sync_api()

import app_process  # noqa: E402

from vdlab.assignments import load_assignment  # noqa: E402
from vdlab.assignments.batch import check_all  # noqa: E402
from vdlab.assignments.keys import answer_key  # noqa: E402
from vdlab.assignments.variants import Student, make_variant  # noqa: E402
from vdlab.params.vehicle import library_path  # noqa: E402

UNIT1 = library_path() / "assignments" / "unit1_numerical.toml"
STUDENT = "st07"


@pytest.fixture(scope="module")
def page():
    proc, url = app_process.start("--stand-in", "--no-warm", "--assignment", str(UNIT1), "--student", STUDENT,
                                  within=180.0)
    try:
        with open_page(url + "/", timeout_ms=60_000, ready="#assignment-questions", ready_ms=120_000,
                       accept_downloads=True) as pg:
            yield pg
    finally:
        app_process.stop(proc)


def test_the_student_sees_the_assignment_answers_and_exports_for_grading(page, tmp_path):
    a = load_assignment(UNIT1)
    variant = make_variant(a, Student(STUDENT))
    key = answer_key(a, variant)
    assert "st07" in page.inner_text("#assignment-screen")
    mass = f"{variant.values['general.mass']:g}"
    assert mass in page.inner_text("#assignment-data")

    right = f"{key.entries['top_speed'].value / 3.6:.5g} m/s"  # right, in another unit of the same kind
    field = pid(q="top_speed", type="answer")
    page.fill(field, right)
    page.press(field, "Enter")
    page.wait_for_selector(pid(q="top_speed", type="answer-check") + ":has-text('read as')")
    assert "km/h" in page.inner_text(pid(q="top_speed", type="answer-check"))  # converted to the question's unit
    page.fill(pid(q="stopping", type="answer"), "83,2 m")  # a decimal comma: told at once
    page.press(pid(q="stopping", type="answer"), "Enter")
    page.wait_for_selector(pid(q="stopping", type="answer-check") + ":has-text('use a decimal point')")
    page.fill(pid(q="stopping", type="answer"), f"{key.entries['stopping'].value:.5g} m")
    page.press(pid(q="stopping", type="answer"), "Enter")
    page.wait_for_selector(pid(q="stopping", type="answer-check") + ":has-text('read as')")
    page.fill(pid(q="lock_first", type="answer"), "rear" if key.entries["lock_first"].value == "front" else "front")
    page.press(pid(q="lock_first", type="answer"), "Enter")
    page.fill(pid(q="coast_why", type="answer"), "The model's wheels slip and roll on their own radii.")
    page.locator(pid(q="coast_why", type="answer")).blur()
    page.wait_for_selector(pid(q="coast_why", type="answer-check") + ":has-text('words')")
    page.screenshot(path=str(SHOTS / "assignment_mode.png"), full_page=True)

    # the locked data are read-only; the editable ones are not
    page.click("#tab-vehicle")
    page.wait_for_selector("#vehicle-assignment-note")
    mass_field = page.locator(pid(path="general.mass", type="param"))
    assert mass_field.is_disabled()
    assert not page.locator(pid(path="resistances.drag_coefficient", type="param")).is_disabled()
    assert not page.locator("#vehicle-library").is_visible()
    page.locator(pid(path="resistances.drag_coefficient", type="param")).scroll_into_view_if_needed()
    page.screenshot(path=str(SHOTS / "assignment_mode_vehicle.png"))

    page.click("#tab-assignment")
    with page.expect_download() as info:
        page.click("#assignment-export")
    path = tmp_path / "subs" / info.value.suggested_filename
    path.parent.mkdir()
    info.value.save_as(path)
    exported = json.loads(path.read_text())
    assert exported["student"] == STUDENT and exported["assignment"] == a.id
    report = check_all(a, path.parent, {STUDENT: key}, tmp_path / "grades")
    status = {g.question: g.status for g in report.grades}
    assert status["top_speed"] == "right" and status["stopping"] == "right"
    assert status["lock_first"] == "wrong" and status["coast_why"] == "collected"
    assert status["power_120"] == "missing"
