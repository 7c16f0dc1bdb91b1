"""Where a command writes: output folders that never overwrite earlier results silently.

A command that writes results (``run``, ``sweep``, ``compare``) names the
files it may write. :func:`output_folder` returns the folder asked for
(``--out`` or the default under ``out/``, its last part made a safe file
name when it comes from a vehicle or maneuver name) when none of those
files is there yet, or with ``--force``; otherwise the first free
``<folder>-2``, ``<folder>-3`` ..., with a note the command prints. Each
file is then written whole (:func:`vdlab.io.files.atomic_path`).
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Callable, Iterable

from vdlab.cli.terminal import safe
from vdlab.errors import InputError, Problem
from vdlab.io.files import safe_file_name

__all__ = ["output_folder", "default_folder", "make_folder"]


def default_folder(*parts: str, name) -> Path:
    """``out/<parts...>/<name>``, ``name`` (a vehicle's or maneuver's) made a safe file name."""
    return Path("out", *parts, safe_file_name(name))


def _taken(folder: Path, names: Iterable[str]) -> bool:
    try:
        return folder.is_dir() and any((folder / n).exists() for n in names)
    except OSError:  # a path the system cannot look at: make_folder says why
        return False


def output_folder(out: Path | None, default: Path, names: Iterable[str], force: bool,
                  reuse: Callable[[Path], bool] | None = None) -> tuple[Path, str | None]:
    """The folder to write ``names`` into and a note (markup-safe) when it is not the one asked for.

    ``reuse(folder)``: whether a folder that holds some of ``names`` may be written into anyway (an
    unfinished sweep of the same cases, which is resumed there).
    """
    names = list(names)
    asked = Path(out) if out is not None else default
    if force or not _taken(asked, names) or (reuse is not None and reuse(asked)):
        return asked, None
    for k in itertools.count(2):
        candidate = asked.with_name(f"{asked.name}-{k}")
        if not _taken(candidate, names) or (reuse is not None and reuse(candidate)):
            return candidate, (f"{safe(asked)} holds earlier results: writing to {safe(candidate)} "
                               "(--force overwrites)")
    raise AssertionError("unreachable")  # pragma: no cover


def make_folder(folder: Path) -> Path:
    """Create ``folder`` (and its parents); an InputError naming ``--out`` when that is impossible."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError([Problem("--out", f"cannot create the folder {folder}: {exc.strerror or exc}",
                                  str(folder))]) from None
    return folder


def check_file_target(path: Path, field: str, force: bool) -> None:
    """An InputError naming ``field`` unless ``path`` can be written as a new file (or replaced with ``force``):
    not a folder, not an existing file without ``force``, a name the file system takes."""
    try:
        folder, exists = path.is_dir(), path.exists()
    except OSError as exc:  # e.g. a name longer than the file system allows
        raise InputError([Problem(field, f"cannot write {path}: {exc.strerror}", str(path))]) from None
    if folder:
        raise InputError([Problem(field, f"{path} is a folder, expected the path of a file to write "
                                  "(e.g. my_car.toml)", str(path))])
    if exists and not force:
        raise InputError(f"{path} exists already (use --force to overwrite it)")
