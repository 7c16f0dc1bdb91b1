"""Open-loop input signals: functions of time evaluated in Python, vectorised.

Each signal is a frozen object holding SI floats with a ``value(t)`` method
(``t`` an array of times in s, the result an array in the channel's SI unit).
Signals add: ``Step(...) + Sine(...)`` is a :class:`Sum`.

A maneuver file describes a signal as a table with ``type = "sine"`` and the
keys declared in :data:`SIGNAL_TYPES`; :func:`signal_from_spec` reads such a
table, converting every value with its unit ("2.5 deg", "0.5 s", "0.7 Hz",
"30 %"). That one declaration drives parsing, the list of valid keys in
error messages and the documentation of each type.

Conventions, the same for every type: before its start and after its end a
signal holds the value it has there (a step holds ``from`` before and ``to``
after; a sine is at ``offset`` outside its window); a table is interpolated
linearly and held beyond its ends.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from vdlab import limits
from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.io.input_files import read_text
from vdlab.units import UnitError, to_si, to_si_list

__all__ = ["Signal", "Constant", "Step", "Ramp", "Sine", "Gust", "Table", "Sum", "SIGNAL_TYPES", "signal_from_spec",
           "as_signal", "suggest"]


class Signal:
    """Base of every signal: ``value(t)``, ``breakpoints()`` and ``+``."""

    def value(self, t) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def breakpoints(self) -> tuple[float, ...]:
        """The times [s] where the value or its slope may jump; between them the signal is smooth. A
        multistep integrator starts afresh there (:mod:`vdlab.sim.integrators`): its formula assumes slopes
        from one smooth piece."""
        return ()

    def __add__(self, other) -> "Sum":
        if not isinstance(other, Signal):
            return NotImplemented
        left = self.terms if isinstance(self, Sum) else (self,)
        right = other.terms if isinstance(other, Sum) else (other,)
        return Sum(left + right)


def _bad(field: str, message: str, value=None) -> InputError:
    return InputError([Problem(field, message, value)])


def _finite(field: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise _bad(field, f"got {value!r}, expected a number", value) from None
    if not math.isfinite(number):
        raise _bad(field, f"got {value!r}, expected a finite number", value)
    return number


@dataclass(frozen=True)
class Constant(Signal):
    """``value`` at every time."""

    value_: float

    def __post_init__(self):
        object.__setattr__(self, "value_", _finite("value", self.value_))

    def value(self, t) -> np.ndarray:
        return np.full(np.shape(t), self.value_, dtype=float)


@dataclass(frozen=True)
class Step(Signal):
    """``from_value`` before ``time``, ``to_value`` from ``time`` on (sharp)."""

    time: float
    to_value: float
    from_value: float = 0.0

    def __post_init__(self):
        for name in ("time", "to_value", "from_value"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))

    def value(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.where(t >= self.time, self.to_value, self.from_value)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.time,)


@dataclass(frozen=True)
class Ramp(Signal):
    """``from_value`` until ``start``, linear to ``to_value`` at ``end``, held after.

    Give ``end`` or ``rate`` (the slope's magnitude, channel unit per s), not both.
    """

    start: float
    to_value: float
    end: float | None = None
    rate: float | None = None
    from_value: float = 0.0

    def __post_init__(self):
        for name in ("start", "to_value", "from_value"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if (self.end is None) == (self.rate is None):
            raise _bad("end", "give either end or rate for a ramp (exactly one of them)")
        if self.rate is not None:
            rate = _finite("rate", self.rate)
            if rate <= 0:
                raise _bad("rate", f"got {rate:g}, expected a rate greater than 0 (its sign follows from and to)",
                           rate)
            object.__setattr__(self, "rate", rate)
            object.__setattr__(self, "end", self.start + abs(self.to_value - self.from_value) / rate)
        end = _finite("end", self.end)
        if end < self.start:
            raise _bad("end", f"got {end:g} s, expected an end at or after the start ({self.start:g} s)", end)
        object.__setattr__(self, "end", end)

    def value(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if self.end == self.start:
            return np.where(t >= self.start, self.to_value, self.from_value)
        return np.interp(t, [self.start, self.end], [self.from_value, self.to_value])

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.end)


@dataclass(frozen=True)
class Sine(Signal):
    """``offset + amplitude·sin(2π·frequency·(t − start) + phase)`` for start ≤ t < end, ``offset`` outside.

    ``end`` may be given as a number of ``cycles`` (end = start + cycles/frequency);
    with neither, the sine never ends.
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    start: float = 0.0
    end: float | None = None
    cycles: float | None = None
    offset: float = 0.0

    def __post_init__(self):
        for name in ("amplitude", "frequency", "phase", "start", "offset"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if self.frequency <= 0:
            raise _bad("frequency", f"got {self.frequency:g} Hz, expected a frequency greater than 0",
                       self.frequency)
        if self.cycles is not None and self.end is not None:
            raise _bad("cycles", "give either cycles or end for a sine, not both")
        if self.cycles is not None:
            cycles = _finite("cycles", self.cycles)
            if cycles <= 0:
                raise _bad("cycles", f"got {cycles:g}, expected a number of cycles greater than 0", cycles)
            object.__setattr__(self, "cycles", cycles)
            object.__setattr__(self, "end", self.start + cycles / self.frequency)
        if self.end is not None:
            end = _finite("end", self.end)
            if end <= self.start:
                raise _bad("end", f"got {end:g} s, expected an end after the start ({self.start:g} s)", end)
            object.__setattr__(self, "end", end)

    def value(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        wave = self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency * (t - self.start) + self.phase)
        inside = t >= self.start
        if self.end is not None:
            inside &= t < self.end
        return np.where(inside, wave, self.offset)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start,) if self.end is None else (self.start, self.end)


@dataclass(frozen=True)
class Table(Signal):
    """Linear interpolation of ``values`` at ``times`` (strictly increasing), held beyond the ends."""

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self):
        times = tuple(_finite(f"times[{i}]", v) for i, v in enumerate(self.times))
        values = tuple(_finite(f"values[{i}]", v) for i, v in enumerate(self.values))
        if len(times) < 1:
            raise _bad("times", "a table needs at least one point")
        if len(times) != len(values):
            raise _bad("values", f"{len(values)} values for {len(times)} times: give one value per time")
        if any(b <= a for a, b in zip(times, times[1:])):
            raise _bad("times", f"times must be strictly increasing, got {list(times)}", list(times))
        if times[0] < 0.0:  # a run starts at t = 0
            raise _bad("times[0]", f"got {times[0]:g} s, expected a time of 0 s or later (a run starts at t = 0)",
                       times[0])
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    def value(self, t) -> np.ndarray:
        return np.interp(np.asarray(t, dtype=float), self.times, self.values)

    def breakpoints(self) -> tuple[float, ...]:
        return self.times  # the corners of the polyline


