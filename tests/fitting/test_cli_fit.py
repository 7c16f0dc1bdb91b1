"""``vdlab fit coast-down`` and ``vdlab fit handling``: tables, the fitted vehicle file, exit 2 on bad input."""

import pytest
from typer.testing import CliRunner

import vdlab
from vdlab.cli import app

runner = CliRunner()


def test_coast_down_writes_the_fitted_vehicle(tmp_path, car, coast_down_log):
    log = tmp_path / "coast.csv"
    log.write_text(coast_down_log[0])
    out = tmp_path / "car.toml"
    result = runner.invoke(app, ["fit", "coast-down", str(log), "--vehicle", "compact_hatchback", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "F0" in result.output and "CxAf" in result.output and "wrote" in result.output
    fitted = vdlab.load_vehicle(out)
    r, rf = car.data.resistances, fitted.data.resistances
    assert rf.rolling_resistance_f0 != r.rolling_resistance_f0  # the fitted value, not the copy's
    assert rf.rolling_resistance_f0 == pytest.approx(r.rolling_resistance_f0, rel=0.05)
    assert rf.drag_coefficient == pytest.approx(r.drag_coefficient, rel=0.03)
    assert fitted.data.general == car.data.general  # everything else is the vehicle's
    again = runner.invoke(app, ["fit", "coast-down", str(log), "-o", str(out)])
    assert again.exit_code == 2 and "exists already" in again.output


def test_handling_prints_the_gradient_and_stiffnesses(tmp_path, ramp_steer_log):
    log = tmp_path / "ramp.csv"
    log.write_text(ramp_steer_log)
    result = runner.invoke(app, ["fit", "handling", str(log), "--ay-min", "0.5", "--ay-max", "2"])
    assert result.exit_code == 0, result.output
    assert "deg/g" in result.output and "cornering stiffness, rear axle" in result.output


@pytest.mark.parametrize("args, text", [
    (["coast-down", "LOG", "--linear", "-o", "x.toml"], "--linear"),
    (["coast-down", "LOG", "--vehicle", "no_such_car"], "no_such_car"),
    (["handling", "LOG"], "missing column 'ay'"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, args, text):
    log = tmp_path / "log.csv"
    log.write_text("time,speed\n" + "\n".join(f"{i},{30 - i}" for i in range(12)))
    result = runner.invoke(app, ["fit", *[str(log) if a == "LOG" else a for a in args]])
    assert result.exit_code == 2 and text in result.output and "Traceback" not in result.output
