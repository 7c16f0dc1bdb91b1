"""Longitudinal performance: performance diagram, top speed, gradeability, acceleration.

Sources: Wong, *Theory of Ground Vehicles*, 4th ed., ch. 3 (§3.1 maximum
tractive effort and the driven axle's adhesion limit, §3.3 power plant and
transmission, §3.4 acceleration time and distance, gradability, mass factor);
Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 2 (acceleration
performance, the effective mass of the rotating parts).

Symbols inside: m mass, g = 9.81 m/s², r the driven wheels' effective rolling
radius R_e at the static load (:func:`vdlab.params.derived.effective_rolling_radius`,
the tire kernel's own radius), used both for v = ω r and Ft = T/r: the
model's wheels roll on R_e (slip speed v − ω R_e) and their torque balance
I ω̇ = T − Fx R_e has R_e as the lever arm (:mod:`vdlab.model.wheels`,
``derivatives.stage_actuators``), so the free-rolling wheel gives exactly
these two relations,
i_k the gear ratio, i_0 the final drive, η_k the driveline efficiency,
T(ω) the engine's full-load torque, f = f0 + fv v², θ the road angle.

.. math::

    F_t = \\frac{T(\\omega_e)\\,i_k i_0 \\eta_k}{r},\\quad \\omega_e = \\frac{v\\,i_k i_0}{r},\\qquad
    R = m g (f\\cos\\theta + \\sin\\theta) + \\tfrac12\\rho C_x A_f v^2

An electric drive (``[electric_drive]``) has one gear, its reduction ``i`` (``i_0 = 1``, ``η`` the
reduction's efficiency), and its envelope T(ω) = min(T_max, P_max/ω) from standstill to its largest speed
(Ehsani, *Modern Electric, Hybrid Electric and Fuel Cell Vehicles*, §4.1), faded over the last 2 % as the
model does (:func:`vdlab.model.electric.motor_torque_limit`); no clutch slips at the launch, and the
rotor adds ``i² I_r`` per motor to the mass factor.

The full-load torque is the model's curve by default (``torque="curve"``: the
table's monotone cubic interpolant, :func:`vdlab.params.derived.full_load_curve`,
which the compiled model evaluates too), or the table read as straight lines
between its points (``torque="table"``); both are used only between the
table's lowest speed and min(table's highest speed, rev limit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.analysis import check_array, check_choice, check_positive
from vdlab.analysis.aero import drag_force
from vdlab.analysis.resistance import rolling_resistance_coefficient
from vdlab.errors import InputError, Problem
from vdlab.model.electric import motor_torque_limit
from vdlab.params.derived import G, full_load_curve
from vdlab.params.drivetrain import drive_layout, final_drive_ratio, gear_ratios

__all__ = [
    "EngineCurves", "PerformanceDiagram", "MaxSpeed", "GradeLimit", "AccelerationRun",
    "TORQUE_SOURCES", "wheel_radius", "engine_speed_range", "engine_torque", "engine_curves",
    "tractive_force", "gear_speed_range", "driving_resistance", "adhesion_limit", "performance_diagram",
    "max_speed", "max_gradient", "adhesion_gradient", "rotating_mass_factor", "speed_time_distance",
    "acceleration_run",
]

TORQUE_SOURCES = ("curve", "table")


@dataclass(frozen=True)
class EngineCurves:
    """Full-load torque [N m] and power [W] versus engine speed [rad/s].

    table_speed/table_torque: the vehicle's table; max_power [W] at max_power_speed
    [rad/s], max_torque [N m] at max_torque_speed [rad/s], all of the chosen curve.
    """

    speed: np.ndarray
    torque: np.ndarray
    power: np.ndarray
    table_speed: np.ndarray
    table_torque: np.ndarray
    max_power: float
    max_power_speed: float
    max_torque: float
    max_torque_speed: float
    source: str


@dataclass(frozen=True)
class PerformanceDiagram:
    """Tractive force per gear and road resistance per grade versus speed.

    speed [m/s]; tractive_force [N], one row per gear (NaN where the engine speed is
    outside its range); grades tan θ [-]; resistance [N], one row per grade;
    adhesion_limit [N]: the driven axle's μ × dynamic load (load transfer included,
    see :func:`adhesion_limit`) at friction ``friction`` [-].
    """

    speed: np.ndarray
    tractive_force: np.ndarray
    grades: tuple[float, ...]
    resistance: np.ndarray
    adhesion_limit: float
    friction: float
    source: str


@dataclass(frozen=True)
class MaxSpeed:
    """Top speed on a level road: speed [m/s], gear (1-based), engine_speed [rad/s],
    limited_by: 'resistance' (the force balance Ft = R) or 'engine speed' (rev limit)."""

    speed: float
    gear: int
    engine_speed: float
    limited_by: str


@dataclass(frozen=True)
class GradeLimit:
    """Steepest climbable grade in one gear at a steady speed.

    gear (1-based); grade tan θ [-]: the limiting value, the lower of engine_grade and adhesion_grade;
    angle θ = atan(grade) [rad]; engine_grade [-]: the steepest grade the engine's tractive force holds,
    at speed [m/s]; adhesion_grade [-]: the driven axle's adhesion limit at the friction given;
    limited_by: 'engine' or 'adhesion' (whichever grade is lower).
    """

    gear: int
    grade: float
    angle: float
    speed: float
    engine_grade: float
    adhesion_grade: float
    limited_by: str


@dataclass(frozen=True)
class AccelerationRun:
    """Full-throttle standing start on a level road.

    speed [m/s], time [s], distance [m], gear (1-based, 0 while the clutch slips) on
    one grid; time_to_target [s] and distance_to_target [m] at target_speed [m/s];
    shift_speeds [m/s]: the speeds of the upshifts (ideal, instantaneous shifts).
    """

    speed: np.ndarray
    time: np.ndarray
    distance: np.ndarray
    gear: np.ndarray
    target_speed: float
    time_to_target: float
    distance_to_target: float
    shift_speeds: tuple[float, ...]


def _driven_axles(vehicle) -> tuple[str, ...]:
    drive = drive_layout(vehicle)
    return ("front", "rear") if drive == "all" else (drive,)


def wheel_radius(vehicle) -> float:
    """Effective rolling radius R_e of the driven wheels at their static load [m] (mean of the driven
    axles for all-wheel drive): the model's radius for v = ω R_e and for the lever arm of Fx."""
    d = vehicle.derived
    radius = {"front": d.effective_radius_front, "rear": d.effective_radius_rear}
    return float(np.mean([radius[a] for a in _driven_axles(vehicle)]))


