"""Compile step: a validated Vehicle -> a constant ``VehicleModel`` for the kernels.

The model is packed once into contiguous float64 arrays:

- ``P``: every scalar parameter and derived constant, indexed by the ``P_*``
  constants generated below from one declaration list (per-wheel entries
  are four consecutive slots, ``P[P_SPRING_RATE + w]``);
- ``tire_model`` (int64[4]) and ``tire_p`` (4 x TIRE_NPAR): each wheel's tire
  kernel id and packed coefficients (from :func:`vdlab.tires.from_params`);
- ``tables``: the tabulated curves (damper curves, gear ratios and
  efficiencies, steering geometry) in one flat array; ``P`` holds each
  table's offset and length.

Body geometry (design position = static equilibrium on a level road at rest):
the sprung-mass CG S is the origin of the body frame; wheel centres sit at
(x_w, ±t/2, R0 - Fz0/kt - h_s) relative to S, with Fz0 the static wheel load.
The file's inertias are those of the complete vehicle about its CG; the
sprung-mass inertia about S removes the unsprung point masses and moves the
axis (parallel-axis theorem); the constant 10 x 10 mass matrix of the
coupled sprung + unsprung system (see :mod:`vdlab.model.body`) is inverted
here once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vdlab.cache import remembered
from vdlab.model.electric import ED_N
from vdlab.model.powertrain import ENGINE_CURVE_SIZE, pack_full_load_curve
from vdlab.model.state import N_WHEELS, WHEELS
from vdlab.model.tires.common import OUT_FY, OUT_KXK, OUT_KYA, OUT_MUX, OUT_MUY, OUT_SIGMA_X, OUT_SIGMA_Y, \
    TIRE_NPAR
from vdlab.params.derived import G, drag_line, tire_values

__all__ = ["VehicleModel", "pack_vehicle", "P_NAMES", "p_index", "esc_understeer_gradient"]

# (name, size, unit, description): the one declaration of the packed parameters
_LAYOUT = (
    ("gravity", 1, "m/s^2", "gravitational acceleration g"),
    ("mass", 1, "kg", "total vehicle mass m"),
    ("sprung_mass", 1, "kg", "sprung mass m_s"),
    ("unsprung_mass", 4, "kg", "unsprung mass of each corner m_u"),
    ("inertia_sprung", 9, "kg*m^2", "sprung-mass inertia tensor about its CG, body axes, row-major"),
    ("mass_matrix_inv", 100, "-", "inverse of the 10x10 mass matrix (body 6 + unsprung 4)"),
    ("wheel_x", 4, "m", "wheel-centre x relative to the sprung CG, body axes"),
    ("wheel_y", 4, "m", "wheel-centre y relative to the sprung CG"),
    ("wheel_z0", 4, "m", "design wheel-centre z relative to the sprung CG"),
    ("side", 4, "1", "+1 left wheel, -1 right wheel"),
    ("axle_sign", 4, "1", "-1 front wheel, +1 rear wheel (sign of the anti-dive/anti-squat term)"),
    ("static_load", 4, "N", "static wheel load Fz0 at rest on a level road"),
    ("unloaded_radius", 4, "m", "tire unloaded radius R0"),
    ("tire_vertical_stiffness", 4, "N/m", "tire vertical stiffness kt"),
    ("tire_vertical_damping", 4, "N*s/m", "tire vertical damping ct"),
    ("wheel_inertia", 4, "kg*m^2", "total spin inertia of each wheel I_w (driveshaft share included)"),
    ("tire_pressure", 4, "Pa", "inflation pressure (0 = the tire's own)"),
    ("static_inclination", 4, "rad", "static inclination angle, ISO-W sign (from the static camber)"),
    ("inclination_cos", 4, "1", "cos of the static inclination (for the wheel axes, once per run)"),
    ("inclination_sin", 4, "1", "sin of the static inclination"),
    ("static_steer", 4, "rad", "static steer angle of each wheel from its toe (toe-in: left wheel negative)"),
    ("tire_mirror", 4, "1", "-1 where the tire file was measured on the other side (lateral outputs mirrored)"),
    ("lowspeed_damping_x", 4, "N*s/m", "low-speed tire damping k0, longitudinal"),
    ("lowspeed_damping_y", 4, "N*s/m", "low-speed tire damping k0, lateral"),
    ("relaxation_x", 4, "m", "longitudinal relaxation length σx at the static load"),
    ("relaxation_y", 4, "m", "lateral relaxation length σy at the static load"),
    ("lowspeed_limit", 1, "m/s", "speed below which the low-speed tire damping acts"),
    ("elastic_slip_x", 4, "1", "slip at which the linear tire force reaches friction, mu Fz0 / C_kappa"),
    ("elastic_slip_y", 4, "1", "tan(slip angle) at which the linear side force reaches friction, mu Fz0 / C_alpha"),
    ("spring_rate", 4, "N/m", "suspension spring rate at the wheel k"),
    ("spring_preload", 4, "N", "spring force at the design position (static sprung corner load)"),
    ("bar_rate", 4, "N/m", "anti-roll bar rate per unit differential wheel travel G I0 / Lb / lb^2"),
    ("bump_clearance", 4, "m", "travel to the bump stop"),
    ("rebound_clearance", 4, "m", "travel to the rebound stop"),
    ("stop_stiffness", 4, "N/m", "bump/rebound stop stiffness"),
    ("transversal_ratio", 4, "1", "transversal bar slope h_tb / l_tb"),
    ("longitudinal_ratio", 4, "1", "longitudinal bar slope h_lb / l_lb"),
    ("damper_offset", 4, "-", "offset of the damper velocity points in tables (forces follow)"),
    ("damper_points", 4, "-", "number of damper points"),
    ("camber_gain", 4, "rad/m", "camber change per wheel travel (top outwards positive; kinematics.py)"),
    ("camber_gain_quadratic", 4, "rad/m^2", "quadratic term of the camber curve"),
    ("bump_steer", 4, "rad/m", "toe change per wheel travel (toe-in positive)"),
    ("bump_steer_quadratic", 4, "rad/m^2", "quadratic term of the toe curve"),
    ("compliance_steer_lateral", 4, "rad/N", "steer change per lateral tire force, towards the force"),
    ("compliance_camber_lateral", 4, "rad/N", "camber change per lateral tire force, top towards the force"),
    ("compliance_steer_aligning", 4, "rad/(N*m)", "steer change per aligning moment, in its direction"),
    ("force_compliance", 1, "-", "1 = a compliance steer, 2 = a compliance camber is not zero (the second "
     "inputs pass, derivatives.stage_tires)"),
    ("wheelbase", 1, "m", "wheelbase L"),
    ("track_front", 1, "m", "front track t1"),
    ("track_rear", 1, "m", "rear track t2"),
    ("steering_ratio", 1, "1", "overall steering ratio i_s"),
    ("ackermann", 1, "1", "Ackermann fraction"),
    ("steering_offset", 1, "-", "offset of the steering table (inner angles; outer follow); -1 = none"),
    ("steering_points", 1, "-", "number of steering-table points"),
    ("air_density", 1, "kg/m^3", "air density ρ"),
    ("drag_area", 1, "m^2", "drag coefficient times frontal area Cx Af"),
    ("lift_area_front", 1, "m^2", "front lift coefficient times frontal area"),
    ("lift_area_rear", 1, "m^2", "rear lift coefficient times frontal area"),
    ("aero_side_area", 1, "m^2", "side-force slope times frontal area dC_S/dβ A_f (aero.side_coefficients)"),
    ("aero_yaw_volume", 1, "m^3", "yaw-moment slope times frontal area and wheelbase dC_N/dβ A_f L"),
    ("aero_roll_volume", 1, "m^3", "roll-moment slope times frontal area and wheelbase dC_L/dβ A_f L"),
    ("aero_table_offset", 1, "-", "offset of the aerodynamic yaw angles in tables (C_S A, C_N A L, C_L A L, "
     "ΔC_x A follow); -1 = slopes only"),
    ("aero_table_points", 1, "-", "number of aerodynamic yaw angles of the table"),
    ("aero_reference_x", 1, "m", "x of the aerodynamic moment reference (wheelbase mid-point) from the sprung CG"),
    ("aero_reference_z", 1, "m", "z of the aerodynamic moment reference (on the ground) from the sprung CG"),
    ("rolling_f0", 1, "1", "rolling-resistance coefficient f0"),
    ("rolling_fv", 1, "s^2/m^2", "rolling-resistance speed term fv"),
    ("axle_x_front", 1, "m", "front axle x relative to the sprung CG"),
    ("axle_x_rear", 1, "m", "rear axle x relative to the sprung CG"),
    ("engine_full", ENGINE_CURVE_SIZE, "-", "full-load torque curve: n, knots [rad/s], torques [N m], slopes "
     "(powertrain.pack_full_load_curve)"),
    ("engine_drag", 2, "N*m", "drag torque line b0 + b1 w"),
    ("engine_curve_speed_min", 1, "rad/s", "first speed of the full-load table"),
    ("engine_curve_speed_max", 1, "rad/s", "last speed of the full-load table"),
    ("idle_speed", 1, "rad/s", "engine idle speed"),
    ("engine_max_speed", 1, "rad/s", "rev limiter speed"),
    ("engine_inertia", 1, "kg*m^2", "engine and flywheel inertia I_e"),
    ("gearbox_inertia", 1, "kg*m^2", "clutch disc and gearbox input inertia, engine side"),
    ("gear_count", 1, "-", "number of forward gears"),
    ("gear_offset", 1, "-", "offset of the gear ratios in tables (efficiencies follow)"),
    ("reverse_ratio", 1, "1", "reverse gear ratio"),
    ("final_drive", 1, "1", "final-drive ratio"),
    ("front_share", 1, "1", "share of the drive torque at the front axle"),
    ("clutch_capacity", 1, "N*m", "clutch torque capacity"),
    ("brake_capacity", 4, "N*m", "brake torque of each wheel at full pedal"),
    ("brake_valve", 1, "-", "1 = proportioning valve on the rear brakes"),
    ("valve_knee", 1, "1", "valve cut-in pedal fraction"),
    ("valve_slope", 1, "1", "rear pressure slope after the knee"),
    ("abs_enabled", 1, "-", "1 = ABS on"),
    ("abs_rear_select_low", 1, "-", "1 = ABS select-low on the rear axle"),
    ("abs_slip_release", 1, "1", "ABS slip threshold λ1 of the release"),
    ("abs_slip_apply", 1, "1", "ABS slip below which a released wheel counts as recovered"),
    ("abs_decel_threshold", 1, "m/s^2", "ABS wheel-deceleration threshold a (signal -a)"),
    ("abs_accel_threshold", 1, "m/s^2", "ABS wheel-acceleration threshold +a"),
    ("abs_accel_high_threshold", 1, "m/s^2", "ABS wheel-acceleration threshold +A"),
    ("abs_hold_time", 1, "s", "ABS hold after a release before a further release step"),
    ("abs_min_speed", 1, "m/s", "ABS inactive below this speed"),
    ("abs_cycle_time", 1, "s", "ABS control-loop period"),
    ("abs_yaw_delay_time", 1, "s", "ABS yaw-moment build-up delay on the front axle (0: off)"),
    ("esc_enabled", 1, "-", "1 = ESC on"),
    ("esc_cycle_time", 1, "s", "ESC control-loop period"),
    ("esc_min_speed", 1, "m/s", "ESC inactive below this speed"),
    ("esc_reference_friction", 1, "1", "friction μ of the reference yaw rate's limit μ g / v"),
    ("esc_understeer_gradient", 1, "rad/(m/s^2)", "understeer gradient U of the reference single-track model"),
    ("esc_reference_time", 1, "s", "time constant of the reference yaw rate's lag"),
    ("esc_yaw_dead_band", 1, "rad/s", "yaw-rate dead band at standstill"),
    ("esc_dead_band_speed_gain", 1, "rad/m", "growth of the dead band with speed"),
    ("esc_yaw_gain", 1, "N*m*s/rad", "proportional gain of the yaw-moment law, Iz k_p"),
    ("esc_yaw_derivative_gain", 1, "N*m*s^2/rad", "derivative gain of the yaw-moment law, Iz k_d"),
    ("esc_sideslip_threshold", 1, "rad", "sideslip estimate beyond which the sideslip term acts"),
    ("esc_sideslip_gain", 1, "N*m/rad", "gain of the sideslip term, Iz k_β"),
    ("esc_actuator_time", 1, "s", "time constant of the ESC pressure's first-order lag"),
    ("esc_max_pressure", 1, "1", "largest ESC pressure at a wheel, fraction of full-pedal pressure"),
    ("esc_full_reduction_error", 1, "rad/s", "yaw-rate error excess of a full engine torque cut"),
    ("rollover_angle", 1, "rad", "|roll| beyond which the run stops (rollover)"),
    ("lift_off_time", 1, "s", "two wheels off the ground longer than this stops the run"),
    ("differentials", 11, "-", "front, rear, centre differential: kind, bias ratio, preload; coupling k, C_max"),
    ("tcs_enabled", 1, "-", "1 = traction control on"),
    ("tcs_cycle_time", 1, "s", "TCS control-loop period"),
    ("tcs_slip_target", 1, "1", "TCS target drive slip λ*"),
    ("tcs_slip_band", 1, "1", "TCS band Δλ above the target where it starts"),
    ("tcs_min_speed", 1, "m/s", "speed the drive slip is referred to below it"),
    ("tcs_engine_gain", 1, "1/s", "TCS integral gain of the torque reduction"),
    ("tcs_engine_proportional_gain", 1, "1", "TCS proportional gain of the torque reduction"),
    ("tcs_brake_gain", 1, "1/s", "TCS integral gain of the brake pressure"),
    ("tcs_max_pressure", 1, "1", "largest TCS pressure at a wheel, fraction of full-pedal pressure"),
    ("tcs_actuator_time", 1, "s", "time constant of the TCS requests' first-order lag"),
    ("electric", 1, "-", "1 = electric drive (model.electric) instead of engine and gearbox"),
    ("electric_drive", ED_N, "-", "electric-drive block: motor envelope and losses, reduction, battery, regeneration "
     "(model.electric ED_* layout)"),
    ("static_caster", 4, "rad", "static caster angle (top of the steering axis rearwards positive)"),
    ("caster_gain", 4, "rad/m", "caster change per wheel travel"),
    ("caster_gain_quadratic", 4, "rad/m^2", "quadratic term of the caster curve"),
    ("track_change", 4, "1", "half-track change per wheel travel, outwards positive"),
    ("track_change_quadratic", 4, "1/m", "quadratic term of the half-track change"),
    ("wheel_movement", 4, "1", "longitudinal wheel-centre movement per wheel travel, forwards positive"),
    ("wheel_movement_quadratic", 4, "1/m", "quadratic term of the longitudinal wheel-centre movement"),
    ("kinematic_table_offset", 20, "-", "offset in tables of curve k's table of wheel i at 4 k + i (travel, values, "
     "slopes; kinematics.KC_* curve order), -1 = its polynomial"),
    ("kinematic_table_points", 20, "-", "number of points of each kinematic table"),
    ("kinematic_table_smooth", 4, "-", "1 = the wheel's tables are monotone cubics, 0 = piecewise linear"),
    ("compliance_toe_longitudinal", 4, "rad/N", "toe change per longitudinal tire force (toe-in positive)"),
    ("compliance_camber_longitudinal", 4, "rad/N", "camber change per longitudinal tire force (top outwards)"),
    ("compliance_camber_aligning", 4, "rad/(N*m)", "camber change per aligning moment (the top the way the moment "
     "turns the front: ISO-W inclination -c Mz)"),
    ("lateral_compliance", 4, "m/N", "lateral wheel-centre movement per lateral tire force"),
    ("longitudinal_compliance", 4, "m/N", "longitudinal wheel-centre movement per longitudinal tire force"),
    ("camber_stiffness", 4, "N/rad", "the tire's dFy/dγ at the static load, straight running (the compliance "
     "camber's fixed point, kinematics.camber_force_slope)"),
    ("wheel_path", 4, "-", "1 = the wheel centre moves along a track change or longitudinal curve"),
    # the steering system (model.steering_system)
    ("kingpin_trail", 1, "m", "mechanical (caster) trail of the front steering axes at the ground"),
    ("scrub_radius", 1, "m", "scrub radius of the front steering axes (contact centre outboard of the axis)"),
    ("kingpin_lever", 1, "m", "offset of the wheel centre from the steering axis a = r_s + R tan λ (static "
     "loaded radius R)"),
    ("kingpin_inclination_lift", 1, "1", "sin λ cos λ of the kingpin inclination λ (its lift factor)"),
    ("steering_arm_inverse", 1, "1/m", "1 / steering-arm length (0 without one: no rack force)"),
    ("column_compliance", 1, "rad/(N*m)", "1 / column stiffness (0 = rigid column)"),
    ("steering_wheel_inertia", 1, "kg*m^2", "steering-wheel inertia"),
    ("rack_inertia", 1, "kg*m^2", "rack, tie-rod and road-wheel steer inertia read at the steering wheel"),
    ("steering_damping", 1, "N*m*s/rad", "viscous damping of the steering gear read at the steering wheel"),
    ("steering_friction", 1, "N*m", "Coulomb friction of rack and column read at the steering wheel"),
    ("assist_offset", 1, "-", "offset of the assist table in tables (inputs, speeds, torques row by row); -1 = none"),
    ("assist_inputs", 1, "-", "number of torsion-bar torque points of the assist table"),
    ("assist_speeds", 1, "-", "number of speeds of the assist table"),
    ("steering_wheel_stop", 1, "rad", "largest steering-wheel angle: the end stop of a free steering wheel"),
)


def _generate():
    names, offset = [], 0
    for name, size, _unit, _desc in _LAYOUT:
        globals()["P_" + name.upper()] = offset
        names.append(name)
        offset += size
    return tuple(names), offset


P_NAMES, N_PARAMS = _generate()
_P_INDEX = {}
for _n, _s, _u, _d in _LAYOUT:
    _P_INDEX[_n] = globals()["P_" + _n.upper()]


def p_index(name: str) -> int:
    """Index of packed parameter ``name`` in ``P`` (first slot for per-wheel ones)."""
    try:
        return _P_INDEX[name]
    except KeyError:
        raise KeyError(f"unknown packed parameter {name!r}; valid names: {list(P_NAMES)}") from None


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """The constant, compiled form of a vehicle (arrays are read-only).

    P : float64[N_PARAMS], tire_model : int64[4], tire_p : float64[4, TIRE_NPAR],
    tables : float64[n], road : packed road tuple (header, stations, profile) of read-only
    float64 arrays (:mod:`vdlab.model.contact`; the flat road by default, a run may pass another);
    vehicle : the source Vehicle; derived : its Derived values.
    """

    P: np.ndarray
    tire_model: np.ndarray
    tire_p: np.ndarray
    tables: np.ndarray
    road: tuple
    vehicle: object = field(repr=False)
    derived: object = field(repr=False)

    def __post_init__(self):
        from vdlab.model.contact import pack_road

        for name in ("P", "tire_model", "tire_p", "tables"):
            arr = np.array(getattr(self, name))
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "road", pack_road(self.road))

    def param(self, name: str) -> np.ndarray | float:
        """Packed value(s) by name: a float, or an array for multi-slot entries."""
        i = p_index(name)
        size = next(s for n, s, _u, _d in _LAYOUT if n == name)
        return float(self.P[i]) if size == 1 else self.P[i:i + size].copy()


def _parallel_axis(m: float, d: np.ndarray) -> np.ndarray:
    # parallel-axis (Steiner) term of a point mass m at offset d: m (|d|² I - d dᵀ)
    return m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def mass_matrix(ms: float, mu: np.ndarray, inertia_s: np.ndarray, r: np.ndarray) -> np.ndarray:
    """10 x 10 mass matrix of the sprung body (v̇, ω̇) and the four wheel travels (z̈_i).

    Kane's equations with the unsprung masses as points at ``r[i]`` (body axes,
    relative to the sprung CG) moving with the body and along its z axis.
    """
    M = np.zeros((10, 10))
    ez = np.array([0.0, 0.0, 1.0])
    M[0:3, 0:3] = (ms + mu.sum()) * np.eye(3)
    M[3:6, 3:6] = inertia_s
    for i in range(N_WHEELS):
        S = _skew(r[i])
        M[0:3, 3:6] += -mu[i] * S  # ω̇ × r = -[r]× ω̇
        M[3:6, 0:3] += mu[i] * S  # r × v̇
        M[3:6, 3:6] += _parallel_axis(mu[i], r[i])
        M[0:3, 6 + i] = mu[i] * ez
        M[6 + i, 0:3] = mu[i] * ez
        rxz = np.cross(r[i], ez)
        M[3:6, 6 + i] = mu[i] * rxz
        M[6 + i, 3:6] = mu[i] * rxz
        M[6 + i, 6 + i] = mu[i]
    return M


def esc_understeer_gradient(vehicle) -> float:
    """Understeer gradient U [rad/(m/s²)] of the ESC's reference model: ``brakes.esc_understeer_gradient``
    where given, else the vehicle's own from its linear single-track model
    (:func:`vdlab.analysis.lateral.understeer_gradient`, default compliance terms; the cornering stiffnesses
    alone where those terms leave an axle needing no slip to turn, as at the extreme of a parameter's range), and
    0 for a car that oversteers; 0 with the ESC off
    (nothing reads it then, and a car without ESC is packed without evaluating its tires for it)."""
    br = vehicle.data.brakes
    if br.esc_understeer_gradient is not None:
        return br.esc_understeer_gradient
    if not br.esc_enabled:
        return 0.0
    from vdlab.analysis.lateral import bicycle_model, understeer_gradient
    from vdlab.errors import InputError

    # the linear model's compliance terms differentiate the tires (0.1 s for a Magic Formula car): kept per
    # vehicle content and tire-file version, since a run packs its vehicle every time
    files = tuple(p.stat().st_mtime_ns if p is not None and p.exists() else None
                  for p in (vehicle.tir_path(w) for w in WHEELS))
    key = (vehicle.fingerprint, files)  # a digest: variants of one car share its name and its hash

    def gradient():
        try:
            model = bicycle_model(vehicle)
        except InputError:  # compliances so large that an axle would need no slip: the tires' stiffness alone
            model = bicycle_model(vehicle, terms=("cornering",))
        # an oversteering car's reference is neutral: above the critical speed √(-L/U) the single-track model
        # has no steady state, and its gain would change sign
        return max(0.0, float(understeer_gradient(model)))

    return remembered(_ESC_GRADIENTS, key, gradient, 32)


_ESC_GRADIENTS: dict = {}


def _pack_side_aero(res, L, a_s, h_s, put, tables) -> None:
    """Side-force, yaw- and roll-moment data (:mod:`vdlab.model.aero`): slopes, or the table against β
    (coefficients times A_f, moments also times the reference length L), and the moment reference point,
    the wheelbase mid-point on the ground, from the sprung CG."""
    area = res.frontal_area
    put("aero_side_area", res.side_force_slope * area)
    put("aero_yaw_volume", res.yaw_moment_slope * area * L)
    put("aero_roll_volume", res.roll_moment_slope * area * L)
    put("aero_reference_x", a_s - 0.5 * L)  # front axle at a_s, rear at a_s - L
    put("aero_reference_z", -h_s)  # the ground below the sprung CG
    if res.aero_yaw_angles is None:
        put("aero_table_offset", -1)
        put("aero_table_points", 0)
        return
    beta = np.asarray(res.aero_yaw_angles, dtype=float)
    extra = np.zeros(beta.shape)
    if res.drag_coefficients is not None:  # the drag beyond the cross-flow part C_x0 cos β |cos β|
        extra = np.asarray(res.drag_coefficients) - res.drag_coefficient * np.cos(beta) * np.abs(np.cos(beta))
    put("aero_table_offset", len(tables))
    put("aero_table_points", len(beta))
    tables += list(beta) + list(np.asarray(res.side_force_coefficients) * area) + \
        list(np.asarray(res.yaw_moment_coefficients) * area * L) + \
        list(np.asarray(res.roll_moment_coefficients) * area * L) + list(extra * area)


def _pack_electric(ed, der, P, put, tables) -> None:
    """An electric drive (:mod:`vdlab.model.electric`) in place of engine and gearbox: its block, a single
    gear of the reduction ratio for the code that reads gears (reverse: the motor turns backwards), the
    torque envelope in the engine-curve slots for the closed-loop driver's feedforward, and each rotor's
    inertia reflected onto its axle's wheels, i² I_r / 2 each."""
    from vdlab.model.electric import motor_shares, pack_electric_drive, pack_envelope_curve

    shares = motor_shares(ed)
    radius = der.effective_radius_front if shares[0] > 0 else der.effective_radius_rear
    put("electric", 1.0)
    P[P_ELECTRIC_DRIVE:P_ELECTRIC_DRIVE + ED_N] = pack_electric_drive(ed, radius)  # noqa: F821 (generated)
    P[P_ENGINE_FULL:P_ENGINE_FULL + ENGINE_CURVE_SIZE] = pack_envelope_curve(ed)  # noqa: F821
    put("engine_curve_speed_min", 0.0)
    put("engine_curve_speed_max", ed.max_speed)
    put("engine_max_speed", ed.max_speed)
    put("gear_count", 1)
    put("gear_offset", len(tables))
    tables += [ed.reduction_ratio, ed.reduction_efficiency]
    put("reverse_ratio", ed.reduction_ratio)
    put("final_drive", 1.0)
    put("front_share", shares[0])
    for w in range(N_WHEELS):
        if shares[0 if w < 2 else 1] > 0:
            P[P_WHEEL_INERTIA + w] += 0.5 * ed.reduction_ratio ** 2 * ed.rotor_inertia  # noqa: F821


def _has_curve(sp, curve) -> bool:
    """Whether a suspension corner gives kinematic curve ``curve`` (params.schema.KINEMATIC_CURVES)."""
    from vdlab.params.schema import KINEMATIC_CURVES

    _c, table, linear, quadratic, _limit, _unit = next(c for c in KINEMATIC_CURVES if c[0] == curve)
    return getattr(sp, table) is not None or getattr(sp, linear) != 0.0 or getattr(sp, quadratic) != 0.0


def _pack_kc_curves(sp, w, put, P, tables, tire_point, tm, fz0, r0, pressure):
    """The rest of the K&C data of wheel ``w`` (kinematics.py): caster, track change and wheel movement, the
    kinematic tables, the longitudinal-force and wheel-centre compliances, the camber stiffness."""
    from vdlab.model.kinematics import KC_N, hermite_slopes
    from vdlab.params.schema import KINEMATIC_CURVES

    assert len(KINEMATIC_CURVES) == KC_N
    put("static_caster", sp.static_caster, w)
    put("caster_gain", sp.caster_gain, w)
    put("caster_gain_quadratic", sp.caster_gain_quadratic, w)
    put("track_change", sp.track_change, w)
    put("track_change_quadratic", sp.track_change_quadratic, w)
    put("wheel_movement", sp.longitudinal_wheel_movement, w)
    put("wheel_movement_quadratic", sp.longitudinal_wheel_movement_quadratic, w)
    smooth = sp.kinematic_table_interpolation == "smooth"
    put("kinematic_table_smooth", 1.0 if smooth else 0.0, w)
    for k, (_c, table, _lin, _quad, _limit, _unit) in enumerate(KINEMATIC_CURVES):
        values = getattr(sp, table)
        if values is None:
            put("kinematic_table_offset", -1.0, 4 * k + w)
            continue
        put("kinematic_table_offset", len(tables), 4 * k + w)
        put("kinematic_table_points", len(values), 4 * k + w)
        travel = sp.kinematic_table_travel
        tables += list(travel) + list(values) + list(hermite_slopes(travel, values, smooth))
    put("compliance_toe_longitudinal", sp.longitudinal_force_compliance_steer, w)
    put("compliance_camber_longitudinal", sp.longitudinal_force_compliance_camber, w)
    put("compliance_camber_aligning", sp.aligning_moment_compliance_camber, w)
    put("lateral_compliance", sp.lateral_compliance, w)
    put("longitudinal_compliance", sp.longitudinal_compliance, w)
    if sp.longitudinal_force_compliance_camber != 0.0 or sp.aligning_moment_compliance_camber != 0.0:
        put("force_compliance", 2.0)
    elif sp.longitudinal_force_compliance_steer != 0.0:
        put("force_compliance", max(1.0, P[_P_INDEX["force_compliance"]]))
    # the tire's camber stiffness dFy/dγ at the static load, straight running: a central difference over
    # ±0.01 rad (the linear range of every model here; the compliance camber's force correction)
    if (sp.lateral_force_compliance_camber, sp.longitudinal_force_compliance_camber,
            sp.aligning_moment_compliance_camber) == (0.0, 0.0, 0.0):
        return
    h = 0.01
    vx = 10.0
    fy = [tire_point(tm.model_id, tm.p, fz0, 0.0, 0.0, g, vx, vx / r0, pressure, 1.0)[OUT_FY] for g in (-h, h)]
    put("camber_stiffness", (fy[1] - fy[0]) / (2 * h), w)


def _pack_steering_system(vehicle, P, put, tables) -> None:
    """The steering system's slots (:mod:`vdlab.model.steering_system`): front axis geometry, column, gear
    dynamics and the assist table."""
    st = vehicle.data.steering
    loaded_radius = P[P_UNLOADED_RADIUS] - P[P_STATIC_LOAD] / P[P_TIRE_VERTICAL_STIFFNESS]  # noqa: F821 (FL)
    put("kingpin_trail", st.caster_trail)
    put("scrub_radius", st.scrub_radius)
    put("kingpin_lever", st.scrub_radius + loaded_radius * math.tan(st.kingpin_inclination))
    put("kingpin_inclination_lift", math.sin(st.kingpin_inclination) * math.cos(st.kingpin_inclination))
    put("steering_arm_inverse", 0.0 if st.steering_arm is None else 1.0 / st.steering_arm)
    put("column_compliance", 0.0 if st.column_stiffness is None else 1.0 / st.column_stiffness)
    put("steering_wheel_inertia", st.steering_wheel_inertia)
    put("rack_inertia", st.rack_inertia)
    put("steering_damping", st.steering_damping)
    put("steering_friction", st.friction_torque)
    put("steering_wheel_stop", st.max_steering_wheel_angle)
    if st.assist_torque is None:
        put("assist_offset", -1)
        return
    put("assist_offset", len(tables))
    put("assist_inputs", len(st.assist_input_torque))
    put("assist_speeds", len(st.assist_speed))
    tables += list(st.assist_input_torque) + list(st.assist_speed) + list(st.assist_torque)


def pack_vehicle(vehicle) -> VehicleModel:
    """Pack a validated :class:`vdlab.Vehicle` into a :class:`VehicleModel`."""
    from vdlab.model.contact import flat_road
    from vdlab.model.differentials import DIFF_N, pack_differentials
    from vdlab.model.powertrain import DRIVE_CODES, driveline_wheel_inertia, front_torque_share
    from vdlab.model.tires.kernel import tire_point
    from vdlab.params.schema import kc_in_use
    from vdlab.tires import from_params

    d = vehicle.data
    gen = d.general
    der = vehicle.derived
    P = np.zeros(N_PARAMS)
    tables: list[float] = []

    def put(name, value, w=None):
        P[_P_INDEX[name] + (0 if w is None else w)] = value

    m, L = gen.mass, gen.wheelbase
    ms = der.sprung_mass
    a_s, h_s = der.sprung_cg_to_front_axle, der.sprung_cg_height
    put("gravity", G)
    put("mass", m)
    put("sprung_mass", ms)
    mu = np.array([gen.unsprung_mass_front] * 2 + [gen.unsprung_mass_rear] * 2)
    fz0 = np.array(der.static_wheel_loads)
    tire_p = np.zeros((N_WHEELS, TIRE_NPAR))
    tire_model = np.zeros(N_WHEELS, dtype=np.int64)
    r = np.zeros((N_WHEELS, 3))
    for w, name in enumerate(WHEELS):
        front = name[0] == "f"
        side = 1.0 if name[1] == "l" else -1.0
        tp = d.tire.corner(name)
        sp = kc_in_use(d.suspension.corner(name))  # K&C data switched off count as zero (the schema's switch)
        tv = tire_values(vehicle, name)
        tm = from_params(tp, vehicle.base_dir)
        tire_model[w] = tm.model_id
        tire_p[w, :] = tm.p
        r0, kt = tv["unloaded_radius"], tv["vertical_stiffness"]
        track = gen.track_front if front else gen.track_rear
        r[w] = (a_s if front else a_s - L, side * track / 2, r0 - fz0[w] / kt - h_s)
        put("unsprung_mass", mu[w], w)
        put("wheel_x", r[w, 0], w)
        put("wheel_y", r[w, 1], w)
        put("wheel_z0", r[w, 2], w)
        put("side", side, w)
        put("axle_sign", -1.0 if front else 1.0, w)
        put("static_load", fz0[w], w)
        put("unloaded_radius", r0, w)
        put("tire_vertical_stiffness", kt, w)
        put("tire_vertical_damping", tp.vertical_damping, w)
        put("wheel_inertia", tp.wheel_inertia, w)
        pressure = tp.pressure if tp.pressure is not None else tm.pressure
        put("tire_pressure", pressure, w)
        # camber positive top outwards -> ISO-W inclination: left wheel negative, right wheel positive
        inclination = -side * sp.static_camber
        put("static_inclination", inclination, w)
        put("inclination_cos", math.cos(inclination), w)
        put("inclination_sin", math.sin(inclination), w)
        put("static_steer", -side * sp.static_toe, w)  # toe-in turns each wheel towards the centreline
        # a tire measured on one side runs mirrored on the other (MF-Tyre TYRESIDE): alpha, gamma in and
        # Fy, Mx, Mz out change sign
        put("tire_mirror", -1.0 if tm.side and tm.side != ("left" if side > 0 else "right") else 1.0, w)
        # low-speed damping: critical damping of the tire's slip spring C/σ; longitudinally with the
        # wheel's equivalent mass I_w/R0² (the lighter mass on that spring), laterally the corner mass
        out = tire_point(tm.model_id, tm.p, fz0[w], 0.0, 0.0, 0.0, 10.0, 10.0 / r0, pressure, 1.0)
        corner_mass = fz0[w] / G
        sx, sy = max(out[OUT_SIGMA_X], 1e-3), max(out[OUT_SIGMA_Y], 1e-3)
        # the wheel centre's compliance in series with the tire's carcass: σ + C c (kinematics.py)
        sx, sy = sx + abs(out[OUT_KXK]) * sp.longitudinal_compliance, sy + abs(out[OUT_KYA]) * sp.lateral_compliance
        put("relaxation_x", sx, w)
        put("relaxation_y", sy, w)
        put("lowspeed_damping_x", 2.0 * np.sqrt(abs(out[OUT_KXK]) / sx * tp.wheel_inertia / r0 ** 2), w)
        put("lowspeed_damping_y", 2.0 * np.sqrt(abs(out[OUT_KYA]) / sy * corner_mass), w)
        # the tire's elastic limit: its deflection at rest cannot exceed what the sliding force holds,
        # mu Fz / (C / sigma), i.e. sigma times these slips (load-independent as C grows with Fz)
        put("elastic_slip_x", out[OUT_MUX] * fz0[w] / max(abs(out[OUT_KXK]), 1e-9), w)
        put("elastic_slip_y", out[OUT_MUY] * fz0[w] / max(abs(out[OUT_KYA]), 1e-9), w)
        put("spring_rate", sp.spring_rate, w)
        # preload: the spring carries the static sprung corner load at the design position
        put("spring_preload", fz0[w] - mu[w] * G, w)
        kbar = 0.0
        if sp.anti_roll_bar_lever is not None:
            kbar = sp.anti_roll_bar_torsional_stiffness / sp.anti_roll_bar_lever ** 2  # G I0 / Lb / lb²
        put("bar_rate", kbar, w)
        put("bump_clearance", sp.bump_stop_clearance, w)
        put("rebound_clearance", sp.rebound_stop_clearance, w)
        put("stop_stiffness", sp.bump_stop_stiffness, w)
        # a track change or longitudinal curve replaces its bar's jacking (kinematics.py, the schema's words)
        track_curve, movement_curve = _has_curve(sp, "track_change"), _has_curve(sp, "wheel_movement")
        put("transversal_ratio", 0.0 if track_curve else sp.transversal_bar_height / sp.transversal_bar_length, w)
        put("longitudinal_ratio",
            0.0 if movement_curve else sp.longitudinal_bar_height / sp.longitudinal_bar_length, w)
        put("damper_offset", len(tables), w)
        put("damper_points", len(sp.damper_velocity), w)
        tables += list(sp.damper_velocity) + list(sp.damper_force)
        put("camber_gain", sp.camber_gain, w)
        put("camber_gain_quadratic", sp.camber_gain_quadratic, w)
        put("bump_steer", sp.bump_steer, w)
        put("bump_steer_quadratic", sp.bump_steer_quadratic, w)
        put("compliance_steer_lateral", sp.lateral_force_compliance_steer, w)
        put("compliance_camber_lateral", sp.lateral_force_compliance_camber, w)
        put("compliance_steer_aligning", sp.aligning_moment_compliance_steer, w)
        if sp.lateral_force_compliance_camber != 0.0:
            put("force_compliance", 2.0)
        elif (sp.lateral_force_compliance_steer, sp.aligning_moment_compliance_steer) != (0.0, 0.0):
            put("force_compliance", max(1.0, P[_P_INDEX["force_compliance"]]))
        _pack_kc_curves(sp, w, put, P, tables, tire_point, tm, fz0[w], r0, pressure)
        put("wheel_path", 1.0 if track_curve or movement_curve else 0.0, w)
    put("lowspeed_limit", 1.0)
    # sprung-mass inertia about its CG: remove the unsprung point masses and shift the axis
    J_G = np.array([[gen.roll_inertia, -gen.product_inertia_xy, -gen.product_inertia_xz],
                    [-gen.product_inertia_xy, gen.pitch_inertia, -gen.product_inertia_yz],
                    [-gen.product_inertia_xz, -gen.product_inertia_yz, gen.yaw_inertia]])
    d_S = np.array([gen.cg_to_front_axle - a_s, 0.0, h_s - gen.cg_height])  # S relative to the vehicle CG
    J_S = J_G - _parallel_axis(ms, d_S)
    for w in range(N_WHEELS):
        J_S -= _parallel_axis(mu[w], r[w] + d_S)
    if np.linalg.eigvalsh(J_S).min() <= 0:
        raise ValueError("the sprung-mass inertia left after removing the unsprung masses is not positive")
    P[P_INERTIA_SPRUNG:P_INERTIA_SPRUNG + 9] = J_S.ravel()  # noqa: F821 (generated)
    M = mass_matrix(ms, mu, J_S, r)
    P[P_MASS_MATRIX_INV:P_MASS_MATRIX_INV + 100] = np.linalg.inv(M).ravel()  # noqa: F821
    put("wheelbase", L)
    put("track_front", gen.track_front)
    put("track_rear", gen.track_rear)
    st = d.steering
    put("steering_ratio", st.ratio)
    put("ackermann", st.ackermann)
    if st.geometry_inner is not None:
        put("steering_offset", len(tables))
        put("steering_points", len(st.geometry_inner))
        tables += list(st.geometry_inner) + list(st.geometry_outer)
    else:
        put("steering_offset", -1)
    res = d.resistances
    put("air_density", res.air_density)
    put("drag_area", res.drag_coefficient * res.frontal_area)
    put("lift_area_front", res.lift_coefficient_front * res.frontal_area)
    put("lift_area_rear", res.lift_coefficient_rear * res.frontal_area)
    _pack_side_aero(res, L, a_s, h_s, put, tables)
    put("rolling_f0", res.rolling_resistance_f0)
    put("rolling_fv", res.rolling_resistance_fv)
    put("axle_x_front", a_s)
    put("axle_x_rear", a_s - L)
    if d.electric_drive is not None:
        _pack_electric(d.electric_drive, der, P, put, tables)
    else:
        P[P_ENGINE_FULL:P_ENGINE_FULL + ENGINE_CURVE_SIZE] = pack_full_load_curve(d.engine)  # noqa: F821
        P[P_ENGINE_DRAG:P_ENGINE_DRAG + 2] = drag_line(d.engine)  # noqa: F821
        put("idle_speed", d.engine.idle_speed)
        put("engine_max_speed", d.engine.max_speed)
        tr = d.transmission
        put("engine_inertia", d.engine.inertia)
        put("gearbox_inertia", tr.gearbox_inertia)
        put("engine_curve_speed_min", d.engine.torque_curve_speed[0])
        put("engine_curve_speed_max", d.engine.torque_curve_speed[-1])
        put("gear_count", len(tr.gear_ratios))
        put("gear_offset", len(tables))
        tables += list(tr.gear_ratios) + list(tr.efficiencies)
        put("reverse_ratio", tr.reverse_ratio)
        put("final_drive", tr.final_drive_ratio)
        put("front_share", front_torque_share(tr.drive, tr.torque_split_front))
        extra = np.zeros(N_WHEELS)
        driveline_wheel_inertia(DRIVE_CODES[tr.drive], tr.driveshaft_inertia, extra)
        for w in range(N_WHEELS):
            P[P_WHEEL_INERTIA + w] += extra[w]  # noqa: F821 (generated)
        put("clutch_capacity", tr.clutch_capacity)
    br = d.brakes
    for w in range(N_WHEELS):
        put("brake_capacity", (br.max_torque_front if w < 2 else br.max_torque_rear) / 2.0, w)
    put("brake_valve", 1.0 if br.distribution == "valve" else 0.0)
    put("valve_knee", br.valve_knee)
    put("valve_slope", br.valve_slope)
    put("abs_enabled", 1.0 if br.abs_enabled else 0.0)
    put("abs_rear_select_low", 1.0 if br.abs_rear_select_low else 0.0)
    put("abs_slip_release", br.abs_slip_release)
    put("abs_slip_apply", br.abs_slip_apply)
    put("abs_decel_threshold", br.abs_decel_threshold)
    put("abs_accel_threshold", br.abs_accel_threshold)
    put("abs_accel_high_threshold", br.abs_accel_high_threshold)
    put("abs_hold_time", br.abs_hold_time)
    put("abs_min_speed", br.abs_min_speed)
    put("abs_cycle_time", br.abs_cycle_time)
    put("abs_yaw_delay_time", br.abs_yaw_delay_time)
    put("esc_enabled", 1.0 if br.esc_enabled else 0.0)
    put("esc_cycle_time", br.esc_cycle_time)
    put("esc_min_speed", br.esc_min_speed)
    put("esc_reference_friction", br.esc_reference_friction)
    put("esc_understeer_gradient", esc_understeer_gradient(vehicle))
    put("esc_reference_time", br.esc_reference_time)
    put("esc_yaw_dead_band", br.esc_yaw_dead_band)
    put("esc_dead_band_speed_gain", br.esc_dead_band_speed_gain)
    # the gains are given per yaw inertia (they then suit any car's size): M = Iz (k_p e + k_d de/dt)
    put("esc_yaw_gain", gen.yaw_inertia * br.esc_yaw_gain)
    put("esc_yaw_derivative_gain", gen.yaw_inertia * br.esc_yaw_derivative_gain)
    put("esc_sideslip_threshold", br.esc_sideslip_threshold)
    put("esc_sideslip_gain", gen.yaw_inertia * br.esc_sideslip_gain)
    put("esc_actuator_time", br.esc_actuator_time)
    put("esc_max_pressure", br.esc_max_pressure)
    put("esc_full_reduction_error", br.esc_full_reduction_error)
    put("rollover_angle", np.radians(60.0))
    put("lift_off_time", 0.5)
    if d.transmission is not None:  # an electric drive's axles have open differentials (a zero block)
        P[P_DIFFERENTIALS:P_DIFFERENTIALS + DIFF_N] = pack_differentials(d.transmission)  # noqa: F821 (generated)
    for name in ("enabled", "cycle_time", "slip_target", "slip_band", "min_speed", "engine_gain",
                 "engine_proportional_gain", "brake_gain", "max_pressure", "actuator_time"):
        put("tcs_" + name, float(getattr(br, "tcs_" + name)))
    _pack_steering_system(vehicle, P, put, tables)
    return VehicleModel(P=P, tire_model=tire_model, tire_p=tire_p, tables=np.array(tables, dtype=float),
                        road=flat_road(), vehicle=vehicle, derived=der)
