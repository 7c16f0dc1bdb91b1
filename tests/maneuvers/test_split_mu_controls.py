"""Split-μ braking and launch with the control systems on and off (compare_controls), against theory:
the yaw moment of the locked brakes, the heading between the single-track model and a free body, mirrored
and even surfaces, the open differential of the launch, and the switches read from the schema."""

import dataclasses
import math

import numpy as np
import pytest

import vdlab
from vdlab import tires
from vdlab.analysis.lateral import bicycle_model, state_space
from vdlab.analysis.tire_theory import vehicle_tire
from vdlab.docs_gen import record_validation
from vdlab.errors import InputError
from vdlab.maneuvers import get
from vdlab.maneuvers.standard import controls, run
from vdlab.maneuvers.standard.common import frame

pytest.importorskip("vdlab.maneuvers.closed_loop")

G = 9.81
T0 = 1.0  # the tests' pedal time (brake_time, throttle_time defaults)
LIBRARY = ("city_car", "compact_hatchback", "light_van", "midsize_sedan", "sports_car", "suv")


@pytest.fixture(scope="module")
def bare(car):
    """The car with neither ABS nor ESC: the brakes lock, nothing limits the yaw moment."""
    return car.with_changes({"brakes.abs_enabled": False, "brakes.esc_enabled": False})


@pytest.fixture(scope="module")
def abs_compared(car):
    return run("split_mu_braking", car.with_changes({"brakes.esc_enabled": False}), compare_controls="abs")


def _brake_yaw_moment(car, d):
    """Yaw moment of the longitudinal tire forces, Σ −y_i F_x,i (left wheels at y = +t/2), wheel axes ≈
    vehicle axes with the wheel straight."""
    g = car.data.general
    return 0.5 * g.track_front * (d["fx_fr"] - d["fx_fl"]) + 0.5 * g.track_rear * (d["fx_rr"] - d["fx_rl"])


def test_switches_are_the_brakes_enabled_flags_of_the_schema(monkeypatch):
    """The systems are read from the schema by name: today ABS, ESC and the traction control; a new
    brakes.*_enabled flag (a hill-descent control's) joins the choices of compare_controls without a change
    here."""
    from vdlab.params import schema

    assert [(s.name, s.path) for s in controls.switches()] == [("abs", "brakes.abs_enabled"),
                                                               ("esc", "brakes.esc_enabled"),
                                                               ("tcs", "brakes.tcs_enabled")]
    # the tests that offer it, each with its metrics again for the "off" run
    for name, metric in (("split_mu_acceleration", "heading_deviation"), ("split_mu_braking", "yaw_1s"),
                         ("sine_with_dwell", "passed")):
        entry = get(name).entry
        assert entry.value("compare_controls").choices == ("none", "abs", "esc", "tcs")
        assert metric + controls.OFF_SUFFIX in [m.name for m in entry.metrics]
    real = list(schema.iter_parameters())
    hdc = dataclasses.replace(next(p for p in real if p.path == "brakes.esc_enabled"), path="brakes.hdc_enabled")
    monkeypatch.setattr(schema, "iter_parameters", lambda: iter(real + [hdc]))
    assert controls.compare_value().choices == ("none", "abs", "esc", "tcs", "hdc")


def test_an_unknown_control_names_the_value_and_the_choices(car):
    """In Python an InputError naming the value (and a launch value outside its domain, before any run); on
    the command line one line and exit code 2, before any simulation."""
    from typer.testing import CliRunner

    from vdlab.cli import app

    with pytest.raises(InputError) as err:
        run("split_mu_acceleration", car, compare_controls="tcs_on")
    problem = err.value.problems[0]
    assert problem.path == "compare_controls" and "'none', 'abs', 'esc'" in problem.message
    for bad, message in ((dict(after="-1 s"), "got -1 s, expected greater than 0 s"),
                         (dict(pedal="1.5"), "got 1.5, expected greater than 0 and at most 1"),
                         (dict(speed="-5 km/h"), "expected 0 m/s or more")):
        with pytest.raises(InputError) as err:
            run("split_mu_acceleration", car, **bad)
        assert err.value.problems[0].path == next(iter(bad)) and message in err.value.problems[0].message
    res = CliRunner().invoke(app, ["run", "split_mu_braking", "--compare-controls", "tcs_on", "--plots", "none"])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert [line for line in res.output.splitlines() if "compare_controls" in line] == \
        ["  compare_controls: got 'tcs_on', expected one of 'none', 'abs', 'esc', 'tcs' (did you mean 'tcs'?)"]


