"""Units and limits of the custom open-loop form, from the maneuver declarations.

Each key of a signal table has a kind (:class:`vdlab.maneuvers.signals.Key`):
a *value* is in the unit of the input channel it drives
(:data:`vdlab.maneuvers.open_loop.INPUT_CHANNELS`: the steering wheel in rad,
the pedals as fractions), a *rate* in that unit per second, a *time* in s, and
so on. The form shows each key in its display unit (deg for rad, deg/s for
rad/s...; :func:`vdlab.app.specs.display`); a plain number is read in that
unit and a value with a unit is converted (:func:`vdlab.app.specs.to_change`,
then :mod:`vdlab.units`), so "30" for a steering amplitude is 30 deg.

The limits the declarations give apply to the whole signal over the run: the
channel's own range (pedals 0 to 1, friction scale at least 0) and, for the
steering wheel, the vehicle's ``steering.max_steering_wheel_angle``. A signal
that leaves them is refused with a message at the key that sets its size.
"""

from __future__ import annotations

import math
import re

import numpy as np

from vdlab.app import limits, specs
from vdlab.errors import InputError, Problem

VALUE_KINDS = ("value", "values")  # the keys that set a signal's size, in the channel's unit
SAMPLES = 4001  # points over the run at which a signal is checked against its limits
STEERING_LIMIT = "steering.max_steering_wheel_angle"


def channel(name: str):
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS

    return next(c for c in INPUT_CHANNELS if c.name == name)


def key_unit(channel_name: str, kind: str) -> tuple[str, str, float]:
    """(SI unit, shown unit, factor from SI) of a signal key of ``kind`` driving ``channel_name``."""
    from vdlab.maneuvers.signals import _KIND_UNIT

    unit = channel(channel_name).unit
    if kind in VALUE_KINDS:
        shown, factor = specs.display(unit, channel_name)
        return unit, shown, factor
    if kind == "rate":
        shown, factor = specs.display(unit, channel_name)
        return ("1/s", "1/s", 1.0) if unit == "1" else (f"{unit}/s", f"{shown or unit}/s", factor)
    si = "s" if kind == "times" else _KIND_UNIT.get(kind, "1")
    shown, factor = specs.display(si, kind)
    return si, shown, factor


def head_unit(key: str) -> tuple[str, str, float]:
    """(SI unit, shown unit, factor) of a key of the ``[maneuver]`` table (duration, initial speed, gear)."""
    from vdlab.maneuvers.open_loop import MANEUVER_KEYS

    unit = MANEUVER_KEYS[key][0]
    if unit in specs.PLAIN_UNITS:
        return unit, "", 1.0
    shown, factor = specs.display(unit, key)
    return unit, shown, factor


def _one(text: str, path: str, shown: str):
    """One form value with its unit made explicit: a plain number gets the shown unit."""
    checked = limits.quantity_text(path, text)
    if isinstance(checked, str):
        if not _is_plain(checked):
            return checked  # a value with a unit: converted by the unit parser, or refused naming it
        checked = float(checked)
    return f"{checked!r} {shown}" if shown else checked


def explicit(text, path: str, shown: str, is_list: bool = False):
    """The form text ``text`` with its unit explicit (see :func:`_one`); a list ``"0, 10, 20 deg"`` gives its
    unit once, at the end, for every item (as the unit parser reads it). Raises :class:`InputError` at ``path``."""
    if text is None:
        return None
    text = limits.text_value(path, text).strip()
    if not text:
        return ""
    if not is_list:
        return _one(text, path, shown)
    items = [x.strip() for x in text.split(",")]
    if any(not x for x in items):
        raise InputError([Problem(path, f"got {limits._shown(text)}: an empty value between commas", text)])
    if len(items) > limits.MAX_TABLE_ROWS:
        raise InputError([Problem(path, f"got {len(items)} points, expected at most {limits.MAX_TABLE_ROWS}")])
    last = str(limits.quantity_text(f"{path}[{len(items) - 1}]", items[-1]))
    if not _is_plain(last) and all(_is_plain(x) for x in items[:-1]):
        unit = last[re.match(limits._NUMBER, last).end():].strip()  # "20 deg": the list's unit
        return ", ".join(f"{x} {unit}" for x in items[:-1]) + (", " if len(items) > 1 else "") + last
    return ", ".join(str(_one(x, f"{path}[{i}]", shown)) for i, x in enumerate(items))


