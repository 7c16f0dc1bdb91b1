"""The staged right-hand side of the vehicle model.

``rhs(t, x, u_in, P, tire_model, tire_p, tables, road, abs_mode, work, xdot)``
writes the state derivative into ``xdot`` and every intermediate quantity
into ``work``: slots ``0 .. N_CHANNELS-1`` are the output channels
(:mod:`vdlab.sim.channels`, so a recorded row is ``work[:N_CHANNELS]``),
the slots after them (``W_*`` below) are scratch. Stages, in order:

1. ``stage_kinematics``: inputs -> steering geometry; body rotation, Euler and
   position rates; wheel-centre positions and velocities.
2. ``stage_road``: road contact under each wheel (:mod:`vdlab.model.contact`:
   flat road or packed road map, one station hint per tire in ``work``);
   tire deflection along the road normal, its rate and the load.
3. ``stage_tires``: wheel axes and inclination, contact-point velocities,
   transient slips, tire kernel, low-speed damping; forces in body axes.
   ``stage_steering`` (:mod:`vdlab.model.steering_system`): kingpin moments,
   rack force, steering-wheel torque and the steering gear's pinion rates.
4. ``stage_suspension``: spring, damper, stops, anti-roll bar, bar geometry;
   generalized wheel-travel forces.
5. ``stage_actuators``: aerodynamics, brakes (ABS; the stability control's pressures and torque
   reduction, ``stage_esc``; the traction control's, ``stage_tcs``), powertrain and differentials, wheel spin.
   A vehicle with an electric drive (:mod:`vdlab.model.electric`) blends its regeneration into the brake
   request, drives through its motors instead of engine and gearbox (``electric_stage``) and records its
   channels and the state of charge's rate (``record_electric``).
6. ``stage_body``: external force and moment on the body, coupled
   accelerations (:mod:`vdlab.model.body`), recorded accelerations.

Every kernel takes SI values; no allocation happens here.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.jit import jit
from vdlab.model.body import body_accelerations, euler_rates, rotation_from_trig
from vdlab.model.brakes import ABS_BUILD_RATE, ABS_RELEASE_RATE, abs_pressure_rates, brake_torque_on_wheel, \
    brake_torques, with_pressure_request
from vdlab.model.esc import ESC_COMMAND, ESC_N, ESC_REDUCTION, ESC_START, ESC_T0, esc_lagged
from vdlab.model.contact import RC_MU, RC_N, RC_NX, RC_NY, RC_NZ, RC_WIND_X, RC_WIND_Y, RC_Z, road_contact
from vdlab.model.pack import (
    P_ACKERMANN, P_AIR_DENSITY, P_AXLE_SIGN, P_AXLE_X_FRONT, P_AXLE_X_REAR, P_BAR_RATE, P_BRAKE_CAPACITY,
    P_BRAKE_VALVE, P_BUMP_CLEARANCE, P_CLUTCH_CAPACITY, P_DAMPER_OFFSET, P_DAMPER_POINTS, P_DRAG_AREA,
    P_ENGINE_CURVE_SPEED_MAX, P_ENGINE_CURVE_SPEED_MIN, P_ENGINE_DRAG, P_ENGINE_FULL, P_ENGINE_INERTIA,
    P_ENGINE_MAX_SPEED, P_FINAL_DRIVE, P_FRONT_SHARE, P_GEAR_COUNT, P_GEAR_OFFSET, P_GEARBOX_INERTIA,
    P_GRAVITY, P_IDLE_SPEED, P_INERTIA_SPRUNG, P_LIFT_AREA_FRONT, P_LIFT_AREA_REAR, P_LONGITUDINAL_RATIO,
    P_LOWSPEED_DAMPING_X, P_LOWSPEED_DAMPING_Y, P_LOWSPEED_LIMIT, P_MASS_MATRIX_INV, P_REBOUND_CLEARANCE,
    P_REVERSE_RATIO, P_ROLLING_F0, P_ROLLING_FV, P_SIDE, P_SPRING_PRELOAD, P_SPRING_RATE, P_SPRUNG_MASS,
    P_INCLINATION_COS, P_INCLINATION_SIN, P_STEERING_OFFSET, P_STEERING_POINTS, P_STEERING_RATIO, P_STOP_STIFFNESS,
    P_TIRE_PRESSURE, P_TIRE_VERTICAL_DAMPING, P_TIRE_VERTICAL_STIFFNESS, P_TRACK_FRONT, P_TRANSVERSAL_RATIO,
    P_UNLOADED_RADIUS, P_UNSPRUNG_MASS, P_VALVE_KNEE, P_VALVE_SLOPE, P_WHEEL_INERTIA, P_WHEEL_X, P_WHEEL_Y,
    P_WHEEL_Z0, P_WHEELBASE, P_MASS, P_RELAXATION_X, P_RELAXATION_Y, P_ELASTIC_SLIP_X, P_ELASTIC_SLIP_Y,
    P_STATIC_STEER, P_TIRE_MIRROR, P_ESC_ENABLED, P_ESC_ACTUATOR_TIME,
    P_AERO_SIDE_AREA, P_AERO_YAW_VOLUME, P_AERO_ROLL_VOLUME, P_AERO_TABLE_OFFSET,
    P_AERO_TABLE_POINTS, P_AERO_REFERENCE_X, P_AERO_REFERENCE_Z,
    P_STATIC_INCLINATION, P_CAMBER_GAIN, P_CAMBER_GAIN_QUADRATIC, P_BUMP_STEER,
    P_BUMP_STEER_QUADRATIC, P_COMPLIANCE_STEER_LATERAL, P_COMPLIANCE_CAMBER_LATERAL, P_COMPLIANCE_STEER_ALIGNING,
    P_FORCE_COMPLIANCE,
)
from vdlab.model.kinematics import compliance_inclination, compliance_steer
from vdlab.model.kinematics import KC_CAMBER, KC_CASTER, KC_MOVEMENT, KC_TOE, KC_TRACK, camber_force_slope, \
    compliance_lateral_force, kinematic_curve
from vdlab.model.pack import P_CAMBER_STIFFNESS, P_CASTER_GAIN, P_CASTER_GAIN_QUADRATIC, \
    P_COMPLIANCE_CAMBER_ALIGNING, P_COMPLIANCE_CAMBER_LONGITUDINAL, P_COMPLIANCE_TOE_LONGITUDINAL, \
    P_KINEMATIC_TABLE_OFFSET, \
    P_KINEMATIC_TABLE_POINTS, P_KINEMATIC_TABLE_SMOOTH, P_LATERAL_COMPLIANCE, P_LONGITUDINAL_COMPLIANCE, \
    P_STATIC_CASTER, P_STATIC_LOAD, P_TRACK_CHANGE, P_TRACK_CHANGE_QUADRATIC, P_WHEEL_MOVEMENT, \
    P_WHEEL_MOVEMENT_QUADRATIC, P_WHEEL_PATH
from vdlab.sim.channels import CH_CASTER, CH_HALF_TRACK_CHANGE, CH_WHEEL_MOVEMENT
from vdlab.model.tires.common import LANE_OUT, LANES
from vdlab.model.powertrain import CLUTCH_LOCK_TIME, DL_CLUTCH_TORQUE, DL_ENGINE_ACCEL, DL_ENGINE_TORQUE, \
    DL_NOUT, DL_WHEEL_TORQUE_FL, ENGINE_CURVE_SIZE, driveline
from vdlab.model.state import (
    X_ABS, X_DRIVER_SPEED, X_DRIVER_STEER, X_ENGINE_SPEED, X_OMEGA, X_P, X_PITCH, X_Q, X_R, X_ROLL, X_TIRE_U, X_TIRE_V, X_U, X_V, X_W, X_X,
    X_Y, X_YAW, X_Z, X_ZU, X_ZU_DOT,
)
from vdlab.model.suspension import damper_force, jacking_force, spring_force, stop_force
from vdlab.model.tires.common import (
    LANE_SIZE, OUT_FX, OUT_FY, OUT_MUX, OUT_MUY, OUT_MX, OUT_MZ, OUT_RE, TIRE_NOUT, lane_output, residual_fade,
    set_lane_inputs,
)
from vdlab.model.tires.kernel import load_tire_lanes
# the forces-only path of the four tires at once: the same Fx, Fy, Mz, Mx, Re and friction as the full
# kernel, bit for bit, without the outputs the loop does not read (My, stiffnesses, relaxation lengths)
from vdlab.model.tires.kernel import tire_forces_lanes_xy as tire_forces
from vdlab.model.tires.transient import damped_forces, elastic_release, low_speed_damping, \
    transient_slip_rates, transient_slips
from vdlab.model.wheels import friction_torque, rolling_resistance_moment, tire_vertical_force, wheel_axes, \
    wheel_spin_acceleration
from vdlab.sim.channels import (
    CH_ABS_FACTOR, CH_AERO_DRAG, CH_AERO_LIFT_FRONT, CH_AERO_LIFT_REAR, CH_ANTI_ROLL_BAR_FORCE, CH_AX, CH_AY,
    CH_AZ, CH_BRAKE_PEDAL, CH_BRAKE_TORQUE, CH_CAMBER, CH_CLUTCH_PEDAL, CH_CLUTCH_TORQUE, CH_COURSE_ANGLE,
    CH_DRIVE_TORQUE, CH_ENGINE_SPEED, CH_ENGINE_TORQUE, CH_FX, CH_FY, CH_FZ, CH_GEAR, CH_JACKING_FORCE, CH_MZ,
    CH_PATH_CURVATURE, CH_PITCH, CH_PITCH_RATE, CH_ROAD_FRICTION, CH_ROLL, CH_ROLL_RATE, CH_SIDESLIP,
    CH_SLIP_ANGLE, CH_SLIP_RATIO, CH_SPEED, CH_STEER_ANGLE, CH_STEERING_WHEEL_ANGLE, CH_SUSPENSION_DEFLECTION,
    CH_SUSPENSION_FORCE, CH_SURFACE_FRICTION, CH_THROTTLE, CH_TIME, CH_TOE, CH_TIRE_DEFLECTION, CH_UNSPRUNG_Z,
    CH_VX, CH_VY, CH_VZ,
    CH_WHEEL_SPEED, CH_WHEEL_VX, CH_X, CH_Y, CH_YAW, CH_YAW_RATE, CH_Z, N_CHANNELS,
    CH_WIND_SPEED, CH_WIND_DIRECTION, CH_AIR_SPEED, CH_AERO_YAW_ANGLE, CH_AERO_SIDE_FORCE, CH_AERO_YAW_MOMENT,
    CH_AERO_ROLL_MOMENT,
)
from vdlab.sim.channels import CH_ESC_PRESSURE, CH_ESC_TORQUE_REDUCTION
from vdlab.sim.channels import CH_BRAKE_PRESSURE, CH_DAMPER_FORCE, CH_ROLLING_RADIUS, CH_ROLLING_RESISTANCE_FORCE, \
    CH_SPRING_FORCE, CH_STOP_FORCE
from vdlab.sim.channels import CH_CENTRE_DIFFERENTIAL_TRANSFER_TORQUE, CH_FRONT_AXLE_DRIVE_TORQUE, \
    CH_FRONT_AXLE_SPEED, CH_FRONT_DIFFERENTIAL_TORQUE_DIFFERENCE, CH_GEARBOX_OUTPUT_TORQUE, \
    CH_REAR_AXLE_DRIVE_TORQUE, CH_REAR_AXLE_SPEED, CH_REAR_DIFFERENTIAL_TORQUE_DIFFERENCE, CH_TCS_PRESSURE, \
    CH_TCS_TORQUE_REDUCTION
from vdlab.model.pack import P_DIFFERENTIALS, P_TCS_ENABLED, P_TCS_ACTUATOR_TIME
from vdlab.model.powertrain import DL_CENTRE_LOCK, DL_FRONT_LOCK, DL_FRONT_TORQUE, DL_OUTPUT_TORQUE, \
    DL_REAR_LOCK, DL_REAR_TORQUE
from vdlab.model.differentials import DIFF_N
from vdlab.model.traction import TCS_COMMAND, TCS_N, TCS_REDUCTION, TCS_START, TCS_T0

from vdlab.model.electric import ED_N, ED_FRONT_SHARE, ED_INITIAL_SOC, ED_ENERGY, ED_RATIO, EV_BATTERY_CURRENT, \
    EV_BATTERY_LOSS, EV_BATTERY_POWER, EV_MOTOR_LOSS, EV_MOTOR_POWER, EV_MOTOR_SPEED, EV_MOTOR_TORQUE, EV_NOUT, \
    EV_REGEN_TORQUE, EV_SOC_RATE, blend_regen, electric_driveline
from vdlab.model.pack import P_ELECTRIC, P_ELECTRIC_DRIVE
from vdlab.model.powertrain import axle_differentials
from vdlab.model.state import X_STATE_OF_CHARGE
from vdlab.sim.channels import CH_BATTERY_CURRENT, CH_BATTERY_ENERGY_USED, CH_BATTERY_LOSS_POWER, \
    CH_BATTERY_POWER, CH_BRAKE_TORQUE_REQUEST, CH_ELECTRIC_POWER, CH_MOTOR_LOSS_POWER, CH_MOTOR_SPEED_FRONT, \
    CH_MOTOR_TORQUE_FRONT, CH_REGEN_TORQUE_FRONT, CH_STATE_OF_CHARGE
from vdlab.sim.inputs import IN_BRAKE, IN_CLUTCH, IN_GEAR, IN_ROAD_FRICTION, IN_STEERING_WHEEL, IN_THROTTLE, \
    IN_WIND_DIRECTION, IN_WIND_SPEED

from vdlab.model.aero import aero_forces, relative_air, side_coefficients
from vdlab.model.steering import road_wheel_angles
from vdlab.model.steering_system import linkage_angle, stage_steering
from vdlab.sim.channels import CH_STEERING_BY_TORQUE
from vdlab.sim.inputs import IN_STEERING_BY_TORQUE

assert TCS_REDUCTION == ESC_REDUCTION, "lagged_requests reads both controllers' reduction at one place"

__all__ = ["rhs", "N_WORK", "new_work", "record_inputs"]

# ---- scratch slots after the channels --------------------------------------------------------------
W_R = N_CHANNELS  # body -> earth rotation (9)
W_EULER = W_R + 9  # Euler-angle rates (3)
W_RW = W_EULER + 3  # unsprung positions from the sprung CG, body axes (4 x 3)
W_VW = W_RW + 12  # wheel-centre velocities, body axes (4 x 3)
W_RC = W_VW + 12  # contact points from the sprung CG, body axes (4 x 3)
W_N = W_RC + 12  # road normals, earth axes (4 x 3)
W_MU = W_N + 12  # road friction under each wheel (4)
W_FB = W_MU + 4  # tire forces, body axes (4 x 3)
W_TIRE = W_FB + 12  # tire kernel output buffer (TIRE_NOUT)
W_RC5 = W_TIRE + TIRE_NOUT  # road_contact output (RC_N)
W_AX7 = W_RC5 + RC_N  # wheel axes and inclination of each tire (4 x 7, see wheels.wheel_axes)
W_TMP2 = W_AX7 + 28  # two-slot scratch
W_F = W_TMP2 + 2  # external force on the body, body axes (3)
W_M = W_F + 3  # external moment about the sprung CG (3)
W_QZ = W_M + 3  # generalized wheel-travel forces (4)
W_B = W_QZ + 4  # right-hand side of the coupled equations (10)
W_ACC = W_B + 10  # accelerations (10)
W_VEL = W_ACC + 10  # body velocity (3)
W_OMG = W_VEL + 3  # body rates (3)
W_ZDOT = W_OMG + 3  # wheel-travel rates (4)
W_RE = W_ZDOT + 4  # effective rolling radii (4)
W_WSPD = W_RE + 4  # wheel speeds (4)
W_WTQ = W_WSPD + 4  # other spin torques per wheel (4)
W_WIN = W_WTQ + 4  # spin inertias (4)
W_ABSF = W_WIN + 4  # ABS factors (4)
W_BCAP = W_ABSF + 4  # brake capacities (4)
W_ABSR = W_BCAP + 4  # ABS factor rates (4)
W_DL = W_ABSR + 4  # driveline output (DL_NOUT)
W_OMEGA_EPS = W_DL + DL_NOUT  # brake speed band per wheel (4), set once per run
W_DT = W_OMEGA_EPS + 4  # integration step [s], set once per run
W_HINT = W_DT + 1  # road station hint of each tire (4), read by stage_road, set once per step by the loop
W_HINT_NEW = W_HINT + 4  # road station found for each tire at this evaluation (4)
W_WHEEL_VY = W_HINT_NEW + 4  # lateral speed of each contact point, wheel axes (4)
W_ESC = W_WHEEL_VY + 4  # the stability control's state block (model.esc, ESC_N), set by the loop at its cycles
W_THROTTLE = W_ESC + ESC_N  # throttle the engine sees: the driver's less the ESC's torque reduction
W_LANES = W_THROTTLE + 1  # the four tires' lane block (tires.common.LANE_SIZE): coefficients, inputs, outputs
W_AERO = W_LANES + LANE_SIZE  # side-force, yaw, roll and extra-drag coefficients times areas (aero, 4)
W_ROAD_WIND = W_AERO + 4  # the road map's crosswind at the car, earth X, Y (2)
W_TCS = W_ROAD_WIND + 2  # the traction control's state block (model.traction, TCS_N), set by the loop at its cycles
W_EV_REGEN = W_TCS + TCS_N  # the motors' regenerative braking torques at the wheels, front and rear (2)
W_EV = W_EV_REGEN + 2  # the electric drive's output block (model.electric, EV_NOUT)
W_PATH = W_EV + EV_NOUT  # slopes of each wheel centre's path in body axes, dx/dz and dy/dz (kinematics, 4 x 2)
W_CURVE_INCLINATION = W_PATH + 8  # ISO-W inclination change of each wheel's camber curve at its travel (4)
# values found once an evaluation and read again by a later stage or pass (each libm call once):
W_BODY_TRIG = W_CURVE_INCLINATION + 4  # cos φ, sin φ, cos θ, sin θ of the body's roll and pitch (4)
W_STEER_TRIG = W_BODY_TRIG + 4  # cos δ, sin δ of each wheel's steer angle as the tire forces use it (4 x 2)
W_CONTACT_VE = W_STEER_TRIG + 8  # contact-point velocity of each tire, earth axes (4 x 3)
N_WORK = W_CONTACT_VE + 12


@jit(nrt=True)
def new_work(tire_p):
    """A zeroed work array of length N_WORK (one per run), road hints unknown (-1), the tires'
    coefficients ``tire_p`` (4 x TIRE_NPAR) in the lane block."""
    work = np.zeros(N_WORK)
    work[W_HINT:W_HINT + 4] = -1.0
    load_tire_lanes(tire_p, work[W_LANES:W_LANES + LANE_SIZE])
    return work


# ---- stages -------------------------------------------------------------------------------------------
@jit
def record_inputs(u_in, work):
    """The driver inputs (IN_* layout) into their channels of ``work``."""
    work[CH_STEERING_WHEEL_ANGLE] = u_in[IN_STEERING_WHEEL]
    work[CH_THROTTLE] = u_in[IN_THROTTLE]
    work[CH_BRAKE_PEDAL] = u_in[IN_BRAKE]
    work[CH_CLUTCH_PEDAL] = u_in[IN_CLUTCH]
    work[CH_GEAR] = u_in[IN_GEAR]
    work[CH_ROAD_FRICTION] = u_in[IN_ROAD_FRICTION]
    # the wind input; stage_actuators adds the road map's crosswind (the channels then hold the wind at the car)
    work[CH_WIND_SPEED] = u_in[IN_WIND_SPEED]
    work[CH_WIND_DIRECTION] = u_in[IN_WIND_DIRECTION]
    work[CH_STEERING_BY_TORQUE] = u_in[IN_STEERING_BY_TORQUE]  # the torque itself: stage_steering records it


@jit
def stage_kinematics(t, x, u_in, P, tables, work, xdot):
    """Inputs, steering geometry, body rotation, Euler/position rates, wheel-centre kinematics."""
    work[CH_TIME] = t
    record_inputs(u_in, work)
    off = int(P[P_STEERING_OFFSET])
    n = int(P[P_STEERING_POINTS])
    if off < 0:
        off, n = 0, 0
    # the linkage turns with the steering wheel, or with the pinion where the steering system moves on its own
    dl, dr = road_wheel_angles(linkage_angle(x, u_in, P, work), P[P_STEERING_RATIO], P[P_ACKERMANN], P[P_WHEELBASE],
                               P[P_TRACK_FRONT], tables[off:off + n], tables[off + n:off + 2 * n],
                               1.0 if n > 0 else 0.0)
    # road-wheel steer angles: the steering linkage's (front) plus each wheel's static toe
    work[CH_STEER_ANGLE] = dl + P[P_STATIC_STEER]
    work[CH_STEER_ANGLE + 1] = dr + P[P_STATIC_STEER + 1]
    work[CH_STEER_ANGLE + 2] = P[P_STATIC_STEER + 2]
    work[CH_STEER_ANGLE + 3] = P[P_STATIC_STEER + 3]
    phi, theta, psi = x[X_ROLL], x[X_PITCH], x[X_YAW]
    u, v, w = x[X_U], x[X_V], x[X_W]
    p, q, r = x[X_P], x[X_Q], x[X_R]
    R = work[W_R:W_R + 9]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    work[W_BODY_TRIG], work[W_BODY_TRIG + 1], work[W_BODY_TRIG + 2], work[W_BODY_TRIG + 3] = cf, sf, ct, st
    rotation_from_trig(cf, sf, ct, st, math.cos(psi), math.sin(psi), R)
    euler_rates(cf, sf, ct, math.tan(theta), p, q, r, work[W_EULER:W_EULER + 3])
    xdot[X_ROLL] = work[W_EULER]
    xdot[X_PITCH] = work[W_EULER + 1]
    xdot[X_YAW] = work[W_EULER + 2]
    xdot[X_X] = R[0] * u + R[1] * v + R[2] * w  # position rate: earth velocity = R v_body
    xdot[X_Y] = R[3] * u + R[4] * v + R[5] * w
    xdot[X_Z] = R[6] * u + R[7] * v + R[8] * w
    work[CH_X], work[CH_Y], work[CH_Z] = x[X_X], x[X_Y], x[X_Z]
    work[CH_ROLL], work[CH_PITCH], work[CH_YAW] = phi, theta, psi
    work[CH_VX], work[CH_VY], work[CH_VZ] = u, v, w
    work[CH_SPEED] = math.sqrt(u * u + v * v + w * w)
    work[CH_ROLL_RATE], work[CH_PITCH_RATE], work[CH_YAW_RATE] = p, q, r
    beta = math.atan2(v, u) if abs(u) + abs(v) > 1e-6 else 0.0  # sideslip β = atan(vy/vx) at the CG
    work[CH_SIDESLIP] = beta
    work[CH_COURSE_ANGLE] = psi + beta  # course angle ν = ψ + β
    work[W_VEL], work[W_VEL + 1], work[W_VEL + 2] = u, v, w
    work[W_OMG], work[W_OMG + 1], work[W_OMG + 2] = p, q, r
    for i in range(4):
        z = x[X_ZU + i]
        zd = x[X_ZU_DOT + i]
        rx, ry, rz = P[P_WHEEL_X + i], P[P_WHEEL_Y + i], P[P_WHEEL_Z0 + i] + z
        k = W_RW + 3 * i
        work[k], work[k + 1], work[k + 2] = rx, ry, rz
        # wheel-centre velocity: v + ω × r_i + ż e_z
        k = W_VW + 3 * i
        work[k] = u + q * rz - r * ry
        work[k + 1] = v + r * rx - p * rz
        work[k + 2] = w + p * ry - q * rx + zd
        work[W_ZDOT + i] = zd
        work[CH_SUSPENSION_DEFLECTION + i] = z
        # the toe curve against wheel travel (kinematics.py): toe-in turns each wheel towards the centreline
        side = P[P_SIDE + i]
        toe, _ = wheel_curve(P, tables, KC_TOE, P[P_BUMP_STEER + i], P[P_BUMP_STEER_QUADRATIC + i], i, z)
        work[CH_STEER_ANGLE + i] -= side * toe
        wheel_path(P, tables, work, i, side, z, zd)
        work[CH_TOE + i] = toe - side * P[P_STATIC_STEER + i]
        work[CH_WHEEL_SPEED + i] = x[X_OMEGA + i]
        xdot[X_ZU + i] = zd


@jit
def wheel_curve(P, tables, k, linear, quadratic, i, z):
    """(change, slope) of kinematic curve ``k`` (kinematics.KC_*) of wheel i at travel z: its polynomial
    ``linear``, ``quadratic`` or its table."""
    j = 4 * k + i
    return kinematic_curve(linear, quadratic, tables, int(P[P_KINEMATIC_TABLE_OFFSET + j]),
                           int(P[P_KINEMATIC_TABLE_POINTS + j]), P[P_KINEMATIC_TABLE_SMOOTH + i], z)


@jit
def wheel_path(P, tables, work, i, side, z, zd):
    """The camber, caster, track-change and longitudinal curves of wheel i at travel z, rate zd
    (kinematics.py): the camber curve's inclination change into ``work[W_CURVE_INCLINATION + i]``, the
    caster channel, and for a wheel on a path its centre moved by (X, s Y), its velocity by (X', s Y') ż and
    the path's slopes into ``work[W_PATH + 2 i:+2]``."""
    camber, _ = wheel_curve(P, tables, KC_CAMBER, P[P_CAMBER_GAIN + i], P[P_CAMBER_GAIN_QUADRATIC + i], i, z)
    # the camber curve turns the ISO-W inclination by −s Δcamber (kinematics.py)
    work[W_CURVE_INCLINATION + i] = -side * camber
    caster, _ = wheel_curve(P, tables, KC_CASTER, P[P_CASTER_GAIN + i], P[P_CASTER_GAIN_QUADRATIC + i], i, z)
    work[CH_CASTER + i] = P[P_STATIC_CASTER + i] + caster
    if P[P_WHEEL_PATH + i] <= 0.0:
        work[CH_HALF_TRACK_CHANGE + i] = 0.0
        work[CH_WHEEL_MOVEMENT + i] = 0.0
        return
    dy, dy_dz = wheel_curve(P, tables, KC_TRACK, P[P_TRACK_CHANGE + i], P[P_TRACK_CHANGE_QUADRATIC + i], i, z)
    dx, dx_dz = wheel_curve(P, tables, KC_MOVEMENT, P[P_WHEEL_MOVEMENT + i], P[P_WHEEL_MOVEMENT_QUADRATIC + i],
                            i, z)
    work[CH_HALF_TRACK_CHANGE + i] = dy
    work[CH_WHEEL_MOVEMENT + i] = dx
    k = W_RW + 3 * i
    work[k] += dx
    work[k + 1] += side * dy
    k = W_VW + 3 * i
    work[k] += dx_dz * zd
    work[k + 1] += side * dy_dz * zd
    work[W_PATH + 2 * i] = dx_dz
    work[W_PATH + 2 * i + 1] = side * dy_dz


