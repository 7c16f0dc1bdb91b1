"""Tracking driver for the limit: the curvature ahead as feed-forward, the error at the car as feedback.

The single-point preview law (:mod:`vdlab.driver.steering`) ties its
anticipation and its feedback gains to one preview distance L; on a line
planned to within a few centimetres of the gates (:mod:`vdlab.driver.corridor`)
it cuts the entry of a bend (it steers towards the preview point) and lags the
reversal. This law separates the two, as the preview-tracking models do
(MacAdam 1981, IEEE SMC-11, §II: the previewed path drives a feed-forward,
the predicted error a correction; Sharp, Casanova & Symonds 2000, VSD 33,
§3: path headings and offsets at several preview points with their own
gains):

*Feed-forward (two preview points).* The mean curvature of the path over a
window ahead, from the path headings at its ends,

.. math::

    \\bar\\kappa = \\frac{\\psi_1(s + v(T_a + T_w/2)) - \\psi_1(s + v(T_a - T_w/2))}{v\\,T_w}

with T_a the lead that covers the driver's and the vehicle's lag (steering to
lateral acceleration) and T_w the window (design choices).

*Feedback at the car.* The lateral deviation y and the course error
Δν = ν − ψ1(s) obey ẏ = v Δν and ÿ = v² (κ − κ_path) (κ the curvature of the
car's path). Asking for

.. math::

    \\kappa_{req} = \\bar\\kappa - \\frac{2\\zeta\\omega\\,v\\,\\Delta\\nu + \\omega^2\\,y}{v^2}

gives the error dynamics ÿ + 2ζω ẏ + ω² y = 0 (ω = 1/T_p with the preview
time T_p, ζ = :data:`TRACKING_DAMPING`). The gains on y and Δν, i_s l_eff ω²/v²
and i_s l_eff 2ζω/v, fall with speed.

*Steering.* The steady-state steer of the linear single-track model for that
curvature, δ = i_s (l + K_us v²) κ_req (Wong, *Theory of Ground Vehicles*,
§5.1), through the driver's first-order lag τ dδ/dt + δ = δ_target, with the
friction limits of :mod:`vdlab.driver.limits` on κ_req and on the front slip.

*Practice.* A steering-wheel angle learned over practice runs of the same
course (:mod:`vdlab.driver.practice`), a table over the path's arc length,
is added to the steady-state steer at the foot point.

How the run loop calls it (in place of ``steering_rate`` when T_a > 0)::

    rate = tracking_steering_rate(delta, course, path_heading, ds, s_here, y_dev, u, v_y, r,
                                  lead_time, window_time, preview_time, tau, steering_ratio, l_eff,
                                  lateral_limit, slip_limit, cg_to_front, heading_at(learned, ds, s_here))
"""

from __future__ import annotations

from vdlab.driver.limits import MIN_LIMIT_SPEED, curvature_window, slip_window
from vdlab.driver.path import wrap_angle
from vdlab.jit import jit

__all__ = ["heading_at", "window_curvature", "tracking_curvature", "tracking_steering_rate",
           "TRACKING_DAMPING"]

TRACKING_DAMPING = 0.7  # ζ of the error dynamics: well damped, ~5 % overshoot (design choice)


@jit
def heading_at(path_heading, ds, s):
    """Path heading ψ1 [rad] at arc length ``s`` [m] (linear in s, held at the ends) of a table of spacing ds [m]."""
    n = path_heading.shape[0]
    f = min(max(s / ds, 0.0), n - 1.0)
    j = min(int(f), n - 2)
    w = f - j
    return path_heading[j] + w * (path_heading[j + 1] - path_heading[j])


@jit
def window_curvature(path_heading, ds, s_from, s_to):
    """Mean curvature [1/m] of the path between ``s_from`` and ``s_to`` [m]: (ψ1(s_to) − ψ1(s_from)) / (s_to − s_from)."""
    return (heading_at(path_heading, ds, s_to) - heading_at(path_heading, ds, s_from)) / (s_to - s_from)


@jit
def tracking_curvature(kappa_ahead, course_error, y_dev, speed, omega, zeta):
    """κ_req [1/m] giving ÿ + 2ζω ẏ + ω² y = 0 (ẏ = v Δν, ÿ = v² (κ − κ_path)) about the feed-forward κ̄."""
    return kappa_ahead - (2.0 * zeta * omega * speed * course_error + omega * omega * y_dev) / (speed * speed)


@jit
def tracking_steering_rate(delta, course, path_heading, ds, s_here, y_dev, speed, lateral_velocity, yaw_rate,
                           lead_time, window_time, preview_time, tau, steering_ratio, effective_wheelbase,
                           lateral_limit, slip_limit, cg_to_front, feedforward=0.0):
    """dδ/dt [rad/s] of the tracking driver (module docstring).

    Parameters
    ----------
    delta : float
        Steering-wheel angle δ [rad], + left.
    course : float
        The car's heading compared with the path's: course ν = ψ + β or yaw ψ [rad].
    path_heading : 1-D float64 array
        ψ1 of the path table [rad]; ``ds`` its spacing [m].
    s_here, y_dev : float
        Foot point s [m] and lateral deviation y [m] (+ left of the path).
    speed, lateral_velocity, yaw_rate : float
        u [m/s] (> 0), v_y [m/s], r [rad/s].
    lead_time, window_time, preview_time, tau : float
        T_a, T_w, T_p (ω = 1/T_p) and the lag τ [s], all > 0.
    steering_ratio, effective_wheelbase : float
        i_s [-] and l_eff = l + K_us v² [m].
    lateral_limit, slip_limit, cg_to_front : float
        a_lim [m/s²] and α_peak [rad] (≤ 0: off), l_f [m].
    feedforward : float
        A learned steering-wheel angle [rad] added to the steady-state steer before the slip limit (the
        practice table of :mod:`vdlab.driver.practice` at the foot point; 0: none).
    """
    v = max(speed, MIN_LIMIT_SPEED)
    lead = v * lead_time
    half = 0.5 * v * window_time
    kappa_ahead = window_curvature(path_heading, ds, s_here + lead - half, s_here + lead + half)
    course_error = wrap_angle(course - heading_at(path_heading, ds, s_here))
    kappa = tracking_curvature(kappa_ahead, course_error, y_dev, v, 1.0 / preview_time, TRACKING_DAMPING)
    if lateral_limit > 0.0 and speed > MIN_LIMIT_SPEED:
        k_max = curvature_window(speed, lateral_limit)  # |κ_req| ≤ a_lim / v²
        kappa = min(max(kappa, -k_max), k_max)
    target = steering_ratio * effective_wheelbase * kappa + feedforward  # steady-state steer δ = i_s l_eff κ
    if slip_limit > 0.0 and speed > MIN_LIMIT_SPEED:
        lo, hi = slip_window(speed, lateral_velocity, yaw_rate, slip_limit, steering_ratio, cg_to_front)
        target = min(max(target, lo), hi)
    return (target - delta) / tau
