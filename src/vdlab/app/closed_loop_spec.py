"""The closed-loop maneuver of a browser tab, as a spec and rebuilt from it (no Dash: the run worker reads it).

A closed-loop spec is the text of the Closed loop screen's fields::

    {"mode": "closed_loop",
     "path": {"source": "points" | "road", "points": "x, y per line"},
     "road": {"name": "" | a library road | "upload", "file": upload name, "toml": uploaded text,
              "roughness": "none" | "A".."H", "seed": text, "friction": text},
     "speed": text, "speed_profile": "s, v per line" (blank: the constant speed),
     "gear": "auto" | gear number, "duration": text, "max_lateral_deviation": text,
     "driver": {field of DriverSettings: text}}

:func:`build` checks every value (the strict unit parser; a plain number is
read in the field's display unit, as in every form of the app) and returns a
:class:`~vdlab.maneuvers.closed_loop.ClosedLoop`; every problem names its
field. Roads are library road files (``library/roads/*.toml``) read by
:func:`vdlab.io.road_files.read_road_toml`, or a road file the user uploaded,
whose text travels in the spec and is read the same way from a private
temporary file (a road file names no other file), a CSV station table by
:func:`~vdlab.io.road_files.read_road_csv`. ISO 8608 roughness is
:func:`vdlab.road.iso8608` over the road's length, from the seed given.

The driver's fields are the fields of :class:`~vdlab.maneuvers.closed_loop.DriverSettings`
(their defaults are its defaults); :data:`DRIVER_FIELDS` gives each its SI
unit and help, and a test holds it to the dataclass.
"""

from __future__ import annotations

import dataclasses

import math
import tempfile
from functools import lru_cache
from pathlib import Path

from vdlab.app import files, limits, specs
from vdlab.errors import InputError, Problem

MODE = "closed_loop"
FLAT = ""  # no road map: flat ground, friction 1 (times the friction scale)
UPLOADED = "upload"
ROUGHNESS_CLASSES = ("none", "A", "B", "C", "D", "E", "F", "G", "H")
MAX_POINTS = limits.MAX_TABLE_ROWS
MAX_ROAD_CHARS = limits.MAX_UPLOAD_BYTES
DEFAULT_POINTS = "0, 0\n60, 0\n110, 10\n160, 40\n220, 50\n300, 50"
DEFAULTS = {"speed": "60", "gear": "auto", "duration": "25", "max_lateral_deviation": ""}

# DriverSettings field -> (SI unit, label, help). "1" is a plain number; "text" one of the choices.
DRIVER_FIELDS = {
    "preview_time": ("s", "preview time", "T_p: the driver looks at the path a distance L = max(L_min, T_p·v) "
                     "ahead; longer is calmer, shorter follows tighter."),
    "min_preview": ("m", "minimum preview distance", "L_min: the preview distance at low speed."),
    "tau": ("s", "response delay", "τ of τ·dδ/dt + δ = K_d·[...]: the driver's lag; keep it below L/v for a "
            "stable loop."),
    "gain": ("1", "steering gain", "K_d; blank: the derived gain i_s (l + K_us v²)/L, which gives no steady path "
             "deviation for the linear single-track model."),
    "speed_time": ("s", "speed-loop time", "T_speed: the time in which the speed controller closes a speed "
                   "error (force = m·Δv/T_speed plus the road load)."),
    "speed_integral_time": ("s", "speed-loop integral time", "T_i of the integral action on the speed error; "
                            "'off' for none."),
    "dead_band": ("N", "throttle/brake dead band", "Needed force band between a closed throttle and braking."),
    "max_rate": ("rad/s", "steering-wheel rate limit", "The fastest the driver turns the steering wheel."),
    "heading": ("text", "heading compared", "'course': the direction of travel ψ + β (no offset from the CG's "
                "sideslip); 'yaw': the yaw angle ψ, the textbook form."),
    "lateral_limit": ("m/s^2", "lateral-acceleration limit", "a_lim: the driver never asks for a curvature "
                      "above a_lim/v²; 'tires' for the car's own (the smaller axle peak μ_y times g); blank: none."),
    "slip_limit": ("rad", "front slip-angle limit", "The steering stays within this front slip angle; 'tires' "
                   "for the front tires' peak slip angle at their static loads; blank: none."),
    "lead_time": ("s", "tracking lead time", "T_a of the tracking driver: the mean path curvature around T_a "
                  "ahead is its feed-forward, the error at the car its feedback (ω = 1/T_p); blank: the "
                  "preview-point driver."),
    "window_time": ("s", "tracking window", "T_w: the time window ahead over which the tracking driver averages "
                    "the path's curvature."),
}
LIMIT_FIELDS = ("lateral_limit", "slip_limit")  # take 'tires' as well as a number
HEADINGS = ("course", "yaw")


