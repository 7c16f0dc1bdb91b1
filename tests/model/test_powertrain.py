"""Powertrain kernels against hand calculations and fixed-step RK4 rigs."""

import math

import numpy as np
import pytest

import vdlab
from vdlab.model.powertrain import (
    CLUTCH_LOCK_TIME,
    DL_CLUTCH_SLIP,
    DL_CLUTCH_TORQUE,
    DL_EFFICIENCY,
    DL_ENGINE_ACCEL,
    DL_GEARBOX_INPUT_SPEED,
    DL_NOUT,
    DL_TOTAL_RATIO,
    DL_WHEEL_TORQUE_FL,
    DRIVE_ALL,
    DRIVE_FRONT,
    DRIVE_REAR,
    GOVERNOR_DROOP,
    LIMITER_BAND,
    driveline,
    driveline_wheel_inertia,
    engine_torque,
    front_torque_share,
    full_load_torque,
    pack_full_load_curve,
    rotating_mass_factor,
)
from vdlab.model.differentials import pack_differentials
from vdlab.params.derived import drag_line, full_load_curve

CAR = vdlab.load_vehicle("compact_hatchback").data
ENG = CAR.engine
TR = CAR.transmission
FULL, DRAG = pack_full_load_curve(ENG), np.ascontiguousarray(drag_line(ENG), dtype=np.float64)
CURVE = full_load_curve(ENG)  # scipy's PCHIP of the table: the reference for the compiled Hermite form
W_MIN, W_MAX = ENG.torque_curve_speed[0], ENG.torque_curve_speed[-1]
RATIOS = np.array(TR.gear_ratios, dtype=np.float64)
EFFS = np.array(TR.efficiencies, dtype=np.float64)
I_E = ENG.inertia + TR.gearbox_inertia
DT = 1e-3  # the integration step the vehicle model uses [s]


def _te(throttle, w):
    return engine_torque(throttle, w, FULL, DRAG, W_MIN, W_MAX, ENG.idle_speed, ENG.max_speed)


def _full(w):
    return float(CURVE(min(max(w, W_MIN), W_MAX)))


def _drag(w):
    return DRAG[0] + DRAG[1] * w


OPEN_DIFFERENTIALS = pack_differentials(TR)  # the library car's: open, the split alone


def _dl(we, wheels, m_other, inertias, throttle, clutch, gear, share, out):
    driveline(we, wheels, m_other, inertias, throttle, clutch, float(gear), FULL, DRAG, W_MIN, W_MAX,
              ENG.idle_speed, ENG.max_speed, ENG.inertia, TR.gearbox_inertia, RATIOS, EFFS, TR.reverse_ratio,
              TR.final_drive_ratio, share, TR.clutch_capacity, CLUTCH_LOCK_TIME, OPEN_DIFFERENTIALS, out)


# --- engine -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("w", [150.0, 250.0, 400.0, 550.0])  # inside the table, away from idle and limiter
def test_engine_full_and_zero_throttle_are_the_curves(w):
    # rounding only: the compiled Hermite form vs. scipy's piecewise polynomial of the same cubics
    assert _te(1.0, w) == pytest.approx(_full(w), rel=1e-12)
    assert _te(0.0, w) == pytest.approx(_drag(w), rel=1e-12)
    for theta in (0.25, 0.6):
        # the course's interpolation between minimum and maximum curves
        assert _te(theta, w) == pytest.approx(_drag(w) + theta * (_full(w) - _drag(w)), rel=1e-12)


def test_full_load_curve_held_at_table_ends():
    # 90 rad/s is above idle (no governor) but below the first table point: full load held at w_min,
    # which is the table's first torque (the curve passes through the points)
    assert _te(1.0, 90.0) == pytest.approx(ENG.torque_curve_torque[0], rel=1e-12)
    assert full_load_torque(FULL, 1e4) == pytest.approx(ENG.torque_curve_torque[-1], rel=1e-12)


