"""Estimated vehicles: complete, loadable, packable, every value with its provenance, and the targets met."""

import math

import pytest
from typer.testing import CliRunner

import vdlab
from vdlab import InputError
from vdlab.analysis import braking, roll
from vdlab.cli import app
from vdlab.estimation import estimate
from vdlab.estimation.methods import CLASS_VALUES, G

BASE = {
    "name": "golf", "body_type": "hatchback", "drive": "front", "kerb_mass": "1380 kg", "length": "4.284 m",
    "width": "1.789 m", "height": "1.456 m", "wheelbase": "2.636 m", "track_front": "1.549 m",
    "track_rear": "1.520 m", "tire_size": "205/55 R16 91V", "max_power": "110 kW", "max_power_speed": "6000 rpm",
    "max_torque": "250 N*m", "max_torque_speed": "1500 rpm", "max_torque_speed_end": "3500 rpm",
    "gear_ratios": [3.62, 2.12, 1.36, 1.03, 0.84, 0.69], "final_drive_ratio": 3.94, "drag_coefficient": 0.275,
}
VAN = {  # gear count only, no drag coefficient, no final drive: everything designed
    "name": "van", "body_type": "van", "drive": "front", "kerb_mass": "1550 kg", "front_axle_mass": "930 kg",
    "length": "4.406 m", "width": "1.794 m", "height": "1.823 m", "wheelbase": "2.682 m",
    "track_front": "1.541 m", "track_rear": "1.539 m", "tire_size": "195/65 R15C 95T", "max_power": "75 kW",
    "max_power_speed": "4200 rpm", "max_torque": "250 N*m", "max_torque_speed": "1500 rpm", "gear_count": 5,
}
ROADSTER = {  # rear drive, staggered tires, drag coefficient from the top speed
    "name": "roadster", "body_type": "roadster", "drive": "rear", "kerb_mass": "1090 kg", "length": "3.915 m",
    "width": "1.735 m", "height": "1.235 m", "wheelbase": "2.310 m", "track_front": "1.495 m",
    "track_rear": "1.505 m", "tire_size": "205/45 R17 88W", "tire_size_rear": "225/45 R17 91W",
    "max_power": "118 kW", "max_power_speed": "6000 rpm", "max_torque": "200 N*m", "max_torque_speed": "4600 rpm",
    "gear_ratios": [5.087, 2.991, 2.035, 1.594, 1.286, 1.0], "final_drive_ratio": 2.866, "top_speed": "214 km/h",
}
CASES = {"hatchback": BASE, "van": VAN, "roadster": ROADSTER}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    return request.param, estimate(CASES[request.param])


def _leaves(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}"


def test_the_written_file_loads_back_equal_and_packs(case, tmp_path):
    from vdlab.model.pack import pack_vehicle

    name, est = case
    path = est.save(tmp_path / f"{name}.toml")
    car = vdlab.load_vehicle(path)
    assert car == est.vehicle
    model = pack_vehicle(car)
    assert model is not None


def test_every_value_says_where_it_comes_from(case):
    _, est = case
    leaves = [p for p in _leaves(est.data) if not p.startswith("info.")]
    assert len(leaves) > 75 and set(leaves) == set(est.notes)
    text = est.toml()
    for path, note in est.notes.items():
        assert note.given == str(note).startswith("given: specs.") != str(note).startswith("estimated: ")
        assert f"# {note}" in text
    with_uncertainty = [p for p, n in est.notes.items() if n.uncertainty]
    assert {"general.cg_height", "general.roll_inertia", "tire.front.vertical_stiffness",
            "suspension.front.spring_rate"} <= set(with_uncertainty)
    given = {p for p, n in est.notes.items() if n.given}
    assert {"general.mass", "general.wheelbase", "transmission.drive"} <= given