def test_locked_brakes_yaw_moment_is_the_split_force_difference_times_half_track(bare):
    """ABS off: once the wheels lock, each brakes with its sliding friction, F_x = k μ_s F_z. With the
    static load m g/2 on each side, ΔF = (k_H − k_L) μ_s m g/2 and M = ΔF t/2 (mean track). μ_s is the
    tire model's at κ = −1 and the speed of the window (rig evaluation, vdlab.tires). 10 %: the side loads
    differ by up to ±5 % from m g/2 as the car yaws (lateral load transfer), and the tracks by 2 %."""
    r = run("split_mu_braking", bare)
    d = frame(r.runs[0])
    t = d["time"]
    window = (t >= T0 + 0.25) & (t <= T0 + 0.45)  # all four wheels locked (the pedal is full at t0 + 0.15 s)
    assert np.all(np.abs(d["wheel_speed_fl"][window]) < 0.05) and np.all(np.abs(d["wheel_speed_fr"][window]) < 0.05)
    fz = bare.derived.static_wheel_loads[0]
    mu_s = -float(tires.evaluate(vehicle_tire(bare, "fl"), fz, -1.0, 0.0, vx=float(np.mean(d["speed"][window]))).fx) / fz
    g = bare.data.general
    expected = (1.0 - 0.3) * mu_s * g.mass * G / 2 * 0.5 * (g.track_front + g.track_rear) / 2
    measured = float(np.mean(_brake_yaw_moment(bare, d)[window]))
    record_validation("split-μ braking from 50 km/h, k_H = 1, k_L = 0.3, ABS off", "yaw moment of the locked "
                      "brakes ΔF·t/2", expected, measured, 0.10, "lateral load transfer as the car yaws",
                      unit="N*m", relative=True)
    assert measured == pytest.approx(expected, rel=0.10)


@pytest.mark.parametrize("abs_on", [True, False])
def test_held_wheel_heading_lies_between_single_track_model_and_free_body(car, abs_on):
    """The simulated yaw moment of the brakes M(t) drives the linear single-track model (Genta §5.5: states
    v_y, r; I_z ṙ gains M) and a free body (ψ̈ = M/I_z). The braked tires corner with a stiffness between
    zero (locked) and the free-rolling C_α (friction ellipse), so over the first 0.5 s the heading with the
    wheel held lies between the two responses (the model's own speed v(t) in the single-track matrices)."""
    c = car.with_changes({"brakes.abs_enabled": abs_on, "brakes.esc_enabled": False})
    d = frame(run("split_mu_braking", c).runs[0])
    t = d["time"]
    bm = bicycle_model(c)
    dt = 1e-3
    ts = np.arange(T0, T0 + 0.5 + dt / 2, dt)
    moment = np.interp(ts, t, _brake_yaw_moment(c, d))
    speed = np.interp(ts, t, d["speed"])
    x, psi, single = np.zeros(2), 0.0, []
    for k in range(ts.size):  # explicit Euler at 1 ms: far below the model's time constants (~0.1 s)
        single.append(psi)
        A = state_space(bm, speed[k])[0]
        x = x + dt * (A @ x + np.array([0.0, moment[k] / bm.yaw_inertia]))
        psi += dt * x[1]
    free = np.concatenate(([0.0], np.cumsum(np.cumsum(moment[:-1]) * dt) * dt)) / bm.yaw_inertia
    yaw = np.interp(ts, t, d["yaw"]) - np.interp(T0, t, d["yaw"])
    for when in (0.2, 0.3, 0.5):
        k = int(round(when / dt))
        assert single[k] < yaw[k] < free[k], when


