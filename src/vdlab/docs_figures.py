"""The figures of the manual's theory pages, drawn from vdlab's own diagrams when the manual is built.

Each figure is declared once in :data:`FIGURES`: its name (the PNG file name
that ``vdlab theory COMMAND`` writes), the ``vdlab theory`` command that
writes it, the function of :mod:`vdlab.plots.diagrams` that draws it (the one
the command calls, with the command's default options) and a caption that
says what it shows, with the vehicle's own numbers from :mod:`vdlab.analysis`.
The manual draws every figure for the default library vehicle
(:data:`vdlab.DEFAULT_VEHICLE`) and names that vehicle in the caption.

A page places a figure with the directive ``<!-- vdlab:figure NAME -->``
(``docs/hooks.py``): :func:`drawn_figure` draws it as PNG and SVG (or takes it
from its cache) and :func:`figure_markdown` writes the figure, its caption and
the link to the SVG. Drawn figures are cached in ``CACHE/NAME-KEY/``, KEY a
hash of the package's sources and library files
(:func:`vdlab.docs_gen.package_digest`), the vehicle and the Matplotlib
version, so an unchanged tree does not draw them again.
"""

from __future__ import annotations

import hashlib
import html
import json
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from vdlab.errors import InputError, Problem

__all__ = ["TheoryFigure", "DrawnFigure", "FIGURES", "DPI", "vehicle_phrase", "drawn_figure", "figure_markdown"]

DPI = 110  # the PNG resolution `vdlab theory` writes
KMH = 3.6


@dataclass(frozen=True)
class TheoryFigure:
    """One figure of the theory: ``name`` (file name without suffix), ``title`` (a few words, the image's
    alternative text), ``command`` (the ``vdlab theory`` command that writes it), ``draw`` (the name of the
    function of :mod:`vdlab.plots.diagrams` that draws it from a vehicle) and ``shows`` (vehicle -> the
    caption's sentence on what it shows, with the vehicle's numbers)."""

    name: str
    title: str
    command: str
    draw: str
    shows: Callable


@dataclass(frozen=True)
class DrawnFigure:
    """A drawn figure: its declaration, the library name of the vehicle it is drawn for, the PNG and SVG files
    and the caption (Markdown)."""

    figure: TheoryFigure
    vehicle: str
    png: Path
    svg: Path
    caption: str


# ------------------------------------------------------------------ what each figure shows

def _tire_curves(v) -> str:
    from vdlab.analysis import tire_theory as tt

    front = tt.axle_tires(v)[0]
    return (f"Pure-slip characteristics of the front-left tire ({front.model}): longitudinal force Fx(κ), "
            f"lateral force Fy(α) and aligning moment Mz(α) at 0.5, 1 and 1.5 × its static load of "
            f"{front.load:.0f} N, in ISO-W signs (a positive slip angle gives a negative Fy). At the static "
            f"load: Cα = {front.cornering_stiffness:.0f} N/rad, Cκ = {front.slip_stiffness:.0f} N, "
            f"μx = {front.mu_x:.2f}, μy = {front.mu_y:.2f}.")


def _friction_ellipse(v) -> str:
    from vdlab.analysis import tire_theory as tt

    c = tt.combined_slip(v, "fl")
    return (f"Combined slip of the front-left tire at its static load of {c.load:.0f} N: lateral against "
            f"longitudinal force for slip angles of 1, 2, 4 and 8 deg, the longitudinal slip running from the "
            f"locked wheel (κ = −1) to the spinning one (κ = 1), inside the friction ellipse of its pure-slip "
            f"peaks μx Fz = {c.fx_peak:.0f} N and μy Fz = {c.fy_peak:.0f} N.")


def _road_loads(v) -> str:
    r = v.data.resistances
    return (f"Aerodynamic drag ½ρCxAf v² (Cx = {r.drag_coefficient:g}, Af = {r.frontal_area:g} m², "
            f"ρ = {r.air_density:g} kg/m³), rolling resistance (f0 + fv v²) m g and their sum against speed, "
            f"as forces and as the power they absorb.")


