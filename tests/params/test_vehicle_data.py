"""The vehicle data module: loading, validation messages, changes, derived values."""

import math

import pytest

import vdlab
from vdlab.errors import InputError
from vdlab.params import iter_parameters, load_vehicle, loads_vehicle
from vdlab.params.derived import G

LIB = vdlab.load_vehicle("compact_hatchback")


def _problems(changes):
    with pytest.raises(InputError) as info:
        LIB.with_changes(changes)
    return [str(p) for p in info.value.problems]


def test_default_vehicle_loads_in_si():
    g = LIB.data.general
    assert g.mass == 1380.0
    assert LIB.data.engine.idle_speed == pytest.approx(800 * 2 * math.pi / 60)
    assert LIB.data.suspension.front.spring_rate == 25e3
    assert LIB.data.steering.max_steering_wheel_angle == pytest.approx(math.radians(400))


def test_static_axle_loads_equal_the_hand_calculation():
    # moment balance about the rear axle: Fz_front = m g l2 / L (exact, so 1e-12)
    g = LIB.data.general
    d = LIB.derived
    assert d.static_axle_load_front == pytest.approx(g.mass * G * g.cg_to_rear_axle / g.wheelbase, rel=1e-12)
    assert d.static_axle_load_front + d.static_axle_load_rear == pytest.approx(g.mass * G, rel=1e-12)
    assert sum(d.static_wheel_loads) == pytest.approx(g.mass * G, rel=1e-12)


def test_derived_stiffness_and_frequency_by_hand():
    g = LIB.data.general
    s = LIB.data.suspension.front
    d = LIB.derived
    # two springs at half-track: K = k t^2 / 2
    assert d.roll_stiffness_springs_front == pytest.approx(25e3 * g.track_front ** 2 / 2, rel=1e-12)
    # anti-roll bar: G I0 / Lb * t^2 / lb^2
    bar = 80e9 * 1.03e-8 / 1.0 * g.track_front ** 2 / 0.25 ** 2
    assert d.roll_stiffness_bar_front == pytest.approx(bar, rel=1e-12)
    # ride rate: spring in series with the 220 kN/m tire; corner sprung mass = Fz/g - mu
    ride = 25e3 * 220e3 / (25e3 + 220e3)
    ms = d.static_axle_load_front / 2 / G - g.unsprung_mass_front
    assert d.ride_frequency_front == pytest.approx(math.sqrt(ride / ms) / (2 * math.pi), rel=1e-12)
    assert d.static_stability_factor == pytest.approx((g.track_front + g.track_rear) / 2 / (2 * g.cg_height))
    # roll centre from the transversal bar: h_b (t/2) / b
    assert d.roll_center_height_front == pytest.approx(s.transversal_bar_height * g.track_front / 2
                                                       / s.transversal_bar_length)
    # peak power of the table: 250 N m at 3500 rpm is below 210 N m at 5000 rpm (110 kW)
    assert d.max_power == pytest.approx(110.9e3, rel=0.01)


def test_with_changes_returns_a_validated_copy():
    stiffer = LIB.with_changes({"suspension.front.spring_rate": "30 kN/m"})
    assert stiffer.data.suspension.front.spring_rate == 30e3
    assert LIB.data.suspension.front.spring_rate == 25e3  # the original is unchanged
    assert stiffer != LIB
    one = LIB.with_changes({"suspension.fl.spring_rate": "31 kN/m"})
    assert one.data.suspension.corner("fl").spring_rate == 31e3
    assert one.data.suspension.corner("fr").spring_rate == 25e3
    assert one.get("suspension.fl.spring_rate") == 31e3


def test_changes_leave_the_base_and_its_nested_lists_untouched():
    """with_changes edits a fresh plain dict: a change of one table (a list) or one value never reaches the base
    vehicle or the next variant made from it."""
    before = LIB.to_dict()
    curve = list(LIB.data.engine.torque_curve_torque)
    scaled = LIB.with_changes({"engine.torque_curve_torque": [1.1 * t for t in curve]})
    assert list(scaled.data.engine.torque_curve_torque) == pytest.approx([1.1 * t for t in curve], rel=1e-15)
    assert LIB.to_dict() == before and list(LIB.data.engine.torque_curve_torque) == curve
    assert LIB.with_changes({"general.mass": 1400.0}).data.engine.torque_curve_torque == \
        LIB.data.engine.torque_curve_torque


def test_equal_data_are_equal_vehicles_and_any_change_is_seen(tmp_path):
    """Equality is by content: the same data (another load, a change back to the value) are equal; a change of
    one bit of one value, or a tire file that resolves to another file, is not."""
    import shutil

    suv = vdlab.load_vehicle("suv")
    assert suv == vdlab.load_vehicle("suv") and LIB == LIB.with_changes({"general.mass": LIB.data.general.mass})
    nudged = math.nextafter(LIB.data.general.mass, math.inf)
    assert LIB != LIB.with_changes({"general.mass": nudged})
    assert LIB.with_changes({"suspension.fl.spring_rate": 25e3}) != LIB  # an override, even of the same value
    import numpy as np  # an override keeps its raw value, which may be numpy's (a sweep's values)

    assert LIB.with_changes({"suspension.fl.spring_rate": np.int64(30000)}) == \
        LIB.with_changes({"suspension.fl.spring_rate": np.int64(30000)})
    assert LIB.with_changes({"suspension.fl.spring_rate": np.float64(3e4)}) != LIB
    # the same tire file named from another folder is the same vehicle; a copy of the file elsewhere is not
    name = suv.data.tire.front.tir_file  # tires/<file>.tir, relative to the library folder
    folder, file = name.split("/")
    text = (suv.base_dir / "suv.toml").read_text(encoding="utf-8")
    assert text.count(f'"{name}"') == 2
    assert loads_vehicle(text.replace(f'"{name}"', f'"{file}"'), base_dir=suv.base_dir / folder) == suv
    shutil.copytree(suv.base_dir / folder, tmp_path / folder)
    assert type(suv)(data=suv.data, base_dir=tmp_path) != suv


