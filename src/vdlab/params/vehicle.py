"""The immutable vehicle: load, validate, change, save.

``load_vehicle(name_or_path)`` reads a TOML file (or a library vehicle by
name), converts every value to SI and validates it against the schema in
:mod:`vdlab.params.schema`. Every mistake in the file is reported at once,
each with its dotted path, the value given and what was expected.

A second load of the same file skips the TOML parse and the unit
conversions (pint costs a command-line run about 0.5 s): the validated
vehicle of a file, in SI, is kept as JSON under the user's cache folder
(``$VDLAB_CACHE_DIR`` or ``~/.cache/vdlab``, in ``vehicles/``), keyed by the
file's resolved path, size, modification and change times and inode, the
vdlab version and a stamp of the schema's source files. Any change to the
file or to the schema misses the cache; a file modified within the last two
seconds is not stored (a second edit inside one timestamp tick could keep
the same key). The cached dict is validated again on load (a fraction of a
millisecond: plain SI numbers need no unit conversion). ``VDLAB_VEHICLE_CACHE=0``
turns the cache off.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from pydantic import ValidationError

from vdlab.cache import PACKAGE, source_stamp, user_cache_dir
from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.io.input_files import parse_toml, path_problem, read_text
from vdlab.params import schema
from vdlab.params.schema import WHEELS, VehicleData

__all__ = ["Vehicle", "load_vehicle", "list_vehicles", "library_path", "DEFAULT_VEHICLE", "vehicle_cache_dir"]

DEFAULT_VEHICLE = "compact_hatchback"
CACHE_FRESH_S = 2.0  # a file modified this recently [s] is loaded but not stored in the cache


def library_path() -> Path:
    """Folder of the shipped vehicles."""
    return Path(str(resources.files("vdlab") / "library"))


def list_vehicles() -> list[str]:
    """Names of the vehicles in the library."""
    return sorted(p.stem for p in library_path().glob("*.toml"))


@dataclass(frozen=True, eq=False)
class Vehicle:
    """A validated vehicle. Immutable: changes give a new, validated vehicle.

    ``data`` holds every parameter in SI (``vehicle.data.general.mass``);
    ``base_dir`` is the folder that relative tire-file paths refer to.
    """

    data: VehicleData
    base_dir: Path = field(default_factory=Path.cwd)
    source: str = "<memory>"

    # -- access ---------------------------------------------------------
    @property
    def name(self) -> str:
        return self.data.info.name

    def __getattr__(self, item):  # vehicle.general, vehicle.tire, ...
        if item in schema.GROUPS + schema.OPTIONAL_GROUPS:
            return getattr(self.data, item)
        raise AttributeError(item)

    def get(self, path: str) -> Any:
        """The value at a dotted path, e.g. ``"suspension.front.spring_rate"``; None for a parameter of a
        section the vehicle does not have (``engine`` of an electric car, ``electric_drive`` of another)."""
        obj: Any = self.data
        for part in path.split("."):
            if obj is None:
                return None
            if part in WHEELS and hasattr(obj, "corner"):
                obj = obj.corner(part)
            else:
                obj = getattr(obj, part)
        return obj

    def tir_path(self, wheel: str) -> Path | None:
        """Resolved path of the .tir file of a wheel ('fl', 'fr', 'rl', 'rr'), if any."""
        paths = self._tir_paths
        return paths[wheel] if wheel in paths else self._resolve_tir(wheel)

    @cached_property
    def _tir_paths(self) -> dict:
        # resolved once per (immutable) vehicle: a run's set-up asks for them a dozen times
        return {w: self._resolve_tir(w) for w in WHEELS}

    def _resolve_tir(self, wheel: str) -> Path | None:
        tir = self.data.tire.corner(wheel).tir_file
        return None if not tir else (self.base_dir / tir).resolve()

    def to_dict(self) -> dict:
        """Every parameter in SI, as plain Python values (the TOML layout)."""
        return _plain(self.data.model_dump(exclude_none=True))

    def flat(self) -> dict[str, Any]:
        """Every parameter in SI under its dotted path (for scripts and ``show --json``)."""
        out: dict[str, Any] = {}

        def walk(d, prefix):
            for k, v in d.items():
                if isinstance(v, dict):
                    walk(v, f"{prefix}{k}.")
                else:
                    out[f"{prefix}{k}"] = v

        walk(self.to_dict(), "")
        return out

    @cached_property
    def derived(self):
        """Derived values: static loads, roll stiffness, ride frequencies..."""
        from vdlab.params.derived import derive

        return derive(self)

    # -- change and save ------------------------------------------------
    def with_changes(self, changes: Mapping[str, Any]) -> "Vehicle":
        """A validated copy with values changed at dotted paths (unit strings allowed)."""
        raw = self.to_dict()  # a new plain dict, every container its own: changed in place
        problems = []
        for path, value in changes.items():
            problem = _set_path(raw, path, value)
            if problem:
                problems.append(problem)
        if problems:
            raise InputError(problems, source="changes")
        return _validate(raw, self.base_dir, source=f"{self.source} (changed)")

    def save(self, path: str | os.PathLike, comments: bool = True) -> Path:
        """Write the vehicle as TOML in SI; tire-file paths are rewritten relative to ``path``."""
        from vdlab.params.toml_io import dumps_vehicle

        path = Path(path)
        data = self.to_dict()
        target_dir = path.resolve().parent
        for group in ("front", "rear", *WHEELS):
            section = data["tire"].get(group)
            if section and section.get("tir_file"):
                absolute = (self.base_dir / section["tir_file"]).resolve()
                section["tir_file"] = Path(os.path.relpath(absolute, target_dir)).as_posix()
        path.write_text(dumps_vehicle(data, comments=comments), encoding="utf-8")
        return path

    @cached_property
    def fingerprint(self) -> str:
        """A digest of every parameter, tire files by resolved path: equal for equal vehicles. Computed once
        per (immutable) vehicle, so that caches keyed by vehicle content cost a string compare."""
        # pydantic's JSON of the validated data (fields in their declared order, so equal data give equal text;
        # five times faster than the plain dict through json) with each tire file replaced by its resolved path
        tire = self.data.tire
        files = {g: str((self.base_dir / s.tir_file).resolve()) for g in ("front", "rear", *WHEELS)
                 if (s := getattr(tire, g)) is not None and s.tir_file}
        text = self.data.model_dump_json(exclude_none=True, exclude={"tire": {g: {"tir_file"} for g in files}},
                                         fallback=str)  # a per-wheel override keeps its raw value: numpy's int64
        digest = hashlib.sha256(text.encode("utf-8"))
        digest.update(json.dumps(files, sort_keys=True).encode("utf-8"))
        return digest.hexdigest()

    def __eq__(self, other) -> bool:
        if not isinstance(other, Vehicle):
            return NotImplemented
        return self.fingerprint == other.fingerprint

    def __hash__(self):
        return hash(self.name)

    def __repr__(self) -> str:
        from vdlab.params.drivetrain import drive_layout

        d = self.data
        return (f"Vehicle({self.name!r}, {d.info.vehicle_class}, {d.general.mass:.0f} kg, "
                f"{drive_layout(self)}-wheel drive)")


def _plain(obj):
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def _set_path(raw: dict, path: str, value) -> Problem | None:
    parts = path.split(".")
    node = raw
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict):
            return Problem(path, "is not a parameter path")
        if part not in node:
            allowed = _allowed_keys(parts[:i])
            if part in allowed:  # an optional section not present yet (e.g. a per-wheel override)
                node[part] = {}
            else:
                return Problem(path, f"unknown key {part!r}{_suggest(part, allowed)}")
        node = node[part]
    if not isinstance(node, dict):
        return Problem(path, "is not a parameter path")
    key = parts[-1]
    allowed = _allowed_keys(parts[:-1])
    if key not in allowed:
        return Problem(path, f"unknown key {key!r}{_suggest(key, allowed)}")
    node[key] = value
    return None


def _allowed_keys(parents: list[str]) -> list[str]:
    model = VehicleData
    for part in parents:
        if part in WHEELS:
            part = "front" if part[0] == "f" else "rear"
        info = model.model_fields.get(part)
        sub = schema._section_type(info.annotation) if info else None
        if sub is None:
            return []
        model = sub
    return list(model.model_fields)


def _suggest(key: str, allowed) -> str:
    return did_you_mean(key, allowed) or f"; valid keys: {', '.join(allowed)}"


# -- loading ---------------------------------------------------------------

def load_vehicle(name_or_path: str | os.PathLike = DEFAULT_VEHICLE) -> Vehicle:
    """Load a vehicle from the library (by name) or from a TOML file.

    Raises :class:`vdlab.errors.InputError` listing every problem found.
    """
    path = _resolve(name_or_path)
    key = _cache_key(path)
    cached = _cache_read(path, key)
    if cached is not None:
        return cached
    text = read_text(path, "vehicle file")
    vehicle = loads_vehicle(text, base_dir=path.parent, source=str(path))
    if key is not None and time.time() - key["mtime_ns"] * 1e-9 > CACHE_FRESH_S:
        _cache_write(key, vehicle.to_dict())
    return vehicle


# -- the compiled-vehicle cache ---------------------------------------------

def vehicle_cache_dir() -> Path:
    """Folder of the cached validated vehicles (``$VDLAB_CACHE_DIR/vehicles`` or ``~/.cache/vdlab/vehicles``)."""
    base = Path(os.environ["VDLAB_CACHE_DIR"]) if os.environ.get("VDLAB_CACHE_DIR") else user_cache_dir()
    return base / "vehicles"


@lru_cache(maxsize=1)
def _schema_stamp() -> str:
    """A stamp of the source files that decide what a file validates to (the schema, fields, units)."""
    return source_stamp([*PACKAGE.joinpath("params").glob("*.py"), PACKAGE / "units.py", PACKAGE / "limits.py"])


def _cache_key(path: Path) -> dict | None:
    """What a cached vehicle must match to be served; None when caching is off or the file cannot be read."""
    if os.environ.get("VDLAB_VEHICLE_CACHE", "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    from vdlab import __version__

    try:
        stat = path.stat()
        resolved = str(path.resolve())
    except OSError:
        return None
    return {"path": resolved, "size": stat.st_size, "mtime_ns": stat.st_mtime_ns, "ctime_ns": stat.st_ctime_ns,
            "inode": stat.st_ino, "vdlab": __version__, "schema": _schema_stamp()}


def _cache_file(key: dict) -> Path:
    return vehicle_cache_dir() / f"{hashlib.sha1(key['path'].encode()).hexdigest()[:20]}.json"


def _cache_read(path: Path, key: dict | None) -> Vehicle | None:
    """The cached vehicle of ``path`` when its entry matches ``key`` exactly, else None."""
    if key is None:
        return None
    try:
        entry = json.loads(_cache_file(key).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(entry, dict) or entry.get("key") != key or not isinstance(entry.get("data"), dict):
        return None
    try:
        return _validate(entry["data"], path.parent, str(path))
    except InputError:  # e.g. a tire file removed since: load the file itself, which reports it
        return None


def _cache_write(key: dict, data: dict) -> None:
    """Store the validated dict of a file atomically; a cache that cannot be written is skipped."""
    target = _cache_file(key)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".vehicle-", suffix=".json")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump({"key": key, "data": data}, f)
        os.replace(tmp, target)
    except (OSError, TypeError, ValueError):
        try:
            os.unlink(tmp)
        except (OSError, NameError):
            pass


def loads_vehicle(text: str, base_dir: str | os.PathLike = ".", source: str = "<string>") -> Vehicle:
    """Load a vehicle from TOML text; relative tire paths are taken from ``base_dir``."""
    return _validate(parse_toml(text, source), Path(base_dir), source)


def _resolve(name_or_path) -> Path:
    bad = path_problem(name_or_path)
    if bad:
        raise InputError([Problem("vehicle", bad, str(name_or_path)[:200])])
    text = str(name_or_path)
    candidate = Path(text)
    if candidate.suffix == ".toml" or os.sep in text or "/" in text:
        if not candidate.exists():
            raise InputError(f"no such vehicle file: {text}")
        return candidate
    library = library_path() / f"{text}.toml"
    if library.exists():
        return library
    if candidate.exists():
        return candidate
    names = list_vehicles()
    raise InputError(f"unknown vehicle {text!r}{_suggest(text, names)} (library: {', '.join(names)})")


def _validate(raw: dict, base_dir: Path, source: str) -> Vehicle:
    try:
        data = VehicleData.model_validate(raw)
    except ValidationError as exc:
        raise InputError(_problems(exc, raw), source=source) from None
    vehicle = Vehicle(data=data, base_dir=Path(base_dir), source=source)
    problems = _check_files(vehicle)
    if problems:
        raise InputError(problems, source=source)
    from vdlab.params.derived import consistency_problems

    problems = [Problem(path, reason) for path, reason in consistency_problems(vehicle)]
    if problems:
        raise InputError(problems, source=source)
    return vehicle


def _check_files(vehicle: Vehicle) -> list[Problem]:
    problems = []
    tire = vehicle.data.tire
    for group in ("front", "rear", *WHEELS):
        section = getattr(tire, group)
        if section is None or not section.tir_file:
            continue
        where = f"tire.{group}.tir_file"
        bad = path_problem(section.tir_file)
        if bad:
            problems.append(Problem(where, bad, section.tir_file))
            continue
        path = (vehicle.base_dir / section.tir_file).resolve()
        if not path.is_file():
            problems.append(Problem(where, f"the tire file {section.tir_file!r} does not "
                                    f"exist (looked for {path})", section.tir_file))
            continue
        if section.model == "mf":
            from vdlab.tires import load_tir

            try:
                load_tir(path)  # read and packed once per version of the file
            except InputError as exc:
                head = f"{exc.source}: " if exc.source else ""
                problems += [Problem(where, f"{head}{p}", p.value) for p in exc.problems]
    return problems


def _problems(exc: ValidationError, raw: dict) -> list[Problem]:
    problems = []
    for err in exc.errors(include_url=False):
        loc = [str(p) for p in err["loc"]]
        path = ".".join(loc)
        kind = err["type"]
        value = err.get("input")
        if kind == "extra_forbidden":
            allowed = _allowed_keys(loc[:-1])
            problems.append(Problem(path, f"unknown key {loc[-1]!r}{_suggest(loc[-1], allowed)}", value))
        elif kind == "missing":
            problems.append(Problem(path, _missing_text(path)))
        elif kind in ("unit", "curve", "bound"):
            problems.append(Problem(path, err["msg"], value))
        elif kind == "value_error":
            for msg in err["msg"].removeprefix("Value error, ").split("\n"):
                head, sep, rest = msg.partition(": ")
                if sep and head.split(".")[0] in WHEELS:  # a per-wheel override: its own path
                    problems.append(Problem(f"{path}.{head}", rest))
                else:
                    problems.append(Problem(path, msg))
        elif kind == "literal_error":
            problems.append(Problem(path, f"got {value!r}, expected {err['ctx']['expected']}", value))
        else:
            problems.append(Problem(path, f"got {_short(value)}: {err['msg']}", value))
    return problems


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _missing_text(path: str) -> str:
    try:
        p = schema.parameter(path)
    except KeyError:
        return "required section missing"
    unit = f" [{p.unit}]" if p.unit else ""
    return f"required key missing: {p.description}{unit}"