def test_abs_on_gives_less_heading_deviation_and_steering_correction_for_every_library_car():
    """Library cars, split μ (k_H = 1, k_L = 0.3) at 50 km/h, ESC as the car has it: with ABS the heading
    deviation at t0 + 1 s is smaller (the locked wheels' sliding force is nearly the peak force in the first
    second, and the ABS's yaw-moment build-up delay holds the high-μ front wheel below it) and the driver
    needs less steering correction overall (the locked car cannot be steered: it slides and the driver
    winds on lock). At t0 + 2 s a locked car may have yawed less (its four sliding wheels no longer
    turn it): not asserted."""
    for name in LIBRARY:
        m = run("split_mu_braking", vdlab.load_vehicle(name), compare_controls="abs").metrics
        assert 0.0 < m["yaw_1s"] < m["yaw_1s_off"], name
        assert m["steering_correction"] < m["steering_correction_off"], name


def test_esc_has_no_authority_in_a_full_pedal_split_mu_stop(car):
    """The ESC can only add pressure at a wheel (vdlab.model.esc: max of the driver's and its own). Against
    the yaw towards the high-μ side its moment brakes a low-μ (right) wheel harder, and at full pedal those
    already brake at their ABS limit; it cannot take pressure off the high-μ side. So the heading with ESC
    on and off is the same within 2 % (the small rest: cycles where the ABS holds a low-μ wheel below the
    pressure the ESC asks for)."""
    m = run("split_mu_braking", car, compare_controls="esc").metrics
    assert m["yaw_1s"] == pytest.approx(m["yaw_1s_off"], rel=0.02)


def test_compare_table_and_no_comparison(car, abs_compared):
    """The table has one row per declared metric, the on and off columns named after the switch; without a
    comparison the test runs once with the vehicle's own switches and the off metrics are nan."""
    table = controls.table(abs_compared)
    assert list(table.columns) == ["unit", "ABS on", "ABS off"]
    assert table.loc["yaw_1s", "ABS on"] == abs_compared.metrics["yaw_1s"]
    assert table.loc["yaw_1s", "ABS off"] == abs_compared.metrics["yaw_1s_off"]
    assert len(abs_compared.runs) == 4 and abs_compared.compared.metrics["yaw_1s"] == abs_compared.metrics["yaw_1s_off"]
    once = run("split_mu_braking", car.with_changes({"brakes.esc_enabled": False}))
    assert once.metrics["yaw_1s"] == abs_compared.metrics["yaw_1s"]  # ABS on is the car's own setting
    assert math.isnan(once.metrics["yaw_1s_off"]) and len(once.runs) == 2
    with pytest.raises(InputError) as err:
        controls.table(once)
    assert err.value.problems[0].path == "compare_controls"


def test_mirrored_split_mirrors_the_metrics_and_an_even_surface_gives_no_heading(car, abs_compared):
    """Low μ on the left instead of the right: heading and lateral deviations flip sign with equal
    magnitude, the corrections keep theirs (3 %: the engine's and wheels' spin are the only asymmetry;
    the locked run's chaotic slide is compared at 1 s only). μ_H = μ_L: no yaw moment, |ψ| < 1 mrad."""
    c = car.with_changes({"brakes.esc_enabled": False})
    left = run("split_mu_braking", c, compare_controls="abs", low_side="left").metrics
    m = abs_compared.metrics
    for key in ("yaw_1s", "yaw_2s", "lateral_deviation_1s", "lateral_deviation_2s", "yaw_1s_off"):
        assert left[key] == pytest.approx(-m[key], rel=0.03), key
    for key in ("steering_correction_2s", "steering_correction"):
        assert left[key] == pytest.approx(m[key], rel=0.03), key
    even = run("split_mu_braking", c, compare_controls="abs", friction_low="1.0").metrics
    assert abs(even["yaw_1s"]) < 1e-3 and abs(even["yaw_2s"]) < 1e-3
    assert abs(even["yaw_1s_off"]) < 1e-3


