"""The diagrams of the theory: performance, braking distribution, lateral limits,
bicycle-model frequency response, quarter-car transmissibility, tire curves and friction ellipse,
road loads.

Each function draws the numbers of :mod:`vdlab.analysis` (it computes nothing
new) and returns a :class:`matplotlib.figure.Figure` built without pyplot, so
it works in scripts, notebooks and servers alike. Display units: km/h, deg,
kN, % of grade; the calculators stay in SI.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from vdlab.plots.timeseries import literal

__all__ = ["performance_diagram", "braking_diagram", "braking_distribution_diagram", "lateral_limits",
           "bicycle_frequency_response", "quarter_car_transmissibility", "tire_curves", "friction_ellipse",
           "road_loads"]

KMH = 3.6


def _figure(rows: int, cols: int, width: float = 11.0, height: float = 4.5):
    fig = Figure(figsize=(width, height * rows / (1 if rows == 1 else 1.6)), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def performance_diagram(vehicle, friction: float = 1.0, torque: str = "curve") -> Figure:
    """Tractive force per gear and resistance for grades 0-30 % vs speed, with the adhesion limit and
    top speed; the engine's power and torque; the 0-100 km/h run."""
    from vdlab.analysis import performance as perf

    d = perf.performance_diagram(vehicle, friction=friction, torque=torque)
    top = perf.max_speed(vehicle, torque)
    fig, ax = _figure(1, 3, 15.0)
    a = ax[0, 0]
    v = d.speed * KMH
    for k, ft in enumerate(d.tractive_force, start=1):
        a.plot(v, ft / 1e3, label=f"gear {k}")
    for grade, r in zip(d.grades, d.resistance):
        a.plot(v, r / 1e3, "k--", lw=0.8)
        j = int(np.argmin(np.abs(r - np.nanmax(d.tractive_force) * 0.9))) if grade else len(v) - 1
        a.annotate(f"{grade * 100:.0f} %", (v[j], r[j] / 1e3), fontsize=8)
    a.axhline(d.adhesion_limit / 1e3, color="r", lw=1, label=f"adhesion, μ = {d.friction:g}")
    a.plot([top.speed * KMH], [float(perf.driving_resistance(vehicle, top.speed)) / 1e3], "ko")
    a.annotate(f"  v_max {top.speed * KMH:.1f} km/h (gear {top.gear})",
               (top.speed * KMH, float(perf.driving_resistance(vehicle, top.speed)) / 1e3), fontsize=8)
    a.set(xlabel="speed [km/h]", ylabel="force at the wheels [kN]", title=f"Performance diagram ({d.source})",
          ylim=(0, 1.1 * np.nanmax(d.tractive_force) / 1e3))
    a.legend(fontsize=7)
    e = perf.engine_curves(vehicle, torque=torque)
    b = ax[0, 1]
    rpm = e.speed * 30 / np.pi
    b.plot(rpm, e.power / 1e3, "C0", label="power [kW]")
    b.plot(rpm, e.torque, "C1", label=f"torque [N m] ({e.source})")
    b.plot(e.table_speed * 30 / np.pi, e.table_torque, "C1o", ms=4, label="torque table")
    b.set(xlabel="engine speed [rpm]", title="Full-load engine curves")
    b.legend(fontsize=7)
    run = perf.acceleration_run(vehicle, friction=friction, torque=torque)
    c = ax[0, 2]
    c.plot(run.time, run.speed * KMH)
    c.set(xlabel="time [s]", ylabel="speed [km/h]",
          title=f"0-100 km/h: {run.time_to_target:.2f} s, {run.distance_to_target:.0f} m")
    for s in run.shift_speeds:
        c.axhline(s * KMH, color="0.8", lw=0.6)
    return fig


