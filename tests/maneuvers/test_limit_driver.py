"""ISO 3888-2 with the driver at the friction limit: passes near the limit with positive gate margins,
never above the speed the planned line's curvature allows, ESC on at least as fast as ESC off, and the
limit branch of the steering law is the old law wherever no limit binds."""

import math

import numpy as np
import pytest

from vdlab.analysis.tire_theory import axle_tires
from vdlab.driver.corridor import least_curvature_line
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


@pytest.mark.parametrize("car, speed", [("city_car", 60), ("suv", 60), ("compact_hatchback", 55)])
def test_passes_near_the_limit_with_positive_margins(car, speed):
    # speeds a little below the highest passed in the 1 km/h search of the driver's manual page
    m = run("obstacle_avoidance", car, speed=f"{speed} km/h").metrics
    assert m["passed"] == 1.0
    assert min(_margins(m)) > 0.0  # the standard's gate check: every corner point inside every lane
    assert m["max_speed_passed"] == pytest.approx(speed * KMH, rel=0.02)  # coasting: entry ≈ target
    assert m["exit_speed"] < m["entry_speed"]  # accelerator released, the tires' drag slows it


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


def test_esc_lets_the_van_pass_a_speed_it_fails_without():
    # the light van is where the ESC acts at the limit (highest passed in 1 km/h steps: 48 km/h on, 47 off)
    van = load_vehicle("light_van")
    on = run("obstacle_avoidance", van, speed="48 km/h").metrics
    off = run("obstacle_avoidance", van.with_changes({"brakes.esc_enabled": False}), speed="48 km/h").metrics
    assert on["passed"] == 1.0 and min(_margins(on)) > 0.0
    assert off["passed"] == 0.0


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