def test_given_values_are_kept(case):
    name, est = case
    g = est.vehicle.data.general
    assert g.mass == pytest.approx(float(CASES[name]["kerb_mass"].split()[0]))
    assert g.wheelbase == pytest.approx(float(CASES[name]["wheelbase"].split()[0]))
    assert est.vehicle.derived.max_power == pytest.approx(float(CASES[name]["max_power"].split()[0]) * 1e3,
                                                          rel=2e-3)


def test_class_targets_are_met(case):
    name, est = case
    car, cv = est.vehicle, CLASS_VALUES[CASES[name]["body_type"]]
    assert car.derived.ride_frequency_front == pytest.approx(cv.ride_frequency_front, rel=1e-3)
    assert car.derived.ride_frequency_rear == pytest.approx(cv.ride_frequency_rear, rel=1e-3)
    # the bars round I0 to 4 digits; the roll moment is that of the car without bars, which they do not change
    assert math.degrees(roll.roll_gradient(car)) * G == pytest.approx(cv.roll_gradient, rel=2e-3)


def test_brakes_lie_in_the_un_r13h_corridor(case):
    _, est = case
    geometry = braking.BrakingGeometry.from_vehicle(est.vehicle)
    check = braking.adhesion_corridor(geometry, braking.installed_brakes(est.vehicle), "M1")
    assert check.passed, str(check)


def test_front_axle_mass_given_sets_the_cg():
    est = estimate(VAN)
    assert est.vehicle.derived.static_axle_load_front == pytest.approx(930 * G, rel=1e-3)


def test_designed_gears_reach_the_power_peak_at_top_speed():
    from vdlab.analysis import performance

    est = estimate(VAN)
    top = performance.max_speed(est.vehicle)
    assert top.engine_speed == pytest.approx(4200 * math.pi / 30, rel=0.05)  # top gear at the power peak


def test_drag_coefficient_from_top_speed_gives_the_top_speed_back():
    from vdlab.analysis import performance

    est = estimate(ROADSTER)
    assert performance.max_speed(est.vehicle).speed * 3.6 == pytest.approx(214, rel=0.03)
    assert est.vehicle.data.tire.rear.unloaded_radius > est.vehicle.data.tire.front.unloaded_radius


def test_bad_specs_raise_input_error_naming_the_key():
    with pytest.raises(InputError) as exc:
        estimate({**BASE, "tire_size": "big"})
    assert [p.path for p in exc.value.problems] == ["tire_size"]


def test_a_limited_top_speed_is_not_taken_for_drag():
    with pytest.raises(InputError) as exc:
        estimate({**ROADSTER, "top_speed": "120 km/h"})  # 118 kW would need Cx > 2 to stop there
    assert [p.path for p in exc.value.problems] == ["top_speed"] and "limited" in str(exc.value)


def test_cli_writes_the_file_and_refuses_to_overwrite(tmp_path):
    import tomli_w

    specs = tmp_path / "specs.toml"
    specs.write_text(tomli_w.dumps(BASE), encoding="utf-8")
    out = tmp_path / "car.toml"
    runner = CliRunner()
    r = runner.invoke(app, ["estimate", str(specs), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "estimated" in r.output and vdlab.load_vehicle(out).name == "golf"
    assert runner.invoke(app, ["estimate", str(specs), "-o", str(out)]).exit_code == 2
    assert runner.invoke(app, ["estimate", str(specs), "-o", str(out), "--force"]).exit_code == 0
    specs.write_text(tomli_w.dumps({**BASE, "kerb_mass": "1380 g"}), encoding="utf-8")
    r = runner.invoke(app, ["estimate", str(specs), "-o", str(tmp_path / "bad.toml")])
    assert r.exit_code == 2 and "kerb_mass" in r.output and not (tmp_path / "bad.toml").exists()


def test_the_manuals_specs_example_estimates():
    import re
    import tomllib
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "vehicle-data.md").read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"```toml\n(.*?)```", page, re.DOTALL) if "body_type" in b)
    est = estimate(tomllib.loads(block))
    assert est.vehicle.name == "my_car" and est.vehicle.derived.max_torque == pytest.approx(250.0)
