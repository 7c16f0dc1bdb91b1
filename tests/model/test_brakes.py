"""Brake kernels: distribution by hand, friction holding, the ABS phases one by one, and an ABS quarter-car
rig with a transient tire on Burckhardt's friction curves."""

import math

import numpy as np
import pytest

from vdlab.model.brakes import (
    ABS_BUILD,
    ABS_BUILD_RATE,
    ABS_BUILD_SLOW,
    ABS_HOLD,
    ABS_ORIFICE_LINEAR,
    ABS_PHASE_BUILD_FAST,
    ABS_PHASE_HOLD,
    ABS_PHASE_HOLD_ACCEL,
    ABS_PHASE_HOLD_DECEL,
    ABS_PHASE_NORMAL,
    ABS_PHASE_RELEASE,
    ABS_PHASE_STEP_BUILD,
    ABS_PHASES,
    ABS_RELEASE,
    ABS_RELEASE_RATE,
    ABS_SLIP_SPEED_MIN,
    ABS_STEP_BUILD_RATIO,
    BRAKE_FIXED,
    BRAKE_VALVE,
    abs_mode,
    abs_mode_update,
    abs_phase,
    abs_pressure_rates,
    abs_timer,
    abs_valve,
    abs_wheel_mode,
    abs_wheel_slip,
    brake_speed_band,
    brake_torque_on_wheel,
    brake_torques,
    yaw_delay_limit,
)
from vdlab.model.state import FR

T_FRONT, T_REAR = 4000.0, 1300.0  # the default vehicle's axle torques at full pedal [N m]
ONES = np.ones(4)


def _caps(pedal, distribution, factor=ONES, knee=0.5, slope=0.3):
    out = np.zeros(4)
    brake_torques(pedal, factor, T_FRONT, T_REAR, float(distribution), knee, slope, out)
    return out


def test_fixed_distribution_by_hand():
    # 0.6 * 4000 / 2 = 1200 per front wheel, 0.6 * 1300 / 2 = 390 per rear wheel
    np.testing.assert_allclose(_caps(0.6, BRAKE_FIXED), [1200.0, 1200.0, 390.0, 390.0], rtol=1e-15)
    np.testing.assert_array_equal(_caps(0.0, BRAKE_FIXED), 0.0)
    np.testing.assert_allclose(_caps(1.7, BRAKE_FIXED), _caps(1.0, BRAKE_FIXED), rtol=0)  # pedal clipped


def test_proportioning_valve_below_and_above_knee():
    # below the knee (0.4 < 0.5) the valve passes the pressure: same as fixed
    np.testing.assert_allclose(_caps(0.4, BRAKE_VALVE), _caps(0.4, BRAKE_FIXED), rtol=1e-15)
    # above: p_r = 0.5 + 0.3 (0.9 - 0.5) = 0.62 -> 0.62 * 1300 / 2 = 403 per rear wheel; front unchanged 1800
    np.testing.assert_allclose(_caps(0.9, BRAKE_VALVE), [1800.0, 1800.0, 403.0, 403.0], rtol=1e-14)


def test_abs_factor_scales_each_wheel():
    caps = _caps(1.0, BRAKE_FIXED, np.array([1.0, 0.5, 0.0, 1.02]))
    # factor clipped to 0..1 (one RK step may overshoot the bound)
    np.testing.assert_allclose(caps, [2000.0, 1000.0, 0.0, 650.0], rtol=1e-15)


def test_friction_torque_opposes_spin_and_saturates():
    assert brake_torque_on_wheel(1000.0, 50.0, 2.0) == -1000.0
    assert brake_torque_on_wheel(1000.0, -50.0, 2.0) == 1000.0
    assert brake_torque_on_wheel(1000.0, 0.5, 2.0) == -250.0  # linear inside the band
    assert brake_torque_on_wheel(1000.0, 0.0, 2.0) == 0.0
    assert brake_speed_band(2000.0, 1.0, 1e-3) == pytest.approx(2.0, rel=1e-15)