def test_full_load_curve_through_the_points_without_overshoot():
    """PCHIP (Fritsch & Carlson 1980): T(ω_k) = T_k at every point and, on each interval, T stays between
    the two points' torques (monotone pieces): the 250 N m plateau is never exceeded (a 4th-order
    least-squares fit reaches 265.5 N m there)."""
    w, t = np.asarray(ENG.torque_curve_speed), np.asarray(ENG.torque_curve_torque)
    for wk, tk in zip(w, t):
        assert full_load_torque(FULL, wk) == pytest.approx(tk, abs=1e-9)
    for k in range(len(w) - 1):
        for x in np.linspace(w[k], w[k + 1], 41):
            tx = full_load_torque(FULL, x)
            assert min(t[k], t[k + 1]) - 1e-9 <= tx <= max(t[k], t[k + 1]) + 1e-9


def _rk4_free_engine(throttle, w0, t_end):
    w, history = w0, []
    f = lambda x: _te(throttle, x) / I_E  # noqa: E731  free engine: I_E dw/dt = T_e
    for _ in range(int(round(t_end / DT))):
        k1 = f(w)
        k2 = f(w + 0.5 * DT * k1)
        k3 = f(w + 0.5 * DT * k2)
        k4 = f(w + DT * k3)
        w += DT / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        history.append(w)
    return np.array(history)


def test_idle_governor_holds_idle():
    w = _rk4_free_engine(0.0, 300.0, 6.0)
    # hand calculation of the droop: T_drag + theta (T_full - T_drag) = 0 with theta from the governor line
    ws = ENG.idle_speed
    for _ in range(50):  # fixed point, contraction factor ~ 0.05
        theta = -_drag(ws) / (_full(ws) - _drag(ws))
        ws = ENG.idle_speed * (1.0 - GOVERNOR_DROOP * theta)
    assert w[-1] == pytest.approx(ws, rel=1e-9)  # converged steady state (time constant ~5 ms, 6 s run)
    assert 0.995 * ENG.idle_speed < w[-1] < ENG.idle_speed  # the documented droop (< 0.5 %)
    assert w.min() > 0.99 * ws  # approached from above without undershoot (first-order governor)


def test_rev_limiter_caps_speed():
    w = _rk4_free_engine(1.0, ENG.idle_speed, 3.0)
    # fuel faded to zero at max_speed: the free engine settles inside the band, never above max_speed
    assert w.max() <= ENG.max_speed
    assert w[-1] > ENG.max_speed * (1.0 - LIMITER_BAND)
    assert abs(w[-1] - w[-2]) < 1e-9  # steady, no limiter oscillation at 1 ms


# --- steady driving: torque at the wheels ------------------------------------------------------------------

def _steady_case(gear, drive, throttle):
    """Locked driveline at constant speed: the loads balance the drive torques (M_j = -T_j)."""
    share = front_torque_share(drive, 0.3)
    i_tot = (RATIOS[gear - 1] if gear > 0 else -TR.reverse_ratio) * TR.final_drive_ratio
    eta = EFFS[gear - 1] if gear > 0 else EFFS[0]
    we = 300.0
    wheel = we / i_tot  # every wheel at the same speed
    te = _te(throttle, we)
    eta_eff = eta if te >= 0 else 1.0 / eta
    k = np.array([share / 2, share / 2, (1 - share) / 2, (1 - share) / 2])
    expected = te * i_tot * eta_eff * k  # T_j = T_e i_k i_0 eta_k per open-differential share
    out = np.zeros(DL_NOUT)
    _dl(we, np.full(4, wheel), -expected, np.array([1.1, 1.1, 0.9, 0.9]), throttle, 0.0, gear, share, out)
    return out, expected, te, i_tot


