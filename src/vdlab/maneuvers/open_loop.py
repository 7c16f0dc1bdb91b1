"""Open-loop maneuvers: each driver input as a signal of time.

A maneuver file is TOML with a ``[maneuver]`` table (name, description,
duration, initial speed, initial gear) and one table per input channel::

    [maneuver]
    name = "sine_steer_80"
    duration = "10 s"
    initial_speed = "80 km/h"

    [steering_wheel]
    type = "sine"
    amplitude = "30 deg"
    frequency = "0.5 Hz"
    start = "1 s"
    cycles = 1

The channels, their units and defaults are declared once in
:data:`INPUT_CHANNELS`; :func:`to_inputs` samples every signal onto the
uniform grid of the compiled loop's input table (:mod:`vdlab.sim.inputs`).
"""

from __future__ import annotations

import copy
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from vdlab.errors import InputError, Problem
from vdlab.io.input_files import parse_toml, read_text
from vdlab.maneuvers.signals import Constant, Signal, as_signal, signal_from_spec, suggest
from vdlab.sim import inputs as layout
from vdlab.units import UnitError, to_si

__all__ = ["OpenLoop", "InputChannel", "INPUT_CHANNELS", "MANEUVER_KEYS", "load_maneuver", "loads_maneuver",
           "maneuver_from_dict", "to_inputs"]


@dataclass(frozen=True)
class InputChannel:
    """One driver input: its table name in a file, its row in the input table, unit, default and limits."""

    name: str
    index: int
    unit: str
    default: float | None  # None: the initial gear
    low: float | None
    high: float | None
    description: str


INPUT_CHANNELS: tuple[InputChannel, ...] = (
    InputChannel("steering_wheel", layout.IN_STEERING_WHEEL, "rad", 0.0, None, None,
                 "steering-wheel angle, positive for a left turn"),
    InputChannel("throttle", layout.IN_THROTTLE, "1", 0.0, 0.0, 1.0, "accelerator pedal, 0..1"),
    InputChannel("brake", layout.IN_BRAKE, "1", 0.0, 0.0, 1.0, "brake pedal, 0..1 (1 = full braking torque)"),
    InputChannel("clutch", layout.IN_CLUTCH, "1", 0.0, 0.0, 1.0, "clutch pedal, 0 = engaged, 1 = open"),
    InputChannel("gear", layout.IN_GEAR, "1", None, None, None,
                 "selected gear, 0 neutral, -1 reverse (rounded to an integer; default: the initial gear)"),
    InputChannel("road_friction", layout.IN_ROAD_FRICTION, "1", 1.0, 0.0, None,
                 "road friction scale for all wheels (1 = the tires' own friction)"),
    InputChannel("wind_speed", layout.IN_WIND_SPEED, "m/s", 0.0, 0.0, None,
                 "wind speed over ground (0 = still air)"),
    InputChannel("wind_direction", layout.IN_WIND_DIRECTION, "rad", 0.0, None, None,
                 "direction the wind blows to, earth axes from X towards Y (ISO 8855; -90 deg: from the left "
                 "of a car heading along X)"),
    InputChannel("steering_torque", layout.IN_STEERING_TORQUE, "N*m", 0.0, None, None,
                 "driver's torque on the steering wheel, positive turning left: given, the maneuver steers by "
                 "torque (the steering wheel is free; 0 N*m lets it return on its own) and gives no "
                 "steering_wheel angle"),
)
_BY_NAME = {c.name: c for c in INPUT_CHANNELS}

# Keys of the [maneuver] table: name -> (unit or type, description).
MANEUVER_KEYS: dict[str, tuple[str, str]] = {
    "name": ("text", "short name, used for the output folder"),
    "description": ("text", "one line saying what the maneuver does"),
    "duration": ("s", "simulated time"),
    "initial_speed": ("m/s", "speed at t = 0 (static equilibrium, straight ahead)"),
    "initial_gear": ("gear", "gear at t = 0 (default: chosen from the initial speed)"),
}


