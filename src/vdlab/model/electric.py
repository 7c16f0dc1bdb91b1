"""Electric drive kernels: motor envelope and losses, battery, regenerative brake blending.

Motor envelope
--------------
A traction motor with field weakening gives its peak torque up to the base
speed and its peak power above it (Ehsani et al., *Modern Electric, Hybrid
Electric and Fuel Cell Vehicles*, §4.1, Fig. 4.4; Larminie & Lowry,
*Electric Vehicle Technology Explained*, ch. 7):

.. math::

    T_{lim}(\\omega) = \\min\\big(T_{max},\\; P_{max} / |\\omega|\\big)\\,f_{top}(\\omega),\\qquad
    \\omega_b = P_{max} / T_{max}

``f_top`` fades the torque to zero over the last ``TOP_SPEED_BAND`` (2 %) below
the largest motor speed with a C¹ smoothstep, so that the motor cannot exceed
it and its torque stays non-stiff at 1 ms (as the engine's rev limiter,
:mod:`vdlab.model.powertrain`). The accelerator commands the fraction
``θ`` of the torque available at the present speed, ``T = θ T_lim``; the
driver's gear input picks forward (> 0), neutral (0) or reverse (< 0).

Motor losses
------------
Either a constant efficiency ``η_m`` (electrical power ``T ω / η_m`` motoring,
``η_m T ω`` generating) or the loss model of Larminie & Lowry §7.2:

.. math::

    P_{loss} = k_c T^2 + k_i |\\omega| + k_w |\\omega|^3,\\qquad P_e = T\\omega + P_{loss}

(copper, iron and friction/windage losses; the constant converter loss of the
book is left out, so that a parked car draws nothing). For a drive of
several motors the coefficients are those of all motors together: a motor
with the share ``s`` of the torque has ``k_c / s``, ``s k_i`` and ``s k_w``, so
the losses add up to the drive's at every speed.

Reduction and differential
--------------------------
Motor speed ``ω_m = i (ω_L + ω_R) / 2`` (one motor per driven axle, open
differential); wheel-side axle torque ``i η_g T`` motoring and ``i T / η_g``
generating (the power that reaches the motor is ``η_g`` of the wheels'),
split by :func:`vdlab.model.powertrain.axle_differentials`.

Battery
-------
An open-circuit voltage linear in the state of charge and an internal
resistance (Larminie & Lowry §2.2, the equivalent circuit of Fig. 2.2): the
current at terminal power ``P`` is the smaller root of ``R I² − V I + P = 0``,

.. math::

    I = \\frac{V - \\sqrt{V^2 - 4 R P}}{2 R},\\qquad P_{chem} = V I = P + R I^2,\\qquad
    \\frac{dSOC}{dt} = -\\frac{V I}{E}

so the state of charge counts the chemical energy ``E`` (an energy-based SOC),
and the energy balance closes exactly: what leaves the cells is the terminal
power plus the Joule loss. The terminal power is limited to the discharge
and charge limits; the discharge fades out over the last ``SOC_BAND`` (1 %)
of charge, the charge over the last 1 % below the regeneration limit.

Regenerative braking (series blending)
--------------------------------------
The brake pedal asks each axle for the torque of its friction brakes. On a
driven axle the motor takes as much of it as it can regenerate — bounded by
its envelope, its share of the battery's charge limit (through the motor
losses), the fade-out below ``v_fade`` (linear in the motor speed) and the
state-of-charge limit — and the friction brakes take the rest, so the total
equals the request (Ehsani §14.3, series braking with optimal energy
recovery). When the ABS acts on a wheel of the axle (its pressure factor
below 1), the axle's regeneration is released and the ABS modulates the
friction brakes alone.
"""

from __future__ import annotations

import math

from vdlab.jit import jit
from vdlab.model.state import FL, FR, RL, RR

__all__ = [
    "TOP_SPEED_BAND", "SOC_BAND", "ABS_ACTIVE", "EV_NOUT", "EV_MOTOR_TORQUE", "EV_MOTOR_SPEED", "EV_REGEN_TORQUE",
    "EV_MOTOR_POWER", "EV_MOTOR_LOSS", "EV_BATTERY_POWER", "EV_BATTERY_LOSS", "EV_BATTERY_CURRENT",
    "EV_SOC_RATE", "ED_N", "motor_torque_limit", "motor_electric_power", "motor_power_limit_torque",
    "battery_voltage", "battery_current", "regen_torque_limit", "blend_regen", "electric_driveline",
]

