"""Speed control of the closed-loop driver: accelerator and brake pedal.

At every step the driver estimates the tire force the vehicle needs to reach
its target (longitudinal equation of motion of the course's performance
unit; Wong, *Theory of Ground Vehicles*, §3.1 and §3.4):

.. math::

    F = m_{eq}\\,a_{req} + \\tfrac12\\rho C_x A_f v^2 + (f_0 + f_v v^2)\\,m g\\cos\\theta + m g\\sin\\theta,
    \\qquad a_{req} = \\frac{v_{target} - v}{T_{speed}} + a_{target}

``m_eq = λ m`` with λ the rotating-mass factor of the engaged gear
(:func:`vdlab.model.powertrain.rotating_mass_factor`), θ the road angle
(+ uphill). On a vehicle that obeys this equation the speed error decays as
``exp(−t/T_speed)``: a first-order response with time constant T_speed.

Accelerator: the engine torque needed, ``T_req = F R / (i η)`` (i = i_g i_0,
η the gear's efficiency; ``F R η / i`` in overrun, F < 0, as the powertrain
applies 1/η when the wheels drive the engine), is turned into a pedal position by inverting the
engine map at the current engine speed (the powertrain's interpolation
T = T_drag + θ (T_full − T_drag), course's engine model):

.. math::

    \\theta = \\mathrm{clip}\\Big(\\frac{T_{req} - T_{drag}(\\omega_e)}{T_{full}(\\omega_e) - T_{drag}(\\omega_e)}, 0, 1\\Big)

Brake: when F is below the force the closed throttle already gives
(``F_coast = i T_drag / (η R)``, engine overrun through the engaged gear,
0 in neutral or with the clutch open) by more than a dead band, the pedal is
``(F_coast − band − F) / F_brake_max`` with ``F_brake_max = (M_front +
M_rear)/R`` from the vehicle's maximum brake torques. Inside the band both
pedals are released, so throttle and brake are never on together.

The target is a table of speed against distance or time
(:class:`SpeedProfile`); the loop looks it up with :func:`profile_lookup`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.checks import check_array
from vdlab.errors import InputError, Problem
from vdlab.jit import jit
from vdlab.model.powertrain import full_load_torque

__all__ = ["SpeedProfile", "speed_profile", "profile_lookup", "engine_curves", "throttle_for_torque",
           "speed_control", "DEFAULT_SPEED_TIME"]

G = 9.81  # standard gravity [m/s²], as vdlab.params.derived.G
DEFAULT_SPEED_TIME = 2.0  # T_speed [s]: design choice, a calm driver (first-order time constant)


@dataclass(frozen=True)
class SpeedProfile:
    """Target speed [m/s] and feed-forward acceleration [m/s²] against ``axis`` ('distance' [m] or 'time' [s])."""

    axis: str
    at: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray

    @property
    def axis_code(self) -> float:
        """0.0 for distance, 1.0 for time (how the loop chooses its look-up variable)."""
        return 0.0 if self.axis == "distance" else 1.0


def speed_profile(at, speed, axis: str = "distance") -> SpeedProfile:
    """Target speed table; the feed-forward acceleration is the profile's own dv/dt.

    Along distance a = v dv/ds, along time a = dv/dt, per segment of the
    table (constant between points; the look-up interpolates linearly).
    A single value gives a constant target.
    """
    if axis not in ("distance", "time"):
        raise InputError([Problem("axis", f"got {axis!r}, expected 'distance' or 'time'", axis)])
    a = np.atleast_1d(check_array("at", at))
    v = np.atleast_1d(check_array("speed", speed, minimum=0.0))
    if a.shape != v.shape:
        raise InputError([Problem("speed", f"{v.size} speeds for {a.size} {axis} points", None)])
    if a.size == 1:
        a, v = np.array([a[0], a[0] + 1.0]), np.array([v[0], v[0]])
    if np.any(np.diff(a) <= 0):
        raise InputError([Problem("at", f"the {axis} points must be increasing", None)])
    slope = np.diff(v) / np.diff(a)
    vm = 0.5 * (v[1:] + v[:-1])
    seg = vm * slope if axis == "distance" else slope  # a = v dv/ds along distance, dv/dt along time
    acc = np.concatenate((seg, seg[-1:]))
    return SpeedProfile(axis, a, v, acc)


@jit
def profile_lookup(at, speed, acceleration, position):
    """(target speed [m/s], feed-forward acceleration [m/s²]) at ``position`` (distance or time).

    Speed interpolates linearly and holds its end values; the acceleration is
    that of the table segment containing ``position`` (0 beyond the ends).
    """
    n = at.shape[0]
    if position <= at[0]:
        return speed[0], 0.0
    if position >= at[n - 1]:
        return speed[n - 1], 0.0
    k = np.searchsorted(at, position) - 1
    w = (position - at[k]) / (at[k + 1] - at[k])
    return speed[k] + w * (speed[k + 1] - speed[k]), acceleration[k]


@jit
def engine_curves(engine_speed, full_curve, drag_line, curve_speed_min, curve_speed_max):
    """(T_full, T_drag) [N m] at ``engine_speed`` [rad/s], the powertrain's map without governor or limiter."""
    w = min(max(engine_speed, curve_speed_min), curve_speed_max)
    # full-load curve: the powertrain's packed curve (the table's monotone cubic interpolant)
    t_full = full_load_torque(full_curve, w)
    # drag (closed throttle) line
    t_drag = drag_line[0] + drag_line[1] * max(engine_speed, 0.0)
    return t_full, t_drag


