"""``vdlab compare``: one maneuver through the model ladder, overlaid.

``vdlab compare MANEUVER --models kinematic,single_track,full [--vehicle NAME] [--out DIR]``
runs each model, writes ``compare.png`` (yaw rate, lateral acceleration,
sideslip against time and the trajectory, one line per model) and
``peaks.csv`` into DIR (default ``out/compare/<vehicle>``; a folder holding
an earlier comparison is not overwritten without ``--force``), and prints the
table of peaks. Bad input exits with status 2; Ctrl-C exits with 130.

MANEUVER may be a standard test (``vdlab maneuvers``): the full model runs
the test (its metrics are printed too), and the simpler models are driven
by the inputs the full model's decisive run recorded (steering-wheel angle,
pedals, initial speed; the gear held at its first value), so that every
model answers the same inputs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from vdlab.cli.errors import fail
from vdlab.cli.interrupt import Interrupted, kept_files, stopped
from vdlab.cli.outputs import default_folder, make_folder, output_folder
from vdlab.cli.terminal import console, safe
from vdlab.errors import InputError, Problem
from vdlab.io.files import atomic_path
# the comparison itself sits with the model ladder, below the interfaces that show it (this command, the app)
from vdlab.sim.ladder import compare_models, peaks, replayed_inputs

__all__ = ["compare_cmd", "compare_models", "plot_compare", "peaks", "replayed_inputs"]

DEG = 180.0 / math.pi
OUTPUT_FILES = ("compare.png", "peaks.csv")
_out = console()


def parse_models(text: str) -> list[str]:
    """``"kinematic,single_track,full"`` -> the checked list of model names."""
    from vdlab.sim.ladder import check_model

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InputError([Problem("--models", f"got {text!r}, expected model names separated by commas", text)])
    problems = []
    for name in names:
        try:
            check_model(name)
        except InputError as exc:
            problems += [Problem("--models", p.message, p.value) for p in exc.problems]
    if problems:
        raise InputError(problems)
    return names


def plot_compare(results: dict, title: str = ""):
    """One figure, four panels: yaw rate, lateral acceleration, sideslip vs time, trajectory."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    (a_r, a_ay), (a_b, a_xy) = axes
    for name, res in results.items():
        t = res.time
        a_r.plot(t, res["yaw_rate"] * DEG, label=name)
        a_ay.plot(t, res["ay"], label=name)
        a_b.plot(t, res["sideslip"] * DEG, label=name)
        a_xy.plot(res["x"], res["y"], label=name)
    for ax, label in ((a_r, "yaw rate [deg/s]"), (a_ay, "lateral acceleration [m/s²]"), (a_b, "sideslip [deg]")):
        ax.set_xlabel("time [s]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    a_xy.set_xlabel("x [m]")
    a_xy.set_ylabel("y [m]")
    a_xy.grid(True, alpha=0.3)
    a_r.legend(fontsize="small")
    from vdlab.plots.timeseries import literal

    fig.suptitle(literal(title))
    fig.subplots_adjust(hspace=0.3, wspace=0.25)
    return fig


def compare_cmd(maneuver: str = typer.Argument(..., help="Maneuver name or maneuver TOML file."),
                models: str = typer.Option("kinematic,single_track,full", "--models",
                                           help="Models separated by commas: kinematic, linear_single_track, "
                                                "single_track, full."),
                vehicle: str = typer.Option("compact_hatchback", "--vehicle", help="Library vehicle or TOML file."),
                out: Optional[Path] = typer.Option(None, "--out", help="Output folder (default "
                                                                       "out/compare/<vehicle>)."),
                force: bool = typer.Option(False, "--force", help="Overwrite an earlier comparison in --out "
                                           "(default: a new folder <out>-2...).")):
    """Run one maneuver with several models of the same vehicle; overlay them and print their peaks."""
    written: list[Path] = []
    folder = None
    try:
        try:
            names = parse_models(models)
            results = compare_models(vehicle, maneuver, names)
            first = next(iter(results.values()))
            folder, moved = output_folder(out, default_folder("compare", name=first.vehicle.name), OUTPUT_FILES,
                                          force)
            make_folder(folder)
        except InputError as exc:
            fail(exc)
            return
        if moved:
            _out.print(f"[yellow]note:[/] {moved}", highlight=False, soft_wrap=True)
        title = getattr(results.get("full", first).maneuver, "name", "")
        fig = plot_compare(results, f"{first.vehicle.name}, {title}")
        png = folder / "compare.png"
        with atomic_path(png) as tmp:
            fig.savefig(tmp, dpi=100)
        written.append(png)
        rows = peaks(results)
        import pandas as pd

        with atomic_path(folder / "peaks.csv") as tmp:
            pd.DataFrame(rows).to_csv(tmp, index=False)
        written.append(folder / "peaks.csv")
    except Interrupted as exc:
        raise stopped(kept_files(written, folder) if folder is not None else "nothing written", exc) from None
    table = Table(title=f"peaks: {safe(first.vehicle.name)}, {safe(title)}")
    for col in ("model", "max |yaw rate| [deg/s]", "max |a_y| [m/s²]", "max |sideslip| [deg]",
                "final speed [km/h]", "stop"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["model"], f"{r['max_yaw_rate_deg_s']:.3f}", f"{r['max_ay_m_s2']:.3f}",
                      f"{r['max_sideslip_deg']:.3f}", f"{r['final_speed_km_h']:.2f}", safe(r["stop_reason"]))
    _out.print(table)
    if "full" in results and results["full"].metrics:
        from vdlab.cli.run import metrics_table

        _out.print(metrics_table(results["full"]))
    _out.print(f"wrote {safe(png)} and {safe(folder / 'peaks.csv')}", highlight=False, soft_wrap=True)