def engine_speed_range(vehicle) -> tuple[float, float]:
    """Engine speeds [rad/s] where the full-load curve is used: table start to min(table end, rev limit)."""
    e = vehicle.data.engine
    if e is None:  # an electric drive: from standstill to the motor's largest speed
        return 0.0, float(vehicle.data.electric_drive.max_speed)
    return float(e.torque_curve_speed[0]), float(min(e.torque_curve_speed[-1], e.max_speed))


def engine_torque(vehicle, engine_speed, torque: str = "curve") -> np.ndarray:
    """Full-load engine torque [N m] at ``engine_speed`` [rad/s]; NaN outside the engine's range.

    ``torque``: 'curve' (the model's monotone cubic through the table's points) or 'table' (straight
    lines between the points).
    """
    check_choice("torque", torque, TORQUE_SOURCES)
    w = check_array("engine_speed", engine_speed)
    e = vehicle.data.engine
    if e is None:  # the motor's envelope, the model's own kernel (constant torque, then constant power)
        ed = vehicle.data.electric_drive
        t = np.array([motor_torque_limit(x, ed.peak_torque, ed.peak_power, ed.max_speed) for x in w.ravel()])
        t = t.reshape(w.shape)
    elif torque == "curve":
        t = full_load_curve(e)(w)  # PCHIP of the table (Fritsch & Carlson 1980), as the model
    else:
        t = np.interp(w, e.torque_curve_speed, e.torque_curve_torque)
    lo, hi = engine_speed_range(vehicle)
    return np.where((w >= lo - 1e-9) & (w <= hi + 1e-9), t, np.nan)