@jit
def throttle_for_torque(torque_request, engine_speed, full_curve, drag_line, curve_speed_min, curve_speed_max):
    """Accelerator position [0..1] giving ``torque_request`` [N m] at ``engine_speed`` [rad/s]."""
    t_full, t_drag = engine_curves(engine_speed, full_curve, drag_line, curve_speed_min, curve_speed_max)
    # inverse of T = T_drag + θ (T_full - T_drag)
    theta = (torque_request - t_drag) / (t_full - t_drag)
    return min(max(theta, 0.0), 1.0)


@jit
def speed_control(speed, target_speed, target_acceleration, speed_time, mass, mass_factor, road_angle,
                  air_density, drag_coefficient, frontal_area, rolling_f0, rolling_fv, wheel_radius,
                  total_ratio, efficiency, drive_engaged, engine_speed, full_curve, drag_line, curve_speed_min,
                  curve_speed_max, brake_torque_max, dead_band):
    """Accelerator and brake pedal positions that drive the vehicle to its target.

    Parameters
    ----------
    speed : float
        Vehicle speed v [m/s] (forward).
    target_speed, target_acceleration : float
        v_target [m/s] and feed-forward a_target [m/s²] (from :func:`profile_lookup`).
    speed_time : float
        T_speed [s] > 0, the first-order time constant of the speed loop.
    mass : float
        Vehicle mass m [kg].
    mass_factor : float
        Rotating-mass factor λ of the engaged gear [-] (m_eq = λ m; 1 in neutral).
    road_angle : float
        θ [rad], + uphill.
    air_density, drag_coefficient, frontal_area : float
        ρ [kg/m³], C_x [-], A_f [m²].
    rolling_f0, rolling_fv : float
        f0 [-], fv [s²/m²] (f = f0 + fv v²).
    wheel_radius : float
        Rolling radius of the driven wheels R [m].
    total_ratio, efficiency : float
        i = i_g i_0 [-] (0 in neutral) and η [-] of the engaged gear.
    drive_engaged : float
        1.0 when a gear is engaged and no shift is in progress (the launch clutch may
        still slip: the request is then what the clutch passes), 0.0 otherwise (no throttle,
        no engine braking counted).
    engine_speed : float
        ω_e [rad/s].
    full_curve, drag_line : 1-D float64 arrays (ENGINE_CURVE_SIZE,), (2,)
        Engine map, as :func:`vdlab.model.powertrain.engine_torque` takes it.
    curve_speed_min, curve_speed_max : float
        Speed range of the full-load table [rad/s].
    brake_torque_max : float
        Sum of the front and rear axle brake torques at full pedal [N m].
    dead_band : float
        Force band [N] ≥ 0 between closed throttle and the start of braking.

    Returns
    -------
    throttle, brake : float
        Pedal positions [0..1]; at most one of them is non-zero.
    """
    v = speed
    a_req = (target_speed - v) / speed_time + target_acceleration  # first-order speed loop + feed-forward
    f_aero = 0.5 * air_density * drag_coefficient * frontal_area * v * abs(v)  # aerodynamic drag ½ρ Cx Af v²
    f_roll = (rolling_f0 + rolling_fv * v * v) * mass * G * np.cos(road_angle)  # rolling resistance f m g cosθ
    f_grade = mass * G * np.sin(road_angle)  # grade resistance m g sinθ
    force = mass_factor * mass * a_req + f_aero + f_roll + f_grade  # longitudinal equation of motion
    engaged = drive_engaged > 0.5 and abs(total_ratio) > 0.0
    f_coast = 0.0
    if engaged:
        t_full, t_drag = engine_curves(engine_speed, full_curve, drag_line, curve_speed_min, curve_speed_max)
        f_coast = total_ratio * t_drag / (efficiency * wheel_radius)  # engine overrun: wheels supply T i / η
        if force > f_coast:
            if force >= 0.0:
                t_req = force * wheel_radius / (total_ratio * efficiency)  # driving: wheel torque = i η T
            else:
                t_req = force * wheel_radius * efficiency / total_ratio  # overrun: wheel torque = i T / η
            theta = (t_req - t_drag) / (t_full - t_drag)  # inverse engine map
            return min(max(theta, 0.0), 1.0), 0.0
    f_brake_max = brake_torque_max / wheel_radius
    brake = (f_coast - dead_band - force) / f_brake_max
    return 0.0, min(max(brake, 0.0), 1.0)
