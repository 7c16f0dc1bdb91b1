"""Moodle XML: the assignment's questions for a course's question bank, one category per student.

Moodle's "Moodle XML format" (docs.moodle.org, *Moodle XML format*): a
``<quiz>`` of ``<question type="...">`` elements, each with ``<name>``,
``<questiontext format="html">``, and for

- ``numerical``: one ``<answer fraction="100">`` with its ``<tolerance>``
  (Moodle's nominal tolerance is absolute: a relative tolerance is turned into
  the student's own absolute one), further answers with a lower fraction for
  the partial bands, and ``<units>`` with the question's unit;
- ``multichoice``: one answer per choice, fraction 100 for the right one;
- ``essay``: the justification questions.

Each student's variant is a category ``$course$/<assignment>/<student>``, so
the key values and tolerances are the student's own; the variant data travel
in the question text and in ``variants.csv``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from vdlab.assignments.keys import AnswerKey
from vdlab.assignments.sheets import sheet_rows
from vdlab.assignments.spec import Assignment
from vdlab.assignments.variants import Variant

__all__ = ["moodle_xml"]


def _text(parent, tag, text, fmt=None, **attrs):
    el = ET.SubElement(parent, tag, **({"format": fmt} if fmt else {}), **attrs)
    ET.SubElement(el, "text").text = text
    return el


def _data_html(assignment: Assignment, variant: Variant) -> str:
    import html

    rows = "".join(f"<tr><td>{html.escape(p)}</td><td>{html.escape(v)} {html.escape(u)}</td></tr>"
                   for p, v, u in sheet_rows(assignment, variant))
    return f"<p>Your vehicle ({html.escape(assignment.vehicle_name)}):</p><table>{rows}</table>"


def moodle_xml(assignment: Assignment, variants: list[Variant], keys: dict[str, AnswerKey]) -> str:
    """The Moodle XML document (text) with every student's questions."""
    import html

    quiz = ET.Element("quiz")
    for variant in variants:
        sid = variant.student.id
        category = ET.SubElement(quiz, "question", type="category")
        _text(category, "category", f"$course$/{assignment.id}/{sid}")
        data = _data_html(assignment, variant)
        for q in assignment.questions:
            name = f"{assignment.id} {sid} {q.id}"
            kind = {"numeric": "numerical", "choice": "multichoice", "text": "essay"}[q.kind]
            el = ET.SubElement(quiz, "question", type=kind)
            _text(el, "name", name)
            unit = f" (answer in {html.escape(q.unit)})" if q.kind == "numeric" and q.unit not in ("", "1") else ""
            _text(el, "questiontext", f"<p>{html.escape(q.text)}{unit}</p>{data}", fmt="html")
            _text(el, "generalfeedback", "", fmt="html")
            ET.SubElement(el, "defaultgrade").text = f"{q.points:g}"
            ET.SubElement(el, "penalty").text = "0"
            ET.SubElement(el, "hidden").text = "0"
            if q.kind == "text":
                ET.SubElement(el, "responseformat").text = "editor"
                ET.SubElement(el, "responserequired").text = "1"
                ET.SubElement(el, "responsefieldlines").text = "10"
                continue
            value = keys[sid].entries[q.id].value
            if q.kind == "choice":
                ET.SubElement(el, "single").text = "true"
                ET.SubElement(el, "shuffleanswers").text = "1"
                ET.SubElement(el, "answernumbering").text = "abc"
                for choice in q.choices:
                    answer = _text(el, "answer", html.escape(choice), fmt="html",
                                   fraction="100" if choice == value else "0")
                    _text(answer, "feedback", "", fmt="html")
                continue
            bands = [(100.0, q.tolerance, q.relative)] + [(b.credit * 100, b.tolerance, b.relative) for b in q.partial]
            for fraction, tolerance, relative in bands:
                answer = _text(el, "answer", repr(float(value)), fraction=f"{fraction:g}")
                ET.SubElement(answer, "tolerance").text = repr(abs(value) * tolerance if relative else tolerance)
                _text(answer, "feedback", "", fmt="html")
            units = ET.SubElement(el, "units")
            unit_el = ET.SubElement(units, "unit")
            ET.SubElement(unit_el, "multiplier").text = "1"
            ET.SubElement(unit_el, "unit_name").text = q.unit if q.unit not in ("", "1") else ""
            ET.SubElement(el, "unitgradingtype").text = "0"  # the unit is not graded: the text names it
            ET.SubElement(el, "unitpenalty").text = "0"
            ET.SubElement(el, "showunits").text = "3"  # no unit input: the question says the unit
            ET.SubElement(el, "unitsleft").text = "0"
    ET.indent(quiz)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(quiz, encoding="unicode") + "\n"