def test_vehicle_is_immutable():
    with pytest.raises(Exception):
        LIB.data.general.mass = 1.0


def test_round_trip(tmp_path):
    path = LIB.save(tmp_path / "car.toml")
    again = load_vehicle(path)
    assert again == LIB
    assert again.flat() == LIB.flat()


# -- every bad-input case of the vehicle data, with its message ---------------

@pytest.mark.parametrize("changes, path, fragment", [
    ({"general.mass": -3}, "general.mass", "expected a value greater than 0 kg"),
    ({"general.mass": 0}, "general.mass", "greater than 0"),
    ({"suspension.front.spring_rate": "-5 kN/m"}, "suspension.front.spring_rate", "greater than 0"),
    ({"general.wheelbase": 3.0}, "general", "differs from wheelbase"),
    ({"general.product_inertia_xz": 5000}, "general", "not positive definite"),
    ({"tire.front.loaded_radius": 0.4}, "tire.front", "must be less than unloaded_radius"),
    ({"engine.torque_curve_speed": [100, 300, 200, 400, 500, 600, 650, 660, 680]}, "engine",
     "engine speeds must be increasing"),
    ({"general.cg_height": 1.6}, "general", "not below the vehicle height"),
    ({"suspension.front.sprng_rate": 1}, "suspension.front.sprng_rate", "did you mean 'spring_rate'"),
    ({"general.mass": "90 km/h"}, "general.mass", "expected a mass (kg)"),
    ({"suspension.fl.spring_rate": "abc"}, "suspension.fl.spring_rate", "cannot read 'abc'"),
    ({"tire.front.model": "pacejka"}, "tire.front.model", "expected 'dugoff', 'pacejka89' or 'mf'"),
])
def test_bad_values_name_field_value_and_expectation(changes, path, fragment):
    problems = _problems(changes)
    assert any(p.startswith(path + ":") and fragment in p for p in problems), problems




def _text_with(replace_from: str, replace_to: str) -> str:
    from vdlab.params.vehicle import library_path

    text = (library_path() / "compact_hatchback.toml").read_text()
    assert replace_from in text
    return text.replace(replace_from, replace_to, 1)


def test_unknown_key_in_a_file_suggests_the_right_one(tmp_path):
    text = _text_with('mass = "1380 kg"', 'mass = "1380 kg"\nwheelbse = 2.6')
    with pytest.raises(InputError) as info:
        loads_vehicle(text)
    assert "general.wheelbse: unknown key 'wheelbse' (did you mean 'wheelbase'?)" in str(info.value)


def test_missing_required_key_is_named_with_its_description():
    text = _text_with('cg_height = "0.55 m"\n', "")
    with pytest.raises(InputError) as info:
        loads_vehicle(text)
    assert "general.cg_height: required key missing: Height of the centre of gravity" in str(info.value)


def test_every_problem_is_reported_at_once():
    text = _text_with('mass = "1380 kg"', 'mass = "-1 kg"').replace('frontal_area = "2.20 m^2"',
                                                                     'frontal_area = "2.2 m"')
    with pytest.raises(InputError) as info:
        loads_vehicle(text)
    paths = [p.path for p in info.value.problems]
    assert "general.mass" in paths and "resistances.frontal_area" in paths


def test_invalid_toml_names_the_line():
    with pytest.raises(InputError) as info:
        loads_vehicle("[general]\nmass = 1380\nwheelbase = = 2\n", source="car.toml")
    assert "not valid TOML" in str(info.value) and "line 3" in str(info.value)


def test_missing_tir_file_is_named(tmp_path):
    text = _text_with('[tire.front]\nmodel = "pacejka89"', '[tire.front]\nmodel = "mf"\ntir_file = "nope.tir"')
    with pytest.raises(InputError) as info:
        loads_vehicle(text, base_dir=tmp_path)
    assert "tire.front.tir_file: the tire file 'nope.tir' does not exist" in str(info.value)


def test_unknown_vehicle_suggests_a_library_name():
    with pytest.raises(InputError) as info:
        load_vehicle("compact_hatchbak")
    assert "did you mean 'compact_hatchback'" in str(info.value)


def test_every_parameter_is_declared_with_description_and_unit():
    params = list(iter_parameters())
    assert len(params) >= 100
    for p in params:
        assert p.description, p.path
        if p.unit is not None and p.typical is not None:
            lo, hi = p.typical
            assert lo < hi, p.path
    # every value of the default vehicle is a declared parameter (one source of truth)
    declared = {p.path for p in params}
    for path in LIB.flat():
        assert path in declared, path
