"""Road load from a coast-down log: F = F0 + F1 v + F2 v², with confidence intervals.

Sources: SAE J2263 (road-load measurement by coast-down: the equation of
motion of the coasting vehicle fitted to the measured speed–time curve, the
vehicle's inertia including its rotating parts) and ISO 10521-1 (the same
road-load form, the coast-down method); Wong, *Theory of Ground Vehicles*,
4th ed., §1.2, §3.1 and §3.4 (the rolling-resistance coefficient f0 + fv v²,
the drag ½ρCxAf v² and the mass factor δ).

The coasting vehicle (no drive, no brake) obeys

.. math::

    \\delta m \\frac{dv}{dt} = -(F_0 + F_1 v + F_2 v^2) - m g \\sin\\theta(t)

(θ the road angle from the optional grade column, tan θ). The speed–time
solution v(t; v0, F0, F1, F2) is fitted to the measured speed by nonlinear
least squares (the initial speed is a free parameter too, so that the noise of
the first sample does not bias the fit); the start values come from the
linear least-squares fit of the deceleration δ m (−dv/dt) − m g sin θ to
[1, v, v²] (ISO 10521's deceleration method, with a numerical derivative).
The covariance is s²(JᵀJ)⁻¹ (J the Jacobian at the optimum, s² the residual
variance), the intervals ±t(0.975, n − p)·σ (two-sided 95 %).

A coast-down measures F2 as a whole: it cannot tell the speed-dependent part
of the rolling resistance (fv m g) from the drag (½ρ CxAf). The vehicle
values are therefore f0 = F0/(m g) and CxAf = 2 (F2 − fv m g)/ρ with the
vehicle file's fv kept. vdlab's resistance model has no linear term, so the
values written to a vehicle come from the fit with F1 = 0 (``linear=False``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats
from scipy.integrate import solve_ivp

from vdlab.errors import InputError, Problem
from vdlab.fitting.logs import Column, Log
from vdlab.params.derived import G

__all__ = ["COAST_DOWN_COLUMNS", "MIN_POINTS", "RoadLoadFit", "fit_road_load", "fit_coast_down",
           "road_load_changes"]

COAST_DOWN_COLUMNS = (
    Column("time", "s", "time"),
    Column("speed", "m/s", "vehicle speed"),
    Column("grade", "1", "road grade tan θ (uphill > 0)", required=False),
)
MIN_POINTS = 10  # samples: four parameters and a meaningful residual variance
CONFIDENCE = 0.95
MAX_SPEED = 150.0  # m/s (540 km/h): above it a log is not a road vehicle's coast-down


@dataclass(frozen=True)
class RoadLoadFit:
    """The fitted road load and what follows from it for a vehicle.

    f0, f1, f2: F0 [N], F1 [N/(m/s)], F2 [N/(m/s)²] (f1 = 0 and not fitted when ``linear`` is False);
    initial_speed [m/s]; covariance of (v0, F0, [F1], F2) in those units; half_width: the 95 %
    half-widths of F0, F1, F2 (0 for F1 when not fitted); residual_rms [m/s]; points: samples used;
    effective_mass δ m [kg]; rolling_resistance_f0 [-], its half-width; drag_area CxAf [m²], its
    half-width (with the vehicle's fv kept, see the module); speed_range [m/s] covered.
    """

    f0: float
    f1: float
    f2: float
    initial_speed: float
    covariance: np.ndarray
    half_width: tuple
    residual_rms: float
    points: int
    linear: bool
    effective_mass: float
    rolling_resistance_f0: float
    rolling_resistance_f0_half_width: float
    drag_area: float
    drag_area_half_width: float
    speed_range: tuple

    def force(self, speed) -> np.ndarray:
        """The fitted road-load force F0 + F1 v + F2 v² [N] at ``speed`` [m/s]."""
        v = np.asarray(speed, dtype=float)
        return self.f0 + self.f1 * v + self.f2 * v ** 2  # SAE J2263 road-load form


def _simulate(p, t, grade, m_eq, m, linear):
    """Speed at the times ``t`` of the coasting vehicle with parameters p = (v0, F0, [F1], F2)."""
    v0, f0, f1, f2 = (p[0], p[1], p[2], p[3]) if linear else (p[0], p[1], 0.0, p[2])
    sin_theta = np.sin(np.arctan(grade))

    def rhs(time, v):
        s = np.interp(time, t, sin_theta)
        return [-(f0 + f1 * v[0] + f2 * v[0] ** 2 + m * G * s) / m_eq]  # SAE J2263, coasting vehicle

    sol = solve_ivp(rhs, (t[0], t[-1]), [v0], t_eval=t, rtol=1e-10, atol=1e-10, method="DOP853")
    if not sol.success or sol.y.shape[1] != t.size:  # the fitted vehicle stops or reverses: no usable solution
        return np.full(t.size, 1e3)
    return sol.y[0]


def fit_road_load(time, speed, mass: float, mass_factor: float, grade=None, linear: bool = True,
                  source: str = "<log>") -> tuple:
    """Fit F0, F1, F2 to a coast-down: returns (p, covariance, half_widths, rms) for p = (v0, F0, [F1], F2).

    ``time`` [s] and ``speed`` [m/s] arrays of the coasting phase; ``mass`` m [kg]; ``mass_factor`` δ [-];
    ``grade`` tan θ [-] per sample (None: level). See the module for the method.
    """
    t = np.asarray(time, dtype=float)
    v = np.asarray(speed, dtype=float)
    g = np.zeros_like(t) if grade is None else np.asarray(grade, dtype=float)
    m_eq = mass * mass_factor
    n_par = 4 if linear else 3
    if t.size < MIN_POINTS:
        raise InputError([Problem("speed", f"{t.size} samples, expected at least {MIN_POINTS}", t.size)], source)
    if np.max(np.abs(v)) > MAX_SPEED:
        i = int(np.argmax(np.abs(v)))
        raise InputError([Problem(f"speed, sample {i}", f"got {v[i]:.4g} m/s, expected at most {MAX_SPEED:g} m/s "
                                  "(a road vehicle's coast-down)", float(v[i]))], source)
    if v[0] - v[-1] < 0.05 * np.max(v) or not np.all(v > 0.0):
        raise InputError([Problem("speed", f"the speed goes from {v[0]:.3g} to {v[-1]:.3g} m/s, expected a "
                                  "coast-down: positive speed falling by at least 5 %", float(v[-1]))], source)
    if np.max(np.abs(g)) > 1.0:
        i = int(np.argmax(np.abs(g)))
        raise InputError([Problem(f"grade, sample {i}", f"got {g[i]:.4g}, expected a road grade tan θ within "
                                  "±1 (45°)", float(g[i]))], source)
    # start values: the deceleration method (ISO 10521), F = δ m (−dv/dt) − m g sin θ against [1, v, v²]
    force = -m_eq * np.gradient(v, t) - mass * G * np.sin(np.arctan(g))
    basis = np.column_stack([np.ones_like(v), v, v ** 2] if linear else [np.ones_like(v), v ** 2])
    start = np.linalg.lstsq(basis, force, rcond=None)[0]
    p0 = np.concatenate([[v[0]], start])
    scale = np.concatenate([[max(v[0], 1.0)], np.maximum(np.abs(start), [1.0, 0.1, 0.01][:n_par - 1]
                                                         if linear else [1.0, 0.01])])

    def residual(q):
        return _simulate(q * scale, t, g, m_eq, mass, linear) - v

    sol = optimize.least_squares(residual, p0 / scale, method="lm", x_scale=1.0, diff_step=1e-6)
    dof = t.size - n_par
    rss = float(sol.fun @ sol.fun)
    jac = sol.jac / scale  # d residual / d p
    try:
        cov = np.linalg.inv(jac.T @ jac) * rss / dof
    except np.linalg.LinAlgError:
        cov = np.full((n_par, n_par), np.nan)
    if not (sol.success and np.all(np.isfinite(cov)) and np.all(np.diag(cov) >= 0.0)):
        raise InputError([Problem("speed", "the coast-down does not determine the road load (the fit does not "
                                  "converge or is singular): it needs a wider speed range of a coasting "
                                  "vehicle", float(np.ptp(v)))], source)
    half = stats.t.ppf(0.5 + CONFIDENCE / 2, dof) * np.sqrt(np.diag(cov))
    return sol.x * scale, cov, half, float(np.sqrt(rss / t.size))


def fit_coast_down(log: Log, vehicle, linear: bool = False) -> RoadLoadFit:
    """Fit the road load of ``vehicle`` (its mass, clutch-open mass factor, air density, fv) to a coast-down ``log``."""
    from vdlab.analysis.performance import rotating_mass_factor

    r = vehicle.data.resistances
    m = vehicle.data.general.mass
    delta = rotating_mass_factor(vehicle, None)  # clutch open: wheels and half-shafts (Wong §3.4)
    p, cov, half, rms = fit_road_load(log["time"], log["speed"], m, delta,
                                      log["grade"] if "grade" in log else None, linear, log.source)
    f0, f1, f2 = (p[1], p[2], p[3]) if linear else (p[1], 0.0, p[2])
    hw = (half[1], half[2], half[3]) if linear else (half[1], 0.0, half[2])
    drag_area = 2.0 * (f2 - r.rolling_resistance_fv * m * G) / r.air_density  # F2 = fv m g + ½ρ CxAf
    v = log["speed"]
    return RoadLoadFit(f0=float(f0), f1=float(f1), f2=float(f2), initial_speed=float(p[0]), covariance=cov,
                       half_width=tuple(float(h) for h in hw), residual_rms=rms, points=len(log), linear=linear,
                       effective_mass=m * delta, rolling_resistance_f0=float(f0 / (m * G)),
                       rolling_resistance_f0_half_width=float(hw[0] / (m * G)), drag_area=float(drag_area),
                       drag_area_half_width=float(2.0 * hw[2] / r.air_density),
                       speed_range=(float(v.min()), float(v.max())))


def road_load_changes(fit: RoadLoadFit, vehicle) -> dict:
    """The vehicle-file changes of a fit (for :meth:`vdlab.params.Vehicle.with_changes`): f0 and Cx (Af kept)."""
    if fit.linear:
        raise InputError([Problem("linear", "vdlab's road load has no term in v (F1): fit without it to write "
                                  "a vehicle", True)])
    problems = []
    if fit.rolling_resistance_f0 <= 0.0:
        problems.append(Problem("resistances.rolling_resistance_f0", f"the fit gives f0 = "
                                f"{fit.rolling_resistance_f0:.3g}, expected > 0", fit.rolling_resistance_f0))
    if fit.drag_area <= 0.0:
        problems.append(Problem("resistances.drag_coefficient", f"the fit gives CxAf = {fit.drag_area:.3g} m² "
                                "(F2 below the vehicle's fv m g), expected > 0", fit.drag_area))
    if problems:
        raise InputError(problems)
    return {"resistances.rolling_resistance_f0": fit.rolling_resistance_f0,
            "resistances.drag_coefficient": fit.drag_area / vehicle.data.resistances.frontal_area}
