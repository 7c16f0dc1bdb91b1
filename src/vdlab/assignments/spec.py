"""The assignment file: what a lecturer writes, read and checked like a vehicle file.

An assignment (TOML) names a vehicle, the parameters each student's variant
draws, which inputs the student may change, the maneuvers to run and the
questions. Its layout (every key is checked; unknown keys are errors with the
closest valid name)::

    [assignment]
    id = "unit1-performance"          # letters, digits, - and _; with the student id it seeds the variants
    title = "Longitudinal performance"
    course = "Road vehicle theory"    # optional, as are unit, deadline, instructions and seed
    deadline = "2027-01-15"

    [vehicle]
    base = "compact_hatchback"        # a library vehicle, or a TOML file beside the assignment
    digits = 3                        # significant digits of the drawn values

    [vehicle.vary]                    # each student's variant draws these
    "general.mass" = { relative = "10 %" }                   # uniform within ±10 % of the base value
    "suspension.front.spring_rate" = { factor = [0.7, 1.3] } # uniform factor of the base value
    "aero.drag_coefficient" = { range = [0.28, 0.34] }       # uniform between two values (units allowed)
    "tire.front.model" = { choices = ["dugoff", "mf"] }      # one of a list

    [inputs]
    editable = ["suspension.*.spring_rate"]   # what the student may change (patterns); everything else is locked
    shown = ["general.mass"]                  # the data the sheet prints besides the drawn ones

    [[maneuvers]]
    key = "circle"                    # the name the answers use: sim.circle.METRIC
    name = "constant_radius"          # a catalogue maneuver (`vdlab maneuvers list`)
    values = { radius = "40 m" }      # its characteristic values, with units

    [[questions]]
    id = "top_speed"
    kind = "numeric"                  # numeric | choice | text
    text = "What is the top speed on the level?"
    answer = "theory.max_speed"       # an expression (vdlab.assignments.expressions)
    unit = "km/h"                     # the unit of the answer
    tolerance = "2 %"                 # relative (%) or absolute ("1 km/h")
    points = 2
    partial = [{ tolerance = "5 %", credit = 0.5 }]   # credit for answers within a wider band

A choice question lists ``choices`` and its ``answer`` is an expression that
gives one of them (``theory.first_locking_axle(friction=0.8)``) or the word in
quotes; a text question (a justification) has neither answer nor unit: it is
collected, not graded.
"""

from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vdlab.assignments.expressions import DryContext, Expression, parse_expression, unit_problem
from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.units import UnitError, to_quantity, to_si

__all__ = ["Assignment", "Question", "Variation", "ManeuverSpec", "Partial", "load_assignment",
           "parse_assignment", "SAFE_ID", "KINDS"]

SAFE_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
KINDS = ("numeric", "choice", "text")
MAX_QUESTIONS = 100
MAX_MANEUVERS = 12
MAX_VARY = 40
MAX_TEXT = 4000


@dataclass(frozen=True)
class Variation:
    """How one parameter varies between students: ``kind`` relative | factor | range | choices."""

    path: str
    kind: str
    low: float = 0.0  # relative: ± fraction; factor/range: the bounds (range in SI)
    high: float = 0.0
    choices: tuple = ()


@dataclass(frozen=True)
class ManeuverSpec:
    """A maneuver the answers use: ``key`` names it (sim.KEY.METRIC); ``changes`` are parameter changes of the
    student's own vehicle for this run only (``"0.5x"`` of the variant's value, or a value with a unit)."""

    key: str
    name: str
    values: dict = field(default_factory=dict)
    changes: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Partial:
    tolerance: float  # in the question's unit, or a fraction when relative
    relative: bool
    credit: float


@dataclass(frozen=True)
class Question:
    id: str
    kind: str
    text: str
    points: float = 1.0
    answer: Expression | None = None
    unit: str = ""
    tolerance: float = 0.0
    relative: bool = True
    partial: tuple[Partial, ...] = ()
    choices: tuple[str, ...] = ()
    digits: int = 4

    def tolerance_text(self) -> str:
        return _tolerance_text(self.tolerance, self.relative, self.unit)


def _tolerance_text(value: float, relative: bool, unit: str) -> str:
    return f"{value * 100:g} %" if relative else f"{value:g} {unit}".strip()


