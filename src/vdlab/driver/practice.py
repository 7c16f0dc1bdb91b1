"""Practice runs: the steering a driver learns by driving the same course again (iterative learning control).

A test driver who has to pass a gated course at the limit does not drive it
once: the runs at each speed are repeated, and after each the driver steers a
little earlier or more where the car ran wide. That is iterative learning
control (Arimoto, Kawamura & Miyazaki 1984, *J. Robotic Systems* 1: a
repeated task, the input of run j+1 from the input and the error of run j),
applied to path tracking at the friction limit by Kapania & Gerdes (2015,
"Path tracking of highly dynamic autonomous vehicle trajectories via
iterative learning control", American Control Conference: a learned
steering table over the distance along the path, on top of the feedback
steering, the errors of the last lap in the update).

The learned table δ_L(s) [rad] over the path's arc length s is added to the
tracking driver's steer (:func:`vdlab.driver.tracking.tracking_steering_rate`).
After a run with lateral deviation e(s) (+ left of the path) it becomes

.. math::

    \\delta_L^{j+1}(s) = Q\\Big[\\delta_L^j(s) - \\gamma\\,\\frac{2\\,i_s\\,l_{eff}}{(v\\,T_L)^2}\\,
    e^j(s + v\\,T_L)\\Big]

with the error a lead T_L ahead (the steering at s moves the car over the
distance v T_L that follows: the phase lead of a P-type update), the gain of the
steady-state steer i_s l_eff (Wong, *Theory of Ground Vehicles*, §5.1) for the
curvature 2e/(v T_L)² that removes an offset e over that distance, a learning
rate γ < 1, and Q a zero-phase low-pass (a Gaussian of width ``smoothing``
along s) that keeps the update to what the car can follow — the Q filter of
the convergence proofs (Bristow, Tharayil & Alleyne 2006, *IEEE Control
Systems* 26(3), §"Robustness"). The table is held within ±``limit``.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.errors import InputError, Problem

__all__ = ["learning_gain", "practice_update"]


def learning_gain(steering_ratio: float, effective_wheelbase: float, speed: float, lead_time: float,
                  rate: float) -> float:
    """Steering-wheel angle per metre of deviation [rad/m]: γ · 2 i_s l_eff / (v T_L)² (module docstring)."""
    for name, value in (("steering_ratio", steering_ratio), ("effective_wheelbase", effective_wheelbase),
                        ("speed", speed), ("lead_time", lead_time), ("rate", rate)):
        if not (math.isfinite(value) and value > 0):
            raise InputError([Problem(name, f"got {value!r}, expected a finite value > 0", value)])
    return rate * 2.0 * steering_ratio * effective_wheelbase / (speed * lead_time) ** 2


def practice_update(s_table, learned, s_run, deviation, lead_distance: float, gain: float, smoothing: float,
                    limit: float):
    """The learned steering [rad] on ``s_table`` after a run (module docstring).

    Parameters
    ----------
    s_table, learned : 1-D arrays
        Distances along the path [m] (uniform spacing) and the table used in the run [rad].
    s_run, deviation : 1-D arrays
        The run's foot-point distance [m] and lateral deviation [m] (+ left), sample by sample; past the
        run's last distance the error counts as 0 (nothing was learned there).
    lead_distance : float
        v T_L [m]; ``gain`` [rad/m] from :func:`learning_gain`; ``smoothing`` the Gaussian's standard
        deviation along s [m]; ``limit`` the largest |δ_L| [rad].
    """
    from scipy.ndimage import gaussian_filter1d

    s_table = np.asarray(s_table, dtype=float)
    s_run = np.maximum.accumulate(np.asarray(s_run, dtype=float))  # the foot point never goes back
    error = np.interp(s_table + lead_distance, s_run, np.asarray(deviation, dtype=float), left=0.0, right=0.0)
    raw = np.asarray(learned, dtype=float) - gain * error
    ds = float(s_table[1] - s_table[0])
    smooth = gaussian_filter1d(raw, max(smoothing / ds, 1e-9), mode="nearest")
    return np.clip(smooth, -limit, limit)