def driver_defaults() -> dict:
    """DriverSettings' own defaults, by field."""
    from vdlab.maneuvers.closed_loop import DriverSettings

    return {f.name: f.default for f in dataclasses.fields(DriverSettings)}


def default_text(key: str) -> str:
    """A driver field's default as the form shows it (display unit), '' for a derived one."""
    value = driver_defaults()[key]
    unit = DRIVER_FIELDS[key][0]
    if value is None:
        return ""
    if unit == "text":
        return str(value)
    shown, factor = specs.display(unit, key)
    return format(float(value) * factor, ".6g")


def library_roads() -> tuple[str, ...]:
    """The road files of the library, by name (``banked_curve``)."""
    return tuple(sorted(p.stem for p in (files.library() / "roads").glob("*.toml")))


def _text(path: str, value, limit: int = limits.MAX_QUANTITY_CHARS) -> str:
    return limits.text_value(path, "" if value is None else value, limit).strip()


def _quantity(path: str, text: str, unit: str, problems: list, positive: bool = True):
    """A field's value in SI (a plain number in the display unit), or None with the problem recorded."""
    from vdlab.units import UnitError, to_si

    try:
        value = specs.to_change(text, unit, path.rsplit(".", 1)[-1])
        number = to_si(value, unit)
    except InputError as exc:
        problems += [Problem(path, p.message, p.value) for p in exc.problems]
        return None
    except UnitError as exc:
        problems.append(Problem(path, str(exc), text))
        return None
    shown = specs.display(unit, path.rsplit(".", 1)[-1])[0] or unit
    if not math.isfinite(number) or (positive and number <= 0) or (not positive and number < 0):
        problems.append(Problem(path, f"got {text!r}, expected a value {'greater than' if positive else 'of at least'}"
                                f" 0 {shown}", text))
        return None
    return number


def parse_speed_profile(text, path: str = "speed_profile"):
    """A target-speed table along the path, from lines 'distance [m], speed [km/h]' (None for blank)."""
    from vdlab.driver.speed import speed_profile

    if not (text or "").strip():
        return None
    pairs = parse_points(text, path, what="distance s in m, speed v in km/h", min_step=0.0)
    if pairs[0, 0] != 0.0 or (pairs[:, 1] < 0).any() or (pairs[:, 1] > 400).any():
        raise InputError([Problem(path, "expected the first point at s = 0 m and speeds from 0 to 400 km/h")],
                         source="speed profile")
    if (pairs[1:, 0] <= pairs[:-1, 0]).any():
        k = int((pairs[1:, 0] <= pairs[:-1, 0]).argmax()) + 2
        raise InputError([Problem(f"{path}[{k}]", "the distance does not increase")], source="speed profile")
    return speed_profile(pairs[:, 0], pairs[:, 1] / 3.6, axis="distance")


def parse_points(text, path: str = "path.points", what: str = "x, y in m", min_step: float = 0.05):
    """Pairs of numbers from lines of two numbers ('x, y' or 'x y'; a ';' also ends a line): the path's (x, y)
    points [m] by default."""
    import numpy as np

    raw = limits.text_value(path, text or "", 40 * MAX_POINTS)
    rows = [r.strip() for r in raw.replace(";", "\n").splitlines() if r.strip()]
    if len(rows) > MAX_POINTS:
        raise InputError([Problem(path, f"got {len(rows)} points, expected at most {MAX_POINTS}", len(rows))])
    points, problems = [], []
    for k, row in enumerate(rows, start=1):
        items = [x for x in row.replace(",", " ").split() if x]
        if len(items) != 2:
            problems.append(Problem(f"{path}[{k}]", f"got {row[:60]!r}, expected two numbers: {what}", row[:60]))
            continue
        try:
            xy = [float(limits.quantity_text(f"{path}[{k}]", x)) for x in items]
        except (ValueError, InputError):
            problems.append(Problem(f"{path}[{k}]", f"got {row[:60]!r}, expected two plain numbers: {what}",
                                    row[:60]))
            continue
        if not all(math.isfinite(v) and abs(v) <= 1e5 for v in xy):
            problems.append(Problem(f"{path}[{k}]", f"got {row[:60]!r}, expected coordinates within ±100 km",
                                    row[:60]))
            continue
        points.append(xy)
    if problems:
        raise InputError(problems, source="closed-loop path")
    if len(points) < 2:
        raise InputError([Problem(path, f"got {len(points)} point(s), expected at least 2 ({what})")],
                         source="closed-loop path")
    pts = np.array(points)
    steps = np.hypot(*np.diff(pts, axis=0).T)
    if min_step > 0 and np.any(steps < min_step):
        k = int(np.argmax(steps < 0.05)) + 2
        raise InputError([Problem(f"{path}[{k}]", "the point repeats the one before it (closer than 5 cm)")],
                         source="closed-loop path")
    return pts