def test_wheel_held_at_rest_without_chatter():
    # a drive torque of 300 N m against a 1000 N m brake: the wheel creeps at w_eps 300/1000 and stays there
    iw, cap, dt = 1.0, 1000.0, 1e-3
    eps = brake_speed_band(cap, iw, dt)
    w, hist = 0.0, []
    f = lambda w: (300.0 + brake_torque_on_wheel(cap, w, eps)) / iw  # noqa: E731
    for _ in range(500):
        k1 = f(w)
        k2 = f(w + 0.5 * dt * k1)
        k3 = f(w + 0.5 * dt * k2)
        k4 = f(w + dt * k3)
        w += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        hist.append(w)
    hist = np.array(hist)
    assert hist[-1] == pytest.approx(eps * 0.3, rel=1e-9)  # documented creep w_eps |M| / C
    assert np.all(np.diff(hist) >= 0)  # monotone approach (eigenvalue -1/dt: RK4 factor 0.375 > 0)


def test_abs_mode_packs_valve_phase_and_timer():
    for valve in (ABS_BUILD, ABS_HOLD, ABS_RELEASE, ABS_BUILD_SLOW):
        for phase in range(ABS_PHASES):
            for timer in (0, 1, 7, 1000):
                m = abs_mode(valve, phase, timer)
                assert (abs_valve(m), abs_phase(m), abs_timer(m)) == (valve, phase, timer)
    # the run's initial mode (ABS_BUILD) is NORMAL with the valve open
    assert (abs_valve(ABS_BUILD), abs_phase(ABS_BUILD), abs_timer(ABS_BUILD)) == (ABS_BUILD, ABS_PHASE_NORMAL, 0)


def test_abs_pressure_rates_orifice_flow():
    # release -R sqrt(f), build +B sqrt(1 - f), stepped build ABS_STEP_BUILD_RATIO of that, hold 0
    modes = np.array([abs_mode(v, ABS_PHASE_HOLD, 0) for v in (ABS_RELEASE, ABS_BUILD, ABS_BUILD_SLOW, ABS_HOLD)])
    rates = np.zeros(4)
    abs_pressure_rates(modes, np.array([0.25, 0.75, 0.75, 0.5]), ABS_RELEASE_RATE, ABS_BUILD_RATE, rates)
    np.testing.assert_allclose(rates, [-0.5 * ABS_RELEASE_RATE, 0.5 * ABS_BUILD_RATE,
                                       0.5 * ABS_STEP_BUILD_RATIO * ABS_BUILD_RATE, 0.0], rtol=1e-15)
    # zero at the bounds, linear (no infinite slope) just inside them
    abs_pressure_rates(modes, np.array([0.0, 1.0, 1.0, 0.0]), ABS_RELEASE_RATE, ABS_BUILD_RATE, rates)
    np.testing.assert_array_equal(rates, 0.0)
    h = 0.25 * ABS_ORIFICE_LINEAR
    abs_pressure_rates(modes, np.array([h, 1.0 - h, 1.0 - h, h]), ABS_RELEASE_RATE, ABS_BUILD_RATE, rates)
    np.testing.assert_allclose(rates[:2], [-ABS_RELEASE_RATE * h / np.sqrt(ABS_ORIFICE_LINEAR),
                                           ABS_BUILD_RATE * h / np.sqrt(ABS_ORIFICE_LINEAR)], rtol=1e-12)


def test_abs_wheel_slip_both_directions():
    assert abs_wheel_slip(18.0 / 0.3, 0.3, 20.0) == pytest.approx(0.1, rel=1e-12)  # braking forwards
    assert abs_wheel_slip(-18.0 / 0.3, 0.3, -20.0) == pytest.approx(0.1, rel=1e-12)  # braking in reverse
    assert abs_wheel_slip(22.0 / 0.3, 0.3, 20.0) == pytest.approx(-0.1, rel=1e-12)  # overrunning
    assert abs_wheel_slip(0.0, 0.3, 0.1) == pytest.approx(0.1 / ABS_SLIP_SPEED_MIN)  # near standstill