@dataclass(frozen=True)
class Assignment:
    """A checked assignment. ``vehicle`` is the base Vehicle; ``source`` the file it came from."""

    id: str
    title: str
    vehicle: Any
    vehicle_name: str
    variations: tuple[Variation, ...]
    maneuvers: tuple[ManeuverSpec, ...]
    questions: tuple[Question, ...]
    editable: tuple[str, ...] = ()
    shown: tuple[str, ...] = ()
    course: str = ""
    unit: str = ""
    deadline: str = ""
    instructions: str = ""
    seed: str = ""
    digits: int = 3
    source: str = "<memory>"

    def is_editable(self, path: str) -> bool:
        """Whether the student may change the parameter ``path`` (per-wheel paths match their axle's pattern)."""
        return any(fnmatch.fnmatchcase(path, pattern) for pattern in self.editable)

    def question(self, qid: str) -> Question:
        for q in self.questions:
            if q.id == qid:
                return q
        raise KeyError(qid)

    @property
    def total_points(self) -> float:
        return sum(q.points for q in self.questions if q.kind != "text")


# -- reading ---------------------------------------------------------------------------------------------------

_TOP = {"assignment", "vehicle", "inputs", "maneuvers", "questions"}
_ASSIGNMENT_KEYS = {"id", "title", "course", "unit", "deadline", "instructions", "seed"}
_VEHICLE_KEYS = {"base", "digits", "vary"}
_INPUT_KEYS = {"editable", "shown"}
_MANEUVER_KEYS = {"key", "name", "values", "changes"}
_QUESTION_KEYS = {"id", "kind", "text", "answer", "unit", "tolerance", "points", "partial", "choices", "digits"}


def load_assignment(path) -> Assignment:
    """Read and check an assignment file; an InputError lists every problem (``where``: the key)."""
    from vdlab.io.input_files import parse_toml, read_text

    path = Path(path)
    text = read_text(path, "assignment file")
    raw = parse_toml(text, source=str(path))
    return parse_assignment(raw, base_dir=path.resolve().parent, source=str(path))


def parse_assignment(raw: dict, base_dir: Path | None = None, source: str = "<memory>") -> Assignment:
    """Check the plain data of an assignment file (as TOML gives it)."""
    problems: list[Problem] = []
    base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
    if not isinstance(raw, dict):
        raise InputError([Problem("", f"expected a table, got {type(raw).__name__}")], source=source)
    _unknown(raw, _TOP, "", problems)
    head = _table(raw, "assignment", problems, required=True)
    _unknown(head, _ASSIGNMENT_KEYS, "assignment", problems)
    aid = _text(head, "id", "assignment", problems, required=True)
    if aid and not SAFE_ID.match(aid):
        problems.append(Problem("assignment.id", f"got {aid!r}, expected letters, digits, '.', '-' and '_' "
                                "(at most 64, it names files)", aid))
    strings = {key: _text(head, key, "assignment", problems) for key in ("title", "course", "unit", "deadline",
                                                                           "instructions", "seed")}
    vehicle_table = _table(raw, "vehicle", problems, required=True)
    _unknown(vehicle_table, _VEHICLE_KEYS, "vehicle", problems)
    vehicle, vehicle_name = _base_vehicle(vehicle_table, base_dir, problems)
    digits = _integer(vehicle_table, "digits", "vehicle", problems, default=3, low=1, high=8)
    variations = _variations(vehicle_table.get("vary", {}), vehicle, problems)
    inputs = _table(raw, "inputs", problems)
    _unknown(inputs, _INPUT_KEYS, "inputs", problems)
    editable = _patterns(inputs, "editable", vehicle, problems)
    shown = _patterns(inputs, "shown", vehicle, problems, patterns=False)
    maneuvers = _maneuvers(raw.get("maneuvers", []), vehicle, problems)
    questions = _questions(raw.get("questions"), problems)
    if not problems and vehicle is not None:
        _check_expressions(questions, maneuvers, vehicle, problems)
    if problems:
        raise InputError(problems, source=source)
    return Assignment(id=aid, title=strings["title"] or aid, vehicle=vehicle, vehicle_name=vehicle_name,
                      variations=variations, maneuvers=maneuvers, questions=questions, editable=editable,
                      shown=shown, course=strings["course"], unit=strings["unit"], deadline=strings["deadline"],
                      instructions=strings["instructions"], seed=strings["seed"], digits=digits, source=source)


def _unknown(table, allowed, where, problems) -> None:
    if not isinstance(table, dict):
        return
    for key in table:
        if key not in allowed:
            at = f"{where}.{key}" if where else str(key)
            problems.append(Problem(at, f"unknown key {key!r}{did_you_mean(str(key), allowed)}; valid: "
                                    f"{', '.join(sorted(allowed))}", key))


