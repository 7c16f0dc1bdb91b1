"""Without the new K&C data (switched off, or cleared), two library cars run as they did before it existed, bit
for bit.

``tests/data/kc_defaults_reference.npz`` holds the run below (steer, then braking) of the compact hatchback
(Pacejka '89 tires) and the city car (Dugoff tires), every channel at 10 Hz, as commit 54189a2 (the last one
without caster, track-change and wheel-movement curves, kinematic tables, longitudinal-force and wheel-centre
compliances) computed it. The same runs today must give the same floats in every channel the reference has:
the new data add channels, packed slots and scratch slots, but no operation on the path of a car without them
(the hatchback's Pacejka '89 tires to round-off since their kernel has its own elementary functions:
``conftest.assert_reproduces``).
"""

from pathlib import Path

import numpy as np
import pytest

import vdlab
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Ramp, Table
from vdlab.params.schema import kc_cleared, kc_off

REFERENCE = Path(__file__).parents[1] / "data" / "kc_defaults_reference.npz"


@pytest.mark.parametrize("cleared", [False, True])
@pytest.mark.parametrize("car", ["compact_hatchback", "city_car"])
def test_a_car_without_the_new_kc_data_runs_as_before(car, cleared, assert_reproduces):
    ref = np.load(REFERENCE)
    names = list(ref[car + "_channels"])
    # switched off: the library car's K&C data kept but unused; cleared: every coefficient zero, the switch on
    vehicle = vdlab.load_vehicle(car).with_changes(kc_cleared() if cleared else kc_off())
    man = OpenLoop(steering_wheel=Ramp(start=0.2, end=0.7, to_value=0.7),
                   brake=Table((0.0, 1.0, 1.1, 3.0), (0.0, 0.0, 0.6, 0.6)), initial_speed=25.0, duration=2.0,
                   name="reference")
    df = vdlab.simulate(vehicle, man, dt=1e-3, output_rate=10.0).df
    assert np.array_equal(df.index.to_numpy(), ref[car + "_time"])
    assert df["brake_pedal"].max() > 0.5 and abs(df["yaw_rate"]).max() > 0.05  # it does steer and brake
    # the same floats, or the same to round-off through Pacejka '89 tires (conftest.assert_reproduces)
    assert_reproduces(vehicle, df[names].to_numpy(), ref[car], names)

