"""ISO 3888-2 with the driver at the friction limit: every library car passes at 65 km/h with positive gate
margins, practice brings the car onto its line, never above the speed the planned line's curvature allows,
ESC on faster than ESC off, and the limit branch of the steering law is the old law wherever no limit binds."""

import math

import numpy as np
import pytest

from vdlab.analysis.tire_theory import axle_tires
from vdlab.driver.corridor import least_curvature_line
from vdlab.driver.practice import learning_gain, practice_update
from vdlab.errors import InputError
from vdlab.maneuvers import get
from vdlab.maneuvers.closed_loop import ClosedLoop, DriverSettings
from vdlab.maneuvers.iso3888 import iso3888_2
from vdlab.maneuvers.standard import lane_change, run
from vdlab.params.derived import G
from vdlab.params.vehicle import load_vehicle
from vdlab.sim.simulate import simulate

KMH = 1 / 3.6


def _margins(m):
    return [m[k] for k in ("margin_lane_1", "margin_lane_3", "margin_lane_5")]


# the library cars whose highest passed speed is nearest 65 km/h (searches in 2.5 km/h steps from 50 km/h:
# midsize sedan 65, compact hatchback 67.5, light van 65, compact electric 65; city car and SUV 75, sports
# car 67.5 — docs/maneuvers: the table of every car); one search costs 4–12 s, so the suite runs these four
NEAREST_65 = ["compact_hatchback", "midsize_sedan", "light_van", "compact_electric"]


@pytest.mark.parametrize("car", NEAREST_65)
def test_library_cars_with_esc_pass_at_65_kmh(car):
    """Published ISO 3888-2 tests of cars of these classes pass at 65–80 km/h (the issue's range); the search
    the standard describes, from 50 km/h in 5 km/h steps, the driver practising at each speed, reaches it."""
    m = run("obstacle_avoidance", car, search=True, search_start="50 km/h", search_max="65 km/h",
            speed_step="5 km/h", max_failures=1).metrics
    assert m["max_speed_passed"] >= 64.9 * KMH  # the entry speed: the driver holds 65 km/h to the first cone
    assert m["passed"] == 1.0 and min(_margins(m)) > 0.0  # the standard's gate check on the decisive run
    assert m["practice_runs"] <= get("obstacle_avoidance").values["practice_runs"]
    assert m["exit_speed"] < m["entry_speed"]  # accelerator released from section 1: the tires' drag slows it


def test_practice_brings_the_car_onto_its_line():
    """Iterative learning: with the steering learned from each run the path deviation falls run after run
    and a run that failed the gates passes after practice (compact hatchback, 60 km/h, the runs not stopped at
    the first pass)."""
    car = load_vehicle("compact_hatchback")
    values = {**get("obstacle_avoidance").values, "practice_runs": 0}
    speed, rms, passed, learned = 60 * KMH, [], [], None
    gain = learning_gain(car.data.steering.ratio, car.data.general.wheelbase, speed, values["learning_lead"],
                         values["learning_rate"])
    for _ in range(4):
        result, row = lane_change.trial("3888-2", car, values, {"dt": 1e-3, "output_rate": 100.0}, speed, learned)
        d = result.df
        s_run, dev = d["path_distance"].to_numpy(), d["lateral_deviation"].to_numpy()
        rms.append(float(np.sqrt(np.mean(dev ** 2))))
        passed.append(row["passed"])
        table = learned[0] if learned else np.arange(0.0, s_run[-1] + 40.0, 0.5)
        learned = (table, practice_update(table, learned[1] if learned else np.zeros(table.size), s_run, dev,
                                          speed * values["learning_lead"], gain, values["learning_smoothing"], 3.0))
    assert all(b < a for a, b in zip(rms, rms[1:]))  # each run closer to the line than the one before
    assert rms[-1] < 0.3 * rms[0]  # P-type learning at γ = 0.5: the error at least about halves twice
    assert passed[0] == 0.0 and passed[-1] == 1.0  # the untrained run leaves a gate, the practised one passes


def test_learning_update_steers_against_the_error_ahead():
    """The update is δ − g e(s + v T_L), smoothed and clipped: an error to the left (+) a lead ahead turns the
    learned steering to the right (−) at s, by g e where the error is long compared with the filter."""
    s = np.arange(0.0, 100.0, 0.5)
    dev = np.where((s > 40.0) & (s < 60.0), 0.2, 0.0)  # 0.2 m left of the path from 40 to 60 m
    new = practice_update(s, np.zeros(s.size), s, dev, 5.0, 0.9, 0.5, 3.0)
    assert new[np.searchsorted(s, 45.0)] == pytest.approx(-0.18, rel=1e-3)  # error at 50 m, g e = 0.18 rad
    assert abs(new[np.searchsorted(s, 70.0)]) < 1e-6  # no error 5 m after 70 m: nothing learned
    assert abs(new[np.searchsorted(s, 30.0)]) < 1e-6
    clipped = practice_update(s, np.zeros(s.size), s, 100 * dev, 5.0, 0.9, 0.5, 3.0)
    assert clipped.min() == pytest.approx(-3.0)  # held within ±limit
    # the gain: γ 2 i_s l_eff / (v T_L)², a hand value for i_s 15, l 2.6 m, 20 m/s, 0.5 s, γ 0.5
    assert learning_gain(15.0, 2.6, 20.0, 0.5, 0.5) == pytest.approx(0.5 * 2 * 15 * 2.6 / 100.0)
    with pytest.raises(InputError, match="speed"):
        learning_gain(15.0, 2.6, 0.0, 0.5, 0.5)