def engine_curves(vehicle, points: int = 300, torque: str = "curve") -> EngineCurves:
    """Full-load torque and power curves over the engine's range (``points`` samples)."""
    lo, hi = engine_speed_range(vehicle)
    w = np.linspace(lo, hi, int(points))
    t = engine_torque(vehicle, w, torque)
    p = t * w  # power = torque × angular speed
    e = vehicle.data.engine
    if e is None:  # the envelope's corners: standstill, base speed P_max / T_max, largest speed
        ed = vehicle.data.electric_drive
        table_speed = np.array([0.0, ed.peak_power / ed.peak_torque, ed.max_speed])
        table_torque = np.array([ed.peak_torque, ed.peak_torque, 0.0])
        # the peak power holds from the base speed on: the corner is its speed, standstill the peak torque's
        power_speed, torque_speed = ed.peak_power / ed.peak_torque, 0.0
    else:
        table_speed, table_torque = np.asarray(e.torque_curve_speed), np.asarray(e.torque_curve_torque)
        power_speed, torque_speed = float(w[p.argmax()]), float(w[t.argmax()])
    return EngineCurves(speed=w, torque=t, power=p, table_speed=table_speed,
                        table_torque=table_torque, max_power=float(p.max()),
                        max_power_speed=power_speed, max_torque=float(t.max()),
                        max_torque_speed=torque_speed, source=torque)


def _gear_index(vehicle, gear) -> int:
    n = len(gear_ratios(vehicle))
    if not isinstance(gear, (int, np.integer)) or not 1 <= gear <= n:
        raise InputError([Problem("gear", f"got {gear!r}, expected a gear number from 1 to {n}", gear)])
    return int(gear) - 1


def _overall_ratio(vehicle, k: int) -> float:
    return gear_ratios(vehicle)[k] * final_drive_ratio(vehicle)


def _efficiency(vehicle, k: int) -> float:
    d = vehicle.data
    return d.electric_drive.reduction_efficiency if d.electric_drive is not None else d.transmission.efficiencies[k]


def gear_speed_range(vehicle, gear: int) -> tuple[float, float]:
    """Vehicle speeds [m/s] covered by ``gear`` (1-based) over the engine's speed range."""
    k = _gear_index(vehicle, gear)
    r, i = wheel_radius(vehicle), _overall_ratio(vehicle, k)
    lo, hi = engine_speed_range(vehicle)
    return lo * r / i, hi * r / i  # v = ω_e r / (i_k i_0)


def tractive_force(vehicle, gear: int, speed, torque: str = "curve") -> np.ndarray:
    """Tractive force at the driven wheels [N] in ``gear`` (1-based) at ``speed`` [m/s]; NaN out of range."""
    k = _gear_index(vehicle, gear)
    v = check_array("speed", speed, minimum=0.0)
    r, i = wheel_radius(vehicle), _overall_ratio(vehicle, k)
    eta = _efficiency(vehicle, k)
    we = v * i / r  # engine speed, Wong §3.3
    return engine_torque(vehicle, we, torque) * i * eta / r  # Wong §3.3, Ft = T i_k i_0 η / r


def driving_resistance(vehicle, speed, grade: float = 0.0) -> np.ndarray:
    """Road resistance R = m g (f cos θ + sin θ) + ½ρCxAf v² [N] at ``speed`` [m/s], grade tan θ [-]."""
    v = check_array("speed", speed, minimum=0.0)
    theta = np.arctan(float(check_array("grade", grade)))
    m = vehicle.data.general.mass
    f = rolling_resistance_coefficient(vehicle, v)
    return m * G * (f * np.cos(theta) + np.sin(theta)) + drag_force(vehicle, v)  # Wong §3.1, road load


