"""Per-student variants: the roster, and the values each student's vehicle draws.

A variant is a pure function of the assignment's id and seed, the student's
id and the parameter's path: each draw is a number in [0, 1) read from the
SHA-256 of those texts, so the same roster gives the same variants on any
machine, with any Python or NumPy, and adding a parameter or a student leaves
the other draws as they were. Drawn values are rounded to the assignment's
significant digits (what the sheet prints is what the key uses).
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vdlab.assignments.spec import SAFE_ID, Assignment, coupled_changes
from vdlab.errors import InputError, Problem

__all__ = ["Student", "Variant", "read_roster", "parse_roster", "draw", "make_variant", "MAX_STUDENTS"]

MAX_STUDENTS = 2000


@dataclass(frozen=True)
class Student:
    id: str
    name: str = ""


@dataclass(frozen=True)
class Variant:
    """One student's variant: the drawn values (SI, by path) and the vehicle they give."""

    student: Student
    values: dict = field(default_factory=dict)
    vehicle: Any = None


def read_roster(path) -> list[Student]:
    """Students from a CSV with an ``id`` column (and optionally ``name``); an InputError names bad rows."""
    from vdlab.io.input_files import read_text

    return parse_roster(read_text(Path(path), "roster"), source=str(path))


def parse_roster(text: str, source: str = "roster") -> list[Student]:
    reader = csv.DictReader(io.StringIO(text.lstrip("\ufeff")))
    fields = [f.strip().lower() for f in (reader.fieldnames or [])]
    if "id" not in fields:
        raise InputError([Problem("roster", f"expected a CSV with an 'id' column (and optionally 'name'), got the "
                                  f"columns {reader.fieldnames!r}")], source=source)
    problems, students, seen = [], [], set()
    for line, row in enumerate(reader, start=2):
        row = {(k or "").strip().lower(): (v or "").strip() for k, v in row.items() if isinstance(v, str)}
        sid = row.get("id", "")
        if not sid and not any(row.values()):
            continue  # a blank line
        if not SAFE_ID.match(sid):
            problems.append(Problem(f"line {line}", f"student id {sid!r}: expected letters, digits, '.', '-', '_' "
                                    "(at most 64; it names the student's folder)", sid))
        elif sid in seen:
            problems.append(Problem(f"line {line}", f"student id {sid!r} appears twice", sid))
        else:
            seen.add(sid)
            students.append(Student(sid, row.get("name", "")))
        if len(students) > MAX_STUDENTS:
            problems.append(Problem("roster", f"more than {MAX_STUDENTS} students"))
            break
    if not students and not problems:
        problems.append(Problem("roster", "has no student"))
    if problems:
        raise InputError(problems, source=source)
    return students


def draw(assignment: Assignment, student_id: str, path: str) -> float:
    """The number in [0, 1) that decides ``path`` for ``student_id`` (SHA-256, the same everywhere)."""
    text = f"vdlab-assignment\x1f{assignment.id}\x1f{assignment.seed}\x1f{student_id}\x1f{path}"
    digest = hashlib.sha256(text.encode()).digest()
    return int.from_bytes(digest[:8], "big") / 2.0 ** 64


def _round(value: float, digits: int) -> float:
    if value == 0 or not math.isfinite(value):
        return value
    return float(f"{value:.{digits - 1}e}")


def make_variant(assignment: Assignment, student: Student) -> Variant:
    """The student's drawn values and the validated vehicle with them."""
    base = assignment.vehicle
    values: dict[str, Any] = {}
    for v in assignment.variations:
        u = draw(assignment, student.id, v.path)
        if v.kind == "choices":
            values[v.path] = v.choices[min(int(u * len(v.choices)), len(v.choices) - 1)]
            continue
        nominal = float(base.get(v.path))
        if v.kind == "relative":
            value = nominal * (1.0 + v.low + (v.high - v.low) * u)
        elif v.kind == "factor":
            value = nominal * (v.low + (v.high - v.low) * u)
        else:
            value = v.low + (v.high - v.low) * u
        values[v.path] = _round(value, assignment.digits)
    changes = coupled_changes(base, values)
    try:
        vehicle = base.with_changes(changes) if changes else base
    except InputError as exc:
        raise InputError([Problem(f"variant of {student.id}: {p.path}", p.message, p.value) for p in exc.problems],
                         source=assignment.source) from None
    import dataclasses

    vehicle = dataclasses.replace(vehicle, source=f"{assignment.id} variant of {student.id}")
    return Variant(student, values, vehicle)
