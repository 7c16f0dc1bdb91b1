"""The friction limit in the steering driver: a lateral-acceleration limit and a front-slip limit.

The preview driver (:mod:`vdlab.driver.steering`) asks, through its bracket,
for the path curvature ``κ_req = -[wrap(Ψ − Ψ1) + y/L] / L`` (with the derived
gain K_d = i_s l_eff/L the steering target is δ = i_s l_eff κ_req, the
steady-state steer for κ_req). A driver at the limit knows two things a linear
law does not (MacAdam 1981, IEEE SMC-11: the preview driver's internal model of
the vehicle must carry its limits; Sharp, Casanova & Symonds 2000, VSD 33 §6:
a driver model that is to drive at the limit has to respect the tire
saturation):

1. *Lateral-acceleration limit.* At speed v no curvature above a_lim/v² can be
   followed, a_y = v² κ ≤ μ g. The request is clipped,

   .. math::

       \\kappa_{req} \\leftarrow \\operatorname{clip}(\\kappa_{req}, -a_{lim}/v^2, a_{lim}/v^2)

   so that a large path error does not wind the steering up beyond the limit
   (the error is then corrected at the limit, not by over-steering).

2. *Front-slip limit.* Steering past the front tires' peak slip angle α_peak
   lowers their side force (the front axle ploughs; a driver feels the wheel go
   light as the self-aligning torque drops past the peak, Pacejka, *Tire and
   Vehicle Dynamics*, §1.2 and §3.2). With the single-track front slip angle
   α_f = δ/i_s − (v_y + l_f r)/u (Wong, *Theory of Ground Vehicles*, §5.2), the
   steering-wheel target is held inside

   .. math::

       i_s\\,\\frac{v_y + l_f r}{u} - i_s\\,\\alpha_{peak}
       \\;\\le\\; \\delta \\;\\le\\;
       i_s\\,\\frac{v_y + l_f r}{u} + i_s\\,\\alpha_{peak}

Either limit is off when its value is ≤ 0; with both off the law is exactly
:func:`vdlab.driver.steering.steering_rate`.

How the run loop calls it (in place of ``steering_rate`` when a limit is on)::

    rate = limited_steering_rate(delta, psi, psi1, y_dev, L, tau, K, u, v_y, r,
                                 lateral_limit, slip_limit, steering_ratio, cg_to_front)
"""

from __future__ import annotations

from vdlab.driver.path import wrap_angle
from vdlab.jit import jit

__all__ = ["limited_steering_rate", "curvature_window", "slip_window", "MIN_LIMIT_SPEED"]

MIN_LIMIT_SPEED = 1.0  # m/s: below it the limits are not applied (a_lim/v² and the slip angles diverge)


@jit
def curvature_window(speed, lateral_limit):
    """Largest curvature [1/m] the lateral-acceleration limit a_lim [m/s²] allows at ``speed`` [m/s]: a_lim / v²."""
    return lateral_limit / (speed * speed)  # a_y = v² κ ≤ a_lim


@jit
def slip_window(speed, lateral_velocity, yaw_rate, slip_limit, steering_ratio, cg_to_front):
    """(lowest, highest) steering-wheel angle [rad] that keeps the front slip angle within ±α_peak.

    Single-track front slip α_f = δ/i_s − (v_y + l_f r)/u (Wong §5.2): δ = i_s ((v_y + l_f r)/u ± α_peak).
    """
    centre = steering_ratio * (lateral_velocity + cg_to_front * yaw_rate) / speed
    half = steering_ratio * slip_limit
    return centre - half, centre + half


@jit
def limited_steering_rate(delta, psi, psi1, y_dev, preview, tau, gain, speed, lateral_velocity, yaw_rate,
                          lateral_limit, slip_limit, steering_ratio, cg_to_front):
    """dδ/dt [rad/s] of the preview driver with its requested curvature and its front slip limited.

    Parameters
    ----------
    delta, psi, psi1, y_dev, preview, tau, gain : float
        As :func:`vdlab.driver.steering.steering_rate` (δ [rad], Ψ [rad], Ψ1 [rad], y [m], L [m],
        τ [s], K_d [-]).
    speed, lateral_velocity, yaw_rate : float
        u [m/s], v_y [m/s] and r [rad/s] of the body (vehicle axes).
    lateral_limit : float
        a_lim [m/s²] (≤ 0: no lateral-acceleration limit).
    slip_limit : float
        α_peak [rad] of the front tires (≤ 0: no front-slip limit).
    steering_ratio, cg_to_front : float
        i_s [-] and l_f [m].
    """
    # the preview bracket wrap(Ψ - Ψ1) + y/L = -L κ_req (course's preview driver)
    bracket = wrap_angle(psi - psi1) + y_dev / preview
    if lateral_limit > 0.0 and speed > MIN_LIMIT_SPEED:
        b_max = preview * curvature_window(speed, lateral_limit)  # |κ_req| ≤ a_lim / v²
        bracket = min(max(bracket, -b_max), b_max)
    target = -gain * bracket
    if slip_limit > 0.0 and speed > MIN_LIMIT_SPEED:
        lo, hi = slip_window(speed, lateral_velocity, yaw_rate, slip_limit, steering_ratio, cg_to_front)
        target = min(max(target, lo), hi)
    return (target - delta) / tau