def braking_distribution_diagram(geometry, brakes, title: str = "Braking distribution",
                                 max_deceleration: float = 1.2, frictions=(0.2, 0.4, 0.6, 0.8, 1.0, 1.2)) -> Figure:
    """Fbr vs Fbf: ideal curve, installed line, lines of constant z and μ, knee point, intersections;
    beside it the adhesion utilisation of each axle vs deceleration."""
    from vdlab.analysis import braking as br

    P = geometry.weight
    z = np.linspace(0, max(max_deceleration, max(frictions)), 300)
    fbf, fbr = br.ideal_brake_forces(geometry, z)
    fig, ax = _figure(1, 2, 13.0, 5.5)
    a = ax[0, 0]
    a.plot(fbf / 1e3, fbr / 1e3, "k", lw=2, label="ideal")
    pedal = np.linspace(0, float(brakes.pedal_for(z[-1] * P)), 300)
    inf, inr = brakes.forces(pedal)
    a.plot(inf / 1e3, inr / 1e3, "C0", lw=2, label=f"installed ({brakes.distribution})")
    xmax = float(fbf[-1]) * 1.05
    for zz in np.arange(0.1, z[-1] + 1e-9, 0.1):
        a.plot([0, zz * P / 1e3], [zz * P / 1e3, 0], color="0.85", lw=0.6)
    xs = np.linspace(0, xmax, 50)
    for mu in frictions:
        a.plot(xs / 1e3, br.front_lock_line(geometry, mu, xs) / 1e3, "C3:", lw=0.8)
        a.plot(xs / 1e3, br.rear_lock_line(geometry, mu, xs) / 1e3, "C2:", lw=0.8)
        fz = br.ideal_brake_forces(geometry, mu)
        a.annotate(f"μ={mu:g}", (float(fz[0]) / 1e3, float(fz[1]) / 1e3), fontsize=7)
    if brakes.distribution == "valve":
        kf, kr = brakes.forces(brakes.valve_knee)
        a.plot([float(kf) / 1e3], [float(kr) / 1e3], "C0s", label=f"valve knee ({brakes.valve_knee:g} pedal)")
    for zc in br.critical_decelerations(geometry, brakes, z[-1]):
        cf, cr = br.ideal_brake_forces(geometry, zc)
        a.plot([float(cf) / 1e3], [float(cr) / 1e3], "ko")
        a.annotate(f"  z = {zc:.3f} g", (float(cf) / 1e3, float(cr) / 1e3), fontsize=8)
    a.set(xlim=(0, xmax / 1e3), ylim=(0, float(np.max(fbr)) * 1.4 / 1e3), xlabel="front brake force Fbf [kN]",
          ylabel="rear brake force Fbr [kN]", title=title)
    a.plot([], [], "C3:", label="front lock at μ")
    a.plot([], [], "C2:", label="rear lock at μ")
    a.plot([], [], color="0.85", label="constant deceleration")
    a.legend(fontsize=7, loc="upper right")
    b = ax[0, 1]
    zu = np.linspace(0.02, z[-1], 200)
    use = br.adhesion_utilisation(geometry, brakes, zu)
    b.plot(zu, use.front, "C3", label="front")
    b.plot(zu, use.rear, "C2", label="rear")
    b.plot(zu, zu, "k--", lw=0.8, label="ideal (f = z)")
    b.set(xlabel="deceleration z [g]", ylabel="adhesion utilisation f = Fb/Fz [-]", ylim=(0, 1.5 * z[-1]),
          title="Adhesion utilisation")
    b.legend(fontsize=8)
    return fig


def braking_diagram(vehicle) -> Figure:
    """:func:`braking_distribution_diagram` of ``vehicle``'s geometry and installed brakes."""
    from vdlab.analysis import braking as br

    return braking_distribution_diagram(br.BrakingGeometry.from_vehicle(vehicle), br.installed_brakes(vehicle),
                                        title=literal(f"Braking distribution: {vehicle.name}"))


