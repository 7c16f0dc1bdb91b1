"""Each estimating method against its formula, worked by hand for the compact hatchback's figures."""

import math

import numpy as np
import pytest

from vdlab.estimation import methods as m
from vdlab.estimation import parse_tire_size
from vdlab.model.tires.pacejka89 import A_1987, B_1987

TIRE = parse_tire_size("205/55 R16 91V")


def test_cg_height_and_inertias():
    assert m.cg_height(1.456) == pytest.approx(0.546)  # 0.375 x 1.456 m
    ix, iy, iz = m.inertias(1380.0, 4.284, 1.789)
    assert ix == pytest.approx(1380 * 0.5725 ** 2, rel=1e-3)  # kx = 0.32 x 1.789 = 0.5725 m
    assert iy == pytest.approx(1380 * 1.1995 ** 2, rel=1e-3)  # ky = 0.28 x 4.284
    assert iz == pytest.approx(1380 * 1.2638 ** 2, rel=1e-3)  # kz = 0.295 x 4.284


def test_wheel_and_unsprung_masses():
    wm = m.wheel_mass(TIRE)
    assert wm == pytest.approx(146 * 0.205 * 0.6319, rel=1e-3)  # 18.9 kg: outer diameter 2 x 0.31595 m
    assert m.unsprung_mass(wm, "front") == pytest.approx(wm + 20)
    assert m.unsprung_mass(wm, "solid") == pytest.approx(wm + 40)
    assert m.wheel_inertia(19.0, 0.316, True) == pytest.approx(0.5 * 19 * 0.316 ** 2)


def test_tire_stiffness_scales_with_load_capacity():
    assert m.tire_vertical_stiffness(TIRE) == pytest.approx(220e3)
    assert m.tire_vertical_stiffness(parse_tire_size("255/55 R20 110W")) == pytest.approx(220e3 * 1060 / 615)
    assert m.loaded_radius(TIRE, 220e3, 4129.0) == pytest.approx(0.31595 - 4129 / 220e3)


def test_spring_rate_gives_the_ride_frequency():
    ms, kt = 382.0, 220e3
    k = m.spring_rate_for_frequency(ms, 1.25, kt)
    kr = k * kt / (k + kt)  # spring and tire in series
    assert math.sqrt(kr / ms) / (2 * math.pi) == pytest.approx(1.25)
    assert kr == pytest.approx(382 * (2 * math.pi * 1.25) ** 2)  # 23.56 kN/m


def test_damper_curve_damping_ratio_and_split():
    kr, ms = 23.56e3, 382.0
    v, f = m.damper_curve(kr, ms, 0.25)
    c = 0.25 * 2 * math.sqrt(kr * ms)  # 1500 N s/m
    i0 = v.index(0.15)
    assert (f[i0] - f[v.index(-0.15)]) / 0.3 == pytest.approx(c, rel=1e-3)  # mean of bump and rebound
    assert -f[v.index(-0.15)] / f[i0] == pytest.approx(3.0, rel=1e-3)  # rebound : bump
    assert all(np.diff(f) > 0) and all(np.diff(v) > 0)


def test_roll_stiffness_for_a_gradient():
    mh, grad = 620.0, math.radians(5.5) / m.G
    k = m.required_roll_stiffness(mh, grad)
    assert mh / (k - mh * m.G) == pytest.approx(grad)  # φ/a_y = M h / (K - M h g)
    i0 = m.bar_polar_moment(20e3, 1.5)
    assert 80e9 * i0 / 1.0 * 1.5 ** 2 / 0.25 ** 2 == pytest.approx(20e3)  # K = G I0/Lb t²/lb²


