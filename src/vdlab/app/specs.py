"""What a browser tab holds, rebuilt without Dash: the vehicle from its store, the maneuver from its spec.

A tab keeps its vehicle as TOML text and its maneuver as a small dict (the
form's text per field). Both travel to the run worker process as they are
(plain, picklable values) and are rebuilt there with the functions of this
module, which import neither Dash nor Plotly, so that a worker process stays
light.

Maneuver specs:

* ``{"mode": "catalogue", "name": NAME, "values": {key: text}}``: a catalogue
  maneuver. For a standard maneuver a plain number is read in the display unit
  of its declared value (km/h for ``m/s``, deg for ``rad``...);
* ``{"mode": "custom", "head": {...}, "channels": {...}}``: open-loop signals
  from the custom form, in the layout of a maneuver file.

A spec is built from what a client sent, so the builders take only what the
forms offer: the declared values of the maneuver, the keys of each signal type
except ``file`` (a table signal in the app is given by its points, never by a
server file) and ``terms``; every value passes :func:`vdlab.app.limits.quantity_text`
before anything parses it. A tab's vehicle travels as TOML text only and is
always rebuilt with its tire files in the library (:func:`vehicle_from_store`).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import vdlab
from vdlab.app import files, limits
from vdlab.errors import InputError, Problem

CUSTOM = "custom open loop"
APP_KEY_KINDS_LEFT_OUT = ("file", "terms")  # signal keys the app's forms do not offer (a server file, nested tables)
DEFAULT_MANEUVER_PREFERENCE = ("double_lane_change", "iso3888_1", "sine_steer_80", "step_steer")

# -- display units: one rule table ----------------------------------------------
# (SI unit, name test, shown unit, factor from SI). The first matching rule wins;
# a name test of None matches every name. Angular rates of the body read in deg/s,
# shaft speeds in rpm; damper velocities stay in m/s (km/h would be meaningless).
DISPLAY_RULES: tuple[tuple[str, Any, str, float], ...] = (
    ("rad", None, "deg", 180.0 / math.pi),
    ("rad/s", lambda name: name.endswith("_rate"), "deg/s", 180.0 / math.pi),
    ("rad/s", None, "rpm", 30.0 / math.pi),
    ("m/s", lambda name: "damper" in name or name in ("vz", "wheel_vx"), "m/s", 1.0),
    ("m/s", None, "km/h", 3.6),
    ("N/m", None, "kN/m", 1e-3),
    ("N*m/rad", None, "N*m/deg", math.pi / 180.0),
    ("m/s^2", None, "m/s^2", 1.0),
    ("W", None, "kW", 1e-3),
    ("Pa", lambda name: "modulus" in name, "GPa", 1e-9),
    ("Pa", None, "kPa", 1e-3),
)
PLAIN_UNITS = ("1", "bool", "int", "text", "gear")  # no unit is shown for these


def display(unit: str | None, name: str = "") -> tuple[str, float]:
    """The unit a person reads for an SI ``unit`` (of the quantity ``name``), and the factor from SI."""
    if not unit:
        return "", 1.0
    short = name.rsplit(".", 1)[-1]
    for si, test, shown, factor in DISPLAY_RULES:
        if si == unit and (test is None or test(short)):
            return shown, factor
    return ("" if unit in PLAIN_UNITS else unit), 1.0


def to_change(text, unit: str | None, name: str = ""):
    """What a form field gives to the model: a plain number is taken in the display unit.

    Raises :class:`InputError` at ``name`` for a value that is not a short number with an optional unit.
    """
    checked = limits.quantity_text(name, text)
    if isinstance(checked, float):
        number = checked
    else:
        try:
            number = float(checked)
        except ValueError:
            return checked  # a unit string ("30 kN/m"): the schema converts it or explains
    shown_unit, factor = display(unit, name)
    if factor == 1.0 or not shown_unit:
        return number
    return f"{number!r} {shown_unit}"


# -- the vehicle of one browser tab -------------------------------------------------

def vehicle_store(vehicle) -> dict:
    """A tab's vehicle as plain data for the run worker: its TOML text (tire files relative to the library)."""
    from vdlab.params.toml_io import dumps_vehicle

    return {"toml": dumps_vehicle(vehicle.to_dict()), "source": str(vehicle.source), "name": vehicle.name}