def _performance(v) -> str:
    from vdlab.analysis import performance as perf

    top = perf.max_speed(v)
    run = perf.acceleration_run(v)
    return (f"Tractive force at the wheels in each of the {len(v.data.transmission.gear_ratios)}"
            f" gears against the driving resistance on grades of 0, 10, 20 and 30 %, with the driven axle's "
            f"adhesion limit at μ = 1 and the top speed, {top.speed * KMH:.1f} km/h in gear {top.gear}; the "
            f"full-load engine curves; the theory's 0–100 km/h run, {run.time_to_target:.2f} s.")


def _braking(v) -> str:
    from vdlab.analysis import braking as br

    geo, brakes = br.BrakingGeometry.from_vehicle(v), br.installed_brakes(v)
    crit = br.critical_decelerations(geo, brakes)
    meets = ("; critical deceleration, where it crosses the ideal curve: " + ", ".join(f"{z:.2f}" for z in crit)
             + " g") if crit else ""
    return (f"Ideal braking distribution (both axles at their limit together) and the installed one "
            f"({brakes.distribution}{meets}), rear against front brake force, with lines of constant "
            f"deceleration and the front- and rear-lock lines for μ = 0.2 to 1.2; beside it the adhesion "
            f"utilisation of each axle against the deceleration.")


def _lateral_limits(v) -> str:
    from vdlab.analysis import lateral as lat

    model = lat.bicycle_model(v)
    ch = lat.characteristic_speed(model)
    return (f"Skid speed for μ = 0.3 to 1.1 and rollover speed (static stability factor "
            f"{lat.static_stability_factor(v):.2f}) against the radius of a flat curve; the bicycle model's "
            f"steady-state yaw-rate gain against speed: understeer gradient "
            f"{lat.understeer_deg_per_g(lat.understeer_gradient(model)):.2f} deg/g, {ch.kind} speed "
            f"{ch.speed * KMH:.0f} km/h.")


def _frequency_response(v) -> str:
    return ("Frequency response of the linear bicycle model at 60, 100 and 140 km/h: gain and phase of the yaw "
            "rate and of the lateral acceleration per steering-wheel angle.")


def _transmissibility(v) -> str:
    from vdlab.analysis import vertical as vert

    modes = [vert.quarter_car_modes(vert.quarter_car(v, axle)) for axle in ("front", "rear")]
    return (f"Quarter car of the front and the rear corner: body transmissibility `|z_s / z_r|` and dynamic tire "
            f"load per unit road displacement against frequency; body modes {modes[0].body_frequency:.2f} and "
            f"{modes[1].body_frequency:.2f} Hz, wheel hop {modes[0].wheel_hop_frequency:.1f} and "
            f"{modes[1].wheel_hop_frequency:.1f} Hz (front, rear).")


FIGURES: dict[str, TheoryFigure] = {f.name: f for f in (
    TheoryFigure("tire_curves", "Tire characteristics", "tires", "tire_curves", _tire_curves),
    TheoryFigure("friction_ellipse", "Combined slip and friction ellipse", "tires", "friction_ellipse",
                 _friction_ellipse),
    TheoryFigure("road_loads", "Road loads against speed", "aero", "road_loads", _road_loads),
    TheoryFigure("performance", "Performance diagram", "performance", "performance_diagram", _performance),
    TheoryFigure("braking", "Braking distribution", "braking", "braking_diagram", _braking),
    TheoryFigure("lateral_limits", "Curve limits and steady-state response", "lateral", "lateral_limits",
                 _lateral_limits),
    TheoryFigure("frequency_response", "Bicycle-model frequency response", "lateral",
                 "bicycle_frequency_response", _frequency_response),
    TheoryFigure("transmissibility", "Quarter-car transmissibility", "vertical", "quarter_car_transmissibility",
                 _transmissibility),
)}


# ------------------------------------------------------------------ drawing and cache

