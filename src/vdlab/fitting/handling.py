"""Understeer gradient and axle cornering stiffnesses from a steady-state cornering log.

Sources: Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6 (steady-state
cornering of the single-track model: δ = L/R + K a_y, and the sideslip
β = l2/R − (W_r/C_αr) a_y/g); Milliken & Milliken, *Race Car Vehicle
Dynamics*, ch. 5 (the same relations, the axle slip angles per g); ISO 4138
(the gradient from a constant-radius or constant-speed test, a linear fit in
the linear range).

The log of a constant-radius test or of a slow ramp steer at constant speed
(quasi-steady: the steering rate small against the yaw response) holds the
steering-wheel angle δ_H, the speed v, the yaw rate r and the lateral
acceleration a_y. With the road-wheel angle δ = δ_H/i_s (i_s the steering
ratio) and the path curvature 1/R = r/v, the understeer part of the steer is
fitted by linear least squares (with an intercept c, which takes a steering
offset and the small lag of a ramp):

.. math::

    \\delta_H/i_s - L\\,r/v = K a_y + c,\\qquad K = A_f - A_r

(A the axle slip angle per a_y). With a sideslip column β the rear slip
follows from the kinematics of the rear axle, l2 r/v − β = A_r a_y + c_β, so
that A_f = K + A_r and the axle cornering stiffnesses (both tires, the
*effective* ones of all the effects the car has, as in
:mod:`vdlab.analysis.lateral`) are C_f = m l2/(L A_f), C_r = m l1/(L A_r).
Without sideslip one relation cannot give two stiffnesses, and none are
reported. The intervals are ±t(0.975, n − 2)·σ (95 %) from the covariance of
the fits; C's follow by first-order propagation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from vdlab.errors import InputError, Problem
from vdlab.fitting.logs import Column, Log
from vdlab.params.derived import G

__all__ = ["HANDLING_COLUMNS", "MIN_POINTS", "HandlingFit", "fit_understeer", "fit_handling"]

HANDLING_COLUMNS = (
    Column("time", "s", "time"),
    Column("speed", "m/s", "vehicle speed"),
    Column("ay", "m/s^2", "lateral acceleration"),
    Column("yaw_rate", "rad/s", "yaw rate"),
    Column("steering_wheel_angle", "rad", "steering-wheel angle"),
    Column("sideslip", "rad", "sideslip angle at the CG (gives the axle cornering stiffnesses)", required=False),
)
MIN_POINTS = 10  # samples in the fit range
CONFIDENCE = 0.95
MAX_AY = 30.0  # m/s²: above any tire's grip, the end of a sensible fit range
DEG_PER_G = 180.0 / math.pi * G  # rad/(m/s²) -> deg/g


@dataclass(frozen=True)
class HandlingFit:
    """The fitted steady-state handling.

    understeer_gradient K [rad/(m/s²)] and its 95 % half-width; steer_offset c [rad] (road wheel);
    slip_front, slip_rear A_f, A_r [rad/(m/s²)] and cornering_stiffness_front/_rear [N/rad] per axle
    with their half-widths (None without a sideslip column); residual_rms [rad]; points used;
    ay_range [m/s²] of the samples used (|a_y|); speed_mean [m/s].
    """

    understeer_gradient: float
    understeer_gradient_half_width: float
    steer_offset: float
    residual_rms: float
    points: int
    ay_range: tuple
    speed_mean: float
    slip_front: float | None = None
    slip_rear: float | None = None
    slip_rear_half_width: float | None = None
    cornering_stiffness_front: float | None = None
    cornering_stiffness_front_half_width: float | None = None
    cornering_stiffness_rear: float | None = None
    cornering_stiffness_rear_half_width: float | None = None

    @property
    def understeer_gradient_deg_per_g(self) -> float:
        """K in deg/g (ISO 4138's unit)."""
        return self.understeer_gradient * DEG_PER_G


def _line(x, y):
    """Least squares y = k x + c: (k, c, residuals, (XᵀX)⁻¹)."""
    X = np.column_stack([x, np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return coef[0], coef[1], y - X @ coef, np.linalg.inv(X.T @ X)


def fit_understeer(log: Log, wheelbase: float, steering_ratio: float, mass: float | None = None,
                   cg_to_front_axle: float | None = None, ay_min: float = 0.0, ay_max: float = 4.0) -> HandlingFit:
    """Fit K (and with sideslip and the mass and CG position, C_f, C_r) to the samples with ay_min ≤ |a_y| ≤ ay_max.

    ``wheelbase`` L [m], ``steering_ratio`` i_s [-], ``mass`` m [kg], ``cg_to_front_axle`` l1 [m];
    ``ay_min``, ``ay_max`` [m/s²]: the linear range fitted. See the module for the relations.
    """
    if not 0.0 <= ay_min < MAX_AY:
        raise InputError([Problem("ay_min", f"got {ay_min} m/s², expected 0 ≤ ay_min < {MAX_AY:g}", ay_min)])
    if not ay_min < ay_max <= MAX_AY:
        raise InputError([Problem("ay_max", f"got {ay_max} m/s², expected ay_min = {ay_min} < ay_max ≤ "
                                  f"{MAX_AY:g}", ay_max)])
    v, ay, r = log["speed"], log["ay"], log["yaw_rate"]
    use = (np.abs(ay) >= ay_min) & (np.abs(ay) <= ay_max)
    if np.any(use & (v <= 0.5)):
        i = int(np.flatnonzero(use & (v <= 0.5))[0])
        raise InputError([Problem(f"speed, sample {i}", f"got {v[i]:.3g} m/s, expected a steady turn "
                                  "above 0.5 m/s", float(v[i]))], log.source)
    n = int(use.sum())
    if n < MIN_POINTS:
        raise InputError([Problem("ay", f"{n} samples with {ay_min} ≤ |a_y| ≤ {ay_max} m/s², expected at least "
                                  f"{MIN_POINTS}", n)], log.source)
    x = ay[use]
    if np.ptp(x) < 0.1 * ay_max:
        raise InputError([Problem("ay", f"a_y spans {x.min():.3g}..{x.max():.3g} m/s² only: the gradient needs a "
                                  "ramp of lateral acceleration (a ramp steer or several steady turns)",
                                  float(np.ptp(x)))], log.source)
    # δ − L/R with δ = δ_H/i_s and 1/R = r/v (Gillespie ch. 6)
    excess = log["steering_wheel_angle"][use] / steering_ratio - wheelbase * r[use] / v[use]
    k, c, res_k, inv = _line(x, excess)
    dof = n - 2
    tq = stats.t.ppf(0.5 + CONFIDENCE / 2, dof)
    s2_k = float(res_k @ res_k) / dof
    out = dict(understeer_gradient=float(k), understeer_gradient_half_width=float(tq * math.sqrt(s2_k * inv[0, 0])),
               steer_offset=float(c), residual_rms=float(math.sqrt(res_k @ res_k / n)), points=n,
               ay_range=(float(np.abs(x).min()), float(np.abs(x).max())), speed_mean=float(v[use].mean()))
    if "sideslip" in log and mass is not None and cg_to_front_axle is not None:
        l1, l2 = cg_to_front_axle, wheelbase - cg_to_front_axle
        rear = l2 * r[use] / v[use] - log["sideslip"][use]  # rear-axle slip: l2/R − β = A_r a_y (Gillespie ch. 6)
        a_r, _c, res_r, _ = _line(x, rear)
        a_f = k + a_r
        if a_f <= 0.0 or a_r <= 0.0:
            raise InputError([Problem("sideslip", f"the fit gives axle slips A_f = {a_f:.3g}, A_r = {a_r:.3g} "
                                      "rad/(m/s²), expected both > 0 (a turn the tires carry)", float(a_r))],
                             log.source)
        s2_r = float(res_r @ res_r) / dof
        s_kr = float(res_k @ res_r) / dof  # the two fits share the regressor: their cross-covariance
        var_f = (s2_k + s2_r + 2 * s_kr) * inv[0, 0]
        hw_f, hw_r = tq * math.sqrt(max(var_f, 0.0)), tq * math.sqrt(s2_r * inv[0, 0])
        cf, cr = mass * l2 / (wheelbase * a_f), mass * l1 / (wheelbase * a_r)  # axle loads over slips
        out.update(slip_front=float(a_f), slip_rear=float(a_r), slip_rear_half_width=float(hw_r),
                   cornering_stiffness_front=float(cf), cornering_stiffness_front_half_width=float(cf * hw_f / a_f),
                   cornering_stiffness_rear=float(cr), cornering_stiffness_rear_half_width=float(cr * hw_r / a_r))
    return HandlingFit(**out)


def fit_handling(log: Log, vehicle, ay_min: float = 0.0, ay_max: float = 4.0) -> HandlingFit:
    """:func:`fit_understeer` with the wheelbase, steering ratio, mass and CG position of ``vehicle``."""
    g = vehicle.data.general
    return fit_understeer(log, g.wheelbase, vehicle.data.steering.ratio, g.mass, g.cg_to_front_axle,
                          ay_min, ay_max)