# thresholds of the unit tests: λ1, λ2, a, +a, +A [m/s²], hold 4 cycles
LAM1, LAM2, DEC, ACC, ACC_HIGH, HOLD = 0.15, 0.05, 16.0, 8.0, 40.0, 4


def _next(phase, lam, a, factor=0.8, timer=0):
    m = abs_wheel_mode(abs_mode(ABS_HOLD, phase, timer), lam, a, factor, LAM1, LAM2, DEC, ACC, ACC_HIGH, HOLD)
    return abs_phase(m), abs_valve(m), abs_timer(m)


def test_abs_phase_logic_first_cycle():
    # phase 1: pedal pressure until -a (hold, do not release: -a alone may come in the stable range) or λ1
    assert _next(ABS_PHASE_NORMAL, 0.05, -10.0)[:2] == (ABS_PHASE_NORMAL, ABS_BUILD)
    assert _next(ABS_PHASE_NORMAL, 0.05, -20.0)[:2] == (ABS_PHASE_HOLD_DECEL, ABS_HOLD)
    assert _next(ABS_PHASE_NORMAL, 0.20, -10.0)[:2] == (ABS_PHASE_RELEASE, ABS_RELEASE)
    # phase 2: release at λ1, back to the pedal's pressure when the deceleration falls below a
    assert _next(ABS_PHASE_HOLD_DECEL, 0.10, -20.0)[:2] == (ABS_PHASE_HOLD_DECEL, ABS_HOLD)
    assert _next(ABS_PHASE_HOLD_DECEL, 0.16, -20.0)[:2] == (ABS_PHASE_RELEASE, ABS_RELEASE)
    assert _next(ABS_PHASE_HOLD_DECEL, 0.10, -10.0)[:2] == (ABS_PHASE_NORMAL, ABS_BUILD)
    # phase 3: release while the deceleration is beyond a, then hold (the cycle count starts again)
    assert _next(ABS_PHASE_RELEASE, 0.30, -50.0, timer=3) == (ABS_PHASE_RELEASE, ABS_RELEASE, 4)
    assert _next(ABS_PHASE_RELEASE, 0.30, -10.0, timer=3) == (ABS_PHASE_HOLD, ABS_HOLD, 0)