TOP_SPEED_BAND = 0.02  # the motor torque fades to zero over this fraction of its largest speed [-]
SOC_BAND = 0.01  # discharge fades over the last 1 % of charge, charge over 1 % below its limit [-]
ABS_ACTIVE = 0.999  # an ABS pressure factor below this releases the axle's regeneration [-]
_NO_LIMIT = 1e12  # a torque limit that does not bind [N m]

# layout of the packed electric-drive block (pack.py's ``electric_drive`` entry, ED_N floats)
ED_FRONT_SHARE = 0  # torque share of the front motor: 1 front drive, 0 rear drive, s dual [-]
ED_PEAK_TORQUE = 1  # peak torque of the drive at the motor shafts [N m]
ED_PEAK_POWER = 2  # peak power of the drive [W]
ED_MAX_SPEED = 3  # largest motor speed [rad/s]
ED_RATIO = 4  # reduction ratio i [-]
ED_GEAR_EFFICIENCY = 5  # reduction efficiency η_g [-]
ED_LOSS_MODEL = 6  # 0 constant efficiency, 1 loss model
ED_EFFICIENCY = 7  # constant motor efficiency η_m [-]
ED_COPPER = 8  # copper-loss coefficient of the drive k_c [W/(N m)²]
ED_IRON = 9  # iron-loss coefficient k_i [W s/rad]
ED_WINDAGE = 10  # windage-loss coefficient k_w [W s³/rad³]
ED_ENERGY = 11  # battery energy content E [J]
ED_VOLTAGE_EMPTY = 12  # open-circuit voltage at SOC 0 [V]
ED_VOLTAGE_FULL = 13  # open-circuit voltage at SOC 1 [V]
ED_RESISTANCE = 14  # internal resistance [Ω]
ED_MAX_DISCHARGE = 15  # terminal discharge limit [W]
ED_MAX_CHARGE = 16  # terminal charge limit [W]
ED_FADE_SPEED = 17  # motor speed below which regeneration fades out [rad/s]
ED_REGEN_MAX_SOC = 18  # state of charge above which there is no regeneration [-]
ED_INITIAL_SOC = 19  # state of charge at the start [-]
ED_N = 20

# layout of the electric-drive output block (front motor, rear motor for the per-motor entries)
EV_MOTOR_TORQUE = 0  # motor shaft torque, front and rear [N m] (2)
EV_MOTOR_SPEED = 2  # motor speed, front and rear [rad/s] (2)
EV_REGEN_TORQUE = 4  # braking torque the motor takes at the wheels of its axle, front and rear [N m] (2)
EV_MOTOR_POWER = 6  # electrical power of all motors [W] (negative regenerating)
EV_MOTOR_LOSS = 7  # losses of all motors [W]
EV_BATTERY_POWER = 8  # battery terminal power [W] (positive discharging)
EV_BATTERY_LOSS = 9  # Joule loss in the battery's internal resistance [W]
EV_BATTERY_CURRENT = 10  # battery current [A] (positive discharging)
EV_SOC_RATE = 11  # dSOC/dt [1/s]
EV_NOUT = 12


@jit
def _smoothstep(x):
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


@jit
def motor_torque_limit(omega, peak_torque, peak_power, max_speed):
    """Largest torque magnitude of the motor at speed ``omega`` [rad/s] [N m]: ``min(T_max, P_max/|ω|)``
    (constant torque to the base speed, constant power above; Ehsani §4.1), faded to zero at ``max_speed``."""
    w = abs(omega)
    t = peak_torque if w * peak_torque <= peak_power else peak_power / w
    return t * _smoothstep((max_speed - w) / (TOP_SPEED_BAND * max_speed))


@jit
def motor_electric_power(torque, omega, loss_model, efficiency, k_copper, k_iron, k_windage):
    """Electrical power [W] of a motor giving ``torque`` [N m] at ``omega`` [rad/s] and its loss [W] as
    ``(P_e, P_loss)``; ``loss_model`` 0: constant efficiency, 1: loss model (Larminie & Lowry §7.2)."""
    mech = torque * omega
    if loss_model < 0.5:
        if mech >= 0.0:
            pe = mech / efficiency  # motoring: P_e = T ω / η
        else:
            pe = mech * efficiency  # generating: P_e = η T ω
        return pe, pe - mech
    w = abs(omega)
    loss = k_copper * torque * torque + k_iron * w + k_windage * w * w * w  # copper + iron + windage
    return mech + loss, loss


