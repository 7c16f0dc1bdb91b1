"""Open-loop maneuvers: files, the catalogue, sampling onto the input table.

Values are compared at rel 1e-12 (same closed forms in float64, exact unit
factors) unless stated.
"""

import math

import numpy as np
import pytest

import vdlab.maneuvers as m
from vdlab.errors import InputError
from vdlab.maneuvers import OpenLoop, Sine, Step, Table, load_maneuver, loads_maneuver, to_inputs
from vdlab.sim import inputs as layout

TOL = dict(rel=1e-12, abs=1e-15)

FILE = """
[maneuver]
name = "demo"
description = "a demo"
duration = "4 s"
initial_speed = "72 km/h"
initial_gear = 3

[steering_wheel]
type = "sine"
amplitude = "10 deg"
frequency = "0.5 Hz"
start = "1 s"
cycles = 1

[brake]
type = "step"
time = "2 s"
to = "40 %"
"""


def test_file_read_to_si():
    man = loads_maneuver(FILE)
    assert (man.name, man.description, man.initial_gear) == ("demo", "a demo", 3)
    assert man.duration == pytest.approx(4.0, **TOL)
    assert man.initial_speed == pytest.approx(20.0, **TOL)  # 72 km/h / 3.6
    assert man.steering_wheel == Sine(amplitude=math.radians(10), frequency=0.5, start=1.0, cycles=1)
    assert man.brake == Step(time=2.0, to_value=0.4)


def test_file_round_trip_equals_python_declaration(tmp_path):
    path = tmp_path / "demo.toml"
    path.write_text(FILE)
    from_file = load_maneuver(path)
    by_hand = OpenLoop(steering_wheel={"type": "sine", "amplitude": "10 deg", "frequency": "0.5 Hz", "start": 1,
                                       "cycles": 1},
                       brake=Step(time=2.0, to_value=0.4), duration="4 s", initial_speed="72 km/h", initial_gear=3,
                       name="demo", description="a demo")
    assert from_file == by_hand
    a, _ = to_inputs(from_file, 4.0, 1e-3)
    b, _ = to_inputs(by_hand, 4.0, 1e-3)
    assert np.array_equal(a, b)


def test_to_inputs_layout_and_sharp_step():
    man = loads_maneuver(FILE)
    table, dt = to_inputs(man, 4.0, 1e-3)
    assert table.shape == (layout.N_TABLE_ROWS, 4002) and dt == 1e-3  # 0..4 s inclusive plus one sample past
    k = np.arange(table.shape[1])
    t = k * 1e-3
    sw = np.where((t >= 1) & (t < 3), math.radians(10) * np.sin(np.pi * (t - 1)), 0.0)
    assert table[layout.IN_STEERING_WHEEL] == pytest.approx(sw, abs=1e-15)
    # the step jumps between two adjacent samples: at the sample grid = the integration step
    assert table[layout.IN_BRAKE, 1999] == 0.0 and table[layout.IN_BRAKE, 2000] == pytest.approx(0.4)
    assert np.all(table[layout.IN_GEAR] == 3)  # no gear signal: the initial gear is held
    assert np.all(table[layout.IN_ROAD_FRICTION] == 1.0) and np.all(table[layout.IN_THROTTLE] == 0.0)
    # a new smooth piece starts at each corner and jump: the sine's start and end, the brake's step
    assert list(np.flatnonzero(table[layout.IN_NEW_PIECE])) == [1000, 2000, 3000]
    off_grid = OpenLoop(steering_wheel=Step(time=0.10005, to_value=0.1), duration=0.2)
    assert list(np.flatnonzero(to_inputs(off_grid, 0.2, 1e-3)[0][layout.IN_NEW_PIECE])) == [101]  # the next sample
    # a measured trace (a point every 2 ms) is a sampled curve: its points are not corners to start afresh at
    t = np.arange(0.0, 1.0, 2e-3)
    measured = OpenLoop(steering_wheel=Table(tuple(t), tuple(0.1 * np.sin(3 * t))), duration=1.0)
    assert not to_inputs(measured, 1.0, 1e-3)[0][layout.IN_NEW_PIECE].any()


def test_gear_signal_rounded_to_integers():
    man = OpenLoop(gear={"type": "ramp", "start": 0, "end": 4, "from": 1, "to": 5}, duration=4)
    table, _ = to_inputs(man, 4.0, 0.01)
    g = table[layout.IN_GEAR]
    assert np.array_equal(g, np.round(g)) and g[0] == 1 and g[-1] == 5
    assert g[100] == 2 and g[160] == 3  # 1 + t: 2.0 at 1 s, 2.6 at 1.6 s rounds to 3