@dataclass(frozen=True)
class OpenLoop:
    """An open-loop maneuver: one signal per driver input (SI), plus the execution defaults.

    Inputs may be given as signals, numbers or unit strings (constants) or
    dicts in the file layout (``{"type": "sine", "amplitude": "2 deg", ...}``);
    ``duration`` and ``initial_speed`` accept unit strings. An input left out
    takes its default (:data:`INPUT_CHANNELS`); the gear defaults to the
    initial gear.
    """

    steering_wheel: Signal | None = None
    throttle: Signal | None = None
    brake: Signal | None = None
    clutch: Signal | None = None
    gear: Signal | None = None
    road_friction: Signal | None = None
    wind_speed: Signal | None = None
    wind_direction: Signal | None = None
    steering_torque: Signal | None = None
    duration: float | None = None
    initial_speed: float = 0.0
    initial_gear: int | None = None
    name: str = "open_loop"
    description: str = ""
    source: str = field(default="<python>", compare=False)
    kind = "open_loop"

    def __post_init__(self):
        problems = []
        for channel in INPUT_CHANNELS:
            value = getattr(self, channel.name)
            if value is not None:
                try:
                    object.__setattr__(self, channel.name, as_signal(value, channel.unit, channel.name))
                except InputError as exc:
                    problems += exc.problems
        if self.steering_torque is not None and self.steering_wheel is not None:
            problems.append(Problem("steering_torque", "got both a steering_wheel angle and a steering_torque, "
                                    "expected one of them: a maneuver steers by angle or by torque"))
        for key, unit in (("duration", "s"), ("initial_speed", "m/s")):
            value = getattr(self, key)
            if value is None:
                continue
            try:
                number = to_si(value, unit)
            except UnitError as exc:
                problems.append(Problem(key, str(exc), value))
                continue
            low_ok = number > 0 if key == "duration" else number >= 0
            if not low_ok:
                word = "greater than 0 s" if key == "duration" else "at least 0 m/s"
                problems.append(Problem(key, f"got {number:g}, expected a value {word}", value))
            object.__setattr__(self, key, number)
        if self.initial_gear is not None:
            gear = self.initial_gear
            if isinstance(gear, bool) or not isinstance(gear, (int, float)) or gear != int(gear):
                problems.append(Problem("initial_gear", f"got {gear!r}, expected an integer gear (0 neutral, "
                                        "-1 reverse)", gear))
            else:
                object.__setattr__(self, "initial_gear", int(gear))
        for key in ("name", "description"):
            if not isinstance(getattr(self, key), str):
                problems.append(Problem(key, f"got {getattr(self, key)!r}, expected text", getattr(self, key)))
        if problems:
            raise InputError(problems, source=self.source if self.source != "<python>" else None)

    def signal(self, name: str) -> Signal:
        """The signal of an input channel, its default where none was given."""
        channel = _BY_NAME[name]
        given = getattr(self, name)
        if given is not None:
            return given
        if channel.default is None:
            return Constant(float(self.initial_gear or 0))
        return Constant(channel.default)

    def with_changes(self, **values) -> "OpenLoop":
        """A copy with fields replaced (same arguments as the constructor)."""
        unknown = [k for k in values if k not in _FIELDS]
        if unknown:
            raise InputError([Problem(k, f"unknown argument {k!r}" + suggest(k, _FIELDS)) for k in unknown])
        current = {k: getattr(self, k) for k in _FIELDS}
        current.update(values)
        return OpenLoop(**current)

    def inputs(self, duration: float, input_dt: float) -> tuple[np.ndarray, float]:
        return to_inputs(self, duration, input_dt)


_FIELDS = ("steering_wheel", "throttle", "brake", "clutch", "gear", "road_friction", "wind_speed", "wind_direction",
           "steering_torque", "duration",
           "initial_speed", "initial_gear", "name", "description", "source")


SAMPLED_SIGNAL_SPACING = 10  # samples per corner below which a signal's corners are not marked (to_inputs)