def adhesion_limit(vehicle, friction: float = 1.0) -> float:
    """Largest tractive force [N] the driven axle transmits on a level road at low speed.

    Includes the longitudinal load transfer of the acceleration itself and the rolling
    resistance f0 (Wong §3.1): front drive μ W (l2 + f0 h)/L / (1 + μ h/L), rear drive
    μ W (l1 − f0 h)/L / (1 − μ h/L), all-wheel drive μ W (ideal torque split). Aerodynamic
    drag and lift are neglected.
    """
    mu = check_positive("friction", friction)
    g = vehicle.data.general
    W, L, h = g.mass * G, g.wheelbase, g.cg_height
    f0 = vehicle.data.resistances.rolling_resistance_f0
    drive = drive_layout(vehicle)
    if drive == "front":
        return mu * W * (g.cg_to_rear_axle + f0 * h) / L / (1 + mu * h / L)  # Wong §3.1, front drive
    if drive == "rear":
        if mu * h / L >= 1:
            return float("inf")
        return mu * W * (g.cg_to_front_axle - f0 * h) / L / (1 - mu * h / L)  # Wong §3.1, rear drive
    return mu * W  # Wong §3.1, all wheels driven


def performance_diagram(vehicle, grades=(0.0, 0.1, 0.2, 0.3), friction: float = 1.0, points: int = 400,
                        torque: str = "curve") -> PerformanceDiagram:
    """Tractive force per gear, resistance per grade (tan θ) and adhesion limit versus speed."""
    gr = tuple(float(x) for x in check_array("grades", grades, minimum=0.0).ravel())
    n = len(gear_ratios(vehicle))
    top = max(gear_speed_range(vehicle, k)[1] for k in range(1, n + 1))
    v = np.linspace(0.0, 1.05 * top, int(points))
    ft = np.array([tractive_force(vehicle, k, v, torque) for k in range(1, n + 1)])
    res = np.array([driving_resistance(vehicle, v, x) for x in gr])
    return PerformanceDiagram(speed=v, tractive_force=ft, grades=gr, resistance=res,
                              adhesion_limit=adhesion_limit(vehicle, friction), friction=float(friction),
                              source=torque)


def max_speed(vehicle, torque: str = "curve") -> MaxSpeed:
    """Top speed on a level road: the highest speed where a gear's Ft equals R (root by Brent's method),
    or the rev-limited speed of a gear whose force still exceeds the resistance there."""
    best = None
    n = len(gear_ratios(vehicle))
    for gear in range(1, n + 1):
        lo, hi = gear_speed_range(vehicle, gear)

        def surplus(v, gear=gear):
            return float(tractive_force(vehicle, gear, v, torque) - driving_resistance(vehicle, v))

        if surplus(hi) >= 0:
            cand = (hi, gear, "engine speed")
        else:
            v = np.linspace(lo, hi, 200)
            s = np.array([surplus(x) for x in v])
            down = np.nonzero((s[:-1] >= 0) & (s[1:] < 0))[0]
            if down.size == 0:
                continue
            j = down[-1]
            from scipy.optimize import brentq  # imported here: keeps `vdlab run` start-up light

            cand = (brentq(surplus, v[j], v[j + 1], xtol=1e-12, rtol=1e-14), gear, "resistance")
        if best is None or cand[0] > best[0]:
            best = cand
    if best is None:
        raise InputError([Problem("vehicle", "the tractive force is below the level-road resistance in every "
                                  "gear: the vehicle cannot hold any speed")])
    v, gear, why = best
    return MaxSpeed(speed=float(v), gear=gear, engine_speed=float(v * _overall_ratio(vehicle, gear - 1)
                                                                   / wheel_radius(vehicle)), limited_by=why)


def _grade_angle(ft_minus_drag, weight, f):
    """Road angle θ solving Ft − D = W (f cos θ + sin θ) exactly (not the small-angle form)."""
    a = ft_minus_drag / weight
    s = np.clip(a / np.sqrt(1 + f ** 2), -1.0, 1.0)
    return np.arcsin(s) - np.arctan(f)  # f cos θ + sin θ = √(1+f²) sin(θ + atan f)


