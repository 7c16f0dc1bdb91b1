"""The regimes nobody demos: a car at rest, braked to rest, reversing, mirrored, and the first instants of a run.

Each expectation is physics, stated with its tolerance:

- at rest, a car in neutral without brakes on a level road has no force to move it (residual tire forces fade
  out below VXLOW, common.residual_fade), so it stays at rest to round-off;
- braked to rest, a tire keeps at most its elastic deflection (transient.py: sigma mu Fz0 / C), so the contact
  points come back by no more than that (the body itself pitches back further, which is the suspension);
- a left and a right tire are mirror images (TYRESIDE), so a symmetric car runs straight with the wheel straight
  and responds to a mirrored input with mirrored outputs;
- a run starts in the steady state of its inputs, a closed-loop run in that of its driver's (sim/start.py);
- the gearbox never shifts down into a gear whose engine speed is above its up-shift line, and never while the
  driven wheels slip in braking.
"""

import math

import numpy as np
import pytest

import vdlab
from vdlab.params.schema import kc_off
from vdlab.docs_gen import record_validation
from vdlab.driver.speed import speed_profile
from vdlab.maneuvers import ClosedLoop, OpenLoop
from vdlab.road import RoadMap

WHEELS = ("fl", "fr", "rl", "rr")


def _run(car, duration, speed=0.0, gear=0, rate=1000, **inputs):
    return vdlab.simulate(car, OpenLoop(duration=duration, initial_speed=speed, initial_gear=gear, **inputs),
                          output_rate=rate)


def test_a_parked_car_in_neutral_stays_at_rest():
    """The MF tire's residual forces once pushed a parked SUV backwards at 8 m/s²; at rest they are gone."""
    df = _run("suv", 3.0).df
    assert np.abs(df.vx).max() < 1e-9 and np.abs(df.x).max() < 1e-9
    assert np.abs(df[[f"fy_{w}" for w in WHEELS]].sum(axis=1)).max() < 1e-6  # was about -190 N braked


def test_reversing_wheels_roll_with_the_car():
    """Reversing at 0.3 throttle the rear (driven) wheels roll at the car's speed within a driving tire's slip
    (a few per cent; it was 17 m/s of wheel surface speed against 0.9 m/s of car)."""
    df = _run("suv", 6.0, gear=-1, throttle=0.3, rate=100).df
    v = df.vx.iloc[-1]
    assert v < -3.0  # it reverses
    for w in ("rl", "rr"):
        assert abs(df[f"slip_ratio_{w}"].iloc[-1]) < 0.05


@pytest.mark.parametrize("abs_enabled", [True, False])
def test_braked_to_rest_the_car_stays_put(abs_enabled):
    """From 60 km/h to rest on full brake: afterwards each wheel moves back only as its tire's deflection
    unwinds, which stays within ±u_el = sigma_x mu Fz0 / C_kappa (about 1 cm): at most 2 u_el (it once rolled
    back 0.4 m at up to 1.8 m/s), and the car then stands still."""
    from vdlab.model.pack import pack_vehicle

    car = vdlab.load_vehicle("midsize_sedan").with_changes({"brakes.abs_enabled": abs_enabled})
    model = pack_vehicle(car)
    elastic = model.param("relaxation_x") * model.param("elastic_slip_x")
    df = _run(car, 5.0, speed=60 / 3.6, brake=1.0).df
    stop = int(np.argmax(df.vx.values < 0.01))
    assert 0 < stop < len(df) - 2000
    for i, w in enumerate(WHEELS):
        moved = np.cumsum(df[f"wheel_vx_{w}"].values[stop:]) * 1e-3  # contact-point travel since the stop
        assert moved.min() > -2.0 * elastic[i] and moved.max() < 2.0 * elastic[i]
        record_validation(f"braked to rest from 60 km/h, midsize_sedan, ABS {'on' if abs_enabled else 'off'}",
                          f"{WHEELS[i].upper()} wheel travel after the stop (bound 2 u_el)", 0.0,
                          float(np.abs(moved).max()), float(2.0 * elastic[i]),
                          "the tire deflection stays within its elastic limit ±u_el", unit="m")
    # at rest: what moves the CG after the stop is the body's pitch rocking on its suspension (about 1.2 Hz,
    # halving each period), whose speed falls from its first swing (some 0.15 m/s) below 2 % of it in the last
    # 0.5 s (1.1 % measured; it was 2 mm/s as an absolute bound until the K&C data's caster and compliance
    # changed the rocking by 0.3 mm/s); and the car creeps nowhere in its last second
    rocking = np.abs(df.vx.values[stop:stop + 1000]).max()
    assert np.abs(df.vx.values[-500:]).max() < 0.02 * rocking
    assert abs(df.x.values[-1] - df.x.values[-1000]) < 1e-3