@jit
def stage_road(x, P, road, work):
    """Road contact under each wheel centre; tire deflection, its rate and the vertical load."""
    R = work[W_R:W_R + 9]
    rc5 = work[W_RC5:W_RC5 + RC_N]
    work[W_ROAD_WIND] = 0.0
    work[W_ROAD_WIND + 1] = 0.0
    for i in range(4):
        k = W_RW + 3 * i
        rx, ry, rz = work[k], work[k + 1], work[k + 2]
        xw = x[X_X] + R[0] * rx + R[1] * ry + R[2] * rz  # wheel centre in earth axes
        yw = x[X_Y] + R[3] * rx + R[4] * ry + R[5] * rz
        zw = x[X_Z] + R[6] * rx + R[7] * ry + R[8] * rz
        # road under the wheel centre: height, normal (slope, bank), friction per side (μ-split)
        work[W_HINT_NEW + i] = road_contact(xw, yw, road, work[CH_ROAD_FRICTION], int(work[W_HINT + i]), rc5)
        nx, ny, nz = rc5[RC_NX], rc5[RC_NY], rc5[RC_NZ]
        h = (zw - rc5[RC_Z]) * nz  # distance of the wheel centre from the local road plane
        kv = W_VW + 3 * i
        vx = R[0] * work[kv] + R[1] * work[kv + 1] + R[2] * work[kv + 2]
        vy = R[3] * work[kv] + R[4] * work[kv + 1] + R[5] * work[kv + 2]
        vz = R[6] * work[kv] + R[7] * work[kv + 1] + R[8] * work[kv + 2]
        defl = P[P_UNLOADED_RADIUS + i] - h
        defl_rate = -(vx * nx + vy * ny + vz * nz)
        work[CH_UNSPRUNG_Z + i] = h
        work[CH_TIRE_DEFLECTION + i] = defl
        work[CH_FZ + i] = tire_vertical_force(P[P_TIRE_VERTICAL_STIFFNESS + i], P[P_TIRE_VERTICAL_DAMPING + i],
                                              defl, defl_rate)
        kn = W_N + 3 * i
        work[kn], work[kn + 1], work[kn + 2] = nx, ny, nz
        work[W_MU + i] = rc5[RC_MU]
        # the road map's crosswind at the car: the mean over the four contact points, so that the body
        # enters a wind stretch over its wheelbase
        work[W_ROAD_WIND] += 0.25 * rc5[RC_WIND_X]
        work[W_ROAD_WIND + 1] += 0.25 * rc5[RC_WIND_Y]
        work[CH_SURFACE_FRICTION + i] = rc5[RC_MU]
        # contact point: the wheel centre moved by h against the normal, back into body axes
        kc = W_RC + 3 * i
        work[kc] = rx - h * (R[0] * nx + R[3] * ny + R[6] * nz)
        work[kc + 1] = ry - h * (R[1] * nx + R[4] * ny + R[7] * nz)
        work[kc + 2] = rz - h * (R[2] * nx + R[5] * ny + R[8] * nz)