@pytest.mark.parametrize("drive", ["front", "rear", "all"])
@pytest.mark.parametrize("gear", [1, 3, 6, -1])
@pytest.mark.parametrize("throttle", [1.0, 0.0])  # driving and overrun (engine braking)
def test_wheel_torque_is_engine_torque_times_ratio_and_efficiency(drive, gear, throttle):
    out, expected, te, i_tot = _steady_case(gear, drive, throttle)
    # rounding only: the lock-up torque equals T_e when nothing accelerates
    assert out[DL_CLUTCH_TORQUE] == pytest.approx(te, rel=1e-12)
    np.testing.assert_allclose(out[DL_WHEEL_TORQUE_FL:DL_WHEEL_TORQUE_FL + 4], expected, rtol=1e-12, atol=1e-9)
    assert out[DL_ENGINE_ACCEL] == pytest.approx(0.0, abs=1e-9)
    assert out[DL_TOTAL_RATIO] == i_tot
    assert out[DL_GEARBOX_INPUT_SPEED] == pytest.approx(300.0, rel=1e-14)
    if drive == "front":
        assert out[DL_WHEEL_TORQUE_FL + 2] == 0.0 and out[DL_WHEEL_TORQUE_FL + 3] == 0.0
    if drive == "rear":
        assert out[DL_WHEEL_TORQUE_FL] == 0.0 and out[DL_WHEEL_TORQUE_FL + 1] == 0.0
    if gear == -1 and throttle == 1.0:
        assert expected[0] + expected[2] < 0.0  # reverse drives backwards


@pytest.mark.parametrize("gear, clutch", [(0, 0.0), (3, 1.0)])
def test_neutral_or_open_clutch_leaves_engine_free(gear, clutch):
    out = np.zeros(DL_NOUT)
    _dl(400.0, np.full(4, 30.0), np.full(4, -50.0), np.ones(4), 0.7, clutch, gear, 1.0, out)
    np.testing.assert_array_equal(out[DL_WHEEL_TORQUE_FL:DL_WHEEL_TORQUE_FL + 4], 0.0)
    assert out[DL_CLUTCH_TORQUE] == 0.0
    assert out[DL_ENGINE_ACCEL] == pytest.approx(_te(0.7, 400.0) / I_E, rel=1e-14)  # I_E dw/dt = T_e


def test_slipping_clutch_transmits_its_capacity():
    out = np.zeros(DL_NOUT)
    # engine 200 rad/s above the gearbox input, half-pressed pedal: capacity 380 (1 - 0.5) N m
    _dl(400.0, np.full(4, 200.0 / (RATIOS[1] * TR.final_drive_ratio)), np.zeros(4), np.ones(4), 1.0, 0.5, 2,
        1.0, out)
    assert out[DL_CLUTCH_SLIP] == pytest.approx(200.0, rel=1e-12)
    assert out[DL_CLUTCH_TORQUE] == 0.5 * TR.clutch_capacity
    assert out[DL_EFFICIENCY] == EFFS[1]


# --- RK4 rigs ------------------------------------------------------------------------------------------------

def _rig(gear, throttle, w_engine0, v0, mass, t_end, resist):
    """Front-drive rig: engine state + four wheels; the vehicle mass is reflected onto the front wheels
    (rolling without slip, radius R), a constant resistance force acts at the front contacts."""
    r = 0.3
    iw = 1.0
    inertias = np.array([iw + mass * r * r / 2, iw + mass * r * r / 2, iw, iw])
    m_other = np.array([-resist * r / 2, -resist * r / 2, 0.0, 0.0])
    out = np.zeros(DL_NOUT)

    def f(x):
        _dl(x[0], x[1:], m_other, inertias, throttle, 0.0, gear, 1.0, out)
        d = np.empty(5)
        d[0] = out[DL_ENGINE_ACCEL]
        d[1:] = (out[DL_WHEEL_TORQUE_FL:DL_WHEEL_TORQUE_FL + 4] + m_other) / inertias
        return d, out[DL_CLUTCH_TORQUE], out[DL_CLUTCH_SLIP]

    x = np.array([w_engine0, v0 / r, v0 / r, v0 / r, v0 / r])
    tc, slip, states = [], [], []
    for _ in range(int(round(t_end / DT))):
        k1, c, s = f(x)
        tc.append(c)
        slip.append(s)
        k2 = f(x + 0.5 * DT * k1)[0]
        k3 = f(x + 0.5 * DT * k2)[0]
        k4 = f(x + DT * k3)[0]
        x = x + DT / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        states.append(x.copy())
    return np.array(states), np.array(tc), np.array(slip), inertias, m_other


