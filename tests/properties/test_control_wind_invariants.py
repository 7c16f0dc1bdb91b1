"""Invariants of the stability control and the crosswind over generated cars, speeds and inputs.

- mirrored steering on a (symmetric) library car gives a mirrored ESC: each wheel's requested pressure is the
  mirrored wheel's, the yaw rate and the ESC's reference and error change sign;
- the ESC is quiet where it must be: at rest, in reverse and below its working speed, whatever the steering;
- a wind from the left and the same wind from the right give mirrored motion and mirrored aerodynamic side
  force, yaw and roll moments; a wind along the direction of travel gives none of them;
- the brake pressure at each wheel stays a fraction of the full-pedal pressure, 0..1, and is 0 without the
  pedal and without a stability-control request.
"""

import math

import numpy as np
from hypothesis import given, strategies as st

import vdlab
from property_settings import examples
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant, Sine

# the library's cars are left/right symmetric (one set of values per axle) and run with the ESC on
CARS = ("city_car", "compact_hatchback", "midsize_sedan", "sports_car", "suv", "light_van")
MIRROR = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}


def _mirrored(a, b, scale, rel=1e-6):
    """a = -b within ``rel`` of the run's scale: the mirrored runs differ by the rounding of the left/right
    order of the sums, which chaotic parts of a limit run can grow (hence a tolerance, not equality)."""
    np.testing.assert_allclose(a, -b, rtol=0, atol=rel * scale)


@examples(6)
@given(name=st.sampled_from(CARS), speed=st.floats(70.0, 110.0), amplitude=st.floats(150.0, 250.0),
       frequency=st.floats(0.4, 0.8))
def test_mirrored_steering_gives_a_mirrored_esc(name, speed, amplitude, frequency):
    car = vdlab.load_vehicle(name)
    runs = []
    for sign in (1, -1):
        steer = Sine(amplitude=sign * math.radians(amplitude), frequency=frequency, start=0.3, cycles=1)
        runs.append(vdlab.simulate(car, OpenLoop(duration=3.0, initial_speed=speed / 3.6, steering_wheel=steer,
                                                 throttle=Constant(0.0)), output_rate=100).df)
    left, right = runs
    scale = float(np.max(np.abs(left["yaw_rate"])))
    for channel in ("yaw_rate", "esc_reference_yaw_rate", "esc_yaw_rate_error", "ay"):
        ch_scale = max(float(np.max(np.abs(left[channel]))), 1e-9) if channel == "ay" else scale
        _mirrored(left[channel].values, right[channel].values, ch_scale, rel=1e-4)
    for w, m in MIRROR.items():  # a pressure at a left wheel is the mirrored right wheel's
        np.testing.assert_allclose(left[f"esc_pressure_{w}"].values, right[f"esc_pressure_{m}"].values,
                                   rtol=0, atol=1e-4)
    np.testing.assert_array_equal(left["esc_active"].values, right["esc_active"].values)
    assert left["esc_active"].max() == 1.0  # the premise: a steer this large at this speed makes the ESC act


@examples(8)
@given(name=st.sampled_from(CARS), mode=st.sampled_from(("rest", "reverse", "slow")),
       throttle=st.floats(0.0, 0.6), amplitude=st.floats(-300.0, 300.0))
def test_the_esc_is_quiet_at_rest_in_reverse_and_below_its_speed(name, mode, throttle, amplitude):
    car = vdlab.load_vehicle(name)
    assert car.data.brakes.esc_enabled and car.data.brakes.esc_min_speed > 3.0  # the premise of "slow"
    gear, speed = {"rest": (0, 0.0), "reverse": (-1, 0.0), "slow": (1, 2.0)}[mode]
    steer = Sine(amplitude=math.radians(amplitude), frequency=0.5, start=0.2, cycles=1)
    r = vdlab.simulate(car, OpenLoop(duration=3.0, initial_speed=speed, initial_gear=gear, steering_wheel=steer,
                                     throttle=Constant(throttle if mode == "reverse" else 0.0)),
                       output_rate=100).df
    # reversing up to a few m/s or rolling at 2 m/s in first gear, the car stays below the ESC's working
    # speed forwards (a reference yaw rate of a car going backwards is not the ESC's job: production units
    # work forwards only)
    assert r["vx"].max() < car.data.brakes.esc_min_speed
    assert np.all(r["esc_active"].values == 0.0)
    for w in MIRROR:
        assert np.all(r[f"esc_pressure_{w}"].values == 0.0)
    assert np.isfinite(r.values).all()