def test_a_symmetric_car_runs_straight():
    """The SUV's tire file is measured on the right (TYRESIDE = 'RIGHT'): mirrored on the left wheels, the
    residual side forces cancel; it drifted 1.3 m in 20 s at 100 km/h when all four used the right tire."""
    df = _run("suv", 20.0, speed=100 / 3.6, gear=5, rate=10).df
    assert abs(df.y.iloc[-1]) < 0.01 and abs(df.yaw.iloc[-1]) < 1e-4


def test_mirrored_steering_gives_mirrored_response():
    """±60° sine steer on the SUV: yaw rate, lateral acceleration and path mirrored (it was 7.9 % asymmetric);
    the model is built from mirror-image halves, so the agreement is close to round-off."""
    runs = [_run("suv", 4.0, speed=80 / 3.6, gear=5, rate=100,
                 steering_wheel={"type": "sine", "amplitude": f"{sign * 60} deg", "frequency": "0.5 Hz",
                                 "start": "0.5 s", "cycles": 1}).df for sign in (1, -1)]
    for name in ("yaw_rate", "ay", "y", "roll"):
        a, b = runs[0][name].values, runs[1][name].values
        assert np.abs(a + b).max() <= 1e-6 * np.abs(a).max()


def test_static_toe_steers_each_wheel():
    """Toe-in turns each wheel towards the centreline (left wheel negative steer); a left-front toe-in alone
    turns the car right (negative yaw rate)."""
    toe = math.radians(0.2)
    # the K&C data off: the toe-in's side force would steer the wheel by its compliance steer besides
    car = vdlab.load_vehicle("compact_hatchback").with_changes({**kc_off(), "suspension.fl.static_toe": toe})
    df = _run(car, 2.0, speed=80 / 3.6, gear=4, rate=100).df
    assert df.steer_angle_fl.iloc[-1] == pytest.approx(-toe)
    assert df.steer_angle_fr.iloc[-1] == 0.0
    assert df.yaw_rate.iloc[-1] < -1e-3


@pytest.mark.parametrize("grade", [0.0, 0.10])
def test_a_closed_loop_run_starts_in_steady_state(grade):
    """Holding 60 km/h from t = 0, flat and 10 % uphill: no start-up transient (it was ax = -0.65 and
    -1.5 m/s² for 50 ms, the drive torque starting at -112 N m against +38 N m steady)."""
    s = np.arange(0.0, 801.0, 10.0)
    road = RoadMap.from_stations(s=s, grade=np.full(s.size, grade))
    df = vdlab.simulate("compact_hatchback", ClosedLoop(path=road, road=road, speed="60 km/h", duration="0.5 s"),
                        output_rate=1000).df.iloc[:101]
    assert np.abs(df.ax).max() < 0.05 and np.abs(df.ay).max() < 0.05
    drive = df[[f"drive_torque_{w}" for w in WHEELS]].sum(axis=1)
    assert drive.max() - drive.min() < 0.01 * abs(drive.iloc[0]) and drive.iloc[0] > 0


def test_braking_from_100_kmh_shifts_down_one_gear_at_a_time():
    """100 -> 30 km/h at 3.5 m/s²: each down-shift when the engine reaches the closed-throttle line, none into
    a gear above the up-shift line, the driven wheels never slip (it once cascaded 6-5-4-3-2-1 within 1.2 s,
    reaching ax -7.3 m/s² and front slip 0.81)."""
    from vdlab.driver.gear import gear_params

    car = vdlab.load_vehicle("compact_hatchback")
    gp = gear_params(car)
    m = ClosedLoop(path=[(0, 0), (3000, 0)], duration="15 s",
                   speed=speed_profile([0, 200, 300, 3000], [100 / 3.6, 100 / 3.6, 30 / 3.6, 30 / 3.6]))
    df = vdlab.simulate(car, m, output_rate=100).df
    gear = df.gear.values
    shifts = np.flatnonzero(np.diff(gear) != 0) + 1
    downs = shifts[gear[shifts] < gear[shifts - 1]]
    assert len(downs) >= 3 and np.all(gear[shifts - 1] - gear[shifts] == 1)
    assert np.all(np.diff(df.index.values[downs]) > 2 * gp.shift_time)  # no cascade
    assert df.engine_speed.max() < gp.upshift_speed
    slips = df[[f"slip_ratio_{w}" for w in WHEELS]].abs().max().max()
    assert slips < 0.05 and df.ax.min() > -5.0