def test_clutch_engagement_and_lock_up_with_vehicle_inertia():
    gear, mass, resist = 2, 1200.0, 300.0
    i_tot = RATIOS[gear - 1] * TR.final_drive_ratio
    # engine at 3000 rpm, gearbox input at 2000 rpm: the clutch slips, then locks
    v0 = 2000 * math.pi / 30 / i_tot * 0.3
    x, tc, slip, inertias, m_other = _rig(gear, 0.5, 3000 * math.pi / 30, v0, mass, 2.0, resist)
    assert np.all(np.isfinite(x))
    assert tc[0] == TR.clutch_capacity  # slipping: capacity, in the direction that closes the slip
    locked = np.flatnonzero(np.abs(tc) < TR.clutch_capacity)[0]
    assert np.all(np.abs(tc[locked:]) < TR.clutch_capacity)  # stays locked once locked (no chatter)
    # locked slip obeys d(slip)/dt = -slip/tau whatever the loads (documented): over 10 steps the ratio is
    # exp(-10 dt/tau) = 1/e; RK4's error at dt/tau = 0.1 is 1e-7 relative per step
    k = locked + 20
    assert slip[k + 10] / slip[k] == pytest.approx(math.exp(-10 * DT / CLUTCH_LOCK_TIME), rel=1e-5)
    # 1 s after lock-up the slip is far below 0.5 % of the engine speed
    later = locked + int(1.0 / DT)
    assert abs(slip[later]) < 1e-6 * x[later, 0]
    # hand calculation of the locked acceleration: (I_E i^2 eta + I_fl + I_fr) dw/dt = T_e i eta + M_fl + M_fr
    eta = EFFS[gear - 1]
    we = x[-1, 0]
    dw = (_te(0.5, we) * i_tot * eta + m_other[0] + m_other[1]) / (I_E * i_tot ** 2 * eta + inertias[0] + inertias[1])
    dw_sim = (x[-1, 1] - x[-2, 1]) / DT
    assert dw_sim == pytest.approx(dw, rel=1e-3)  # finite difference over one step of a slowly varying rate


def test_light_wheels_in_first_gear_stay_stable_at_1ms():
    # wheels in the air (no vehicle mass): reduced inertia of the relative mode ~ 0.01 kg m^2, the case a
    # stiff viscous clutch cannot take at 1 ms; the lock-up mode decays with tau whatever the inertia
    x, tc, slip, _, _ = _rig(1, 1.0, 150.0, 0.0, 0.0, 1.5, 0.0)
    assert np.all(np.isfinite(x))
    locked = np.flatnonzero(np.abs(tc) < TR.clutch_capacity)[0]
    assert locked * DT < 0.2
    assert np.all(np.abs(slip[locked + 200:]) < 1e-4 * x[locked + 200:, 0])
    # the rev limiter caps the locked engine and wheels
    assert x[:, 0].max() <= ENG.max_speed * (1 + 1e-6)
    i_tot = RATIOS[0] * TR.final_drive_ratio
    assert x[-1, 1] == pytest.approx(x[-1, 0] / i_tot, rel=1e-4)


# --- helpers -------------------------------------------------------------------------------------------------

def test_driveline_wheel_inertia_per_layout():
    out = np.zeros(4)
    for code, expected in ((DRIVE_FRONT, [0.025, 0.025, 0, 0]), (DRIVE_REAR, [0, 0, 0.025, 0.025]),
                           (DRIVE_ALL, [0.025] * 4)):
        driveline_wheel_inertia(float(code), 0.05, out)
        np.testing.assert_array_equal(out, expected)


def test_rotating_mass_factor_by_hand():
    # 1 + (4*0.9 + 0.95 * 10^2 * 0.2) / (1000 * 0.3^2) = 1 + 22.6 / 90
    assert rotating_mass_factor(1000.0, 0.3, 0.18, 0.02, 10.0, 0.95, 3.6) == pytest.approx(1 + 22.6 / 90, rel=1e-14)


def test_front_torque_share_rejects_unknown_layout():
    assert front_torque_share("all", 0.4) == 0.4
    with pytest.raises(ValueError, match="drive"):
        front_torque_share("middle", 0.5)
