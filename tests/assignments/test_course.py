"""A whole course end to end, as a lecturer runs it: the three units of the library, a 30-student roster, and
30 filled submissions with right, partial, wrong, wrong-unit and garbage answers, through `vdlab assignment
make` and `check`, and the Moodle export parsed as Moodle reads it.

Each student's answers are built from the key with a known intent (the student's number modulo 6), so every
grade the check gives is known in advance: the test asserts all of them, and prints the grading table.
"""

from __future__ import annotations

import csv
import json
import math
import xml.etree.ElementTree as ET

import pytest
import typer
from typer.testing import CliRunner

from vdlab.assignments import load_assignment
from vdlab.assignments.batch import question_table
from vdlab.assignments.grading import Grade
from vdlab.assignments.keys import answer_key
from vdlab.assignments.variants import Student, make_variant
from vdlab.cli.assignment import assignment_app
from vdlab.params.vehicle import library_path

UNITS = ("unit1_numerical", "unit2_maneuvers", "unit3_sensitivity")
N_STUDENTS = 30
INTENTS = ("right", "right in another unit", "wrong", "wrong unit", "garbage", "partial")
GARBAGE = ("abc", "", "\x00\x01\x02", "1e999", "9**9**9", "12,5", "nan", "٣")
OTHER_UNIT = {"km/h": ("m/s", 1 / 3.6), "kW": ("W", 1000.0), "s": ("ms", 1000.0), "m": ("cm", 100.0),
              "%": ("‰", 10.0), "deg": ("rad", math.pi / 180), "1/s": ("1/min", 60.0),
              "deg/(m/s^2)": ("rad/(m/s^2)", math.pi / 180), "1": ("%", 100.0)}

runner = CliRunner()
cli = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
cli.add_typer(assignment_app, name="assignment")


def students():
    return [Student(f"st{i:02d}", f"Student {i}") for i in range(N_STUDENTS)]


def intent(student_id: str) -> str:
    return INTENTS[int(student_id[2:]) % len(INTENTS)]


def fmt(value: float, unit: str) -> str:
    return f"{value:.6g}" if unit in ("", "1") else f"{value:.6g} {unit}"


def answer_for(q, key_value, who: str) -> tuple[str | None, str]:
    """(the submitted text, the status the check must give) for student ``who``."""
    kind, n = intent(who), int(who[2:])
    if q.kind == "text":
        return (None, "missing") if n % 4 == 3 else ("Because of the load transfer.", "collected")
    if q.kind == "choice":
        wrong = next(c for c in q.choices if c != key_value)
        return {"right": (key_value.upper(), "right"), "right in another unit": (key_value, "right"),
                "wrong": (wrong, "wrong"), "wrong unit": (wrong, "wrong"), "garbage": ("banana", "unreadable"),
                "partial": (f"  {key_value}  ", "right")}[kind]
    unit = q.unit
    if kind == "right":
        return fmt(key_value, unit), "right"
    if kind == "right in another unit":
        other, factor = OTHER_UNIT[unit]
        return fmt(key_value * factor, other), "right"
    if kind == "wrong":
        return fmt(key_value * 1.3, unit), "wrong"
    if kind == "wrong unit":
        return f"{key_value:.6g} kg", "wrong unit"
    if kind == "garbage":
        text = GARBAGE[(n + len(q.id)) % len(GARBAGE)]
        return (text, "missing") if text == "" else (text, "unreadable")
    # partial: just outside the tolerance, inside the first partial band when there is one
    if not q.partial:
        return fmt(key_value, unit), "right"
    band = q.partial[0]
    assert q.relative and band.relative
    factor = 1 + (q.tolerance + band.tolerance) / 2
    return fmt(key_value * factor, unit), "partial"


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    root = tmp_path_factory.mktemp("course")
    roster = root / "roster.csv"
    with open(roster, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["id", "name"])
        writer.writerows((s.id, s.name) for s in students())
    made = {}
    for unit in UNITS:
        file = library_path() / "assignments" / f"{unit}.toml"
        out = root / unit
        pdf = ["--pdf"] if unit == "unit1_numerical" else ["--no-pdf"]
        res = runner.invoke(cli, ["assignment", "make", str(file), "--students", str(roster), "--out", str(out),
                                  "--workers", "2", *pdf])
        assert res.exit_code == 0, res.output
        made[unit] = (file, out)
    return root, roster, made


