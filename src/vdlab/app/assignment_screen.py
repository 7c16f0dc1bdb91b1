"""The assignment mode: ``vdlab app --assignment FILE --student ID``.

The server makes the student's variant of the assignment (the same one
``vdlab assignment make`` gives that student), opens every session with that
vehicle, and lets the student change only the parameters the assignment
makes editable: the others are shown read-only, and the server refuses a
change to them whatever the page sends. This screen shows the assignment,
the student's data and maneuvers, and a field per question; each answer is
read as the checker will read it (its unit, a choice) and the student is
told at once when it cannot be read. Nothing here reveals the key. *Export
for submission* downloads the answers and a summary of the session's runs
as the JSON file ``vdlab assignment check`` grades.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from dash import ALL, Input, Output, State, dcc, html

from vdlab.app import common
from vdlab.app.job import DONE
from vdlab.assignments.grading import MAX_ANSWER_CHARS
from vdlab.assignments.sheets import sheet_rows
from vdlab.assignments.spec import SAFE_ID, Assignment
from vdlab.assignments.variants import Student, Variant, make_variant
from vdlab.errors import InputError, Problem
from vdlab.units import UnitError, to_si

__all__ = ["StudentMode", "load_mode", "TITLE", "layout", "register", "EXPORT_FORMAT"]

TITLE = "Assignment"
EXPORT_FORMAT = "vdlab-assignment-answers/1"


@dataclass(frozen=True)
class StudentMode:
    """The assignment and the student's variant the server runs in assignment mode."""

    assignment: Assignment
    variant: Variant

    @property
    def student(self) -> str:
        return self.variant.student.id

    def is_editable(self, path: str) -> bool:
        from vdlab.params.vehicle import WHEELS

        parts = path.split(".")
        if len(parts) == 3 and parts[1] in WHEELS:  # a per-wheel value follows its axle's rule
            parts[1] = "front" if parts[1][0] == "f" else "rear"
        return self.assignment.is_editable(".".join(parts))

    def locked_problems(self, changes) -> list[Problem]:
        """A problem for each change to a parameter the assignment keeps locked."""
        return [Problem(path, f"is locked by the assignment {self.assignment.id!r}: only "
                        f"{', '.join(self.assignment.editable) or 'no parameter'} may change", value)
                for path, value in dict(changes).items() if not self.is_editable(path)]


def load_mode(file, student_id: str) -> StudentMode:
    """The assignment mode for ``student_id``; an InputError for a bad file or id."""
    from vdlab.assignments import load_assignment

    if not isinstance(student_id, str) or not SAFE_ID.match(student_id):
        raise InputError([Problem("--student", f"got {student_id!r}, expected the student's id from the roster "
                                  "(letters, digits, '.', '-', '_')", student_id)])
    assignment = load_assignment(Path(file))
    return StudentMode(assignment, make_variant(assignment, Student(student_id)))


def check_answer(question, text: str) -> tuple[str, str]:
    """(kind, message) of an answer as the checker will read it: 'ok', 'error' or 'empty'. No grading."""
    text = (text or "").strip()
    if not text:
        return "empty", "no answer yet"
    if len(text) > MAX_ANSWER_CHARS:
        return "error", f"the answer is {len(text)} characters long, at most {MAX_ANSWER_CHARS}"
    if question.kind == "text":
        return "ok", f"{len(text.split())} words"
    if question.kind == "choice":
        options = {c.lower(): c for c in question.choices}
        if text.lower() not in options:
            return "error", f"answer one of: {', '.join(question.choices)}"
        return "ok", f"read as {options[text.lower()]}"
    try:
        value = to_si(text, question.unit or "1")
    except UnitError as exc:
        return "error", str(exc)
    unit = "" if question.unit in ("", "1") else f" {question.unit}"
    return "ok", f"read as {value:.6g}{unit}"


def _question_block(n: int, q, saved: str) -> html.Div:
    qid = {"type": "answer", "q": q.id}
    if q.kind == "numeric":
        how = f"in {q.unit} (a plain number is in {q.unit}; another unit of the same kind is converted)" \
            if q.unit not in ("", "1") else "a plain number"
    elif q.kind == "choice":
        how = "one of: " + ", ".join(q.choices)
    else:
        how = "in words (collected for your lecturer's comments, not graded)"
    points = "" if q.kind == "text" else f" ({q.points:g} point{'s' if q.points != 1 else ''})"
    field = (dcc.Textarea(id=qid, value=saved, className="answer-text", style={"width": "100%", "height": "5em"})
             if q.kind == "text" else
             dcc.Input(id=qid, type="text", value=saved, debounce=True, className="param-input answer-input",
                       **({"list": f"choices-{q.id}"} if q.kind == "choice" else {})))
    label_id = f"question-{q.id}"
    return html.Div([
        html.Label([html.B(f"{n}. "), q.text, html.Span(points, className="muted")], htmlFor=common.dom_id(qid),
                   id=label_id),
        html.Div([field, html.Span(q.unit if q.kind == "numeric" and q.unit not in ("", "1") else "",
                                   className="param-unit")], className="answer-row"),
        html.Div(how, className="muted"),
        html.Div(id={"type": "answer-check", "q": q.id}, className="answer-check", **{"aria-live": "polite"}),
    ], className="question", id=f"q-{q.id}")