@lru_cache(maxsize=64)
def _rebuild(text: str, source: str):
    vehicle = vdlab.loads_vehicle(text, base_dir=files.library(), source=source)
    return files.check_vehicle(vehicle, source=source)


def vehicle_from_store(store: dict | None):
    """The vehicle of a :func:`vehicle_store` (the default vehicle for none); its files are the library's."""
    if not store or "toml" not in store:
        return vdlab.load_vehicle(vdlab.DEFAULT_VEHICLE)
    return _rebuild(str(store["toml"]), str(store.get("source", "<app>")))


# -- the maneuver of one browser tab ------------------------------------------------

def catalogue() -> list:
    import vdlab.maneuvers as m

    return m.describe()


def entry(name: str):
    """The catalogue entry ``name``, or None."""
    return next((e for e in catalogue() if e.name == name), None)


def default_name() -> str:
    names = [e.name for e in catalogue()]
    for preferred in DEFAULT_MANEUVER_PREFERENCE:
        for n in names:
            if n == preferred or n.startswith(preferred):
                return n
    return names[0] if names else CUSTOM


def is_standard(maneuver) -> bool:
    """Whether a maneuver object is a standard test (run by its own runner, not by simulate())."""
    return getattr(maneuver, "kind", None) == "standard" and callable(getattr(maneuver, "run", None))


def value_keys(found) -> tuple[str, ...]:
    """The names of the values the form of catalogue entry ``found`` offers (all the builders take)."""
    declared = getattr(found, "values", None)
    if declared:
        return tuple(v.name for v in declared)
    if found.kind == "open_loop" and found.source is not None:
        return tuple(v["key"] for v in file_values(found))
    return ()


def file_values(found) -> list[dict]:
    """The values of a maneuver file the form offers: its ``[maneuver]`` keys and its signals' plain keys."""
    import tomllib

    from vdlab.maneuvers.open_loop import INPUT_CHANNELS, MANEUVER_KEYS
    from vdlab.maneuvers.signals import SIGNAL_TYPES

    raw = tomllib.loads(found.source.read_text(encoding="utf-8"))
    head = raw.get("maneuver", {})
    out = []
    for key, (unit, doc) in MANEUVER_KEYS.items():
        if unit in ("text",):
            continue
        out.append({"key": key, "unit": unit, "default": head.get(key), "description": doc})
    for channel in INPUT_CHANNELS:
        table = raw.get(channel.name)
        if not isinstance(table, dict):
            continue
        kind = SIGNAL_TYPES.get(table.get("type", "constant"))
        keys = {k.name: k for k in kind.keys} if kind else {}
        for key, value in table.items():
            if key == "type" or isinstance(value, (dict, list)) or \
                    getattr(keys.get(key), "kind", None) in APP_KEY_KINDS_LEFT_OUT:
                continue
            doc = keys[key].doc if key in keys else key
            out.append({"key": f"{channel.name}.{key}", "unit": None, "default": value,
                        "description": f"{channel.description}: {doc}"})
    return out


def _text(path: str, value) -> str:
    return "" if value is None else limits.text_value(path, value)


def _number_or_text(path: str, text: str):
    """A form value of a maneuver: a number, or a checked string with a unit (read later by the builders)."""
    checked = limits.quantity_text(path, text)
    if isinstance(checked, float):
        return checked
    try:
        return float(checked) if any(c in checked for c in ".eE") else int(checked)
    except ValueError:
        return checked


def _collect(problems: list, fn, *args):
    """``fn(*args)``, with the problems of an :class:`InputError` added to ``problems`` (None returned)."""
    try:
        return fn(*args)
    except InputError as exc:
        problems += exc.problems
        return None


def standard_default_text(value) -> str:
    """The form text of a declared value's default: a number in the display unit, or the text/bool/int."""
    default = value.default
    if default is None:
        return ""
    if value.unit == "bool":
        return "true" if value.convert(default) else "false"
    if value.unit in ("text", "int"):
        return str(default)
    si = value.convert(default)
    _, factor = display(value.unit, value.name)
    return format(si * factor, ".6g")


