"""Assignments: a lecturer's exercise file, per-student variants, answer keys, checking and LMS export.

==============  ==============================================================
module          what it holds
==============  ==============================================================
``spec``        the assignment file: its layout, reading and checking
``quantities``  the theory quantities an answer may name (one declaration)
``expressions`` answer formulas over theory, simulation metrics and
                vehicle parameters, with units (parsed, never ``eval``)
``variants``    the roster and each student's deterministic variant
``keys``        the answer key of a variant (runs the maneuvers it needs)
``sheets``      the student's sheet (Markdown, HTML, PDF) and the key table
``grading``     reading submissions and grading them with partial credit
``moodle``      Moodle XML questions and the variant data for an LMS
==============  ==============================================================

The command line is ``vdlab assignment`` (:mod:`vdlab.cli.assignment`).
"""

from vdlab.assignments.spec import Assignment, Question, load_assignment, parse_assignment

__all__ = ["Assignment", "Question", "load_assignment", "parse_assignment"]
