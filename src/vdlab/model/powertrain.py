"""Powertrain kernels: engine, clutch, gearbox, final drive; the differentials' split in
:mod:`vdlab.model.differentials`.

Engine
------
The engine torque interpolates between the full-load and the drag (closed
throttle) curves with the accelerator position ``θ`` (the course's engine
module; also Wong, *Theory of Ground Vehicles*, ch. 3):

.. math::

    T_e = T_{drag}(\\omega_e) + \\theta\\,(T_{full}(\\omega_e) - T_{drag}(\\omega_e))

``T_full`` is the monotone piecewise-cubic (PCHIP, Fritsch & Carlson 1980)
interpolant of the full-load table (``vdlab.params.derived.full_load_curve``,
packed by :func:`pack_full_load_curve` as knots, values and slopes and
evaluated in Hermite form by :func:`full_load_torque`): it passes through
every measured point and stays between neighbouring points, so it never
exceeds the table's plateau (a 4th-order least-squares fit overshoots a
turbo engine's 250 N m plateau by 6 %). The theory
(:mod:`vdlab.analysis.performance`) evaluates the same cubics. It is used at
the engine speed clipped to the table's speed range, so that it holds its end
values outside the measured points. ``T_drag = b0 + b1 ω`` is the fitted
drag line (evaluated at ``max(ω, 0)``).

* Idle governor: a proportional governor raises the effective throttle to
  ``θ_gov = (ω_idle - ω) / (GOVERNOR_DROOP ω_idle)`` (clipped to 0..1), so it
  reaches full load ``GOVERNOR_DROOP`` (5 %) below idle. The engine settles
  where ``θ_gov`` balances the drag, i.e. ``θ* = -T_drag / (T_full - T_drag)``
  below idle by ``θ* GOVERNOR_DROOP ω_idle`` (0.4 % for the default engine).
  Its stiffness ``(T_full - T_drag) / (GOVERNOR_DROOP ω_idle)`` ≈ 43 N m s
  gives ``I_e / k`` ≈ 5 ms: well inside RK4's stability at 1 ms.
* Rev limiter (fuel cut): the fuelled part ``θ (T_full - T_drag)`` is faded
  to zero by a C¹ smoothstep over ``[ω_max (1 - LIMITER_BAND), ω_max]``. At
  and above ``ω_max`` only the drag torque is left, so a free or driving
  engine cannot exceed ``ω_max``; the fade's slope ≈ 1.5 (T_full - T_drag) /
  (LIMITER_BAND ω_max) ≈ 45 N m s keeps it non-stiff at 1 ms.
* No stall model: below the first table point the full-load torque holds
  its first value, and the governor always keeps the engine running.

Clutch and driveline (constraint with stabilised lock-up)
---------------------------------------------------------
The engine speed ``ω_e`` is a state. Gearbox input speed from the wheels
through open differentials (front/rear) and an open centre differential with
front torque share ``s`` (kinematics of a differential whose outputs carry
the torques ``s T`` and ``(1-s) T``, from its lossless power balance):

.. math::

    \\omega_{in} = i\\,\\sum_j k_j\\,\\omega_j,\\qquad
    k_{FL}=k_{FR}=s/2,\\; k_{RL}=k_{RR}=(1-s)/2,\\qquad i = i_g\\,i_0

(``i < 0`` in reverse; ``s = 1`` front drive, ``0`` rear drive,
``torque_split_front`` for all-wheel drive). The gearbox output torque at the
wheels is ``T = i\\,\\eta\\,T_c``; with open differentials the drive torque at
wheel ``j`` is ``T_j = k_j\\,T`` (limited-slip, locked and coupling
differentials add their transfer torques:
:func:`vdlab.model.differentials.split_drive_torque`, which takes the output
torque alone, so that any torque source can feed it), with ``η`` the gear's efficiency when the
clutch torque drives the gearbox (``T_c > 0``) and ``1/η`` in overrun
(``T_c < 0``, the wheels drive the engine: the wheels supply ``|T_c| i / η``).

A stiff viscous clutch would need tiny steps: the relative mode of engine
and driven wheels has the reduced inertia ``1/I_red = 1/I_E + i² η Σ k_j²/I_j``
(about 0.01 kg m² in first gear, ~20 times less than the engine). Instead the
clutch torque is the torque that makes the slip speed ``Δω = ω_e - ω_in``
decay with the time constant ``τ`` (the lock-up constraint with Baumgarte
stabilisation), limited by the clutch capacity:

.. math::

    T_c^* = I_{red}\\Big(\\frac{T_e}{I_E} - i\\sum_j \\frac{k_j M_j}{I_j}\\Big)
            + \\frac{I_{red}}{\\tau}\\,\\Delta\\omega,\\qquad
    T_c = \\mathrm{clamp}(T_c^*, \\pm T_{cap}),\\qquad
    T_{cap} = T_{clutch}\\,(1 - p_{clutch})

with ``M_j`` every other spin torque on wheel ``j`` (tire ``-R Fx``, brake,
rolling resistance) and ``I_j`` its spin inertia, and ``I_E = I_e + I_gb``
(``gearbox_inertia`` is lumped with the flywheel, as the schema declares it
on the engine side). Unsaturated, this gives exactly ``dΔω/dt = -Δω/τ``
whatever the loads: the steady slip is zero (not ``T/c``), the lock-up is
smooth, and the mode's eigenvalue ``-1/τ`` is the same in every gear, so
RK4 at ``dt`` is stable for ``dt/τ < 2.78`` and accurate for ``τ ≥ 5 dt``
(``CLUTCH_LOCK_TIME`` = 10 ms). Saturated, the clutch slips with
``|T_c| = T_cap`` in the direction that closes the slip. Gear 0 (neutral)
or an open clutch give ``T_c = 0``: the engine revs on its own torque.

How the vehicle model calls these
---------------------------------
Stage "powertrain", after tires and brakes (it needs their wheel torques):

1. ``M_j`` = sum of the other spin torques on wheel ``j`` [N m] (positive in
   the wheel's forward spin direction), ``I_j`` = its total spin inertia:
   wheel inertia plus ``driveline_wheel_inertia`` (driveshaft share). The
   engine inertia is *not* added to the wheels: the engine is its own state.
2. ``driveline(...)`` fills ``out`` (``DL_*`` indices).
3. Wheel spin: ``I_j dω_j/dt = out[DL_WHEEL_TORQUE_FL + j] + M_j``;
   engine: ``dω_e/dt = out[DL_ENGINE_ACCEL]``.

The gear is an integer-valued float (the input table stores floats). The
lock-up is exact only if ``M_j`` and ``I_j`` are the ones the wheel equations
use; any mismatch leaves a slip that still decays with ``τ``.
"""

