"""The suspension's force parts, rolling resistance, rolling radius and brake pressure as channels.

Each is checked against what it must equal by definition or by a hand calculation: the three force parts
sum to the suspension force, the springs carry the sprung weight at rest, the rolling-resistance force is
(f0 + fv v²) Fz, a freely rolling wheel turns at v / R_e, and the pressure at a wheel below the ABS's
threshold is the pedal's (through the proportioning valve at the rear).
"""

from __future__ import annotations

import numpy as np
import pytest

import vdlab
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant
from vdlab.params.derived import G

WHEELS = ("fl", "fr", "rl", "rr")


@pytest.fixture(scope="module")
def car():
    return vdlab.load_vehicle("compact_hatchback")


@pytest.fixture(scope="module")
def coasting(car):
    """3 s at 80 km/h, neutral, no pedals: the wheels roll freely, the car slows on its resistances."""
    return vdlab.simulate(car, OpenLoop(duration=3.0, initial_speed=80 / 3.6, initial_gear=0), output_rate=100)


def test_the_force_parts_add_up_to_the_suspension_force(coasting):
    for w in WHEELS:
        parts = coasting[f"spring_force_{w}"] + coasting[f"damper_force_{w}"] + coasting[f"stop_force_{w}"]
        # the suspension force is defined as this sum; only the rounding of one addition separates them
        np.testing.assert_allclose(parts, coasting[f"suspension_force_{w}"], rtol=1e-12, atol=1e-9)


def test_the_springs_carry_the_sprung_weight_at_rest(car):
    rest = vdlab.simulate(car, OpenLoop(duration=0.5, initial_speed=0.0, initial_gear=0), output_rate=100)
    springs = sum(rest[f"spring_force_{w}"].iloc[-1] for w in WHEELS)
    # in static equilibrium on a flat road the dampers and the (symmetric) bar carry nothing, the jacking
    # forces are zero without tire forces and the stops are inside their clearances: the four springs hold
    # the sprung mass. 0.1 %: the settling of the short run from its solved equilibrium.
    g = car.data.general
    sprung = g.mass - 2 * (g.unsprung_mass_front + g.unsprung_mass_rear)
    assert springs == pytest.approx(sprung * G, rel=1e-3)
    for w in WHEELS:
        assert abs(rest[f"damper_force_{w}"].iloc[-1]) < 1.0  # N: at rest the dampers do not move
        assert rest[f"stop_force_{w}"].iloc[-1] == 0.0


def test_rolling_resistance_force_is_f_times_the_load(car, coasting):
    res = car.data.resistances
    for w in WHEELS:
        v = coasting[f"wheel_vx_{w}"]
        expected = (res.rolling_resistance_f0 + res.rolling_resistance_fv * v * v) * coasting[f"fz_{w}"]
        # the model's moment is -sign(ω) f Fz R_e with a sign smoothed only below 0.1 rad/s (the wheels here
        # spin at ~70 rad/s): the force is f Fz to the rounding of one product and one division
        np.testing.assert_allclose(coasting[f"rolling_resistance_force_{w}"], expected, rtol=1e-9)


def test_a_freely_rolling_wheel_turns_at_its_speed_over_the_rolling_radius(coasting):
    late = (coasting["time"] > 1.0).to_numpy()  # the transient slips have settled from the start
    for w in WHEELS:
        r_e = coasting[f"rolling_radius_{w}"][late]
        assert np.all((r_e > 0.25) & (r_e < 0.35))  # m: a passenger-car tire under its load
        # coasting in neutral, each wheel carries only its rolling resistance: a braking slip of
        # f Fz / C_x ~ 1e-4 separates ω R_e from the wheel-centre speed; 0.1 % bounds it
        np.testing.assert_allclose(coasting[f"wheel_speed_{w}"][late] * r_e, coasting[f"wheel_vx_{w}"][late],
                                   rtol=1e-3)


@pytest.mark.parametrize("distribution", ["fixed", "valve"])
def test_brake_pressure_is_the_pedal_through_the_valve(car, distribution):
    from vdlab.model.brakes import BRAKE_FIXED, BRAKE_VALVE, rear_pressure_ratio

    braked = car.with_changes({"brakes.distribution": distribution, "brakes.abs_enabled": False,
                               "brakes.esc_enabled": False})
    pedal = 0.6
    run = vdlab.simulate(braked, OpenLoop(duration=0.5, initial_speed=60 / 3.6, initial_gear=0,
                                          brake=Constant(pedal)), output_rate=100)
    br = braked.data.brakes
    rear = rear_pressure_ratio(pedal, BRAKE_VALVE if distribution == "valve" else BRAKE_FIXED, br.valve_knee, br.valve_slope)
    if distribution == "valve":
        assert rear < pedal  # the valve's knee lies below 0.6 for this car: the check must see the valve
    for w, want in zip(WHEELS, (pedal, pedal, rear, rear)):
        # no ABS, no ESC: the capacity is the pedal's share of the full-pedal torque exactly
        np.testing.assert_allclose(run[f"brake_pressure_{w}"], want, rtol=1e-12)
