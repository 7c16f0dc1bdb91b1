"""``vdlab theory``: the analytical calculators of each course unit on a vehicle.

``vdlab theory performance|braking|lateral|vertical|tires|aero VEHICLE [--out DIR]``
prints the numbers as tables (km/h, deg, %) and writes the unit's figures as
PNG into DIR (default ``out/theory/<vehicle>``). Bad input (unknown vehicle,
unknown topic, bad option) prints a clear message and exits with status 2.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import numpy as np
import typer
from rich.table import Table

from vdlab.cli.errors import fail
from vdlab.cli.outputs import default_folder, make_folder
from vdlab.cli.terminal import console, safe
from vdlab.errors import InputError
from vdlab.io.files import atomic_path

__all__ = ["theory_app"]

theory_app = typer.Typer(help="Analytical theory of each course unit: numbers and diagrams.",
                         no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)
_out = console()
KMH = 3.6

OutOption = typer.Option(None, "--out", help="Folder for the PNG figures (default out/theory/<vehicle>).")
VehicleArg = typer.Argument(..., help="Library vehicle name or path of a vehicle TOML file.")




def _run(vehicle_name: str, out: Optional[Path], body) -> None:
    """Load the vehicle, run ``body(vehicle) -> {name: figure}``, save the figures."""
    from vdlab.params import load_vehicle

    try:
        vehicle = load_vehicle(vehicle_name)
        figures = body(vehicle)
    except InputError as exc:
        fail(exc)
        return
    folder = Path(out) if out is not None else default_folder("theory", name=vehicle.name)
    try:
        make_folder(folder)
    except InputError as exc:
        fail(exc)
    for name, fig in figures.items():
        path = folder / f"{name}.png"
        with atomic_path(path) as tmp:  # whole figures only, even on Ctrl-C
            fig.savefig(tmp, dpi=110)
        _out.print(f"wrote {safe(path)}", highlight=False, soft_wrap=True)


def _table(title: str, rows, headers=("quantity", "value")) -> None:
    """Print a table; its title (which names the vehicle) and cells are plain text, never markup."""
    t = Table(title=safe(title), title_justify="left")
    for h in headers:
        t.add_column(safe(h), justify="left" if h == headers[0] else "right")
    for row in rows:
        t.add_row(*[safe(x, 2000) for x in row])
    _out.print(t)


@theory_app.command()
def performance(vehicle: str = VehicleArg, out: Optional[Path] = OutOption,
                friction: float = typer.Option(1.0, help="Road friction μ for the adhesion limit."),
                torque: str = typer.Option("curve", help="Full-load torque: 'curve' (the model's, through the table's "
                                                        "points) or 'table' (straight lines).")):
    """Performance diagram, top speed, gradeability per gear and 0-100 km/h."""
    from vdlab.analysis import performance as perf
    from vdlab.plots import diagrams

    def body(v):
        top = perf.max_speed(v, torque)
        run = perf.acceleration_run(v, friction=friction, torque=torque)
        eng = perf.engine_curves(v, torque=torque)
        _table(f"{v.name}: longitudinal performance (torque {torque})", [
            ("maximum speed", f"{top.speed * KMH:.1f} km/h in gear {top.gear} ({top.limited_by})"),
            ("engine speed at v_max", f"{top.engine_speed * 30 / math.pi:.0f} rpm"),
            ("0-100 km/h", f"{run.time_to_target:.2f} s, {run.distance_to_target:.0f} m"),
            ("upshifts at", ", ".join(f"{s * KMH:.0f}" for s in run.shift_speeds) + " km/h"),
            (f"adhesion limit (μ = {friction:g})", f"{perf.adhesion_limit(v, friction):.0f} N"),
            ("max power", f"{eng.max_power / 1e3:.1f} kW at {eng.max_power_speed * 30 / math.pi:.0f} rpm"),
            ("max torque", f"{eng.max_torque:.0f} N m at {eng.max_torque_speed * 30 / math.pi:.0f} rpm"),
        ])
        _table("maximum gradient per gear", [
            (g.gear, f"{g.engine_grade * 100:.1f} %", f"{math.degrees(math.atan(g.engine_grade)):.1f} deg",
             f"{g.speed * KMH:.0f} km/h",
             f"{g.adhesion_grade * 100:.1f} %", g.limited_by, f"{perf.rotating_mass_factor(v, g.gear):.3f}")
            for g in perf.max_gradient(v, friction, torque)],
            headers=("gear", "grade (engine)", "angle", "at", "grade (adhesion)", "limited by", "mass factor δ"))
        return {"performance": diagrams.performance_diagram(v, friction, torque)}

    _run(vehicle, out, body)


@theory_app.command()
def braking(vehicle: str = VehicleArg, out: Optional[Path] = OutOption,
            speed: float = typer.Option(100.0, help="Initial speed for the stopping distance [km/h]."),
            reaction_time: float = typer.Option(1.0, help="Driver reaction time [s]."),
            build_up_time: float = typer.Option(0.2, help="Brake build-up time [s].")):
    """Ideal and installed braking distribution, lock order, efficiency, stopping distance."""
    from vdlab.analysis import braking as br
    from vdlab.plots import diagrams

    def body(v):
        geo, brakes = br.BrakingGeometry.from_vehicle(v), br.installed_brakes(v)
        crit = br.critical_decelerations(geo, brakes)
        _table(f"{v.name}: braking ({brakes.distribution} distribution)", [
            ("front / rear brake force at full pedal",
             f"{brakes.front_force_full:.0f} / {brakes.rear_force_full:.0f} N"),
            ("critical deceleration(s)", ", ".join(f"{z:.3f} g" for z in crit) or "none below 2 g"),
        ])
        rows = []
        for mu in (0.2, 0.4, 0.6, 0.8, 1.0):
            o = br.lock_order(geo, brakes, mu)
            s = br.stopping_distance_on(v, speed / KMH, mu, reaction_time, build_up_time)
            rows.append((f"{mu:g}", o.first.axle, f"{o.first.deceleration:.3f} g", f"{o.efficiency * 100:.1f} %",
                         f"{s.total:.1f} m"))
        _table(f"lock order and stopping distance from {speed:g} km/h", rows,
               headers=("μ", "locks first", "at", "efficiency", "stopping distance"))
        return {"braking": diagrams.braking_diagram(v)}

    _run(vehicle, out, body)


@theory_app.command()
def lateral(vehicle: str = VehicleArg, out: Optional[Path] = OutOption,
            radius: float = typer.Option(100.0, help="Curve radius for the speed limits [m]."),
            bank: float = typer.Option(0.0, help="Bank angle of the curve [deg]."),
            speed: float = typer.Option(100.0, help="Speed for the gains [km/h].")):
    """Skid and rollover limits, understeer gradient, characteristic speed, gains."""
    from vdlab.analysis import lateral as lat
    from vdlab.plots import diagrams

    def body(v):
        c = lat.cornering_stiffness(v)
        m = lat.bicycle_model(v, c)
        U = lat.understeer_gradient(m)
        ch = lat.characteristic_speed(m)
        g = lat.steady_state_gains(m, [speed / KMH])
        fr = lat.frequency_response(m, speed / KMH, [0.0])
        _table(f"{v.name}: lateral dynamics", [
            ("cornering stiffness front / rear (axle)", f"{c.front:.0f} / {c.rear:.0f} N/rad ({c.source})"),
            ("understeer gradient", f"{lat.understeer_deg_per_g(U):.2f} deg/g ({U * 1e3:.3f} mrad per m/s²)"),
            (f"{ch.kind} speed", f"{ch.speed * KMH:.1f} km/h"),
            (f"yaw-rate gain r/δ_H at {speed:g} km/h", f"{g.yaw_rate[0]:.4f} 1/s"),
            (f"lateral-acceleration gain at {speed:g} km/h", f"{g.lateral_acceleration[0] / 9.81 * math.pi / 180 * 100:.3f} g per 100 deg"),
            ("yaw mode", f"{fr.natural_frequency:.2f} Hz, ζ = {fr.damping_ratio:.2f}"),
            ("static stability factor t/2h", f"{lat.static_stability_factor(v):.3f}"),
        ])
        rows = []
        for mu in (0.3, 0.6, 0.9, 1.1):
            cl = lat.curve_limits(v, radius, mu, math.radians(bank))
            rows.append((f"{mu:g}", f"{cl.skid_speed * KMH:.1f} km/h", f"{cl.rollover_speed * KMH:.1f} km/h",
                         cl.limited_by))
        _table(f"curve limits, R = {radius:g} m, bank {bank:g} deg", rows,
               headers=("μ", "skid speed", "rollover speed", "first limit"))
        return {"lateral_limits": diagrams.lateral_limits(v, bank_angle=math.radians(bank)),
                "frequency_response": diagrams.bicycle_frequency_response(v)}

    _run(vehicle, out, body)


@theory_app.command()
def vertical(vehicle: str = VehicleArg, out: Optional[Path] = OutOption,
             road: str = typer.Option("C", help="ISO 8608 road class A..H."),
             speed: float = typer.Option(80.0, help="Speed on the road [km/h].")):
    """Quarter car, pitch-bounce, ISO 8608 road response and ISO 2631-1 comfort."""
    from vdlab.analysis import vertical as vert
    from vdlab.plots import diagrams

    def body(v):
        rows = []
        for axle in ("front", "rear"):
            qc = vert.quarter_car(v, axle)
            md = vert.quarter_car_modes(qc)
            rc = vert.ride_comfort(qc, speed / KMH, road)
            rows.append((axle, f"{qc.sprung_mass:.0f} / {qc.unsprung_mass:.0f} kg", f"{qc.damping:.0f} N s/m",
                         f"{md.body_frequency:.2f} Hz (ζ {md.body_damping_ratio:.2f})",
                         f"{md.wheel_hop_frequency:.1f} Hz (ζ {md.wheel_hop_damping_ratio:.2f})",
                         f"{rc.rms_body_acceleration:.3f}", f"{rc.weighted_rms_acceleration:.3f}",
                         "; ".join(rc.comfort)))
        _table(f"{v.name}: quarter car on ISO 8608 class {road} at {speed:g} km/h", rows,
               headers=("axle", "sprung / unsprung", "damping", "body", "wheel hop", "rms a [m/s²]",
                        "a_w (Wk) [m/s²]", "ISO 2631-1 reaction"))
        pb = vert.pitch_bounce(v)
        _table("pitch and bounce (Gillespie ch. 5)", [
            ("bounce", f"{pb.bounce_frequency:.2f} Hz", f"{pb.bounce_node:+.2f} m"),
            ("pitch", f"{pb.pitch_frequency:.2f} Hz", f"{pb.pitch_node:+.2f} m")],
            headers=("mode", "frequency", "oscillation centre (ahead of CG +)"))
        return {"transmissibility": diagrams.quarter_car_transmissibility(v)}

    _run(vehicle, out, body)


@theory_app.command()
def tires(vehicle: str = VehicleArg, out: Optional[Path] = OutOption):
    """Tire characteristics and friction ellipse at the static loads, and rolling resistance."""
    from vdlab.analysis import resistance, tire_theory
    from vdlab.plots import diagrams

    def body(v):
        rows = [(t.axle, t.model, f"{t.load:.0f} N", f"{t.cornering_stiffness:.0f} N/rad",
                 f"{t.cornering_coefficient * math.pi / 180:.3f} /deg", f"{t.slip_stiffness:.0f} N",
                 f"{t.mu_x:.3f}", f"{t.mu_y:.3f}", f"{math.degrees(t.alpha_peak):.1f} deg")
                for t in tire_theory.axle_tires(v)]
        _table(f"{v.name}: tires at the static loads", rows,
               headers=("axle", "model", "load", "Cα", "Cα/Fz", "Cκ", "μx", "μy", "α at peak"))
        sp = np.array([0, 50, 100, 150, 200]) / KMH
        rr = resistance.rolling_resistance(v, sp)
        _table("rolling resistance f = f0 + fv v²", [
            (f"{s * KMH:.0f} km/h", f"{f:.4f}", f"{F:.0f} N", f"{P / 1e3:.2f} kW")
            for s, f, F, P in zip(rr.speed, rr.coefficient, rr.force, rr.power)],
            headers=("speed", "f", "force", "power"))
        return {"tire_curves": diagrams.tire_curves(v), "friction_ellipse": diagrams.friction_ellipse(v)}

    _run(vehicle, out, body)


@theory_app.command()
def aero(vehicle: str = VehicleArg, out: Optional[Path] = OutOption):
    """Aerodynamic drag, drag power and lift versus speed."""
    from vdlab.analysis import aero as aer
    from vdlab.plots import diagrams

    def body(v):
        sp = np.array([50, 100, 130, 150, 200]) / KMH
        a = aer.aero_forces(v, sp)
        r = v.data.resistances
        _table(f"{v.name}: aerodynamics (ρ = {r.air_density:g} kg/m³, Cx = {r.drag_coefficient:g}, "
               f"Af = {r.frontal_area:g} m²)", [
            (f"{s * KMH:.0f} km/h", f"{D:.0f} N", f"{P / 1e3:.2f} kW", f"{lf:.0f} / {lr:.0f} N")
            for s, D, P, lf, lr in zip(a.speed, a.drag, a.drag_power, a.lift_front, a.lift_rear)],
            headers=("speed", "drag", "drag power", "lift front / rear"))
        return {"road_loads": diagrams.road_loads(v)}

    _run(vehicle, out, body)