from __future__ import annotations

import numpy as np

from vdlab.jit import jit
from vdlab.model.differentials import SP_CENTRE_LOCK, SP_FRONT_LOCK, SP_FRONT_TORQUE, SP_N, SP_REAR_LOCK, \
    SP_REAR_TORQUE, split_drive_torque
from vdlab.model.state import FL, FR, RL, RR
from vdlab.params.derived import CURVE_MAX_POINTS

__all__ = [
    "DRIVE_FRONT", "DRIVE_REAR", "DRIVE_ALL", "DRIVE_CODES", "GOVERNOR_DROOP", "LIMITER_BAND",
    "CLUTCH_LOCK_TIME", "DL_ENGINE_TORQUE", "DL_CLUTCH_TORQUE", "DL_ENGINE_ACCEL", "DL_WHEEL_TORQUE_FL",
    "DL_WHEEL_TORQUE_FR", "DL_WHEEL_TORQUE_RL", "DL_WHEEL_TORQUE_RR", "DL_GEARBOX_INPUT_SPEED",
    "DL_TOTAL_RATIO", "DL_CLUTCH_SLIP", "DL_EFFICIENCY", "DL_OUTPUT_TORQUE", "DL_FRONT_LOCK", "DL_REAR_LOCK",
    "DL_CENTRE_LOCK", "DL_FRONT_TORQUE", "DL_REAR_TORQUE", "DL_SPLIT", "DL_NOUT", "ENGINE_CURVE_SIZE",
    "pack_full_load_curve",
    "full_load_torque", "engine_torque", "front_torque_share",
    "gear_ratio_and_efficiency", "driveline", "driveline_wheel_inertia", "rotating_mass_factor",
]