def to_inputs(maneuver: OpenLoop, duration: float, input_dt: float) -> tuple[np.ndarray, float]:
    """Sample every input signal at ``t = k·input_dt`` for ``0 <= t <= duration`` (plus one sample past it).

    Returns ``(inputs, input_dt)`` with ``inputs`` of shape ``[N_TABLE_ROWS, n]``
    (float64, the layout of :mod:`vdlab.sim.inputs`: the inputs, then the row
    ``IN_NEW_PIECE`` that marks the first sample at or after each breakpoint
    of a signal). The gear is rounded to an integer. Use the method's
    ``vdlab.sim.integrators.input_step`` (the integration step, or a division
    of it) so that a step stays sharp and every stage reads a sample (the loop
    interpolates linearly between samples).
    Pedal values outside 0..1 are an :class:`InputError` naming the channel.
    """
    if not input_dt > 0 or not duration > 0:
        raise InputError([Problem("input_dt" if not input_dt > 0 else "duration",
                                  f"got {input_dt if not input_dt > 0 else duration!r}, expected a value > 0")])
    n = int(np.floor(duration / input_dt + 1e-9)) + 2
    t = np.arange(n) * input_dt
    table = np.zeros((layout.N_TABLE_ROWS, n))
    problems = []
    for channel in INPUT_CHANNELS:
        signal = maneuver.signal(channel.name)
        values = np.asarray(signal.value(t), dtype=float)
        if channel.name == "gear":
            values = np.round(values)
        if not np.all(np.isfinite(values)):
            problems.append(Problem(channel.name, "the signal gives non-finite values"))
        elif channel.low is not None and values.min() < channel.low - 1e-12:
            k = int(np.argmin(values))
            problems.append(Problem(channel.name, f"reaches {values[k]:g} at t = {t[k]:g} s, expected at least "
                                    f"{channel.low:g} ({channel.description})", float(values[k])))
        elif channel.high is not None and values.max() > channel.high + 1e-12:
            k = int(np.argmax(values))
            problems.append(Problem(channel.name, f"reaches {values[k]:g} at t = {t[k]:g} s, expected at most "
                                    f"{channel.high:g} ({channel.description})", float(values[k])))
        table[channel.index] = values
        # the signal's new piece starts at the first sample at or after its breakpoint: from that step on the
        # slopes of the steps before belong to the old piece. A signal with more corners than one every
        # SAMPLED_SIGNAL_SPACING samples is a sampled curve (measured data), not a shape with corners: each mark
        # costs two Heun steps, and its small turns are not worth them
        points = signal.breakpoints()
        if points:  # (most channels are constants: no work for them)
            after = np.ceil(np.asarray(points, dtype=float) / input_dt - 1e-9)
            after = after[(after > 0) & (after < n)].astype(np.int64)
            if after.size * SAMPLED_SIGNAL_SPACING <= n:
                table[layout.IN_NEW_PIECE, after] = 1.0
    table[layout.IN_STEERING_BY_TORQUE] = 0.0 if maneuver.steering_torque is None else 1.0
    if problems:
        raise InputError(problems, source=maneuver.name)
    return table, float(input_dt)


# -- maneuver files ------------------------------------------------------------

def load_maneuver(path: str | os.PathLike) -> OpenLoop:
    """Read an open-loop maneuver file (TOML). Every mistake is an :class:`InputError`
    naming the key (and its line)."""
    text = read_text(path, "maneuver file")
    path = Path(path)
    return loads_maneuver(text, base_dir=path.parent, source=str(path))


def loads_maneuver(text: str, base_dir: str | os.PathLike = ".", source: str = "<string>") -> OpenLoop:
    """An open-loop maneuver from TOML text (relative table files are read from ``base_dir``)."""
    raw = parse_toml(text, source)
    try:
        return maneuver_from_dict(raw, base_dir=Path(base_dir), source=source)
    except InputError as exc:
        raise InputError([_with_line(p, text) for p in exc.problems], source=source) from None