@jit
def motor_power_limit_torque(power_limit, omega, generating, loss_model, efficiency, k_copper, k_iron,
                             k_windage):
    """Largest torque magnitude [N m] at ``omega`` [rad/s] whose electrical power stays within
    ``power_limit`` [W] (≥ 0): drawn when motoring, fed back when ``generating``.

    Constant efficiency: ``|T| ≤ η P / |ω|`` motoring, ``P / (η |ω|)`` generating. Loss model: the root of
    ``k_c T² ± |ω| T + P_0 = ±P`` nearest zero (``P_0`` the speed losses); when generating cannot feed back
    ``P`` at all, the torque of the largest feedback ``|ω| / (2 k_c)``.
    """
    w = abs(omega)
    if loss_model < 0.5:
        if generating:
            return power_limit / (efficiency * w) if w * _NO_LIMIT * efficiency > power_limit else _NO_LIMIT
        return efficiency * power_limit / w if w * _NO_LIMIT > efficiency * power_limit else _NO_LIMIT
    p0 = k_iron * w + k_windage * w * w * w
    if generating:
        disc = w * w - 4.0 * k_copper * (p0 + power_limit)
        if disc <= 0.0:
            return 0.5 * w / k_copper
        return (w - math.sqrt(disc)) / (2.0 * k_copper)
    if power_limit <= p0:
        return 0.0
    return (-w + math.sqrt(w * w + 4.0 * k_copper * (power_limit - p0))) / (2.0 * k_copper)


@jit
def battery_voltage(soc, voltage_empty, voltage_full):
    """Open-circuit voltage [V], linear in the state of charge between its empty and full values."""
    s = min(max(soc, 0.0), 1.0)
    return voltage_empty + s * (voltage_full - voltage_empty)


@jit
def battery_current(power, voltage, resistance):
    """Current [A] of a battery with open-circuit ``voltage`` [V] and internal ``resistance`` [Ω] at terminal
    ``power`` [W] (positive discharging): the smaller root of R I² − V I + P = 0 (Larminie & Lowry §2.2),
    at most the matched-load current V / (2 R)."""
    if resistance <= 0.0:
        return power / voltage
    disc = voltage * voltage - 4.0 * resistance * power
    return (voltage - math.sqrt(max(disc, 0.0))) / (2.0 * resistance)


@jit
def _motor_coefficients(share, k_copper, k_iron, k_windage):
    # a motor with the share s of the drive: k_c / s, s k_i, s k_w (the drive's losses add up)
    return k_copper / share, share * k_iron, share * k_windage


@jit
def regen_torque_limit(motor_speed, share, soc, E):
    """Largest braking torque [N m] at the wheels of an axle whose motor (torque share ``share``) turns at
    ``motor_speed`` [rad/s], with the state of charge ``soc``; ``E`` the packed electric-drive block
    (:data:`vdlab.model.pack` ``P_ELECTRIC_DRIVE``, the ``ED_*`` layout)."""
    if share <= 0.0:
        return 0.0
    kc, ki, kw = _motor_coefficients(share, E[ED_COPPER], E[ED_IRON], E[ED_WINDAGE])
    t = share * motor_torque_limit(motor_speed, E[ED_PEAK_TORQUE], E[ED_PEAK_POWER], E[ED_MAX_SPEED])
    charge = share * E[ED_MAX_CHARGE] * _smoothstep((E[ED_REGEN_MAX_SOC] - soc) / SOC_BAND)
    if charge <= 0.0:  # a full battery: no regeneration (the motor would only brake against its own losses)
        return 0.0
    t = min(t, motor_power_limit_torque(charge, motor_speed, True, E[ED_LOSS_MODEL], E[ED_EFFICIENCY], kc, ki,
                                        kw))
    fade = min(abs(motor_speed) / E[ED_FADE_SPEED], 1.0)  # linear fade-out at low speed
    return t * fade * E[ED_RATIO] / E[ED_GEAR_EFFICIENCY]  # at the wheels: T_w = i T_m / η_g