def test_launch_with_an_open_differential(car):
    """Split-μ standing start of the front-driven car. The open differential gives both driven wheels the
    same torque, so the low-μ wheel's grip limits both: the drive forces are equal (up to the spinning
    wheel's inertia) and give no yaw moment; the heading stays within 5 mrad, against 88 mrad of the
    braking test at 1 s. The speed gained in 3 s is at most 2 k_L μ_peak F_z,front/m · 3 s (static front
    loads: the launch shifts load rearwards). The car stays below the ESC's brakes.esc_min_speed, so the
    ESC cannot act: ESC on and off are identical. Low μ on the left mirrors the deviations (1 %: the
    engine's spin is the car's only asymmetry) and keeps the correction and the speed gained; an even low
    surface gives |ψ| < 1 mrad. The traction control is off (its brake on the spinning wheel passes torque to
    the gripping one and yaws the car: tests/model/test_traction_control.py)."""
    car = car.with_changes({"brakes.tcs_enabled": False})
    m = run("split_mu_acceleration", car, compare_controls="esc").metrics
    assert abs(m["heading_deviation"]) < 5e-3 and abs(m["lateral_deviation"]) < 0.05
    fz = car.derived.static_wheel_loads[0]
    mu = float(tires.characteristics(vehicle_tire(car, "fl"), [fz]).mu_x[0])
    bound = 2 * 0.3 * mu * fz / car.data.general.mass * 3.0
    assert 0.3 * bound < m["speed_gained"] < bound
    assert m["speed_gained"] < car.data.brakes.esc_min_speed
    for key in ("heading_deviation", "lateral_deviation", "steering_correction", "speed_gained"):
        assert m[key] == m[f"{key}_off"], key
    left = run("split_mu_acceleration", car, low_side="left").metrics
    for key, sign in (("heading_deviation", -1), ("lateral_deviation", -1), ("steering_correction", 1),
                      ("speed_gained", 1)):
        assert left[key] == pytest.approx(sign * m[key], rel=0.01), key
    even = run("split_mu_acceleration", car, friction_high="0.3").metrics
    assert abs(even["heading_deviation"]) < 1e-3


def test_launch_metrics_of_a_straight_line_at_an_angle():
    """Hand-made channels: a car moving at 30° heading along a line offset 0.5 m to the left of the line of
    t0 and yawing 0.1 rad/s, speeding up at 2 m/s²: the lateral deviation is the offset, the heading change
    0.1·after, the speed gained 2·after, the steering correction the largest |δ − δ(t0)| in the window."""
    from vdlab.analysis import metrics as mt

    t = np.linspace(0.0, 4.0, 401)
    p0 = math.radians(30.0)
    s = 5.0 * t
    offset = np.where(t >= 2.0, 0.5, 0.0)
    data = {"time": t, "x": s * math.cos(p0) - offset * math.sin(p0), "y": s * math.sin(p0) + offset * math.cos(p0),
            "yaw": p0 + 0.1 * np.clip(t - 1.0, 0.0, None), "steering_wheel_angle": 0.2 * np.sin(t),
            "speed": 1.0 + 2.0 * t}
    m = mt.split_mu_launch(data, 1.0, 2.5)
    assert m["lateral_deviation"] == pytest.approx(0.5, abs=1e-9)
    assert m["heading_deviation"] == pytest.approx(0.25, abs=1e-9)
    assert m["speed_gained"] == pytest.approx(5.0, abs=1e-9)
    window = (t >= 1.0) & (t <= 3.5)
    assert m["steering_correction"] == pytest.approx(np.max(np.abs(0.2 * np.sin(t[window]) - 0.2 * math.sin(1.0))))
