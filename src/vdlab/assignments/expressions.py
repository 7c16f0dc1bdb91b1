"""Answer expressions: small formulas over theory, simulation metrics and vehicle parameters, with units.

An assignment's answer is a text such as ``"theory.max_speed"``,
``"theory.stopping_distance(speed='100 km/h', friction=0.8)"``,
``"sim.circle.understeer_gradient"`` or
``"vehicle.general.mass * 9.81 * theory.gradeability"``. It is parsed with
Python's own parser into a tree and evaluated by walking that tree, never by
``eval``: only numbers, quantity strings (``'10 km/h'``), the four operations
and powers, a few functions (:data:`FUNCTIONS`) and three kinds of names are
allowed:

``theory.NAME`` or ``theory.NAME(arg=value, ...)``
    a quantity of :data:`vdlab.assignments.quantities.THEORY`;
``sim.KEY.METRIC``
    a metric of the assignment's maneuver ``KEY`` (a metric the standard test
    declares, a built-in such as ``max_ay``, or ``max_``/``min_``/``mean_``/
    ``final_`` + a channel name);
``vehicle.PATH``
    a parameter of the student's vehicle (``vehicle.suspension.front.spring_rate``).

Every value carries its unit (pint quantities), so ``theory.max_speed +
vehicle.general.mass`` is refused when the assignment is read, and the result
converts to the question's unit. A choice question's answer is a theory
choice (``theory.first_locking_axle(friction=0.8)``) or a word in quotes.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass, field
from typing import Any, Callable

from vdlab.assignments.quantities import CHOICE, TEXT, THEORY
from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.units import UnitError, magnitude_in, registry, to_quantity

__all__ = ["Expression", "parse_expression", "Context", "FUNCTIONS", "MAX_EXPRESSION_CHARS"]

MAX_EXPRESSION_CHARS = 400
MAX_DEPTH = 24  # nesting of the tree: a formula deeper than this is not an answer
ROOTS = ("theory", "sim", "vehicle")


def _q(value, unit="1"):
    ureg = registry()
    return ureg.Quantity(value, ureg.dimensionless if unit in ("1", "") else ureg.parse_units(unit))


def _angle_fn(fn):
    return lambda x: _q(fn(magnitude_in(x, "rad")))


FUNCTIONS: dict[str, Callable] = {
    "sqrt": lambda x: x ** 0.5,
    "abs": abs,
    "min": min,
    "max": max,
    "sin": _angle_fn(math.sin),
    "cos": _angle_fn(math.cos),
    "tan": _angle_fn(math.tan),
    "atan": lambda x: _q(math.atan(magnitude_in(x, "1")), "rad"),
    "hypot": lambda x, y: (x ** 2 + y ** 2) ** 0.5,
}
CONSTANTS = {"pi": lambda: _q(math.pi), "g": lambda: _q(9.81, "m/s^2")}


@dataclass(frozen=True)
class Reference:
    """One name an expression uses: ``("theory", name)``, ``("sim", key, metric)`` or ``("vehicle", path)``."""

    kind: str
    parts: tuple[str, ...]


@dataclass(frozen=True)
class Expression:
    """A parsed answer expression: its text, its tree and the names it uses."""

    text: str
    tree: ast.Expression = field(repr=False, compare=False)
    references: tuple[Reference, ...] = ()

    @property
    def sim_keys(self) -> set[str]:
        return {r.parts[0] for r in self.references if r.kind == "sim"}


class Context:
    """What an expression's names mean: override the three lookups (values as pint quantities or words)."""

    def theory(self, name: str, args: dict) -> Any:
        raise NotImplementedError

    def sim(self, key: str, metric: str) -> Any:
        raise NotImplementedError

    def vehicle(self, path: str) -> Any:
        raise NotImplementedError


def _fail(where: str, text: str, message: str) -> InputError:
    return InputError([Problem(where, f"{text!r}: {message}", text)])


