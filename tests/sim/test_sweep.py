"""Sensitivity sweeps: value resolution, case tables, failures, worker death, Dask, and physics."""

import math
import os

import numpy as np
import pytest

import vdlab.maneuvers as m
from vdlab.errors import InputError
from vdlab.params import load_vehicle
from vdlab.sim import sweep as sweep_module
from vdlab.plots import plot_sweep
from vdlab.sim.sweep import cases, resolve_values, sweep

CAR = load_vehicle("compact_hatchback")  # front spring 25 kN/m, rear 22 kN/m
SPRING = "suspension.front.spring_rate"
SHORT = m.get("step_steer", steering_wheel={"to": "10 deg", "start": "0.1 s"}, duration="0.5 s",
              initial_speed="60 km/h")


def yaw_rate_or_die(result):
    """Test-only metric: the worker process running the soft-spring case exits abruptly."""
    if result.vehicle.get(SPRING) == pytest.approx(12500.0):
        os._exit(3)
    return float(result["yaw_rate"].abs().max())


def test_relative_and_absolute_values_resolve():
    assert CAR.get(SPRING) == 25000.0
    values = resolve_values(CAR, SPRING, ["1.25x", "0.5x", "30 kN/m", 27000, "2.5e4 N/m"])
    assert values == pytest.approx([31250.0, 12500.0, 30000.0, 27000.0, 25000.0], rel=1e-15)
    with pytest.raises(InputError, match="expected a value in N/m"):
        resolve_values(CAR, SPRING, ["30 km/h"])


def test_zip_and_factorial_cases():
    table = {"a": [1, 2], "b": [10, 20, 30]}
    assert len(cases(table, factorial=True)) == 6
    assert cases({"a": [1, 2], "b": [3, 4]}, factorial=False) == [{"a": 1, "b": 3}, {"a": 2, "b": 4}]
    with pytest.raises(InputError, match="different lengths"):
        cases(table, factorial=False)


def test_factorial_two_by_three_gives_six_rows():
    df = sweep(CAR, SHORT, {SPRING: ["0.8x", "1.2x"], "general.mass": ["1300 kg", "1400 kg", "1500 kg"]},
               metrics=["max_yaw_rate", "max_ay"], factorial=True, workers=1, progress=False, model="kinematic")
    assert len(df) == 6 and df.attrs["parameters"] == [SPRING, "general.mass"]
    assert (df["status"] == "ok").all()
    assert sorted(set(df[SPRING])) == pytest.approx([20000.0, 30000.0])
    assert sorted(set(df["general.mass"])) == pytest.approx([1300.0, 1400.0, 1500.0])
    assert list(df.columns[-3:]) == ["stop_reason", "status", "reason"]