def adhesion_gradient(vehicle, friction: float = 1.0) -> float:
    """Steepest grade tan θ [-] the driven axle's adhesion allows at low speed (no aerodynamics).

    From μ × the axle's load on the grade = W (f0 cos θ + sin θ) (Wong §3.4):
    front drive tan θ = (μ l2/L − f0)/(1 + μ h/L), rear (μ l1/L − f0)/(1 − μ h/L), all μ − f0.
    """
    mu = check_positive("friction", friction)
    g = vehicle.data.general
    L, h = g.wheelbase, g.cg_height
    f0 = vehicle.data.resistances.rolling_resistance_f0
    drive = drive_layout(vehicle)
    if drive == "front":
        return (mu * g.cg_to_rear_axle / L - f0) / (1 + mu * h / L)  # Wong §3.4, front drive on a grade
    if drive == "rear":
        return (mu * g.cg_to_front_axle / L - f0) / (1 - mu * h / L) if mu * h < L else float("inf")
    return mu - f0  # Wong §3.4, all wheels driven


def max_gradient(vehicle, friction: float = 1.0, torque: str = "curve") -> tuple[GradeLimit, ...]:
    """Steepest grade in each gear: the engine's, max over speed of θ from Ft − D = m g (f cos θ + sin θ),
    capped by the driven axle's adhesion (:func:`adhesion_gradient`)."""
    m = vehicle.data.general.mass
    adh = adhesion_gradient(vehicle, friction)
    out = []
    for gear in range(1, len(gear_ratios(vehicle)) + 1):
        lo, hi = gear_speed_range(vehicle, gear)

        def neg_angle(v, gear=gear):
            ft = tractive_force(vehicle, gear, v, torque)
            f = rolling_resistance_coefficient(vehicle, v)
            return -float(_grade_angle(ft - drag_force(vehicle, v), m * G, f))

        v = np.linspace(lo, hi, 200)
        j = int(np.argmin([neg_angle(x) for x in v]))
        a, b = v[max(j - 1, 0)], v[min(j + 1, len(v) - 1)]
        from scipy.optimize import minimize_scalar

        res = minimize_scalar(neg_angle, bounds=(a, b), method="bounded", options={"xatol": 1e-8})
        vs, theta = (res.x, -res.fun) if -res.fun >= -neg_angle(v[j]) else (v[j], -neg_angle(v[j]))
        engine = float(np.tan(theta))
        grade = min(engine, adh)  # the lower limit holds
        out.append(GradeLimit(gear=gear, grade=grade, angle=float(np.arctan(grade)), speed=float(vs),
                              engine_grade=engine, adhesion_grade=adh,
                              limited_by="engine" if engine <= adh else "adhesion"))
    return tuple(out)


def rotating_mass_factor(vehicle, gear: int | None) -> float:
    """Mass factor δ_k [-] of ``gear`` (1-based; None: clutch open, engine not accelerated).

    δ_k = 1 + (ΣI_w + n·I_shaft + (I_e + I_gearbox)(i_k i_0)² η_k) / (m r²) (Wong §3.4, mass factor;
    Gillespie ch. 2): four wheels, the driveshaft inertia of each driven axle and the engine side.
    """
    d = vehicle.data
    wheels = sum(d.tire.corner(w).wheel_inertia for w in ("fl", "fr", "rl", "rr"))
    m, r = d.general.mass, wheel_radius(vehicle)
    if d.electric_drive is not None:  # one rotor per driven axle, turning i times as fast as its wheels
        rotors = len(_driven_axles(vehicle)) * d.electric_drive.rotor_inertia * d.electric_drive.reduction_ratio ** 2
        return 1.0 + (wheels + rotors) / (m * r ** 2)  # Wong §3.4, mass factor
    shafts = len(_driven_axles(vehicle)) * d.transmission.driveshaft_inertia
    engine = 0.0
    if gear is not None:
        k = _gear_index(vehicle, gear)
        engine = (d.engine.inertia + d.transmission.gearbox_inertia) * _overall_ratio(vehicle, k) ** 2 \
            * d.transmission.efficiencies[k]
    return 1.0 + (wheels + shafts + engine) / (m * r ** 2)  # Wong §3.4, mass factor


