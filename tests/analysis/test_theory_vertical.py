"""Quarter car, pitch-bounce, ISO 8608 and ISO 2631-1 against hand calculations
(Gillespie ch. 5; standards.md §8-§9)."""

import math

import numpy as np
import pytest

import vdlab
from vdlab.analysis import vertical as vert
from vdlab.errors import InputError


def test_massless_wheel_on_a_rigid_tire_gives_sqrt_k_over_m():
    # body frequency → √(k/m)/(2π) = √(20000/300)/(2π) = 1.299494 Hz
    qc = vert.QuarterCar(300.0, 1e-6, 20000.0, 0.0, 1e12)
    assert vert.quarter_car_modes(qc).body_frequency == pytest.approx(math.sqrt(20000 / 300) / (2 * math.pi),
                                                                     rel=1e-6)


def test_undamped_transmissibility_closed_form():
    # c = 0: Zs/Zr = k kt / ((k − ω² ms)(k + kt − ω² mu) − k²)
    ms, mu, k, kt = 380.0, 40.0, 25000.0, 220000.0
    qc = vert.QuarterCar(ms, mu, k, 0.0, kt)
    f = np.array([0.5, 2.0, 5.0])
    w2 = (2 * np.pi * f) ** 2
    hand = k * kt / ((k - w2 * ms) * (k + kt - w2 * mu) - k ** 2)
    t = vert.transmissibility(qc, f)
    assert np.allclose(t.body, np.abs(hand), rtol=1e-12)
    assert np.allclose(t.body_acceleration, w2 * np.abs(hand), rtol=1e-12)
    # at very low frequency the body follows the road and the tire load does not change
    low = vert.transmissibility(qc, [1e-4])
    assert low.body[0] == pytest.approx(1.0, abs=1e-6) and low.dynamic_tire_load[0] < 1e-3


def test_hatchback_front_quarter_car():
    car = vdlab.load_vehicle("compact_hatchback")
    qc = vert.quarter_car(car, "front")
    # sprung corner mass = 8258.26/2/9.81 − 40 = 380.91 kg
    assert qc.sprung_mass == pytest.approx(1380 * 1.608 / 2.636 / 2 - 40, rel=1e-9)
    # damper slopes beside 0: bump 200/0.15 = 1333.3, rebound 375/0.15 = 2500 -> mean 1916.7 N s/m
    assert qc.damping == pytest.approx(1916.667, abs=1e-2)
    modes = vert.quarter_car_modes(qc)
    # body: close to the ride rate's √(K/ms) = √(22449/380.91)/(2π) = 1.2218 Hz;
    # wheel hop close to √((k + kt)/mu)/(2π) = √(245000/40)/(2π) = 12.456 Hz
    assert modes.body_frequency == pytest.approx(1.2218, rel=5e-3)
    assert modes.wheel_hop_frequency == pytest.approx(12.456, rel=5e-3)
    assert 0.2 < modes.body_damping_ratio < 0.35


def test_pitch_bounce_uncoupled_and_coupled():
    # b = c, Kf = Kr: bounce √(2K/M) = √(80000/1200) -> 1.29949 Hz; pitch √(K(b² + c²)/(M k²))
    # = √(40000 * 3.38/(1200 * 1.5)) = √75.111 -> 1.37934 Hz, node at the CG
    pb = vert.pitch_bounce_modes(1200.0, 1.5, 1.3, 1.3, 40000.0, 40000.0)
    assert pb.bounce_frequency == pytest.approx(math.sqrt(80000 / 1200) / (2 * math.pi), rel=1e-12)
    assert pb.pitch_frequency == pytest.approx(math.sqrt(40000 * 3.38 / 1800) / (2 * math.pi), rel=1e-12)
    assert pb.pitch_node == 0.0
    # coupled: the two frequencies are the roots of det(K − ω² M) for z = Z − x θ:
    # K = [[Kf + Kr, −(Kf b − Kr c)], [−(Kf b − Kr c), Kf b² + Kr c²]], M = diag(M, M k²)
    M, k2, b, c, kf, kr = 1200.0, 1.6, 1.1, 1.5, 36000.0, 42000.0
    K = np.array([[kf + kr, -(kf * b - kr * c)], [-(kf * b - kr * c), kf * b ** 2 + kr * c ** 2]])
    w = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([M, M * k2]), K)).real)) / (2 * np.pi)
    pb = vert.pitch_bounce_modes(M, k2, b, c, kf, kr)
    assert sorted([pb.bounce_frequency, pb.pitch_frequency]) == pytest.approx(list(w), rel=1e-10)
    assert abs(pb.bounce_node) > max(b, c) > abs(pb.pitch_node)