@examples(6)
@given(name=st.sampled_from(CARS), speed=st.floats(60.0, 130.0), wind=st.floats(5.0, 25.0),
       angle=st.floats(20.0, 160.0))
def test_a_wind_from_either_side_gives_mirrored_motion(name, speed, wind, angle):
    car = vdlab.load_vehicle(name)
    runs = []
    for sign in (1, -1):  # the wind blows to the direction ±angle: from the right, or its mirror from the left
        m = OpenLoop(duration=3.0, initial_speed=speed / 3.6, wind_speed=Constant(wind),
                     wind_direction=Constant(sign * math.radians(angle)))
        runs.append(vdlab.simulate(car, m, output_rate=100).df)
    a, b = runs
    for channel in ("y", "yaw_rate", "roll", "aero_side_force", "aero_yaw_moment", "aero_roll_moment",
                    "aero_yaw_angle"):
        scale = max(float(np.max(np.abs(a[channel]))), 1e-12)
        _mirrored(a[channel].values, b[channel].values, scale, rel=1e-6)
    np.testing.assert_allclose(a["vx"].values, b["vx"].values, rtol=1e-9)
    assert abs(a["aero_side_force"].iloc[-1]) > 1.0  # N: a side wind does push


@examples(6)
@given(name=st.sampled_from(CARS), speed=st.floats(30.0, 130.0), wind=st.floats(0.0, 25.0),
       head=st.booleans())
def test_a_wind_along_the_road_pushes_no_side(name, speed, wind, head):
    car = vdlab.load_vehicle(name)
    m = OpenLoop(duration=2.0, initial_speed=speed / 3.6, wind_speed=Constant(wind),
                 wind_direction=Constant(math.pi if head else 0.0))
    r = vdlab.simulate(car, m, output_rate=100).df
    # a head or tail wind along the car's symmetry plane: the relative air has no side component, so the
    # aerodynamic yaw angle, side force, yaw and roll moments are zero and the car runs straight
    for channel in ("aero_yaw_angle", "aero_side_force", "aero_yaw_moment", "aero_roll_moment", "y",
                    "yaw_rate"):
        assert np.max(np.abs(r[channel].values)) < 1e-9, channel


@examples(6)
@given(name=st.sampled_from(CARS), speed=st.floats(40.0, 120.0), pedal=st.floats(0.0, 1.0),
       amplitude=st.floats(0.0, 150.0), mu=st.floats(0.3, 1.0))
def test_brake_pressure_is_a_fraction_of_the_full_pedal(name, speed, pedal, amplitude, mu):
    car = vdlab.load_vehicle(name)
    steer = Sine(amplitude=math.radians(amplitude), frequency=0.5, start=0.3, cycles=1)
    m = OpenLoop(duration=2.0, initial_speed=speed / 3.6, steering_wheel=steer, brake=Constant(pedal),
                 road_friction=Constant(mu))
    r = vdlab.simulate(car, m, output_rate=100).df
    for w in MIRROR:
        p = r[f"brake_pressure_{w}"].values
        assert np.all((p >= 0.0) & (p <= 1.0 + 1e-12)), (w, p.min(), p.max())
        quiet = (r["brake_pedal"].values == 0.0) & (r[f"esc_pressure_{w}"].values == 0.0)
        assert np.all(p[quiet] == 0.0)
