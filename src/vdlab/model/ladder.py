"""The model ladder: kinematic, linear single-track and nonlinear single-track vehicles.

The same vehicle file runs at four levels of detail (the fourth, the 14-DOF
model, is :mod:`vdlab.model.derivatives`). All three simple models share one
planar state (:data:`LX_*`), one packed parameter record (:data:`LP_*`, from
:func:`pack_ladder`), the driver-input table of :mod:`vdlab.sim.inputs` and
the channel registry of :mod:`vdlab.sim.channels`; channels a model does
not compute are left at zero (never NaN, see :data:`MODEL_CHANNELS`).

Kinematic (no slip; Rajamani, *Vehicle Dynamics and Control*, §2.2)
    The rear axle moves along the vehicle's x axis and the front axle along
    its wheel, so ``r = v_x tan δ / L`` and the CG lateral velocity is
    ``v_y = l2 r`` (δ = δ_H / i_s, the mean road-wheel angle; ``v_x`` the
    longitudinal speed, equal at every body point).
Linear single-track (Genta, *Motor Vehicle Dynamics*, §5.5)
    States ``v_y, r``; ``m (v̇_y + v_x r) = C_f α_f + C_r α_r``,
    ``I_z ṙ = l1 C_f α_f − l2 C_r α_r`` with ``α_f = δ − (v_y + l1 r)/v_x``,
    ``α_r = −(v_y − l2 r)/v_x`` and the effective axle cornering stiffnesses of
    :func:`vdlab.analysis.lateral.bicycle_model` (the tires at their static
    loads plus the understeer terms of :mod:`vdlab.analysis.understeer`:
    static and roll camber, aligning moments, load transfer, tire compliance),
    so its steady state is the closed form of :mod:`vdlab.analysis.lateral`.
Nonlinear single-track
    Each axle's force is the sum of its two tires, each evaluated with the
    vehicle's tire kernel at the axle's slip angle and its own load: static
    load, aerodynamic lift, longitudinal transfer ``m a_x h / L`` and lateral
    transfer per axle from roll stiffness and roll centres (Gillespie,
    *Fundamentals of Vehicle Dynamics*, ch. 6 and 8; :mod:`vdlab.analysis.roll`:
    the tires' vertical compliance in series with the springs, the body and
    the unsprung masses rolling about the roll axis), with ``a_y ≈ v_x r``
    (exact in steady state), the axle forces ``m a_y l2/L``, ``m a_y l1/L``
    and ``a_x`` from the longitudinal force map, so there is no algebraic
    loop. Each wheel keeps the body's camber, ``γ = γ0 + φ`` (ISO-W), turned
    by the K&C data as in the full model (:mod:`vdlab.model.kinematics`; a
    table by its slope and curvature about the design position): the camber
    and toe curves at the wheel's travel ``∓ t φ_s/2`` in the suspension roll
    ``φ_s = φ − ΔF_z t/K_t`` (the body roll less the tires' own), and the
    lateral-force and aligning-moment compliance steer and camber under the
    tire's pure-slip forces, a fixed point found by repeated tire passes
    (:data:`COMPLIANCE_PASSES`). The tires' aligning moments enter the yaw
    balance. Pure lateral slip (κ = 0); the longitudinal
    force of each tire reduces its side force by the friction ellipse
    ``F_y = F_y0 √(1 − (F_x / μ_x F_z)²)`` (Milliken & Milliken, *Race Car
    Vehicle Dynamics*, ch. 2). No tire relaxation. The quasi-static roll
    angle fills the ``roll`` channel.

Longitudinal motion (all three): a point mass, ``m v̇_x = F_drive − F_brake −
F_roll − F_drag`` (+ ``m v_y r`` and the front-force components in the
nonlinear model), or the speed held constant (``hold_speed``: an ideal speed
controller, ``v̇_x = 0``, and then no longitudinal tire force). Force maps: drive ``T_e(θ, ω_e) i η / R_e`` with the engine
kernel of :mod:`vdlab.model.powertrain` at ``ω_e = max(v_x i / R_e, ω_idle)``, ``R_e`` the effective rolling radius
at the static load (as the full model's wheels and :mod:`vdlab.analysis.performance`)
(clutch locked; efficiency ``1/η`` in overrun), scaled by ``1 − clutch``,
shared by ``front_share``; brakes ``pedal · T_max,axle / R_e`` opposing the
motion (no valve, no ABS; in the nonlinear model each tire's force is
limited to ``μ_x F_z``). Below ``V_LOW`` the slip-angle denominators are held
at ``V_LOW`` (these models are not for launches from rest).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vdlab.jit import jit
from vdlab.model.derivatives import record_inputs
from vdlab.model.kinematics import compliance_inclination, compliance_steer, curve_change
from vdlab.model.powertrain import ENGINE_CURVE_SIZE, engine_torque, gear_ratio_and_efficiency, pack_full_load_curve
from vdlab.model.tires.common import (
    LANE_ALPHA, LANE_FZ, LANE_OMEGA, LANE_SIZE, LANES, OUT_FY, OUT_MUX, OUT_MZ, TIRE_NOUT, lane_output,
    set_lane_inputs,
)
from vdlab.model.tires.kernel import load_tire_lanes
from vdlab.model.tires.kernel import tire_forces_lanes_xy as tire_forces
from vdlab.sim.channels import (
    CH_AERO_DRAG, CH_AERO_LIFT_FRONT, CH_AERO_LIFT_REAR, CH_AX, CH_AY, CH_COURSE_ANGLE, CH_ENGINE_SPEED,
    CH_ENGINE_TORQUE, CH_FX, CH_FY, CH_FZ, CH_PATH_CURVATURE, CH_ROLL, CH_SIDESLIP, CH_SLIP_ANGLE, CH_SPEED,
    CH_STEER_ANGLE, CH_THROTTLE, CH_TIME, CH_VX, CH_VY, CH_WHEEL_SPEED, CH_X, CH_Y, CH_YAW, CH_YAW_RATE, N_CHANNELS,
)
from vdlab.sim.integrators import rk4_step, stage_point
from vdlab.sim.loop import held_gear, interpolate_inputs
from vdlab.sim.inputs import IN_BRAKE, IN_CLUTCH, IN_GEAR, IN_ROAD_FRICTION, IN_STEERING_WHEEL, IN_THROTTLE

__all__ = ["MODELS", "MODEL_CODES", "MODEL_CHANNELS", "LadderModel", "pack_ladder", "ladder_rhs", "ladder_loop",
           "LX_X", "LX_Y", "LX_YAW", "LX_VX", "LX_VY", "LX_R", "N_LADDER_STATE", "V_LOW", "P_NAMES_LADDER"]

# model codes (the compiled loop dispatches on them)
KINEMATIC = 0
LINEAR_SINGLE_TRACK = 1
SINGLE_TRACK = 2
MODEL_CODES = {"kinematic": KINEMATIC, "linear_single_track": LINEAR_SINGLE_TRACK, "single_track": SINGLE_TRACK}
MODELS = ("kinematic", "linear_single_track", "single_track", "full")

# planar state
LX_X = 0  # earth-fixed X of the CG [m]
LX_Y = 1  # earth-fixed Y of the CG [m]
LX_YAW = 2  # yaw angle ψ [rad]
LX_VX = 3  # longitudinal velocity, vehicle axes [m/s]
LX_VY = 4  # lateral velocity of the CG, vehicle axes [m/s] (algebraic in the kinematic model)
LX_R = 5  # yaw rate [rad/s] (algebraic in the kinematic model)
N_LADDER_STATE = 6

V_LOW = 1.0  # m/s: smallest speed in the slip-angle and kinematic denominators
BRAKE_FADE_SPEED = 0.5  # m/s: brake and rolling-resistance forces fade to zero below this speed

_COMMON = ("time", "x", "y", "yaw", "vx", "vy", "speed", "ax", "ay", "yaw_rate", "sideslip", "course_angle",
           "path_curvature", "steering_wheel_angle", "throttle", "brake_pedal", "clutch_pedal", "gear",
           "road_friction", "engine_speed", "engine_torque", "aero_drag", "aero_lift_front", "aero_lift_rear",
           "steer_angle_fl", "steer_angle_fr")
_TIRES = tuple(f"{q}_{w}" for q in ("fx", "fy", "fz", "slip_angle", "wheel_speed") for w in ("fl", "fr", "rl", "rr"))
MODEL_CHANNELS = {
    "kinematic": _COMMON,
    "linear_single_track": _COMMON + tuple(f"{q}_{w}" for q in ("fy", "slip_angle") for w in ("fl", "fr", "rl",
                                                                                              "rr")),
    "single_track": _COMMON + _TIRES + ("roll",),
}

# (name, size, unit, description): the one declaration of the packed ladder parameters
_LAYOUT = (
    ("gravity", 1, "m/s^2", "g"),
    ("mass", 1, "kg", "total mass m"),
    ("yaw_inertia", 1, "kg*m^2", "yaw inertia of the complete vehicle about its CG, Iz"),
    ("cg_to_front", 1, "m", "CG to front axle l1"),
    ("cg_to_rear", 1, "m", "CG to rear axle l2"),
    ("wheelbase", 1, "m", "L"),
    ("track_front", 1, "m", "t1"),
    ("track_rear", 1, "m", "t2"),
    ("cg_height", 1, "m", "h"),
    ("steering_ratio", 1, "1", "i_s"),
    ("max_steering_wheel_angle", 1, "rad", "steering-wheel angle limit (input clipped)"),
    ("tire_mirror", 4, "1", "-1 where a wheel's tire was measured on the other side (lateral outputs mirrored)"),
    ("cornering_stiffness_front", 1, "N/rad", "Cf, both front tires at the static loads"),
    ("cornering_stiffness_rear", 1, "N/rad", "Cr, both rear tires at the static loads"),
    ("static_axle_load_front", 1, "N", "static front axle load"),
    ("static_axle_load_rear", 1, "N", "static rear axle load"),
    ("roll_moment", 1, "kg*m", "M h: rolling masses times their height above the roll axis (analysis.roll)"),
    ("roll_center_front", 1, "m", "front roll-centre height"),
    ("roll_center_rear", 1, "m", "rear roll-centre height"),
    ("roll_stiffness_front", 1, "N*m/rad", "springs + bar in series with the tires"),
    ("roll_stiffness_rear", 1, "N*m/rad", "springs + bar in series with the tires"),
    ("roll_center_share_front", 1, "1", "K_t/(K_s + K_t): roll-centre force share on the outer tire"),
    ("roll_center_share_rear", 1, "1", "K_t/(K_s + K_t), rear"),
    ("inclination_front", 1, "rad", "static inclination of the front left wheel, ISO-W (right: opposite)"),
    ("inclination_rear", 1, "rad", "static inclination of the rear left wheel, ISO-W"),
    ("kc_front", 8, "-", "front K&C (kinematics.py, the left wheel; the right mirrored): camber curve linear "
     "[rad/m], quadratic [rad/m^2], toe curve linear, quadratic, lateral-force compliance steer [rad/N], "
     "lateral-force compliance camber [rad/N], aligning-moment compliance steer and camber [rad/(N m)]"),
    ("kc_rear", 8, "-", "rear K&C, as kc_front"),
    ("tire_roll_stiffness_front", 1, "N*m/rad", "the front tires' roll stiffness K_t (suspension roll "
     "φ − ΔFz t/K_t)"),
    ("tire_roll_stiffness_rear", 1, "N*m/rad", "the rear tires' roll stiffness K_t"),
    ("radius_front", 1, "m", "front effective rolling radius R_e at the static load"),
    ("radius_rear", 1, "m", "rear effective rolling radius R_e"),
    ("pressure_front", 1, "Pa", "front tire pressure (0 = the tire's own)"),
    ("pressure_rear", 1, "Pa", "rear tire pressure"),
    ("air_density", 1, "kg/m^3", "ρ"),
    ("drag_area", 1, "m^2", "Cx A"),
    ("lift_area_front", 1, "m^2", "Cz,f A"),
    ("lift_area_rear", 1, "m^2", "Cz,r A"),
    ("rolling_f0", 1, "1", "f0"),
    ("rolling_fv", 1, "s^2/m^2", "fv"),
    ("engine_full", ENGINE_CURVE_SIZE, "-", "full-load curve (powertrain.pack_full_load_curve)"),
    ("engine_drag", 2, "N*m", "drag line b0, b1"),
    ("engine_curve_speed_min", 1, "rad/s", "first full-load speed"),
    ("engine_curve_speed_max", 1, "rad/s", "last full-load speed"),
    ("idle_speed", 1, "rad/s", "idle"),
    ("engine_max_speed", 1, "rad/s", "rev limit"),
    ("reverse_ratio", 1, "1", "reverse gear ratio"),
    ("final_drive", 1, "1", "i_0"),
    ("front_share", 1, "1", "share of the drive force at the front axle"),
    ("brake_torque_front", 1, "N*m", "front axle brake torque at full pedal"),
    ("brake_torque_rear", 1, "N*m", "rear axle brake torque at full pedal"),
    ("hold_speed", 1, "-", "1 = speed held constant (ideal speed controller)"),
)


def _generate():
    names, offset = [], 0
    for name, size, _unit, _desc in _LAYOUT:
        globals()["LP_" + name.upper()] = offset
        names.append(name)
        offset += size
    return tuple(names), offset


P_NAMES_LADDER, N_LADDER_PARAMS = _generate()
_INDEX = {n: globals()["LP_" + n.upper()] for n, _s, _u, _d in _LAYOUT}


@dataclass(frozen=True, eq=False)
class LadderModel:
    """Constant data of a simple model: parameter record ``P``, each wheel's tire (``tire_model``
    int64[4], ``tire_p`` [4, TIRE_NPAR], FL FR RL RR: the axle's tire on both of its wheels), gear ratios
    and efficiencies."""

    P: np.ndarray
    tire_model: np.ndarray
    tire_p: np.ndarray
    gear_ratios: np.ndarray
    efficiencies: np.ndarray
    vehicle: object = field(repr=False)

    def __post_init__(self):
        # read-only like VehicleModel's arrays: the shared kernels (tires, engine) then compile once for
        # both loops (numba types read-only and writable arrays apart)
        for name in ("P", "tire_model", "tire_p", "gear_ratios", "efficiencies"):
            arr = np.array(getattr(self, name))
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def param(self, name: str) -> float:
        return float(self.P[_INDEX[name]])


def pack_ladder(vehicle, hold_speed: bool = False) -> LadderModel:
    """Pack a validated vehicle for the simple models (the FL and RL tires stand for their axles)."""
    if vehicle.data.electric_drive is not None:
        from vdlab.errors import InputError, Problem

        raise InputError([Problem("model", f"the simple models drive through an engine and a gearbox; "
                                  f"{vehicle.name} has an electric drive: run it with model = 'full'", "ladder")])
    from vdlab.analysis.lateral import bicycle_model
    from vdlab.analysis.roll import roll_moment, roll_stiffness
    from vdlab.model.powertrain import front_torque_share
    from vdlab.model.kinematics import curve_coefficients
    from vdlab.params.derived import G, drag_line
    from vdlab.params.schema import kc_in_use
    from vdlab.tires import from_params

    d, der, gen = vehicle.data, vehicle.derived, vehicle.data.general
    P = np.zeros(N_LADDER_PARAMS)

    def put(name, value):
        P[_INDEX[name]] = value

    c = bicycle_model(vehicle)  # effective axle stiffnesses of the extended linear theory
    k = roll_stiffness(vehicle)
    tire_p, tire_model, pressure, mirror = [], [], [], []
    for wheel in ("fl", "rl"):
        tm = from_params(d.tire.corner(wheel), vehicle.base_dir)
        tire_model.append(tm.model_id)
        tire_p.append(np.array(tm.p))
        given = d.tire.corner(wheel).pressure
        pressure.append(given if given is not None else tm.pressure)
        # the axle's tire on both wheels, mirrored on the side it was not measured for (as model.pack)
        mirror += [-1.0 if tm.side and tm.side != side else 1.0 for side in ("left", "right")]
    values = dict(
        gravity=G, mass=gen.mass, yaw_inertia=gen.yaw_inertia, cg_to_front=gen.cg_to_front_axle,
        cg_to_rear=gen.cg_to_rear_axle, wheelbase=gen.wheelbase, track_front=gen.track_front,
        track_rear=gen.track_rear, cg_height=gen.cg_height, steering_ratio=d.steering.ratio,
        max_steering_wheel_angle=d.steering.max_steering_wheel_angle,
        cornering_stiffness_front=c.cornering_stiffness_front, cornering_stiffness_rear=c.cornering_stiffness_rear,
        static_axle_load_front=der.static_axle_load_front, static_axle_load_rear=der.static_axle_load_rear,
        roll_moment=roll_moment(vehicle), roll_center_front=der.roll_center_height_front,
        roll_center_rear=der.roll_center_height_rear, roll_stiffness_front=k.front, roll_stiffness_rear=k.rear,
        roll_center_share_front=k.roll_center_share_front, roll_center_share_rear=k.roll_center_share_rear,
        # camber positive top outwards -> ISO-W inclination of the left wheel −γ0 (as model.pack)
        inclination_front=-d.suspension.corner("fl").static_camber,
        inclination_rear=-d.suspension.corner("rl").static_camber,
        radius_front=der.effective_radius_front, radius_rear=der.effective_radius_rear,
        pressure_front=pressure[0], pressure_rear=pressure[1], air_density=d.resistances.air_density,
        drag_area=d.resistances.drag_coefficient * d.resistances.frontal_area,
        lift_area_front=d.resistances.lift_coefficient_front * d.resistances.frontal_area,
        lift_area_rear=d.resistances.lift_coefficient_rear * d.resistances.frontal_area,
        rolling_f0=d.resistances.rolling_resistance_f0, rolling_fv=d.resistances.rolling_resistance_fv,
        engine_curve_speed_min=d.engine.torque_curve_speed[0], engine_curve_speed_max=d.engine.torque_curve_speed[-1],
        idle_speed=d.engine.idle_speed, engine_max_speed=d.engine.max_speed,
        reverse_ratio=d.transmission.reverse_ratio, final_drive=d.transmission.final_drive_ratio,
        front_share=front_torque_share(d.transmission.drive, d.transmission.torque_split_front),
        brake_torque_front=d.brakes.max_torque_front, brake_torque_rear=d.brakes.max_torque_rear,
        hold_speed=1.0 if hold_speed else 0.0,
    )
    for name, value in values.items():
        put(name, value)
    P[LP_TIRE_MIRROR:LP_TIRE_MIRROR + 4] = mirror  # noqa: F821 (generated)
    for wheel, offset in (("fl", LP_KC_FRONT), ("rl", LP_KC_REAR)):  # noqa: F821 (generated)
        sp = kc_in_use(d.suspension.corner(wheel))  # the K&C switch as in the full model
        P[offset:offset + 8] = (*curve_coefficients(sp, "camber"), *curve_coefficients(sp, "toe"),
                                sp.lateral_force_compliance_steer, sp.lateral_force_compliance_camber,
                                sp.aligning_moment_compliance_steer, sp.aligning_moment_compliance_camber)
    put("tire_roll_stiffness_front", k.tire_front)
    put("tire_roll_stiffness_rear", k.tire_rear)
    P[LP_ENGINE_FULL:LP_ENGINE_FULL + ENGINE_CURVE_SIZE] = pack_full_load_curve(d.engine)  # noqa: F821 (generated)
    P[LP_ENGINE_DRAG:LP_ENGINE_DRAG + 2] = drag_line(d.engine)  # noqa: F821
    axle = [0, 0, 1, 1]  # FL, FR, RL, RR: each wheel carries its axle's tire (the kernel takes four at once)
    return LadderModel(P=P, tire_model=np.array([tire_model[a] for a in axle], dtype=np.int64),
                       tire_p=np.array([tire_p[a] for a in axle]),
                       gear_ratios=np.array(d.transmission.gear_ratios, dtype=float),
                       efficiencies=np.array(d.transmission.efficiencies, dtype=float), vehicle=vehicle)


@jit
def longitudinal_forces(P, gears, effs, vx, throttle, brake, clutch, gear, out):
    """Force maps [N]: out[0..1] drive force front/rear, out[2..3] brake force front/rear (signed,
    opposing vx), out[4] rolling resistance + drag (signed), out[5] engine speed, out[6] engine torque,
    out[7] drag, out[8..9] lift front/rear."""
    i_tot, eta = gear_ratio_and_efficiency(gear, gears, effs, P[LP_REVERSE_RATIO], P[LP_FINAL_DRIVE])  # noqa
    r_f, r_r = P[LP_RADIUS_FRONT], P[LP_RADIUS_REAR]  # noqa: F821
    s = P[LP_FRONT_SHARE]  # noqa: F821
    r_drive = s * r_f + (1.0 - s) * r_r
    w_e = max(vx * i_tot / r_drive, P[LP_IDLE_SPEED])  # noqa: F821 - clutch locked: ω_e = v i / R_e
    t_e = engine_torque(throttle, w_e, P[LP_ENGINE_FULL:LP_ENGINE_FULL + ENGINE_CURVE_SIZE],  # noqa: F821
                        P[LP_ENGINE_DRAG:LP_ENGINE_DRAG + 2],
                        P[LP_ENGINE_CURVE_SPEED_MIN], P[LP_ENGINE_CURVE_SPEED_MAX], P[LP_IDLE_SPEED],  # noqa
                        P[LP_ENGINE_MAX_SPEED])  # noqa: F821
    e = eta if t_e * i_tot >= 0.0 else 1.0 / eta  # overrun: the wheels supply |T| i / η
    f_drive = t_e * i_tot * e * (1.0 - min(max(clutch, 0.0), 1.0)) / r_drive  # tractive force T i η / R
    out[0] = s * f_drive
    out[1] = (1.0 - s) * f_drive
    sgn = 1.0 if vx >= 0.0 else -1.0
    fade = min(abs(vx) / BRAKE_FADE_SPEED, 1.0)
    out[2] = -sgn * fade * brake * P[LP_BRAKE_TORQUE_FRONT] / r_f  # noqa: F821 - brake force T_b / R
    out[3] = -sgn * fade * brake * P[LP_BRAKE_TORQUE_REAR] / r_r  # noqa: F821
    q = 0.5 * P[LP_AIR_DENSITY] * vx * vx  # noqa: F821 - dynamic pressure ½ ρ v²
    drag = q * P[LP_DRAG_AREA]  # noqa: F821 - F = ½ ρ Cx A v² (Hucho; Gillespie ch. 4)
    f_roll = (P[LP_ROLLING_F0] + P[LP_ROLLING_FV] * vx * vx) * P[LP_MASS] * P[LP_GRAVITY]  # noqa - f = f0 + fv v²
    out[4] = -sgn * (fade * f_roll + drag)
    out[5] = w_e
    out[6] = t_e
    out[7] = drag
    out[8] = q * P[LP_LIFT_AREA_FRONT]  # noqa: F821
    out[9] = q * P[LP_LIFT_AREA_REAR]  # noqa: F821


@jit
def lateral_load_transfer(P, ay):
    """Quasi-static roll angle φ [rad] and lateral load transfer ΔFz front, rear [N] at ``ay`` [m/s²]
    (to the right wheels for ay > 0; :mod:`vdlab.analysis.roll`: φ = M h a_y/(K_f + K_r − M h g),
    ΔFz t = K φ + Fy h_rc K_t/(K_s + K_t) with the axle forces m a_y l2/L, m a_y l1/L)."""
    L = P[LP_WHEELBASE]  # noqa: F821
    mh = P[LP_ROLL_MOMENT]  # noqa: F821
    kf, kr = P[LP_ROLL_STIFFNESS_FRONT], P[LP_ROLL_STIFFNESS_REAR]  # noqa: F821
    phi = mh * ay / (kf + kr - mh * P[LP_GRAVITY])  # noqa: F821 - roll angle with the gravity term
    m = P[LP_MASS]  # noqa: F821
    # per axle: roll moment through the springs (in series with the tires) + side force at the roll centre
    dff = (kf * phi + m * ay * P[LP_CG_TO_REAR] / L * P[LP_ROLL_CENTER_FRONT]  # noqa: F821
           * P[LP_ROLL_CENTER_SHARE_FRONT]) / P[LP_TRACK_FRONT]  # noqa: F821
    dfr = (kr * phi + m * ay * P[LP_CG_TO_FRONT] / L * P[LP_ROLL_CENTER_REAR]  # noqa: F821
           * P[LP_ROLL_CENTER_SHARE_REAR]) / P[LP_TRACK_REAR]  # noqa: F821
    return phi, dff, dfr


@jit
def ladder_rhs(code, t, x, u_in, P, tire_model, tire_p, gears, effs, work, xdot):
    """State derivative ``xdot`` of model ``code`` and one channel row in ``work[:N_CHANNELS]``."""
    for c in range(N_CHANNELS):
        work[c] = 0.0
    lf = work[N_CHANNELS:N_CHANNELS + 10]
    tire = work[N_CHANNELS + 10:N_CHANNELS + 10 + TIRE_NOUT]
    lanes = work[W_LADDER_LANES:W_LADDER_LANES + LANE_SIZE]
    m, iz = P[LP_MASS], P[LP_YAW_INERTIA]  # noqa: F821
    a, b, L = P[LP_CG_TO_FRONT], P[LP_CG_TO_REAR], P[LP_WHEELBASE]  # noqa: F821
    lim = P[LP_MAX_STEERING_WHEEL_ANGLE]  # noqa: F821
    dh = min(max(u_in[IN_STEERING_WHEEL], -lim), lim)
    delta = dh / P[LP_STEERING_RATIO]  # noqa: F821 - mean road-wheel angle δ = δ_H / i_s
    vx, psi = x[LX_VX], x[LX_YAW]
    longitudinal_forces(P, gears, effs, vx, u_in[IN_THROTTLE], u_in[IN_BRAKE], u_in[IN_CLUTCH], u_in[IN_GEAR], lf)
    fx_f, fx_r, f_res = lf[0] + lf[2], lf[1] + lf[3], lf[4]
    if P[LP_HOLD_SPEED] > 0.5:  # noqa: F821 - ideal speed controller: no longitudinal tire force
        fx_f, fx_r, f_res = 0.0, 0.0, 0.0
    den = max(abs(vx), V_LOW)
    dvx = 0.0
    if code == KINEMATIC:
        r = vx * math.tan(delta) / L  # kinematic bicycle: r = v tan δ / L (Rajamani §2.2)
        vy = b * r  # the rear axle has no lateral velocity: v_y,CG = l2 r
        dvy, dr = 0.0, 0.0
        dvx = (fx_f + fx_r + f_res) / m  # point mass: m v̇ = F_drive + F_brake + F_res
        ay = vx * r  # centripetal, exact in steady state
    elif code == LINEAR_SINGLE_TRACK:
        vy, r = x[LX_VY], x[LX_R]
        cf, cr = P[LP_CORNERING_STIFFNESS_FRONT], P[LP_CORNERING_STIFFNESS_REAR]  # noqa: F821
        alpha_f = delta - (vy + a * r) / den  # Genta §5.5, front slip angle (textbook sign)
        alpha_r = -(vy - b * r) / den  # rear slip angle
        fyf, fyr = cf * alpha_f, cr * alpha_r  # linear tires F = C α
        dvy = (fyf + fyr) / m - vx * r  # m (v̇y + u r) = Fyf + Fyr
        dr = (a * fyf - b * fyr) / iz  # Iz ṙ = l1 Fyf − l2 Fyr
        dvx = (fx_f + fx_r + f_res) / m
        ay = dvy + vx * r
        for w in range(2):
            work[CH_FY + w] = 0.5 * fyf
            work[CH_FY + 2 + w] = 0.5 * fyr
            work[CH_SLIP_ANGLE + w] = -alpha_f  # ISO sign
            work[CH_SLIP_ANGLE + 2 + w] = -alpha_r
    else:
        vy, r = x[LX_VY], x[LX_R]
        h = P[LP_CG_HEIGHT]  # noqa: F821
        ax_est = (fx_f + fx_r + f_res) / m  # from the force maps (no algebraic loop)
        dfx = m * ax_est * h / L  # longitudinal load transfer m a_x h / L
        phi, dff, dfr = lateral_load_transfer(P, vx * r)
        work[CH_ROLL] = phi
        fz_axle_f = P[LP_STATIC_AXLE_LOAD_FRONT] - dfx - lf[8]  # noqa: F821 - lift unloads the axle
        fz_axle_r = P[LP_STATIC_AXLE_LOAD_REAR] + dfx - lf[9]  # noqa: F821
        # axle-contact velocities in wheel axes: front rotated by δ, rear along the body
        vfx, vfy = vx, vy + a * r
        vwx = vfx * math.cos(delta) + vfy * math.sin(delta)
        vwy = -vfx * math.sin(delta) + vfy * math.cos(delta)
        alpha_f = math.atan(vwy / max(abs(vwx), V_LOW))  # ISO slip angle tan α = v_sy / |v_x|
        alpha_r = math.atan((vy - b * r) / den)
        fyf, fyr, fxf, fxr, mz = 0.0, 0.0, 0.0, 0.0, 0.0
        # compliance steer and camber answer the tire's own forces: a fixed point, found by repeated passes
        # (each shrinks the error by c_δF C_α + c_δM N_α, about 0.15 for rubber-bushed axles)
        compliant = False
        for q in range(4):
            if P[LP_KC_FRONT + 4 + q] != 0.0 or P[LP_KC_REAR + 4 + q] != 0.0:  # noqa: F821
                compliant = True
        passes = 1 + COMPLIANCE_PASSES if compliant else 1
        previous = work[CH_FY:CH_FY + 4]  # the last pass's side forces (the final ones are written below)
        moments = work[CH_FX:CH_FX + 4]  # and aligning moments, in the Fx slots until the final values
        for k in range(passes):
            for w in range(4):  # the four tires' inputs into the lane block, then one kernel call for the four
                axle = 0 if w < 2 else 1
                side = 1.0 if w % 2 == 0 else -1.0  # left, right
                base = 0.5 * (fz_axle_f if axle == 0 else fz_axle_r)
                fz = max(base - side * (dff if axle == 0 else dfr), 0.0)  # left wheels unload for ay > 0
                radius = P[LP_RADIUS_FRONT] if axle == 0 else P[LP_RADIUS_REAR]  # noqa: F821
                vwheel = vwx if axle == 0 else vx
                pres = P[LP_PRESSURE_FRONT] if axle == 0 else P[LP_PRESSURE_REAR]  # noqa: F821
                # the wheel keeps the body's camber: γ = γ0 + φ (ISO-W; the right wheel's γ0 is the left's
                # negative), turned by its camber curve at its travel in the suspension roll, the body roll
                # less the tires' own (kinematics.py: travel −s t φ_s/2; inclination −s Δcamber, steer −s Δtoe)
                kc = LP_KC_FRONT if axle == 0 else LP_KC_REAR  # noqa: F821
                track = P[LP_TRACK_FRONT] if axle == 0 else P[LP_TRACK_REAR]  # noqa: F821
                tire_roll = P[LP_TIRE_ROLL_STIFFNESS_FRONT] if axle == 0 else P[LP_TIRE_ROLL_STIFFNESS_REAR]  # noqa
                phi_s = phi - (dff if axle == 0 else dfr) * track / tire_roll if tire_roll > 0.0 else phi
                travel = -side * 0.5 * track * phi_s
                incl = side * (P[LP_INCLINATION_FRONT] if axle == 0 else P[LP_INCLINATION_REAR]) + phi  # noqa
                incl += -side * curve_change(P[kc], P[kc + 1], travel)
                steer = -side * curve_change(P[kc + 2], P[kc + 3], travel)  # to the left, as δ
                if k > 0:
                    steer += compliance_steer(P[kc + 4], P[kc + 6], previous[w], moments[w])
                    incl += compliance_inclination(P[kc + 5], previous[w])
                    incl += compliance_inclination(P[kc + 7], moments[w])
                mirror = P[LP_TIRE_MIRROR + w]  # noqa: F821
                alpha = (alpha_f if axle == 0 else alpha_r) - steer  # a steer to the left lowers the ISO slip
                set_lane_inputs(lanes, w, fz, 0.0, alpha * mirror, incl * mirror, vwheel, vwheel / radius, pres,
                                u_in[IN_ROAD_FRICTION])
            tire_forces(tire_model, tire_p, lanes, tire)
            if k + 1 < passes:
                for w in range(4):
                    previous[w] = lane_output(lanes, w, OUT_FY) * P[LP_TIRE_MIRROR + w]  # noqa: F821
                    moments[w] = lane_output(lanes, w, OUT_MZ) * P[LP_TIRE_MIRROR + w]  # noqa: F821
        for w in range(4):
            axle = 0 if w < 2 else 1
            fz = lanes[LANE_FZ * LANES + w]
            fmax = lane_output(lanes, w, OUT_MUX) * fz
            fx = 0.5 * (fx_f if axle == 0 else fx_r)
            if fmax > 0.0:
                fx = min(max(fx, -0.999 * fmax), 0.999 * fmax)  # a tire transmits at most μx Fz
            else:
                fx = 0.0
            mirror = P[LP_TIRE_MIRROR + w]  # noqa: F821
            fy0 = lane_output(lanes, w, OUT_FY) * mirror
            fy = fy0 * math.sqrt(1.0 - (fx / fmax) ** 2) if fmax > 0.0 else 0.0  # friction ellipse
            work[CH_FX + w] = fx
            work[CH_FY + w] = fy
            work[CH_FZ + w] = fz
            work[CH_SLIP_ANGLE + w] = lanes[LANE_ALPHA * LANES + w] * mirror
            work[CH_WHEEL_SPEED + w] = lanes[LANE_OMEGA * LANES + w]
            mz += lane_output(lanes, w, OUT_MZ) * mirror * (fy / fy0 if fy0 != 0.0 else 1.0)  # scaled as Fy
            if axle == 0:
                fyf += fy
                fxf += fx
            else:
                fyr += fy
                fxr += fx
        cd, sd = math.cos(delta), math.sin(delta)
        fxb = fxf * cd - fyf * sd + fxr + f_res  # body-axis force sum
        fyb = fxf * sd + fyf * cd + fyr
        dvx = fxb / m + vy * r  # m (v̇x − vy r) = ΣFx
        dvy = fyb / m - vx * r  # m (v̇y + vx r) = ΣFy
        dr = (a * (fxf * sd + fyf * cd) - b * fyr + mz) / iz  # Iz ṙ = l1 Fy,f − l2 Fy,r + ΣMz
        ay = dvy + vx * r
    if P[LP_HOLD_SPEED] > 0.5:  # noqa: F821 - ideal speed controller
        dvx = 0.0
    cp, sp = math.cos(psi), math.sin(psi)
    xdot[LX_X] = vx * cp - vy * sp  # earth velocity = R(ψ) v
    xdot[LX_Y] = vx * sp + vy * cp
    xdot[LX_YAW] = r
    xdot[LX_VX] = dvx
    xdot[LX_VY] = dvy
    xdot[LX_R] = dr
    speed = math.sqrt(vx * vx + vy * vy)
    work[CH_TIME] = t
    work[CH_X], work[CH_Y], work[CH_YAW] = x[LX_X], x[LX_Y], psi
    work[CH_VX], work[CH_VY], work[CH_SPEED] = vx, vy, speed
    work[CH_AX] = dvx - vy * r  # a_x = v̇x − vy r
    work[CH_AY] = ay
    work[CH_YAW_RATE] = r
    beta = math.atan2(vy, vx) if abs(vx) + abs(vy) > 1e-6 else 0.0  # β = atan(vy/vx)
    work[CH_SIDESLIP] = beta
    work[CH_COURSE_ANGLE] = psi + beta  # ν = ψ + β
    work[CH_PATH_CURVATURE] = ay / (speed * speed) if speed > 0.5 else 0.0  # κ = ay / v²
    record_inputs(u_in, work)
    work[CH_ENGINE_SPEED] = lf[5]
    work[CH_ENGINE_TORQUE] = lf[6]
    work[CH_AERO_DRAG] = lf[7]
    work[CH_AERO_LIFT_FRONT] = lf[8]
    work[CH_AERO_LIFT_REAR] = lf[9]
    work[CH_STEER_ANGLE] = delta
    work[CH_STEER_ANGLE + 1] = delta


COMPLIANCE_PASSES = 4  # fixed-point passes of the compliance angles: 0.15⁴ = 5e-4 of them left
W_LADDER_LANES = N_CHANNELS + 10 + TIRE_NOUT  # the four tires' lane block (tires.common.LANE_SIZE)
N_LADDER_WORK = W_LADDER_LANES + LANE_SIZE


@jit(nrt=True)
def ladder_loop(code, x, P, tire_model, tire_p, gears, effs, inputs, input_dt, dt, n_steps, record_every, out,
                stop_standstill):
    """Integrate model ``code`` with RK4 for ``n_steps`` steps of ``dt`` [s] from ``x`` (updated in place),
    recording a row of ``out`` every ``record_every`` steps (the rhs at the recorded state).

    inputs float64[N_INPUTS, n] every ``input_dt`` [s] (gear held over a step). Returns
    (rows, stop_code, t_stop) with the stop codes of :mod:`vdlab.sim.loop` (0 end, 1 standstill,
    4 non-finite state).
    """
    work = np.zeros(N_LADDER_WORK)
    load_tire_lanes(tire_p, work[W_LADDER_LANES:W_LADDER_LANES + LANE_SIZE])
    k1 = np.zeros(N_LADDER_STATE)
    k2 = np.zeros(N_LADDER_STATE)
    k3 = np.zeros(N_LADDER_STATE)
    k4 = np.zeros(N_LADDER_STATE)
    xs = np.zeros(N_LADDER_STATE)
    u_in = np.zeros(inputs.shape[0])
    rows = 0
    code_stop = 0
    step = 0
    while True:
        t = step * dt
        gear = held_gear(inputs, input_dt, t)
        interpolate_inputs(inputs, input_dt, t, gear, u_in)
        ladder_rhs(code, t, x, u_in, P, tire_model, tire_p, gears, effs, work, k1)
        if step % record_every == 0 and rows < out.shape[0]:
            for c in range(N_CHANNELS):
                out[rows, c] = work[c]
            rows += 1
        finite = True
        for i in range(N_LADDER_STATE):
            if not math.isfinite(x[i]):
                finite = False
        if not finite:
            code_stop = 4
            break
        if stop_standstill and step > 0 and work[CH_SPEED] < 0.01 and work[CH_THROTTLE] < 0.01:
            code_stop = 1
            break
        if step >= n_steps:
            break
        # classical RK4: stages at t, t + dt/2, t + dt/2, t + dt
        stage_point(x, k1, 0.5 * dt, xs)
        interpolate_inputs(inputs, input_dt, t + 0.5 * dt, gear, u_in)
        ladder_rhs(code, t + 0.5 * dt, xs, u_in, P, tire_model, tire_p, gears, effs, work, k2)
        stage_point(x, k2, 0.5 * dt, xs)
        ladder_rhs(code, t + 0.5 * dt, xs, u_in, P, tire_model, tire_p, gears, effs, work, k3)
        stage_point(x, k3, dt, xs)
        interpolate_inputs(inputs, input_dt, t + dt, gear, u_in)
        ladder_rhs(code, t + dt, xs, u_in, P, tire_model, tire_p, gears, effs, work, k4)
        rk4_step(x, dt, k1, k2, k3, k4, x)
        step += 1
    return rows, code_stop, step * dt