def speed_time_distance(speed, net_force, effective_mass) -> tuple[np.ndarray, np.ndarray]:
    """Time [s] and distance [m] to reach each ``speed`` [m/s] from the first one.

    Integrates dv/dt = F_net/(δ m) as t = ∫ δm/F_net dv, x = ∫ v δm/F_net dv (trapezoids);
    ``net_force`` [N] and ``effective_mass`` δ m [kg] are given at each speed.
    """
    v = check_array("speed", speed, minimum=0.0)
    fn = check_array("net_force", net_force, minimum=0.0, strict=True)
    me = check_array("effective_mass", effective_mass, minimum=0.0, strict=True)
    dtdv = np.broadcast_to(me, v.shape) / fn  # dt/dv = δ m / (Ft − R)
    from scipy.integrate import cumulative_trapezoid

    t = cumulative_trapezoid(dtdv, v, initial=0.0)
    x = cumulative_trapezoid(v * dtdv, v, initial=0.0)  # dx/dv = v dt/dv
    return t, x


def acceleration_run(vehicle, target_speed: float = 100 / 3.6, friction: float = 1.0, points: int = 4000,
                     torque: str = "curve") -> AccelerationRun:
    """Time and distance from rest to ``target_speed`` [m/s] at full throttle on a level road.

    Each speed uses the gear of highest acceleration (Ft − R)/(δ_k m), never shifting down:
    this shifts at the rev limit or where the next gear gives more. Below first gear's speed at
    the engine's maximum-torque speed the clutch slips with the engine held there (force of that
    point, mass factor without the engine). The force is capped by :func:`adhesion_limit`.
    Shifts are instantaneous.
    """
    vt = check_positive("target_speed", target_speed)
    m = vehicle.data.general.mass
    n = len(gear_ratios(vehicle))
    v = np.linspace(0.0, vt, int(points))
    cap = adhesion_limit(vehicle, friction)
    res = driving_resistance(vehicle, v)
    acc = np.full((n, v.size), -np.inf)
    force = np.zeros((n, v.size))
    for k in range(1, n + 1):
        ft = np.minimum(np.nan_to_num(tractive_force(vehicle, k, v, torque), nan=-np.inf), cap)
        force[k - 1] = ft
        acc[k - 1] = (ft - res) / (rotating_mass_factor(vehicle, k) * m)
    gear = np.maximum.accumulate(np.argmax(acc, axis=0)) + 1
    cols = np.arange(v.size)
    ft = force[gear - 1, cols]
    delta = np.array([rotating_mass_factor(vehicle, k) for k in range(1, n + 1)])[gear - 1]
    curves = engine_curves(vehicle, torque=torque)
    w_launch = curves.max_torque_speed
    v_launch = w_launch * wheel_radius(vehicle) / _overall_ratio(vehicle, 0)
    slip = v < v_launch
    f_launch = min(curves.max_torque * _overall_ratio(vehicle, 0) * _efficiency(vehicle, 0)
                   / wheel_radius(vehicle), cap)
    ft = np.where(slip, f_launch, ft)
    delta = np.where(slip, rotating_mass_factor(vehicle, None), delta)
    gear = np.where(slip, 0, gear)
    net = ft - res
    if np.any(~np.isfinite(net) | (net <= 0)):
        vmax = v[np.argmax(~np.isfinite(net) | (net <= 0))]
        raise InputError([Problem("target_speed", f"got {vt * 3.6:.1f} km/h, but the vehicle stops accelerating "
                                  f"at {vmax * 3.6:.1f} km/h", vt)])
    t, x = speed_time_distance(v, net, delta * m)
    shifts = tuple(float(v[j]) for j in np.nonzero(np.diff(gear) > 0)[0][1:] + 1) if gear[0] == 0 else ()
    return AccelerationRun(speed=v, time=t, distance=x, gear=gear, target_speed=vt, time_to_target=float(t[-1]),
                           distance_to_target=float(x[-1]), shift_speeds=shifts)
