"""Curve limits and the linear bicycle model by hand (Gillespie ch. 6 and 9, Wong §5.2).

The bicycle-model tests give the hatchback Dugoff tires, whose cornering stiffness is the
parameter itself at any load: Cα = 60 000 N/rad front, 50 000 N/rad rear per tire, so
Cf = 120 000 and Cr = 100 000 N/rad per axle. m = 1380 kg, Iz = 2200 kg m², l1 = 1.028,
l2 = 1.608, L = 2.636 m, i_s = 14.5.
"""

import math

import pytest

import vdlab
from vdlab.analysis import lateral as lat
from vdlab.errors import InputError
from vdlab.params.schema import kc_off

DUGOFF = {"tire.front.model": "dugoff", "tire.front.friction": 1.0, "tire.front.longitudinal_stiffness": 1.0e5,
          "tire.front.cornering_stiffness": 6.0e4, "tire.rear.model": "dugoff", "tire.rear.friction": 1.0,
          "tire.rear.longitudinal_stiffness": 1.0e5, "tire.rear.cornering_stiffness": 5.0e4}
# U = m/L (l2/Cf − l1/Cr) = 1380/2.636 * (1.608/120000 − 1.028/100000) = 523.5205 * 3.12e-6
U_HAND = 1380 / 2.636 * (1.608 / 120000 - 1.028 / 100000)


@pytest.fixture(scope="module")
def car():
    # the K&C data off: the hand formulas are the textbook bicycle model's (the K&C terms have their own tests)
    return vdlab.load_vehicle("compact_hatchback").with_changes({**DUGOFF, **kc_off()})


@pytest.fixture(scope="module")
def model(car):
    return lat.bicycle_model(car)


def test_skid_speed_flat_and_banked():
    # flat: √(μ g R) = √(0.9 * 9.81 * 100) = 29.7136 m/s
    assert lat.skid_speed(100.0, 0.9) == pytest.approx(math.sqrt(0.9 * 9.81 * 100), rel=1e-12)
    # 10 deg bank: tan β = 0.176327; √(981 (0.9 + 0.176327)/(1 − 0.9 * 0.176327)) = √(981 * 1.279353) = 35.427
    assert lat.skid_speed(100.0, 0.9, math.radians(10)) == pytest.approx(35.427, abs=1e-3)
    # a bank steeper than atan(1/μ) holds the car at any speed
    assert lat.skid_speed(100.0, 1.0, math.radians(50)) == math.inf


def test_rollover_speed_and_static_stability_factor(car):
    # SSF = ((1.549 + 1.520)/2)/(2 * 0.55) = 1.395; v = √(1.395 * 9.81 * 100) = 36.993 m/s
    assert lat.static_stability_factor(car) == pytest.approx(1.395, rel=1e-12)
    limits = lat.curve_limits(car, 100.0, 0.9)
    assert limits.rollover_speed == pytest.approx(math.sqrt(1.395 * 981), rel=1e-12)
    assert limits.limited_by == "skid"


def test_cornering_stiffness_from_the_tire_model(car):
    c = lat.cornering_stiffness(car)
    assert c.source == "tire model"
    assert c.front == pytest.approx(120000.0, rel=1e-6)
    assert c.rear == pytest.approx(100000.0, rel=1e-6)


def test_understeer_gradient_and_characteristic_speed(model):
    # U = 1.633384e-3 rad/(m/s²) = 0.9180 deg/g; v_ch = √(L/U) = √(2.636/1.633384e-3) = 40.172 m/s
    U = lat.understeer_gradient(model)
    assert U == pytest.approx(U_HAND, rel=1e-6)
    assert U == pytest.approx(1.633384e-3, rel=1e-6)
    assert lat.understeer_deg_per_g(U) == pytest.approx(U * 180 / math.pi * 9.81)
    ch = lat.characteristic_speed(model)
    assert ch.kind == "characteristic" and ch.speed == pytest.approx(40.172, abs=1e-3)


def test_steady_state_gains_by_hand(model):
    # 20 m/s, per road-wheel angle: r/δ = 20/(2.636 + U * 400) = 20/3.289354 = 6.08022 1/s; a_y/δ = 121.604
    g = lat.steady_state_gains(model, [20.0], input="road_wheel")
    assert g.yaw_rate[0] == pytest.approx(20 / (2.636 + U_HAND * 400), rel=1e-6)
    assert g.yaw_rate[0] == pytest.approx(6.08022, abs=1e-5)
    assert g.lateral_acceleration[0] == pytest.approx(20 * g.yaw_rate[0])
    hw = lat.steady_state_gains(model, [20.0])  # per steering-wheel angle: divide by i_s = 14.5
    assert hw.yaw_rate[0] == pytest.approx(g.yaw_rate[0] / 14.5)


def test_frequency_response_static_gain_is_the_steady_state_gain(model):
    for u in (10.0, 25.0, 40.0):
        fr = lat.frequency_response(model, u, [0.0, 1.0])
        ss = lat.steady_state_gains(model, [u])
        assert fr.yaw_rate_gain[0] == pytest.approx(ss.yaw_rate[0], rel=1e-10)
        assert fr.lateral_acceleration_gain[0] == pytest.approx(ss.lateral_acceleration[0], rel=1e-10)
        assert fr.yaw_rate_phase[0] == pytest.approx(0.0, abs=1e-12)
        assert fr.yaw_rate_phase[1] < 0  # the yaw rate lags the steering at 1 Hz


def test_understeer_sweep_over_mass(car):
    # Dugoff Cα does not depend on load, so U ∝ m: U(1500 kg) = U_HAND * 1500/1380
    sweep = lat.understeer_sweep(car, "general.mass", [1380.0, "1500 kg"])
    assert sweep.understeer_gradient[0] == pytest.approx(U_HAND, rel=1e-6)
    assert sweep.understeer_gradient[1] == pytest.approx(U_HAND * 1500 / 1380, rel=1e-6)


def test_bad_input_is_named(model):
    with pytest.raises(InputError, match="radius"):
        lat.skid_speed(-5.0, 0.9)
    with pytest.raises(InputError, match="input"):
        lat.steady_state_gains(model, [10.0], input="pedal")
    with pytest.raises(InputError, match="speed"):
        lat.state_space(model, 0.0)
