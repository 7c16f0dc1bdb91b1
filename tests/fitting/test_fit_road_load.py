"""Road load from a coast-down that vdlab simulated: the fit gives back the vehicle's own road load.

The truth is the vehicle file's: F0 = f0 m g, F1 = 0, F2 = fv m g + ½ρ CxAf (Wong §1.2, §3.1), with the
clutch-open mass factor (Wong §3.4). The full model differs from that equation of motion by well under
0.5 % of the coast-down time (docs/examples/coast_down.py: effective rolling radius, tire slip, pitch),
far below the intervals the 0.05 m/s noise gives.
"""

import numpy as np
import pytest

from vdlab.errors import InputError
from vdlab.fitting import COAST_DOWN_COLUMNS, fit_coast_down, fit_road_load, parse_log, road_load_changes
from vdlab.params.derived import G


def truth(car):
    r, m = car.data.resistances, car.data.general.mass
    return (r.rolling_resistance_f0 * m * G,
            r.rolling_resistance_fv * m * G + 0.5 * r.air_density * r.drag_coefficient * r.frontal_area)


def test_coast_down_recovers_the_vehicle_road_load(car, coast_down_log):
    """Two-term fit (vdlab's form): F0, F2 within their 95 % intervals, the intervals ≤ 5 % of F0 and
    ≤ 2.5 % of F2 (measured: ±3.3 % and ±1.4 % with 401 samples of 0.05 m/s noise, 120-74 km/h)."""
    text, _ = coast_down_log
    fit = fit_coast_down(parse_log(text, COAST_DOWN_COLUMNS, 10), car)
    f0, f2 = truth(car)
    print(f"F0 {fit.f0:.2f} ± {fit.half_width[0]:.2f} (truth {f0:.2f}) N; "
          f"F2 {fit.f2:.5f} ± {fit.half_width[2]:.5f} (truth {f2:.5f}) N/(m/s)²")
    assert abs(fit.f0 - f0) <= fit.half_width[0]
    assert abs(fit.f2 - f2) <= fit.half_width[2]
    assert fit.half_width[0] <= 0.05 * f0 and fit.half_width[2] <= 0.025 * f2
    assert fit.residual_rms == pytest.approx(0.05, rel=0.15)  # the residual is the noise put in
    r = car.data.resistances
    assert abs(fit.rolling_resistance_f0 - r.rolling_resistance_f0) <= fit.rolling_resistance_f0_half_width
    assert abs(fit.drag_area - r.drag_coefficient * r.frontal_area) <= fit.drag_area_half_width
    changed = car.with_changes(road_load_changes(fit, car))
    assert changed.data.resistances.drag_coefficient == pytest.approx(fit.drag_area / r.frontal_area)
    assert changed.data.resistances.rolling_resistance_f0 == pytest.approx(fit.rolling_resistance_f0)


def test_intervals_hold_the_truth_95_times_in_100(car, coast_down_log):
    """Coverage of the 95 % intervals: the simulated coast-down with 20 noise draws (seeds 0-19), both forms.

    With F1 free, F0 and F1 trade off over a 120-74 km/h range and the intervals are ~25 times wider,
    but they still hold the truth (F1 = 0). Each interval must hold it in at least 17 of 20 draws
    (binomial, p = 0.95: a 1.6 % chance of fewer for honest intervals; 100 draws gave 95-97 %).
    Noise-free, the full model's coast-down gives back F0 and F2 within 0.05 % (measured 0.02 %).
    """
    from vdlab.analysis.performance import rotating_mass_factor

    _, v = coast_down_log
    t = np.arange(v.size) * 0.1
    m, delta = car.data.general.mass, rotating_mass_factor(car, None)
    f0, f2 = truth(car)
    p, *_ = fit_road_load(t, v, m, delta, linear=False)
    assert p[1:] == pytest.approx([f0, f2], rel=5e-4)
    for linear, true in ((False, [f0, f2]), (True, [f0, 0.0, f2])):
        inside = np.zeros(len(true))
        for seed in range(20):
            noisy = v + np.random.default_rng(seed).normal(0.0, 0.05, v.size)
            p, _cov, half, _rms = fit_road_load(t, noisy, m, delta, linear=linear)
            inside += np.abs(p[1:] - true) <= half[1:]
        assert np.all(inside >= 17), (linear, inside)


def test_a_three_term_fit_writes_no_vehicle(car, coast_down_log):
    """vdlab's road load has no F1, so no vehicle is written from a fit that has one."""
    fit = fit_coast_down(parse_log(coast_down_log[0], COAST_DOWN_COLUMNS, 10), car, linear=True)
    assert fit.half_width[1] > 0.0
    with pytest.raises(InputError, match="linear"):
        road_load_changes(fit, car)


def test_exact_speed_time_curve_is_fitted_exactly():
    """A noise-free closed-form coast-down with F1 = 0: v(t) = a tan(atan(v0/a) − F2 a t/(δm)), a = √(F0/F2)."""
    m, delta, f0, f2, v0 = 1200.0, 1.04, 150.0, 0.45, 30.0
    a, k = np.sqrt(f0 / f2), f2 / (delta * m)
    t = np.linspace(0.0, 60.0, 121)
    v = a * np.tan(np.arctan(v0 / a) - k * a * t)  # ∫ dv/(F0 + F2 v²) = −t/(δm)
    p, _cov, _half, rms = fit_road_load(t, v, m, delta, linear=False)
    assert p == pytest.approx([v0, f0, f2], rel=1e-5)
    assert rms < 1e-6


def test_a_grade_column_is_taken_into_account(car):
    """The same closed-form curve on a 2 % uphill: m g sin θ adds to the road load, and the fit that reads
    the grade gives back F0, while one that ignores it finds F0 + m g sin θ."""
    m, delta, f0, f2, v0, grade = 1200.0, 1.0, 150.0, 0.45, 30.0, 0.02
    f0_seen = f0 + m * G * np.sin(np.arctan(grade))
    a, k = np.sqrt(f0_seen / f2), f2 / (delta * m)
    t = np.linspace(0.0, 40.0, 81)
    v = a * np.tan(np.arctan(v0 / a) - k * a * t)
    p, *_ = fit_road_load(t, v, m, delta, grade=np.full(t.size, grade), linear=False)
    assert p[1] == pytest.approx(f0, rel=1e-4)
    p, *_ = fit_road_load(t, v, m, delta, linear=False)
    assert p[1] == pytest.approx(f0_seen, rel=1e-4)


def test_a_log_that_is_not_a_coast_down_is_refused():
    t = np.linspace(0.0, 10.0, 20)
    with pytest.raises(InputError, match="expected a coast-down"):
        fit_road_load(t, np.full(t.size, 20.0), 1200.0, 1.0)
    with pytest.raises(InputError, match="at least 10"):
        fit_road_load(t[:5], 20.0 - t[:5], 1200.0, 1.0)