@jit
def blend_regen(wheel_speeds, soc, E, absf, bcap, regen):
    """Series blending: each driven axle's motor takes the pedal's friction request ``bcap`` [N m] (FL, FR,
    RL, RR, updated in place to the friction brakes' share) up to its regeneration limit; ``regen`` (2)
    receives the wheel-side braking torque of the front and rear motors. No regeneration on an axle whose
    ABS acts (a pressure factor of ``absf`` below ``ABS_ACTIVE``)."""
    for a in range(2):
        left, right = (FL, FR) if a == 0 else (RL, RR)
        share = E[ED_FRONT_SHARE] if a == 0 else 1.0 - E[ED_FRONT_SHARE]
        regen[a] = 0.0
        request = bcap[left] + bcap[right]
        if share <= 0.0 or request <= 0.0 or absf[left] < ABS_ACTIVE or absf[right] < ABS_ACTIVE:
            continue
        w_m = E[ED_RATIO] * 0.5 * (wheel_speeds[left] + wheel_speeds[right])
        r = min(request, regen_torque_limit(w_m, share, soc, E))
        regen[a] = r
        bcap[left] -= r * bcap[left] / request  # the friction brakes keep the rest, in the request's ratio
        bcap[right] -= r * bcap[right] / request


@jit
def electric_driveline(wheel_speeds, throttle, gear, soc, E, regen, out):
    """Motors, reduction and battery: the motor torques, the wheel-side axle torques (front, rear) into
    ``out[EV_*]`` and the axle torques returned as ``(front, rear)`` [N m].

    ``throttle`` [0..1] commands the fraction of the available torque in the direction of ``gear`` (> 0
    forward, < 0 reverse, 0 none); ``regen`` (2) the wheel-side braking torques of :func:`blend_regen`,
    applied against each motor's rotation.
    """
    direction = 1.0 if gear > 0.5 else (-1.0 if gear < -0.5 else 0.0)
    theta = min(max(throttle, 0.0), 1.0)
    ratio, eta_g = E[ED_RATIO], E[ED_GEAR_EFFICIENCY]
    discharge = E[ED_MAX_DISCHARGE] * _smoothstep(soc / SOC_BAND)
    charge = E[ED_MAX_CHARGE] * _smoothstep((E[ED_REGEN_MAX_SOC] - soc) / SOC_BAND)
    p_total, loss_total = 0.0, 0.0
    t_front, t_rear = 0.0, 0.0
    for a in range(2):
        left, right = (FL, FR) if a == 0 else (RL, RR)
        share = E[ED_FRONT_SHARE] if a == 0 else 1.0 - E[ED_FRONT_SHARE]
        w_m = ratio * 0.5 * (wheel_speeds[left] + wheel_speeds[right])
        out[EV_MOTOR_SPEED + a] = w_m
        out[EV_MOTOR_TORQUE + a] = 0.0
        out[EV_REGEN_TORQUE + a] = regen[a]
        if share <= 0.0:
            continue
        kc, ki, kw = _motor_coefficients(share, E[ED_COPPER], E[ED_IRON], E[ED_WINDAGE])
        t_lim = share * motor_torque_limit(w_m, E[ED_PEAK_TORQUE], E[ED_PEAK_POWER], E[ED_MAX_SPEED])
        t_m = direction * theta * t_lim
        if w_m > 0.0:  # regeneration against the rotation: T_m = -η_g T_w / i
            t_m -= regen[a] * eta_g / ratio
        elif w_m < 0.0:
            t_m += regen[a] * eta_g / ratio
        t_m = min(max(t_m, -t_lim), t_lim)
        generating = t_m * w_m < 0.0
        cap = motor_power_limit_torque(share * (charge if generating else discharge), w_m, generating,
                                       E[ED_LOSS_MODEL], E[ED_EFFICIENCY], kc, ki, kw)
        t_m = min(max(t_m, -cap), cap)
        pe, loss = motor_electric_power(t_m, w_m, E[ED_LOSS_MODEL], E[ED_EFFICIENCY], kc, ki, kw)
        p_total += pe
        loss_total += loss
        out[EV_MOTOR_TORQUE + a] = t_m
        t_axle = ratio * t_m * (1.0 / eta_g if t_m * w_m < 0.0 else eta_g)
        if a == 0:
            t_front = t_axle
        else:
            t_rear = t_axle
    v = battery_voltage(soc, E[ED_VOLTAGE_EMPTY], E[ED_VOLTAGE_FULL])
    current = battery_current(p_total, v, E[ED_RESISTANCE])
    out[EV_MOTOR_POWER] = p_total
    out[EV_MOTOR_LOSS] = loss_total
    out[EV_BATTERY_POWER] = p_total
    out[EV_BATTERY_LOSS] = E[ED_RESISTANCE] * current * current
    out[EV_BATTERY_CURRENT] = current
    out[EV_SOC_RATE] = -v * current / E[ED_ENERGY]  # chemical power V I out of the energy content E
    return t_front, t_rear