def _table(raw, key, problems, required=False) -> dict:
    value = raw.get(key)
    if value is None:
        if required:
            problems.append(Problem(key, f"missing [{key}] table"))
        return {}
    if not isinstance(value, dict):
        problems.append(Problem(key, f"expected a table [{key}], got {type(value).__name__}", value))
        return {}
    return value


def _text(table, key, where, problems, required=False) -> str:
    value = table.get(key)
    if value is None:
        if required:
            problems.append(Problem(f"{where}.{key}", "missing (expected a text)"))
        return ""
    if not isinstance(value, str):
        problems.append(Problem(f"{where}.{key}", f"expected a text, got {value!r}", value))
        return ""
    if len(value) > MAX_TEXT:
        problems.append(Problem(f"{where}.{key}", f"is {len(value)} characters long, at most {MAX_TEXT}"))
        return ""
    return value


def _integer(table, key, where, problems, default, low, high) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        problems.append(Problem(f"{where}.{key}", f"got {value!r}, expected a whole number from {low} to {high}",
                                value))
        return default
    return value


def _number(value, where, problems, unit="1", low=None, high=None) -> float | None:
    try:
        x = to_si(value, unit)
    except UnitError as exc:
        problems.append(Problem(where, str(exc), value))
        return None
    if (low is not None and x < low) or (high is not None and x > high):
        span = f"from {low:g}" if high is None else f"from {low:g} to {high:g}" if low is not None else f"up to {high:g}"
        problems.append(Problem(where, f"got {value!r}, expected a value {span}", value))
        return None
    return x


def _base_vehicle(table, base_dir, problems):
    from vdlab.params.vehicle import list_vehicles, load_vehicle

    base = table.get("base")
    if not isinstance(base, str) or not base:
        problems.append(Problem("vehicle.base", f"got {base!r}, expected a library vehicle ("
                                f"{', '.join(list_vehicles())}) or a vehicle file beside the assignment", base))
        return None, ""
    target: Any = base
    if base not in list_vehicles():
        candidate = Path(base)
        if candidate.is_absolute() or ".." in candidate.parts:
            problems.append(Problem("vehicle.base", f"{base!r}: a vehicle file must be beside the assignment or in "
                                    "a folder below it", base))
            return None, ""
        target = base_dir / candidate
    try:
        return load_vehicle(target), base
    except InputError as exc:
        problems += [Problem(f"vehicle.base ({base})", str(p), p.value) for p in exc.problems]
        return None, ""


def _variations(vary, vehicle, problems) -> tuple[Variation, ...]:
    from vdlab.sim.sweep import check_path

    if not isinstance(vary, dict):
        problems.append(Problem("vehicle.vary", f"expected a table of parameter = rule, got {vary!r}", vary))
        return ()
    if len(vary) > MAX_VARY:
        problems.append(Problem("vehicle.vary", f"{len(vary)} parameters vary, at most {MAX_VARY}"))
        return ()
    out = []
    for path, rule in vary.items():
        where = f"vehicle.vary.{path}"
        unit = "1"
        if vehicle is not None:
            try:
                unit = check_path(vehicle, path)
            except InputError as exc:
                problems += [Problem(where, p.message, p.value) for p in exc.problems]
                continue
        if not isinstance(rule, dict) or len(rule) != 1:
            problems.append(Problem(where, f"got {rule!r}, expected one rule: {{ relative = \"10 %\" }}, "
                                    "{ factor = [0.7, 1.3] }, { range = [low, high] } or { choices = [...] }", rule))
            continue
        (kind, spec), = rule.items()
        base = vehicle.get(path) if vehicle is not None else 1.0
        numeric = isinstance(base, (int, float)) and not isinstance(base, bool)
        if kind in ("relative", "factor", "range") and not numeric:
            problems.append(Problem(where, f"the vehicle's value is {base!r}: only 'choices' can vary it", kind))
            continue
        if kind == "relative":
            spread = _number(spec, where + ".relative", problems, "1", low=0.0, high=0.9)
            if spread is None:
                continue
            bad = _invalid_at(vehicle, [(path, base * (1 - spread)), (path, base * (1 + spread))],
                              f"{where}.relative")
            if bad:
                problems += bad
                continue
            out.append(Variation(path, kind, -spread, spread))
        elif kind in ("factor", "range"):
            if not isinstance(spec, list) or len(spec) != 2:
                problems.append(Problem(f"{where}.{kind}", f"got {spec!r}, expected [low, high]", spec))
                continue
            unit_here = "1" if kind == "factor" else unit
            low = _number(spec[0], f"{where}.{kind}[0]", problems, unit_here)
            high = _number(spec[1], f"{where}.{kind}[1]", problems, unit_here)
            if low is None or high is None:
                continue
            if not low < high or (kind == "factor" and low <= 0):
                problems.append(Problem(f"{where}.{kind}", f"got {spec!r}, expected low < high"
                                        + (" and low > 0" if kind == "factor" else ""), spec))
                continue
            ends = [low, high] if kind == "range" else [low * base, high * base]
            bad = _invalid_at(vehicle, [(path, x) for x in ends], f"{where}.{kind}")
            if bad:
                problems += bad
                continue
            out.append(Variation(path, kind, low, high))
        elif kind == "choices":
            if not isinstance(spec, list) or not spec or len(spec) > 50:
                problems.append(Problem(f"{where}.choices", f"got {spec!r}, expected a list of 1 to 50 values", spec))
                continue
            bad = _invalid_at(vehicle, {path: c for c in spec}.items(), f"{where}.choices")
            if bad:
                problems += bad
                continue
            out.append(Variation(path, kind, choices=tuple(spec)))
        else:
            problems.append(Problem(where, f"unknown rule {kind!r}{did_you_mean(kind, ('relative', 'factor', 'range', 'choices'))}"
                                    "; valid: relative, factor, range, choices", kind))
    return tuple(out)