def test_bad_path_raises_with_a_suggestion_before_any_run(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("a case ran")

    monkeypatch.setattr(sweep_module, "run_case", never)
    monkeypatch.setattr(sweep_module, "_warm_up", never)
    with pytest.raises(InputError, match="did you mean 'suspension.front.spring_rate'"):
        sweep(CAR, SHORT, {"suspension.front.spring_rat": ["1x"]}, workers=1, progress=False)
    with pytest.raises(InputError, match="unknown metric 'max_yaw_rat'.*did you mean 'max_yaw_rate'"):
        sweep(CAR, SHORT, {SPRING: ["1x"]}, metrics=["max_yaw_rat"], workers=1, progress=False)
    with pytest.raises(InputError) as bad:  # each bad entry named, and no "got no metric" beside them
        sweep(CAR, SHORT, {SPRING: ["1x"]}, metrics=[("max_ay", "max_ay"), 3], workers=1, progress=False)
    assert [p.value for p in bad.value.problems] == [("max_ay", "max_ay"), 3]
    with pytest.raises(InputError, match="got no metric, expected at least one"):
        sweep(CAR, SHORT, {SPRING: ["1x"]}, metrics=[], workers=1, progress=False)


def test_invalid_value_fails_its_case_and_the_others_complete():
    df = sweep(CAR, SHORT, {SPRING: ["0.5x", "-1x", "1.5x"]}, metrics=["max_yaw_rate"], workers=1,
               progress=False, model="kinematic")
    assert list(df["status"]) == ["ok", "failed", "ok"]
    assert "spring_rate" in df["reason"][1] and "greater than 0" in df["reason"][1]
    assert math.isnan(df["max_yaw_rate"][1]) and df["max_yaw_rate"][[0, 2]].gt(0).all()


def test_a_dying_worker_is_retried_then_reported_and_other_rows_kept():
    df = sweep(CAR, SHORT, {SPRING: ["1x", "0.5x", "1.5x", "0.8x"]}, metrics=[yaw_rate_or_die], workers=2,
               progress=False, model="kinematic")
    assert list(df["status"]) == ["ok", "failed", "ok", "ok"]
    assert "died" in df["reason"][1]
    # the kinematic yaw rate does not depend on the spring rate: every survivor has the same value
    ok = df["yaw_rate_or_die"][[0, 2, 3]].to_numpy()
    assert ok == pytest.approx(np.full(3, ok[0]), rel=1e-12) and ok[0] > 0


def test_dask_cluster_gives_the_same_table_as_the_local_path():
    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] is not installed "
                                      "(optional 'cluster' dependency)")
    params = {SPRING: ["0.5x", "1x", "-1x"]}
    local = sweep(CAR, SHORT, params, metrics=["max_ay", "final_speed"], workers=1, progress=False,
                  model="single_track")
    with distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        remote = sweep(CAR, SHORT, params, metrics=["max_ay", "final_speed"], scheduler=cluster.scheduler_address,
                       progress=False, model="single_track")
    assert list(remote["status"]) == list(local["status"]) == ["ok", "ok", "failed"]
    cols = [SPRING, "max_ay", "final_speed"]
    assert remote[cols].iloc[:2].to_numpy() == pytest.approx(local[cols].iloc[:2].to_numpy(), rel=1e-15)
    assert remote["reason"][2] == local["reason"][2]


def test_stiffer_springs_give_less_roll_on_a_steady_circle():
    # Physics: φ = m_s a_y h1 / (K_φ - m_s g h1) with K_φ = k t²/2 + bar (Gillespie ch. 8): at about
    # the same a_y the roll angle falls as both spring rates rise. Full 14-DOF model, steady steer.
    circle = m.get("step_steer", steering_wheel={"to": "30 deg", "start": "0.2 s"}, duration="3 s",
                   initial_speed="60 km/h")
    factors = ["0.6x", "1x", "1.6x"]
    df = sweep(CAR, circle, {SPRING: factors, "suspension.rear.spring_rate": factors},
               metrics=["final_roll", "final_ay"], workers=2, progress=False)
    assert (df["status"] == "ok").all(), df["reason"].tolist()
    roll = df["final_roll"].to_numpy()
    assert roll[0] > roll[1] > roll[2] > 0
    fig = plot_sweep(df, SPRING, "final_roll")
    assert fig.axes[0].get_xlabel().endswith("[kN/m]")


def _roll_gradient_theory(car) -> float:
    """dφ/da_y = m_s h' / (K_φf + K_φr − m_s g h'), h' = sprung CG height above the roll axis (Gillespie ch. 8)."""
    d = car.derived
    L = car.data.general.wheelbase
    axis = d.roll_center_height_front + (d.roll_center_height_rear - d.roll_center_height_front) * \
        d.sprung_cg_to_front_axle / L  # roll axis height under the sprung CG
    arm = d.sprung_cg_height - axis
    return d.sprung_mass * arm / (d.roll_stiffness_front + d.roll_stiffness_rear - d.sprung_mass * 9.81 * arm)


