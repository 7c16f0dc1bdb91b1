"""Unit parsing: strings with units convert to SI exactly as pint defines them."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vdlab.units import UnitError, to_si, to_si_list

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)

# (unit written by a user, SI unit, factor to SI): exact definitions (SI brochure, 9th ed.)
CONVERSIONS = [
    ("km/h", "m/s", 1 / 3.6),
    ("deg", "rad", math.pi / 180),
    ("rpm", "rad/s", 2 * math.pi / 60),
    ("kN/m", "N/m", 1e3),
    ("bar", "Pa", 1e5),
    ("mm", "m", 1e-3),
    ("g", "kg", 1e-3),
    ("kN", "N", 1e3),
    ("%", "1", 1e-2),
]


@settings(max_examples=60, deadline=None)
@given(value=finite, case=st.sampled_from(CONVERSIONS))
def test_unit_strings_convert_by_their_definition(value, case):
    unit, si, factor = case
    text = f"{value!r} {unit}"
    assert to_si(text, si) == pytest.approx(value * factor, rel=1e-12, abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(value=finite)
def test_plain_numbers_are_si(value):
    assert to_si(value, "m/s") == value
    assert to_si(repr(value), "m/s") == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text, unit, expected", [
    ("90 km/h", "m/s", 25.0),
    ("6000 rpm", "rad/s", 200 * math.pi),
    ("30 kN/m", "N/m", 30000.0),
    ("2.5 deg", "rad", 2.5 * math.pi / 180),
    ("0.35 kg*m^2", "kg*m^2", 0.35),
    ("81 GPa", "Pa", 81e9),
])
def test_examples_from_the_manual(text, unit, expected):
    assert to_si(text, unit) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("value, unit, fragment", [
    ("90 kg", "m/s", "expected a speed (m/s)"),
    ("abc", "m", "cannot read 'abc'"),
    ("60 %", "m", "expected a length"),
    ("nan", "m", "finite"),
    (True, "m", "expected a number"),
    ([1, 2], "m", "expected a number"),
    ("", "m", "empty"),
])
def test_bad_values_name_what_was_expected(value, unit, fragment):
    with pytest.raises(UnitError, match=None) as info:
        to_si(value, unit)
    assert fragment in str(info.value)


# -- the strict grammar: text is parsed, never evaluated -------------------------------------------

@pytest.mark.parametrize("text, unit, fragment", [
    ("1/0 kg", "kg", "'/' where a unit name should be"),  # pint: ZeroDivisionError
    ("10**400 kg", "kg", "'^' where a unit name should be"),  # pint: OverflowError
    ("(80 km/h", "m/s", "expected a number and a unit"),  # pint: TokenError
    ("1 " + "*".join(["m"] * 1500), "m", "at most 100 characters"),  # pint: RecursionError
    ("9**9**9 s", "s", "'^' where a unit name should be"),  # pint: hangs
    ("0,55 m", "m", "use a decimal point: 0.55 m"),  # pint: 0 m
    ("2,3 bar", "Pa", "use a decimal point: 2.3 bar"),  # pint: 23 bar
    ("80,5 km/h", "m/s", "use a decimal point: 80.5 km/h"),  # pint: 805 km/h
    ("2 3", "1", "'3' where a unit name should be"),  # pint: 6
    ("1.2.3 m", "m", "unexpected character '.'"),  # pint: 0.36 m
    ("1_000 kg", "kg", "unexpected character '_'"),
    ("1 m + 2 m", "m", "unexpected '+'"),
    ("3 m * 2", "m", "'2' where a unit name should be"),
    ("kg", "kg", "expected a number"),
    ("2 pi", "1", "unknown unit 'pi'"),  # a constant, not a unit
    ("1 m^12", "m^12", "exponent 12"),
    ("1 ((((m))))", "m", "nested more than 2 deep"),
    ("1 " + "*".join(["m"] * 13), "m^13", "13 unit names"),
    ("5 m/", "m", "the unit ends where a unit name should follow"),
    ("inf m", "m", "finite"),
    ("1e400 m", "m", "finite"),
    ("1e306 km", "m", "finite"),  # finite text, infinite in SI
])
def test_malformed_quantities_are_input_errors(text, unit, fragment):
    with pytest.raises(UnitError) as info:
        to_si(text, unit)
    assert fragment in str(info.value)


@pytest.mark.parametrize("text, unit, expected", [
    ("-3.5e2 mm", "m", -0.35),
    (".5 m", "m", 0.5),
    ("5. m", "m", 5.0),
    ("+1E3 N", "N", 1000.0),
    ("90km/h", "m/s", 25.0),
    ("1 N·m", "N*m", 1.0),
    ("1 N m", "N*m", 1.0),
    ("3 m²", "m^2", 3.0),
    ("2 s⁻¹", "1/s", 2.0),
    ("2 1/s", "1/s", 2.0),
    ("9.81 m/s**2", "m/s^2", 9.81),
    ("1 kg*m^2/(s^2*rad)", "N*m/rad", 1.0),
    ("5 µm", "m", 5e-6),
    ("50 ‰", "1", 0.05),
    ("1000 N/deg", "N/rad", 1000 * 180 / math.pi),
])
def test_the_grammar_reads_the_usual_spellings(text, unit, expected):
    assert to_si(text, unit) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("text, unit, fragment", [
    ("30 deg", "1", "(an angle), expected a dimensionless number"),  # pint counts the radian as 1
    ("30 %", "rad", "expected an angle"),
    ("5 Hz", "rad/s", "expected an angular speed"),  # 5 Hz is 31.4 rad/s, not 5
])
def test_angles_are_a_dimension_of_their_own(text, unit, fragment):
    with pytest.raises(UnitError) as info:
        to_si(text, unit)
    assert fragment in str(info.value)


def test_no_pint_expression_is_evaluated(monkeypatch):
    # only unit names reach pint: its expression evaluator is never called on user text
    from vdlab import units

    ureg = units.registry()

    def refuse(*args, **kwargs):
        raise AssertionError("pint's expression evaluator was called")

    monkeypatch.setattr(type(ureg), "parse_expression", refuse)
    units._parse.cache_clear()
    assert to_si("72.5 km/h", "m/s") == pytest.approx(72.5 / 3.6, rel=1e-12)
    assert to_si("1.5 kN*m/deg", "N*m/rad") == pytest.approx(1500 * 180 / math.pi, rel=1e-12)


# -- lists ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    ("1000, 2000, 3000 rpm", [1000 * math.pi / 30, 2000 * math.pi / 30, 3000 * math.pi / 30]),
    ("100 rad/s, 2000 rpm", [100.0, 2000 * math.pi / 30]),
    ("1, 2.5e2", [1.0, 250.0]),
    ("7", [7.0]),
])
def test_lists_give_the_unit_once_or_after_every_number(text, expected):
    assert to_si_list(text, "rad/s") == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("text, fragment", [
    ("1000, 2000, 3000, rpm", "item 3 of '1000, 2000, 3000, rpm' is 'rpm', not a number"),
    ("1000, 2000,", "item 2 of '1000, 2000,' is empty (a trailing comma)"),
    ("1000,, 2000", "item 1 of '1000,, 2000' is empty"),
    ("1,5, 2,5 rad/s", "a comma between digits ('1,5'); write a decimal point ('1.5')"),
    ("100 rad/s, 200, 300 rpm", "give the unit once"),
    ("", "empty string"),
    ("1, 2 kg", "item 0: '1 kg' has the unit kg"),
])
def test_malformed_lists_name_the_item(text, fragment):
    with pytest.raises(UnitError) as info:
        to_si_list(text, "rad/s")
    assert fragment in str(info.value)


# -- conversions kept across processes (units._kept) --------------------------------------------------------

_CHILD = """
import json, sys
from vdlab.units import UnitError, to_si
out = {"values": [to_si(t, u) for t, u in json.loads(sys.argv[1])]}
out["pint"] = "pint" in sys.modules
try:
    to_si("80 km/h", "N")