def coupled_changes(vehicle, values: dict) -> dict:
    """``values`` with the parameters they set: the CG's two distances add up to the wheelbase, so a drawn one
    sets the other (unless both are drawn)."""
    changes = dict(values)
    general = vehicle.data.general
    for drawn, other in (("general.cg_to_front_axle", "general.cg_to_rear_axle"),
                         ("general.cg_to_rear_axle", "general.cg_to_front_axle")):
        if drawn in values and other not in values:
            wheelbase = float(values.get("general.wheelbase", general.wheelbase))
            changes[other] = wheelbase - float(values[drawn])
    return changes


def _invalid_at(vehicle, points, where) -> list[Problem]:
    """Problems of the vehicle with each (path, value) of ``points`` (a rule's ends, or its choices): a rule
    must give valid vehicles for every student, so it is checked where it reaches furthest."""
    if vehicle is None:
        return []
    out = []
    for path, value in points:
        try:
            vehicle.with_changes(coupled_changes(vehicle, {path: value}))
        except InputError as exc:
            shown = f"{value:g}" if isinstance(value, float) else repr(value)
            out += [Problem(where, f"at {path} = {shown} the vehicle is not valid: {p}", value) for p in exc.problems]
    return out


def _patterns(table, key, vehicle, problems, patterns=True) -> tuple[str, ...]:
    from vdlab.sim.sweep import _parameter_paths

    value = table.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        problems.append(Problem(f"inputs.{key}", f"got {value!r}, expected a list of parameter paths", value))
        return ()
    known = _parameter_paths()
    for i, pattern in enumerate(value):
        hits = fnmatch.filter(known, pattern) if patterns else ([pattern] if pattern in known else [])
        if not hits:
            problems.append(Problem(f"inputs.{key}[{i}]", f"{pattern!r} matches no parameter"
                                    f"{did_you_mean(pattern, known)}", pattern))
    return tuple(value)


def _tables(value, name: str, least: int, most: int, allowed, problems):
    """Each ``(where, table)`` of an array of tables ``[[name]]`` (``least`` to ``most`` of them), its unknown keys
    and its entries that are not tables put in ``problems``."""
    if not isinstance(value, list) or not least <= len(value) <= most:
        span = f"at most {most}" if least == 0 else f"{least} to {most}"
        problems.append(Problem(name, f"expected {span} [[{name}]] tables", None))
        return
    for i, item in enumerate(value):
        where = f"{name}[{i}]"
        if not isinstance(item, dict):
            problems.append(Problem(where, f"expected a table, got {item!r}", item))
            continue
        _unknown(item, allowed, where, problems)
        yield where, item


