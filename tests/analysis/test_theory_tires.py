"""Tire characteristics at the vehicle's loads through vdlab.tires.

Dugoff hand calculation (Dugoff, Fancher & Segel 1970): at small slip λ ≥ 1 and Fy = −Cα tan α, so the
cornering stiffness is Cα itself; at α = 30 deg with no friction decay λ = μ Fz/(2 Cα tan α) < 1 and
|Fy| = Cα tan α (2 − λ) λ = μ Fz (1 − λ/2).
"""

import math

import numpy as np
import pytest

from vdlab.analysis import tire_theory as tt
from vdlab.errors import InputError

DUGOFF = {"tire.front.model": "dugoff", "tire.front.friction": 0.9, "tire.front.longitudinal_stiffness": 1.0e5,
          "tire.front.cornering_stiffness": 6.0e4, "tire.front.friction_speed_decay": 0.0}


def test_dugoff_characteristics_by_hand(car):
    front, rear = tt.axle_tires(car.with_changes(DUGOFF))
    fz = 1380 * 9.81 * 1.608 / 2.636 / 2  # 4129.13 N
    assert front.model == "dugoff" and front.load == pytest.approx(fz)
    assert front.cornering_stiffness == pytest.approx(6.0e4, rel=1e-6)
    assert front.cornering_coefficient == pytest.approx(6.0e4 / fz, rel=1e-6)
    lam = 0.9 * fz / (2 * 6.0e4 * math.tan(math.radians(30)))  # 0.05364
    assert front.mu_y == pytest.approx(0.9 * (1 - lam / 2), rel=1e-6)  # the peak is at 30 deg, the sweep's end
    assert rear.model == "pacejka89"


def test_curves_start_with_the_cornering_stiffness(car):
    front, _ = tt.axle_tires(car)
    c = tt.tire_curves(car, "fl", loads=[front.load], alpha=np.array([-1e-4, 1e-4]))
    slope = -(c.fy[0, 1] - c.fy[0, 0]) / 2e-4  # ISO-W: positive α, negative Fy
    assert slope == pytest.approx(front.cornering_stiffness, rel=1e-4)
    assert c.fx.shape == (1, 201)


def test_unknown_wheel_is_named(car):
    with pytest.raises(InputError, match="wheel"):
        tt.vehicle_tire(car, "front_left")


def test_combined_slip_stays_inside_the_friction_ellipse(car):
    # Gillespie ch. 10: under combined slip the resultant force lies within the ellipse of the pure-slip peaks;
    # with no slip angle the combined Fx is the pure-slip curve, with no longitudinal slip Fy is the pure one
    front, _ = tt.axle_tires(car)
    c = tt.combined_slip(car, "fl", alpha=np.array([0.0, np.radians(2.0), front.alpha_peak]))
    assert c.load == pytest.approx(front.load) and c.fx.shape == (3, 401)
    assert c.fx_peak == pytest.approx(front.mu_x * front.load)
    assert c.fy_peak == pytest.approx(front.mu_y * front.load)
    pure = tt.tire_curves(car, "fl", loads=[front.load], kappa=c.kappa, alpha=c.alpha)
    assert c.fx[0] == pytest.approx(pure.fx[0], rel=1e-9, abs=1e-6)
    zero = int(np.argmin(np.abs(c.kappa)))
    assert c.kappa[zero] == 0.0 and c.fy[:, zero] == pytest.approx(pure.fy[0], rel=1e-9, abs=1e-6)
    assert -c.fy[2, zero] == pytest.approx(c.fy_peak, rel=1e-9)  # on the ellipse at the peak slip angle
    ellipse = (c.fx / c.fx_peak) ** 2 + (c.fy / c.fy_peak) ** 2
    assert ellipse.max() <= 1.0 + 1e-3  # the peaks are maxima over a grid of 0.0025 / 0.025 deg
    # driving and braking at the same slip angle: the side force falls as the longitudinal force grows
    assert abs(c.fy[1, zero]) > abs(c.fy[1, 0]) and abs(c.fy[1, zero]) > abs(c.fy[1, -1])


def test_combined_slip_takes_one_load(car):
    with pytest.raises(InputError, match="load"):
        tt.combined_slip(car, "fl", load=[3000.0, 4000.0])
    with pytest.raises(InputError, match="load"):
        tt.combined_slip(car, "fl", load=-1.0)
