"""Predictive (preview-point) path-following driver: steering-wheel angle.

Model (the course's driver model; compare MacAdam's preview driver and the
single-point preview models in Guo & Guan, *Vehicle Dynamics Reference*):

.. math::

    \\tau\\,\\dot\\delta + \\delta = -K_d\\,\\Big[\\Psi - \\Psi_1 + \\frac{y}{L}\\Big]

with δ the steering-wheel angle [rad] (+ left turn, ISO 8855), τ the
driver's response delay [s], K_d the gain [-], Ψ the yaw angle [rad], Ψ1 the
path heading at the preview point [rad], y the lateral deviation [m] (+ when
the vehicle is **left** of the path, see :mod:`vdlab.driver.path`) and L the
preview distance [m].

Signs. A vehicle left of its path (y > 0) must steer right (δ < 0); a vehicle
heading more to the left than the path ahead (Ψ > Ψ1) must steer right. Both
terms enter the bracket with a + sign, so the minus sign in front of the
bracket (with K_d > 0) gives the correct corrections. Ψ − Ψ1 is wrapped to
[−π, π) so that a path heading that has wound past 2π does no harm.

Gain from a kinematic bicycle analysis
--------------------------------------
Kinematic bicycle with the reference at the rear axle, speed v, wheelbase l,
steering ratio i_s: ψ̇ = v δ / (i_s l) (road-wheel angle δ/i_s, small angles).

*Steady state on a circle of radius R.* On the path, Ψ = Ψ_path(s) and
Ψ1 = Ψ_path(s + L) = Ψ + L/R, so the bracket is −L/R + y/L. The circle needs
δ = i_s l / R (Ackermann). Then ``y = L²/R − i_s l L/(K_d R)``, and the
deviation vanishes for every R and v exactly when

.. math::

    K_d = \\frac{i_s\\,l}{L}

which is the default (:func:`steering_gain`). A gain c times this leaves
y = (1 − 1/c) L²/R.

*Stability on a straight path (Ψ1 = 0).* With ẏ = vΨ and k = v K_d/(i_s l) = v/L
the closed loop is τ s³ + s² + k s + k v/L = 0. For τ → 0 it is
ÿ + (v/L) ẏ + (v/L)² y = 0: natural frequency ω_n = v/L = 1/T_p (with
L = T_p v), damping ζ = 0.5. Routh–Hurwitz on the cubic gives stability iff
k·1 > τ k v/L, i.e. **τ < L / v**: the response delay must be shorter than the
preview time. The defaults (T_p = 1.0 s, τ = 0.15 s) keep a factor 6.

Preview distance grows with speed: ``L = max(L_min, T_p v)``
(:func:`preview_distance`).

With a CG reference point the vehicle's sideslip β at the CG shifts the
steady state by about ``β L`` (kinematically β = l_r/R); a real car's CG
sideslip shrinks and changes sign with speed, so this offset is small at test
speeds.

How the run loop calls it (once per integration stage; δ is a driver state)::

    L = preview_distance(v, preview_time, min_preview)
    psi1, y_dev, s_here, s_prev, hint = path_preview(px, py, ph, pk, ds, x, y, psi, L, hint)
    K = steering_gain(steering_ratio, wheelbase, L)
    rate = steering_rate(delta, psi, psi1, y_dev, L, tau, K)
    d_delta_dt = limit_steering_rate(delta, rate, max_angle, max_rate)

``hint`` is stored back once per step (not per stage).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vdlab.checks import check_positive
from vdlab.driver.path import wrap_angle
from vdlab.errors import InputError, Problem
from vdlab.jit import jit

__all__ = ["SteeringDriver", "steering_driver", "preview_distance", "steering_gain", "steering_rate",
           "limit_steering_rate"]

DEFAULT_PREVIEW_TIME = 1.0  # T_p [s]: design choice, a typical human preview of ~1 s
DEFAULT_MIN_PREVIEW = 5.0  # L_min [m]: keeps the loop stable at walking speed (τ < L/v)
DEFAULT_RESPONSE_DELAY = 0.15  # τ [s]: typical neuromuscular lag of an alert driver
DEFAULT_MAX_RATE = math.radians(1000.0)  # [rad/s]: fast human steering (ISO 7401 step: 200-500 °/s)


@dataclass(frozen=True)
class SteeringDriver:
    """Parameters of the path-following driver (SI).

    preview_time T_p [s], min_preview L_min [m], response_delay τ [s],
    steering_ratio i_s [-], wheelbase l [m], max_angle [rad], max_rate [rad/s].
    """

    preview_time: float
    min_preview: float
    response_delay: float
    steering_ratio: float
    wheelbase: float
    max_angle: float
    max_rate: float

    def check_speed(self, speed: float) -> None:
        """InputError if the loop would be unstable at ``speed`` [m/s] (τ ≥ L/v)."""
        v = check_positive("speed", speed)
        L = max(self.min_preview, self.preview_time * v)
        if self.response_delay >= L / v:
            raise InputError([Problem("driver.response_delay",
                                      f"τ = {self.response_delay} s is not below the preview time L/v = "
                                      f"{L / v:.3f} s at {v:.2f} m/s: the steering loop is unstable",
                                      self.response_delay)])


def steering_driver(vehicle=None, *, steering_ratio=None, wheelbase=None, max_angle=None,
                    preview_time=DEFAULT_PREVIEW_TIME, min_preview=DEFAULT_MIN_PREVIEW,
                    response_delay=DEFAULT_RESPONSE_DELAY, max_rate=DEFAULT_MAX_RATE) -> SteeringDriver:
    """Driver parameters from a vehicle (steering ratio, wheelbase, max wheel angle) or given values."""
    if vehicle is not None:
        d = vehicle.data
        steering_ratio = d.steering.ratio if steering_ratio is None else steering_ratio
        wheelbase = d.general.wheelbase if wheelbase is None else wheelbase
        max_angle = d.steering.max_steering_wheel_angle if max_angle is None else max_angle
    values = {"steering_ratio": steering_ratio, "wheelbase": wheelbase, "max_angle": max_angle,
              "preview_time": preview_time, "min_preview": min_preview, "response_delay": response_delay,
              "max_rate": max_rate}
    missing = [k for k, v in values.items() if v is None]
    if missing:
        raise InputError([Problem(k, "missing: give a vehicle or the value") for k in missing])
    checked = {k: check_positive(k, v) for k, v in values.items()}
    return SteeringDriver(**checked)


@jit
def preview_distance(speed, preview_time, min_distance):
    """Preview distance L = max(L_min, T_p |v|) [m] (speed [m/s], preview_time [s], min_distance [m])."""
    return max(min_distance, preview_time * abs(speed))


@jit
def steering_gain(steering_ratio, wheelbase, preview):
    """Gain K_d = i_s l / L [-]: zero steady-state deviation on any circle (kinematic bicycle)."""
    # steady state of the preview model on a circle: K_d L/R = i_s l/R (Ackermann steer)
    return steering_ratio * wheelbase / preview


@jit
def steering_rate(delta, psi, psi1, y_dev, preview, tau, gain):
    """dδ/dt of the preview driver [rad/s].

    Parameters
    ----------
    delta : float
        Current steering-wheel angle δ [rad], + left.
    psi : float
        Yaw angle Ψ [rad].
    psi1 : float
        Path heading at the preview point Ψ1 [rad].
    y_dev : float
        Lateral deviation y [m], + when the vehicle is left of the path.
    preview : float
        Preview distance L [m], > 0.
    tau : float
        Response delay τ [s], > 0.
    gain : float
        K_d [-], > 0.

    Returns
    -------
    float
        (−K_d [wrap(Ψ − Ψ1) + y/L] − δ) / τ [rad/s].
    """
    # preview driver τ dδ/dt + δ = -K_d [Ψ - Ψ1 + y/L] (course's predictive driver model)
    target = -gain * (wrap_angle(psi - psi1) + y_dev / preview)
    return (target - delta) / tau


@jit
def limit_steering_rate(delta, rate, max_angle, max_rate):
    """Steering rate clipped to ±max_rate [rad/s], and zero where it would push δ past ±max_angle [rad]."""
    r = min(max(rate, -max_rate), max_rate)
    if (delta >= max_angle and r > 0.0) or (delta <= -max_angle and r < 0.0):
        return 0.0
    return r