def test_sweep_of_a_standard_steady_state_test_gives_its_metrics_with_the_physical_trend():
    # ISO 4138 constant radius (standards.md §4), three steady states (1, 2, 3 m/s²) per case, over the rear
    # spring rate. Physics: more rear roll stiffness moves lateral load transfer to the rear axle, whose
    # tires (cornering stiffness rising less than in proportion to load) then give less side force per
    # slip angle: less understeer (Gillespie ch. 6, "effect of lateral load transfer"). The roll gradient
    # falls as K_φ rises, by the ratio of the closed form above.
    test = m.get("constant_radius", ay_step="1 m/s^2", ay_max="3 m/s^2")
    rear = "suspension.rear.spring_rate"
    df = sweep(CAR, test, {rear: ["0.7x", "1.4x"]}, metrics=["understeer_gradient", "roll_gradient", "max_ay"],
               workers=1, progress=False)
    assert (df["status"] == "ok").all(), df["reason"].tolist()
    assert df.attrs["units"]["understeer_gradient"] == "rad/(m/s^2)"  # the test's declared unit
    soft, stiff = df.to_dict("records")
    assert soft["max_ay"] == pytest.approx(3.0, abs=0.3)  # the test's own metric: the largest *steady* a_y
    assert 0 < stiff["understeer_gradient"] < 0.97 * soft["understeer_gradient"]  # 3 % above the fit's noise
    theory = _roll_gradient_theory(CAR.with_changes({rear: 1.4 * CAR.get(rear)})) / \
        _roll_gradient_theory(CAR.with_changes({rear: 0.7 * CAR.get(rear)}))
    ratio = stiff["roll_gradient"] / soft["roll_gradient"]
    # tire vertical compliance adds a roll in series with the suspension, the same in both cases: the
    # simulated ratio lies a little nearer 1 than the springs-only closed form
    assert theory < ratio < 1 and ratio == pytest.approx(theory, abs=0.04)


def test_standard_test_metrics_are_checked_before_any_run(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("a case ran")

    monkeypatch.setattr(sweep_module, "run_case", never)
    monkeypatch.setattr(sweep_module, "_warm_up", never)
    with pytest.raises(InputError, match="unknown metric 'understeer'.*understeer_gradient.*roll_gradient"):
        sweep(CAR, "constant_radius", {SPRING: ["1x"]}, metrics=["understeer"], workers=1, progress=False)
    with pytest.raises(InputError, match="standard test: it runs the full model"):
        sweep(CAR, "constant_radius", {SPRING: ["1x"]}, metrics=["understeer_gradient"], model="kinematic")
    with pytest.raises(InputError, match="duration: constant_radius is a standard test"):
        sweep(CAR, "constant_radius", {SPRING: ["1x"]}, metrics=["max_ay"], duration="3 s")


def test_failure_reasons_are_one_line_and_bounded():
    error = InputError([sweep_module.Problem("a", "first\nsecond"), sweep_module.Problem("b", "x" * 2000)],
                       source="sim")
    reason = sweep_module.failure_reason(error)
    assert "\n" not in reason and reason.startswith("sim: a: first second; b: xxx") and len(reason) <= 501


def test_a_journal_resumes_only_the_missing_cases(tmp_path, monkeypatch):
    journal = tmp_path / "cases.jsonl"
    params = {SPRING: ["0.8x", "1x", "1.2x"]}
    first = sweep(CAR, SHORT, params, metrics=["max_yaw_rate"], workers=1, progress=False, model="kinematic",
                  journal=journal)
    ran = []
    real = sweep_module.run_case
    monkeypatch.setattr(sweep_module, "run_case", lambda *a: ran.append(a[1]) or real(*a))
    lines = journal.read_text().splitlines()
    journal.write_text("\n".join(lines[:-1]) + "\n")  # as if interrupted before the last case finished
    again = sweep(CAR, SHORT, params, metrics=["max_yaw_rate"], workers=1, progress=False, model="kinematic",
                  journal=journal)
    assert ran == [{SPRING: pytest.approx(30000.0)}]
    assert again["max_yaw_rate"].tolist() == first["max_yaw_rate"].tolist()
    with pytest.raises(InputError, match="not the journal of this sweep"):
        sweep(CAR, SHORT, {SPRING: ["2x"]}, metrics=["max_yaw_rate"], workers=1, progress=False,
              model="kinematic", journal=journal)