# drive layouts (Transmission.drive), packed as float codes
DRIVE_FRONT = 0
DRIVE_REAR = 1
DRIVE_ALL = 2
DRIVE_CODES = {"front": DRIVE_FRONT, "rear": DRIVE_REAR, "all": DRIVE_ALL}

GOVERNOR_DROOP = 0.05  # idle governor reaches full load this fraction below idle speed [-]
LIMITER_BAND = 0.01  # rev limiter fades the fuel over this fraction of max speed below it [-]
CLUTCH_LOCK_TIME = 0.01  # recommended lock-up time constant τ [s] (10 steps of 1 ms)

# layout of the driveline output array
DL_ENGINE_TORQUE = 0  # engine torque T_e [N m]
DL_CLUTCH_TORQUE = 1  # clutch torque T_c, engine to gearbox [N m]
DL_ENGINE_ACCEL = 2  # dω_e/dt [rad/s²]
DL_WHEEL_TORQUE_FL = 3  # drive torque at each wheel [N m], FL, FR, RL, RR follow
DL_WHEEL_TORQUE_FR = 4
DL_WHEEL_TORQUE_RL = 5
DL_WHEEL_TORQUE_RR = 6
DL_GEARBOX_INPUT_SPEED = 7  # ω_in = i Σ k_j ω_j [rad/s]
DL_TOTAL_RATIO = 8  # i = i_g i_0, negative in reverse, 0 in neutral [-]
DL_CLUTCH_SLIP = 9  # ω_e - ω_in [rad/s]
DL_EFFICIENCY = 10  # efficiency factor applied: η driving, 1/η overrun, 1 neutral [-]
DL_OUTPUT_TORQUE = 11  # gearbox output torque at the wheels T = i η T_c [N m], into the differentials
DL_SPLIT = 12  # the differentials' split (differentials.split_drive_torque, SP_N slots) starts here
DL_FRONT_LOCK = DL_SPLIT + SP_FRONT_LOCK  # T_fl - T_fr [N m]
DL_REAR_LOCK = DL_SPLIT + SP_REAR_LOCK  # T_rl - T_rr [N m]
DL_CENTRE_LOCK = DL_SPLIT + SP_CENTRE_LOCK  # torque the centre differential moves to the front beyond s T [N m]
DL_FRONT_TORQUE = DL_SPLIT + SP_FRONT_TORQUE  # front axle drive torque [N m]
DL_REAR_TORQUE = DL_SPLIT + SP_REAR_TORQUE  # rear axle drive torque [N m]
DL_NOUT = DL_SPLIT + SP_N

# wheel order FL, FR, RL, RR

# packed full-load curve: [number of points n, knots (CURVE_MAX_POINTS), torques, slopes dT/dω], the first
# n entries of each used
ENGINE_CURVE_SIZE = 1 + 3 * CURVE_MAX_POINTS


def pack_full_load_curve(engine) -> np.ndarray:
    """The engine's full-load curve (``vdlab.params.derived.full_load_curve``) as the kernels' block of
    ``ENGINE_CURVE_SIZE`` floats: n, then knots [rad/s], torques [N m] and slopes [N m s] of the PCHIP."""
    from vdlab.params.derived import full_load_curve

    curve = full_load_curve(engine)
    w = np.asarray(engine.torque_curve_speed, dtype=float)
    n = w.size
    if n > CURVE_MAX_POINTS:
        raise ValueError(f"engine.torque_curve_speed has {n} points, at most {CURVE_MAX_POINTS} can be packed")
    out = np.zeros(ENGINE_CURVE_SIZE)
    out[0] = n
    m = CURVE_MAX_POINTS
    out[1:1 + n] = w
    out[1 + m:1 + m + n] = curve(w)
    out[1 + 2 * m:1 + 2 * m + n] = curve.derivative()(w)
    return out


@jit
def _clip(x, lo, hi):
    return min(max(x, lo), hi)


