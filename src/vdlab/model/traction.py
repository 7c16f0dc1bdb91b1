"""Traction control (TCS, Bosch ASR): drive-slip control by engine torque reduction and by braking a single
spinning driven wheel.

The controller of the Bosch *Automotive Handbook* (traction control system ASR: the engine intervention
controls the mean speed of the driven wheels, the brake intervention their speed difference, which acts as
a differential lock on split friction) in the sampled PI form of Burckhardt (*Fahrwerktechnik:
Radschlupf-Regelsysteme*, 1993) and Rajamani (*Vehicle Dynamics and Control*, 2nd ed., ch. 7, slip
control). It is a sampled controller like the ABS and the ESC (:mod:`vdlab.model.esc`): ``tcs_update``
runs once per control cycle (``brakes.tcs_cycle_time``) whatever the integration step; between cycles its
requests are held and reach the wheels and the engine through a first-order lag.

Drive slip
----------
Of each driven wheel, from its spin speed ω, rolling radius R and the contact point's speed v along the
wheel (the wheel-speed sensor against the vehicle's speed):

.. math::

    \\lambda = d\\,\\frac{\\omega R - v}{\\max(|v|, v_{min})}

``d = -1`` in reverse and ``+1`` otherwise, so that spinning in the drive direction is positive;
``v_min`` (``tcs_min_speed``) refers the slip speed of a launch from rest to that speed. The controlled
slip of the engine loop is the largest of the driven axles' mean slips.

Engine intervention
-------------------
With the target ``λ*`` and the band ``Δλ``: once the controlled slip exceeds ``λ* + Δλ``, the torque
reduction ρ (the throttle is scaled by ``1 - ρ``, as the ESC's) follows the velocity-form PI law

.. math::

    \\rho_k = \\mathrm{clip}\\big(\\rho_{k-1} + K_p (e_k - e_{k-1}) + K_i T e_k,\\ 0, 1\\big),\\qquad
    e_k = \\lambda_k - \\lambda^*

(``T`` the cycle time) until it has come back to 0. Both interventions start only while the driver's
throttle is open: an idling car creeping in gear has no torque to reduce, and in a skid without throttle a
wheel turning faster than its contact point moves along it is no drive slip. The combined reduction of ESC
and TCS is the larger of the two.

Brake intervention
------------------
A driven wheel whose slip exceeds ``λ* + Δλ`` and its axle partner's by more than ``Δλ`` (one wheel
spinning: split friction) is braked with the pressure ratio (of the full-pedal pressure)
``p_k = clip(p_{k-1} + K_b T ((λ_k - λ_{o,k}) - Δλ), 0, p_max)`` (``λ_o`` the partner's slip) until it has
come back to 0: the brake controls the axle's slip difference, as the handbook's ASR does, so that on
equal friction it releases, and the brake torque on the spinning wheel lets an open differential pass as
much torque more to the gripping wheel. The wheel's
brake capacity is ``f max(p_driver, p_ESC, p_TCS) C_max`` (``brakes.with_pressure_request``: the hydraulic
unit builds the larger of the requests).

State
-----
One float64 block of TCS_N slots (``TCS_*``; all zero at the start of a run) that the run loop keeps in
its run data and copies to the rhs's scratch; ``tcs_update`` is the only kernel that changes it. A quiet
controller (no request, nothing left to release) costs the rhs nothing.
"""

from __future__ import annotations

from vdlab.jit import jit
from vdlab.model.esc import release_lags, start_cycle
from vdlab.model.state import FL, RL

__all__ = ["TCS_ACTIVE", "TCS_T0", "TCS_SLIP", "TCS_ERROR", "TCS_COMMAND", "TCS_START", "TCS_REDUCTION",
           "TCS_N", "drive_slip", "tcs_engine_reduction", "tcs_brake_pressure", "tcs_update"]

TCS_ACTIVE = 0  # 1 while the controller requests a pressure or a torque reduction
TCS_T0 = 1  # time of the last cycle [s]
TCS_SLIP = 2  # controlled slip: the largest driven axle's mean drive slip at the last cycle
TCS_ERROR = 3  # the engine loop's slip error at the last cycle (0 while it is idle)
TCS_COMMAND = 4  # requests held over the cycle: four wheel-pressure ratios, then the torque reduction (5)
TCS_START = TCS_COMMAND + 5  # the lagged values at the last cycle (5)
TCS_REDUCTION = 4  # the torque reduction's place among the five requests
TCS_N = TCS_START + 5


@jit
def drive_slip(omega, radius, speed, direction, min_speed):
    """Drive slip d (ω R - v) / max(|v|, v_min) of a wheel [-]: spin speed ``omega`` [rad/s], rolling radius
    ``radius`` [m], contact-point speed ``speed`` [m/s], ``direction`` +1 forward, -1 reverse."""
    return direction * (omega * radius - speed) / max(abs(speed), min_speed)


