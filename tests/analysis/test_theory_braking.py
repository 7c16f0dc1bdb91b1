"""Braking distribution against hand calculations (Wong §3.7) and the course's worked example.

Hatchback: P = 1380 * 9.81 = 13537.8 N, l1 = 1.028, l2 = 1.608, L = 2.636, h = 0.55 m,
brake torques 4000 / 1300 N m on equal radii -> fixed front share β = 4000/5300 = 0.754717.
"""

import numpy as np
import pytest

from vdlab.analysis import braking as br
from vdlab.errors import InputError

BETA = 4000 / 5300


@pytest.fixture(scope="module")
def geo(car):
    return br.BrakingGeometry.from_vehicle(car)


def test_ideal_curve_uses_each_axles_adhesion_equally(geo):
    z = np.linspace(0.1, 1.0, 10)
    fbf, fbr = br.ideal_brake_forces(geo, z)
    fzf, fzr = br.dynamic_axle_loads(geo, z)
    assert np.allclose(fbf + fbr, z * geo.weight, rtol=1e-12)  # Fbf + Fbr = m a
    assert np.allclose(fbf, z * fzf, rtol=1e-12)  # each axle at μ_opt = z
    assert np.allclose(fbr, z * fzr, rtol=1e-12)


def test_fixed_ratio_critical_deceleration(car, geo):
    # z = (β L − l2)/h = (0.754717 * 2.636 − 1.608)/0.55 = 0.693516 g
    brakes = br.installed_brakes(car)
    assert brakes.front_force_full / (brakes.front_force_full + brakes.rear_force_full) == pytest.approx(BETA)
    (z,) = br.critical_decelerations(geo, brakes)
    assert z == pytest.approx((BETA * 2.636 - 1.608) / 0.55, rel=1e-9)
    assert z == pytest.approx(0.693516, abs=1e-6)
    # there both axles use the same friction, f = z
    use = br.adhesion_utilisation(geo, brakes, [z])
    assert use.front[0] == pytest.approx(z, rel=1e-9) and use.rear[0] == pytest.approx(z, rel=1e-9)


def test_lock_order_below_and_above_the_critical_deceleration(car, geo):
    brakes = br.installed_brakes(car)
    # μ = 0.3 < z_crit: the front locks when β P z = μ P (l2 + h z)/L -> z = μ l2/(β L − μ h) = 0.264413
    low = br.lock_order(geo, brakes, 0.3)
    assert low.first.axle == "front"
    assert low.first.deceleration == pytest.approx(0.3 * 1.608 / (BETA * 2.636 - 0.3 * 0.55), rel=1e-9)
    assert low.efficiency == pytest.approx(low.first.deceleration / 0.3)
    # μ = 1.0 > z_crit: the rear locks when (1 − β) z = μ (l1 − h z)/L -> z = μ l1/((1 − β) L + μ h) = 0.859125
    high = br.lock_order(geo, brakes, 1.0)
    assert high.first.axle == "rear"
    assert high.first.deceleration == pytest.approx(1.028 / ((1 - BETA) * 2.636 + 0.55), rel=1e-9)


def test_lock_lines_cross_on_the_ideal_curve(geo):
    # at z = μ both axles are at their limit: the ideal point lies on both lock lines of that μ
    for mu in (0.3, 0.8):
        fbf, fbr = br.ideal_brake_forces(geo, mu)
        assert float(br.front_lock_line(geo, mu, fbf)) == pytest.approx(float(fbr), rel=1e-9)
        assert float(br.rear_lock_line(geo, mu, fbf)) == pytest.approx(float(fbr), rel=1e-9)


def test_course_example_valve():
    # Course: A = (3948.0, 1779.9) N at 0.4 g, B = (14789.5, 2497.8) N at 1.2 g. A's sum gives
    # P = 14319.75 N, B's sum gives P = 14406 N (inconsistent); we honour P = 14406 N and both front
    # forces: Fbf/(P z) = l2/L + (h/L) z at z = 0.4 and 1.2 ->
    # 3948.0/5762.4 = 0.685131 and 14789.5/17287.2 = 0.855517 -> h/L = 0.170386/0.8 = 0.212983,
    # l2/L = 0.685131 − 0.4 * 0.212983 = 0.599938
    geo = br.geometry_from_ideal_points(14406.0, 1.0, (0.4, 3948.0), (1.2, 14789.5))
    assert geo.cg_height == pytest.approx(0.212983, abs=1e-6)
    assert geo.cg_to_rear_axle == pytest.approx(0.599938, abs=1e-6)
    valve = br.valve_from_geometry(geo, 0.4, 1.2)
    assert valve.point_a[0] == pytest.approx(3948.0, abs=1e-6)
    assert valve.point_b[0] == pytest.approx(14789.5, abs=1e-6)
    assert valve.point_b[1] == pytest.approx(2497.8, abs=0.2)
    assert valve.point_a[1] == pytest.approx(0.4 * 14406 - 3948.0)  # 1814.4 N, not the course's 1779.9 N
    # slopes: below the knee Fbr/Fbf = 1814.4/3948.0 = 0.459574; chord A-B: 683.3/10841.5 = 0.063026;
    # rear/front pressure slope after the knee 0.063026/0.459574 = 0.137141
    assert valve.installed_ratio == pytest.approx(0.459574, abs=1e-6)
    assert valve.diagram_slope == pytest.approx(0.063026, abs=1e-6)
    assert valve.valve_slope == pytest.approx(0.137141, abs=1e-6)
    # installed with the knee at 0.4 of full pedal: the line meets the ideal curve again at 1.2 g
    brakes = br.InstalledBrakes(3948.0 / 0.4, valve.point_a[1] / 0.4, "valve", 0.4, valve.valve_slope)
    fbf, fbr = brakes.forces(0.4)
    assert float(fbf) == pytest.approx(3948.0) and float(fbr) == pytest.approx(1814.4)
    assert br.critical_decelerations(geo, brakes)[-1] == pytest.approx(1.2, abs=1e-9)
    knee = br.valve_through_points((3948.0, 1814.4), valve.point_b, front_force_full=3948.0 / 0.4)
    assert knee.knee_pedal == pytest.approx(0.4)


def test_stopping_distance_by_hand():
    # 100 km/h, a = 8 m/s², t_r = 1 s, t_b = 0.2 s:
    # reaction 27.778 m; build-up v t_b − a t_b²/6 = 5.5556 − 0.0533 = 5.5022 m;
    # full braking (27.778 − 0.8)²/(2*8) = 45.4883 m; total 78.768 m
    s = br.stopping_distance(100 / 3.6, 8.0, 1.0, 0.2)
    v = 100 / 3.6
    assert s.reaction == pytest.approx(v)
    assert s.build_up == pytest.approx(v * 0.2 - 8 * 0.04 / 6, rel=1e-12)
    assert s.full_braking == pytest.approx((v - 0.8) ** 2 / 16, rel=1e-12)
    assert s.total == pytest.approx(78.768, abs=1e-3)
    # no build-up: v t_r + v²/2a
    assert br.stopping_distance(v, 8.0, 1.0, 0.0).total == pytest.approx(v + v ** 2 / 16)


def test_bad_input_is_named():
    with pytest.raises(InputError, match="deceleration"):
        br.stopping_distance(10.0, 0.0)
    with pytest.raises(InputError, match="weight"):
        br.BrakingGeometry(-1.0, 1.0, 1.0, 0.5)
    with pytest.raises(InputError, match="meet_deceleration"):
        br.valve_from_geometry(br.BrakingGeometry(1e4, 1.0, 1.5, 0.5), 0.6, 0.4)