@pytest.mark.parametrize("key, value", [("practice_runs", -1), ("learning_rate", 0.0), ("learning_lead", "-0.5 s"),
                                        ("learning_smoothing", math.nan)])
def test_bad_practice_values_name_the_field(key, value):
    with pytest.raises(InputError, match=key):
        run("obstacle_avoidance", "compact_hatchback", speed="60 km/h", **{key: value})


def test_a_learned_table_is_checked():
    path = [(0.0, 0.0), (100.0, 0.0)]
    with pytest.raises(InputError, match="learned_steering"):
        ClosedLoop(path=path, speed="50 km/h", learned_steering=([0.0, 1.0, 0.5], [0.0, 0.0, 0.0]))
    with pytest.raises(InputError, match="learned_steering"):
        ClosedLoop(path=path, speed="50 km/h", learned_steering=([0.0, 1.0], [0.0, math.nan]))


def test_no_pass_above_the_speed_the_least_curvature_line_allows():
    """No line through the gates turns less than the least-curvature line (the LP's optimum, margin 0), so
    at v > sqrt(μ_y g / k_least) every line asks more than the tires' peak μ_y g: the car must fail."""
    car = load_vehicle("city_car")
    g = car.data.general
    values = get("obstacle_avoidance").values
    track = iso3888_2(g.width)
    gates = [(q.x_start, q.x_end, q.y_right, q.y_left) for q in track.gates]
    # the limit speed depends on the ramp ℓ_r = v T_r only weakly: iterate twice from 80 km/h
    v = 80 * KMH
    mu = min(t.mu_y for t in axle_tires(car))
    for _ in range(2):
        _, _, k = least_curvature_line(gates, g.cg_to_front_axle, g.cg_to_rear_axle, g.width, 0.0,
                                       v * values["build_up_time"], -lane_change.LEAD_IN, 100.0)
        v = math.sqrt(mu * G / k)
    m = run("obstacle_avoidance", car, speed=v * 1.02).metrics  # 2 % above: the bound, not the iteration
    assert m["passed"] == 0.0
    assert 60 * KMH < v < 90 * KMH  # the bound itself: R = 1/k ≈ 40 m at μ ≈ 0.9


def test_esc_raises_the_speed_the_van_reaches():
    """The light van is where the ESC acts most at the limit (searches in 2.5 km/h steps from 50 km/h: 65 km/h
    with ESC, 50 km/h without): searched from 50 km/h in 5 km/h steps, the van passes 55 km/h with its ESC and
    stops at 50 without."""
    van = load_vehicle("light_van")
    kw = dict(search=True, search_start="50 km/h", search_max="55 km/h", speed_step="5 km/h", max_failures=1)
    on = run("obstacle_avoidance", van, **kw).metrics
    off = run("obstacle_avoidance", van.with_changes({"brakes.esc_enabled": False}), **kw).metrics
    assert on["max_speed_passed"] >= 54.9 * KMH and min(_margins(on)) > 0.0
    assert off["max_speed_passed"] == pytest.approx(50 * KMH, abs=0.1 * KMH)


def test_limit_branch_is_the_old_law_where_no_limit_binds():
    """A lateral limit of 1e6 m/s² and a slip limit of 1.5 rad never bind: the limit branch then computes the
    preview law's very floating-point operations, so the run equals the default driver's (round-off only)."""
    path = [(0.0, 0.0), (40.0, 0.0), (80.0, 3.0), (140.0, 3.0)]
    base = dict(path=path, speed="60 km/h", duration="4 s")
    a = simulate("compact_hatchback", ClosedLoop(**base)).df
    b = simulate("compact_hatchback", ClosedLoop(**base, driver=DriverSettings(lateral_limit=1e6,
                                                                                slip_limit=1.5))).df
    for ch in ("steering_wheel_angle", "y", "yaw_rate"):
        assert np.allclose(a[ch].to_numpy(), b[ch].to_numpy(), rtol=0.0, atol=1e-12)


def test_the_double_lane_change_keeps_the_preview_point_driver():
    # ISO 3888-1 runs unchanged: centreline, no limits, no tracking lead (the old law's branch of the loop)
    v = get("double_lane_change").values
    assert (v["line"], v["driver_limits"], v["lead_time"]) == ("centreline", "none", 0.0)
