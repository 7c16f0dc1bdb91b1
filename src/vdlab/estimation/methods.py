"""The estimating methods: one pure function per estimated quantity, SI in and out, each naming its source.

Class values (ride frequencies, roll gradients, the share of the height at the centre of gravity...) live
in :data:`CLASS_VALUES`, one row per body type, so that every number of a method is read in one place.
Where a constant is fitted to vdlab's own library cars (which carry their sources in their files), the
docstring says so: such a method is only as good as those cars, which the leave-one-out test measures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vdlab.estimation.specs import TireSize

G = 9.80665  # standard gravity [m/s²]

__all__ = ["ClassValues", "CLASS_VALUES", "front_weight_share", "cg_height", "inertias", "wheel_mass",
           "wheel_inertia", "unsprung_mass", "tire_vertical_stiffness", "loaded_radius", "pacejka_similarity",
           "spring_rate_for_frequency", "damper_curve", "required_roll_stiffness", "bar_polar_moment",
           "frontal_area", "drag_coefficient_from_top_speed", "top_speed_at_power", "torque_curve",
           "gear_ratios", "front_brake_torque", "fixed_front_share", "SUSPENSION_TYPES", "TYPICAL_KC", "typical_kc"]


@dataclass(frozen=True)
class ClassValues:
    """Typical values of one body type."""

    ride_frequency_front: float  # [Hz]
    ride_frequency_rear: float  # [Hz]
    roll_gradient: float  # [deg/g]
    drag_coefficient: float  # [-], used only when neither Cx nor the top speed is known
    rear_axle: str  # 'independent' or 'solid'


# Ride frequencies: passenger cars about 1.0-1.5 Hz, the rear 10-20 % above the front (Olley's flat-ride
# rule; Gillespie, Fundamentals of Vehicle Dynamics, 1992, ch. 5), sports cars higher. Roll gradients:
# passenger cars 3 to 7 deg/g (Gillespie ch. 6), sports cars at the low end, tall vehicles at the high end.
CLASS_VALUES = {
    "city_car": ClassValues(1.25, 1.45, 5.5, 0.33, "independent"),
    "hatchback": ClassValues(1.25, 1.45, 5.5, 0.30, "independent"),
    "sedan": ClassValues(1.25, 1.45, 5.5, 0.29, "independent"),
    "estate": ClassValues(1.25, 1.45, 5.5, 0.30, "independent"),
    "suv": ClassValues(1.20, 1.40, 6.5, 0.35, "independent"),
    "van": ClassValues(1.20, 1.45, 6.5, 0.33, "solid"),
    "coupe": ClassValues(1.55, 1.75, 3.8, 0.30, "independent"),
    "roadster": ClassValues(1.60, 1.80, 3.6, 0.36, "independent"),
}

# Suspension types of each body type (front, rear), the usual layout of the class's volume models
# (Heißing & Ersoy, Chassis Handbook, 2011, ch. 4): struts in front but for sports cars, a twist beam under
# small front-drive cars, multi-link rear axles above them, a rigid axle on leaf springs under a van.
SUSPENSION_TYPES = {
    "city_car": ("MacPherson strut", "twist beam"), "hatchback": ("MacPherson strut", "twist beam"),
    "sedan": ("MacPherson strut", "multi-link"), "estate": ("MacPherson strut", "multi-link"),
    "suv": ("MacPherson strut", "multi-link"), "van": ("MacPherson strut", "leaf-spring axle"),
    "coupe": ("double wishbone", "multi-link"), "roadster": ("double wishbone", "multi-link"),
}

# K&C data typical of each suspension type, the values the library cars' files give with their reasons
# (Milliken & Milliken, Race Car Vehicle Dynamics, ch. 17 for the camber and toe curves; Gillespie ch. 6 for
# roll steer and compliance steer; rubber-bushed wheel-centre compliances of 0.2-0.5 mm/kN laterally and
# 1-3 mm/kN fore-aft): camber_gain and bump_steer [rad/m], static_caster [rad], caster_gain [rad/m], the
# force compliances [rad/N], the aligning-moment compliance [rad/(N m)], the wheel-centre compliances [m/N].
TYPICAL_KC = {
    "MacPherson strut": {
        "static_caster": 0.0873, "camber_gain": -0.35, "bump_steer": -0.05, "caster_gain": 0.15,
        "lateral_force_compliance_steer": -2e-6, "lateral_force_compliance_camber": -1.5e-6,
        "aligning_moment_compliance_steer": 6e-5, "longitudinal_force_compliance_steer": -0.5e-6,
        "lateral_compliance": 3e-7, "longitudinal_compliance": 1e-6},
    "double wishbone": {
        "static_caster": 0.1222, "camber_gain": -0.8, "bump_steer": -0.03, "caster_gain": 0.1,
        "lateral_force_compliance_steer": -1.5e-6, "lateral_force_compliance_camber": -0.8e-6,
        "aligning_moment_compliance_steer": 5e-5, "longitudinal_force_compliance_steer": -0.3e-6,
        "lateral_compliance": 2e-7, "longitudinal_compliance": 1e-6},
    "twist beam": {
        "camber_gain": -0.1, "lateral_force_compliance_steer": -0.3e-6, "lateral_force_compliance_camber": -1e-6,
        "aligning_moment_compliance_steer": 2e-5, "longitudinal_force_compliance_steer": -0.3e-6,
        "lateral_compliance": 2e-7, "longitudinal_compliance": 1.5e-6},
    "multi-link": {
        "camber_gain": -0.6, "bump_steer": 0.05, "lateral_force_compliance_steer": 0.5e-6,
        "lateral_force_compliance_camber": -0.8e-6, "aligning_moment_compliance_steer": 2e-5,
        "longitudinal_force_compliance_steer": -0.5e-6, "lateral_compliance": 2e-7, "longitudinal_compliance": 1.5e-6},
    "leaf-spring axle": {
        "lateral_force_compliance_steer": -0.5e-6, "aligning_moment_compliance_steer": 1e-5,
        "lateral_compliance": 5e-7, "longitudinal_compliance": 3e-6},
}


def typical_kc(body_type: str, axle: str) -> tuple[str, dict]:
    """The suspension type of ``axle`` ('front' or 'rear') usual for ``body_type`` and its typical K&C data
    (:data:`SUSPENSION_TYPES`, :data:`TYPICAL_KC`)."""
    kind = SUSPENSION_TYPES[body_type][0 if axle == "front" else 1]
    return kind, TYPICAL_KC[kind]


# Front share of the mass in running order by drive layout (front-engined cars): transverse engine and
# front drive 0.60-0.63, front engine and rear drive 0.50-0.54, all-wheel drive from a front-drive base
# 0.57-0.60 (production cars; Heißing & Ersoy, Chassis Handbook, 2011).
FRONT_SHARE = {"front": 0.61, "rear": 0.52, "all": 0.58}


def front_weight_share(drive: str) -> float:
    """Front share of the static weight l2/L [-] typical of the drive layout (:data:`FRONT_SHARE`)."""
    return FRONT_SHARE[drive]


def cg_height(height: float) -> float:
    """Centre-of-gravity height h = 0.375 H [m] from the overall height H.

    Passenger cars and light trucks measured by NHTSA's inertia rig (Heydinger et al., "Measured vehicle
    inertial parameters - NHTSA's data through November 1998", SAE 1999-01-1336) put the CG at 0.35-0.40 of
    the overall height; the library cars, whose CG heights come from the same reasoning, lie at 0.367-0.388.
    """
    return 0.375 * height  # h/H of passenger cars


def inertias(mass: float, length: float, width: float) -> tuple[float, float, float]:
    """Roll, pitch and yaw inertia (Ix, Iy, Iz) [kg m²] from radii of gyration proportional to the body size:
    kx = 0.32 w, ky = 0.28 l, kz = 0.295 l (I = m k²).

    The ratios are those of passenger cars in NHTSA's measured-inertia database (Heydinger et al. 1999,
    SAE 1999-01-1336; Garrott, Monk & Chrstos 1988), as the library cars take them.
    """
    return mass * (0.32 * width) ** 2, mass * (0.28 * length) ** 2, mass * (0.295 * length) ** 2


def wheel_mass(tire: TireSize) -> float:
    """Mass of the tire and wheel [kg] = 146 kg/m² x section width x outer diameter: both the tire's rubber and
    cord and the rim grow with the tread-and-sidewall area. The constant is fitted to the library's wheels
    (14 to 20 inch, 13-30 kg, within 3 %)."""
    return 146.0 * tire.section_width * 2 * tire.unloaded_radius


def wheel_inertia(mass: float, radius: float, front: bool) -> float:
    """Spin inertia Iw = c m R0² [kg m²] of wheel, tire, hub and brake disc: most of the tire's mass sits near
    the tread, the rim's nearer the axle, c = 0.50 front (larger discs) and 0.45 rear (library wheels)."""
    return (0.50 if front else 0.45) * mass * radius ** 2


