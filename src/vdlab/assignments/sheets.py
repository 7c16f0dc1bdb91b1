"""The student's sheet (Markdown, HTML, PDF) and the lecturer's key table.

The sheet gives the student's own vehicle data (the drawn values and the ones
the assignment shows, in the units people read), the maneuvers to run, and
the questions with their unit and points. The key table lists, per student,
every question's answer and tolerance. HTML is written from the same content
as the Markdown (escaped: texts come from the assignment file); the PDF is
typeset with matplotlib, which vdlab already uses, so no TeX or browser is
needed.
"""

from __future__ import annotations

import html
import textwrap
from pathlib import Path

from vdlab.assignments.keys import AnswerKey
from vdlab.assignments.spec import Assignment
from vdlab.assignments.variants import Variant

__all__ = ["sheet_rows", "sheet_markdown", "sheet_html", "sheet_pdf", "parameter_text"]


def parameter_text(vehicle, path: str, digits: int = 4) -> tuple[str, str]:
    """A parameter's value as people read it (deg, km/h...) and its unit."""
    from vdlab.sim.sweep import check_path
    from vdlab.units import display_unit

    value = vehicle.get(path)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value), ""
    unit = check_path(vehicle, path)
    shown, factor = display_unit(unit)
    return f"{float(value) * factor:.{digits}g}", ("" if shown == "1" else shown)


def sheet_rows(assignment: Assignment, variant: Variant) -> list[tuple[str, str, str]]:
    """(parameter, value, unit) of the data the sheet gives: the drawn values first, then the shown ones."""
    paths = list(variant.values) + [p for p in assignment.shown if p not in variant.values]
    return [(p, *parameter_text(variant.vehicle, p, assignment.digits + 1)) for p in paths]


def _question_lines(assignment: Assignment):
    for n, q in enumerate(assignment.questions, start=1):
        if q.kind == "numeric":
            how = f"Answer in {q.unit}" if q.unit not in ("", "1") else "Answer as a plain number"
            how += f" (tolerance {q.tolerance_text()})"
        elif q.kind == "choice":
            how = "Answer one of: " + ", ".join(q.choices)
        else:
            how = "Answer in words (collected for the lecturer's comments, not graded)"
        points = "" if q.kind == "text" else f" — {q.points:g} point{'s' if q.points != 1 else ''}"
        yield n, q, how, points


def sheet_markdown(assignment: Assignment, variant: Variant) -> str:
    s = variant.student
    lines = [f"# {assignment.title}", ""]
    meta = [x for x in (assignment.course, assignment.unit) if x]
    if meta:
        lines += [" · ".join(meta), ""]
    lines += [f"**Student:** {s.id}" + (f" ({s.name})" if s.name else ""),
              f"**Assignment:** {assignment.id}" + (f" · **due** {assignment.deadline}" if assignment.deadline else ""),
              ""]
    if assignment.instructions:
        lines += [assignment.instructions.strip(), ""]
    lines += ["## Your vehicle", "", f"Based on the library vehicle `{assignment.vehicle_name}`, with these values "
              "of your own:", "", "| parameter | value | unit |", "|---|---:|---|"]
    lines += [f"| `{p}` | {v} | {u} |" for p, v, u in sheet_rows(assignment, variant)]
    lines.append("")
    if assignment.maneuvers:
        lines += ["## Maneuvers to run", ""]
        for m in assignment.maneuvers:
            values = ", ".join(f"{k} = {v}" for k, v in m.values.items())
            lines.append(f"- **{m.key}**: `{m.name}`" + (f" ({values})" if values else ""))
        lines.append("")
    if assignment.editable:
        lines += ["You may change: " + ", ".join(f"`{p}`" for p in assignment.editable) + "; everything else is "
                  "locked.", ""]
    lines += ["## Questions", ""]
    for n, q, how, points in _question_lines(assignment):
        lines += [f"**{n}. ({q.id})** {q.text}{points}", "", f"*{how}.*", ""]
    return "\n".join(lines)