def lateral_limits(vehicle, frictions=(0.3, 0.6, 0.9, 1.1), bank_angle: float = 0.0) -> Figure:
    """Skid and rollover speeds vs curve radius; steady-state yaw-rate gain and U vs speed."""
    from vdlab.analysis import lateral as lat

    R = np.linspace(10, 500, 200)
    ssf = lat.static_stability_factor(vehicle)
    fig, ax = _figure(1, 2, 12.0)
    a = ax[0, 0]
    for mu in frictions:
        a.plot(R, [lat.skid_speed(r, mu, bank_angle) * KMH for r in R], label=f"skid, μ = {mu:g}")
    a.plot(R, [lat.rollover_speed(r, ssf, bank_angle) * KMH for r in R], "k--", label=f"rollover, SSF {ssf:.2f}")
    a.set(xlabel="curve radius [m]", ylabel="speed [km/h]",
          title=f"Curve limits (bank {np.degrees(bank_angle):.1f} deg)")
    a.legend(fontsize=8)
    model = lat.bicycle_model(vehicle)
    u = np.linspace(1, 60, 200)
    g = lat.steady_state_gains(model, u)
    b = ax[0, 1]
    b.plot(u * KMH, g.yaw_rate, label="yaw-rate gain r/δ_H [1/s]")
    U = lat.understeer_gradient(model)
    ch = lat.characteristic_speed(model)
    if np.isfinite(ch.speed):
        b.axvline(ch.speed * KMH, color="0.6", ls="--", label=f"{ch.kind} speed {ch.speed * KMH:.0f} km/h")
    b.set(xlabel="speed [km/h]", title=f"Bicycle model: U = {lat.understeer_deg_per_g(U):.2f} deg/g")
    b.legend(fontsize=8)
    return fig


def bicycle_frequency_response(vehicle, speeds=(60 / KMH, 100 / KMH, 140 / KMH)) -> Figure:
    """Gain and phase of yaw rate and lateral acceleration per steering-wheel angle vs frequency."""
    from vdlab.analysis import lateral as lat

    model = lat.bicycle_model(vehicle)
    f = np.geomspace(0.05, 5, 300)
    fig, ax = _figure(2, 2, 12.0)
    for u in speeds:
        r = lat.frequency_response(model, u, f)
        lab = f"{u * KMH:.0f} km/h"
        ax[0, 0].semilogx(f, r.yaw_rate_gain, label=lab)
        ax[1, 0].semilogx(f, np.degrees(r.yaw_rate_phase), label=lab)
        ax[0, 1].semilogx(f, r.lateral_acceleration_gain / 9.81 * np.pi / 180 * 100, label=lab)
        ax[1, 1].semilogx(f, np.degrees(r.lateral_acceleration_phase), label=lab)
    ax[0, 0].set(ylabel="r/δ_H [1/s]", title="Yaw rate / steering-wheel angle")
    ax[0, 1].set(ylabel="a_y/δ_H [g per 100 deg]", title="Lateral acceleration / steering-wheel angle")
    for a in ax[1]:
        a.set(xlabel="frequency [Hz]", ylabel="phase [deg]")
    ax[0, 0].legend(fontsize=8)
    return fig


def quarter_car_transmissibility(vehicle) -> Figure:
    """Body transmissibility |z_s/z_r| and dynamic tire load per unit road input, front and rear."""
    from vdlab.analysis import vertical as vert

    f = np.geomspace(0.1, 30, 400)
    fig, ax = _figure(1, 2, 12.0)
    for axle in ("front", "rear"):
        qc = vert.quarter_car(vehicle, axle)
        modes = vert.quarter_car_modes(qc)
        t = vert.transmissibility(qc, f)
        ax[0, 0].loglog(f, t.body, label=f"{axle}: {modes.body_frequency:.2f} / {modes.wheel_hop_frequency:.1f} Hz")
        ax[0, 1].loglog(f, t.dynamic_tire_load / 1e3, label=axle)
    ax[0, 0].set(xlabel="frequency [Hz]", ylabel="|z_s / z_r| [-]", title="Quarter car: body transmissibility")
    ax[0, 1].set(xlabel="frequency [Hz]", ylabel="|F_z,dyn / z_r| [kN/m]", title="Dynamic tire load")
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].legend(fontsize=8)
    return fig