def _dotted(node) -> list[str] | None:
    """``a.b.c`` as ['a', 'b', 'c'], or None when the node is not a plain dotted name."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return [node.id, *reversed(parts)]
    return None


_OPERATORS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
              ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a ** b}


def parse_expression(text: str, where: str = "answer") -> Expression:
    """Parse and check the form of an answer expression (names and calls, not yet their values)."""
    if not isinstance(text, str) or not text.strip():
        raise InputError([Problem(where, f"got {text!r}, expected an expression such as 'theory.max_speed'", text)])
    if len(text) > MAX_EXPRESSION_CHARS:
        raise _fail(where, text[:40] + "…", f"is {len(text)} characters long, at most {MAX_EXPRESSION_CHARS}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError) as exc:
        raise _fail(where, text, f"is not a formula ({exc.msg if isinstance(exc, SyntaxError) else exc})") from None
    refs: list[Reference] = []
    _check(tree.body, text, where, refs, 0)
    return Expression(text.strip(), tree, tuple(dict.fromkeys(refs)))


def _check(node, text, where, refs, depth) -> None:
    if depth > MAX_DEPTH:
        raise _fail(where, text, f"nests deeper than {MAX_DEPTH} levels")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float, str)):
            raise _fail(where, text, f"{node.value!r} is not a number or a quantity in quotes")
        if isinstance(node.value, int) and abs(node.value) > 10 ** 15:
            raise _fail(where, text, f"the number {node.value} is too large")
        return
    if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
        _check(node.left, text, where, refs, depth + 1)
        _check(node.right, text, where, refs, depth + 1)
        return
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        _check(node.operand, text, where, refs, depth + 1)
        return
    if isinstance(node, ast.Name):
        if node.id not in CONSTANTS:
            raise _fail(where, text, f"unknown name {node.id!r}{did_you_mean(node.id, [*CONSTANTS, *ROOTS])}; "
                        "names start with theory., sim. or vehicle.")
        return
    if isinstance(node, ast.Attribute):
        refs.append(_reference(node, text, where))
        return
    if isinstance(node, ast.Call):
        if isinstance(node.func, ast.Name):
            if node.func.id not in FUNCTIONS:
                raise _fail(where, text, f"unknown function {node.func.id!r}{did_you_mean(node.func.id, FUNCTIONS)}"
                            f"; functions: {', '.join(FUNCTIONS)}")
            if node.keywords:
                raise _fail(where, text, f"{node.func.id}() takes its arguments by position")
            for arg in node.args:
                _check(arg, text, where, refs, depth + 1)
            return
        ref = _reference(node.func, text, where)
        if ref.kind != "theory":
            raise _fail(where, text, "only theory quantities are called with arguments")
        if node.args:
            raise _fail(where, text, "theory quantities take named arguments only, e.g. "
                        "theory.skid_speed(radius='50 m')")
        quantity = THEORY[ref.parts[0]]
        allowed = {a.name for a in quantity.args}
        for kw in node.keywords:
            if kw.arg is None or kw.arg not in allowed:
                name = kw.arg or "**"
                raise _fail(where, text, f"theory.{quantity.name} has no argument {name!r}"
                            f"{did_you_mean(name, allowed)}; it takes {quantity.signature()}")
            _check(kw.value, text, where, refs, depth + 1)
        missing = [a.name for a in quantity.args if a.default is None and a.name not in
                   {kw.arg for kw in node.keywords}]
        if missing:
            raise _fail(where, text, f"theory.{quantity.name} needs {', '.join(missing)}: {quantity.signature()}")
        refs.append(ref)
        return
    raise _fail(where, text, f"{type(node).__name__} is not allowed: use numbers, quantities in quotes, "
                "+ - * / **, functions and theory./sim./vehicle. names")


def _reference(node, text, where) -> Reference:
    parts = _dotted(node)
    if parts is None or parts[0] not in ROOTS:
        raise _fail(where, text, "names start with theory., sim. or vehicle.")
    root, rest = parts[0], parts[1:]
    if root == "theory":
        if len(rest) != 1:
            raise _fail(where, text, "a theory quantity is theory.NAME")
        if rest[0] not in THEORY:
            raise _fail(where, text, f"unknown theory quantity {rest[0]!r}{did_you_mean(rest[0], THEORY)}; "
                        "`vdlab assignment quantities` lists them")
        return Reference("theory", (rest[0],))
    if root == "sim":
        if len(rest) != 2:
            raise _fail(where, text, "a simulation metric is sim.KEY.METRIC (KEY: a maneuver of the assignment)")
        return Reference("sim", tuple(rest))
    if not rest:
        raise _fail(where, text, "a vehicle parameter is vehicle.GROUP.NAME, e.g. vehicle.general.mass")
    return Reference("vehicle", (".".join(rest),))


def evaluate(expr: Expression, context: Context, where: str = "answer"):
    """The value of ``expr``: a pint quantity, or a word for a choice. InputError for a value that fails
    (a unit mismatch, a division by zero, a calculator's own error), naming the expression."""
    try:
        return _eval(expr.tree.body, context)
    except InputError as exc:
        raise InputError([Problem(where, f"{expr.text!r}: {p}", p.value) for p in exc.problems]) from None
    except UnitError as exc:
        raise _fail(where, expr.text, str(exc)) from None
    except Exception as exc:  # pint's DimensionalityError, ZeroDivisionError, OverflowError, ...
        import pint

        if isinstance(exc, pint.errors.DimensionalityError):
            raise _fail(where, expr.text, f"its units do not match ({exc.units1} and {exc.units2})") from None
        if isinstance(exc, (ArithmeticError, ValueError, TypeError)):
            raise _fail(where, expr.text, f"cannot be computed ({type(exc).__name__}: {exc})") from None
        raise


def _eval(node, ctx: Context):
    if isinstance(node, ast.Constant):
        if isinstance(node.value, str):
            return node.value  # a word, or a quantity for the operation that reads it
        return _q(float(node.value))
    if isinstance(node, ast.BinOp):
        left, right = _number(_eval(node.left, ctx)), _number(_eval(node.right, ctx))
        if isinstance(node.op, ast.Pow):
            exponent = magnitude_in(right, "1")
            if abs(exponent) > 16:
                raise ValueError(f"an exponent of {exponent:g} is beyond any formula of the course")
            right = exponent
        value = _OPERATORS[type(node.op)](left, right)
        if not math.isfinite(float(value.magnitude)):
            raise ArithmeticError("the result is not finite")
        return value
    if isinstance(node, ast.UnaryOp):
        value = _number(_eval(node.operand, ctx))
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.Name):
        return CONSTANTS[node.id]()
    if isinstance(node, ast.Attribute):
        return _lookup(_dotted(node), ctx, {})
    if isinstance(node, ast.Call):
        if isinstance(node.func, ast.Name):
            return FUNCTIONS[node.func.id](*[_number(_eval(a, ctx)) for a in node.args])
        parts = _dotted(node.func)
        quantity = THEORY[parts[1]]
        units = {a.name: a.unit for a in quantity.args}
        args = {}
        for kw in node.keywords:
            value = _eval(kw.value, ctx)
            if units[kw.arg] == TEXT:
                if not isinstance(value, str):
                    raise InputError([Problem(kw.arg, f"expected a word in quotes, got {value!r}", value)])
                args[kw.arg] = value
            else:
                try:
                    args[kw.arg] = magnitude_in(_number(value), units[kw.arg]) if not _bare(value) else \
                        float(value.magnitude)
                except UnitError as exc:
                    raise InputError([Problem(kw.arg, str(exc), str(value))]) from None
        return _lookup(parts, ctx, args)
    raise TypeError(f"cannot evaluate {type(node).__name__}")


