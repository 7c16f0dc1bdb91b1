"""A kinematic curve given as a table enters the linear theories (understeer, the simple models) by its slope
and curvature about the design position (model.kinematics.curve_coefficients), as the K&C rig measures it.

A straight line sampled into a table is the polynomial itself: same coefficients (to round-off: the Hermite
cubic and the linear interpolant reproduce a line exactly) and the same understeer gradient. A quadratic
sampled into a piecewise-linear table is read by the central differences over ±10 mm, by hand below.
"""

import pytest

import vdlab
from vdlab.analysis import understeer as us
from vdlab.model.kinematics import LINEARISATION_TRAVEL, curve_coefficients

TRAVEL = [-0.08, -0.04, -0.02, 0.0, 0.02, 0.04, 0.08]  # m
CAR = vdlab.load_vehicle("compact_hatchback")  # front camber_gain -0.35 rad/m, bump_steer -0.05 rad/m


def _tables(camber, toe, interpolation):
    return {"suspension.front.camber_gain": 0.0, "suspension.front.bump_steer": 0.0,
            "suspension.front.kinematic_table_travel": TRAVEL,
            "suspension.front.camber_table": [camber * z for z in TRAVEL],
            "suspension.front.toe_table": [toe * z for z in TRAVEL],
            "suspension.front.kinematic_table_interpolation": interpolation}


@pytest.mark.parametrize("interpolation", ["linear", "smooth"])
def test_a_straight_table_is_its_polynomial(interpolation):
    tabled = CAR.with_changes(_tables(-0.35, -0.05, interpolation))
    sp = tabled.data.suspension.corner("fl")
    assert curve_coefficients(sp, "camber") == pytest.approx((-0.35, 0.0), abs=1e-12)
    assert curve_coefficients(sp, "toe") == pytest.approx((-0.05, 0.0), abs=1e-12)
    a = us.understeer_breakdown(CAR, us.TERMS, speed=60 / 3.6)
    b = us.understeer_breakdown(tabled, us.TERMS, speed=60 / 3.6)
    assert b.gradient == pytest.approx(a.gradient, rel=1e-9)
    assert b.contributions["roll_steer"] > 0.0  # the table is read, not ignored


def test_a_piecewise_linear_table_by_its_central_differences():
    # camber -0.35 z - 10 z²: knots at ±0.02 m carry -0.35 (±0.02) - 10 (0.0004); at ±h = ±0.01 m the linear
    # interpolant gives half of them: f(±h) = (∓0.007 - 0.004) / 2; f(0) = 0
    values = [-0.35 * z - 10.0 * z * z for z in TRAVEL]
    car = CAR.with_changes({"suspension.front.camber_gain": 0.0, "suspension.front.kinematic_table_travel": TRAVEL,
                            "suspension.front.camber_table": values})
    h = LINEARISATION_TRAVEL
    up, down = (-0.007 - 0.004) / 2, (0.007 - 0.004) / 2
    linear, quadratic = curve_coefficients(car.data.suspension.corner("fl"), "camber")
    assert linear == pytest.approx((up - down) / (2 * h), rel=1e-12)  # -0.35: the odd part exactly
    assert quadratic == pytest.approx((up + down) / (2 * h * h), rel=1e-12)  # -20: twice the chord's curvature
    assert curve_coefficients(car.data.suspension.corner("rl"), "camber") == (-0.1, 0.0)  # the rear's polynomial
