"""Electronic stability control (ESC): yaw-rate control by braking single wheels, engine torque reduction.

The controller of van Zanten's *Vehicle Dynamics Control* (Bosch VDC/ESP: A. van Zanten, R. Erhardt,
G. Pfaff, SAE 950759, 1995; A. van Zanten, "Bosch ESP systems: 5 years of experience", SAE
2000-01-1633) and of the Bosch *Automotive Handbook* (Electronic stability program), in the form
Rajamani gives it (*Vehicle Dynamics and Control*, 2nd ed., ch. 8, yaw control by differential
braking). It is a sampled controller: ``esc_update`` runs once per control cycle
(``brakes.esc_cycle_time``, 10-20 ms in production units) on its own clock whatever the integration
step, as the ABS does (:mod:`vdlab.model.brakes`); between cycles its requests are held and the
wheel pressures follow them through the actuator's first-order lag.

Reference yaw rate
------------------
The steady-state yaw rate of the linear single-track model (Gillespie, *Fundamentals of Vehicle
Dynamics*, ch. 6) at the speed v and the road-wheel angle δ = δ_H / i_s the steering-wheel sensor
gives, limited by what the road can carry in a steady turn, |r| ≤ μ g / v (Rajamani ch. 8):

.. math::

    r_{ss} = \\frac{v\\,\\delta}{L + U v^2},\\qquad r_{ref} = \\mathrm{sat}(r_{ss}, \\mu g / v)

``U`` is the vehicle's own understeer gradient (its linear single-track model) unless the file
calibrates another; ``r_ref`` passes a first-order lag of ``esc_reference_time``, the car's own yaw
response time, so that a normal transient does not read as an error.

Yaw-rate error and dead band
----------------------------
``e = r - r_ref``. The controller acts only on the part of ``e`` beyond a dead band that grows with
speed, ``e_0 + k_v v`` (a threshold that follows the sensor tolerances and the reference's
uncertainty, which grow with speed: van Zanten 1995), so that a car in its linear range is left
alone: ``e_x = e - sat(e, e_db)``.

Sideslip estimate
-----------------
The kinematic sideslip rate from the lateral acceleration and the yaw rate,
``dβ/dt = a_y / v - r`` (from ``a_y = v (dβ/dt + r)`` of plane motion), integrated over the cycles
with a leak of ESC_SIDESLIP_LEAK_TIME that bounds the drift of an integrated signal (production
estimators blend it with a model estimate: van Zanten 2000). Beyond ``β_max`` it adds a stabilising
moment whatever the yaw rate: ``β_x = β - sat(β, β_max)``.

Yaw moment and its distribution
-------------------------------
A PD law on the error beyond the dead band plus the sideslip term (gains per yaw inertia in the
file, ``Iz k`` here):

.. math::

    M_z = -K_p e_x - K_d \\dot e_x + K_\\beta \\beta_x

(``ė_x`` the difference over one cycle). A brake force ``F`` on one side of a track ``t`` yaws the
car by ``∓ F t / 2``: a negative moment brakes a right wheel, a positive one a left wheel. A moment
that slows the yaw (``M_z r < 0``: oversteer) brakes the *outer front* wheel, which also takes side
force from the front axle; one that speeds it up (understeer) brakes the *inner rear* wheel (Bosch
handbook, ESP interventions; Rajamani ch. 8). The wheel's pressure ratio (of the full-pedal
pressure) is ``|M_z| r_e / (t/2) / C_max`` with ``C_max`` its brake torque at full pedal, at most
``esc_max_pressure``; the steer angle's effect on the lever arm is neglected.

Engine torque reduction
-----------------------
While the yaw-rate error is beyond its dead band the throttle is scaled by ``1 - ρ`` with
``ρ = min(1, |e_x| / esc_full_reduction_error)``, and cut (ρ = 1) while the sideslip is beyond
``β_max`` (the handbook's engine intervention, through the engine management).

Actuator
--------
Each of the five requests (four wheel pressures, the torque reduction) reaches the wheel through a
first-order lag of ``esc_actuator_time``, solved exactly over the cycle for the held request:
``p(t) = c + (p_0 - c) exp(-(t - t_0)/τ)`` (``esc_lagged``), so the pressure is continuous in time and
the run loop needs no extra state (a lag that has decayed below ESC_RELEASED is set to zero at the next
cycle). The wheel's brake capacity is then
``f max(p_driver, p_esc) C_max`` (``brakes.with_pressure_request``): the return pump builds pressure
in that wheel's circuit where the driver's is lower, and the ABS valve (``f``) still modulates it.

State
-----
One float64 block of ESC_N slots (``ESC_*`` below; all zero at the start of a run) that the run loop
keeps in its run data and copies to the rhs's scratch; ``esc_update`` is the only kernel that changes
it.
"""

from __future__ import annotations

import math

from vdlab.jit import jit
from vdlab.model.state import FL, FR, N_WHEELS, RL, RR