@dataclass(frozen=True)
class Gust(Signal):
    """A 1-cosine gust: ``offset + amplitude·½(1 − cos(2π (t − start)/duration))`` for
    start ≤ t ≤ start + duration, ``offset`` outside.

    The discrete gust shape of the gust-load rules (EASA CS-25.341, "1-cos" gust) and of crosswind
    studies on road vehicles: it rises smoothly from ``offset`` to ``offset + amplitude`` at mid-time and
    falls back, with no step in value or slope.
    """

    amplitude: float
    duration: float
    start: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        for name in ("amplitude", "duration", "start", "offset"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if self.duration <= 0:
            raise _bad("duration", f"got {self.duration:g} s, expected a gust duration greater than 0 s",
                       self.duration)

    def value(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        tau = (t - self.start) / self.duration
        gust = self.offset + self.amplitude * 0.5 * (1.0 - np.cos(2.0 * np.pi * tau))  # 1-cos gust
        return np.where((tau >= 0.0) & (tau <= 1.0), gust, self.offset)

    # no breakpoints: the 1-cos shape meets the offset with zero slope at both ends (only its curvature jumps)


@dataclass(frozen=True)
class Sum(Signal):
    """The sum of several signals."""

    terms: tuple[Signal, ...]

    def value(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        total = np.zeros(t.shape)
        for term in self.terms:
            total = total + term.value(t)
        return total

    def breakpoints(self) -> tuple[float, ...]:
        return tuple(sorted({b for term in self.terms for b in term.breakpoints()}))


# -- the declaration of each signal type in a maneuver file --------------------

# A key's kind gives its unit: "value" = the channel's unit, "rate" = the
# channel's unit per second, the others a fixed unit.
_KIND_UNIT = {"time": "s", "frequency": "Hz", "angle": "rad", "number": "1"}


@dataclass(frozen=True)
class Key:
    """One key of a signal table: its name in the file, its argument, its kind, whether required."""

    name: str
    argument: str
    kind: str  # value, rate, time, frequency, angle, number, values, times, file
    required: bool = False
    doc: str = ""


@dataclass(frozen=True)
class SignalType:
    cls: type
    keys: tuple[Key, ...]
    doc: str


SIGNAL_TYPES: dict[str, SignalType] = {
    "constant": SignalType(Constant, (Key("value", "value_", "value", True, "the value"),), "a constant value"),
    "step": SignalType(Step, (
        Key("time", "time", "time", True, "time of the step"),
        Key("from", "from_value", "value", False, "value before the step (default 0)"),
        Key("to", "to_value", "value", True, "value from the step on"),
    ), "a sharp step"),
    "ramp": SignalType(Ramp, (
        Key("start", "start", "time", True, "start of the ramp"),
        Key("end", "end", "time", False, "end of the ramp (or give rate)"),
        Key("rate", "rate", "rate", False, "slope, channel unit per second (or give end)"),
        Key("from", "from_value", "value", False, "value before the ramp (default 0)"),
        Key("to", "to_value", "value", True, "value at and after the end"),
    ), "a linear ramp between two held values"),
    "sine": SignalType(Sine, (
        Key("amplitude", "amplitude", "value", True, "amplitude"),
        Key("frequency", "frequency", "frequency", True, "frequency"),
        Key("phase", "phase", "angle", False, "phase at the start (default 0)"),
        Key("start", "start", "time", False, "start time (default 0)"),
        Key("cycles", "cycles", "number", False, "number of periods (or give end)"),
        Key("end", "end", "time", False, "end time (default: never ends)"),
        Key("offset", "offset", "value", False, "value outside the window and mean inside (default 0)"),
    ), "a sine wave in a time window"),
    "gust": SignalType(Gust, (
        Key("amplitude", "amplitude", "value", True, "peak above the offset, at mid-time"),
        Key("duration", "duration", "time", True, "duration of the gust"),
        Key("start", "start", "time", False, "start time (default 0)"),
        Key("offset", "offset", "value", False, "value outside the gust (default 0)"),
    ), "a 1-cosine gust, smooth rise and fall"),
    "table": SignalType(Table, (
        Key("times", "times", "times", False, "times, strictly increasing"),
        Key("values", "values", "values", False, "a value per time"),
        Key("file", "file", "file", False, "CSV file of two columns, time and value (instead of times/values)"),
    ), "linear interpolation of a table, held beyond its ends"),
    "sum": SignalType(Sum, (Key("terms", "terms", "terms", True, "a list of signal tables"),),
                      "the sum of several signals"),
}


def suggest(word: str, valid) -> str:
    """' (did you mean 'x'?)' and the list of valid names, for an error message."""
    valid = list(valid)
    return f"{did_you_mean(word, valid)}; valid names: {', '.join(valid)}"


def _convert(value, unit: str, path: str) -> float:
    try:
        return to_si(value, unit)  # a fraction ("1") accepts plain numbers and percentages, not angles
    except UnitError as exc:
        raise InputError([Problem(path, str(exc), value)]) from None


def signal_from_spec(spec: Mapping[str, Any], unit: str, path: str, base_dir: Path | None = None) -> Signal:
    """A signal from a maneuver-file table (``{"type": "sine", "amplitude": "2 deg", ...}``).

    ``unit`` is the SI unit of the channel the signal drives; ``path`` the
    table's name in error messages (``steering_wheel``, ``steering_wheel.terms[1]``).
    """
    if not isinstance(spec, Mapping):
        raise InputError([Problem(path, f"got {spec!r}, expected a table with a 'type' key", spec)])
    kind = spec.get("type")
    if kind is None:
        raise InputError([Problem(f"{path}.type", "missing: the signal type" + suggest("", SIGNAL_TYPES))])
    if not isinstance(kind, str) or kind not in SIGNAL_TYPES:
        shown = repr(kind) if len(repr(kind)) <= 60 else repr(kind)[:57] + "..."
        raise InputError([Problem(f"{path}.type", f"unknown signal type {shown}" + suggest(str(kind)[:40], SIGNAL_TYPES),
                                  kind)])
    declared = SIGNAL_TYPES[kind]
    names = [k.name for k in declared.keys]
    problems = []
    for key in spec:
        if key != "type" and key not in names:
            problems.append(Problem(f"{path}.{key}", f"unknown key {key!r} for a {kind} signal" + suggest(key, names),
                                    spec[key]))
    for key in declared.keys:
        if key.required and key.name not in spec:
            problems.append(Problem(f"{path}.{key.name}", f"missing: {key.doc}"))
    if problems:
        raise InputError(problems)
    args: dict[str, Any] = {}
    for key in declared.keys:
        if key.name in spec:
            args[key.argument] = _read_key(key, spec[key.name], unit, f"{path}.{key.name}", base_dir)
    if kind == "table":
        args = _table_args(args, unit, path, base_dir)
    try:
        return declared.cls(**args)
    except InputError as exc:
        names_by_arg = {k.argument: k.name for k in declared.keys}
        raise InputError([Problem(f"{path}.{names_by_arg.get(p.path.split('[')[0], p.path)}"
                                  f"{p.path[len(p.path.split('[')[0]):]}", p.message, p.value)
                          for p in exc.problems]) from None


def _read_key(key: Key, raw, unit: str, path: str, base_dir):
    if key.kind == "value":
        return _convert(raw, unit, path)
    if key.kind == "rate":
        return _convert(raw, "1/s" if unit == "1" else f"{unit}/s", path)
    if key.kind in _KIND_UNIT:
        return _convert(raw, _KIND_UNIT[key.kind], path)
    if key.kind in ("times", "values"):
        return _read_list(raw, "s" if key.kind == "times" else unit, path)
    if key.kind == "file":
        if not isinstance(raw, str):
            raise InputError([Problem(path, f"got {raw!r}, expected the path of a CSV file", raw)])
        return raw
    if key.kind == "terms":
        if not isinstance(raw, (list, tuple)) or not raw:
            raise InputError([Problem(path, f"got {raw!r}, expected a list of signal tables", raw)])
        return tuple(signal_from_spec(term, unit, f"{path}[{i}]", base_dir) for i, term in enumerate(raw))
    raise AssertionError(key.kind)  # pragma: no cover


def _read_list(raw, unit: str, path: str) -> tuple[float, ...]:
    """A list of numbers, or one string with a unit at the end ("0, 1, 2 s"), in SI."""
    try:
        return to_si_list(raw, unit)
    except UnitError as exc:
        raise InputError([Problem(path, str(exc), raw)]) from None


def _table_args(args: dict, unit: str, path: str, base_dir) -> dict:
    has_file = "file" in args
    has_inline = "times" in args or "values" in args
    if has_file == has_inline:
        raise InputError([Problem(path, "a table signal needs either times and values, or file (not both)")])
    if has_inline:
        missing = [k for k in ("times", "values") if k not in args]
        if missing:
            raise InputError([Problem(f"{path}.{missing[0]}", "missing: give both times and values")])
        return args
    file = Path(args["file"])
    if base_dir is not None and not file.is_absolute():
        file = Path(base_dir) / file
    times, values = read_table_csv(file, unit, f"{path}.file")
    return {"times": times, "values": values}


def read_table_csv(file: Path, unit: str, path: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read a two-column CSV (time, value). An optional header row may give units in brackets:
    ``time [s], steering [deg]``; without a header, the numbers are SI."""
    text = read_text(file, f"table file {str(file)[:200]!r}", limits.MAX_TABLE_FILE_BYTES, where=path)
    rows = [r for r in csv.reader(text.splitlines()) if r and any(c.strip() for c in r)]
    units = ("s", unit)
    if rows and not _numeric(rows[0][0]):
        header = rows.pop(0)
        found = [re.search(r"[\[(]([^\])]+)[\])]", cell) for cell in header[:2]]
        units = tuple(m.group(1).strip() if m else default for m, default in zip(found, units))
    times, values = [], []
    for n, row in enumerate(rows, start=1):
        if len(row) < 2:
            raise InputError([Problem(path, f"{file}: row {n} has {len(row)} column(s), expected two "
                                      "(time, value)", row)])
        times.append(_convert(f"{row[0].strip()} {units[0]}", "s", f"{path} row {n}"))
        values.append(_convert(f"{row[1].strip()} {units[1]}" if units[1] != unit else row[1].strip(), unit,
                               f"{path} row {n}"))
    if not times:
        raise InputError([Problem(path, f"{file}: no data rows")])
    return tuple(times), tuple(values)


def _numeric(cell: str) -> bool:
    try:
        float(cell)
        return True
    except ValueError:
        return False


def as_signal(value, unit: str, path: str, base_dir: Path | None = None) -> Signal:
    """A signal from what the Python API accepts: a Signal, a number or unit string (a constant),
    or a dict in the maneuver-file layout."""
    if isinstance(value, Signal):
        return value
    if isinstance(value, Mapping):
        return signal_from_spec(value, unit, path, base_dir)
    if isinstance(value, (int, float, str)) and not isinstance(value, bool):
        return Constant(_convert(value, unit, path))
    raise InputError([Problem(path, f"got {value!r} ({type(value).__name__}), expected a signal, a number, "
                              "a string with a unit or a table such as {'type': 'sine', ...}", value)])