def test_abs_phase_logic_reacceleration():
    # phase 4: hold while the wheel re-accelerates; +A (stable slip) builds, +a keeps holding
    assert _next(ABS_PHASE_HOLD, 0.20, 0.0, timer=1)[:2] == (ABS_PHASE_HOLD, ABS_HOLD)
    assert _next(ABS_PHASE_HOLD, 0.20, -20.0, timer=1)[:2] == (ABS_PHASE_RELEASE, ABS_RELEASE)  # still locking
    assert _next(ABS_PHASE_HOLD, 0.10, 50.0)[:2] == (ABS_PHASE_BUILD_FAST, ABS_BUILD)
    assert _next(ABS_PHASE_HOLD, 0.30, 50.0)[:2] == (ABS_PHASE_HOLD_ACCEL, ABS_HOLD)  # +A deep in slip: no build
    assert _next(ABS_PHASE_HOLD, 0.10, 10.0)[:2] == (ABS_PHASE_HOLD_ACCEL, ABS_HOLD)
    assert _next(ABS_PHASE_HOLD, -0.02, 0.0)[:2] == (ABS_PHASE_BUILD_FAST, ABS_BUILD)  # overrunning the car
    # no +a within the hold time (low μ): one release cycle while still slipping, else the stepped build
    assert _next(ABS_PHASE_HOLD, 0.10, 2.0, timer=HOLD - 1) == (ABS_PHASE_HOLD, ABS_RELEASE, 0)
    assert _next(ABS_PHASE_HOLD, 0.10, 2.0, timer=0) == (ABS_PHASE_HOLD, ABS_HOLD, 1)
    assert _next(ABS_PHASE_HOLD, 0.03, 2.0, timer=HOLD - 1)[:2] == (ABS_PHASE_STEP_BUILD, ABS_BUILD_SLOW)
    # phases 5 and 6: build while above +A, hold while above +a, then the stepped build (phase 7)
    assert _next(ABS_PHASE_BUILD_FAST, 0.08, 50.0)[:2] == (ABS_PHASE_BUILD_FAST, ABS_BUILD)
    assert _next(ABS_PHASE_BUILD_FAST, 0.08, 30.0)[:2] == (ABS_PHASE_HOLD_ACCEL, ABS_HOLD)
    assert _next(ABS_PHASE_HOLD_ACCEL, 0.08, 20.0)[:2] == (ABS_PHASE_HOLD_ACCEL, ABS_HOLD)
    assert _next(ABS_PHASE_HOLD_ACCEL, 0.08, 5.0)[:2] == (ABS_PHASE_STEP_BUILD, ABS_BUILD_SLOW)
    assert _next(ABS_PHASE_HOLD_ACCEL, 0.20, 20.0, timer=HOLD - 1)[:2] == (ABS_PHASE_HOLD_ACCEL, ABS_RELEASE)


def test_abs_phase_logic_stepped_build():
    # phase 7 -> 8: release at once on -a with slip (after the hold time: the wheel's ringing on its tire
    # after the last change is not a lock tendency), or on λ1; the pedal's pressure reached -> phase 1
    assert _next(ABS_PHASE_STEP_BUILD, 0.08, -10.0, timer=10)[:2] == (ABS_PHASE_STEP_BUILD, ABS_BUILD_SLOW)
    assert _next(ABS_PHASE_STEP_BUILD, 0.08, -20.0, timer=10)[:2] == (ABS_PHASE_RELEASE, ABS_RELEASE)
    assert _next(ABS_PHASE_STEP_BUILD, 0.08, -20.0, timer=1)[:2] == (ABS_PHASE_STEP_BUILD, ABS_BUILD_SLOW)
    assert _next(ABS_PHASE_STEP_BUILD, 0.03, -20.0, timer=10)[:2] == (ABS_PHASE_STEP_BUILD, ABS_BUILD_SLOW)
    assert _next(ABS_PHASE_STEP_BUILD, 0.16, 0.0, timer=1)[:2] == (ABS_PHASE_RELEASE, ABS_RELEASE)
    assert _next(ABS_PHASE_STEP_BUILD, 0.05, -5.0, factor=1.0, timer=10)[:2] == (ABS_PHASE_NORMAL, ABS_BUILD)


def _update(mode, lam, a_wheel, speed=20.0, pedal=1.0, enabled=1.0, select_low=1.0, accel=-9.0):
    """abs_mode_update on wheels with slips ``lam`` and circumferential accelerations ``a_wheel``."""
    r, vx = 0.3, np.full(4, speed)
    omega = vx * (1.0 - np.asarray(lam)) / r
    return abs_mode_update(mode, omega, np.asarray(a_wheel) / r, np.full(4, r), vx, np.full(4, 0.8), speed,
                           accel, pedal, enabled, select_low, LAM1, LAM2, DEC, ACC, ACC_HIGH, 0.02, 0.005, 2.0,
                           0.0, np.full(1, -1.0))