def test_pedal_out_of_range_names_channel():
    with pytest.raises(InputError) as info:
        to_inputs(OpenLoop(throttle={"type": "ramp", "start": 0, "end": 1, "to": 1.5}), 2.0, 0.01)
    assert info.value.problems[0].path == "throttle" and "at most 1" in info.value.problems[0].message


def test_catalogue_lists_shipped_files_and_applies_values():
    assert {"sine_steer_80", "step_steer", "straight_braking", "coast_down"} <= set(m.list())
    bench = m.get("sine_steer_80")
    assert bench.duration == 10.0 and bench.initial_speed == pytest.approx(80 / 3.6, **TOL)
    changed = m.get("sine_steer_80", initial_speed="100 km/h", steering_wheel={"amplitude": "5 deg"})
    assert changed.initial_speed == pytest.approx(100 / 3.6, **TOL)
    assert changed.steering_wheel.amplitude == pytest.approx(math.radians(5), **TOL)
    assert changed.steering_wheel.frequency == bench.steering_wheel.frequency  # the rest of the table kept
    with pytest.raises(InputError, match="did you mean 'sine_steer_80'"):
        m.get("sine_steer80")
    with pytest.raises(InputError, match="did you mean 'initial_speed'"):
        m.get("sine_steer_80", initial_sped=3)


def test_python_constructors_derive_from_files():
    s = m.sine_steer(amplitude="2 deg", frequency="1 Hz", speed="60 km/h", cycles=2)
    assert s.steering_wheel.end == pytest.approx(3.0, **TOL)  # start 1 s + 2 cycles at 1 Hz
    assert s.initial_speed == pytest.approx(60 / 3.6, **TOL)
    b = m.straight_braking(pedal=0.5, start=2.0)
    assert (b.brake.start, b.brake.end, b.brake.to_value, b.clutch.time) == pytest.approx((2.0, 2.15, 0.5, 2.0))
    assert m.step_steer(angle="10 deg", rate="200 deg/s").steering_wheel.end == pytest.approx(1.05, **TOL)
    assert m.coast_down(speed="50 km/h", duration=5).clutch.value_ == 1.0


def test_resolve_by_name_path_and_object(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text(FILE)
    assert m.resolve("coast_down").name == "coast_down"
    assert m.resolve(str(path)).name == "demo"
    man = OpenLoop()
    assert m.resolve(man) is man
    with pytest.raises(InputError, match="no such maneuver file"):
        m.resolve(str(tmp_path / "nope.toml"))


@pytest.mark.parametrize("text, path, words", [
    ('[maneuver]\nnmae = "x"\n', "maneuver.nmae", "did you mean 'name'"),
    ('[steering]\ntype = "sine"\n', "steering", "did you mean 'steering_wheel'"),
    ('[maneuver]\nduration = "3 m"\n', "maneuver.duration", "expected a time (s) (line 2)"),
    ('[maneuver]\nduration = -1\n', "maneuver.duration", "greater than 0"),
    ('[maneuver]\ninitial_speed = "fast"\n', "maneuver.initial_speed", "cannot read"),
    ('[maneuver]\ninitial_gear = 2.5\n', "maneuver.initial_gear", "integer gear"),
    ('[maneuver]\nname = 3\n', "maneuver.name", "expected text"),
    ('[brake]\ntype = "step"\ntime = 1\nto = "2 deg"\n', "brake.to", "line 4"),
    ('[throttle]\ntype = "ramp"\nstart = 0\nto = 1\nrat = 2\n', "throttle.rat", "did you mean 'rate'"),
    ('[throttle]\ntype = "stp"\n', "throttle.type", "did you mean 'step'"),
])
def test_bad_file_names_key_and_line(text, path, words):
    with pytest.raises(InputError) as info:
        loads_maneuver(text, source="bad.toml")
    assert info.value.source == "bad.toml"
    assert any(p.path == path and words in p.message for p in info.value.problems), info.value.problems


def test_not_toml_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="not valid TOML"):
        loads_maneuver("[maneuver\n")
    with pytest.raises(InputError, match="cannot read"):
        load_maneuver(tmp_path / "missing.toml")


def test_every_shipped_file_loads_and_samples():
    for entry in m.describe():
        if entry.kind != "open_loop":  # standard maneuvers are runners, tested on their own
            continue
        man = entry.build()
        table, _ = to_inputs(man, man.duration, 1e-2)
        assert np.all(np.isfinite(table)), entry.name
        assert entry.description