def tire_curves(vehicle, wheel: str = "fl") -> Figure:
    """Fx(κ), Fy(α) and Mz(α) of one of ``vehicle``'s tires at 0.5, 1 and 1.5 × its static load."""
    from vdlab.analysis import tire_theory as tt

    c = tt.tire_curves(vehicle, wheel)
    fig, ax = _figure(1, 3, 15.0)
    for j, fz in enumerate(c.loads):
        lab = f"Fz = {fz / 1e3:.2f} kN"
        ax[0, 0].plot(c.kappa * 100, c.fx[j] / 1e3, label=lab)
        ax[0, 1].plot(np.degrees(c.alpha), c.fy[j] / 1e3, label=lab)
        ax[0, 2].plot(np.degrees(c.alpha), c.mz[j], label=lab)
    ax[0, 0].set(xlabel="longitudinal slip κ [%]", ylabel="Fx [kN]", title=f"Tire {wheel}: Fx")
    ax[0, 1].set(xlabel="slip angle α [deg]", ylabel="Fy [kN]", title="Fy (ISO-W)")
    ax[0, 2].set(xlabel="slip angle α [deg]", ylabel="Mz [N m]", title="Aligning moment")
    ax[0, 0].legend(fontsize=8)
    return fig


def friction_ellipse(vehicle, wheel: str = "fl") -> Figure:
    """Combined slip of one of ``vehicle``'s tires at its static load: lateral force against longitudinal
    force for constant slip angles over κ from the locked to the spinning wheel, inside the friction ellipse
    of its pure-slip peaks."""
    from vdlab.analysis import tire_theory as tt

    c = tt.combined_slip(vehicle, wheel)
    fig, ax = _figure(1, 1, 7.0, 4.8)
    a = ax[0, 0]
    t = np.linspace(0, np.pi, 181)  # the half of the turn the positive slip angles give
    a.plot(c.fx_peak * np.cos(t) / 1e3, c.fy_peak * np.sin(t) / 1e3, "k--", lw=1,
           label=f"friction ellipse μx Fz = {c.fx_peak / 1e3:.2f}, μy Fz = {c.fy_peak / 1e3:.2f} kN")
    for j, alpha in enumerate(c.alpha):
        a.plot(c.fx[j] / 1e3, -c.fy[j] / 1e3, label=f"α = {np.degrees(alpha):g} deg")
    a.axhline(0, color="0.8", lw=0.6)
    a.axvline(0, color="0.8", lw=0.6)
    a.set(xlabel="longitudinal force Fx [kN] (braking < 0 < driving)", ylabel="lateral force −Fy [kN] (ISO-W)",
          title=f"Tire {wheel}: combined slip at Fz = {c.load / 1e3:.2f} kN, κ from −1 to 1",
          ylim=(-0.45 * c.fy_peak / 1e3, 1.1 * c.fy_peak / 1e3), aspect="equal")
    a.legend(fontsize=7, loc="lower center", ncol=2)
    return fig


def road_loads(vehicle) -> Figure:
    """Aerodynamic drag, rolling resistance and their power vs speed (lift when given)."""
    from vdlab.analysis import aero, resistance

    v = np.linspace(0, 250 / KMH, 200)
    a = aero.aero_forces(vehicle, v)
    r = resistance.rolling_resistance(vehicle, v)
    fig, ax = _figure(1, 2, 12.0)
    ax[0, 0].plot(v * KMH, a.drag, label="drag ½ρCxAf v²")
    ax[0, 0].plot(v * KMH, r.force, label="rolling (f0 + fv v²) m g")
    ax[0, 0].plot(v * KMH, a.drag + r.force, "k", label="total")
    if a.has_lift:
        ax[0, 0].plot(v * KMH, a.lift_front, ":", label="lift front")
        ax[0, 0].plot(v * KMH, a.lift_rear, ":", label="lift rear")
    ax[0, 0].set(xlabel="speed [km/h]", ylabel="force [N]", title="Road loads")
    ax[0, 1].plot(v * KMH, a.drag_power / 1e3, label="drag")
    ax[0, 1].plot(v * KMH, r.power / 1e3, label="rolling")
    ax[0, 1].plot(v * KMH, (a.drag_power + r.power) / 1e3, "k", label="total")
    ax[0, 1].set(xlabel="speed [km/h]", ylabel="power [kW]", title="Power absorbed")
    for x in ax[0]:
        x.legend(fontsize=8)
    return fig