def test_abs_mode_update_inactive_and_select_low():
    # off, below abs_min_speed or with the pedal released: NORMAL with the valve open (the driver's pressure)
    for speed, pedal, enabled in ((1.0, 1.0, 1.0), (20.0, 0.0, 1.0), (20.0, 1.0, 0.0)):
        m = np.full(4, abs_mode(ABS_RELEASE, ABS_PHASE_RELEASE, 3), dtype=np.int64)
        assert _update(m, np.full(4, 0.5), np.full(4, -100.0), speed, pedal, enabled)  # valves changed
        np.testing.assert_array_equal(m, ABS_BUILD)
    # the front wheels on their own; select-low: the rear wheel with the larger slip sets both rear modes
    m = np.full(4, ABS_BUILD, dtype=np.int64)
    assert _update(m, [0.2, 0.05, 0.05, 0.2], [-100.0, -9.0, -9.0, -100.0])
    np.testing.assert_array_equal([abs_phase(k) for k in m], [ABS_PHASE_RELEASE, ABS_PHASE_NORMAL,
                                                              ABS_PHASE_RELEASE, ABS_PHASE_RELEASE])
    m = np.full(4, ABS_BUILD, dtype=np.int64)
    _update(m, [0.2, 0.05, 0.05, 0.2], [-100.0, -9.0, -9.0, -100.0], select_low=0.0)
    np.testing.assert_array_equal([abs_phase(k) for k in m], [ABS_PHASE_RELEASE, ABS_PHASE_NORMAL,
                                                              ABS_PHASE_NORMAL, ABS_PHASE_RELEASE])
    # the offset from the vehicle's deceleration: -25 m/s² on a car at -10 is 15 beyond it, not 16
    m = np.full(4, ABS_BUILD, dtype=np.int64)
    assert not _update(m, np.full(4, 0.05), np.full(4, -25.0), accel=-10.0)
    np.testing.assert_array_equal(m, ABS_BUILD)


def test_yaw_delay_limit_holds_the_higher_front_pressure_to_the_other_plus_a_growing_margin():
    """Limit = other ratio + band + clock/T: T = 1.5 s, 0.3 s after the first release the margin is
    0.02 + 0.2; with the other wheel at 0.3 the limit is 0.52. Above it by more than the band: release;
    above it: a build holds; at or below it, or once clock >= T, the wheel's own valve. Its phase is kept."""
    build = abs_mode(ABS_BUILD, ABS_PHASE_NORMAL, 0)
    released = yaw_delay_limit(build, 0.9, 0.3, 0.3, 1.5)
    assert (abs_valve(released), abs_phase(released)) == (ABS_RELEASE, ABS_PHASE_NORMAL)
    assert abs_valve(yaw_delay_limit(build, 0.53, 0.3, 0.3, 1.5)) == ABS_HOLD
    slow = abs_mode(ABS_BUILD_SLOW, ABS_PHASE_STEP_BUILD, 4)
    held = yaw_delay_limit(slow, 0.53, 0.3, 0.3, 1.5)
    assert (abs_valve(held), abs_phase(held), abs_timer(held)) == (ABS_HOLD, ABS_PHASE_STEP_BUILD, 4)
    assert yaw_delay_limit(build, 0.51, 0.3, 0.3, 1.5) == build
    assert yaw_delay_limit(build, 0.9, 0.3, 1.5, 1.5) == build  # the delay is over
    # the wheel with the lower pressure, or two wheels within the band, are left alone
    assert yaw_delay_limit(build, 0.3, 0.9, 0.0, 1.5) == build
    assert yaw_delay_limit(build, 0.81, 0.8, 0.0, 1.5) == build