@jit
def stage_tires(x, P, tire_model, tire_p, work, xdot):
    """Slips and forces of the four tires (transient slip, kernel, low-speed damping).

    Three passes: the four tires' inputs into the lane block, one kernel call
    for the four (a vector evaluation when all four are Magic Formula tires),
    then the forces of each tire on the body. With force compliance
    (kinematics.py) the inputs are found a second time with each wheel's
    compliance angles from the first forces; the kernel does not run again: a
    compliance steer turns the wheel axes (force directions, slip velocities)
    but not the force at the same transient slip, to second order in the
    steer, and a compliance camber moves the lateral force to its fixed point
    with the tire linearised in the inclination (kinematics.py; the limits of
    that linearisation are measured there).
    """
    R = work[W_R:W_R + 9]
    lanes = work[W_LANES:W_LANES + LANE_SIZE]
    out = work[W_TIRE:W_TIRE + TIRE_NOUT]
    tmp2 = work[W_TMP2:W_TMP2 + 2]
    p, q, r = x[X_P], x[X_Q], x[X_R]
    mode = P[P_FORCE_COMPLIANCE]  # 0 none, 1 compliance steer, 2 compliance camber as well
    for it in range(2 if mode > 0.0 else 1):
        stage_tire_inputs(x, P, work, lanes, R, p, q, r, it)
        if it == 0:  # one call site: the kernel is compiled once
            tire_forces(tire_model, tire_p, lanes, out)
    stage_tire_outputs(x, P, work, lanes, R, tmp2, xdot)
    wheel_centre_compliance(P, work)