@lru_cache(maxsize=32)
def _road_file(text: str, name: str):
    """A road read from ``text`` by the reader of its kind (``.csv`` station table, ``.xodr`` OpenDRIVE, else
    the TOML road file: :func:`vdlab.io.road_files.read_road`), through a private temporary file removed at once."""
    from vdlab.io.files import safe_file_name
    from vdlab.io.road_files import read_road

    suffix = next((s for s in (".csv", ".xodr") if name.lower().endswith(s)), ".toml")
    with tempfile.TemporaryDirectory(prefix="vdlab-road-") as folder:
        path = Path(folder) / f"{safe_file_name(Path(name).stem, default='road')}{suffix}"
        path.write_text(text, encoding="utf-8")
        try:
            return read_road(path)
        except InputError as exc:
            raise InputError([Problem(p.path, files.scrub(p.message), p.value) for p in exc.problems],
                             source=f"road file {name}") from None


def road_of(road: dict):
    """The RoadMap of the spec's road part (None for flat ground), roughness applied."""
    from vdlab.road import combine, iso8608

    name = _text("road.name", road.get("name"))
    if name == FLAT:
        base = None
    elif name == UPLOADED:
        text = limits.text_value("road.file", road.get("toml") or "", MAX_ROAD_CHARS)
        if not text.strip():
            raise InputError([Problem("road.file", "no road file uploaded: upload a road TOML file or pick a "
                                      "library road")])
        label = _text("road.file", road.get("file") or "road.toml", 120)
        base = _road_file(text, label)
    elif name in library_roads():
        base = _road_file((files.library() / "roads" / f"{name}.toml").read_text(encoding="utf-8"), f"{name}.toml")
    else:
        raise InputError([Problem("road.name", f"got {limits._shown(name)}, expected one of: flat ground, "
                                  f"{', '.join(library_roads())} or an uploaded road", limits._shown(name))])
    rough = _text("road.roughness", road.get("roughness") or "none")
    if rough not in ROUGHNESS_CLASSES:
        raise InputError([Problem("road.roughness", f"got {limits._shown(rough)}, expected an ISO 8608 class "
                                  f"({', '.join(ROUGHNESS_CLASSES[1:])}) or none", limits._shown(rough))])
    if rough == "none":
        return base
    seed_text = _text("road.seed", road.get("seed") or "1")
    if not seed_text.isdigit() or len(seed_text) > 9:
        raise InputError([Problem("road.seed", f"got {seed_text!r}, expected a whole number from 0 to 999999999 "
                                  "(the same seed gives the same road)", seed_text)])
    if base is None:
        raise InputError([Problem("road.roughness", "roughness needs a road map: pick a library road or upload "
                                  "one (flat ground has no surface profile)")])
    profile = iso8608(rough, base.length, seed=int(seed_text))
    return base.with_profile(combine(base.profile, profile) if base.profile is not None else profile)


