"""Reading measured logs: units, and a clear error for every malformed log (column, row, value)."""

import numpy as np
import pytest

from vdlab.errors import InputError
from vdlab.fitting import COAST_DOWN_COLUMNS, HANDLING_COLUMNS, parse_log, read_log

ROWS = "\n".join(f"{0.1 * i},{100 - i}" for i in range(12))


def test_units_in_a_row_or_in_the_names_are_converted_to_si():
    a = parse_log("time,speed\ns,km/h\n" + ROWS, COAST_DOWN_COLUMNS, 10)
    b = parse_log("Time [s],Speed (km/h)\n" + ROWS, COAST_DOWN_COLUMNS, 10)
    c = parse_log("time,speed\n" + ROWS, COAST_DOWN_COLUMNS, 10)  # no unit: SI
    assert a["speed"][0] == pytest.approx(100 / 3.6) and np.array_equal(a["speed"], b["speed"])
    assert c["speed"][0] == 100.0 and "grade" not in a and len(a) == 12


def test_angles_in_degrees():
    text = "time,speed,ay,yaw_rate,steering_wheel_angle\ns,m/s,m/s^2,deg/s,deg\n" + \
        "\n".join(f"{i},20,1,{i},90" for i in range(10))
    log = parse_log(text, HANDLING_COLUMNS, 10)
    assert log["steering_wheel_angle"][0] == pytest.approx(np.pi / 2)
    assert log["yaw_rate"][3] == pytest.approx(np.radians(3.0))


@pytest.mark.parametrize("text, where, what", [
    ("time,velocity\n" + ROWS, "speed", "missing column 'speed'"),
    ("time,speed\ns,kg\n" + ROWS, "speed", "unit 'kg'"),
    ("time,speed\n" + ROWS.replace("0.30000000000000004,97", "0.2,97"), "time, row 5", "does not rise"),
    ("time,speed\n" + ROWS.replace(",97", ",nan"), "speed, row 5", "'nan'"),
    ("time,speed\n" + ROWS.replace(",97", ","), "speed, row 5", "expected a finite number"),
    ("time,speed\n" + ROWS.replace(",97", ",fast"), "speed, row 5", "'fast'"),
    ("time,speed\n0,20\n1,19\n", "", "2 rows of values, expected at least 10"),
    ("", "", "the log is empty"),
])
def test_malformed_logs_name_the_column_and_value(text, where, what):
    with pytest.raises(InputError) as info:
        parse_log(text, COAST_DOWN_COLUMNS, 10, source="log.csv")
    problem = info.value.problems[0]
    assert problem.path == where and what in problem.message
    assert info.value.source == "log.csv"


def test_a_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError):
        read_log(tmp_path / "none.csv", COAST_DOWN_COLUMNS, 10)