@jit
def wheel_centre_compliance(P, work):
    """The wheel centres' compliances c_x, c_y [m/N] move each contact point by (c_x F_x, c_y F_y) of its
    tire force (body axes) and add the movement to the wheel-movement channels (kinematics.py)."""
    for i in range(4):
        cx, cy = P[P_LONGITUDINAL_COMPLIANCE + i], P[P_LATERAL_COMPLIANCE + i]
        if cx == 0.0 and cy == 0.0:
            continue
        kf = W_FB + 3 * i
        kc = W_RC + 3 * i
        dx, dy = cx * work[kf], cy * work[kf + 1]
        work[kc] += dx
        work[kc + 1] += dy
        work[CH_WHEEL_MOVEMENT + i] += dx
        work[CH_HALF_TRACK_CHANGE + i] += P[P_SIDE + i] * dy


@jit
def stage_tire_inputs(x, P, work, lanes, R, p, q, r, it):
    """Wheel axes, inclination, contact-point velocities and (pass ``it`` = 0) the kernel inputs of the four
    tires; at pass ``it`` = 1 with the compliance angles of the forces the kernel gave at pass 0."""
    for i in range(4):
        kn = W_N + 3 * i
        nx, ny, nz = work[kn], work[kn + 1], work[kn + 2]
        ax7 = work[W_AX7 + 7 * i:W_AX7 + 7 * i + 7]
        side = P[P_SIDE + i]
        # the camber curve against wheel travel (stage_kinematics, wheel_path)
        d_incl = work[W_CURVE_INCLINATION + i]
        if it == 1:
            mirror = P[P_TIRE_MIRROR + i]
            fy, mz = lane_output(lanes, i, OUT_FY) * mirror, lane_output(lanes, i, OUT_MZ) * mirror
            fx = lane_output(lanes, i, OUT_FX)
            c_gamma = P[P_COMPLIANCE_CAMBER_LATERAL + i]
            d_incl_fx = -side * P[P_COMPLIANCE_CAMBER_LONGITUDINAL + i] * fx
            # the aligning moment's camber, a known change from this pass's moment (the moment's own change
            # with the inclination, the camber moment, is left out: second order)
            c_gamma_mz = P[P_COMPLIANCE_CAMBER_ALIGNING + i]
            if c_gamma_mz != 0.0:
                d_incl_fx += compliance_inclination(c_gamma_mz, mz)
            if c_gamma != 0.0 or d_incl_fx != 0.0:
                # the compliance camber's fixed point, the tire linearised in the inclination (kinematics.py):
                # the lateral force it ends at, into the lane's output (no second kernel evaluation)
                slope = camber_force_slope(P[P_CAMBER_STIFFNESS + i], work[CH_FZ + i], P[P_STATIC_LOAD + i], fy,
                                           lane_output(lanes, i, OUT_MUY))
                fy = compliance_lateral_force(fy, slope, c_gamma, d_incl_fx)
                lanes[(LANE_OUT + OUT_FY) * LANES + i] = fy * mirror
            d_steer = compliance_steer(P[P_COMPLIANCE_STEER_LATERAL + i], P[P_COMPLIANCE_STEER_ALIGNING + i], fy, mz)
            # braking compliance steer and camber: toe and camber (top outwards) changes c Fx (kinematics.py)
            d_steer -= side * P[P_COMPLIANCE_TOE_LONGITUDINAL + i] * fx
            work[CH_STEER_ANGLE + i] += d_steer
            work[CH_TOE + i] -= side * d_steer
            d_incl += compliance_inclination(c_gamma, fy) + d_incl_fx
        cos_incl, sin_incl = P[P_INCLINATION_COS + i], P[P_INCLINATION_SIN + i]
        if d_incl != 0.0:
            cos_incl = math.cos(P[P_STATIC_INCLINATION + i] + d_incl)
            sin_incl = math.sin(P[P_STATIC_INCLINATION + i] + d_incl)
        delta = work[CH_STEER_ANGLE + i]
        cd, sd = 1.0, 0.0  # an unsteered wheel without two libm calls
        if delta != 0.0:
            cd, sd = math.cos(delta), math.sin(delta)
        work[W_STEER_TRIG + 2 * i], work[W_STEER_TRIG + 2 * i + 1] = cd, sd  # the last pass's: stage_body's too
        wheel_axes(R, cd, sd, cos_incl, sin_incl, nx, ny, nz, ax7)
        work[CH_CAMBER + i] = ax7[6]
        kv = W_CONTACT_VE + 3 * i
        if it == 0:
            # contact-point velocity: v + ω × r_c + ż e_z (body), then earth (the same at the second pass)
            kc = W_RC + 3 * i
            cx, cy, cz = work[kc], work[kc + 1], work[kc + 2]
            vbx = x[X_U] + q * cz - r * cy
            vby = x[X_V] + r * cx - p * cz
            vbz = x[X_W] + p * cy - q * cx + x[X_ZU_DOT + i]
            if P[P_WHEEL_PATH + i] > 0.0:  # the contact point moves along the wheel's path: (X', s Y') ż, the scrub
                vbx += work[W_PATH + 2 * i] * x[X_ZU_DOT + i]
                vby += work[W_PATH + 2 * i + 1] * x[X_ZU_DOT + i]
            work[kv] = R[0] * vbx + R[1] * vby + R[2] * vbz
            work[kv + 1] = R[3] * vbx + R[4] * vby + R[5] * vbz
            work[kv + 2] = R[6] * vbx + R[7] * vby + R[8] * vbz
        vex, vey, vez = work[kv], work[kv + 1], work[kv + 2]
        # the contact-point velocity in wheel axes
        work[CH_WHEEL_VX + i] = vex * ax7[0] + vey * ax7[1] + vez * ax7[2]
        work[W_WHEEL_VY + i] = vex * ax7[3] + vey * ax7[4] + vez * ax7[5]
        if it == 1:
            continue  # the transient slips are states: the first pass's
        # the kernel's inputs: transient slips (Pacejka TVD §7.2 contact-point model), load, camber, speeds
        kappa, alpha = transient_slips(x[X_TIRE_U + i], x[X_TIRE_V + i], P[P_RELAXATION_X + i],
                                       P[P_RELAXATION_Y + i])  # relaxation lengths at the static load (see pack)
        work[CH_SLIP_RATIO + i] = kappa
        work[CH_SLIP_ANGLE + i] = alpha
        mirror = P[P_TIRE_MIRROR + i]  # a tire measured on the other side runs mirrored (pack)
        set_lane_inputs(lanes, i, work[CH_FZ + i], kappa, alpha * mirror, ax7[6] * mirror, work[CH_WHEEL_VX + i],
                        x[X_OMEGA + i], P[P_TIRE_PRESSURE + i], work[W_MU + i])


