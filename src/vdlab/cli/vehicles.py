"""``vdlab vehicles``, ``show``, ``check``, ``new``: the vehicle library and vehicle files.

Mounted on the main command line by :mod:`vdlab.cli`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import typer
from rich.table import Table

from vdlab.cli.errors import fail
from vdlab.cli.outputs import check_file_target
from vdlab.cli.terminal import console as make_console
from vdlab.cli.terminal import safe
from vdlab.errors import InputError, Problem
from vdlab.io.files import atomic_path

__all__ = ["vehicles_cmd", "show_cmd", "check_cmd", "new_cmd"]

console = make_console()


def _load(name: str):
    from vdlab.params import load_vehicle

    try:
        return load_vehicle(name)
    except InputError as exc:
        fail(exc)


def _display(value, unit: str | None) -> str:
    """A value in the unit people read (deg, km/h, rpm, kN/m...)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return "" if value is None else safe(value)
    if isinstance(value, (list, tuple)):
        if value and isinstance(value[0], str):
            return safe("; ".join(value))
        return ", ".join(_display(v, unit).split(" ")[0] for v in value) + (
            f" {_display_unit(unit)}" if unit and unit != "1" else "")
    factor, shown = _display_factor(unit)
    text = f"{value * factor:.6g}"
    return f"{text} {shown}" if shown else text


def _display_unit(unit):
    return _display_factor(unit)[1]


def _display_factor(unit: str | None) -> tuple[float, str]:
    table = {"rad": (180 / math.pi, "deg"), "rad/s": (30 / math.pi, "rpm"), "m/s": (3.6, "km/h"),
             "Pa": (1e-9, "GPa"), "N/m": (1e-3, "kN/m"), "1": (1.0, "")}
    return table.get(unit or "", (1.0, unit or ""))


def vehicles_cmd():
    """List the vehicles of the library."""
    from vdlab.params import list_vehicles, load_vehicle
    from vdlab.params.drivetrain import drive_layout

    table = Table(title="vdlab vehicle library")
    for col in ("name", "class", "mass", "power", "drive", "tires"):
        table.add_column(col)
    for name in list_vehicles():
        v = load_vehicle(name)
        d = v.data
        table.add_row(safe(name), safe(d.info.vehicle_class), f"{d.general.mass:.0f} kg",
                      f"{v.derived.max_power / 1000:.0f} kW", safe(drive_layout(v)), safe(d.tire.front.model))
    console.print(table)


def show_cmd(vehicle: str = typer.Argument("compact_hatchback", help="library name or TOML file"),
             as_json: bool = typer.Option(False, "--json", help="every parameter in SI under its dotted path")):
    """Show a vehicle's parameters grouped with units, then its derived values."""
    from vdlab.params.derived import DERIVED_UNITS
    from vdlab.params.schema import iter_parameters

    v = _load(vehicle)
    derived = v.derived.as_dict()
    if as_json:
        print(json.dumps({"parameters": v.flat(), "derived": derived}, indent=2, default=list))
        return
    flat = v.flat()
    console.print(f"[bold]{safe(v.name)}[/] — {safe(v.data.info.description)}")
    group = None
    table = None
    overrides = [k for k in flat if k.split(".")[1:2] and k.split(".")[1] in ("fl", "fr", "rl", "rr")]
    for p in iter_parameters():
        top = ".".join(p.path.split(".")[:2]) if p.path.split(".")[0] in ("suspension", "tire") else \
            p.path.split(".")[0]
        if top != group:
            if table is not None:
                console.print(table)
            group = top
            table = Table(title=group, title_justify="left", show_header=True)
            table.add_column("parameter")
            table.add_column("value")
            table.add_column("description", overflow="fold")
        if p.path in flat:
            table.add_row(p.path.split(".")[-1], _display(flat[p.path], p.unit), p.description)
    if table is not None:
        console.print(table)
    for key in overrides:
        console.print(f"override {safe(key)} = {safe(flat[key])}", highlight=False, soft_wrap=True)
    dt = Table(title="derived values", title_justify="left")
    dt.add_column("quantity")
    dt.add_column("value")
    for key, value in derived.items():
        dt.add_row(key, _display(value, DERIVED_UNITS.get(key)))
    console.print(dt)


def check_cmd(file: Path = typer.Argument(..., help="vehicle TOML file")):
    """Validate a vehicle file: prints 'ok', or every error found (exit 2)."""
    v = _load(str(file))
    if v is not None:
        console.print("ok")


def new_cmd(file: Path = typer.Argument(..., help="the file to write"),
            source: str = typer.Option("compact_hatchback", "--from", help="library vehicle or file to copy"),
            force: bool = typer.Option(False, "--force", help="overwrite an existing file")):
    """Write an editable copy of a vehicle, with a comment per parameter."""
    try:
        check_file_target(file, "FILE", force)
    except InputError as exc:
        fail(exc)
    v = _load(source)
    try:
        with atomic_path(file) as tmp:  # never half a vehicle file, even on Ctrl-C
            v.save(tmp, comments=True)
    except OSError as exc:
        fail(InputError([Problem("FILE", f"cannot write {file}: {exc.strerror}", str(file))]))
    console.print(f"wrote {safe(file)} (from {safe(v.name)})", highlight=False, soft_wrap=True)