@jit
def full_load_torque(curve, engine_speed):
    """Full-load torque [N m] of the packed curve (:func:`pack_full_load_curve`) at ``engine_speed``
    [rad/s], clipped to the table's speeds (the end torques hold outside).

    Cubic Hermite form on the interval [ω_k, ω_k+1] that holds ω, with s = (ω − ω_k)/h, h = ω_k+1 − ω_k:
    T = T_k h00(s) + h T'_k h10(s) + T_k+1 h01(s) + h T'_k+1 h11(s) (Fritsch & Carlson 1980; the same
    cubics as scipy's PchipInterpolator).
    """
    n = int(curve[0])
    m = CURVE_MAX_POINTS
    if engine_speed <= curve[1]:
        return curve[1 + m]
    if engine_speed >= curve[n]:
        return curve[m + n]
    k = 0
    while k < n - 2 and engine_speed > curve[2 + k]:  # interval k holds ω_k <= ω <= ω_k+1
        k += 1
    h = curve[2 + k] - curve[1 + k]
    s = (engine_speed - curve[1 + k]) / h
    s2 = s * s
    s3 = s2 * s
    # cubic Hermite basis functions
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = s3 - 2.0 * s2 + s
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = s3 - s2
    return (curve[1 + m + k] * h00 + h * curve[1 + 2 * m + k] * h10 + curve[2 + m + k] * h01
            + h * curve[2 + 2 * m + k] * h11)


@jit
def engine_torque(throttle, engine_speed, full_curve, drag_line, curve_speed_min, curve_speed_max,
                  idle_speed, max_speed):
    """Engine torque with idle governor and rev limiter [N m].

    Parameters
    ----------
    throttle : float
        Accelerator position [0..1] (clipped).
    engine_speed : float
        Engine speed ω_e [rad/s].
    full_curve : 1-D float64 array (ENGINE_CURVE_SIZE,)
        Packed full-load curve (:func:`pack_full_load_curve`).
    drag_line : 1-D float64 array (2,)
        Drag line b0, b1, T = b0 + b1 ω [N m].
    curve_speed_min, curve_speed_max : float
        First and last speed of the full-load table [rad/s]; the curve
        is evaluated at ω clipped to this range.
    idle_speed, max_speed : float
        Governed idle speed and rev-limiter speed [rad/s].

    Returns
    -------
    float
        T_e [N m] = T_drag + θ_eff f_cut (T_full - T_drag), θ_eff = max(θ, θ_gov).
    """
    # full-load curve: the table's monotone cubic interpolant, clipped to the table's speeds
    t_full = full_load_torque(full_curve, _clip(engine_speed, curve_speed_min, curve_speed_max))
    # drag (closed throttle) line
    t_drag = drag_line[0] + drag_line[1] * max(engine_speed, 0.0)
    # proportional idle governor: full load GOVERNOR_DROOP below idle
    theta_gov = _clip((idle_speed - engine_speed) / (GOVERNOR_DROOP * idle_speed), 0.0, 1.0)
    theta = max(_clip(throttle, 0.0, 1.0), theta_gov)
    # rev limiter: C1 smoothstep fade of the fuel to zero at max_speed
    x = _clip((max_speed - engine_speed) / (LIMITER_BAND * max_speed), 0.0, 1.0)
    cut = x * x * (3.0 - 2.0 * x)
    # interpolation between minimum and maximum torque curves (course's engine model)
    return t_drag + theta * cut * (t_full - t_drag)


def front_torque_share(drive: str, torque_split_front: float) -> float:
    """Share ``s`` of the drive torque at the front axle: 1 front, 0 rear, split for 'all'."""
    if drive == "front":
        return 1.0
    if drive == "rear":
        return 0.0
    if drive == "all":
        return float(torque_split_front)
    raise ValueError(f"transmission.drive = {drive!r}: expected 'front', 'rear' or 'all'")