@jit
def stage_tire_outputs(x, P, work, lanes, R, tmp2, xdot):
    """Transient-slip rates, low-speed damping and the forces and moments of the four tires on the body."""
    for i in range(4):
        kn = W_N + 3 * i
        nx, ny, nz = work[kn], work[kn + 1], work[kn + 2]
        ax7 = work[W_AX7 + 7 * i:W_AX7 + 7 * i + 7]
        fz = work[CH_FZ + i]
        omega = x[X_OMEGA + i]
        vxw = work[CH_WHEEL_VX + i]
        re = lane_output(lanes, i, OUT_RE)
        work[W_RE + i] = re
        work[CH_ROLLING_RADIUS + i] = re
        v_sx = vxw - omega * re  # longitudinal slip speed of the contact point
        v_sy = work[W_WHEEL_VY + i]
        vabs = abs(vxw)
        # the lateral state carries the ISO slip-angle sign, tan α = +v_sy/|vx| (ISO 8855; the tire
        # kernels give Fy < 0 for α > 0): transient.py's lateral argument w_sy is -v_sy
        sx, sy = P[P_RELAXATION_X + i], P[P_RELAXATION_Y + i]
        transient_slip_rates(x[X_TIRE_U + i], x[X_TIRE_V + i], v_sx, -v_sy, vabs, sx, sy, tmp2)
        # near standstill the deflections keep no more than the tire's elastic limit (transient.py)
        hold = 1.0 - residual_fade(vabs, P[P_LOWSPEED_LIMIT])
        mu_i = work[W_MU + i]
        xdot[X_TIRE_U + i] = tmp2[0] - elastic_release(x[X_TIRE_U + i], sx * P[P_ELASTIC_SLIP_X + i] * mu_i, hold)
        xdot[X_TIRE_V + i] = tmp2[1] - elastic_release(x[X_TIRE_V + i], sy * P[P_ELASTIC_SLIP_Y + i] * mu_i, hold)
        kx = low_speed_damping(P[P_LOWSPEED_DAMPING_X + i], vabs, P[P_LOWSPEED_LIMIT])
        ky = low_speed_damping(P[P_LOWSPEED_DAMPING_Y + i], vabs, P[P_LOWSPEED_LIMIT])
        mirror = P[P_TIRE_MIRROR + i]
        damped_forces(lane_output(lanes, i, OUT_FX), lane_output(lanes, i, OUT_FY) * mirror, v_sx, v_sy, kx, ky,
                      lane_output(lanes, i, OUT_MUX) * fz, lane_output(lanes, i, OUT_MUY) * fz, tmp2)
        fx, fy = tmp2[0], tmp2[1]
        if fz <= 0.0:
            fx = 0.0
            fy = 0.0
        mz, mx = lane_output(lanes, i, OUT_MZ) * mirror, lane_output(lanes, i, OUT_MX) * mirror
        work[CH_FX + i] = fx
        work[CH_FY + i] = fy
        work[CH_MZ + i] = mz
        # force in earth axes F = Fx x_w + Fy y_w + Fz n, then body axes Rᵀ F
        fex = fx * ax7[0] + fy * ax7[3] + fz * nx
        fey = fx * ax7[1] + fy * ax7[4] + fz * ny
        fez = fx * ax7[2] + fy * ax7[5] + fz * nz
        kf = W_FB + 3 * i
        work[kf] = R[0] * fex + R[3] * fey + R[6] * fez
        work[kf + 1] = R[1] * fex + R[4] * fey + R[7] * fez
        work[kf + 2] = R[2] * fex + R[5] * fey + R[8] * fez
        # moments of the tire on the body: aligning moment about n, overturning moment about x_w
        mex = mx * ax7[0] + mz * nx
        mey = mx * ax7[1] + mz * ny
        mez = mx * ax7[2] + mz * nz
        work[W_M] += R[0] * mex + R[3] * mey + R[6] * mez
        work[W_M + 1] += R[1] * mex + R[4] * mey + R[7] * mez
        work[W_M + 2] += R[2] * mex + R[5] * mey + R[8] * mez


