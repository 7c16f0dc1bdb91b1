"""How a vehicle parameter is declared, once.

A parameter is a pydantic field whose metadata carries its unit, its
description (with the course symbol, e.g. "Km"), its typical range and,
where honest, its default. The field type converts unit strings to SI at
validation time, so ``"30 kN/m"`` and ``30000`` give the same value. Every
other view of the parameters (TOML comments, ``vdlab show``, the app's
forms and help, the manual's tables) reads these declarations through
:func:`vdlab.params.schema.iter_parameters`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field
from pydantic_core import PydanticCustomError

from vdlab.units import UnitError, to_si, to_si_list

__all__ = ["Section", "quantity", "curve", "UNSET"]

UNSET: Any = ...  # marks a required parameter (no honest default)

# A value this many times beyond the typical range of its declaration is taken as a unit mistake (mm
# for m, g for kg), and it keeps every accepted vehicle inside the range where packing and the
# compiled model stay finite.
HARD_RANGE_FACTOR = 100.0


@dataclass(frozen=True)
class Bounds:
    """The accepted range of a parameter: the physical bounds of its declaration (``gt``, ``ge``,
    ``lt``, ``le``) and, inside them, the hard range derived from its typical range."""

    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    low: float | None = None  # hard range, inclusive
    high: float | None = None
    typical: tuple[float, float] | None = None
    derived: bool = False  # the hard range follows from the typical range (not declared)

    @classmethod
    def declare(cls, typical, gt=None, ge=None, lt=None, le=None, limits=None) -> "Bounds":
        """``limits`` (low, high) states the hard range; else it follows from ``typical`` and
        :data:`HARD_RANGE_FACTOR` (a declared ``ge`` keeps its bound: that value is meant to be valid)."""
        if limits is not None:
            low, high = limits
        elif typical is not None:
            t_low, t_high = typical
            span = max(abs(t_low), abs(t_high)) * HARD_RANGE_FACTOR
            low = t_low / HARD_RANGE_FACTOR if t_low > 0 else (-span if t_low < 0 else None)
            high = span
        else:
            low = high = None
        if ge is not None and limits is None:
            low = None  # a declared ge keeps its bound: that value is meant to be valid
        return cls(gt, ge, lt, le, low, high, tuple(typical) if typical else None,
                   derived=limits is None and typical is not None)

    def range(self) -> tuple[float | None, float | None]:
        """The smallest and largest accepted value (the open ends of ``gt``/``lt`` as their limits)."""
        lows = [b for b in (self.gt, self.ge, self.low) if b is not None]
        highs = [b for b in (self.lt, self.le, self.high) if b is not None]
        return (max(lows) if lows else None, min(highs) if highs else None)

    def problem(self, x: float, unit: str) -> str | None:
        """Why ``x`` is out of range, or None."""
        failed = None  # the first declared bound that x breaks (plain comparisons: this runs for every value)
        if self.gt is not None and not x > self.gt:
            failed = (self.gt, "greater than")
        elif self.ge is not None and not x >= self.ge:
            failed = (self.ge, "at least")
        elif self.lt is not None and not x < self.lt:
            failed = (self.lt, "less than")
        elif self.le is not None and not x <= self.le:
            failed = (self.le, "at most")
        if failed is None and (self.low is None or x >= self.low) and (self.high is None or x <= self.high):
            return None
        u = f" {unit}" if unit and unit != "1" else ""
        if failed is not None:
            return f"got {x:g}{u}, expected a value {failed[1]} {failed[0]:g}{u}"
        why = ""
        if self.derived:
            why = (f" ({HARD_RANGE_FACTOR:g} times beyond the typical {self.typical[0]:g} to "
                   f"{self.typical[1]:g}{u}: a unit mistake?)")
        if self.low is not None and x < self.low:
            return f"got {x:g}{u}, expected at least {self.low:g}{u}{why}"
        if self.high is not None and x > self.high:
            return f"got {x:g}{u}, expected at most {self.high:g}{u}{why}"
        return None


def _converter(unit: str, bounds: Bounds):
    def convert(value):
        try:
            number = to_si(value, unit)
        except UnitError as exc:
            raise PydanticCustomError("unit", str(exc)) from None
        problem = bounds.problem(number, unit)
        if problem:
            raise PydanticCustomError("bound", problem)
        return number

    return convert


def _curve_converter(unit: str, bounds: Bounds):
    def convert(value):
        try:
            numbers = to_si_list(value, unit)
        except UnitError as exc:
            raise PydanticCustomError("unit", str(exc)) from None
        for i, number in enumerate(numbers):
            problem = bounds.problem(number, unit)
            if problem:
                raise PydanticCustomError("bound", f"item {i}: {problem}")
        return numbers

    return convert


def _meta(unit, description, typical, symbol, bounds, extra):
    meta = {"unit": unit, "typical": list(typical) if typical else None, "symbol": symbol,
            "limits": list(bounds.range())}
    meta.update(extra)
    return meta


def _optional(convert):
    return lambda v: None if v is None else convert(v)  # noqa: E731


def quantity(unit: str, description: str, *, default: Any = UNSET, typical=None, symbol=None,
             gt=None, ge=None, lt=None, le=None, limits=None, optional: bool = False, **extra):
    """A scalar parameter in ``unit`` (SI); accepts numbers and unit strings.

    ``gt``/``ge``/``lt``/``le`` are its physical bounds; ``limits`` (low, high) its hard range
    where the typical range does not give one (see :class:`Bounds`).
    """
    bounds = Bounds.declare(typical, gt, ge, lt, le, limits)
    base = float | None if optional else float
    field = Field(default=default, description=description,
                  json_schema_extra=_meta(unit, description, typical, symbol, bounds, extra))
    convert = _converter(unit, bounds)
    return Annotated[base, BeforeValidator(_optional(convert) if optional else convert), field]


def curve(unit: str, description: str, *, default: Any = UNSET, typical=None, symbol=None,
          optional: bool = False, min_length: int = 1, limits=None, gt=None, ge=None, lt=None, le=None,
          **extra):
    """A table column in ``unit``: a list of numbers or unit strings, each inside ``limits``."""
    from annotated_types import MinLen

    bounds = Bounds.declare(typical, gt, ge, lt, le, limits)
    # the length applies to the table, not to None: an optional curve can be cleared again (with_changes, --set)
    table = Annotated[tuple[float, ...], MinLen(min_length)]
    base = table | None if optional else table
    field = Field(default=default, description=description,
                  json_schema_extra=_meta(unit, description, typical, symbol, bounds, {"curve": True, **extra}))
    convert = _curve_converter(unit, bounds)
    return Annotated[base, BeforeValidator(_optional(convert) if optional else convert), field]


class Section(BaseModel):
    """A group of parameters: frozen, unknown keys rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=False)