except UnitError as exc:
    out["error"] = str(exc)
print(json.dumps(out))
"""


def _child(tmp_path, strings, **env):
    import json
    import os
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(strings)], capture_output=True, text=True,
                         env={**os.environ, "VDLAB_CACHE_DIR": str(tmp_path), **env}, timeout=120, check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_a_conversion_made_once_is_read_later_without_pint(tmp_path):
    strings = [["80 km/h", "m/s"], ["25 deg", "rad"], ["26.7 kN/m", "N/m"], ["1.5 bar", "Pa"]]
    import json

    first = _child(tmp_path, strings)
    assert first["pint"]  # the first process converts with pint and keeps what it found
    files = list(tmp_path.glob("units-*.json"))
    assert len(files) == 1
    second = _child(tmp_path, strings)
    # the same floats, to the bit (JSON keeps a float's shortest repr), and pint never imported for them ...
    assert second["values"] == first["values"] == [80 / 3.6, 25 * math.pi / 180, 26700.0, 1.5e5]
    # ... but a wrong unit is still explained by pint, every time: failures are never kept
    assert "expected a force" in second["error"] and second["error"] == first["error"]
    assert set(json.loads(files[0].read_text())) == {f"{u}\n{t}" for t, u in strings}
    assert not second["pint"]


def test_a_damaged_or_hostile_file_is_ignored(tmp_path):
    strings = [["80 km/h", "m/s"]]
    _child(tmp_path, strings)
    path = next(tmp_path.glob("units-*.json"))
    for text in ("{not json", "[1, 2]", '{"m/s\\n80 km/h": "1e400"}', '{"m/s\\n80 km/h": NaN}'):
        path.write_text(text)
        assert _child(tmp_path, strings)["values"] == [80 / 3.6]  # converted again, not read from the file
    path.write_text('{"m/s\\n80 km/h": 12345.0}')  # a planted value is served: the file is the user's own cache
    assert _child(tmp_path, strings, VDLAB_UNIT_CACHE="0")["values"] == [80 / 3.6]  # ... unless switched off


_THREADS = """
import json, sys, threading
from vdlab.units import to_si
errors, values = [], {}
def convert(k):
    try:
        for j in range(20):
            values[(k, j)] = to_si(f"{k}.{j} km/h", "m/s")
    except Exception as exc:  # noqa: BLE001 - what the test looks for
        errors.append(repr(exc))
threads = [threading.Thread(target=convert, args=(k,)) for k in range(8)]
[t.start() for t in threads]
[t.join() for t in threads]
print(json.dumps({"errors": errors, "n": len(values)}))
"""


def test_threads_converting_at_once_keep_every_conversion(tmp_path):
    import json
    import os
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", _THREADS], capture_output=True, text=True, timeout=120, check=True,
                         env={**os.environ, "VDLAB_CACHE_DIR": str(tmp_path)})
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out == {"errors": [], "n": 160}  # the app's request threads convert side by side
    kept = json.loads(next(tmp_path.glob("units-*.json")).read_text())
    assert len(kept) == 160 and kept["m/s\n3.7 km/h"] == 3.7 / 3.6
