"""The files the app may open, and what its messages may say about files.

The app opens files of one folder only: the vdlab library (vehicles, tire
files, maneuver files). A vehicle of a tab (picked, uploaded or edited) may
name a tire file only as a ``.tir`` file of the library, by a relative path
without ``..`` that still lies inside the library once links are resolved
(:func:`tire_file_problem`, the one rule; :func:`check_vehicle` applies it to
a whole vehicle). Maneuvers from the forms never name files at all (their
``file`` keys are refused by :mod:`vdlab.app.specs`).

Messages shown in the page never carry an absolute server path:
:func:`scrub` writes the library as ``library/`` and any other absolute path
as ``<server path>``.
"""

from __future__ import annotations

import os
import re
import tempfile
from functools import lru_cache
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any, Iterable, Mapping

from vdlab.app import limits
from vdlab.errors import InputError, Problem

TIRE_GROUPS = ("front", "rear", "fl", "fr", "rl", "rr")  # the tire sections of a vehicle file
MAX_PATH_CHARS = 200


@lru_cache(maxsize=1)
def library() -> Path:
    """The vdlab library folder (resolved): the only folder the app opens files in."""
    from vdlab.params.vehicle import library_path

    return library_path().resolve()


def allowed_roots() -> tuple[Path, ...]:
    """The folders the app may open files in."""
    return (library(),)


def is_allowed(path: str | os.PathLike) -> bool:
    """Whether ``path`` (links resolved) lies inside an allowed folder."""
    resolved = Path(path).resolve()
    return any(resolved.is_relative_to(root) for root in allowed_roots())


@lru_cache(maxsize=1)
def library_tires() -> tuple[str, ...]:
    """The tire files of the library, relative to it (``tires/MagicFormula61_Parameters.tir``)."""
    return tuple(sorted(p.relative_to(library()).as_posix() for p in library().rglob("*.tir")))


def tire_file_problem(path: str, value: Any) -> Problem | None:
    """Why ``value`` may not be the tire file of a vehicle in the app (``path``: its field), or None."""
    choices = ", ".join(library_tires()) or "none"
    expected = f"expected a .tir file of the vdlab library, named relative to it (the library has: {choices})"
    if not isinstance(value, str) or not value.strip():
        return Problem(path, f"got {value!r}, {expected}", value) if value not in (None, "") else None
    text = value.strip()
    if len(text) > MAX_PATH_CHARS:
        return Problem(path, f"got a name of {len(text)} characters, {expected}", text[:MAX_PATH_CHARS])
    posix = PurePosixPath(text.replace("\\", "/"))
    if posix.is_absolute() or PureWindowsPath(text).is_absolute() or ".." in posix.parts or "\x00" in text:
        return Problem(path, f"got {scrub(text)!r}: a path outside the library; {expected}", scrub(text))
    if posix.suffix.lower() != ".tir":
        return Problem(path, f"got {text!r}, {expected}", text)
    resolved = (library() / posix).resolve()
    if not resolved.is_relative_to(library()) or not resolved.is_file():
        return Problem(path, f"no tire file {text!r} in the library; {expected}", text)
    return None


def tire_table_problems(tire: Mapping | None) -> list[Problem]:
    """The problems of the tire files of a vehicle's ``[tire]`` table (the TOML layout)."""
    problems = []
    for group in TIRE_GROUPS:
        section = tire.get(group) if isinstance(tire, Mapping) else None
        if isinstance(section, Mapping) and "tir_file" in section:
            problem = tire_file_problem(f"tire.{group}.tir_file", section["tir_file"])
            if problem is not None:
                problems.append(problem)
    return problems


def check_vehicle(vehicle, source: str | None = None):
    """``vehicle`` when it reads files only from the library and its texts fit the app's form
    (:func:`vdlab.app.limits.text_field_problems`), else :class:`InputError`."""
    problems = tire_table_problems(vehicle.to_dict().get("tire"))
    if not problems and Path(vehicle.base_dir).resolve() != library():
        problems = [Problem("tire", "a vehicle of the app reads its tire files from the library")]
    problems += limits.text_field_problems(vehicle.flat())
    if problems:
        raise InputError(problems, source=source or "vehicle")
    return vehicle


# -- messages -------------------------------------------------------------------------

_ABSOLUTE = re.compile(r"(?<![\w.~>])(?:[A-Za-z]:[\\/]|/)(?:[^\s'\"/\\:,;()]+[\\/])+[^\s'\",;:()]*")


@lru_cache(maxsize=1)
def _roots() -> tuple[tuple[str, str], ...]:
    """(folder, how a message writes it), longest first: the library, then the folders that say nothing."""
    import vdlab

    named = [(str(library()), "library"), (str(Path(vdlab.__file__).resolve().parent), "vdlab")]
    for folder in (Path.home(), Path(tempfile.gettempdir()), Path.cwd()):
        try:
            named.append((str(folder.resolve()), "<server path>"))
        except OSError:  # pragma: no cover - a folder that is gone
            pass
    return tuple(sorted(named, key=lambda item: -len(item[0])))


def scrub(text: Any) -> str:
    """``text`` with the server's absolute paths replaced (``library/...``, ``<server path>``)."""
    out = str(text)
    for folder, label in _roots():
        if folder not in ("/", ""):
            out = out.replace(folder, label)
    return _ABSOLUTE.sub("<server path>", out)


def scrub_all(texts: Iterable[Any]) -> list[str]:
    return [scrub(t) for t in texts]
