"""Differentials: the split of the gearbox output torque to the axles and the wheels.

The gearbox output torque ``T`` (referred to the wheels: the clutch torque times the total ratio and the
efficiency, :func:`vdlab.model.powertrain.driveline`) is split by a centre differential into the axle
torques ``T_f = s T + D_c`` and ``T_r = (1 - s) T - D_c`` (``s`` the front share: 1 front drive, 0 rear
drive, ``transmission.torque_split_front`` for all-wheel drive), and each axle's differential splits its
torque into ``T_a = T_axle / 2 + D`` and ``T_b = T_axle / 2 - D`` (``a``, ``b`` the left and right wheel).
The kinematics of the carriers is the one of an open differential, from its lossless power balance:
``ω_axle = (ω_a + ω_b) / 2`` and ``ω_out = s ω_f + (1 - s) ω_r`` (Gillespie, *Fundamentals of Vehicle
Dynamics*, ch. 2). ``D`` and ``D_c`` are the torques the differential's clutch or coupling transfers
between its outputs; ``2 D`` is the difference of the output torques.

Kinds (``transmission.front_differential``, ``rear_differential``, ``centre_differential``)
-------------------------------------------------------------------------------------------------
* ``open``: ``D = 0``, the outputs carry equal torques (the centre the split ``s``), whatever their
  speeds.
* ``limited_slip`` (torque-sensing, Torsen type; Milliken & Milliken, *Race Car Vehicle Dynamics*,
  ch. 20; Gillespie ch. 2): the internal friction carries at most

  .. math::

      |T_a - T_b| \\le \\max\\Big(T_{pre},\\ \\frac{\\mathrm{TBR} - 1}{\\mathrm{TBR} + 1}\\,|T_{in}|\\Big)

  so that while the outputs slip against each other the slower one carries TBR times the faster one's
  torque (the torque bias ratio: ``(T/2 + D)/(T/2 - D) = TBR`` at ``2D = (TBR-1)/(TBR+1) T``); the
  preload ``T_pre`` holds at low input torque.
* ``locked`` (spool): the outputs turn at one speed; any torque difference.
* ``coupling`` (centre only: a hang-on clutch or viscous coupling, Haldex type): the capacity grows with
  the speed difference of the axles, ``min(C_max, k |Δω|)``, transferring torque from the faster
  (primary, slipping) axle to the slower one.

A locked or limited-slip differential as a constraint (stabilised lock-up)
---------------------------------------------------------------------------
A stiff coupling between the outputs would need tiny steps. As for the clutch
(:mod:`vdlab.model.powertrain`), the transfer torque is the one that makes the outputs' speed difference
``Δω = ω_a - ω_b`` decay with the lock-up time ``τ`` (Baumgarte stabilisation of the constraint
``ω_a = ω_b``), limited by the capacity:

.. math::

    D^* = \\frac{-\\Delta\\omega/\\tau - \\tfrac{T}{2}(1/I_a - 1/I_b) - M_a/I_a + M_b/I_b}{1/I_a + 1/I_b},
    \\qquad D = \\mathrm{clamp}(D^*, \\pm C/2)

from ``I_a dω_a/dt = T/2 + D + M_a`` (``M`` every other spin torque on the wheel, ``I`` its spin inertia).
Unsaturated, the differential is locked: ``dΔω/dt = -Δω/τ`` exactly. Saturated, it slips with the full
friction torque against the slip, so that it locks again when the speed difference would reverse. The
centre differential does the same on the axles' mean speeds with the axle inertias
``1/I_f = (1/I_fl + 1/I_fr)/4`` (the axle torque drives each wheel by half).

The differentials are solved after the clutch, whose lock-up assumes open differentials' kinematics. With
equal wheel inertias on an axle the axle's transfer ``D`` does not change its carrier speed, so the
clutch's lock-up is exact; a centre transfer ``D_c`` with unequal axle inertias or a split other than
their ratio leaves a slip of the clutch that still decays with ``τ``.

Packed parameters (``P_DIFFERENTIALS``, DIFF_* offsets)
-------------------------------------------------------
kind, torque bias ratio and preload of the front, rear and centre differential, then the coupling's
stiffness [N m s/rad] and its capacity [N m].
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.jit import jit
from vdlab.model.state import FL, FR, RL, RR

__all__ = ["DIFF_OPEN", "DIFF_LIMITED_SLIP", "DIFF_LOCKED", "DIFF_COUPLING", "AXLE_DIFFERENTIAL_CODES",
           "CENTRE_DIFFERENTIAL_CODES", "DIFF_FRONT", "DIFF_REAR", "DIFF_CENTRE", "DIFF_KIND", "DIFF_BIAS",
           "DIFF_PRELOAD", "DIFF_COUPLING_STIFFNESS", "DIFF_COUPLING_CAPACITY", "DIFF_N", "SP_FRONT_LOCK",
           "SP_REAR_LOCK", "SP_CENTRE_LOCK", "SP_FRONT_TORQUE", "SP_REAR_TORQUE", "SP_N",
           "pack_differentials", "bias_capacity", "transfer_capacity", "lock_transfer", "split_drive_torque"]

# differential kinds, packed as float codes
DIFF_OPEN = 0
DIFF_LIMITED_SLIP = 1
DIFF_LOCKED = 2
DIFF_COUPLING = 3
AXLE_DIFFERENTIAL_CODES = {"open": DIFF_OPEN, "limited_slip": DIFF_LIMITED_SLIP, "locked": DIFF_LOCKED}
CENTRE_DIFFERENTIAL_CODES = {**AXLE_DIFFERENTIAL_CODES, "coupling": DIFF_COUPLING}

# packed block: three slots (kind, bias ratio, preload) per differential, front, rear, centre, then the coupling
DIFF_FRONT = 0
DIFF_REAR = 3
DIFF_CENTRE = 6
DIFF_KIND = 0  # offsets inside a differential's three slots
DIFF_BIAS = 1
DIFF_PRELOAD = 2
DIFF_COUPLING_STIFFNESS = 9
DIFF_COUPLING_CAPACITY = 10
DIFF_N = 11

# split_drive_torque's extra outputs (after the four wheel torques)
SP_FRONT_LOCK = 4  # T_fl - T_fr, the front differential's torque difference [N m]
SP_REAR_LOCK = 5  # T_rl - T_rr [N m]
SP_CENTRE_LOCK = 6  # D_c, torque the centre differential moves to the front axle beyond its split [N m]
SP_FRONT_TORQUE = 7  # T_f, front axle drive torque [N m]
SP_REAR_TORQUE = 8  # T_r [N m]
SP_N = 9


def pack_differentials(transmission) -> np.ndarray:
    """The transmission's differentials (``front_differential``, ...) as the kernels' block of DIFF_N floats."""
    out = np.zeros(DIFF_N)
    codes = (AXLE_DIFFERENTIAL_CODES, AXLE_DIFFERENTIAL_CODES, CENTRE_DIFFERENTIAL_CODES)
    for k, name in zip((DIFF_FRONT, DIFF_REAR, DIFF_CENTRE), ("front", "rear", "centre")):
        out[k + DIFF_KIND] = codes[k // 3][getattr(transmission, f"{name}_differential")]
        out[k + DIFF_BIAS] = getattr(transmission, f"{name}_differential_bias_ratio")
        out[k + DIFF_PRELOAD] = getattr(transmission, f"{name}_differential_preload")
    out[DIFF_COUPLING_STIFFNESS] = transmission.coupling_stiffness
    out[DIFF_COUPLING_CAPACITY] = transmission.coupling_capacity
    return out


@jit
def bias_capacity(bias_ratio, preload, input_torque):
    """Largest output-torque difference of a limited-slip differential [N m]:
    max(T_pre, (TBR - 1)/(TBR + 1) |T_in|) (torque-sensing differential, Milliken ch. 20)."""
    return max(preload, (bias_ratio - 1.0) / (bias_ratio + 1.0) * abs(input_torque))


@jit
def transfer_capacity(block, input_torque, speed_difference, stiffness, capacity):
    """Largest |D| [N m] (half the output-torque difference) of the differential whose three packed slots are
    ``block``: 0 open, +inf locked, half the bias capacity limited slip, min(C_max, k |Δω|) coupling."""
    kind = int(block[DIFF_KIND])
    if kind == DIFF_LOCKED:
        return math.inf
    if kind == DIFF_LIMITED_SLIP:
        return 0.5 * bias_capacity(block[DIFF_BIAS], block[DIFF_PRELOAD], input_torque)
    if kind == DIFF_COUPLING:
        return min(capacity, stiffness * abs(speed_difference))
    return 0.0


@jit
def lock_transfer(torque_a, torque_b, accel_a, accel_b, inv_a, inv_b, speed_difference, lock_time, limit):
    """Transfer torque D [N m] (added to output a, taken from b) that makes the speed difference decay with
    ``lock_time``: ``torque_a, torque_b`` the outputs' torques without it, ``accel_a, accel_b`` the
    accelerations of their other torques, ``inv_a, inv_b`` their inverse inertias; clamped to ± ``limit``."""
    d_star = (-speed_difference / lock_time - torque_a * inv_a + torque_b * inv_b - accel_a + accel_b) \
        / (inv_a + inv_b)
    return min(max(d_star, -limit), limit)


@jit
def split_drive_torque(output_torque, front_share, wheel_speeds, wheel_torques_other, wheel_inertias, diff,
                       lock_time, out):
    """Centre and axle differentials: the gearbox output torque ``output_torque`` T [N m] (at the wheels)
    into the four wheel drive torques ``out[0:4]`` (FL, FR, RL, RR) and the SP_* diagnostics.

    ``front_share`` s; ``wheel_speeds`` ω [rad/s], ``wheel_torques_other`` M [N m], ``wheel_inertias`` I
    [kg m²] (4 each, as :func:`vdlab.model.powertrain.driveline` takes them); ``diff`` the packed block
    (DIFF_N); ``lock_time`` τ [s]; ``out`` (SP_N) written. All open: T_fl = T_fr = s T / 2, T_rl = T_rr =
    (1 - s) T / 2, bit for bit the open differentials' split.
    """
    t_f = front_share * output_torque
    t_r = (1.0 - front_share) * output_torque
    centre = 0.0
    c_kind = int(diff[DIFF_CENTRE + DIFF_KIND])
    if c_kind != DIFF_OPEN and 0.0 < front_share < 1.0:
        inv = 1.0 / wheel_inertias[FL], 1.0 / wheel_inertias[FR], 1.0 / wheel_inertias[RL], \
            1.0 / wheel_inertias[RR]
        # axle mean speeds and their accelerations: each wheel takes half the axle torque
        dw = 0.5 * (wheel_speeds[FL] + wheel_speeds[FR]) - 0.5 * (wheel_speeds[RL] + wheel_speeds[RR])
        acc_f = 0.5 * (wheel_torques_other[FL] * inv[0] + wheel_torques_other[FR] * inv[1])
        acc_r = 0.5 * (wheel_torques_other[RL] * inv[2] + wheel_torques_other[RR] * inv[3])
        limit = transfer_capacity(diff[DIFF_CENTRE:DIFF_CENTRE + 3], output_torque, dw,
                                  diff[DIFF_COUPLING_STIFFNESS], diff[DIFF_COUPLING_CAPACITY])
        centre = lock_transfer(t_f, t_r, acc_f, acc_r, 0.25 * (inv[0] + inv[1]), 0.25 * (inv[2] + inv[3]), dw,
                               lock_time, limit)
        t_f += centre
        t_r -= centre
    for axle in range(2):
        a = FL if axle == 0 else RL
        b = a + 1
        t_axle = t_f if axle == 0 else t_r
        half = 0.5 * t_axle
        transfer = 0.0
        block = diff[DIFF_FRONT:DIFF_FRONT + 3] if axle == 0 else diff[DIFF_REAR:DIFF_REAR + 3]
        driven = front_share > 0.0 if axle == 0 else front_share < 1.0
        if int(block[DIFF_KIND]) != DIFF_OPEN and driven:
            inv_a, inv_b = 1.0 / wheel_inertias[a], 1.0 / wheel_inertias[b]
            dw = wheel_speeds[a] - wheel_speeds[b]
            limit = transfer_capacity(block, t_axle, dw, 0.0, 0.0)
            transfer = lock_transfer(half, half, wheel_torques_other[a] * inv_a, wheel_torques_other[b] * inv_b,
                                     inv_a, inv_b, dw, lock_time, limit)
            out[a] = half + transfer
            out[b] = half - transfer
        else:
            out[a] = half
            out[b] = half
        out[SP_FRONT_LOCK + axle] = 2.0 * transfer
    out[SP_CENTRE_LOCK] = centre
    out[SP_FRONT_TORQUE] = t_f
    out[SP_REAR_TORQUE] = t_r