def build_standard(found, values: dict[str, Any]):
    """A standard maneuver from its form: blank fields keep the declared default."""
    declared = {v.name: v for v in found.values}
    kwargs: dict[str, Any] = {}
    problems: list[Problem] = []
    for key, value in values.items():
        decl = declared.get(key)
        if decl is None:
            continue  # not a field of this form (a stale or forged key): nothing to build from
        text = (_collect(problems, _text, key, value) or "").strip()
        if not text:
            continue
        if decl.default is not None and text == standard_default_text(decl):
            continue  # the default as the form shows it: the declared value itself (no display rounding)
        if decl.unit in ("text", "bool", "int"):
            kwargs[key] = _collect(problems, limits.text_value, key, text, limits.MAX_QUANTITY_CHARS)
        else:
            kwargs[key] = _collect(problems, to_change, text, decl.unit, key)
    return _built(problems, found.name, found.build, {k: v for k, v in kwargs.items() if v is not None})


def _built(problems: list, source: str, build, kwargs: dict):
    """``build(**kwargs)``; raises every problem at once: those found before and those of the build."""
    try:
        built = build(**kwargs)
    except InputError as exc:
        problems = problems + exc.problems
    if problems:
        raise InputError(problems, source=source)
    return built


def build_catalogue(name: str, values: dict[str, Any]):
    """The catalogue maneuver ``name`` with the form's values (blank fields keep the maneuver's own)."""
    import vdlab.maneuvers as m

    found = entry(name)
    if found is None:
        return m.get(name)  # unknown: the catalogue's own message, with the valid names
    if found.kind == "standard":
        return build_standard(found, values)
    offered = value_keys(found)
    kwargs: dict[str, Any] = {}
    problems: list[Problem] = []
    for key, value in values.items():
        if key not in offered:
            continue  # not a field of this form (a stale or forged key): nothing to build from
        text = (_collect(problems, _text, key, value) or "").strip()
        if not text:
            continue
        if key == "initial_gear":
            try:
                kwargs[key] = int(limits.text_value(key, text, limits.MAX_QUANTITY_CHARS))
            except (ValueError, InputError):
                problems.append(Problem(key, f"got {limits._shown(text)}, expected an integer gear", text))
            continue
        number = _collect(problems, _number_or_text, key, text)
        if number is None:
            continue
        if "." in key:
            channel, sub = key.split(".", 1)
            kwargs.setdefault(channel, {})[sub] = number
        else:
            kwargs[key] = number
    return _built(problems, name, lambda **kw: m.get(name, **kw), kwargs)


def custom_signal_types() -> list[str]:
    """The signal types the custom form offers ("sum" nests tables, which the form does not)."""
    from vdlab.maneuvers.signals import SIGNAL_TYPES

    return [k for k in SIGNAL_TYPES if k != "sum"]


def custom_keys(kind: str) -> list:
    """The keys of signal type ``kind`` the custom form offers (a table by its points, never by a file)."""
    from vdlab.maneuvers.signals import SIGNAL_TYPES

    return [k for k in SIGNAL_TYPES[kind].keys if k.kind not in APP_KEY_KINDS_LEFT_OUT]


def build_custom(head: dict[str, Any], channels: dict[str, dict[str, Any]]):
    """An open-loop maneuver from the custom form (signal tables in the file layout)."""
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS, MANEUVER_KEYS, maneuver_from_dict

    raw: dict[str, Any] = {"maneuver": {"name": "custom", "description": "custom open-loop signals"}}
    problems: list[Problem] = []
    offered_head = [k for k, (unit, _) in MANEUVER_KEYS.items() if unit != "text"]
    for key, value in _mapping("head", head).items():
        if key not in offered_head:
            continue  # not a field of the form
        text = (_collect(problems, _text, key, value) or "").strip()
        if not text:
            continue
        if key == "initial_gear" and text.lstrip("-").isdigit() and len(text) <= limits.MAX_QUANTITY_CHARS:
            raw["maneuver"][key] = int(text)
        else:
            raw["maneuver"][key] = _collect(problems, _number_or_text, key, text)
    names = {c.name for c in INPUT_CHANNELS}
    for channel, spec in _mapping("channels", channels).items():
        if channel not in names or not isinstance(spec, dict):
            continue  # not a channel of the form
        kind = spec.get("type")
        if not kind or kind == "none":
            continue
        if kind not in custom_signal_types():
            problems.append(Problem(f"{channel}.type", f"got {limits._shown(kind)}, expected one of "
                                    f"{', '.join(custom_signal_types())}", limits._shown(kind)))
            continue
        table: dict[str, Any] = {"type": kind}
        for key in custom_keys(kind):
            path = f"{channel}.{key.name}"
            text = (_collect(problems, _text, path, spec.get(key.name)) or "").strip()
            if not text:
                continue
            if key.kind in ("times", "values"):
                items = [x.strip() for x in text.split(",") if x.strip()]
                if len(items) > limits.MAX_TABLE_ROWS:
                    problems.append(Problem(path, f"got {len(items)} points, expected at most "
                                            f"{limits.MAX_TABLE_ROWS}", len(items)))
                    continue
                table[key.name] = [_collect(problems, _number_or_text, f"{path}[{i}]", x)
                                   for i, x in enumerate(items)]
            else:
                table[key.name] = _collect(problems, _number_or_text, path, text)
        raw[channel] = table
    if problems:
        raise InputError(problems, source="custom signals")
    return maneuver_from_dict(raw, source="custom signals")