def _bare(value) -> bool:
    """A plain number given to an argument (no unit at all, not even %): taken in the argument's SI unit."""
    return not isinstance(value, str) and value.units == registry().dimensionless


def _number(value):
    if isinstance(value, str):
        try:
            return to_quantity(value)
        except UnitError as exc:
            raise InputError([Problem("quantity", str(exc), value)]) from None
    return value


def _lookup(parts, ctx: Context, args: dict):
    root = parts[0]
    if root == "theory":
        return ctx.theory(parts[1], args)
    if root == "sim":
        return ctx.sim(parts[1], parts[2])
    return ctx.vehicle(".".join(parts[1:]))


class DryContext(Context):
    """Every name as 1 of its unit (a choice as a word): checks an expression's units without running
    anything."""

    def __init__(self, metric_unit: Callable[[str, str], str], parameter_unit: Callable[[str], str]):
        self.metric_unit, self.parameter_unit = metric_unit, parameter_unit

    def theory(self, name, args):
        quantity = THEORY[name]
        return "choice" if quantity.unit == CHOICE else _q(1.0, quantity.unit)

    def sim(self, key, metric):
        return _q(1.0, self.metric_unit(key, metric))

    def vehicle(self, path):
        return _q(1.0, self.parameter_unit(path))


def unit_problem(expr: Expression, context: DryContext, unit: str, choice: bool, where: str) -> Problem | None:
    """Why ``expr`` cannot answer a question in ``unit`` (or a choice), or None."""
    try:
        value = evaluate(expr, context, where)
    except InputError as exc:
        return exc.problems[0]
    if choice:
        return None if isinstance(value, str) else Problem(where, f"{expr.text!r} gives a number, but the question "
                                                           "is a choice", expr.text)
    if isinstance(value, str):
        try:
            value = to_quantity(value)
        except UnitError:
            return Problem(where, f"{expr.text!r} gives the word {value!r}, but the question asks for a number",
                           expr.text)
    try:
        magnitude_in(value, unit)
    except UnitError as exc:
        return Problem(where, f"{expr.text!r}: {exc} (the question's unit)", expr.text)
    return None


def magnitude(value, unit: str) -> float:
    """A number answer in the question's ``unit``."""
    if isinstance(value, str):
        value = to_quantity(value)
    return magnitude_in(value, unit)

