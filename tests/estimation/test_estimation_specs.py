"""The specs file: what it accepts, and bad specs answered with the key, the value and what was expected."""

import math

import pytest

from vdlab import InputError
from vdlab.estimation import load_specs, parse_tire_size, specs_from

SPECS = {
    "name": "golf", "body_type": "hatchback", "drive": "front", "kerb_mass": "1380 kg", "length": "4.284 m",
    "width": "1.789 m", "height": "1.456 m", "wheelbase": "2.636 m", "track_front": "1.549 m",
    "track_rear": "1.520 m", "tire_size": "205/55 R16 91V", "max_power": "110 kW", "max_power_speed": "6000 rpm",
    "max_torque": "250 N*m", "max_torque_speed": "1500 rpm", "gear_count": 6, "final_drive_ratio": 3.94,
}


def _problems(changes, drop=()):
    raw = {k: v for k, v in {**SPECS, **changes}.items() if k not in drop}
    with pytest.raises(InputError) as exc:
        specs_from(raw)
    return {p.path: p.message for p in exc.value.problems}


def test_units_are_converted_to_si():
    s = specs_from(SPECS)
    assert s.max_power == 110e3 and s.kerb_mass == 1380.0
    assert s.max_power_speed == pytest.approx(6000 * math.pi / 30)


def test_tire_size_gives_radius_and_load_capacity():
    t = parse_tire_size("205/55 R16 91V")
    assert t.unloaded_radius == pytest.approx(16 * 0.0254 / 2 + 0.205 * 0.55)  # rim radius + sidewall, 0.316 m
    assert t.load_capacity == 615.0 and t.speed_symbol == "V"  # ISO 4000-1: load index 91 carries 615 kg
    assert parse_tire_size("195/65 R15C 100/98T").load_index == 100  # a reinforced van tire, single load first


@pytest.mark.parametrize("size", ["205/55 16", "205-55 R16 91V", "205/55 R16", "205/55 R16 200V", "905/55 R16 91V"])
def test_bad_tire_sizes_name_the_field(size):
    problems = _problems({"tire_size": size})
    assert list(problems) == ["tire_size"] and repr(size) in problems["tire_size"]


def test_missing_and_unknown_keys():
    problems = _problems({"kerb_mas": 1380}, drop=("kerb_mass",))
    assert "required key missing" in problems["kerb_mass"] and "[kg]" in problems["kerb_mass"]
    assert "did you mean 'kerb_mass'" in problems["kerb_mas"]


def test_unit_mistakes_and_bad_choices_name_field_value_and_expectation():
    problems = _problems({"kerb_mass": "1380 g", "max_power": "110 N*m", "drive": "rwd"})
    assert "1.38" in problems["kerb_mass"] and "unit mistake" in problems["kerb_mass"]
    assert "110 N*m" in problems["max_power"]
    assert "'rwd'" in problems["drive"] and "'front'" in problems["drive"]


def test_figures_that_do_not_fit_together():
    assert "exceeds max_power" in _problems({"max_torque": "400 N*m", "max_torque_speed": "4500 rpm"})["max_torque"]
    assert "must be below" in _problems({"max_torque_speed": "6500 rpm"})["max_torque_speed"]
    assert "either gear_ratios" in _problems({"gear_ratios": [3.6, 2.1, 1.4]})["gear_ratios"]
    assert "either gear_ratios" in _problems({}, drop=("gear_count",))["gear_ratios"]
    assert "must decrease" in _problems({"gear_ratios": [3.6, 3.8]}, drop=("gear_count",))["gear_ratios"]
    assert "30 to 70 %" in _problems({"front_axle_mass": "1100 kg"})["front_axle_mass"]


def test_specs_file_errors_name_the_file(tmp_path):
    path = tmp_path / "specs.toml"
    path.write_text('name = "x"\nkerb_mass = "heavy"\n', encoding="utf-8")
    with pytest.raises(InputError) as exc:
        load_specs(path)
    assert str(path) in str(exc.value) and "kerb_mass" in {p.path for p in exc.value.problems}
    path.write_text("name = \n", encoding="utf-8")
    with pytest.raises(InputError, match="not valid TOML"):
        load_specs(path)
