"""Understeer gradient and cornering stiffnesses from a ramp steer that vdlab simulated, with sensor noise.

The reference is vdlab's own steady-state theory with every term
(:func:`vdlab.analysis.understeer.understeer_breakdown` and ``axle_slips``, validated against steady
simulated turns in tests/validation/test_cornering.py within 5 % or 0.04 deg/g), taken as the tangent at
the middle of the fitted range at the mean speed: the fit over |a_y| 0.5-2 m/s² is a secant of a
gently curving δ − L/R (U grows ~10 % per m/s² there), whose slope is the mid-range tangent to
O(Δa²). Tolerance: that 5 % (or 0.04 deg/g) of the theory's own validation, plus the fit's 95 %
interval; the noise on a_y (0.05 m/s² against a 1.5 m/s² range) biases the slope by −1.3 %
(errors in the regressor, σ²/var(a_y) = 0.05²/(1.5²/12)), inside the 5 %.
"""

import numpy as np
import pytest

from vdlab.analysis.lateral import bicycle_model
from vdlab.analysis.understeer import TERMS, axle_slips, understeer_breakdown
from vdlab.errors import InputError
from vdlab.fitting import HANDLING_COLUMNS, fit_handling, fit_understeer, parse_log
from vdlab.fitting.handling import DEG_PER_G

AY_MIN, AY_MAX = 0.5, 2.0  # m/s²: the linear range fitted


@pytest.fixture(scope="module")
def fit(car, ramp_steer_log):
    return fit_handling(parse_log(ramp_steer_log, HANDLING_COLUMNS, 10), car, AY_MIN, AY_MAX)


def bound(theory):
    return max(0.05 * abs(theory), 0.04 / DEG_PER_G)


def test_understeer_gradient_agrees_with_the_steady_state_theory(car, fit):
    theory = understeer_breakdown(car, TERMS, speed=fit.speed_mean, lateral_acceleration=0.5 * (AY_MIN + AY_MAX))
    print(f"K fit {fit.understeer_gradient_deg_per_g:.4f} ± {fit.understeer_gradient_half_width * DEG_PER_G:.4f}"
          f" deg/g, theory {theory.gradient * DEG_PER_G:.4f} deg/g ({fit.points} samples)")
    assert abs(fit.understeer_gradient - theory.gradient) <= bound(theory.gradient) + \
        fit.understeer_gradient_half_width
    # the interval is informative: < 0.1 deg/g, 8 % of K (measured 0.059 deg/g from 225 samples; the yaw
    # rate noise, 0.1 deg/s, times L/v dominates)
    assert fit.understeer_gradient_half_width * DEG_PER_G < 0.1
    assert fit.ay_range[0] >= AY_MIN and fit.ay_range[1] <= AY_MAX


def test_axle_slips_and_cornering_stiffnesses_agree_with_the_theory(car, fit):
    """A_r from the sideslip, A_f = K + A_r; C = axle load / A (the effective stiffnesses)."""
    slips = axle_slips(car, TERMS, speed=fit.speed_mean, lateral_acceleration=0.5 * (AY_MIN + AY_MAX))
    g = car.data.general
    c_theory = (g.mass * g.cg_to_rear_axle / (g.wheelbase * slips[0]),
                g.mass * g.cg_to_front_axle / (g.wheelbase * slips[1]))
    print(f"A_f {fit.slip_front:.6f} theory {slips[0]:.6f}, A_r {fit.slip_rear:.6f} theory {slips[1]:.6f}; "
          f"C_f {fit.cornering_stiffness_front:.0f} ± {fit.cornering_stiffness_front_half_width:.0f}, "
          f"C_r {fit.cornering_stiffness_rear:.0f} ± {fit.cornering_stiffness_rear_half_width:.0f} N/rad")
    for value, half, theory in ((fit.cornering_stiffness_front, fit.cornering_stiffness_front_half_width,
                                 c_theory[0]),
                                (fit.cornering_stiffness_rear, fit.cornering_stiffness_rear_half_width,
                                 c_theory[1])):
        assert abs(value - theory) <= 0.05 * theory + half
        assert half < 0.08 * theory  # informative: measured 3.8 % front, 5.2 % rear (0.05 deg sideslip noise)
    # the linear model's effective stiffnesses (a_y → 0) are larger: the tires' slip nonlinearity
    linear = bicycle_model(car)
    assert fit.cornering_stiffness_front < linear.cornering_stiffness_front


def test_exact_single_track_relations_are_fitted_exactly():
    """Synthetic steady turns of the linear model: δ = L/R + K a_y, β = l2/R − A_r a_y on a constant radius."""
    from vdlab.fitting import Log

    L, l1, m, i_s, radius, k, a_r = 2.6, 1.0, 1400.0, 16.0, 40.0, 0.004, 0.006
    v = np.linspace(5.0, 15.0, 30)
    ay = v ** 2 / radius
    r = v / radius
    cols = {"time": np.arange(30.0), "speed": v, "ay": ay, "yaw_rate": r,
            "steering_wheel_angle": i_s * (L / radius + k * ay), "sideslip": (L - l1) / radius - a_r * ay}
    fit = fit_understeer(Log(cols, "synthetic"), L, i_s, m, l1, 0.0, 10.0)
    assert fit.understeer_gradient == pytest.approx(k, rel=1e-9)
    assert fit.slip_rear == pytest.approx(a_r, rel=1e-9)
    assert fit.cornering_stiffness_front == pytest.approx(m * (L - l1) / (L * (k + a_r)), rel=1e-9)
    assert fit.cornering_stiffness_rear == pytest.approx(m * l1 / (L * a_r), rel=1e-9)
    no_sideslip = fit_understeer(Log({c: x for c, x in cols.items() if c != "sideslip"}, "synthetic"),
                                 L, i_s, m, l1, 0.0, 10.0)
    assert no_sideslip.cornering_stiffness_front is None
    with pytest.raises(InputError, match="at least 10"):
        fit_understeer(Log(cols, "synthetic"), L, i_s, m, l1, 0.0, 1.0)
    with pytest.raises(InputError, match="ay_max"):
        fit_understeer(Log(cols, "synthetic"), L, i_s, m, l1, 3.0, 2.0)
