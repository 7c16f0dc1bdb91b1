"""ClosedLoop API: arguments, channel ownership, bad input (no simulation runs here)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vdlab
from vdlab.driver import path_from_curvature, speed_profile
from vdlab.errors import InputError
from vdlab.maneuvers.closed_loop import ClosedLoop, DriverSettings, check_reachable
from vdlab.maneuvers.iso3888 import iso3888_1
from vdlab.maneuvers.signals import Step
from vdlab.road import RoadMap, Straight
from vdlab.sim import inputs as IN
from vdlab.sim.loop import STOP_LEFT_ROAD, STOP_PATH_END, stop_reason_text

LINE = [(0.0, 0.0), (300.0, 0.0)]


def paths(err):
    return [p.path for p in err.value.problems]


def test_path_sources_and_defaults():
    m = ClosedLoop(path=LINE, speed="72 km/h", duration="5 s")
    assert m.path.length == pytest.approx(300.0)
    assert m.initial_speed == pytest.approx(20.0)  # the target at the start
    assert m.duration == 5.0 and m.gear == "auto" and m.road is None
    road = RoadMap.from_primitives([Straight(200.0)])
    m = ClosedLoop(path=road, speed=10.0)
    assert m.road is road and m.path.length == pytest.approx(200.0)  # the map is also the contact surface
    track = iso3888_1(1.8)
    m = ClosedLoop(path=track, speed="80 km/h")
    assert m.path.length > track.length  # lead-in and run-out around the gates
    table = path_from_curvature([50.0], [0.01])
    assert ClosedLoop(path=table, speed=5.0).path is table
    m = ClosedLoop(path=LINE, speed=speed_profile([0.0, 10.0], [5.0, 15.0], axis="time"))
    assert m.initial_speed == 5.0
    m = ClosedLoop(path=LINE, speed=Step(2.0, 20.0, 10.0), duration=4.0)
    prof = m.speed_profile(4.0)
    assert prof.axis == "time" and prof.speed[0] == 10.0 and prof.speed[-1] == 20.0


def test_channel_ownership():
    inf = math.inf
    c = ClosedLoop(path=LINE, speed=10.0).control_times()
    # the driver owns steering, pedals, clutch and gear; never friction, wind or the steering-torque inputs
    assert np.all(c[0] == [inf, inf, inf, inf, inf, -inf, -inf, -inf, -inf, -inf]) and np.all(c[1] == inf)
    assert c[0, IN.IN_STEERING_TORQUE] == c[0, IN.IN_STEERING_BY_TORQUE] == -inf
    c = ClosedLoop(path=LINE, speed=10.0, hold_steering_from=3.0, speed_control_until=3.0,
                   brake=Step(3.0, 1.0)).control_times()
    assert c[0, IN.IN_STEERING_WHEEL] == 3.0 and c[1, IN.IN_STEERING_WHEEL] == 3.0
    assert c[0, IN.IN_THROTTLE] == c[0, IN.IN_BRAKE] == 3.0
    assert c[0, IN.IN_CLUTCH] == inf and c[0, IN.IN_GEAR] == inf  # the gearbox keeps the clutch (no stall)
    c = ClosedLoop(path=LINE, speed=10.0, steering="5 deg", brake=0.3).control_times()
    assert c[0, IN.IN_STEERING_WHEEL] == -inf and c[0, IN.IN_BRAKE] == -inf  # signals: never the driver's
    c = ClosedLoop(path=LINE, speed=10.0, gear=Step(2.0, 2.0, 1.0)).control_times()
    assert c[0, IN.IN_GEAR] == -inf and c[0, IN.IN_CLUTCH] == -inf
    assert ClosedLoop(path=LINE, speed=10.0, gear=2).initial_gear == 2


def test_bad_input_names_the_field():
    with pytest.raises(InputError) as err:
        ClosedLoop(path=[(0.0, 0.0)], speed=10.0)
    assert paths(err) == ["path"] and "at least 2" in str(err.value)
    with pytest.raises(InputError) as err:
        ClosedLoop(path=[(0.0, 0.0), (0.0, 0.0), (5.0, 0.0)], speed=10.0)
    assert paths(err)[0].startswith("path.points")
    with pytest.raises(InputError) as err:
        speed_profile([0.0, 50.0, 50.0], [10.0, 20.0, 20.0])
    assert paths(err) == ["at"] and "increasing" in str(err.value)
    with pytest.raises(InputError) as err:
        ClosedLoop(path=LINE, speed="-3 m/s")
    assert paths(err) == ["speed"]
    with pytest.raises(InputError) as err:
        ClosedLoop(path=LINE, speed=10.0, start=400.0, gear="manual", duration=-1.0)
    assert set(paths(err)) == {"start", "gear", "duration"}
    with pytest.raises(InputError) as err:
        DriverSettings(heading="north", tau="-1 s")
    assert set(paths(err)) == {"driver.heading", "driver.tau"}
    assert DriverSettings(tau="150 ms", preview_time="0.8 s").tau == pytest.approx(0.15)


def test_unreachable_speed_profile_is_refused_before_the_run(car):
    # 0 -> 100 km/h in 20 m needs v²/(2 s) = 19.3 m/s²: far beyond μ g and the engine
    prof = speed_profile([0.0, 20.0], [0.0, 100 / 3.6])
    with pytest.raises(InputError) as err:
        check_reachable(car, prof)
    assert paths(err) == ["speed[1]"] and "at most" in str(err.value)
    with pytest.raises(InputError) as err:
        vdlab.simulate(car, ClosedLoop(path=LINE, speed=prof, duration=5.0))
    assert paths(err) == ["speed[1]"]
    # 30 m/s to rest in 10 m: 45 m/s², more than μ g (+ road load) braking gives
    with pytest.raises(InputError) as err:
        check_reachable(car, speed_profile([0.0, 10.0], [30.0, 0.0]))
    assert "braking" in str(err.value)
    with pytest.raises(InputError) as err:
        check_reachable(car, speed_profile([0.0], [120.0]))
    assert "top speed" in str(err.value)
    check_reachable(car, speed_profile([0.0, 200.0], [10.0, 20.0]))  # 0.75 m/s²: fine


def test_stop_reason_texts():
    assert stop_reason_text(STOP_LEFT_ROAD, 3.2, 123.45) == "left the road at s = 123.5 m (t = 3.20 s)"
    text = stop_reason_text(STOP_LEFT_ROAD, 3.2, 80.0, -2.5, 2.0)
    assert text.startswith("left the road at s = 80.0 m (lateral deviation -2.50 m")
    assert stop_reason_text(STOP_PATH_END, 9.0) == "end of path at t = 9.00 s"