@jit
def tcs_engine_reduction(reduction, error, previous_error, band, p_gain, i_gain, cycle_time):
    """The engine loop's torque reduction after one cycle [0..1]: the velocity-form PI law on the slip error
    ``error`` (λ - λ*), started when the error exceeds ``band``, idle (0) once it is back at 0."""
    if reduction <= 0.0 and error <= band:
        return 0.0
    return min(max(reduction + p_gain * (error - previous_error) + i_gain * cycle_time * error, 0.0), 1.0)


@jit
def tcs_brake_pressure(pressure, error, partner_error, band, gain, cycle_time, max_pressure, driving):
    """A driven wheel's brake pressure ratio after one cycle: integral law on the slip difference to its axle
    partner beyond the band, ``(λ - λ_partner) - Δλ`` (errors ``error``, ``partner_error`` against the target),
    started while ``driving`` (the throttle open) when the wheel's error exceeds ``band`` and the partner's by
    ``band``; idle once back at 0."""
    difference = error - partner_error
    if pressure <= 0.0 and not (driving and error > band and difference > band):
        return 0.0
    return min(max(pressure + gain * cycle_time * (difference - band), 0.0), max_pressure)


@jit
def tcs_update(tcs, t, omega, radius, wheel_vx, gear, throttle, front_share, enabled, cycle_time, slip_target,
               slip_band, min_speed, engine_gain, engine_p_gain, brake_gain, max_pressure, actuator_time):
    """One TCS control cycle at time ``t`` [s]: update the state block ``tcs`` (TCS_N) in place.

    Signals: ``omega`` (4) wheel spin speeds [rad/s], ``radius`` (4) rolling radii [m], ``wheel_vx`` (4)
    contact-point speeds along the wheels [m/s], ``gear`` (-1 reverse), ``throttle`` the driver's (without
    it neither loop starts: there is no torque to reduce, e.g. an idling car creeping in gear, and a wheel
    that turns faster than its contact point moves along it in a skid is no drive slip),
    ``front_share`` s (driven axles: front
    if s > 0, rear if s < 1). Parameters as in the schema (``brakes.tcs_*``); ``enabled`` 1 or 0. Returns True
    when the controller's activity changed (a new intervention or its end).
    """
    start_cycle(tcs, TCS_COMMAND, TCS_START, TCS_T0, t, actuator_time)
    was_active = tcs[TCS_ACTIVE] > 0.5
    direction = -1.0 if gear < -0.5 else 1.0
    controlled = -1e300
    for a in (FL, RL):
        driven = front_share > 0.0 if a == FL else front_share < 1.0
        if not driven:
            tcs[TCS_COMMAND + a] = 0.0
            tcs[TCS_COMMAND + a + 1] = 0.0
            continue
        s_a = drive_slip(omega[a], radius[a], wheel_vx[a], direction, min_speed)
        s_b = drive_slip(omega[a + 1], radius[a + 1], wheel_vx[a + 1], direction, min_speed)
        controlled = max(controlled, 0.5 * (s_a + s_b))
        if enabled > 0.5:
            e_a, e_b = s_a - slip_target, s_b - slip_target
            tcs[TCS_COMMAND + a] = tcs_brake_pressure(tcs[TCS_COMMAND + a], e_a, e_b, slip_band, brake_gain,
                                                      cycle_time, max_pressure, throttle > 0.0)
            tcs[TCS_COMMAND + a + 1] = tcs_brake_pressure(tcs[TCS_COMMAND + a + 1], e_b, e_a, slip_band,
                                                          brake_gain, cycle_time, max_pressure, throttle > 0.0)
        else:
            tcs[TCS_COMMAND + a] = 0.0
            tcs[TCS_COMMAND + a + 1] = 0.0
    tcs[TCS_SLIP] = controlled
    error = controlled - slip_target
    k = TCS_COMMAND + TCS_REDUCTION
    if enabled > 0.5 and (throttle > 0.0 or tcs[k] > 0.0):
        tcs[k] = tcs_engine_reduction(tcs[k], error, tcs[TCS_ERROR], slip_band, engine_p_gain, engine_gain,
                                      cycle_time)
    else:
        tcs[k] = 0.0
    tcs[TCS_ERROR] = error if tcs[k] > 0.0 else 0.0
    release_lags(tcs, TCS_COMMAND, TCS_START)  # the rhs then skips the TCS
    active = False
    for j in range(5):
        active = active or tcs[TCS_COMMAND + j] > 0.0
    tcs[TCS_ACTIVE] = 1.0 if active else 0.0
    return active != was_active