# ---- packing (Python) ------------------------------------------------------------------------------
def motor_shares(ed) -> tuple[float, float]:
    """Torque shares of the front and rear motors of an ``ElectricDrive`` section."""
    if ed.layout == "front":
        return 1.0, 0.0
    if ed.layout == "rear":
        return 0.0, 1.0
    return ed.front_power_share, 1.0 - ed.front_power_share


def pack_electric_drive(ed, wheel_radius: float):
    """The ``ElectricDrive`` section as the kernels' block of ``ED_N`` floats (ED_* layout);
    ``wheel_radius`` [m] turns the regeneration fade-out speed into a motor speed."""
    import numpy as np

    out = np.zeros(ED_N)
    out[ED_FRONT_SHARE] = motor_shares(ed)[0]
    out[ED_PEAK_TORQUE] = ed.peak_torque
    out[ED_PEAK_POWER] = ed.peak_power
    out[ED_MAX_SPEED] = ed.max_speed
    out[ED_RATIO] = ed.reduction_ratio
    out[ED_GEAR_EFFICIENCY] = ed.reduction_efficiency
    out[ED_LOSS_MODEL] = 1.0 if ed.efficiency_model == "losses" else 0.0
    out[ED_EFFICIENCY] = ed.motor_efficiency
    out[ED_COPPER] = ed.copper_loss_coefficient
    out[ED_IRON] = ed.iron_loss_coefficient
    out[ED_WINDAGE] = ed.windage_loss_coefficient
    out[ED_ENERGY] = ed.battery_energy
    out[ED_VOLTAGE_EMPTY] = ed.open_circuit_voltage_empty
    out[ED_VOLTAGE_FULL] = ed.open_circuit_voltage_full
    out[ED_RESISTANCE] = ed.internal_resistance
    out[ED_MAX_DISCHARGE] = ed.max_discharge_power
    out[ED_MAX_CHARGE] = ed.max_charge_power
    out[ED_FADE_SPEED] = ed.regen_fade_speed * ed.reduction_ratio / wheel_radius  # ω_m = v i / R
    out[ED_REGEN_MAX_SOC] = ed.regen_max_state_of_charge
    out[ED_INITIAL_SOC] = ed.initial_state_of_charge
    return out


def pack_envelope_curve(ed):
    """The drive's torque envelope in the packed form of an engine's full-load curve
    (:func:`vdlab.model.powertrain.pack_full_load_curve`: n, knots, torques, slopes), from standstill to
    the largest motor speed: the closed-loop driver's speed feedforward reads it at the motor speed. Knots
    at standstill, at the base speed and geometrically spaced above it, with the exact slopes of
    ``P_max / ω`` (the Hermite cubics then follow the hyperbola within 0.1 %)."""
    import numpy as np

    from vdlab.model.powertrain import ENGINE_CURVE_SIZE
    from vdlab.params.derived import CURVE_MAX_POINTS

    base = ed.peak_power / ed.peak_torque
    top = ed.max_speed * (1.0 - TOP_SPEED_BAND)
    w = np.concatenate([[0.0], np.geomspace(base, top, CURVE_MAX_POINTS - 1)])
    t = np.minimum(ed.peak_torque, ed.peak_power / np.maximum(w, 1e-9))
    slope = np.where(w <= base, 0.0, -ed.peak_power / np.maximum(w, 1e-9) ** 2)
    slope[1] = 0.0  # the knee: the constant-torque side's slope (monotone, never above T_max)
    m = CURVE_MAX_POINTS
    out = np.zeros(ENGINE_CURVE_SIZE)
    out[0] = m
    out[1:1 + m] = w
    out[1 + m:1 + 2 * m] = t
    out[1 + 2 * m:1 + 3 * m] = slope
    return out