def unsprung_mass(wheel_mass_: float, axle: str) -> float:
    """Unsprung mass of one corner [kg]: the wheel plus hub, upright, brake and the wheel-side half of the
    links and spring: about 20 kg for a McPherson front corner, 16 kg for an independent or twist-beam rear
    corner, 40 kg for a rigid (solid) rear axle with its leaf springs (typical axle masses, Heißing & Ersoy,
    Chassis Handbook, 2011; the library's corners)."""
    return wheel_mass_ + {"front": 20.0, "independent": 16.0, "solid": 40.0}[axle]


def tire_vertical_stiffness(tire: TireSize) -> float:
    """Tire vertical stiffness kt [N/m] = 220 kN/m x (load capacity / 615 kg).

    At its design pressure a tire deflects by about the same share of its section height at its rated
    load, so stiffness scales with the load capacity of the load index (ISO 4000-1); the reference,
    220 kN/m for a 205/55 R16 91 at 2.3 bar, lies in the 180-260 kN/m that Rhyne (Tire Science and
    Technology 33(3), 2005) measured on passenger-car radials."""
    return 220e3 * tire.load_capacity / 615.0


def loaded_radius(tire: TireSize, vertical_stiffness: float, wheel_load: float) -> float:
    """Static loaded radius Rl = R0 - Fz/kt [m] at the static wheel load."""
    return tire.unloaded_radius - wheel_load / vertical_stiffness  # tire deflection under its load