def test_pitch_bounce_of_a_vehicle_uses_the_sprung_bodys_own_pitch_inertia():
    """The body that pitches on the springs is the vehicle less its wheels: its pitch inertia is the vehicle's
    less, by the parallel-axis theorem, about Σ m_u x_u² of the wheel masses at the axles (x_u from the sprung
    CG; their heights and the CG shift add < 1 %); the model packs the same body."""
    car = vdlab.load_vehicle("compact_hatchback")
    g, d = car.data.general, car.derived
    b = d.sprung_cg_to_front_axle
    c = g.wheelbase - b
    by_hand = g.pitch_inertia - 2 * g.unsprung_mass_front * b ** 2 - 2 * g.unsprung_mass_rear * c ** 2
    k2 = vert.sprung_radius_of_gyration_sq(car)
    assert k2 * d.sprung_mass == pytest.approx(by_hand, rel=0.01)
    assert k2 * d.sprung_mass < g.pitch_inertia
    pb = vert.pitch_bounce(car)
    want = vert.pitch_bounce_modes(d.sprung_mass, k2, b, c, 2 * d.ride_rate_front, 2 * d.ride_rate_rear)
    assert pb == want
    assert vert.dynamic_index(car) == pytest.approx(k2 / (b * c), rel=1e-12)
    assert vert.dynamic_index(car) < 0.95  # the compact car's axles couple through pitch


def test_iso8608_classes_and_psd():
    assert vert.road_class_psd("C") == 256e-6
    assert vert.classify_road(31.9e-6) == "A"
    assert vert.classify_road(32e-6) == "B"  # lower limit inclusive
    assert vert.classify_road(511e-6) == "C"
    assert vert.classify_road(512e-6) == "D"
    assert vert.classify_road(131072e-6) == "H"
    # w = 2: G_d(0.2) = G_d(n0)/4
    assert float(vert.road_psd(0.2, 64e-6)) == pytest.approx(16e-6)
    # RMS height against a numeric integral of the PSD over 0.011-2.83 cycles/m
    n = np.geomspace(0.011, 2.83, 20001)
    assert vert.road_rms(256e-6) == pytest.approx(math.sqrt(np.trapezoid(vert.road_psd(n, 256e-6), n)), rel=1e-6)


def test_wk_and_wd_weighting_against_the_table():
    # standards.md §9 check values (ISO 2631-1 Table 3 as recalled), tolerance 2 %
    f = [0.5, 1, 2, 4, 5, 6.3, 8, 10, 16, 31.5, 63, 80]
    wk = [0.418, 0.482, 0.531, 0.967, 1.039, 1.054, 1.036, 0.988, 0.769, 0.405, 0.186, 0.132]
    wd = [0.853, 1.011, 0.890, 0.512, 0.409, 0.323, 0.253, 0.202, 0.125, 0.063, 0.030, 0.021]
    assert np.allclose(vert.iso2631_weighting(f, "Wk"), wk, rtol=0.02)
    assert np.allclose(vert.iso2631_weighting(f, "Wd"), wd, rtol=0.02)


def test_comfort_reactions_overlap():
    assert vert.comfort_reactions(0.2) == ("not uncomfortable",)
    assert vert.comfort_reactions(0.55) == ("a little uncomfortable", "fairly uncomfortable")
    assert vert.comfort_reactions(3.0) == ("extremely uncomfortable",)


