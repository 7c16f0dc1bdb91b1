"""``vdlab kc``: the virtual K&C rig's table and one-line errors."""

import pytest
from typer.testing import CliRunner

from vdlab.cli import app

runner = CliRunner()


def test_kc_prints_the_gradients():
    res = runner.invoke(app, ["kc", "compact_hatchback"])
    assert res.exit_code == 0, res.output
    assert "camber_gain" in res.output and "roll_steer" in res.output and "rad/N" in res.output
    # the file's camber curves: roll camber 1 + camber_gain t/2 (the wheel keeps the body's camber less the
    # curve's change over the travel t φ/2), front 1 - 0.35 * 0.7745 = 0.7289, rear 1 - 0.1 * 0.76 = 0.924
    roll_row = next(line for line in res.output.splitlines() if "roll_camber" in line)
    assert [float(x) for x in roll_row.replace("│", " ").split()[-4:]] == pytest.approx(
        [0.7289, 0.7289, 0.924, 0.924], abs=1e-4)
    # switched off, the wheels keep the body's camber: a roll camber of 1 per radian of roll
    off = runner.invoke(app, ["kc", "compact_hatchback", "--kc-off"])
    assert off.exit_code == 0, off.output
    roll_row = next(line for line in off.output.splitlines() if "roll_camber" in line)
    assert roll_row.replace("│", " ").split()[-4:] == ["1", "1", "1", "1"]


def test_kc_bad_input_is_one_line_and_status_2():
    res = runner.invoke(app, ["kc", "no_such_car"])
    assert res.exit_code == 2 and "Traceback" not in res.output
    res = runner.invoke(app, ["kc", "compact_hatchback", "--travel", "-0.01"])
    assert res.exit_code == 2 and "travel" in res.output and "Traceback" not in res.output


def test_kc_prints_the_new_tests_and_refuses_a_bad_slip_ratio():
    res = runner.invoke(app, ["kc", "compact_hatchback"])
    assert res.exit_code == 0, res.output
    for row in ("caster_gain", "track_change", "roll_centre_height", "side_view_angle"):
        assert row in res.output
    res = runner.invoke(app, ["kc", "compact_hatchback", "--slip-ratio", "0.5"])
    assert res.exit_code == 2 and "slip_ratio" in res.output and "Traceback" not in res.output


def test_kc_plot_writes_the_curves_and_a_bad_path_is_one_line(tmp_path):
    path = tmp_path / "curves.png"
    res = runner.invoke(app, ["kc", "compact_hatchback", "--plot", str(path)])
    assert res.exit_code == 0, res.output
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = runner.invoke(app, ["kc", "compact_hatchback", "--plot", str(tmp_path / "no" / "such" / "dir.png")])
    assert res.exit_code == 2 and "--plot" in res.output and "Traceback" not in res.output
