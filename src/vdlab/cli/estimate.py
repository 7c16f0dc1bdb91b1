"""``vdlab estimate``: a complete vehicle file from manufacturer data (:mod:`vdlab.estimation`).

Mounted on the main command line by :mod:`vdlab.cli`.
"""

from __future__ import annotations

from pathlib import Path

import typer

from vdlab.cli.errors import fail
from vdlab.cli.terminal import console as make_console
from vdlab.cli.terminal import safe
from vdlab.errors import InputError, Problem
from vdlab.io.files import atomic_path

__all__ = ["estimate_cmd"]

console = make_console()


def estimate_cmd(specs: Path = typer.Argument(..., help="specs TOML file (manufacturer data)"),
                 output: Path = typer.Option(..., "-o", "--output", help="the vehicle file to write"),
                 force: bool = typer.Option(False, "--force", help="overwrite an existing file")):
    """Estimate a complete vehicle file from manufacturer data; each value says how it was obtained."""
    from vdlab.estimation import estimate

    try:
        folder, exists = output.is_dir(), output.exists()
    except OSError as exc:
        fail(InputError([Problem("--output", f"cannot write {output}: {exc.strerror}", str(output))]))
    if folder:
        fail(InputError([Problem("--output", f"{output} is a folder, expected the path of a file to write "
                                 "(e.g. my_car.toml)", str(output))]))
    if exists and not force:
        fail(InputError(f"{output} exists already (use --force to overwrite it)"))
    try:
        result = estimate(specs)
    except InputError as exc:
        fail(exc)
    try:
        with atomic_path(output) as tmp:  # never half a vehicle file, even on Ctrl-C
            tmp.write_text(result.toml(), encoding="utf-8")
    except OSError as exc:
        fail(InputError([Problem("--output", f"cannot write {output}: {exc.strerror}", str(output))]))
    given = sum(n.given for n in result.notes.values())
    console.print(f"wrote {safe(output)}: {given} values given, {len(result.notes) - given} estimated "
                  "(each with its method in the file)", highlight=False, soft_wrap=True)