def test_rigid_car_feels_the_road_acceleration():
    # a very stiff quarter car follows the road: G_a(f) = (2πf)⁴ G_d(f/v)/v = (2π)⁴ G_d(n0) n0² v f²
    # -> σ_a² = (2π)⁴ G_d(n0) n0² v (f2³ − f1³)/3 with f = v n over n = 0.011-2.83 cycles/m
    qc = vert.QuarterCar(300.0, 30.0, 1e12, 0.0, 1e13)
    v, gd0 = 20.0, 16e-6
    f1, f2 = v * 0.011, v * 2.83
    hand = math.sqrt((2 * math.pi) ** 4 * gd0 * 0.01 * v * (f2 ** 3 - f1 ** 3) / 3)
    rc = vert.ride_comfort(qc, v, "A", points=20000)
    assert rc.rms_body_acceleration == pytest.approx(hand, rel=1e-3)
    assert rc.weighted_rms_acceleration < rc.rms_body_acceleration


def test_suspension_predesign_round_trip():
    # K = (2π 1.2)² 380 = 21602.6 N/m; with kt = 220 kN/m, k = K kt/(kt − K) = 23955.0 N/m;
    # c = 2 ζ √(k ms) = 0.6 √(23955.0 * 380) = 1810.3 N s/m
    d = vert.suspension_predesign(380.0, 1.2, 0.3, 220000.0)
    K = (2 * math.pi * 1.2) ** 2 * 380
    assert d.ride_rate == pytest.approx(K, rel=1e-12)
    assert d.spring_rate == pytest.approx(K * 220000 / (220000 - K), rel=1e-12)
    assert d.damping == pytest.approx(0.6 * math.sqrt(d.spring_rate * 380), rel=1e-12)
    # a massless wheel on that spring and tire has the target frequency
    qc = vert.QuarterCar(380.0, 1e-6, d.spring_rate, 0.0, 220000.0)
    assert vert.quarter_car_modes(qc).body_frequency == pytest.approx(1.2, rel=1e-6)


def test_one_damping_ratio_definition_in_predesign_and_modes(car):
    """The predesign's ζ is the modal ζ = −Re λ/|λ| that quarter_car_modes reports. Without the wheel it is
    Gillespie's c/√(4 k M) (1-DOF: λ = −ζ ω ± i ω √(1 − ζ²), so −Re λ/|λ| = ζ exactly); with the wheel the
    body mode of the designed corner has the asked ζ (root finding to 1e-9), and Gillespie's formula on the
    same corner would give it less (the damper's stroke is shared with the tire)."""
    ms = 380.0
    alone = vert.suspension_predesign(ms, 1.2, 0.3)
    assert alone.damping == pytest.approx(0.6 * math.sqrt(alone.spring_rate * ms), rel=1e-12)
    lam = np.roots([ms, alone.damping, alone.spring_rate])  # m s² + c s + k = 0
    assert -lam[0].real / abs(lam[0]) == pytest.approx(0.3, rel=1e-12)
    d = vert.predesign_for(car, "front", 1.2, 0.3)
    qc = vert.quarter_car(car, "front")
    designed = vert.QuarterCar(qc.sprung_mass, qc.unsprung_mass, d.spring_rate, d.damping, qc.tire_stiffness,
                               qc.tire_damping)
    assert vert.quarter_car_modes(designed).body_damping_ratio == pytest.approx(0.3, abs=1e-8)
    gillespie = 2 * 0.3 * math.sqrt(d.spring_rate * qc.sprung_mass)
    assert d.damping > gillespie
    naive = vert.QuarterCar(qc.sprung_mass, qc.unsprung_mass, d.spring_rate, gillespie, qc.tire_stiffness,
                            qc.tire_damping)
    assert vert.quarter_car_modes(naive).body_damping_ratio < 0.29


def test_bad_input_is_named():
    with pytest.raises(InputError, match="road_class"):
        vert.road_class_psd("Z")
    with pytest.raises(InputError, match="sprung_mass"):
        vert.QuarterCar(0.0, 40.0, 2e4, 1e3, 2e5)
    with pytest.raises(InputError, match="tire_stiffness"):
        vert.suspension_predesign(380.0, 5.0, 0.3, 1e5)