def _maneuvers(value, vehicle, problems) -> tuple[ManeuverSpec, ...]:
    from vdlab.maneuvers import get
    from vdlab.sim.sweep import resolve_values

    out, keys = [], set()
    for where, item in _tables(value, "maneuvers", 0, MAX_MANEUVERS, _MANEUVER_KEYS, problems):
        key, name = item.get("key"), item.get("name")
        values = item.get("values", {})
        if not isinstance(key, str) or not key.isidentifier() or key in keys:
            problems.append(Problem(f"{where}.key", f"got {key!r}, expected a new name of letters, digits and _ "
                                    "(the answers use sim.KEY.METRIC)", key))
            continue
        if not isinstance(values, dict):
            problems.append(Problem(f"{where}.values", f"expected a table, got {values!r}", values))
            continue
        try:
            get(str(name), **values)
        except InputError as exc:
            problems += [Problem(f"{where} ({name})", str(p), p.value) for p in exc.problems]
            continue
        except TypeError as exc:
            problems.append(Problem(f"{where}.values", str(exc), values))
            continue
        changes = item.get("changes", {})
        if not isinstance(changes, dict):
            problems.append(Problem(f"{where}.changes", f"expected a table of parameter = value, got {changes!r}",
                                    changes))
            continue
        bad = False
        for path, change in changes.items():
            try:
                if vehicle is not None:
                    resolve_values(vehicle, path, [change])
            except InputError as exc:
                problems += [Problem(f"{where}.changes.{path}", p.message, p.value) for p in exc.problems]
                bad = True
        if bad:
            continue
        keys.add(key)
        out.append(ManeuverSpec(key, name, dict(values), dict(changes)))
    return tuple(out)


def _tolerance(value, unit, where, problems) -> tuple[float, bool] | None:
    if value is None:
        problems.append(Problem(where, "missing (expected e.g. '2 %' or an absolute value in the question's unit)"))
        return None
    text = str(value).strip() if isinstance(value, (str, int, float)) and not isinstance(value, bool) else None
    if text is None:
        problems.append(Problem(where, f"got {value!r}, expected '2 %' or an absolute value", value))
        return None
    if text.endswith("%"):
        x = _number(text, where, problems, "1", low=0.0, high=1.0)
        return None if x is None else (x, True)
    try:
        quantity = to_quantity(text) if isinstance(value, str) else None
    except UnitError as exc:
        problems.append(Problem(where, str(exc), value))
        return None
    if quantity is not None and not quantity.unitless:
        x = _number(text, where, problems, unit or "1", low=0.0)
    else:
        x = _number(float(text), where, problems, "1", low=0.0)
    return None if x is None else (x, False)


def _questions(value, problems) -> tuple[Question, ...]:
    out, ids = [], set()
    for where, item in _tables(value, "questions", 1, MAX_QUESTIONS, _QUESTION_KEYS, problems):
        qid = item.get("id")
        if not isinstance(qid, str) or not SAFE_ID.match(qid) or qid in ids:
            problems.append(Problem(f"{where}.id", f"got {qid!r}, expected a new id of letters, digits, '.', '-', "
                                    "'_'", qid))
            continue
        ids.add(qid)
        where = f"questions.{qid}"
        kind = item.get("kind", "numeric")
        if kind not in KINDS:
            problems.append(Problem(f"{where}.kind", f"got {kind!r}, expected one of {', '.join(KINDS)}", kind))
            continue
        text = _text(item, "text", where, problems, required=True)
        points = item.get("points", 0.0 if kind == "text" else 1.0)
        if isinstance(points, bool) or not isinstance(points, (int, float)) or not 0 <= points <= 1000:
            problems.append(Problem(f"{where}.points", f"got {points!r}, expected a number from 0 to 1000", points))
            points = 1.0
        digits = _integer(item, "digits", where, problems, default=4, low=1, high=10)
        if kind == "text":
            for key in ("answer", "unit", "tolerance", "partial", "choices"):
                if key in item:
                    problems.append(Problem(f"{where}.{key}", "a text question is collected, not graded: it has no "
                                            f"{key}", item[key]))
            out.append(Question(qid, kind, text, float(points)))
            continue
        try:
            answer = parse_expression(item.get("answer"), f"{where}.answer")
        except InputError as exc:
            problems += exc.problems
            continue
        if kind == "choice":
            choices = item.get("choices")
            if not isinstance(choices, list) or len(choices) < 2 or not all(isinstance(c, str) and c for c in choices) \
                    or len(set(choices)) != len(choices):
                problems.append(Problem(f"{where}.choices", f"got {choices!r}, expected two or more different words",
                                        choices))
                continue
            for key in ("unit", "tolerance", "partial"):
                if key in item:
                    problems.append(Problem(f"{where}.{key}", f"a choice question has no {key}", item[key]))
            out.append(Question(qid, kind, text, float(points), answer, choices=tuple(choices), digits=digits))
            continue
        unit = item.get("unit", "1")
        if not isinstance(unit, str) or not _unit_ok(unit):
            problems.append(Problem(f"{where}.unit", f"got {unit!r}, expected a unit such as 'km/h' or '1'", unit))
            continue
        tol = _tolerance(item.get("tolerance"), unit, f"{where}.tolerance", problems)
        if tol is None:
            continue
        partial = []
        raw_partial = item.get("partial", [])
        if not isinstance(raw_partial, list):
            problems.append(Problem(f"{where}.partial", f"expected a list of {{ tolerance, credit }}, got "
                                    f"{raw_partial!r}", raw_partial))
            raw_partial = []
        for j, band in enumerate(raw_partial):
            at = f"{where}.partial[{j}]"
            if not isinstance(band, dict) or set(band) != {"tolerance", "credit"}:
                problems.append(Problem(at, f"got {band!r}, expected {{ tolerance = '5 %', credit = 0.5 }}", band))
                continue
            btol = _tolerance(band["tolerance"], unit, f"{at}.tolerance", problems)
            credit = _number(band["credit"], f"{at}.credit", problems, "1", low=0.0, high=1.0)
            if btol is not None and credit is not None:
                partial.append(Partial(btol[0], btol[1], credit))
        out.append(Question(qid, kind, text, float(points), answer, unit, tol[0], tol[1], tuple(partial),
                            digits=digits))
    return tuple(out)


