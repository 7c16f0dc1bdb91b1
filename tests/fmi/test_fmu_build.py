"""FMU export: the model description an independent importer (FMPy) reads, the files the FMU carries, and the
command line's answers to bad input. Nothing here runs the model (see test_fmu_cosim.py)."""

from __future__ import annotations

import math
import sys
import zipfile

import pytest
from typer.testing import CliRunner

pytest.importorskip("pythonfmu", reason="the fmi extra (pythonfmu) is not installed")
fmpy = pytest.importorskip("fmpy", reason="FMPy is not installed")
from fmpy.validation import validate_fmu  # noqa: E402

import vdlab  # noqa: E402
from vdlab.cli import app  # noqa: E402
from vdlab.errors import InputError  # noqa: E402
from vdlab.fmi import build_fmu  # noqa: E402
from vdlab.sim.simulate import choose_gear  # noqa: E402

runner = CliRunner()


@pytest.fixture(scope="module")
def hatchback_fmu(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "car.fmu"
    return build_fmu("compact_hatchback", path, initial_speed="80 km/h", outputs=["engine_speed"])


def test_fmpy_validates_the_fmu(hatchback_fmu):
    # FMPy checks the model description against the FMI 2.0 schema and its rules (units defined, initial
    # unknowns, start values of inputs and parameters)
    assert validate_fmu(str(hatchback_fmu)) == []
    md = fmpy.read_model_description(str(hatchback_fmu))
    assert md.fmiVersion == "2.0" and md.coSimulation is not None and md.modelExchange is None


def test_variables_as_fmpy_reads_them(hatchback_fmu, car):
    md = fmpy.read_model_description(str(hatchback_fmu))
    by_name = {v.name: v for v in md.modelVariables}
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == ["steering_wheel_angle", "throttle", "brake_pedal", "clutch_pedal", "gear", "road_friction",
                      "wind_speed", "wind_direction", "steering_wheel_torque", "steering_by_torque"]
    assert by_name["wind_speed"].unit == "m/s" and float(by_name["wind_speed"].start) == 0.0  # still air
    assert by_name["gear"].type == "Integer"
    # 80 km/h: 5th gear is the highest at 2000 rpm or more (vdlab.simulate's rule, choose_gear)
    assert int(by_name["gear"].start) == choose_gear(car, 80 / 3.6)
    assert float(by_name["initial_speed"].start) == pytest.approx(80 / 3.6, rel=1e-15)
    assert by_name["steering_wheel_angle"].unit == "rad" and by_name["road_friction"].start in ("1", "1.0", 1.0)
    outputs = {v.name: v for v in md.modelVariables if v.causality == "output"}
    assert {"speed", "yaw_rate", "ay", "ax", "x", "y", "yaw", "roll", "pitch", "sideslip", "steer_angle_fl",
            "wheel_speed_rr", "engine_speed"} <= set(outputs)
    assert (outputs["yaw_rate"].unit, outputs["ay"].unit, outputs["engine_speed"].unit) == ("rad/s", "m/s^2",
                                                                                            "rad/s")
    # the vehicle's own values are the parameters' start values, written with 16 significant digits
    assert by_name["general.mass"].causality == "parameter" and by_name["general.mass"].variability == "fixed"
    assert float(by_name["general.mass"].start) == car.data.general.mass
    assert by_name["general.mass"].unit == "kg"
    assert float(by_name["general.cg_height"].start) == car.data.general.cg_height
    assert math.isclose(float(by_name["engine.max_speed"].start), 6500 * math.pi / 30, rel_tol=1e-15)
    assert "tire.front.friction" not in by_name  # a Pacejka '89 tire carries its friction in its coefficients


def test_tire_files_travel_in_the_fmu(tmp_path):
    suv = vdlab.load_vehicle("suv")  # Magic Formula tires from a .tir file
    path = build_fmu(suv, tmp_path / "suv.fmu")
    with zipfile.ZipFile(path) as fmu:
        names = fmu.namelist()
        fmu.extractall(tmp_path / "unzipped")
    tir = suv.tir_path("fl")
    resources = tmp_path / "unzipped" / "resources"
    assert (resources / "tires" / tir.name).read_bytes() == tir.read_bytes()
    assert "binaries/linux64/VdlabVehicle.so" in names and "resources/vdlab_vehicle.py" in names
    # the FMU's vehicle, read from its resources as the FMU reads it: same parameters, its own tire path
    inside = vdlab.load_vehicle(resources / "vehicle.toml")
    original = suv.to_dict()
    for group in ("front", "rear"):
        assert inside.to_dict()["tire"][group].pop("tir_file") == f"tires/{tir.name}"
        original["tire"][group].pop("tir_file")
    copy = inside.to_dict()
    for group in ("front", "rear"):
        copy["tire"][group].pop("tir_file", None)
    assert copy == original


def test_output_names_are_checked():
    from vdlab.fmi.interface import DEFAULT_OUTPUTS, check_outputs

    assert check_outputs("engine_speed") == (*DEFAULT_OUTPUTS, "engine_speed")  # one name, not its letters
    assert check_outputs(["yaw_rate", "fz_fl", "fz_fl"]) == (*DEFAULT_OUTPUTS, "fz_fl")  # each once
    with pytest.raises(InputError) as info:
        check_outputs(["time", "gear", "fz_fll"])
    assert [p.path for p in info.value.problems] == ["output"] * 3
    assert "did you mean 'fz_fl'" in str(info.value)


def test_missing_pythonfmu_names_the_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "pythonfmu", None)  # import pythonfmu now raises ImportError
    with pytest.raises(InputError, match=r"pip install vdlab\[fmi\]"):
        build_fmu("compact_hatchback", tmp_path / "car.fmu")
    result = runner.invoke(app, ["fmu", "compact_hatchback", "-o", str(tmp_path / "car.fmu")])
    assert result.exit_code == 2 and "pip install vdlab[fmi]" in result.output
    assert not (tmp_path / "car.fmu").exists()