def test_yaw_delay_clock_starts_at_the_first_front_release_and_stops_with_the_pedal():
    r, speed = 0.3, 20.0
    vx = np.full(4, speed)

    def update(mode, lam, clock, pedal=1.0, delay=1.5):
        omega = vx * (1.0 - np.asarray(lam)) / r
        abs_mode_update(mode, omega, np.full(4, -9.0) / r, np.full(4, r), vx, np.array([0.4, 1.0, 1.0, 1.0]),
                        speed, -9.0, pedal, 1.0, 1.0, LAM1, LAM2, DEC, ACC, ACC_HIGH, 0.02, 0.005, 2.0, delay,
                        clock)
        return clock[0]

    clock = np.full(1, -1.0)
    mode = np.full(4, ABS_BUILD, dtype=np.int64)
    assert update(mode, [0.05, 0.05, 0.05, 0.05], clock) == -1.0  # no wheel under control yet
    assert update(mode, [0.2, 0.05, 0.05, 0.05], clock) == -1.0  # FL released in this cycle
    assert update(mode, [0.2, 0.05, 0.05, 0.05], clock) == 0.0  # found released: the clock starts
    assert update(mode, [0.2, 0.05, 0.05, 0.05], clock) == pytest.approx(0.005)
    # FR at 1.0 against FL at 0.4 + 0.02 + 0.005/1.5: FR's valve releases, its phase stays NORMAL
    assert (abs_valve(mode[FR]), abs_phase(mode[FR])) == (ABS_RELEASE, ABS_PHASE_NORMAL)
    assert update(mode, [0.2, 0.05, 0.05, 0.05], clock, pedal=0.0) == -1.0  # pedal released: reset
    assert update(np.full(4, abs_mode(ABS_RELEASE, ABS_PHASE_RELEASE, 1), dtype=np.int64),
                  [0.2, 0.05, 0.05, 0.05], np.full(1, -1.0), delay=0.0) == -1.0  # off


def test_abs_thresholds_must_be_ordered():
    from vdlab.errors import InputError
    from vdlab.params import load_vehicle

    car = load_vehicle("compact_hatchback")
    with pytest.raises(InputError, match="abs_accel_threshold"):
        car.with_changes({"brakes.abs_accel_threshold": 50.0})  # +a above +A
    with pytest.raises(InputError, match="abs_slip_apply"):
        car.with_changes({"brakes.abs_slip_apply": 0.2})  # λ2 above λ1


# --- quarter-car rig --------------------------------------------------------------------------------------

G, R, IW, SIGMA = 9.81, 0.3, 1.0, 0.3  # [m/s²], rolling radius [m], spin inertia [kg m²], relaxation length [m]
FZ = 4129.0  # static front wheel load of the default vehicle [N]
M = FZ / G  # quarter-car mass [kg]
CAP = T_FRONT / 2  # front-wheel capacity at full pedal: 1.4 times the lock torque R μ_peak Fz on dry asphalt
# Burckhardt's friction curves μ(s) = c1 (1 - exp(-c2 s)) - c3 s (Kiencke & Nielsen, Automotive Control Systems)
SURFACES = {"dry": (1.2801, 23.99, 0.52), "wet": (0.857, 33.822, 0.347), "snow": (0.1946, 94.129, 0.0646)}
THRESHOLDS = (0.15, 0.05, 16.0, 8.0, 40.0, 0.02)  # the schema's defaults: λ1, λ2, a, +a, +A, hold time


def _peak(c):
    """Peak slip and friction of a Burckhardt curve (dμ/ds = 0)."""
    s = math.log(c[0] * c[1] / c[2]) / c[1]
    return s, c[0] * (1.0 - math.exp(-c[1] * s)) - c[2] * s