def build(spec: dict):
    """The ClosedLoop of a closed-loop spec; :class:`InputError` naming every field that is wrong."""
    from vdlab.maneuvers.closed_loop import ClosedLoop, DriverSettings

    problems: list[Problem] = []
    path_part = specs._mapping("path", spec.get("path"))
    road_part = specs._mapping("road", spec.get("road"))
    driver_part = specs._mapping("driver", spec.get("driver"))
    road = specs._collect(problems, road_of, road_part)
    source = _text("path.source", path_part.get("source") or "points")
    if source == "road":
        if road is None and not problems:
            problems.append(Problem("path.source", "the path follows the road's centreline: pick a road first, "
                                    "or give points"))
        path = road
    elif source == "points":
        path = specs._collect(problems, parse_points, path_part.get("points"))
    else:
        problems.append(Problem("path.source", f"got {limits._shown(source)}, expected 'points' or 'road'"))
        path = None
    kwargs: dict = {}
    speed = _quantity("speed", _text("speed", spec.get("speed")) or DEFAULTS["speed"], "m/s", problems,
                      positive=False)
    profile = specs._collect(problems, parse_speed_profile, spec.get("speed_profile"))
    speed = profile if profile is not None else speed
    duration = _quantity("duration", _text("duration", spec.get("duration")) or DEFAULTS["duration"], "s", problems)
    deviation = _text("max_lateral_deviation", spec.get("max_lateral_deviation"))
    if deviation:
        kwargs["max_lateral_deviation"] = _quantity("max_lateral_deviation", deviation, "m", problems)
    friction = _text("road.friction", road_part.get("friction"))
    if friction:
        scale = specs._collect(problems, limits.quantity_text, "road.friction", friction)
        try:
            value = float(scale) if scale is not None else None
        except ValueError:
            value = None
            problems.append(Problem("road.friction", f"got {friction!r}, expected a plain number (a scale of the "
                                    "road's friction)", friction))
        if value is not None and not 0.05 <= value <= 2.0:
            problems.append(Problem("road.friction", f"got {friction!r}, expected a scale from 0.05 to 2",
                                    friction))
        elif value is not None:
            kwargs["road_friction"] = value
    gear_text = _text("gear", spec.get("gear")) or "auto"
    if gear_text == "auto":
        gear = "auto"
    elif gear_text.isdigit() and len(gear_text) <= 2:
        gear = int(gear_text)
    else:
        problems.append(Problem("gear", f"got {gear_text!r}, expected 'auto' or a gear number", gear_text))
        gear = "auto"
    driver_kwargs = {}
    for key, (unit, _label, _doc) in DRIVER_FIELDS.items():
        text = _text(f"driver.{key}", driver_part.get(key))
        if not text:
            continue
        if unit == "text":
            if text not in HEADINGS:
                problems.append(Problem(f"driver.{key}", f"got {text!r}, expected one of {', '.join(HEADINGS)}",
                                        text))
            else:
                driver_kwargs[key] = text
        elif key == "speed_integral_time" and text.lower() in ("off", "none"):
            driver_kwargs[key] = None
        elif key in LIMIT_FIELDS and text.lower() == "tires":
            driver_kwargs[key] = "tires"
        else:
            value = _quantity(f"driver.{key}", text, unit, problems, positive=key != "dead_band")
            if value is not None:
                driver_kwargs[key] = value
    if problems:
        raise InputError(problems, source="closed-loop maneuver")
    try:
        driver = DriverSettings(**driver_kwargs)
        described = "road centreline" if source == "road" else f"{len(path)} points"
        where = getattr(road, "name", "") or "flat ground"
        return ClosedLoop(path=path, speed=speed, road=road, driver=driver, gear=gear, duration=duration,
                          name=f"closed loop ({described}, {where})",
                          description="closed-loop maneuver of the Closed loop screen", **kwargs)
    except InputError as exc:
        moved = [Problem("speed_profile" + p.path[len("speed"):], p.message, p.value)
                 if profile is not None and p.path.startswith("speed[") else p for p in exc.problems]
        raise InputError(moved, source="closed-loop maneuver") from None




def build_for(spec: dict, vehicle):
    """:func:`build`, then the run's own check that ``vehicle`` can follow the target speed on this road
    (:func:`~vdlab.maneuvers.closed_loop.check_reachable`), its problems at the speed fields."""
    from vdlab.maneuvers.closed_loop import check_reachable

    maneuver = build(spec)
    try:
        check_reachable(vehicle, maneuver.speed_profile(maneuver.duration), maneuver.road)
    except InputError as exc:
        field = "speed_profile" if (spec.get("speed_profile") or "").strip() else "speed"
        raise InputError([Problem(field + p.path[len("speed"):] if p.path.startswith("speed") else p.path,
                                  p.message, p.value) for p in exc.problems], source="closed-loop maneuver") from None
    return maneuver