@jit
def gear_ratio_and_efficiency(gear, gear_ratios, efficiencies, reverse_ratio, final_drive_ratio):
    """Total ratio i = i_g i_0 (negative in reverse, 0 in neutral) and gear efficiency.

    ``gear`` is 0 (neutral), 1..n or -1 (reverse), as an integer-valued float;
    a gear above n is held at n. Reverse uses the first gear's efficiency (the
    schema gives none for reverse). Neutral returns (0, 1).
    """
    g = int(np.round(gear))
    n = gear_ratios.shape[0]
    if g == 0:
        return 0.0, 1.0
    if g < 0:
        return -reverse_ratio * final_drive_ratio, efficiencies[0]
    k = min(g, n) - 1
    return gear_ratios[k] * final_drive_ratio, efficiencies[k]


@jit
def driveline(engine_speed, wheel_speeds, wheel_torques_other, wheel_inertias, throttle, clutch_pedal,
              gear, full_curve, drag_line, curve_speed_min, curve_speed_max, idle_speed, max_speed,
              engine_inertia, gearbox_inertia, gear_ratios, efficiencies, reverse_ratio, final_drive_ratio,
              front_share, clutch_capacity, lock_time, differentials, out):
    """Engine, clutch, gearbox and differentials; fills ``out`` (DL_* layout).

    Parameters
    ----------
    engine_speed : float
        ω_e [rad/s] (state).
    wheel_speeds : 1-D float64 array (4,)
        Wheel spin speeds FL, FR, RL, RR [rad/s].
    wheel_torques_other : 1-D float64 array (4,)
        M_j: sum of all other spin torques on each wheel (tire, brake,
        rolling resistance) [N m], positive forward.
    wheel_inertias : 1-D float64 array (4,)
        I_j: total spin inertia of each wheel, driveshaft share included
        [kg m²] (> 0).
    throttle, clutch_pedal : float
        Accelerator [0..1]; clutch pedal [0..1], 1 = clutch open.
    gear : float
        0 neutral, 1..n, -1 reverse.
    full_curve, drag_line, curve_speed_min, curve_speed_max, idle_speed, max_speed :
        Engine data, as in ``engine_torque``.
    engine_inertia, gearbox_inertia : float
        I_e and the engine-side gearbox inertia [kg m²].
    gear_ratios, efficiencies : 1-D float64 arrays (n,)
        Gear ratios i_g and driveline efficiencies η (final drive included).
    reverse_ratio, final_drive_ratio : float
        Reverse ratio (positive) and i_0 [-].
    front_share : float
        s, share of drive torque to the front axle (``front_torque_share``).
    clutch_capacity : float
        Torque capacity of the engaged clutch [N m].
    lock_time : float
        Lock-up time constant τ [s] (``CLUTCH_LOCK_TIME``), also the differentials'.
    differentials : 1-D float64 array (DIFF_N,)
        The packed differentials (:mod:`vdlab.model.differentials`); all open: the split ``k_j T``.
    out : 1-D float64 array (DL_NOUT,)
        Written: see the DL_* constants.
    """
    i_tot, eta = gear_ratio_and_efficiency(gear, gear_ratios, efficiencies, reverse_ratio, final_drive_ratio)
    k_f = 0.5 * front_share
    k_r = 0.5 * (1.0 - front_share)
    # open differentials: carrier speed is the share-weighted mean of the outputs
    w_in = i_tot * (k_f * (wheel_speeds[FL] + wheel_speeds[FR]) + k_r * (wheel_speeds[RL] + wheel_speeds[RR]))
    t_e = engine_torque(throttle, engine_speed, full_curve, drag_line, curve_speed_min, curve_speed_max,
                        idle_speed, max_speed)
    i_eng = engine_inertia + gearbox_inertia
    slip = engine_speed - w_in
    cap = clutch_capacity * _clip(1.0 - clutch_pedal, 0.0, 1.0)
    t_c = 0.0
    eta_eff = 1.0
    if i_tot != 0.0 and cap > 0.0:
        a_sum = k_f * k_f * (1.0 / wheel_inertias[FL] + 1.0 / wheel_inertias[FR]) \
            + k_r * k_r * (1.0 / wheel_inertias[RL] + 1.0 / wheel_inertias[RR])
        b_sum = k_f * (wheel_torques_other[FL] / wheel_inertias[FL]
                       + wheel_torques_other[FR] / wheel_inertias[FR]) \
            + k_r * (wheel_torques_other[RL] / wheel_inertias[RL]
                     + wheel_torques_other[RR] / wheel_inertias[RR])
        # numerator of the lock-up torque; its sign decides driving (η) or overrun (1/η)
        num = t_e / i_eng - i_tot * b_sum + slip / lock_time
        eta_eff = eta if num >= 0.0 else 1.0 / eta
        # reduced inertia of the engine / driven-wheel relative mode
        i_red = 1.0 / (1.0 / i_eng + i_tot * i_tot * eta_eff * a_sum)
        # lock-up constraint dΔω/dt = -Δω/τ, limited by the clutch capacity
        t_c = _clip(i_red * num, -cap, cap)
    # drive torque at the wheels: T_c i η (driving) or T_c i / η (overrun), split by the differentials
    t_axle = t_c * i_tot * eta_eff
    out[DL_ENGINE_TORQUE] = t_e
    out[DL_CLUTCH_TORQUE] = t_c
    out[DL_ENGINE_ACCEL] = (t_e - t_c) / i_eng  # engine spin: I_E dω_e/dt = T_e - T_c
    out[DL_OUTPUT_TORQUE] = t_axle
    split = out[DL_SPLIT:DL_SPLIT + SP_N]
    split_drive_torque(t_axle, front_share, wheel_speeds, wheel_torques_other, wheel_inertias, differentials,
                       lock_time, split)
    for j in range(4):
        out[DL_WHEEL_TORQUE_FL + j] = split[j]
    out[DL_GEARBOX_INPUT_SPEED] = w_in
    out[DL_TOTAL_RATIO] = i_tot
    out[DL_CLUTCH_SLIP] = slip
    out[DL_EFFICIENCY] = eta_eff