__all__ = ["ESC_REFERENCE", "ESC_ERROR", "ESC_SIDESLIP", "ESC_ACTIVE", "ESC_EXCESS", "ESC_T0", "ESC_STARTED",
           "ESC_COMMAND", "ESC_START", "ESC_REDUCTION", "ESC_N", "ESC_SIDESLIP_LEAK_TIME", "ESC_SPEED_FLOOR",
           "ESC_RELEASED",
           "esc_reference_yaw_rate", "esc_dead_band", "esc_excess", "esc_yaw_moment", "esc_wheel_pressures",
           "esc_torque_reduction", "esc_lagged", "start_cycle", "release_lags", "esc_update"]

# the ESC's state block
ESC_REFERENCE = 0  # reference yaw rate after its lag [rad/s]
ESC_ERROR = 1  # yaw-rate error r - r_ref [rad/s]
ESC_SIDESLIP = 2  # sideslip estimate [rad]
ESC_ACTIVE = 3  # 1 while the controller requests a pressure or a torque reduction
ESC_EXCESS = 4  # yaw-rate error beyond the dead band at the last cycle [rad/s] (for its rate)
ESC_T0 = 5  # time of the last cycle [s]
ESC_STARTED = 6  # 1 after the first cycle (the reference lag starts at the static reference)
ESC_COMMAND = 7  # requests held over the cycle: four wheel-pressure ratios, then the torque reduction (5)
ESC_START = ESC_COMMAND + 5  # the lagged values at the last cycle (5)
ESC_REDUCTION = 4  # the torque reduction's place among the five requests
ESC_N = ESC_START + 5

ESC_SIDESLIP_LEAK_TIME = 2.0  # s: leak of the integrated sideslip rate (bounds the drift of an integral)
ESC_SPEED_FLOOR = 0.5  # m/s: speed below which the reference takes this speed (no division by zero)
# a request that has decayed below this (a ratio of the full-pedal pressure, 0.02 bar of 200) is set to 0 at
# the next cycle: a first-order lag never reaches 0 on its own, and a quiet ESC costs the rhs nothing
ESC_RELEASED = 1e-4


@jit
def _sat(x, limit):
    return min(max(x, -limit), limit)


@jit
def esc_reference_yaw_rate(steering_wheel_angle, steering_ratio, speed, wheelbase, understeer_gradient, friction,
                           gravity):
    """Reference yaw rate [rad/s]: the single-track steady state v δ / (L + U v²), δ = δ_H / i_s, limited to
    ± μ g / v (``speed`` v [m/s] taken as at least ESC_SPEED_FLOOR)."""
    v = max(abs(speed), ESC_SPEED_FLOOR)
    delta = steering_wheel_angle / steering_ratio
    r = v * delta / (wheelbase + understeer_gradient * v * v)  # Gillespie ch. 6, r/δ = V/(L + K V²)
    return _sat(r, friction * gravity / v)  # steady turn at the adhesion limit: a_y = v r ≤ μ g


@jit
def esc_dead_band(speed, dead_band, speed_gain):
    """Yaw-rate dead band [rad/s] at ``speed`` [m/s]: e_0 + k_v |v|."""
    return dead_band + speed_gain * abs(speed)


@jit
def esc_excess(value, band):
    """The part of ``value`` beyond ± ``band`` (0 inside it)."""
    return value - _sat(value, band)


@jit
def esc_yaw_moment(excess, previous_excess, cycle_time, sideslip_excess, yaw_gain, derivative_gain,
                   sideslip_gain):
    """Corrective yaw moment [N m]: -K_p e_x - K_d (e_x - e_x,prev)/T + K_β β_x; 0 when neither the
    yaw-rate error nor the sideslip is beyond its band."""
    if excess == 0.0 and sideslip_excess == 0.0:
        return 0.0
    return -yaw_gain * excess - derivative_gain * (excess - previous_excess) / cycle_time \
        + sideslip_gain * sideslip_excess


@jit
def esc_wheel_pressures(moment, yaw_rate, track_front, track_rear, radius, full_torque, max_pressure, out):
    """Brake-pressure ratios (of full pedal) of the four wheels that give the yaw moment ``moment`` [N m].

    Negative moments brake a right wheel, positive ones a left wheel; a moment against the yaw rate
    ``yaw_rate`` (oversteer) brakes that side's front wheel, the outer one; else (understeer) its rear
    wheel, the inner one. ``radius``: rolling radii [m] (4); ``full_torque``: each wheel's brake torque
    at full pedal [N m] (4); each ratio at most ``max_pressure``; ``out`` (4) written.
    """
    for j in range(N_WHEELS):
        out[j] = 0.0
    if moment == 0.0:
        return
    oversteer = moment * yaw_rate < 0.0
    if moment < 0.0:
        j = FR if oversteer else RR
    else:
        j = FL if oversteer else RL
    half_track = 0.5 * (track_front if oversteer else track_rear)
    torque = abs(moment) / half_track * radius[j]  # brake force |M| / (t/2) at the rolling radius
    out[j] = min(torque / full_torque[j], max_pressure)