@pytest.mark.parametrize("args, expected", [
    (["--dt", "20 ms"], "--dt: got 0.02 s, expected an integration step greater than 0 and at most 0.01 s"),
    (["--dt", "fast"], "--dt: cannot read 'fast'"),
    (["-c", "yaw_rat"], "--output-channel: unknown channel 'yaw_rat' (did you mean 'yaw_rate'?)"),
    (["-c", "throttle"], "--output-channel: 'throttle' is a driver input of the FMU, not an output"),
    (["--gear", "7"], "--gear: got 7, expected a gear from -1 (reverse) to 6 for compact_hatchback"),
    (["--speed", "-5 km/h"], "--speed: got -1.38889 m/s, expected a speed of at least 0"),
    (["--method", "euler"], "--method: unknown integration method 'euler'"),
    (["-s", "general.mass=-1"], "general.mass: got -1 kg, expected a value greater than 0 kg"),
])
def test_bad_options_give_one_line_errors(tmp_path, args, expected):
    target = tmp_path / "car.fmu"
    result = runner.invoke(app, ["fmu", "compact_hatchback", "-o", str(target), *args])
    assert result.exit_code == 2, result.output
    assert expected in result.output
    assert "Traceback" not in result.output and not target.exists()


def test_bad_targets(tmp_path):
    result = runner.invoke(app, ["fmu", "compact_hatchback", "-o", str(tmp_path / "car.zip")])
    assert result.exit_code == 2 and "expected a file name ending in .fmu" in result.output
    result = runner.invoke(app, ["fmu", "compact_hatchbak", "-o", str(tmp_path / "car.fmu")])
    assert result.exit_code == 2 and "did you mean 'compact_hatchback'" in result.output
    (tmp_path / "old.fmu").write_text("an earlier file")
    result = runner.invoke(app, ["fmu", "compact_hatchback", "-o", str(tmp_path / "old.fmu")])
    assert result.exit_code == 2 and "exists already (use --force" in result.output
    assert (tmp_path / "old.fmu").read_text() == "an earlier file"
    result = runner.invoke(app, ["fmu", "compact_hatchback", "-o", str(tmp_path / "old.fmu"), "--force"])
    assert result.exit_code == 0 and zipfile.is_zipfile(tmp_path / "old.fmu")


def test_a_hostile_vehicle_name_makes_a_valid_fmu(tmp_path, car):
    # control characters cannot stand in XML 1.0: the model description shows them as '?'
    hostile = car.with_changes({"info.name": "[/]\x1b[2J<&>\x00" + "n" * 300})
    path = build_fmu(hostile, tmp_path / "hostile.fmu")
    assert validate_fmu(str(path)) == []
    description = fmpy.read_model_description(str(path)).description
    assert description.startswith("[/]?[2J<&>?nnn")