@jit
def stage_suspension(x, P, tables, work):
    """Corner forces on the body and the generalized wheel-travel forces Q_z."""
    g = P[P_GRAVITY]
    R = work[W_R:W_R + 9]
    gbz = -g * R[8]  # body-z component of gravity Rᵀ (0, 0, -g)
    for i in range(4):
        z = x[X_ZU + i]
        zd = x[X_ZU_DOT + i]
        other = i + 1 if i % 2 == 0 else i - 1  # the other wheel of the axle
        f_spring = spring_force(P[P_SPRING_PRELOAD + i], P[P_SPRING_RATE + i], z)
        f_damp = damper_force(tables, int(P[P_DAMPER_OFFSET + i]), int(P[P_DAMPER_POINTS + i]), zd)
        f_stop = stop_force(P[P_STOP_STIFFNESS + i], P[P_BUMP_CLEARANCE + i], P[P_REBOUND_CLEARANCE + i], z)
        f_bar = P[P_BAR_RATE + i] * (z - x[X_ZU + other])  # anti-roll bar, differential wheel travel
        kf = W_FB + 3 * i
        f_jack = jacking_force(P[P_SIDE + i], P[P_AXLE_SIGN + i], P[P_TRANSVERSAL_RATIO + i],
                               P[P_LONGITUDINAL_RATIO + i], work[kf], work[kf + 1])
        path_weight = 0.0
        if P[P_WHEEL_PATH + i] > 0.0:
            # the wheel's path (kinematics.py): the tire force's and the unsprung weight's components along
            # its slopes (X', s Y') are generalized forces of the travel; the tire's are the path's jacking
            sx, sy = work[W_PATH + 2 * i], work[W_PATH + 2 * i + 1]
            f_jack -= work[kf] * sx + work[kf + 1] * sy
            path_weight = P[P_UNSPRUNG_MASS + i] * (g * -R[6] * sx + g * -R[7] * sy)
        work[CH_SUSPENSION_FORCE + i] = f_spring + f_damp + f_stop
        work[CH_SPRING_FORCE + i] = f_spring
        work[CH_DAMPER_FORCE + i] = f_damp
        work[CH_STOP_FORCE + i] = f_stop
        work[CH_ANTI_ROLL_BAR_FORCE + i] = f_bar
        work[CH_JACKING_FORCE + i] = f_jack
        s_total = f_spring + f_damp + f_stop + f_bar + f_jack
        # wheel travel: e_z·(F_tire + m_u g) - S (Kane's generalized force)
        work[W_QZ + i] = work[kf + 2] + P[P_UNSPRUNG_MASS + i] * gbz - s_total + path_weight


@jit
def stage_actuators(x, P, tables, abs_mode, work, xdot):
    """Aerodynamics, brakes and ABS, powertrain and the wheel spin equations."""
    # the wind over ground at the car: the input's plus the road map's crosswind (earth axes)
    w_in, chi_in = work[CH_WIND_SPEED], work[CH_WIND_DIRECTION]  # the input (record_inputs)
    # without a wind input the road's crosswind alone: the same value as adding 0 cos χ to it (that sum starts at +0)
    wind_x, wind_y = work[W_ROAD_WIND], work[W_ROAD_WIND + 1]
    if w_in != 0.0:
        wind_x += w_in * math.cos(chi_in)
        wind_y += w_in * math.sin(chi_in)
    work[CH_WIND_SPEED] = math.sqrt(wind_x * wind_x + wind_y * wind_y)
    work[CH_WIND_DIRECTION] = math.atan2(wind_y, wind_x) if work[CH_WIND_SPEED] > 0.0 else chi_in
    # the CG's velocity relative to the air (no wind: (u, v) exactly); areas packed as C·A_f: frontal area 1
    u_rel, v_rel = relative_air(x[X_U], x[X_V], work[W_R:W_R + 9], wind_x, wind_y)
    drag_x, lift_f, lift_r = aero_forces(u_rel, P[P_AIR_DENSITY], 1.0, P[P_DRAG_AREA], P[P_LIFT_AREA_FRONT],
                                         P[P_LIFT_AREA_REAR])
    beta = math.atan2(v_rel, u_rel)  # aerodynamic yaw angle (aero.py)
    q = 0.5 * P[P_AIR_DENSITY] * (u_rel * u_rel + v_rel * v_rel)  # dynamic pressure on the relative air speed
    off, n = int(P[P_AERO_TABLE_OFFSET]), int(P[P_AERO_TABLE_POINTS])
    if off < 0:
        off, n = 0, 0
    coef = work[W_AERO:W_AERO + 4]
    side_coefficients(beta, P[P_AERO_SIDE_AREA], P[P_AERO_YAW_VOLUME], P[P_AERO_ROLL_VOLUME],
                      tables[off:off + 5 * n], n, coef)
    work[CH_AERO_DRAG] = -drag_x if n == 0 else -drag_x + q * coef[3]  # a table's drag beyond the cross flow
    work[CH_AIR_SPEED] = math.sqrt(u_rel * u_rel + v_rel * v_rel)
    work[CH_AERO_YAW_ANGLE] = beta
    # signed towards the lee side (aero.py): F_y = -q C_S A, M_z = -q C_N A L, M_x = q C_L A L
    work[CH_AERO_SIDE_FORCE] = -q * coef[0]
    work[CH_AERO_YAW_MOMENT] = -q * coef[1]
    work[CH_AERO_ROLL_MOMENT] = q * coef[2]
    work[CH_AERO_LIFT_FRONT] = lift_f
    work[CH_AERO_LIFT_REAR] = lift_r
    absf = work[W_ABSF:W_ABSF + 4]
    bcap = work[W_BCAP:W_BCAP + 4]
    for i in range(4):
        absf[i] = x[X_ABS + i]
        work[CH_ABS_FACTOR + i] = x[X_ABS + i]
    brake_torques(work[CH_BRAKE_PEDAL], absf, 2.0 * P[P_BRAKE_CAPACITY], 2.0 * P[P_BRAKE_CAPACITY + 2],
                  P[P_BRAKE_VALVE], P[P_VALVE_KNEE], P[P_VALVE_SLOPE], bcap)
    if P[P_ELECTRIC] > 0.5:  # series blending: the motors take what they can of the pedal's request
        work[CH_BRAKE_TORQUE_REQUEST] = bcap[0] + bcap[1] + bcap[2] + bcap[3]
        blend_regen(x[X_OMEGA:X_OMEGA + 4], x[X_STATE_OF_CHARGE], P[P_ELECTRIC_DRIVE:P_ELECTRIC_DRIVE + ED_N], absf,
                    bcap, work[W_EV_REGEN:W_EV_REGEN + 2])
    work[W_THROTTLE] = work[CH_THROTTLE]
    if P[P_ESC_ENABLED] > 0.5:
        stage_esc(P, work, absf, bcap)
    if P[P_TCS_ENABLED] > 0.5:
        stage_tcs(P, work, absf, bcap)
    abs_pressure_rates(abs_mode, absf, ABS_RELEASE_RATE, ABS_BUILD_RATE, work[W_ABSR:W_ABSR + 4])
    for i in range(4):
        xdot[X_ABS + i] = work[W_ABSR + i]
        omega = x[X_OMEGA + i]
        re = work[W_RE + i]
        m_rr = rolling_resistance_moment(P[P_ROLLING_F0], P[P_ROLLING_FV], work[CH_WHEEL_VX + i],
                                         work[CH_FZ + i], re, omega)
        if abs(omega) < work[W_OMEGA_EPS + i]:
            # inside the speed band: static friction holds the wheel against the tire and rolling-resistance
            # torques (up to the capacity), so a braked car stands on a slope instead of creeping at the
            # band's viscous speed (wheels.friction_torque; the drive torque is not yet known here)
            t_b = friction_torque(bcap[i], P[P_WHEEL_INERTIA + i], omega, m_rr - work[CH_FX + i] * re,
                                  work[W_DT])
        else:
            t_b = brake_torque_on_wheel(bcap[i], omega, work[W_OMEGA_EPS + i])
        work[CH_BRAKE_TORQUE + i] = t_b
        work[CH_ROLLING_RESISTANCE_FORCE + i] = -m_rr / re  # the moment's force at the contact, opposing the spin
        work[CH_BRAKE_PRESSURE + i] = bcap[i] / P[P_BRAKE_CAPACITY + i]  # capacity over full-pedal capacity
        work[W_WSPD + i] = omega
        work[W_WTQ + i] = t_b - work[CH_FX + i] * re + m_rr
        work[W_WIN + i] = P[P_WHEEL_INERTIA + i]
    dl = work[W_DL:W_DL + DL_NOUT]
    # a held wheel's brake also holds the drive torque (an engine pulling against the brakes, e.g. braking
    # to rest in gear): its static friction is found again with the drive torque known, the driveline is
    # evaluated once more with those torques, and the held wheels take its final drive torque (one call
    # site of the driveline, so that it is compiled once)
    for _ in range(2):
        stage_driveline(x, P, tables, work, dl)
        if not hold_against_drive(x, P, work, bcap, dl):
            break
    work[CH_ENGINE_SPEED] = x[X_ENGINE_SPEED]
    work[CH_ENGINE_TORQUE] = dl[DL_ENGINE_TORQUE]
    work[CH_CLUTCH_TORQUE] = dl[DL_CLUTCH_TORQUE]
    xdot[X_ENGINE_SPEED] = dl[DL_ENGINE_ACCEL]
    work[CH_GEARBOX_OUTPUT_TORQUE] = dl[DL_OUTPUT_TORQUE]
    work[CH_FRONT_AXLE_DRIVE_TORQUE] = dl[DL_FRONT_TORQUE]
    work[CH_REAR_AXLE_DRIVE_TORQUE] = dl[DL_REAR_TORQUE]
    work[CH_FRONT_AXLE_SPEED] = 0.5 * (x[X_OMEGA] + x[X_OMEGA + 1])  # carrier speeds of the axle differentials
    work[CH_REAR_AXLE_SPEED] = 0.5 * (x[X_OMEGA + 2] + x[X_OMEGA + 3])
    work[CH_FRONT_DIFFERENTIAL_TORQUE_DIFFERENCE] = dl[DL_FRONT_LOCK]
    work[CH_REAR_DIFFERENTIAL_TORQUE_DIFFERENCE] = dl[DL_REAR_LOCK]
    work[CH_CENTRE_DIFFERENTIAL_TRANSFER_TORQUE] = dl[DL_CENTRE_LOCK]
    for i in range(4):
        t_d = dl[DL_WHEEL_TORQUE_FL + i]
        work[CH_DRIVE_TORQUE + i] = t_d
        # I_w dω/dt = T_drive + (T_brake - Fx R_e + M_rr)
        xdot[X_OMEGA + i] = wheel_spin_acceleration(P[P_WHEEL_INERTIA + i], t_d, 0.0, 0.0, 0.0,
                                                    work[W_WTQ + i])
    if P[P_ELECTRIC] > 0.5:
        record_electric(x, P, work, xdot)


