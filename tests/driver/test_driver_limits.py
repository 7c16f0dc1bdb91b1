"""The friction limits and the tracking law of the closed-loop driver against their equations
(vdlab.driver.limits, vdlab.driver.tracking)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vdlab.driver.limits import curvature_window, limited_steering_rate, slip_window
from vdlab.driver.path import path_from_curvature
from vdlab.driver.steering import steering_rate
from vdlab.driver.tracking import (TRACKING_DAMPING, heading_at, tracking_curvature, tracking_steering_rate,
                                   window_curvature)

I_S, L_F = 15.0, 1.0


def test_limits_off_is_the_preview_point_law():
    # both limits off (≤ 0): exactly the course's preview law τ dδ/dt + δ = -K_d [Ψ - Ψ1 + y/L]
    for args in ((0.1, 0.2, 0.5, 0.3, 8.0, 0.05, 6.0), (-0.4, 3.0, -3.1, -1.2, 5.0, 0.15, 2.0)):
        delta, psi, psi1, y, L, tau, K = args
        assert limited_steering_rate(delta, psi, psi1, y, L, tau, K, 20.0, 0.1, 0.2, 0.0, 0.0, I_S, L_F) \
            == steering_rate(*args)


def test_lateral_limit_caps_the_requested_curvature():
    v, a_lim, L, K, tau = 20.0, 8.0, 7.0, 5.0, 0.1
    # a 1 m deviation asks κ_req = y/L² = 0.0204 1/m, above a_lim/v² = 0.02: the target is K L a_lim/v²
    # (right turn: the car is left of the path)
    rate = limited_steering_rate(0.0, 0.0, 0.0, 1.0, L, tau, K, v, 0.0, 0.0, a_lim, 0.0, I_S, L_F)
    assert curvature_window(v, a_lim) == pytest.approx(a_lim / v ** 2, rel=1e-15)
    assert rate * tau == pytest.approx(-K * L * a_lim / v ** 2, rel=1e-12)
    # a request inside the window passes unchanged
    small = limited_steering_rate(0.0, 0.0, 0.0, 0.1, L, tau, K, v, 0.0, 0.0, a_lim, 0.0, I_S, L_F)
    assert small == steering_rate(0.0, 0.0, 0.0, 0.1, L, tau, K)


def test_slip_limit_keeps_the_front_slip_angle_at_its_peak():
    u, vy, r, alpha = 20.0, 0.4, 0.3, math.radians(8.0)
    lo, hi = slip_window(u, vy, r, alpha, I_S, L_F)
    # α_f = δ/i_s - (v_y + l_f r)/u = ±α_peak at the window's ends (single-track front slip)
    assert hi / I_S - (vy + L_F * r) / u == pytest.approx(alpha, rel=1e-12)
    assert lo / I_S - (vy + L_F * r) / u == pytest.approx(-alpha, rel=1e-12)
    # a huge request is held at the upper end
    rate = limited_steering_rate(0.0, 0.0, 1.0, 0.0, 5.0, 0.1, 50.0, u, vy, r, 0.0, alpha, I_S, L_F)
    assert rate * 0.1 == pytest.approx(hi, rel=1e-12)


def test_heading_and_window_curvature_on_arcs():
    # straight 20 m, then an arc of κ = 0.02 1/m: headings interpolate exactly, the window's mean curvature
    # is the arc's inside it and the length-weighted mean across the joint
    path = path_from_curvature([20.0, 40.0], [0.0, 0.02], spacing=0.25)
    assert heading_at(path.heading, path.ds, 30.0) == pytest.approx(0.02 * 10.0, abs=1e-12)
    assert heading_at(path.heading, path.ds, 1e3) == pytest.approx(0.02 * 40.0, abs=1e-12)  # held at the end
    assert window_curvature(path.heading, path.ds, 25.0, 35.0) == pytest.approx(0.02, abs=1e-12)
    assert window_curvature(path.heading, path.ds, 15.0, 25.0) == pytest.approx(0.01, abs=1e-12)


def test_tracking_feedback_gives_the_second_order_error_dynamics():
    """ÿ = v² (κ_req - κ_path) with ẏ = v Δν on a straight: y(t) = y0 e^{-ζωt} (cos ω_d t + ζ/√(1-ζ²) sin ω_d t)."""
    v, omega, y0 = 20.0, 1 / 0.35, 0.5
    zeta = TRACKING_DAMPING

    def rhs(t, s):
        y, dnu = s
        kappa = tracking_curvature(0.0, dnu, y, v, omega, zeta)
        return [v * dnu, v * kappa]  # ẏ = v Δν, dΔν/dt = v κ on a straight path

    t = np.linspace(0.0, 3.0, 61)
    sol = solve_ivp(rhs, (0.0, 3.0), [y0, 0.0], t_eval=t, rtol=1e-10, atol=1e-12)
    wd = omega * math.sqrt(1 - zeta ** 2)
    exact = y0 * np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert np.max(np.abs(sol.y[0] - exact)) < 1e-7  # integration tolerance only


def test_tracking_law_steers_the_steady_state_angle_on_an_arc():
    # on the path, heading along it, inside an arc of κ: target δ = i_s l_eff κ (linear single-track steady state)
    path = path_from_curvature([100.0], [0.025], spacing=0.25)
    s, l_eff, tau = 50.0, 3.1, 0.05
    course = heading_at(path.heading, path.ds, s)
    rate = tracking_steering_rate(0.0, course, path.heading, path.ds, s, 0.0, 15.0, 0.0, 0.0, 0.12, 0.2, 0.35,
                                  tau, I_S, l_eff, 0.0, 0.0, L_F)
    assert rate * tau == pytest.approx(I_S * l_eff * 0.025, rel=1e-9)