def pacejka_similarity(a, b, scale: float) -> tuple[tuple, tuple]:
    """Pacejka '89 coefficients of a tire ``scale`` times as strong as the 1987 set's (load capacity ratio).

    The similarity method (Pacejka, Tyre and Vehicle Dynamics, ch. 4): a tire of λ times the load capacity
    gives at load Fz λ times the force the reference gives at Fz/λ, F(Fz) = λ F_ref(Fz/λ), at the same slip.
    In the '89 polynomials D = a1 Fz² + a2 Fz, BCD = a3 sin(a4 atan(a5 Fz)), E = a6 Fz² + a7 Fz + a8 this
    divides a1, a5, a6 (and the camber term a10) by λ (a6 by λ²: E(Fz/λ)), a7 by λ, and multiplies a3 by λ;
    longitudinally b1, b3, b5 by 1/λ, b6 by 1/λ², b7 by 1/λ (BCD = (b3 Fz² + b4 Fz) exp(-b5 Fz)).
    """
    lam = float(scale)
    a = list(a)
    a[1] /= lam
    a[3] *= lam
    a[5] /= lam
    a[6] /= lam ** 2
    a[7] /= lam
    a[10] /= lam
    b = list(b)
    b[1] /= lam
    b[3] /= lam
    b[5] /= lam
    b[6] /= lam ** 2
    b[7] /= lam
    return tuple(round(x, 6) for x in a), tuple(round(x, 6) for x in b)


def spring_rate_for_frequency(corner_sprung_mass: float, frequency: float, tire_stiffness: float) -> float:
    """Wheel-rate spring k [N/m] that gives the ride ``frequency`` [Hz]: ride rate kr = ms (2π f)², the spring
    in series with the tire, k = kr kt / (kt - kr) (Gillespie ch. 5)."""
    kr = corner_sprung_mass * (2 * math.pi * frequency) ** 2  # ride rate of the corner
    return kr * tire_stiffness / (tire_stiffness - kr)  # springs in series: 1/kr = 1/k + 1/kt


def damper_curve(ride_rate: float, corner_sprung_mass: float, damping_ratio: float = 0.25):
    """Damper velocity and force points [m/s, N] with the mean of bump and rebound at ``damping_ratio`` of the
    critical damping 2 sqrt(kr ms) up to 0.5 m/s: rebound 1.5 c, bump 0.5 c (the usual 3:1 split), and
    digressive beyond (slope halved). Passenger cars use ζ ≈ 0.2-0.4
    (Gillespie ch. 5; Dixon, The Shock Absorber Handbook, 2007)."""
    c = damping_ratio * 2 * math.sqrt(ride_rate * corner_sprung_mass)  # critical damping share
    def side(gain):
        f1 = gain * c * 0.15
        f2 = gain * c * 0.5
        f3 = f2 + gain * c / 2 * 0.5
        return [f1, f2, f3]

    reb, bump = side(1.5), side(0.5)
    vel = [-1.0, -0.5, -0.15, 0.0, 0.15, 0.5, 1.0]
    force = [-reb[2], -reb[1], -reb[0], 0.0, bump[0], bump[1], bump[2]]
    return [round(x, 3) for x in vel], [round(x, 1) for x in force]


def required_roll_stiffness(roll_moment: float, roll_gradient: float) -> float:
    """Total roll stiffness K [N m/rad] (tires included) for ``roll_gradient`` φ/a_y [rad/(m/s²)] of a body
    with roll moment M h [kg m]: φ K = M h (a_y + g φ) (Gillespie ch. 6, with the gravity term)."""
    return roll_moment / roll_gradient + roll_moment * G