@jit
def driveline_wheel_inertia(drive, driveshaft_inertia, out):
    """Extra spin inertia per wheel from the final drive and half-shafts [kg m²].

    ``driveshaft_inertia / 2`` on each wheel of a driven axle (``drive`` is a
    DRIVE_* code, as a float or int), 0 on the others. The caller adds ``out[j]``
    to wheel ``j``'s own inertia and passes the sum as ``wheel_inertias``.
    """
    code = int(np.round(drive))
    front = driveshaft_inertia * 0.5 if code == DRIVE_FRONT or code == DRIVE_ALL else 0.0
    rear = driveshaft_inertia * 0.5 if code == DRIVE_REAR or code == DRIVE_ALL else 0.0
    out[FL] = front
    out[FR] = front
    out[RL] = rear
    out[RR] = rear


@jit
def rotating_mass_factor(mass, wheel_radius, engine_inertia, gearbox_inertia, total_ratio, efficiency,
                         wheel_spin_inertia_total):
    """Equivalent-mass factor λ of the vehicle in a gear, clutch locked [-].

    λ = 1 + (I_w,tot + η i² (I_e + I_gb)) / (m R²) (Wong, *Theory of Ground
    Vehicles*, ch. 3: the mass factor of the rotating parts), with ``wheel_spin_inertia_total``
    the sum of all four wheels' spin inertias (driveshafts included) [kg m²].
    """
    # equivalent mass of the rotating parts, referred to the wheel radius
    return 1.0 + (wheel_spin_inertia_total
                  + efficiency * total_ratio * total_ratio * (engine_inertia + gearbox_inertia)) \
        / (mass * wheel_radius * wheel_radius)


@jit
def axle_differentials(front_axle_torque, rear_axle_torque, wheel_speeds, out):
    """Each wheel's drive torque [N m] from the torques of the front and rear axles [N m] into
    ``out[DL_WHEEL_TORQUE_FL:+4]``: open differentials, half of the axle's torque on each wheel
    whatever the wheel speeds [rad/s] (a differential with locking reads them)."""
    out[DL_WHEEL_TORQUE_FL] = 0.5 * front_axle_torque
    out[DL_WHEEL_TORQUE_FR] = 0.5 * front_axle_torque
    out[DL_WHEEL_TORQUE_RL] = 0.5 * rear_axle_torque
    out[DL_WHEEL_TORQUE_RR] = 0.5 * rear_axle_torque