@jit
def lagged_requests(block, command, start, t0, actuator_time, P, work, absf, bcap, pressure_channel,
                    reduction_channel):
    """A sampled controller's five requests at this instant (four wheel pressures, then the torque reduction,
    from ``block[command:+5]`` held over the cycle and ``block[start:+5]`` lagged at its start ``block[t0]``),
    through its actuator's first-order lag: each pressure into the channel ``pressure_channel`` and the brake
    capacities ``bcap`` (the larger of the driver's and the request, ABS factors ``absf`` on top), the
    reduction into ``reduction_channel``, which it returns. Nothing requested and nothing left to release (the
    usual case): zeros, and the rhs pays no more."""
    quiet = True
    for k in range(5):
        quiet = quiet and block[start + k] == 0.0 and block[command + k] == 0.0
    if quiet:
        for i in range(4):
            work[pressure_channel + i] = 0.0
        work[reduction_channel] = 0.0
        return 0.0
    # the five lags share their time constant and their cycle: one exponential (esc_lagged's law)
    decay = esc_lagged(1.0, 0.0, work[CH_TIME] - block[t0], actuator_time)
    for i in range(4):
        p = block[command + i] + (block[start + i] - block[command + i]) * decay
        work[pressure_channel + i] = p
        bcap[i] = with_pressure_request(bcap[i], absf[i], p, P[P_BRAKE_CAPACITY + i])
    k = ESC_REDUCTION  # the torque reduction's place among the five requests, the same in both blocks
    reduction = block[command + k] + (block[start + k] - block[command + k]) * decay
    work[reduction_channel] = reduction
    return reduction


@jit
def stage_esc(P, work, absf, bcap):
    """The stability control's requests at this instant (:mod:`vdlab.model.esc`, :func:`lagged_requests`); its
    torque reduction scales the engine's throttle."""
    reduction = lagged_requests(work[W_ESC:W_ESC + ESC_N], ESC_COMMAND, ESC_START, ESC_T0, P[P_ESC_ACTUATOR_TIME],
                                P, work, absf, bcap, CH_ESC_PRESSURE, CH_ESC_TORQUE_REDUCTION)
    if reduction != 0.0:
        work[W_THROTTLE] = work[CH_THROTTLE] * (1.0 - reduction)  # the engine management cuts the torque


@jit
def stage_tcs(P, work, absf, bcap):
    """The traction control's requests at this instant (:mod:`vdlab.model.traction`, :func:`lagged_requests`):
    the wheel pressures on top of the driver's and the ESC's, the torque reduction the larger of the ESC's and
    its own."""
    reduction = lagged_requests(work[W_TCS:W_TCS + TCS_N], TCS_COMMAND, TCS_START, TCS_T0, P[P_TCS_ACTUATOR_TIME],
                                P, work, absf, bcap, CH_TCS_PRESSURE, CH_TCS_TORQUE_REDUCTION)
    if reduction != 0.0:
        work[W_THROTTLE] = work[CH_THROTTLE] * (1.0 - max(reduction, work[CH_ESC_TORQUE_REDUCTION]))


@jit
def hold_against_drive(x, P, work, bcap, dl):
    """Static brake torque of each wheel inside its speed band with the drive torque of ``dl`` included
    (:func:`vdlab.model.wheels.friction_torque`); updates the brake torque channels and ``work[W_WTQ:+4]``.
    Returns True when a held wheel carries a drive torque."""
    held = False
    for i in range(4):
        omega = x[X_OMEGA + i]
        t_d = dl[DL_WHEEL_TORQUE_FL + i]
        if abs(omega) < work[W_OMEGA_EPS + i] and t_d != 0.0:
            held = True
            other = work[W_WTQ + i] - work[CH_BRAKE_TORQUE + i]
            t_b = friction_torque(bcap[i], P[P_WHEEL_INERTIA + i], omega, other + t_d, work[W_DT])
            work[CH_BRAKE_TORQUE + i] = t_b
            work[W_WTQ + i] = t_b + other
    return held


@jit
def stage_driveline(x, P, tables, work, dl):
    """Engine, clutch, gearbox and differentials (:func:`vdlab.model.powertrain.driveline`) into ``dl``,
    with the wheels' other spin torques of ``work[W_WTQ:+4]``."""
    if P[P_ELECTRIC] > 0.5:
        electric_stage(x, P, work, dl)
        return
    off = int(P[P_GEAR_OFFSET])
    n = int(P[P_GEAR_COUNT])
    driveline(x[X_ENGINE_SPEED], work[W_WSPD:W_WSPD + 4], work[W_WTQ:W_WTQ + 4], work[W_WIN:W_WIN + 4],
              work[W_THROTTLE], work[CH_CLUTCH_PEDAL], work[CH_GEAR],
              P[P_ENGINE_FULL:P_ENGINE_FULL + ENGINE_CURVE_SIZE],
              P[P_ENGINE_DRAG:P_ENGINE_DRAG + 2], P[P_ENGINE_CURVE_SPEED_MIN], P[P_ENGINE_CURVE_SPEED_MAX],
              P[P_IDLE_SPEED], P[P_ENGINE_MAX_SPEED], P[P_ENGINE_INERTIA], P[P_GEARBOX_INERTIA],
              tables[off:off + n], tables[off + n:off + 2 * n], P[P_REVERSE_RATIO], P[P_FINAL_DRIVE],
              P[P_FRONT_SHARE], P[P_CLUTCH_CAPACITY], CLUTCH_LOCK_TIME,
              P[P_DIFFERENTIALS:P_DIFFERENTIALS + DIFF_N], dl)


@jit
def electric_stage(x, P, work, dl):
    """Motors, reduction and battery (:func:`vdlab.model.electric.electric_driveline`) into ``work[W_EV:]``;
    the axle torques through the differentials into ``dl``, no engine or clutch torque."""
    wspd = work[W_WSPD:W_WSPD + 4]
    t_front, t_rear = electric_driveline(wspd, work[W_THROTTLE], work[CH_GEAR], x[X_STATE_OF_CHARGE],
                                         P[P_ELECTRIC_DRIVE:P_ELECTRIC_DRIVE + ED_N],
                                         work[W_EV_REGEN:W_EV_REGEN + 2], work[W_EV:W_EV + EV_NOUT])
    for k in range(DL_NOUT):
        dl[k] = 0.0
    dl[DL_FRONT_TORQUE], dl[DL_REAR_TORQUE] = t_front, t_rear  # into each axle's differential (open)
    dl[DL_OUTPUT_TORQUE] = t_front + t_rear
    axle_differentials(t_front, t_rear, wspd, dl)