def bar_polar_moment(bar_roll_stiffness: float, track: float, lever: float = 0.25, length: float = 1.0,
                     shear_modulus: float = 80e9) -> float:
    """Polar moment I0 [m⁴] of the anti-roll bar that adds ``bar_roll_stiffness`` [N m/rad] on ``track``:
    K_bar = (G I0 / Lb) t² / lb² (the model's bar, :func:`vdlab.params.derived.derive`)."""
    return bar_roll_stiffness * lever ** 2 * length / (shear_modulus * track ** 2)


def frontal_area(width: float, height: float) -> float:
    """Frontal area A = 0.84 w H [m²]: passenger cars fill 0.80-0.90 of their width-height rectangle (Hucho,
    Aerodynamics of Road Vehicles, 1998), the library's cars 0.82-0.89."""
    return 0.84 * width * height


def top_speed_at_power(power: float, mass: float, f0: float, fv: float, cd_area: float,
                       air_density: float = 1.225) -> float:
    """Speed [m/s] where the power at the wheels meets the road load P = (f m g + ½ ρ Cx A v²) v, f = f0 + fv v²
    (Wong, Theory of Ground Vehicles, ch. 3), solved by bisection."""
    lo, hi = 1.0, 150.0
    for _ in range(80):
        v = (lo + hi) / 2
        need = ((f0 + fv * v * v) * mass * G + 0.5 * air_density * cd_area * v * v) * v  # road-load power
        lo, hi = (v, hi) if need < power else (lo, v)
    return (lo + hi) / 2


def drag_coefficient_from_top_speed(power: float, top_speed: float, mass: float, f0: float, fv: float,
                                    area: float, air_density: float = 1.225) -> float:
    """Cx [-] from the published top speed at the power at the wheels: Cx = 2 (P/v - f m g) / (ρ A v²)
    (the road-load balance of :func:`top_speed_at_power` solved for Cx)."""
    v = top_speed
    return 2 * (power / v - (f0 + fv * v * v) * mass * G) / (air_density * area * v * v)


def torque_curve(max_power: float, power_speed: float, max_torque: float, torque_speed: float,
                 plateau_end: float, rev_limit: float):
    """Full-load curve points (speeds [rad/s], torques [N m]) from the rated power and torque points.

    Below the torque speed the torque rises linearly from 0.65 Tmax at 1000 rpm; the plateau (if any)
    holds Tmax; from its end to the rev limit the power follows a parabola with its peak Pmax at the rated
    speed, P(ω) = Pmax - k (ω - ωP)², through Tmax ωT at the plateau's end: the second-order form of the
    Leiderman cubic power curve (Genta, Motor Vehicle Dynamics, 1997).
    """
    w_low = min(1000 * math.pi / 30, 0.8 * torque_speed)
    k = (max_power - max_torque * plateau_end) / (power_speed - plateau_end) ** 2  # parabola through both
    speeds = [w_low, torque_speed]
    torques = [0.65 * max_torque, max_torque]
    if plateau_end > torque_speed * 1.02:
        speeds.append(plateau_end)
        torques.append(max_torque)
    for w in np.linspace(plateau_end, rev_limit, 6)[1:]:
        speeds.append(float(w))
        torques.append(float((max_power - k * (w - power_speed) ** 2) / w))  # T = P/ω on the parabola
    return [round(w, 3) for w in speeds], [round(t, 2) for t in torques]


def gear_ratios(count: int, top_overall: float, first_overall: float, final_drive: float) -> list[float]:
    """Gearbox ratios of a geometric progression from the first to the top overall ratio, i_k = i_1 q^(k-1),
    q = (i_n/i_1)^(1/(n-1)) (Wong, Theory of Ground Vehicles, ch. 3), divided by the final drive."""
    q = (top_overall / first_overall) ** (1 / (count - 1))
    return [round(first_overall * q ** k / final_drive, 3) for k in range(count)]


def front_brake_torque(mass: float, radius: float, deceleration: float = 0.98) -> float:
    """Front axle brake torque [N m] whose force alone brakes the car at ``deceleration`` [g]: enough to
    lock the front axle on any road (the library's design rule), T = z m g Rl."""
    return deceleration * mass * G * radius


def fixed_front_share(l2: float, h: float, wheelbase: float, deceleration: float = 0.85) -> float:
    """Fixed front share of the brake force equal to the ideal one at ``deceleration`` z [g]:
    Φ = (l2 + h z) / L (ideal braking curve, Wong §3.7). With z above 0.8 the front axle locks first at
    every z up to 0.8, as UN R13-H Annex 5 §3.1.2 asks of an M1 car; the corridor itself is checked
    by :func:`vdlab.analysis.braking.adhesion_corridor`."""
    return (l2 + h * deceleration) / wheelbase