def sheet_html(assignment: Assignment, variant: Variant) -> str:
    e = html.escape
    s = variant.student
    rows = "".join(f"<tr><td><code>{e(p)}</code></td><td class=num>{e(v)}</td><td>{e(u)}</td></tr>"
                   for p, v, u in sheet_rows(assignment, variant))
    maneuvers = "".join(f"<li><b>{e(m.key)}</b>: <code>{e(m.name)}</code> "
                        f"{e(', '.join(f'{k} = {v}' for k, v in m.values.items()))}</li>" for m in assignment.maneuvers)
    questions = "".join(f"<li id='q-{e(q.id)}'><p><b>({e(q.id)})</b> {e(q.text)}{e(points)}</p><p><i>{e(how)}.</i></p>"
                        "</li>" for _n, q, how, points in _question_lines(assignment))
    meta = e(" · ".join(x for x in (assignment.course, assignment.unit) if x))
    due = f" · due {e(assignment.deadline)}" if assignment.deadline else ""
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{e(assignment.title)} — {e(s.id)}</title>
<style>body{{font-family:system-ui,sans-serif;max-width:46em;margin:2em auto;padding:0 1em;line-height:1.45}}
table{{border-collapse:collapse}}td,th{{border-bottom:1px solid #ddd;padding:2px 10px;text-align:left}}
td.num{{text-align:right;font-variant-numeric:tabular-nums}}
@media (prefers-color-scheme: dark){{body{{background:#111;color:#eee}}td,th{{border-color:#444}}}}</style></head>
<body><h1>{e(assignment.title)}</h1><p>{meta}</p>
<p><b>Student:</b> {e(s.id)}{' (' + e(s.name) + ')' if s.name else ''}<br><b>Assignment:</b> {e(assignment.id)}{due}</p>
{'<p>' + e(assignment.instructions) + '</p>' if assignment.instructions else ''}
<h2>Your vehicle</h2><p>Based on the library vehicle <code>{e(assignment.vehicle_name)}</code>, with these values of
your own:</p><table><thead><tr><th>parameter</th><th>value</th><th>unit</th></tr></thead><tbody>{rows}</tbody></table>
{'<h2>Maneuvers to run</h2><ul>' + maneuvers + '</ul>' if maneuvers else ''}
<h2>Questions</h2><ol>{questions}</ol></body></html>
"""


def sheet_pdf(assignment: Assignment, variant: Variant, path: Path) -> Path:
    """The sheet as a PDF of A4 pages (matplotlib's PDF backend)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_pdf import PdfPages

    lines: list[tuple[str, str]] = []  # (style, text)
    s = variant.student
    lines.append(("title", assignment.title))
    meta = " · ".join(x for x in (assignment.course, assignment.unit, assignment.deadline and
                                  f"due {assignment.deadline}") if x)
    if meta:
        lines.append(("meta", meta))
    lines.append(("text", f"Student: {s.id}" + (f" ({s.name})" if s.name else "") + f"    Assignment: {assignment.id}"))
    if assignment.instructions:
        lines += [("text", t) for t in textwrap.wrap(assignment.instructions, 95)]
    lines.append(("head", "Your vehicle"))
    lines.append(("text", f"Based on the library vehicle {assignment.vehicle_name}, with these values of your own:"))
    for p, v, u in sheet_rows(assignment, variant):
        lines.append(("mono", f"{p:<42} {v:>12} {u}"))
    if assignment.maneuvers:
        lines.append(("head", "Maneuvers to run"))
        for m in assignment.maneuvers:
            values = ", ".join(f"{k} = {v}" for k, v in m.values.items())
            lines.append(("text", f"• {m.key}: {m.name}" + (f" ({values})" if values else "")))
    lines.append(("head", "Questions"))
    for n, q, how, points in _question_lines(assignment):
        wrapped = textwrap.wrap(f"{n}. ({q.id}) {q.text}{points}", 95)
        lines += [("text", t) for t in wrapped]
        lines += [("italic", t) for t in textwrap.wrap(how + ".", 95)]
        lines.append(("gap", ""))
    style = {"title": (15, "bold", 0.034), "meta": (9, "normal", 0.022), "head": (12, "bold", 0.032),
             "text": (9.5, "normal", 0.019), "mono": (8.5, "normal", 0.017), "italic": (9, "normal", 0.019),
             "gap": (6, "normal", 0.01)}
    path = Path(path)
    with PdfPages(path, metadata={"Title": f"{assignment.title} — {s.id}", "Creator": "vdlab"}) as pdf:
        fig, y = None, 0.0
        for kind, text in lines:
            size, weight, step = style[kind]
            if fig is None or y - step < 0.05:
                if fig is not None:
                    pdf.savefig(fig)
                    plt.close(fig)
                fig, y = plt.figure(figsize=(8.27, 11.69)), 0.95
            y -= step
            text = text.replace("$", r"\$")  # plain text: no mathtext from the assignment's words
            fig.text(0.08, y, text, fontsize=size, weight=weight, family="monospace" if kind == "mono" else None,
                     style="italic" if kind == "italic" else "normal", va="baseline")
        if fig is not None:
            pdf.savefig(fig)
            plt.close(fig)
    return path


def key_rows(assignment: Assignment, keys: list[AnswerKey]) -> list[dict]:
    """The lecturer's key: one row per student and graded question."""
    rows = []
    for key in keys:
        for q in assignment.questions:
            entry = key.entries.get(q.id)
            if entry is None:
                continue
            rows.append({"student": key.student, "question": q.id, "kind": q.kind,
                         "answer": entry.value if isinstance(entry.value, str) else f"{entry.value:.{q.digits + 2}g}",
                         "unit": q.unit if q.kind == "numeric" else "",
                         "tolerance": q.tolerance_text() if q.kind == "numeric" else "", "points": q.points})
    return rows
