"""An optional table can be cleared again: setting it to None gives the vehicle without it (the length check
belongs to the table, not to None), and a table too short is still a one-line error naming the field."""

import pytest

import vdlab
from vdlab.errors import InputError


def test_an_optional_curve_is_cleared_by_none_and_a_short_one_is_refused():
    car = vdlab.load_vehicle("compact_hatchback")  # the library car has a power-assist table
    assert car.data.steering.assist_torque is not None
    cleared = car.with_changes({"steering.assist_input_torque": None, "steering.assist_speed": None,
                                "steering.assist_torque": None})
    assert cleared.data.steering.assist_torque is None and cleared.data.steering.assist_speed is None
    with pytest.raises(InputError, match=r"steering\.geometry_inner: .*at least 2 items"):
        car.with_changes({"steering.geometry_inner": [0.1], "steering.geometry_outer": [0.1]})