def _mapping(path: str, value) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InputError([Problem(path, f"got {limits._shown(value)}, expected a table of form values")])
    return value


def default_spec() -> dict:
    """The spec of a new tab: the default catalogue maneuver with its own values."""
    return {"mode": "catalogue", "name": default_name(), "values": {}}


def build(spec: dict | None):
    """The maneuver of a spec (the default maneuver for none)."""
    spec = spec or default_spec()
    if not isinstance(spec, dict):
        raise InputError([Problem("maneuver", f"got {limits._shown(spec)}, expected a maneuver spec")])
    if spec.get("mode") == "custom":
        return build_custom(spec.get("head"), spec.get("channels"))
    if spec.get("mode") == "closed_loop":  # the Closed loop screen's maneuver
        from vdlab.app import closed_loop_spec

        return closed_loop_spec.build(spec)
    name = spec.get("name")
    if not isinstance(name, str) or len(name) > limits.MAX_QUANTITY_CHARS:
        raise InputError([Problem("maneuver", f"got {limits._shown(name)}, expected the name of a catalogue "
                                  "maneuver", limits._shown(name))])
    return build_catalogue(name, _mapping("values", spec.get("values")))


def summary(maneuver) -> str:
    """One line naming a maneuver and what differs from its defaults (what the run list shows)."""
    name = getattr(maneuver, "name", "maneuver")
    if is_standard(maneuver):
        entry = maneuver.entry
        defaults = entry.parse({})
        parts = []
        for v in entry.values:
            value = maneuver.values.get(v.name)
            if value == defaults.get(v.name) or value is None:
                continue
            if isinstance(value, bool):
                parts.append(f"{v.name} {'on' if value else 'off'}")
            elif isinstance(value, (int, float)) and v.unit not in ("int", "text"):
                unit, factor = display(v.unit, v.name)
                parts.append(f"{v.name} {value * factor:.4g} {unit}".rstrip())
            else:
                parts.append(f"{v.name} {value}")
        return f"{name} ({', '.join(parts)})" if parts else f"{name} (declared defaults)"
    parts = []
    duration, speed = getattr(maneuver, "duration", None), getattr(maneuver, "initial_speed", None)
    if isinstance(duration, (int, float)):
        parts.append(f"{duration:g} s")
    if isinstance(speed, (int, float)):
        parts.append(f"from {speed * 3.6:.4g} km/h")
    return f"{name} ({', '.join(parts)})" if parts else name


# -- the ISO 3888 track of a lane-change maneuver -------------------------------------

def lane_change_track(maneuver, vehicle):
    """``(track, x_offset)`` of a lane-change standard maneuver for this vehicle, or None.

    The track is :func:`vdlab.maneuvers.iso3888.iso3888_1` / ``iso3888_2`` with
    the maneuver's options; ``x_offset`` is where section 1 starts in the run's
    X coordinate (the runner's straight lead-in).
    """
    if not is_standard(maneuver):
        return None
    from vdlab.maneuvers import iso3888
    from vdlab.maneuvers.standard import lane_change

    values = getattr(maneuver, "values", {}) or {}
    width = vehicle.data.general.width
    side = values.get("side", "left")
    if maneuver.name == "double_lane_change":
        track = iso3888.iso3888_1(width, side=side, offset_ref=values.get("offset_ref", "right_edges"),
                                  section_6=values.get("section_6", True))
    elif maneuver.name == "obstacle_avoidance":
        track = iso3888.iso3888_2(width, side=side, b5=values.get("b5", "at_least_3"))
    else:
        return None
    return track, float(getattr(lane_change, "LEAD_IN", 0.0))