def _is_plain(text) -> bool:
    try:
        float(text)
        return True
    except (TypeError, ValueError):
        return False


def with_units(head: dict, channels: dict) -> tuple[dict, dict, list[Problem]]:
    """The custom form's head and channel tables with every unit explicit, and the problems found."""
    from vdlab.maneuvers.open_loop import MANEUVER_KEYS

    problems: list[Problem] = []
    out_head: dict = {}
    for key, value in (head or {}).items():
        if key not in MANEUVER_KEYS or MANEUVER_KEYS[key][0] in ("text", "gear"):
            out_head[key] = value
            continue
        _, shown, _ = head_unit(key)
        try:
            out_head[key] = explicit(value, key, shown)
        except InputError as exc:
            problems += exc.problems
    out_channels: dict = {}
    kinds = {k.name: k.kind for kind in specs.custom_signal_types() for k in specs.custom_keys(kind)}
    names = {c.name for c in _channels()}
    for name, table in (channels or {}).items():
        if name not in names or not isinstance(table, dict):
            continue
        converted = {}
        for key, value in table.items():
            kind = kinds.get(key)
            if key == "type" or kind is None:
                converted[key] = value
                continue
            _, shown, _ = key_unit(name, kind)
            try:
                converted[key] = explicit(value, f"{name}.{key}", shown, is_list=kind in ("times", "values"))
            except InputError as exc:
                problems += exc.problems
        out_channels[name] = converted
    return out_head, out_channels, problems


def _channels():
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS

    return INPUT_CHANNELS


def limit_problems(maneuver, vehicle, channels: dict) -> list[Problem]:
    """Where the signals of the form leave the declared limits over the run (at the key that sets the size)."""
    from vdlab.maneuvers.signals import SIGNAL_TYPES

    duration = float(maneuver.duration or 10.0)
    t = np.linspace(0.0, duration, SAMPLES)
    problems = []
    for c in _channels():
        table = channels.get(c.name) if isinstance(channels, dict) else None
        kind = table.get("type") if isinstance(table, dict) else None
        if kind not in SIGNAL_TYPES or kind == "none":
            continue
        low, high, what = c.low, c.high, c.description
        if c.name == "steering_wheel" and vehicle is not None:
            limit = float(vehicle.get(STEERING_LIMIT))
            low, high, what = -limit, limit, f"the steering-wheel angle limit of {vehicle.name}, {STEERING_LIMIT}"
        if low is None and high is None:
            continue
        y = np.broadcast_to(maneuver.signal(c.name).value(t), t.shape)
        top, bottom = float(np.max(y)), float(np.min(y))
        over = high is not None and top > high * (1 + 1e-9)
        under = low is not None and bottom < low - 1e-9 * abs(low or 1.0)
        if not (over or under):
            continue
        shown, factor = specs.display(c.unit, c.name)
        reach = top if over else bottom
        bounds = f"{_fmt(low, factor)} to {_fmt(high, factor)}" if low is not None and high is not None else \
            (f"at least {_fmt(low, factor)}" if low is not None else f"at most {_fmt(high, factor)}")
        message = (f"the {c.name} signal reaches {_fmt(reach, factor)} {shown}".rstrip() +
                   f" at t = {t[int(np.argmax(y) if over else np.argmin(y))]:.3g} s, expected {bounds} {shown}"
                   .rstrip() + f": {what}")
        problems.append(Problem(f"{c.name}.{_size_key(kind, table)}", message, reach))
    return problems


def _size_key(kind: str, table: dict) -> str:
    """The key of a signal table that sets its size (amplitude, to, value, values), as the form names it."""
    from vdlab.maneuvers.signals import SIGNAL_TYPES

    keys = [k.name for k in SIGNAL_TYPES[kind].keys if k.kind in VALUE_KINDS]
    given = [k for k in keys if str(table.get(k) or "").strip()]
    preferred = [k for k in ("amplitude", "to", "value", "values") if k in given]
    return (preferred or given or keys or ["type"])[0]


def _fmt(value, factor: float) -> str:
    return "" if value is None or not math.isfinite(value) else f"{value * factor:.4g}"