def _unit_ok(unit: str) -> bool:
    if unit in ("1", ""):
        return True
    try:
        to_quantity(f"1 {unit}")
        return True
    except UnitError:
        return False


def _check_expressions(questions, maneuvers, vehicle, problems) -> None:
    """Every name an answer uses exists and its units fit the question; evaluated with 1 of each unit."""
    from vdlab.maneuvers import get
    from vdlab.sim.sweep import check_path

    tests = {m.key: get(m.name, **m.values) for m in maneuvers}
    test_units = {}
    for key, maneuver in tests.items():
        entry = getattr(maneuver, "entry", None)
        test_units[key] = {mt.name: mt.unit for mt in entry.metrics} if entry is not None else {}

    def unit_of_metric(key, metric):
        if key not in tests:
            raise InputError([Problem("sim", f"no maneuver with key {key!r}{did_you_mean(key, tests)}; the "
                                      f"assignment's maneuvers: {', '.join(tests) or 'none'}", key)])
        return metric_unit(metric, test_units[key])

    def parameter_unit(path):
        return check_path(vehicle, path)

    dry = DryContext(unit_of_metric, parameter_unit)
    for q in questions:
        if q.answer is None:
            continue
        problem = unit_problem(q.answer, dry, q.unit, q.kind == "choice", f"questions.{q.id}.answer")
        if problem is not None:
            problems.append(problem)
        elif q.kind == "choice":
            literal = q.answer.tree.body
            if hasattr(literal, "value") and isinstance(literal.value, str) and literal.value not in q.choices:
                problems.append(Problem(f"questions.{q.id}.answer", f"{literal.value!r} is not one of the choices "
                                        f"{', '.join(q.choices)}", literal.value))


# metric units that are not SI (and that pint would misread: g is its gram): the SI unit and the factor to it
SI_OF = {"deg/g": ("rad/(m/s^2)", 3.141592653589793 / 180.0 / 9.81), "deg": ("rad", 3.141592653589793 / 180.0)}


def metric_si(value: float, unit: str) -> float:
    """A metric's value in the SI unit :func:`metric_unit` gives."""
    return value * SI_OF.get(unit, (unit, 1.0))[1]


def metric_unit(metric: str, declared: dict) -> str:
    """The SI unit of a metric of a run (declared by the standard test, built in, or a channel statistic)."""
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.sweep import METRICS, STATISTICS, check_metric_name

    check_metric_name(metric, list(declared))
    if metric in declared:
        unit = declared[metric]
        return "1" if unit in ("bool", "") else SI_OF.get(unit, (unit, 1.0))[0]
    if metric in METRICS:
        return METRICS[metric][0]
    channel = metric.partition("_")[2]
    assert metric.partition("_")[0] in STATISTICS
    return next(c.unit for c in CHANNELS if c.name == channel)

