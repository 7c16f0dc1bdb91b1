"""Answer expressions: only the small formula language is accepted, every value carries its unit, and no text
can reach Python's evaluator (hostile inputs are refused with a message, in bounded time)."""

from __future__ import annotations

import math
import time

import pytest

import vdlab
from vdlab.assignments import expressions as ex
from vdlab.assignments.quantities import THEORY, evaluate as theory_value
from vdlab.errors import InputError
from vdlab.units import magnitude_in

CAR = vdlab.load_vehicle("compact_hatchback")


class CarContext(ex.Context):
    """Theory and vehicle names on the library car; a fixed metric for sim names."""

    def theory(self, name, args):
        q = THEORY[name]
        value = theory_value(q, CAR, args)
        return value if q.unit == "choice" else ex._q(value, q.unit)

    def sim(self, key, metric):
        return ex._q(2.0, "s")

    def vehicle(self, path):
        return ex._q(float(CAR.get(path)), "kg" if path == "general.mass" else "m")


def value(text, unit):
    return magnitude_in(ex.evaluate(ex.parse_expression(text), CarContext()), unit)


def test_numbers_quantities_and_functions_with_units():
    assert value("2 * '10 km/h' + '1 m/s'", "m/s") == pytest.approx(2 * 10 / 3.6 + 1)
    assert value("sqrt('16 m^2')", "m") == pytest.approx(4.0)
    assert value("vehicle.general.mass * g", "N") == pytest.approx(1380 * 9.81)
    assert value("atan('5 %')", "deg") == pytest.approx(math.degrees(math.atan(0.05)))
    assert value("max(sim.a.t, '3 s') - min('1 s', '2 s')", "s") == pytest.approx(2.0)


def test_theory_calls_take_named_arguments_with_units_or_si_numbers():
    from vdlab.analysis import performance

    power = value("theory.road_load_power(speed='120 km/h')", "W")
    assert power == pytest.approx(float(performance.driving_resistance(CAR, 120 / 3.6)) * 120 / 3.6)
    assert value("theory.road_load_power(speed=33.333333333333336)", "W") == pytest.approx(power)  # bare: SI
    grade = value("theory.road_load_power(speed='120 km/h', grade='5 %')", "W")
    assert grade > power
    assert ex.evaluate(ex.parse_expression("theory.first_locking_axle(friction=0.8)"), CarContext()) in ("front", "rear")


@pytest.mark.parametrize("text, why", [
    ("__import__('os').system('true')", "names start with theory"),
    ("__import__('os')", "unknown function"),
    ("theory.__class__", "unknown theory quantity"),
    ("theory.max_speed.__class__", "theory.NAME"),
    ("(lambda: 1)()", "names start with theory"),
    ("lambda: 1", "not allowed"),
    ("[1, 2]", "not allowed"),
    ("{'a': 1}", "not allowed"),
    ("x if 1 else 2", "not allowed"),
    ("f'{1}'", "not allowed"),
    ("open('/etc/passwd')", "unknown function"),
    ("vdlab.load_vehicle", "names start with theory"),
    ("vdlab", "unknown name"),
    ("theory.skid_speed('50 m')", "named arguments"),
    ("theory.skid_speed(friction=1)", "needs radius"),
    ("theory.skid_speed(radius='50 m', speed=3)", "no argument 'speed'"),
    ("theory.max_sped", "did you mean 'max_speed'"),
    ("sim.only_key", "sim.KEY.METRIC"),
    ("1 +", "not a formula"),
    ("True", "not a number"),
    ("10000000000000000000", "too large"),
    ("", "expected an expression"),
])
def test_hostile_or_malformed_expressions_are_refused_with_a_reason(text, why):
    with pytest.raises(InputError, match="(?i)" + why.replace("(", r"\(").replace(")", r"\)")):
        ex.parse_expression(text)


def test_long_and_deep_expressions_are_refused_at_once():
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="characters long"):
        ex.parse_expression("1+" * 300 + "1")
    with pytest.raises(InputError, match="nests deeper"):
        ex.parse_expression("(" * 30 + "1" + ")" * 30 + "+" + "-" * 30 + "1")
    assert time.perf_counter() - t0 < 1.0


def test_huge_powers_and_divisions_by_zero_fail_as_input_errors_not_hangs():
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="exponent"):
        value("9 ** 9 ** 9", "1")
    with pytest.raises(InputError, match="cannot be computed|not finite"):
        value("1 / ('1 m' - '1 m')", "1/m")
    with pytest.raises(InputError, match="not finite|cannot be computed"):
        value("'1e300 m' * '1e300 m'", "m^2")
    assert time.perf_counter() - t0 < 1.0


def test_units_that_do_not_match_are_named():
    with pytest.raises(InputError, match="units do not match"):
        value("theory.max_speed + vehicle.general.mass", "m/s")
    with pytest.raises(Exception, match="cannot be given in kg"):
        value("theory.max_speed", "kg")
    with pytest.raises(InputError, match="expected a word"):
        value("theory.weighted_rms_acceleration(speed='20 m/s', road_class=3)", "m/s^2")


def test_dry_check_finds_unit_errors_without_running_anything():
    dry = ex.DryContext(lambda key, metric: "s", lambda path: "kg")
    good = ex.parse_expression("sim.run.coast_time * 2")
    assert ex.unit_problem(good, dry, "s", False, "q") is None
    bad = ex.unit_problem(ex.parse_expression("theory.max_speed"), dry, "s", False, "q")
    assert bad is not None and "cannot be given in s" in bad.message
    word = ex.unit_problem(ex.parse_expression("theory.first_locking_axle"), dry, "m", False, "q")
    assert word is not None and "asks for a number" in word.message
