"""``vdlab assignment``: a lecturer's exercise for a whole class.

``vdlab assignment validate FILE``
    check an assignment file (every key, expression and unit) and list its questions;
``vdlab assignment make FILE --students roster.csv [--out DIR] [--workers N] [--no-pdf]``
    write each student's variant (vehicle file, sheet as Markdown, HTML and PDF), the answer key, the variant
    table and the Moodle XML into DIR (default ``out/assignments/<id>``; an earlier one is kept unless
    ``--force``);
``vdlab assignment check FILE SUBMISSIONS [--key DIR/key.json | --students roster.csv] [--out DIR]``
    grade a folder of submissions (CSV ``student,question,answer`` or the app's JSON exports) against each
    student's key; writes grades.csv, summary.csv and report.html and prints the per-question table;
``vdlab assignment quantities``
    the theory quantities answers may use.

Bad input (a file, a roster, an expression) exits with status 2 and a message per problem; an unreadable or
wrong-unit answer is a graded outcome, never an error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from vdlab.cli.errors import fail
from vdlab.cli.outputs import default_folder, make_folder, output_folder
from vdlab.cli.terminal import console, safe
from vdlab.errors import InputError

__all__ = ["assignment_app"]

assignment_app = typer.Typer(help="Assignments: per-student variants, sheets, answer keys, grading, Moodle export.",
                             no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)
_out = console()
MADE_FILES = ("key.csv", "key.json", "variants.csv", "moodle.xml")
CHECK_FILES = ("grades.csv", "summary.csv", "report.html")

FileArg = typer.Argument(..., help="The assignment file (TOML).")


def _load(file: Path):
    from vdlab.assignments import load_assignment

    return load_assignment(file)


@assignment_app.command("validate")
def validate_cmd(file: Path = FileArg) -> None:
    """Check an assignment file and list its questions."""
    try:
        a = _load(file)
    except InputError as exc:
        fail(exc)
        return
    _out.print(f"[bold]{safe(a.title)}[/] ({safe(a.id)}): vehicle {safe(a.vehicle_name)}, "
               f"{len(a.variations)} varied parameters, {len(a.maneuvers)} maneuvers, {len(a.questions)} questions, "
               f"{a.total_points:g} points", highlight=False)
    table = Table("question", "kind", "answer", "unit", "tolerance", "points")
    for q in a.questions:
        table.add_row(safe(q.id), q.kind, safe(q.answer.text if q.answer else "—"), safe(q.unit),
                      q.tolerance_text() if q.kind == "numeric" else "", f"{q.points:g}")
    _out.print(table)


@assignment_app.command("make")
def make_cmd(file: Path = FileArg,
             students: Path = typer.Option(..., "--students", help="Roster CSV with an 'id' column (and 'name')."),
             out: Optional[Path] = typer.Option(None, "--out", help="Folder (default out/assignments/<id>)."),
             workers: int = typer.Option(1, "--workers", min=1, max=64, help="Processes for the simulations."),
             pdf: bool = typer.Option(True, "--pdf/--no-pdf", help="Write each sheet as PDF too."),
             force: bool = typer.Option(False, "--force", help="Write into a folder that holds an earlier one.")) -> None:
    """Write every student's variant, sheet and key, the class key and the Moodle XML."""
    from vdlab.assignments.batch import make_all
    from vdlab.assignments.variants import read_roster

    try:
        a = _load(file)
        roster = read_roster(students)
        folder, note = output_folder(out, default_folder("assignments", name=a.id), MADE_FILES, force)
        make_folder(folder)
        made = make_all(a, roster, folder, workers=workers, pdf=pdf)
    except InputError as exc:
        fail(exc)
        return
    if note:
        _out.print(note, highlight=False)
    _out.print(f"wrote {len(made.variants)} variants of {safe(a.id)} to {safe(folder)}: per student vehicle.toml, "
               f"sheet.md, sheet.html{', sheet.pdf' if pdf else ''}; and {', '.join(MADE_FILES)}", highlight=False,
               soft_wrap=True)


@assignment_app.command("check")
def check_cmd(file: Path = FileArg,
              submissions: Path = typer.Argument(..., help="Folder of submissions (CSV and/or JSON files)."),
              key: Optional[Path] = typer.Option(None, "--key", help="key.json written by `make`."),
              students: Optional[Path] = typer.Option(None, "--students", help="Roster CSV: compute the keys again "
                                                      "(when there is no key.json)."),
              out: Optional[Path] = typer.Option(None, "--out", help="Folder (default: the submissions folder's "
                                                 "sibling <name>-grades)."),
              workers: int = typer.Option(1, "--workers", min=1, max=64, help="Processes for the simulations."),
              force: bool = typer.Option(False, "--force", help="Write into a folder that holds earlier grades.")
              ) -> None:
    """Grade submitted answers against each student's own key."""
    from vdlab.assignments.batch import check_all, keys_for, question_table, read_key
    from vdlab.assignments.variants import read_roster
    from vdlab.errors import Problem

    try:
        a = _load(file)
        if key is not None:
            keys = read_key(key, a)
        elif students is not None:
            keys = keys_for(a, read_roster(students), workers)
        else:
            raise InputError([Problem("--key", "give the key.json that `vdlab assignment make` wrote, or --students "
                                      "to compute the keys again")])
        default = submissions.with_name(f"{submissions.name}-grades")
        folder, note = output_folder(out, default, CHECK_FILES, force)
        make_folder(folder)
        report = check_all(a, submissions, keys, folder)
    except InputError as exc:
        fail(exc)
        return
    if note:
        _out.print(note, highlight=False)
    rows = question_table(a, report.grades)
    short = {"question": "question", "kind": "kind", "right": "right", "partial": "part.", "wrong": "wrong",
             "wrong unit": "unit", "unreadable": "unread.", "missing": "miss.", "collected": "coll.",
             "mean credit": "credit"}  # the counts of each status (report.html spells them out)
    table = Table(*[short.get(k, k) for k in rows[0]], box=None, pad_edge=False) if rows else Table()
    for row in rows:
        table.add_row(*[safe(f"{v:.2f}" if isinstance(v, float) else str(v)) for v in row.values()])
    _out.print(table)
    for problem in report.problems[:20]:
        _out.print(f"[yellow]note[/] {safe(problem)}", highlight=False, soft_wrap=True)
    if len(report.problems) > 20:
        _out.print(f"[yellow]note[/] ... and {len(report.problems) - 20} more (report.html lists them)",
                   highlight=False)
    _out.print(f"wrote {', '.join(CHECK_FILES)} to {safe(folder)}", highlight=False, soft_wrap=True)


@assignment_app.command("quantities")
def quantities_cmd() -> None:
    """The theory quantities an answer may use (theory.NAME or theory.NAME(arg=...))."""
    from vdlab.assignments.quantities import THEORY

    table = Table("quantity", "unit", "course unit", "what")
    for q in THEORY.values():
        table.add_row(q.signature(), q.unit, q.unit_of_course, q.doc)
    _out.print(table)