def vehicle_phrase(vehicle) -> str:
    """The caption's words for the vehicle: its class, its library name and its description."""
    from vdlab.params import DEFAULT_VEHICLE

    info = vehicle.data.info
    default = ", the default library vehicle" if vehicle.name == DEFAULT_VEHICLE else ""
    return html.escape(f"the {info.vehicle_class} `{vehicle.name}`{default} ({info.description})", quote=False)


def _declared(name: str) -> TheoryFigure:
    if name not in FIGURES:
        raise InputError([Problem("figure", f"unknown theory figure {name!r}; known: {', '.join(FIGURES)}",
                                  name)])
    return FIGURES[name]


def _cache_key(name: str, vehicle_name: str, digest: str) -> str:
    import matplotlib

    return hashlib.sha256(f"{name}\n{vehicle_name}\n{matplotlib.__version__}\n{digest}".encode()).hexdigest()[:16]


def drawn_figure(name: str, cache: Path, digest: str, vehicle_name: str | None = None) -> DrawnFigure:
    """The figure ``name`` of :data:`FIGURES` drawn for ``vehicle_name`` (default
    :data:`vdlab.DEFAULT_VEHICLE`) as ``NAME.png`` and ``NAME.svg`` in ``cache/NAME-KEY/``, or taken from there
    when KEY (``digest``, the vehicle, Matplotlib's version) has not changed. An unknown name is an
    :class:`~vdlab.errors.InputError` that lists the known ones."""
    import matplotlib

    from vdlab.params import DEFAULT_VEHICLE, load_vehicle

    figure = _declared(name)
    vehicle_name = vehicle_name or DEFAULT_VEHICLE
    cache = Path(cache)
    out = cache / f"{name}-{_cache_key(name, vehicle_name, digest)}"
    meta = out / "figure.json"
    if not meta.is_file():
        vehicle = load_vehicle(vehicle_name)
        from vdlab.plots import diagrams

        draw = getattr(diagrams, figure.draw)
        caption = f"{figure.shows(vehicle)} Vehicle: {vehicle_phrase(vehicle)}."
        cache.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=cache))
        fig = draw(vehicle)
        with matplotlib.rc_context({"svg.hashsalt": "vdlab-manual"}):  # the same SVG for the same figure
            fig.savefig(work / f"{name}.png", dpi=DPI)
            fig.savefig(work / f"{name}.svg", format="svg", metadata={"Date": None})
        (work / "figure.json").write_text(json.dumps({"caption": caption, "vehicle": vehicle_name}),
                                          encoding="utf-8")
        for old in cache.glob(f"{name}-*"):
            shutil.rmtree(old, ignore_errors=True)
        try:
            work.rename(out)  # whole figures only: a build stopped while drawing leaves no half cache entry
        except OSError:  # another build drew it meanwhile
            shutil.rmtree(work, ignore_errors=True)
    caption = json.loads(meta.read_text(encoding="utf-8"))["caption"]
    return DrawnFigure(figure, vehicle_name, out / f"{name}.png", out / f"{name}.svg", caption)


def figure_markdown(drawn: DrawnFigure, folder: str) -> str:
    """The figure as the page shows it: the PNG (in ``folder``, relative to the page), its caption and the link
    to its SVG under it (Markdown in HTML, the ``md_in_html`` extension)."""
    f = drawn.figure
    png, svg = f"{folder}/{drawn.png.name}", f"{folder}/{drawn.svg.name}"
    source = (f"Drawn by `vdlab.plots.diagrams.{f.draw}` when the manual is built; "
              f"`vdlab theory {f.command} {drawn.vehicle}` writes it as `{drawn.png.name}`.")
    return (f'<figure class="vdlab-figure" id="figure-{f.name.replace("_", "-")}" markdown="1">\n\n'
            f"![{f.title}]({png})\n\n"
            f'<figcaption markdown="span">**{f.title}.** {drawn.caption} {source} '
            f'[SVG]({svg} "{drawn.svg.name}: the figure as vector graphics")</figcaption>\n\n'
            f"</figure>\n")
