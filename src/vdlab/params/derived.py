"""Values derived from the vehicle data: static loads, stiffnesses, frequencies.

Each formula is the textbook one for a rigid vehicle at rest on a level road
(Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 2, 5 and 8; Milliken &
Milliken, *Race Car Vehicle Dynamics*, ch. 16-18).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np

G = 9.81  # standard gravity [m/s²], the value the course uses

__all__ = ["Derived", "derive", "G", "full_load_curve", "drag_line", "effective_rolling_radius",
           "CURVE_MAX_POINTS"]

CURVE_MAX_POINTS = 32  # most points of a full-load table (the compiled model packs a fixed-size block)


@dataclass(frozen=True)
class Derived:
    static_axle_load_front: float  # [N]
    static_axle_load_rear: float  # [N]
    static_wheel_loads: tuple[float, float, float, float]  # FL, FR, RL, RR [N]
    weight_distribution_front: float  # [-]
    sprung_mass: float  # [kg]
    sprung_cg_to_front_axle: float  # [m]
    sprung_cg_height: float  # [m]
    roll_center_height_front: float  # [m]
    roll_center_height_rear: float  # [m]
    roll_stiffness_springs_front: float  # [N m/rad]
    roll_stiffness_springs_rear: float  # [N m/rad]
    roll_stiffness_bar_front: float  # [N m/rad]
    roll_stiffness_bar_rear: float  # [N m/rad]
    roll_stiffness_front: float  # [N m/rad]
    roll_stiffness_rear: float  # [N m/rad]
    ride_rate_front: float  # [N/m]
    ride_rate_rear: float  # [N/m]
    ride_frequency_front: float  # [Hz]
    ride_frequency_rear: float  # [Hz]
    static_stability_factor: float  # [-]
    anti_dive_front: float  # [-]
    anti_squat_rear: float  # [-]
    max_power: float  # [W]
    max_power_speed: float  # [rad/s]
    max_torque: float  # [N m]
    max_torque_speed: float  # [rad/s]
    torque_curve_overshoot: float  # most the full-load curve rises above the table's points [N m]
    torque_curve_deviation: float  # largest |curve - straight lines between the table's points| [N m]
    torque_curve_deviation_speed: float  # engine speed of that largest deviation [rad/s]
    drag_line: tuple[float, float]  # drag torque b0 + b1 w [N m]
    effective_radius_front: float  # effective rolling radius of the front tires at the static load [m]
    effective_radius_rear: float  # [m]

    def as_dict(self) -> dict:
        return asdict(self)


# units and short labels for display (derived values are not parameters)
DERIVED_UNITS = {
    "static_axle_load_front": "N", "static_axle_load_rear": "N", "static_wheel_loads": "N",
    "weight_distribution_front": "1", "sprung_mass": "kg", "sprung_cg_to_front_axle": "m",
    "sprung_cg_height": "m", "roll_center_height_front": "m", "roll_center_height_rear": "m",
    "roll_stiffness_springs_front": "N*m/rad", "roll_stiffness_springs_rear": "N*m/rad",
    "roll_stiffness_bar_front": "N*m/rad", "roll_stiffness_bar_rear": "N*m/rad",
    "roll_stiffness_front": "N*m/rad", "roll_stiffness_rear": "N*m/rad", "ride_rate_front": "N/m",
    "ride_rate_rear": "N/m", "ride_frequency_front": "Hz", "ride_frequency_rear": "Hz",
    "static_stability_factor": "1", "anti_dive_front": "1", "anti_squat_rear": "1", "max_power": "W",
    "max_power_speed": "rad/s", "max_torque": "N*m", "max_torque_speed": "rad/s",
    "torque_curve_overshoot": "N*m", "torque_curve_deviation": "N*m", "torque_curve_deviation_speed": "rad/s",
    "drag_line": "N*m", "effective_radius_front": "m", "effective_radius_rear": "m",
}


def full_load_curve(engine):
    """The full-load torque curve T(ω) [N m] of the table: a monotone piecewise-cubic (PCHIP) interpolant.

    Fritsch & Carlson, "Monotone piecewise cubic interpolation", SIAM J. Numer. Anal. 17 (1980): it
    passes through every point and, between two points, stays within their torques (no overshoot of the
    measured plateau, which a 4th-order least-squares fit of a turbo engine's table exceeds by ~6 %).
    The compiled model evaluates the same cubics (:func:`vdlab.model.powertrain.full_load_torque`).
    Returns a :class:`vdlab.monotone_cubic.MonotoneCubic` of the engine speed [rad/s] (SciPy's
    PchipInterpolator to the last bit; one per table: the calculators ask for it at every point of their
    searches).
    """
    return _pchip(tuple(map(float, engine.torque_curve_speed)), tuple(map(float, engine.torque_curve_torque)))


@functools.lru_cache(maxsize=64)
def _pchip(speed: tuple, torque: tuple):
    from vdlab.monotone_cubic import MonotoneCubic

    return MonotoneCubic(speed, torque)


def drag_line(engine) -> np.ndarray:
    """Least-squares line b0 + b1 ω [N m] of the drag (closed-throttle) table, coefficients b0, b1."""
    return np.polynomial.polynomial.polyfit(np.asarray(engine.drag_torque_speed), np.asarray(engine.drag_torque), 1)


def _curve_deviations(engine, curve) -> tuple[float, float, float]:
    """Overshoot above the bracketing table points, and the largest departure from the straight lines
    between the points (value, speed), on a 2001-point grid [N m, N m, rad/s]."""
    w = np.asarray(engine.torque_curve_speed)
    t = np.asarray(engine.torque_curve_torque)
    fine = np.linspace(w[0], w[-1], 2001)
    tc = curve(fine)
    k = np.clip(np.searchsorted(w, fine, side="right") - 1, 0, len(w) - 2)
    above = tc - np.maximum(t[k], t[k + 1])
    dev = np.abs(tc - np.interp(fine, w, t))
    j = int(dev.argmax())
    return float(max(above.max(), 0.0)), float(dev[j]), float(fine[j])


def derive(vehicle) -> Derived:
    d = vehicle.data
    g = d.general
    L = g.wheelbase
    masses = derive_masses(vehicle)
    wheels = masses["wheel_loads"]
    fz_front, fz_rear = 2 * wheels[0], 2 * wheels[2]
    mu_f, mu_r = g.unsprung_mass_front, g.unsprung_mass_rear
    ms, a_s, h_s = masses["sprung_mass"], masses["sprung_cg_to_front_axle"], masses["sprung_cg_height"]
    susp_f, susp_r = d.suspension.front, d.suspension.rear
    # roll centre: line from the contact point through the transversal-bar pivot, at the centreline
    rc_f = susp_f.transversal_bar_height * (g.track_front / 2) / susp_f.transversal_bar_length
    rc_r = susp_r.transversal_bar_height * (g.track_rear / 2) / susp_r.transversal_bar_length
    # roll stiffness of two wheel springs at half-track lever arms: K = k t² / 2
    kphi_sf = susp_f.spring_rate * g.track_front ** 2 / 2
    kphi_sr = susp_r.spring_rate * g.track_rear ** 2 / 2
    # anti-roll bar: twist = (z_l - z_r) / lb, end force = kt twist / lb -> K = kt t² / lb²
    kphi_bf = _bar_roll_stiffness(susp_f, g.track_front)
    kphi_br = _bar_roll_stiffness(susp_r, g.track_rear)
    kt_f = _tire_vertical_stiffness(vehicle, "fl")
    kt_r = _tire_vertical_stiffness(vehicle, "rl")
    # ride rate: spring and tire in series
    ride_f = susp_f.spring_rate * kt_f / (susp_f.spring_rate + kt_f)
    ride_r = susp_r.spring_rate * kt_r / (susp_r.spring_rate + kt_r)
    ms_corner_f = fz_front / (2 * G) - mu_f
    ms_corner_r = fz_rear / (2 * G) - mu_r
    f_f = math.sqrt(ride_f / ms_corner_f) / (2 * math.pi)
    f_r = math.sqrt(ride_r / ms_corner_r) / (2 * math.pi)
    ssf = (g.track_front + g.track_rear) / 2 / (2 * g.cg_height)  # static stability factor t / (2 h)
    # anti-dive (front, outboard brakes) and anti-squat (rear, solid drive): tan(theta) L / h
    anti_dive = susp_f.longitudinal_bar_height / susp_f.longitudinal_bar_length * L / g.cg_height
    anti_squat = susp_r.longitudinal_bar_height / susp_r.longitudinal_bar_length * L / g.cg_height
    e = d.engine
    if e is None:  # an electric drive: peak torque from standstill to the base speed P_max / T_max
        ed = d.electric_drive
        fine, tq = np.array([ed.peak_power / ed.peak_torque]), np.array([ed.peak_torque])
        power = np.array([ed.peak_power])
        overshoot, deviation, deviation_speed = 0.0, 0.0, 0.0
        drag = np.zeros(2)
    else:
        curve = full_load_curve(e)
        fine = np.linspace(e.torque_curve_speed[0], e.torque_curve_speed[-1], 2001)
        tq = curve(fine)
        power = fine * tq  # P = T ω on the model's full-load curve
        overshoot, deviation, deviation_speed = _curve_deviations(e, curve)
        drag = drag_line(e)
    return Derived(
        static_axle_load_front=fz_front, static_axle_load_rear=fz_rear, static_wheel_loads=wheels,
        weight_distribution_front=g.cg_to_rear_axle / L, sprung_mass=ms, sprung_cg_to_front_axle=a_s,
        sprung_cg_height=h_s, roll_center_height_front=rc_f, roll_center_height_rear=rc_r,
        roll_stiffness_springs_front=kphi_sf, roll_stiffness_springs_rear=kphi_sr,
        roll_stiffness_bar_front=kphi_bf, roll_stiffness_bar_rear=kphi_br,
        roll_stiffness_front=kphi_sf + kphi_bf, roll_stiffness_rear=kphi_sr + kphi_br,
        ride_rate_front=ride_f, ride_rate_rear=ride_r, ride_frequency_front=f_f, ride_frequency_rear=f_r,
        static_stability_factor=ssf, anti_dive_front=anti_dive, anti_squat_rear=anti_squat,
        max_power=float(power.max()), max_power_speed=float(fine[power.argmax()]),
        max_torque=float(tq.max()), max_torque_speed=float(fine[tq.argmax()]),
        torque_curve_overshoot=overshoot, torque_curve_deviation=deviation,
        torque_curve_deviation_speed=deviation_speed, drag_line=(float(drag[0]), float(drag[1])),
        effective_radius_front=effective_rolling_radius(vehicle, "fl"),
        effective_radius_rear=effective_rolling_radius(vehicle, "rl"),
    )


def _bar_roll_stiffness(susp, track: float) -> float:
    kt = susp.anti_roll_bar_torsional_stiffness
    if kt == 0.0:
        return 0.0
    return kt * track ** 2 / susp.anti_roll_bar_lever ** 2


def tire_values(vehicle, wheel: str) -> dict:
    """Radius, loaded radius and vertical stiffness of a wheel's tire, from the
    vehicle file or, for Magic Formula tires, from the .tir file where omitted."""
    tire = vehicle.data.tire.corner(wheel)
    values = {"unloaded_radius": tire.unloaded_radius, "loaded_radius": tire.loaded_radius,
              "vertical_stiffness": tire.vertical_stiffness}
    if tire.model == "mf" and any(v is None for v in values.values()):
        from vdlab.tires import tir_nominal

        nominal = tir_nominal(vehicle.tir_path(wheel))
        r0 = values["unloaded_radius"] or nominal["UNLOADED_RADIUS"]
        kz = values["vertical_stiffness"] or nominal["VERTICAL_STIFFNESS"]
        values["unloaded_radius"] = r0
        values["vertical_stiffness"] = kz
        if values["loaded_radius"] is None:
            fz = vehicle.data.general.mass * G / 4
            values["loaded_radius"] = r0 - fz / kz
    return values


def effective_rolling_radius(vehicle, wheel: str) -> float:
    """Effective rolling radius R_e [m] of a wheel's tire at its static load, free rolling (v = ω R_e).

    The tire kernel's own radius (``OUT_RE``: R0 − Fz/(3 kz), Pacejka TVD §9.2, for Dugoff and
    Pacejka '89; Besselink's formula for Magic Formula tires), evaluated at the static wheel load, zero
    slip, the static inclination and the tire's reference speed: the radius the model's wheels roll on
    and the lever arm of their torque balance I ω̇ = T − Fx R_e (:mod:`vdlab.model.wheels`).
    """
    from vdlab import tires
    from vdlab.model.tires.common import OUT_RE
    from vdlab.model.tires.kernel import tire_point

    tm = tires.from_params(vehicle.data.tire.corner(wheel), vehicle.base_dir)
    g = vehicle.data.general
    front = wheel[0] == "f"
    fz = g.mass * G * (g.cg_to_rear_axle if front else g.cg_to_front_axle) / g.wheelbase / 2  # static load
    side = 1.0 if wheel[1] == "l" else -1.0
    gamma = -side * vehicle.data.suspension.corner(wheel).static_camber  # ISO-W inclination (as the model)
    given = vehicle.data.tire.corner(wheel).pressure
    pressure = given if given is not None else tm.pressure
    # the one-tire kernel the vehicle's packing calls too (one compiled kernel for both), free rolling
    vx = tm.reference_speed
    out = tire_point(tm.model_id, tm.p, fz, 0.0, 0.0, gamma, vx, vx / tm.unloaded_radius, pressure, 1.0)
    return float(out[OUT_RE])


def _loaded_radius(vehicle, wheel: str) -> float:
    return tire_values(vehicle, wheel)["loaded_radius"]


def _tire_vertical_stiffness(vehicle, wheel: str) -> float:
    return tire_values(vehicle, wheel)["vertical_stiffness"]


# -- physical consistency across the groups (validation) -----------------------------------------

def sprung_inertia(vehicle) -> np.ndarray:
    """Inertia tensor of the sprung mass about its own CG [kg m²], vehicle axes.

    The file's tensor is that of the complete vehicle about its CG; the unsprung
    masses are point masses at the wheel centres (at x = 0 and -L from the front
    axle, ±t/2, at the loaded radius). Parallel-axis (Steiner) theorem:
    J_S = J_G - m_s (|d|² I - d dᵀ) - Σ m_u (|r|² I - r rᵀ), the same
    construction as the model's packing (``vdlab.model.pack``).
    """
    from vdlab.params.schema import inertia_tensor

    g = vehicle.data.general
    d = derive_masses(vehicle)
    ms, a_s, h_s = d["sprung_mass"], d["sprung_cg_to_front_axle"], d["sprung_cg_height"]
    d_s = np.array([g.cg_to_front_axle - a_s, 0.0, h_s - g.cg_height])  # S relative to the vehicle CG

    def steiner(m, r):
        return m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))

    inertia = inertia_tensor(g) - steiner(ms, d_s)
    for wheel, (mu, fz) in zip(("fl", "fr", "rl", "rr"), zip(d["unsprung"], d["wheel_loads"])):
        front = wheel[0] == "f"
        side = 1.0 if wheel[1] == "l" else -1.0
        tv = tire_values(vehicle, wheel)
        track = g.track_front if front else g.track_rear
        r = np.array([a_s if front else a_s - g.wheelbase, side * track / 2,
                      tv["unloaded_radius"] - fz / tv["vertical_stiffness"] - h_s])  # wheel centre rel. S
        inertia -= steiner(mu, r + d_s)
    return inertia


def derive_masses(vehicle) -> dict:
    """Static wheel loads, unsprung masses per corner and the sprung mass with its CG (as :func:`derive`)."""
    g = vehicle.data.general
    m, L = g.mass, g.wheelbase
    # static axle loads from moment balance about each axle: Fz1 = m g l2 / L
    fz_front = m * G * g.cg_to_rear_axle / L
    fz_rear = m * G * g.cg_to_front_axle / L
    mu_f, mu_r = g.unsprung_mass_front, g.unsprung_mass_rear
    ms = m - 2 * (mu_f + mu_r)
    # sprung-mass CG: remove the unsprung masses (at the axles, at wheel-centre height)
    radius_f = _loaded_radius(vehicle, "fl")
    radius_r = _loaded_radius(vehicle, "rl")
    return {"wheel_loads": (fz_front / 2, fz_front / 2, fz_rear / 2, fz_rear / 2),
            "unsprung": (mu_f, mu_f, mu_r, mu_r), "sprung_mass": ms,
            "sprung_cg_to_front_axle": (m * g.cg_to_front_axle - 2 * mu_r * L) / ms,
            "sprung_cg_height": (m * g.cg_height - 2 * mu_f * radius_f - 2 * mu_r * radius_r) / ms}


def consistency_problems(vehicle) -> list[tuple[str, str]]:
    """(path, reason) for each physical rule across the groups that the vehicle breaks.

    These are the conditions the derived values and the model need: a sprung
    mass on each axle, tires that carry their static load with a positive
    loaded radius, a sprung CG above the ground and a positive definite
    sprung-mass inertia. Checked after each group's own rules have passed.
    """
    g = vehicle.data.general
    problems = []
    L = g.wheelbase
    for axle, l_other, mu, key in (("front", g.cg_to_rear_axle, g.unsprung_mass_front, "unsprung_mass_front"),
                                   ("rear", g.cg_to_front_axle, g.unsprung_mass_rear, "unsprung_mass_rear")):
        axle_mass = g.mass * l_other / L  # static axle load / g
        if 2 * mu >= axle_mass:
            problems.append((f"general.{key}", f"the {axle} unsprung masses 2 x {mu:g} kg = {2 * mu:g} kg leave no "
                             f"sprung mass on the {axle} axle, which carries {axle_mass:.4g} kg of the "
                             f"{g.mass:g} kg car (mass x {'l2' if axle == 'front' else 'l1'} / L)"))
    loads = (g.mass * G * g.cg_to_rear_axle / L / 2,) * 2 + (g.mass * G * g.cg_to_front_axle / L / 2,) * 2
    for wheel, fz in zip(("fl", "fr", "rl", "rr"), loads):
        tv = tire_values(vehicle, wheel)
        deflection = fz / tv["vertical_stiffness"]
        group = wheel if getattr(vehicle.data.tire, wheel) is not None else ("front" if wheel[0] == "f" else "rear")
        path = f"tire.{group}.vertical_stiffness"
        if (deflection >= tv["unloaded_radius"] or tv["loaded_radius"] <= 0) and path not in dict(problems):
            problems.append((path,
                             f"the static wheel load {fz:.0f} N compresses the tire by {deflection:.3g} m "
                             f"(load / vertical stiffness {tv['vertical_stiffness']:g} N/m), not less than its "
                             f"unloaded radius {tv['unloaded_radius']:g} m"))
    if problems:
        return problems
    h_s = derive_masses(vehicle)["sprung_cg_height"]
    if not h_s > 0:
        problems.append(("general.cg_height", f"the sprung mass's centre of gravity lies {h_s:.3g} m above the "
                         f"ground: the unsprung masses at the wheel centres are too heavy for the CG height "
                         f"{g.cg_height:g} m"))
        return problems
    eig = np.linalg.eigvalsh(sprung_inertia(vehicle))
    if not eig.min() > 0:
        problems.append(("general", "the sprung-mass inertia left after removing the unsprung masses "
                         "(parallel-axis theorem) is not positive definite (eigenvalues "
                         f"{np.array2string(eig, precision=4)} kg m^2): the vehicle's moments of inertia are "
                         f"too small for its masses, CG height {g.cg_height:g} m and tracks"))
    return problems
