"""``vdlab kc VEHICLE``: the virtual K&C rig on the vehicle model (:mod:`vdlab.analysis.kc_rig`).

Prints the gradients the bounce, roll, lateral-force and longitudinal-force tests measure on the model, per
wheel, in SI (camber gain, bump steer and caster gain in rad/m, track change and longitudinal wheel movement
in m/m, roll camber and roll steer per radian of body roll, compliances in rad/N, rad/(N m) and m/N, the
roll centre height in m and the side-view (anti-dive / anti-squat) angle in rad; "n/a" where the tire's
trail does not let the rig separate the aligning-moment compliance). Bad input (unknown vehicle, bad option)
prints a clear message and exits with status 2. ``--plot FILE.png`` draws the kinematic curves against wheel
travel (the bounce sweep, :func:`vdlab.analysis.kc_rig.kc_curves`); ``--kc-off`` measures the car with its
K&C data switched off.
"""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from vdlab.cli.errors import err_console, fail
from vdlab.cli.terminal import console, safe
from vdlab.errors import InputError

__all__ = ["kc_cmd"]

_out = console()


def kc_cmd(vehicle: str = typer.Argument(..., help="Library vehicle name or path of a vehicle TOML file."),
           travel: float = typer.Option(0.02, help="Half-stroke of the bounce test [m]."),
           roll: float = typer.Option(0.02, help="Half-stroke of the roll test [rad]."),
           speed: float = typer.Option(20.0, help="Speed of the lateral- and longitudinal-force tests [m/s]."),
           slip_ratio: float = typer.Option(0.01, help="Slip of the longitudinal-force test, braking and traction "
                                                       "[-]."),
           plot: Path = typer.Option(None, help="PNG file for the kinematic curves against wheel travel."),
           kc_off: bool = typer.Option(False, "--kc-off", help="Switch the vehicle's K&C data off on both axles "
                                                              "(the wheels keep the body's camber and static toe) "
                                                              "and measure the car without them.")):
    """Virtual K&C rig: camber, toe, caster, track and wheelbase change against travel and roll; compliances."""
    from vdlab.analysis.kc_rig import kc_rig
    from vdlab.params import load_vehicle

    try:
        v = load_vehicle(vehicle)
        if kc_off:
            from vdlab.params.schema import kc_off as switched_off

            v = v.with_changes(switched_off())
        result = kc_rig(v, travel=travel, roll=roll, speed=speed, slip_ratio=slip_ratio)
    except InputError as exc:
        fail(exc)
        return
    table = Table(title=safe(f"{v.name}: K&C rig (bounce ±{travel:g} m, roll ±{roll:g} rad, lateral force at "
                             f"{speed:g} m/s, longitudinal force at ±{slip_ratio:g} slip)"), title_justify="left")
    # numbers and units whole at any width; a narrow terminal folds the long names, never cuts them
    table.add_column("quantity", justify="left", overflow="fold")
    table.add_column("unit", justify="left", no_wrap=True)
    for h in ("FL", "FR", "RL", "RR"):
        table.add_column(h, justify="right", no_wrap=True)
    for name, unit, *values in result.rows():
        table.add_row(name, unit, *["n/a" if x != x else f"{x:.4g}" if abs(x) > 1e-12 else "0" for x in values])
    # piped or captured output (not a terminal) keeps every row on one line, for grep and for files
    (_out if _out.is_terminal else console(width=200)).print(table)
    if plot is not None:
        _plot(v, plot)


def _plot(vehicle, path: Path) -> None:
    """The kinematic curves of ``vehicle`` into the PNG ``path`` (a write error: one line, status 2)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vdlab.analysis.kc_rig import kc_curves
    from vdlab.io.files import atomic_path
    from vdlab.plots.kc import plot_kc_curves
    from vdlab.plots.timeseries import literal

    fig = plot_kc_curves(kc_curves(vehicle), title=literal(f"{vehicle.name}: kinematic curves"))
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=100, format="png")
    except OSError as err:
        err_console.print(f"[red]error: --plot: cannot write {safe(str(path))}: {safe(err.strerror or str(err))}[/]",
                          highlight=False, soft_wrap=True)
        raise typer.Exit(2) from None
    finally:
        plt.close(fig)
    _out.print(safe(str(path)), highlight=False)