def test_frontal_area_and_drag_from_top_speed():
    area = m.frontal_area(1.789, 1.456)
    assert area == pytest.approx(0.84 * 1.789 * 1.456)
    v = m.top_speed_at_power(104.5e3, 1380, 0.010, 6.5e-6, 0.275 * area)
    f = 0.010 + 6.5e-6 * v * v
    assert (f * 1380 * m.G + 0.5 * 1.225 * 0.275 * area * v * v) * v == pytest.approx(104.5e3, rel=1e-6)
    assert m.drag_coefficient_from_top_speed(104.5e3, v, 1380, 0.010, 6.5e-6, area) == pytest.approx(0.275)


def test_torque_curve_passes_the_given_points_with_the_power_peak_at_its_speed():
    rpm = math.pi / 30
    w, t = m.torque_curve(110e3, 6000 * rpm, 250.0, 1500 * rpm, 3500 * rpm, 6500 * rpm)
    w, t = np.array(w), np.array(t)
    assert t.max() == pytest.approx(250.0) and w[t.argmax()] == pytest.approx(1500 * rpm, rel=1e-4)
    assert np.interp(3500 * rpm, w, t) == pytest.approx(250.0)  # the plateau's end
    p = w * t
    fine = np.linspace(3500 * rpm, 6500 * rpm, 301)
    parabola = 110e3 - (110e3 - 250 * 3500 * rpm) / (2500 * rpm) ** 2 * (fine - 6000 * rpm) ** 2
    assert np.interp(6000 * rpm, w, p) == pytest.approx(110e3, rel=2e-3)  # rated power at its speed
    assert np.interp(fine, w, p) == pytest.approx(parabola, rel=0.01)  # points on the parabola
    assert np.all(np.diff(w) > 0) and len(w) >= 5


def test_gear_ratios_are_geometric():
    r = m.gear_ratios(5, 2.7, 14.0, 3.9)
    assert r[0] * 3.9 == pytest.approx(14.0, abs=0.01) and r[-1] * 3.9 == pytest.approx(2.7, abs=0.01)
    q = np.array(r[1:]) / np.array(r[:-1])
    assert q == pytest.approx(q[0], rel=2e-3)


def test_brakes_front_torque_and_fixed_share():
    assert m.front_brake_torque(1380, 0.302) == pytest.approx(0.98 * 1380 * m.G * 0.302)
    assert m.fixed_front_share(1.608, 0.546, 2.636) == pytest.approx((1.608 + 0.546 * 0.85) / 2.636)


def _lateral(a, fz):  # D and BCD of Pacejka '89 at fz [kN] (SAE 870421), a plain reference
    return (a[1] * fz ** 2 + a[2] * fz), a[3] * math.sin(a[4] * math.atan(a[5] * fz))


def _longitudinal(b, fz):
    return (b[1] * fz ** 2 + b[2] * fz), (b[3] * fz ** 2 + b[4] * fz) * math.exp(-b[5] * fz), \
        b[6] * fz ** 2 + b[7] * fz + b[8]


@pytest.mark.parametrize("lam", [0.8, 1.0, 1.7])
def test_pacejka_similarity_gives_lambda_times_the_force_at_lambda_times_the_load(lam):
    a, b = m.pacejka_similarity(A_1987, B_1987, lam)
    for fz in (2.0, 4.0, 6.0):
        d_ref, s_ref = _lateral(A_1987, fz)
        d, s = _lateral(a, lam * fz)
        assert d == pytest.approx(lam * d_ref, rel=1e-4) and s == pytest.approx(lam * s_ref, rel=1e-4)
        e_ref = A_1987[6] * fz ** 2 + A_1987[7] * fz + A_1987[8]
        assert a[6] * (lam * fz) ** 2 + a[7] * lam * fz + a[8] == pytest.approx(e_ref, rel=1e-4, abs=1e-6)
        dx_ref, sx_ref, ex_ref = _longitudinal(B_1987, fz)
        dx, sx, ex = _longitudinal(b, lam * fz)
        assert (dx, sx, ex) == pytest.approx((lam * dx_ref, lam * sx_ref, ex_ref), rel=1e-4)
