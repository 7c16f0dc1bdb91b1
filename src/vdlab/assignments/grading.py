"""Checking submissions: each student's answers against their own key, with partial credit.

A submission folder holds CSV files with the columns ``student, question,
answer`` (one file per student or one for the class) and/or the JSON files the
app's assignment mode exports (``{"assignment", "student", "answers": {id:
text}}``). Every answer is read as a person would write it: ``"152 km/h"``,
``"42.2"`` (a bare number is in the question's unit), ``"front"``. An answer
that cannot be read, or has a unit of another kind, gets no credit and a
message that says why; nothing in a submission stops the check.

Credit of a numeric answer: full within the question's tolerance of the key,
else the credit of the first ``partial`` band it falls in, else none.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

from vdlab.assignments.keys import AnswerKey
from vdlab.assignments.spec import Assignment, Question
from vdlab.errors import InputError, Problem
from vdlab.units import UnitError, to_si

__all__ = ["Answer", "Grade", "read_submissions", "grade_answer", "grade_all", "STATUSES", "MAX_ANSWER_CHARS"]

MAX_ANSWER_CHARS = 4000
MAX_SUBMISSION_FILES = 5000
STATUSES = ("right", "partial", "wrong", "wrong unit", "unreadable", "missing", "collected")


@dataclass(frozen=True)
class Answer:
    student: str
    question: str
    text: str
    source: str = ""


@dataclass(frozen=True)
class Grade:
    student: str
    question: str
    answer: str
    key: str
    status: str
    credit: float  # 0..1
    points: float  # credit × the question's points
    message: str = ""


@dataclass
class Submissions:
    answers: dict[tuple[str, str], Answer] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)  # files or rows that could not be read (reported)


def read_submissions(folder, assignment: Assignment) -> Submissions:
    """Every answer in ``folder`` (CSV and JSON files, not recursive); a later file's answer to the same
    question replaces an earlier one (files are read in name order) and the report says so."""
    from vdlab.io.input_files import read_text

    folder = Path(folder)
    if not folder.is_dir():
        raise InputError([Problem("submissions", f"{folder} is not a folder", str(folder))])
    out = Submissions()
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".csv", ".json") and p.is_file())
    if len(files) > MAX_SUBMISSION_FILES:
        raise InputError([Problem("submissions", f"{len(files)} files, at most {MAX_SUBMISSION_FILES}")])
    for path in files:
        try:
            text = read_text(path, "submission")
        except InputError as exc:
            out.problems.append(f"{path.name}: {exc.problems[0].message if exc.problems else exc}")
            continue
        rows = _json_rows(text, path, assignment, out) if path.suffix.lower() == ".json" else _csv_rows(text, path, out)
        for student, question, answer in rows:
            if len(answer) > MAX_ANSWER_CHARS:
                answer = answer[:MAX_ANSWER_CHARS]
                out.problems.append(f"{path.name}: the answer of {student} to {question} is cut at "
                                    f"{MAX_ANSWER_CHARS} characters")
            if (student, question) in out.answers:
                out.problems.append(f"{path.name}: a second answer of {student} to {question} replaces the one in "
                                    f"{out.answers[(student, question)].source}")
            out.answers[(student, question)] = Answer(student, question, answer, path.name)
    return out


def _csv_rows(text, path, out):
    reader = csv.DictReader(io.StringIO(text.lstrip("\ufeff")))
    fields = {(f or "").strip().lower() for f in (reader.fieldnames or [])}
    if not {"student", "question", "answer"} <= fields:
        out.problems.append(f"{path.name}: expected the columns student, question, answer; got "
                            f"{', '.join(sorted(fields)) or 'none'}")
        return []
    rows = []
    try:
        for row in reader:
            row = {(k or "").strip().lower(): (v if isinstance(v, str) else "") for k, v in row.items()}
            if row.get("student", "").strip():
                rows.append((row["student"].strip(), row.get("question", "").strip(), row.get("answer", "").strip()))
    except csv.Error as exc:
        out.problems.append(f"{path.name}: not a readable CSV ({exc})")
    return rows


def _json_rows(text, path, assignment, out):
    try:
        data = json.loads(text)
    except ValueError as exc:
        out.problems.append(f"{path.name}: not valid JSON ({exc})")
        return []
    if not isinstance(data, dict) or not isinstance(data.get("answers"), dict) or \
            not isinstance(data.get("student"), str):
        out.problems.append(f"{path.name}: expected the app's export {{\"assignment\", \"student\", \"answers\"}}")
        return []
    if data.get("assignment") not in (None, assignment.id):
        out.problems.append(f"{path.name}: is for the assignment {data.get('assignment')!r}, not {assignment.id!r}")
        return []
    return [(data["student"].strip(), str(q), v if isinstance(v, str) else json.dumps(v))
            for q, v in data["answers"].items()]


def _within(answer: float, key: float, tolerance: float, relative: bool) -> bool:
    bound = abs(key) * tolerance if relative else tolerance
    return abs(answer - key) <= bound * (1 + 1e-12) + 1e-300


def grade_answer(q: Question, key_value, text: str | None) -> tuple[str, float, str]:
    """(status, credit 0..1, message) of one answer to ``q`` whose key is ``key_value``."""
    if q.kind == "text":
        return ("collected", 0.0, "") if text else ("missing", 0.0, "no answer")
    if text is None or not text.strip():
        return "missing", 0.0, "no answer"
    if q.kind == "choice":
        word = text.strip().lower()
        options = {c.lower(): c for c in q.choices}
        if word not in options:
            return "unreadable", 0.0, f"{_short(text)} is not one of the choices {', '.join(q.choices)}"
        return ("right", 1.0, "") if options[word] == key_value else ("wrong", 0.0, f"the answer is {key_value}")
    try:
        value = to_si(text.strip(), q.unit if q.unit else "1")
    except UnitError as exc:
        message = str(exc)
        status = "wrong unit" if "has the unit" in message else "unreadable"
        return status, 0.0, message
    if _within(value, key_value, q.tolerance, q.relative):
        return "right", 1.0, ""
    for band in q.partial:
        if _within(value, key_value, band.tolerance, band.relative):
            return "partial", band.credit, f"within {band.tolerance * 100:g} %" if band.relative else \
                f"within {band.tolerance:g} {q.unit}"
    off = f"{(value - key_value) / key_value * 100:+.1f} %" if key_value else f"{value - key_value:+.3g} {q.unit}"
    return "wrong", 0.0, f"off by {off}"


def _short(text: str) -> str:
    return repr(text if len(text) <= 40 else text[:37] + "...")


def grade_all(assignment: Assignment, keys: dict[str, AnswerKey], submissions: Submissions) -> list[Grade]:
    """A grade per student of ``keys`` and question; answers of unknown students or questions are reported
    in ``submissions.problems``."""
    questions = {q.id for q in assignment.questions}
    for (student, question), answer in submissions.answers.items():
        if student not in keys:
            submissions.problems.append(f"{answer.source}: student {student!r} is not on the roster")
        elif question not in questions:
            submissions.problems.append(f"{answer.source}: {student} answered an unknown question {question!r}")
    grades = []
    for student, key in keys.items():
        for q in assignment.questions:
            answer = submissions.answers.get((student, q.id))
            entry = key.entries.get(q.id)
            key_value = entry.value if entry is not None else None
            status, credit, message = grade_answer(q, key_value, answer.text if answer else None)
            grades.append(Grade(student, q.id, answer.text if answer else "", entry.text(q.digits) if entry else "",
                                status, credit, credit * q.points, message))
    return grades