@jit
def esc_torque_reduction(excess, sideslip_excess, full_reduction_error):
    """Engine torque reduction ρ (0..1, the throttle is scaled by 1 - ρ): |e_x| over the error of a full cut,
    1 while the sideslip is beyond its band."""
    if sideslip_excess != 0.0:
        return 1.0
    return min(1.0, abs(excess) / full_reduction_error)


@jit
def esc_lagged(start, command, elapsed, time_constant):
    """First-order lag solved over a held command: c + (p_0 - c) exp(-Δt/τ)."""
    return command + (start - command) * math.exp(-elapsed / time_constant)


@jit
def start_cycle(block, command, start, t0, t, actuator_time):
    """A sampled controller's new cycle at ``t`` [s]: the five lagged requests of ``block[start:+5]`` advanced to
    the values the actuators have now (the start of this cycle's lag towards ``block[command:+5]``), and the
    cycle's time into ``block[t0]``."""
    elapsed = t - block[t0]
    for k in range(5):
        block[start + k] = esc_lagged(block[start + k], block[command + k], elapsed, actuator_time)
    block[t0] = t


@jit
def release_lags(block, command, start):
    """A lag that has all but released (its request 0, its value below ESC_RELEASED) is released: the rhs then
    skips a controller that requests nothing."""
    for k in range(5):
        if block[command + k] == 0.0 and block[start + k] < ESC_RELEASED:
            block[start + k] = 0.0


@jit
def esc_update(esc, t, yaw_rate, ay, vx, steering_wheel_angle, radius, full_torque, enabled, cycle_time, min_speed,
               friction, understeer_gradient, reference_time, dead_band, dead_band_speed_gain, yaw_gain,
               derivative_gain, sideslip_threshold, sideslip_gain, actuator_time, max_pressure,
               full_reduction_error, steering_ratio, wheelbase, track_front, track_rear, gravity):
    """One ESC control cycle at time ``t`` [s]: update the state block ``esc`` (ESC_N) in place.

    Signals: ``yaw_rate`` r [rad/s], ``ay`` lateral acceleration [m/s²], ``vx`` longitudinal speed [m/s],
    ``steering_wheel_angle`` δ_H [rad], ``radius`` (4) rolling radii [m], ``full_torque`` (4) brake torque
    of each wheel at full pedal [N m]. Parameters as packed (gains already times the yaw inertia:
    ``yaw_gain`` [N m s/rad], ``derivative_gain`` [N m s²/rad], ``sideslip_gain`` [N m/rad]); ``enabled`` 1
    or 0. Returns True when the controller's activity changed (a new intervention or its end).
    """
    # the lagged values the wheels have now: the start of this cycle's lag
    start_cycle(esc, ESC_COMMAND, ESC_START, ESC_T0, t, actuator_time)
    was_active = esc[ESC_ACTIVE] > 0.5
    on = enabled > 0.5 and vx >= min_speed
    r_ss = esc_reference_yaw_rate(steering_wheel_angle, steering_ratio, vx, wheelbase, understeer_gradient,
                                  friction, gravity)
    if esc[ESC_STARTED] < 0.5 or reference_time <= 0.0:
        reference = r_ss  # a run that starts in a steady turn starts with its reference
    else:
        # first-order lag over one cycle, exact for a reference held over the cycle
        reference = r_ss + (esc[ESC_REFERENCE] - r_ss) * math.exp(-cycle_time / reference_time)
    esc[ESC_STARTED] = 1.0
    esc[ESC_REFERENCE] = reference
    error = yaw_rate - reference
    esc[ESC_ERROR] = error
    v = max(abs(vx), ESC_SPEED_FLOOR)
    leak = math.exp(-cycle_time / ESC_SIDESLIP_LEAK_TIME)
    # kinematic sideslip rate dβ/dt = a_y / v - r, integrated with a leak (van Zanten 2000)
    esc[ESC_SIDESLIP] = esc[ESC_SIDESLIP] * leak + cycle_time * (ay / v - yaw_rate) if on else 0.0
    excess = esc_excess(error, esc_dead_band(vx, dead_band, dead_band_speed_gain)) if on else 0.0
    beta_x = esc_excess(esc[ESC_SIDESLIP], sideslip_threshold) if on else 0.0
    moment = esc_yaw_moment(excess, esc[ESC_EXCESS], cycle_time, beta_x, yaw_gain, derivative_gain,
                            sideslip_gain)
    esc[ESC_EXCESS] = excess
    esc_wheel_pressures(moment, yaw_rate, track_front, track_rear, radius, full_torque, max_pressure,
                        esc[ESC_COMMAND:ESC_COMMAND + 4])
    reduction = esc_torque_reduction(excess, beta_x, full_reduction_error) if moment != 0.0 else 0.0
    esc[ESC_COMMAND + ESC_REDUCTION] = reduction
    release_lags(esc, ESC_COMMAND, ESC_START)  # the rhs then skips the ESC
    active = moment != 0.0
    esc[ESC_ACTIVE] = 1.0 if active else 0.0
    return active != was_active