def maneuver_from_dict(raw: Mapping[str, Any], base_dir: Path | None = None, source: str = "<dict>") -> OpenLoop:
    """An open-loop maneuver from the file layout as a dict (every problem reported at once)."""
    problems: list[Problem] = []
    valid_tables = ["maneuver", *_BY_NAME]
    for key, value in raw.items():
        if key not in valid_tables:
            problems.append(Problem(key, f"unknown table {key!r}" + suggest(key, valid_tables), value))
    head = raw.get("maneuver", {})
    if not isinstance(head, Mapping):
        problems.append(Problem("maneuver", f"got {head!r}, expected a table"))
        head = {}
    for key, value in head.items():
        if key not in MANEUVER_KEYS:
            problems.append(Problem(f"maneuver.{key}", f"unknown key {key!r}" + suggest(key, MANEUVER_KEYS), value))
    args: dict[str, Any] = {"source": source}
    for key, (kind, _) in MANEUVER_KEYS.items():
        if key not in head:
            continue
        value = head[key]
        if kind == "text":
            if not isinstance(value, str):
                problems.append(Problem(f"maneuver.{key}", f"got {value!r}, expected text", value))
                continue
            args[key] = value
        elif kind == "gear":
            if isinstance(value, bool) or not isinstance(value, int):
                problems.append(Problem(f"maneuver.{key}", f"got {value!r}, expected an integer gear "
                                        "(0 neutral, -1 reverse)", value))
                continue
            args[key] = value
        else:
            try:
                args[key] = to_si(value, kind)
            except UnitError as exc:
                problems.append(Problem(f"maneuver.{key}", str(exc), value))
    for channel in INPUT_CHANNELS:
        if channel.name in raw:
            try:
                args[channel.name] = signal_from_spec(raw[channel.name], channel.unit, channel.name, base_dir)
            except InputError as exc:
                problems += exc.problems
    if problems:
        raise InputError(problems, source=source)
    try:
        return OpenLoop(**args)
    except InputError as exc:
        raise InputError([Problem(f"maneuver.{p.path}" if p.path in MANEUVER_KEYS else p.path, p.message, p.value)
                          for p in exc.problems], source=source) from None


def merge_values(raw: Mapping[str, Any], values: Mapping[str, Any]) -> dict:
    """The file layout ``raw`` with ``values`` applied: ``[maneuver]`` keys by name
    (``initial_speed="100 km/h"``), an input channel by a signal table that is merged
    into the file's (``steering_wheel={"amplitude": "20 deg"}``) or replaces it (a
    table with a ``type`` of its own, a number, a unit string)."""
    merged = copy.deepcopy(dict(raw))
    problems = []
    for key, value in values.items():
        if key in MANEUVER_KEYS:
            merged.setdefault("maneuver", {})[key] = value
        elif key in _BY_NAME:
            current = merged.get(key)
            if isinstance(value, Mapping) and "type" not in value and isinstance(current, Mapping):
                merged[key] = {**current, **value}
            elif isinstance(value, (int, float, str)) and not isinstance(value, bool):
                merged[key] = {"type": "constant", "value": value}
            else:
                merged[key] = value
        else:
            problems.append(Problem(key, f"unknown value {key!r}" + suggest(key, [*MANEUVER_KEYS, *_BY_NAME]),
                                    value))
    if problems:
        raise InputError(problems)
    return merged


def _with_line(problem: Problem, text: str) -> Problem:
    """Add 'line N' for a problem whose path is a table key of the file."""
    parts = problem.path.split(".")
    table, key = (parts[0], parts[1].split("[")[0]) if len(parts) >= 2 else (None, parts[0].split("[")[0])
    line = _find_line(text, table, key)
    if line is None:
        return problem
    return Problem(problem.path, f"{problem.message} (line {line})", problem.value)


def _find_line(text: str, table: str | None, key: str) -> int | None:
    current = None
    for n, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        header = re.fullmatch(r"\[\s*([A-Za-z0-9_.]+)\s*\]\s*(#.*)?", stripped)
        if header:
            current = header.group(1)
            if table is None and current == key:
                return n
            continue
        if current == table and re.match(rf"{re.escape(key)}\s*=", stripped):
            return n
    return None