def _stop(abs_on, surface="dry", dt=1e-3, cycle=0.005, v0=20.0):
    """Full-pedal stop of a quarter car: states v, ω, ABS factor f and the tire deflection u of the
    contact-point model (σ du/dt + |v| u = -σ v_sx, Pacejka TVD §7.2), the force from the transient slip
    u/σ; RK4 at ``dt``, the ABS every ``cycle`` from the step-start slopes as in the run loop."""
    c = SURFACES[surface]
    x = np.array([v0, v0 / R, 1.0, 0.0])
    mode = np.full(4, ABS_BUILD, dtype=np.int64)
    caps, rates = np.zeros(4), np.zeros(4)
    eps = brake_speed_band(CAP, IW, dt)

    def f(x):
        v, w, fa, u = x
        s = min(abs(u / SIGMA), 1.0)
        fx = math.copysign(c[0] * (1.0 - math.exp(-c[1] * s)) - c[2] * s, u) * FZ
        brake_torques(1.0, np.full(4, fa), T_FRONT, T_REAR, float(BRAKE_FIXED), 0.5, 0.3, caps)
        abs_pressure_rates(mode, np.full(4, fa), ABS_RELEASE_RATE, ABS_BUILD_RATE, rates)
        return np.array([fx / M, (brake_torque_on_wheel(caps[0], w, eps) - R * fx) / IW, rates[0],
                         -(v - w * R) - abs(v) * u / SIGMA])

    every = max(1, round(cycle / dt))
    clock = np.full(1, -1.0)  # the yaw-moment build-up delay is off: one wheel, no axle
    dist, log, n = 0.0, [], 0
    while x[0] > 0.05:
        k1 = f(x)
        if n % every == 0:
            four = lambda q: np.full(4, q)  # noqa: E731 - the same wheel in every slot
            abs_mode_update(mode, four(x[1]), four(k1[1]), four(R), four(x[0]), four(x[2]), x[0], k1[0], 1.0,
                            float(abs_on), 1.0, *THRESHOLDS, every * dt, 2.0, 0.0, clock)
            k1 = f(x)
        log.append((n * dt, x[0], abs_wheel_slip(x[1], R, x[0])))
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        xn = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        dist += dt * 0.5 * (x[0] + xn[0])
        x = xn
        n += 1
        assert n < 100_000
    return dist, np.array(log)


@pytest.mark.parametrize("surface", sorted(SURFACES))
def test_abs_stops_near_peak_friction(surface):
    dist, log = _stop(True, surface)
    ideal = 20.0 ** 2 / (2 * _peak(SURFACES[surface])[1] * G)  # v²/(2 μ_peak g): no tire does better
    # lower bound: physics (1e-3 for the trapezoidal distance); upper: an ABS efficiency of 85 %, what a
    # first-generation cycle reaches (Bosch handbook: it cycles around the peak and loses force in each
    # release and in the stepped build below it)
    assert ideal * (1 - 1e-3) < dist < ideal / 0.85
    t, v, slip = log.T
    settled = (t > 0.5) & (v > 3.0)  # after the first cycle (a full-pedal step locks the wheel at once)
    assert slip[settled].max() < 0.5  # never near lock again (a locked wheel has slip 1)
    assert np.percentile(slip[settled], 95) < 0.3  # and mostly rolling within a few peak slips


def test_abs_result_independent_of_the_step():
    # the controller runs on its own 5 ms clock: halving the step changes the stop by far less than 1 %
    d1, _ = _stop(True, "dry", dt=1e-3)
    d05, _ = _stop(True, "dry", dt=5e-4)
    assert d05 == pytest.approx(d1, rel=0.01)


@pytest.mark.parametrize("surface", ["dry", "snow"])
def test_without_abs_the_wheel_locks(surface):
    dist, log = _stop(False, surface)
    t, v, slip = log.T
    assert np.all(slip[(t > 0.2) & (v > 5.0)] > 0.9)  # ω -> 0 (creeping in the friction band) while v > 0
    c = SURFACES[surface]
    locked = c[0] * (1.0 - math.exp(-c[1])) - c[2]  # μ(1): the locked tire slides on this
    sliding = 20.0 ** 2 / (2 * locked * G)
    # the whole stop on μ(1) but for the wheel's spin-down through the peak (< 0.1 s): up to 5 % shorter
    assert 0.95 * sliding < dist < sliding * (1 + 1e-3)
    assert _stop(True, surface)[0] < 0.85 * dist  # ABS clearly shorter