def layout(mode: StudentMode, saved: dict | None = None) -> html.Div:
    a, v = mode.assignment, mode.variant
    saved = saved or {}
    meta = " · ".join(x for x in (a.course, a.unit, a.deadline and f"due {a.deadline}") if x)
    rows = [html.Tr([html.Td(html.Code(p)), html.Td(value, className="num"), html.Td(unit)])
            for p, value, unit in sheet_rows(a, v)]
    maneuvers = [html.Li([html.B(m.key), ": ", html.Code(m.name),
                          f" ({', '.join(f'{k} = {x}' for k, x in m.values.items())})" if m.values else "",
                          f"; for this run: {', '.join(f'{k} = {x}' for k, x in m.changes.items())}"
                          if m.changes else ""]) for m in a.maneuvers]
    editable = ", ".join(a.editable) if a.editable else "nothing"
    return html.Div([
        html.H2(a.title, id="assignment-title"),
        html.P(meta, className="muted"),
        html.P([html.B("Student: "), mode.student, html.B("  Assignment: "), a.id]),
        html.P(a.instructions) if a.instructions else None,
        html.H3("Your vehicle"),
        html.P(f"Based on the library vehicle {a.vehicle_name}, with these values of your own. You may change: "
               f"{editable}; every other parameter is locked (shown read-only on the Vehicle data screen)."),
        html.Table([html.Thead(html.Tr([html.Th("parameter"), html.Th("value"), html.Th("unit")])),
                    html.Tbody(rows)], className="derived-table", id="assignment-data"),
        html.H3("Maneuvers to run"),
        html.Ul(maneuvers) if maneuvers else html.P("none: the questions are answered by hand and with the Theory "
                                                   "screen"),
        html.H3("Questions"),
        *[html.Datalist([html.Option(value=c) for c in q.choices], id=f"choices-{q.id}")
          for q in a.questions if q.kind == "choice"],
        html.Div([_question_block(n, q, saved.get(q.id, "")) for n, q in enumerate(a.questions, start=1)],
                 id="assignment-questions"),
        html.Div([html.Button("Export for submission", id="assignment-export", className="primary"),
                  html.Span(id="assignment-export-status", className="muted", **{"aria-live": "polite"})],
                 className="toolbar"),
        dcc.Download(id="assignment-download"),
    ], id="assignment-screen")


ANSWERS = "assignment_answers"  # where a session keeps the answers typed so far (its checked uploads' place)


def answers_of(session) -> dict:
    """The answers typed in ``session`` so far (a dict the session keeps; empty without a session)."""
    if session is None:
        return {}
    return session.uploads.setdefault(ANSWERS, {})


def runs_of(queue, session) -> list[dict]:
    """What the export says of the session's finished runs: label, maneuver and metrics (numbers only)."""
    if session is None:
        return []
    out = []
    for job in queue.of_session(session.id, "run"):
        result = job.result
        if result is None or job.status != DONE:
            continue
        metrics = {k: float(v) for k, v in getattr(result, "metrics", {}).items()
                   if isinstance(v, (int, float)) and not isinstance(v, bool)}
        maneuver = getattr(getattr(result, "maneuver", None), "name", "")
        out.append({"id": job.id, "label": job.label, "maneuver": str(maneuver),
                    "stop_reason": str(getattr(result, "stop_reason", "")), "metrics": metrics})
    return out


def export_payload(mode: StudentMode, answers: dict, runs: list[dict]) -> dict:
    """The submission file: the answers (as typed) and what the session ran."""
    questions = {q.id for q in mode.assignment.questions}
    return {"format": EXPORT_FORMAT, "assignment": mode.assignment.id, "student": mode.student,
            "answers": {k: str(v) for k, v in answers.items() if k in questions and str(v).strip()},
            "runs": runs}


def register(app, sessions, mode: StudentMode, answers_of, runs_of) -> None:
    """Callbacks of the screen. ``answers_of(session) -> dict`` gives the session's saved answers (a dict it
    keeps); ``runs_of(session) -> list[dict]`` a summary of its finished runs for the export."""

    @app.callback(Output({"type": "answer-check", "q": ALL}, "children"),
                  Input({"type": "answer", "q": ALL}, "value"),
                  State({"type": "answer", "q": ALL}, "id"), State("session-id", "data"))
    def check(values, ids, session_id):
        session = sessions.get(session_id)
        saved = answers_of(session)
        out = []
        for value, ident in zip(values, ids):
            try:
                q = mode.assignment.question(ident["q"])
            except (KeyError, TypeError):
                out.append(common.note("not a question of this assignment", "error"))
                continue
            text = value if isinstance(value, str) else ""
            saved[q.id] = text[:MAX_ANSWER_CHARS]
            kind, message = check_answer(q, text)
            out.append(html.Span(message, className={"ok": "ok", "error": "field-error", "empty": "muted"}[kind]))
        return out

    @app.callback(Output("assignment-download", "data"), Output("assignment-export-status", "children"),
                  Input("assignment-export", "n_clicks"), State("session-id", "data"), prevent_initial_call=True)
    def export(_clicks, session_id):
        session = sessions.get(session_id)
        payload = export_payload(mode, answers_of(session), runs_of(session))
        name = f"{mode.assignment.id}-{mode.student}.json"
        done = len(payload["answers"])
        total = len(mode.assignment.questions)
        return (dict(content=json.dumps(payload, indent=1), filename=name, type="application/json"),
                f"{name}: {done} of {total} questions answered, {len(payload['runs'])} runs")