def test_make_writes_every_students_files_and_the_same_variants_again(course):
    root, roster, made = course
    for unit, (file, out) in made.items():
        for s in students():
            names = {p.name for p in (out / s.id).iterdir()}
            expected = {"vehicle.toml", "sheet.md", "sheet.html"} | ({"sheet.pdf"} if unit == "unit1_numerical" else set())
            assert names == expected, (unit, s.id, names)
        a = load_assignment(file)
        with open(out / "variants.csv") as f:
            rows = {r["id"]: r for r in csv.DictReader(f)}
        for s in students()[:5]:  # made again here: the same draws, the same keys
            v = make_variant(a, s)
            assert {p: float(rows[s.id][p]) for p in v.values} == pytest.approx(v.values, rel=0, abs=0)
        key = json.loads((out / "key.json").read_text())
        again = answer_key(a, make_variant(a, students()[0]))
        for qid, entry in again.entries.items():
            assert key["students"]["st00"]["answers"][qid]["value"] == entry.value
        sheet = (out / "st07" / "sheet.md").read_text()
        assert "st07" in sheet and all(q.id in sheet for q in a.questions)
    pdf = (made["unit1_numerical"][1] / "st00" / "sheet.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and b"/Type /Page" in pdf


def test_the_moodle_export_keeps_each_students_key_and_tolerance(course):
    root, roster, made = course
    for unit, (file, out) in made.items():
        a = load_assignment(file)
        key = json.loads((out / "key.json").read_text())
        quiz = ET.parse(out / "moodle.xml").getroot()
        assert quiz.tag == "quiz"
        categories = [q.find("category/text").text for q in quiz if q.get("type") == "category"]
        assert categories == [f"$course$/{a.id}/{s.id}" for s in students()]
        current = None
        seen = 0
        for question in quiz:
            kind = question.get("type")
            if kind == "category":
                current = question.find("category/text").text.rsplit("/", 1)[1]
                continue
            name = question.find("name/text").text
            qid = name.rsplit(" ", 1)[1]
            q = a.question(qid)
            assert question.find("questiontext").get("format") == "html"
            assert float(question.find("defaultgrade").text) == q.points
            if kind == "numerical":
                value = key["students"][current]["answers"][qid]["value"]
                answers = question.findall("answer")
                full = [x for x in answers if x.get("fraction") == "100"]
                assert len(full) == 1 and float(full[0].find("text").text) == value
                tol = float(full[0].find("tolerance").text)
                assert tol == pytest.approx(abs(value) * q.tolerance if q.relative else q.tolerance)
                assert len(answers) == 1 + len(q.partial)
                assert question.find("units/unit/unit_name").text in (q.unit, None)
            elif kind == "multichoice":
                right = [x.find("text").text for x in question.findall("answer") if x.get("fraction") == "100"]
                assert right == [key["students"][current]["answers"][qid]["value"]]
            else:
                assert kind == "essay" and q.kind == "text"
            seen += 1
        assert seen == N_STUDENTS * len(a.questions)


def test_checking_thirty_submissions_gives_the_known_grades(course, capsys):
    root, roster, made = course
    report_lines = []
    for unit, (file, out) in made.items():
        a = load_assignment(file)
        key = json.loads((out / "key.json").read_text())
        subs = root / f"{unit}-submissions"
        subs.mkdir()
        expected = {}
        rows = []
        for s in students():
            answers = {}
            for q in a.questions:
                value = key["students"][s.id]["answers"].get(q.id, {}).get("value")
                text, status = answer_for(q, value, s.id)
                expected[(s.id, q.id)] = status
                if text is not None:
                    answers[q.id] = text
            if int(s.id[2:]) % 2:  # half as the app's JSON export, half in one class CSV
                (subs / f"{s.id}.json").write_text(json.dumps({"assignment": a.id, "student": s.id,
                                                               "answers": answers}))
            else:
                rows += [(s.id, q, t) for q, t in answers.items()]
        with open(subs / "class.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["student", "question", "answer"])
            writer.writerows(rows)
            writer.writerow(["intruder", a.questions[0].id, "1"])
        (subs / "zz-binary.csv").write_bytes(b"\xff\xfe\x00garbage\x00" * 50)
        (subs / "zz-other.json").write_text(json.dumps({"assignment": "another", "student": "st00", "answers": {}}))
        res = runner.invoke(cli, ["assignment", "check", str(file), str(subs), "--key", str(out / "key.json"),
                                  "--out", str(root / f"{unit}-grades")])
        assert res.exit_code == 0, res.output
        assert "intruder" in res.output and "zz-binary.csv" in res.output and "zz-other.json" in res.output
        with open(root / f"{unit}-grades" / "grades.csv") as f:
            grades = [Grade(**{**r, "credit": float(r["credit"]), "points": float(r["points"])})
                      for r in csv.DictReader(f)]
        assert len(grades) == N_STUDENTS * len(a.questions)
        wrong = [(g.student, g.question, g.answer, g.status, expected[(g.student, g.question)], g.message)
                 for g in grades if g.status != expected[(g.student, g.question)]]
        assert not wrong, wrong[:10]
        for g in grades:
            if g.status in ("wrong unit", "unreadable"):
                assert g.message, g
        assert (root / f"{unit}-grades" / "report.html").read_text().count("<tr>") >= len(a.questions)
        table = question_table(a, grades)
        report_lines.append(f"{a.id}: " + "; ".join(
            f"{r['question']} {r['right']}/{r['partial']}/{r['wrong']}/{r['wrong unit']}/{r['unreadable']}/"
            f"{r['missing']}" + (f"/{r['collected']}c" if r["kind"] == "text" else "") for r in table))
    with capsys.disabled():
        print("\ngrading table (right/partial/wrong/wrong unit/unreadable/missing per question):")
        for line in report_lines:
            print("  " + line)


def test_bad_input_to_the_commands_exits_2_with_a_message(tmp_path, course):
    root, roster, made = course
    file = made["unit1_numerical"][0]
    bad_roster = tmp_path / "r.csv"
    bad_roster.write_text("id\n../etc\n")
    res = runner.invoke(cli, ["assignment", "make", str(file), "--students", str(bad_roster), "--out",
                              str(tmp_path / "x")])
    assert res.exit_code == 2 and "line 2" in res.output
    res = runner.invoke(cli, ["assignment", "check", str(file), str(tmp_path / "nowhere"), "--key",
                              str(made["unit1_numerical"][1] / "key.json")])
    assert res.exit_code == 2 and "not a folder" in res.output
    res = runner.invoke(cli, ["assignment", "check", str(file), str(tmp_path), "--key",
                              str(made["unit2_maneuvers"][1] / "key.json")])
    assert res.exit_code == 2 and "another assignment" in res.output
    broken = tmp_path / "a.toml"
    broken.write_text(file.read_text().replace('answer = "theory.max_speed"', 'answer = "theory.max_speed + 1"'))
    res = runner.invoke(cli, ["assignment", "validate", str(broken)])
    assert res.exit_code == 2 and "questions.top_speed.answer" in res.output
