"""``vdlab estimate``: a complete vehicle file from manufacturer data (:mod:`vdlab.estimation`).

Mounted on the main command line by :mod:`vdlab.cli`.
"""

from __future__ import annotations

from pathlib import Path

import typer

from vdlab.cli.errors import fail
from vdlab.cli.outputs import check_file_target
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
        check_file_target(output, "--output", force)
    except InputError as exc:
        fail(exc)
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