def choice(description: str, options: tuple[str, ...], *, default: Any = UNSET):
    """A parameter that takes one of a few words."""
    from typing import Literal

    field = Field(default=default, description=description,
                  json_schema_extra={"unit": None, "typical": None, "symbol": None, "options": list(options)})
    return Annotated[Literal[options], field]


def text(description: str, *, default: Any = UNSET, optional: bool = False):
    """A free-text (or path) parameter."""
    field = Field(default=default, description=description,
                  json_schema_extra={"unit": None, "typical": None, "symbol": None})
    return Annotated[str | None if optional else str, field]


def flag(description: str, *, default: Any = UNSET):
    """An on/off parameter."""
    field = Field(default=default, description=description,
                  json_schema_extra={"unit": None, "typical": None, "symbol": None})
    return Annotated[bool, field]


MAX_COEFFICIENT = 1e6  # |a coefficient| of an empirical tire model; the 1987 Pacejka set stays below 1.1e3


def numbers(description: str, *, count: int, default: Any = None):
    """A list of exactly ``count`` model coefficients (plain finite numbers, no unit)."""
    def convert(value):
        if value is None:
            return None
        if not isinstance(value, (list, tuple)):
            raise PydanticCustomError("unit", f"got {value!r}, expected a list of {count} numbers")
        if len(value) != count:
            raise PydanticCustomError("unit", f"got {len(value)} numbers, expected {count}")
        out = []
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, (int, float)):
                raise PydanticCustomError("unit", f"item {i}: got {item!r}, expected a number")
            try:
                x = float(item)
            except OverflowError:
                x = math.inf
            if not abs(x) <= MAX_COEFFICIENT:
                raise PydanticCustomError("bound", f"item {i}: got {item!r}, expected a finite number with "
                                          f"|value| <= {MAX_COEFFICIENT:g}")
            out.append(x)
        return tuple(out)

    field = Field(default=default, description=description,
                  json_schema_extra={"unit": None, "typical": None, "symbol": None, "coefficients": True,
                                     "count": count})
    return Annotated[tuple[float, ...] | None, BeforeValidator(convert), field]


def texts(description: str, *, default: Any = ()):
    field = Field(default=default, description=description,
                  json_schema_extra={"unit": None, "typical": None, "symbol": None})
    return Annotated[tuple[str, ...], field]