@jit
def record_electric(x, P, work, xdot):
    """The electric drive's channels and the state of charge's rate. The engine-speed state follows the
    share-weighted motor speed (the closed-loop driver's feedforward reads the envelope there): its rate is
    the motor's acceleration plus a first-order pull towards it (time constant CLUTCH_LOCK_TIME); the
    engine channels stay zero."""
    ev = work[W_EV:W_EV + EV_NOUT]
    E = P[P_ELECTRIC_DRIVE:P_ELECTRIC_DRIVE + ED_N]
    for a in range(2):
        work[CH_MOTOR_TORQUE_FRONT + a] = ev[EV_MOTOR_TORQUE + a]
        work[CH_MOTOR_SPEED_FRONT + a] = ev[EV_MOTOR_SPEED + a]
        work[CH_REGEN_TORQUE_FRONT + a] = ev[EV_REGEN_TORQUE + a]
    work[CH_ELECTRIC_POWER] = ev[EV_MOTOR_POWER]
    work[CH_MOTOR_LOSS_POWER] = ev[EV_MOTOR_LOSS]
    work[CH_BATTERY_POWER] = ev[EV_BATTERY_POWER]
    work[CH_BATTERY_LOSS_POWER] = ev[EV_BATTERY_LOSS]
    work[CH_BATTERY_CURRENT] = ev[EV_BATTERY_CURRENT]
    soc = x[X_STATE_OF_CHARGE]
    work[CH_STATE_OF_CHARGE] = soc
    work[CH_BATTERY_ENERGY_USED] = (E[ED_INITIAL_SOC] - soc) * E[ED_ENERGY]
    xdot[X_STATE_OF_CHARGE] = ev[EV_SOC_RATE]
    s = E[ED_FRONT_SHARE]
    k = (0.5 * s, 0.5 * s, 0.5 * (1.0 - s), 0.5 * (1.0 - s))
    w_m, a_m = 0.0, 0.0
    for i in range(4):
        w_m += E[ED_RATIO] * k[i] * x[X_OMEGA + i]
        a_m += E[ED_RATIO] * k[i] * xdot[X_OMEGA + i]
    xdot[X_ENGINE_SPEED] = a_m + (w_m - x[X_ENGINE_SPEED]) / CLUTCH_LOCK_TIME
    work[CH_ENGINE_SPEED] = 0.0
    work[CH_ENGINE_TORQUE] = 0.0
    work[CH_CLUTCH_TORQUE] = 0.0


@jit
def stage_body(x, P, work, xdot):
    """External force/moment on the body, coupled accelerations, recorded accelerations."""
    g = P[P_GRAVITY]
    R = work[W_R:W_R + 9]
    gbx, gby, gbz = -g * R[6], -g * R[7], -g * R[8]  # gravity in body axes Rᵀ (0, 0, -g)
    m = P[P_MASS]
    F = work[W_F:W_F + 3]
    M = work[W_M:W_M + 3]
    F[0] = m * gbx - work[CH_AERO_DRAG]  # drag along -x at the sprung CG (aero.py: at the CG height)
    F[1] = m * gby + work[CH_AERO_SIDE_FORCE]  # the side force at the aerodynamic reference point
    F[2] = m * gbz + work[CH_AERO_LIFT_FRONT] + work[CH_AERO_LIFT_REAR]
    # lift at the axles: moment y = z F_x - x F_z
    M[1] += -P[P_AXLE_X_FRONT] * work[CH_AERO_LIFT_FRONT] - P[P_AXLE_X_REAR] * work[CH_AERO_LIFT_REAR]
    # aerodynamic moments moved from the wheelbase mid-point on the ground r_ref to the sprung CG:
    # M_cg = M_ref + r_ref × F_y e_y, r_ref = (x_ref, 0, z_ref)
    M[0] += work[CH_AERO_ROLL_MOMENT] - P[P_AERO_REFERENCE_Z] * work[CH_AERO_SIDE_FORCE]
    M[2] += work[CH_AERO_YAW_MOMENT] + P[P_AERO_REFERENCE_X] * work[CH_AERO_SIDE_FORCE]
    for i in range(4):
        kf = W_FB + 3 * i
        fx, fy, fz = work[kf], work[kf + 1], work[kf + 2]
        F[0] += fx
        F[1] += fy
        F[2] += fz
        kc = W_RC + 3 * i
        cx, cy, cz = work[kc], work[kc + 1], work[kc + 2]
        M[0] += cy * fz - cz * fy  # r_c × F_tire
        M[1] += cz * fx - cx * fz
        M[2] += cx * fy - cy * fx
        kr = W_RW + 3 * i
        mu = P[P_UNSPRUNG_MASS + i]
        rx, ry, rz = work[kr], work[kr + 1], work[kr + 2]
        M[0] += mu * (ry * gbz - rz * gby)  # r_i × m_u g
        M[1] += mu * (rz * gbx - rx * gbz)
        M[2] += mu * (rx * gby - ry * gbx)
    # gyroscopic moment of the spinning wheels carried by the body: -Ω × H, H = Σ I_w ω_i ŷ_i with the spin
    # axis ŷ_i = (-sin δ_i, cos δ_i, 0) in body axes (Euler's equations of the body with rotors; Genta,
    # Motor Vehicle Dynamics §5.4; camber and wheel-travel tilts of the axes neglected)
    hx, hy = 0.0, 0.0
    for i in range(4):
        spin = P[P_WHEEL_INERTIA + i] * x[X_OMEGA + i]
        hx -= spin * work[W_STEER_TRIG + 2 * i + 1]  # sin δ_i, cos δ_i of the tire stage
        hy += spin * work[W_STEER_TRIG + 2 * i]
    p, q, r = x[X_P], x[X_Q], x[X_R]
    M[0] += r * hy  # -(Ω × H) with H = (hx, hy, 0)
    M[1] -= r * hx
    M[2] += q * hx - p * hy
    acc = work[W_ACC:W_ACC + 10]
    body_accelerations(P, P_SPRUNG_MASS, P_UNSPRUNG_MASS, P_INERTIA_SPRUNG, P_MASS_MATRIX_INV,
                       work[W_VEL:W_VEL + 3], work[W_OMG:W_OMG + 3], work[W_RW:W_RW + 12],
                       work[W_ZDOT:W_ZDOT + 4], F, M, work[W_QZ:W_QZ + 4], work[W_B:W_B + 10], acc)
    u, v, w = x[X_U], x[X_V], x[X_W]
    p, q, r = x[X_P], x[X_Q], x[X_R]
    xdot[X_U], xdot[X_V], xdot[X_W] = acc[0], acc[1], acc[2]
    xdot[X_P], xdot[X_Q], xdot[X_R] = acc[3], acc[4], acc[5]
    for i in range(4):
        xdot[X_ZU_DOT + i] = acc[6 + i]
    # sprung-CG acceleration a = v̇ + ω × v (body), into the intermediate axes Ry(θ) Rx(φ) a
    abx = acc[0] + q * w - r * v
    aby = acc[1] + r * u - p * w
    abz = acc[2] + p * v - q * u
    cf, sf, ct, st = work[W_BODY_TRIG], work[W_BODY_TRIG + 1], work[W_BODY_TRIG + 2], work[W_BODY_TRIG + 3]
    ay = cf * aby - sf * abz
    az1 = sf * aby + cf * abz
    ax = ct * abx + st * az1
    az = -st * abx + ct * az1
    work[CH_AX], work[CH_AY], work[CH_AZ] = ax, ay, az
    sp = work[CH_SPEED]
    work[CH_PATH_CURVATURE] = ay / (sp * sp) if sp > 0.5 else 0.0  # κ ≈ a_y / v² (ISO 8855)


@jit
def rhs(t, x, u_in, P, tire_model, tire_p, tables, road, abs_mode, work, xdot):
    """State derivative ``xdot`` at time t [s], state x, inputs u_in (IN_* layout).

    ``abs_mode``: int64[4] ABS modes (held during the step); ``work``: float64[N_WORK]
    with ``work[W_DT]`` and ``work[W_OMEGA_EPS:+4]`` set by the caller.
    """
    for k in range(3):
        work[W_M + k] = 0.0
    stage_kinematics(t, x, u_in, P, tables, work, xdot)
    stage_road(x, P, road, work)
    stage_tires(x, P, tire_model, tire_p, work, xdot)
    stage_steering(x, u_in, P, tables, work, xdot)  # kingpin moments, steering torque, the pinion's rates
    stage_suspension(x, P, tables, work)
    stage_actuators(x, P, tables, abs_mode, work, xdot)
    stage_body(x, P, work, xdot)
    # driver states: at rest here; the run loop's driver stage sets their rates when a driver runs
    xdot[X_DRIVER_STEER] = 0.0
    xdot[X_DRIVER_SPEED] = 0.0
    if P[P_ELECTRIC] < 0.5:
        xdot[X_STATE_OF_CHARGE] = 0.0
