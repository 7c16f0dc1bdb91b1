"""The answer key of a variant: every graded question's answer for one student's vehicle.

Theory quantities come from the calculators on the student's vehicle; each
maneuver an answer names runs once per variant (``vdlab.simulate`` or the
standard test's own series), only when a question needs it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vdlab.assignments import expressions
from vdlab.assignments.quantities import CHOICE, THEORY, evaluate as theory_value
from vdlab.assignments.spec import Assignment, Question, metric_si, metric_unit
from vdlab.assignments.variants import Variant
from vdlab.errors import InputError, Problem


__all__ = ["KeyEntry", "AnswerKey", "answer_key"]


@dataclass(frozen=True)
class KeyEntry:
    """The key of one question: a number in the question's unit, or the right choice."""

    question: str
    value: float | str
    unit: str = ""

    def text(self, digits: int = 4) -> str:
        if isinstance(self.value, str):
            return self.value
        return f"{self.value:.{digits}g} {self.unit}".strip() if self.unit != "1" else f"{self.value:.{digits}g}"


@dataclass
class AnswerKey:
    student: str
    entries: dict[str, KeyEntry] = field(default_factory=dict)
    runs: dict[str, dict] = field(default_factory=dict)  # maneuver key -> its metrics (for the sheet and checks)


class _VariantContext(expressions.Context):
    def __init__(self, assignment: Assignment, variant: Variant, execution: dict):
        self.assignment, self.variant, self.execution = assignment, variant, execution
        self.results: dict = {}

    def theory(self, name, args):
        quantity = THEORY[name]
        value = theory_value(quantity, self.variant.vehicle, args)
        if quantity.unit == CHOICE:
            return value
        return expressions._q(value, quantity.unit)

    def result(self, key):
        if key not in self.results:
            from vdlab.maneuvers import get
            from vdlab.sim.sweep import simulate_case

            from vdlab.sim.sweep import resolve_values

            spec = next(m for m in self.assignment.maneuvers if m.key == key)
            vehicle = self.variant.vehicle
            if spec.changes:  # relative to the student's own values
                vehicle = vehicle.with_changes({p: resolve_values(vehicle, p, [v])[0] for p, v in spec.changes.items()})
            self.results[key] = simulate_case(vehicle, get(spec.name, **spec.values), "full", dict(self.execution))
        return self.results[key]

    def sim(self, key, metric):
        from vdlab.sim.sweep import metric_value

        result = self.result(key)
        entry = getattr(getattr(result, "maneuver", None), "entry", None)
        declared = {m.name: m.unit for m in entry.metrics} if entry is not None else {}
        value = metric_value(result, metric)
        if metric in declared:
            value = metric_si(value, declared[metric])
        return expressions._q(value, metric_unit(metric, declared))

    def vehicle(self, path):
        from vdlab.sim.sweep import check_path

        vehicle = self.variant.vehicle
        return expressions._q(float(vehicle.get(path)), check_path(vehicle, path))


def answer_key(assignment: Assignment, variant: Variant, dt: float = 1e-3) -> AnswerKey:
    """The key of every graded question of ``variant``; an InputError names a question whose answer fails
    for this variant (e.g. a run that stopped before the metric exists)."""
    ctx = _VariantContext(assignment, variant, {"dt": dt})
    key = AnswerKey(variant.student.id)
    problems = []
    for q in assignment.questions:
        if q.kind == "text":
            continue
        try:
            key.entries[q.id] = _entry(q, expressions.evaluate(q.answer, ctx, f"questions.{q.id}.answer"))
        except InputError as exc:
            problems += [Problem(f"{variant.student.id}: {p.path}", p.message, p.value) for p in exc.problems]
    for name, result in ctx.results.items():
        key.runs[name] = {k: v for k, v in result.metrics.items() if isinstance(v, (int, float))}
        key.runs[name]["stop_reason"] = result.stop_reason
    if problems:
        raise InputError(problems, source=assignment.source)
    return key


def _entry(q: Question, value) -> KeyEntry:
    if q.kind == "choice":
        word = value if isinstance(value, str) else None
        if word not in q.choices:
            raise InputError([Problem(f"questions.{q.id}.answer", f"gives {value!r}, not one of the choices "
                                      f"{', '.join(q.choices)}", str(value))])
        return KeyEntry(q.id, word)
    number = expressions.magnitude(value, q.unit)
    return KeyEntry(q.id, number, q.unit)



