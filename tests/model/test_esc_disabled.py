"""With the ESC off, a library run is what it was before the ESC existed, bit for bit.

``tests/data/esc_disabled_reference.csv`` holds the run below (steer, then full braking with the ABS cycling)
as commit d87d454, the last one without the ESC, computed it, every value written as the shortest decimal that
reads back to the same float64. The same run with ``brakes.esc_enabled = false`` must give the same floats:
the ESC adds channels, run-data and scratch slots, but no operation on the path of a car without it (the
sedan's Pacejka '89 tires to round-off since their kernel has its own elementary functions:
``conftest.assert_reproduces``).
"""

from pathlib import Path

import numpy as np

import vdlab
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Ramp, Table
from vdlab.params.schema import kc_off

REFERENCE = Path(__file__).parents[1] / "data" / "esc_disabled_reference.csv"


def test_esc_off_reproduces_the_run_from_before_the_esc(assert_reproduces):
    names = REFERENCE.read_text().split("\n", 1)[0].split(",")
    ref = np.loadtxt(REFERENCE, delimiter=",", skiprows=1)  # decimal to float64: correctly rounded, exact here
    # the reference predates the ESC, the aerodynamic side force (its slopes are zero in old files) and the
    # K&C data
    car = vdlab.load_vehicle("midsize_sedan").with_changes({**kc_off(),
        "brakes.esc_enabled": False, "resistances.side_force_slope": 0.0, "resistances.yaw_moment_slope": 0.0,
        "resistances.roll_moment_slope": 0.0})
    man = OpenLoop(steering_wheel=Ramp(start=0.2, end=0.7, to_value=0.7),
                   brake=Table((0.0, 1.0, 1.1, 3.0), (0.0, 0.0, 0.9, 0.9)), initial_speed=25.0, duration=2.5,
                   name="reference")
    df = vdlab.simulate(car, man, dt=1e-3, output_rate=50.0).df
    assert ref[:, names.index("abs_factor_fl")].min() < 0.9  # the reference run does cycle the ABS
    assert np.array_equal(df.index.to_numpy(), ref[:, 0])
    # the same floats, or the same to round-off through Pacejka '89 tires (conftest.assert_reproduces)
    assert_reproduces(car, df[names[1:]].to_numpy(), ref[:, 1:], names[1:])
    assert (df["esc_active"] == 0.0).all() and (df["esc_reference_yaw_rate"] == 0.0).all()
