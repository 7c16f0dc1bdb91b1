"""Differentials (vdlab.model.differentials): the open split bit for bit, the limited-slip torque bias ratio,
the locked axle's one speed, the stabilised lock-up law, and a μ-split launch of the library car with each."""

import math

import numpy as np
import pytest

import vdlab
from vdlab.errors import InputError
from vdlab.maneuvers.open_loop import OpenLoop
from vdlab.model.differentials import (DIFF_CENTRE, DIFF_COUPLING_CAPACITY, DIFF_COUPLING_STIFFNESS, DIFF_FRONT,
                                       DIFF_LIMITED_SLIP, DIFF_LOCKED, DIFF_COUPLING, DIFF_N, DIFF_REAR,
                                       SP_CENTRE_LOCK, SP_FRONT_LOCK, SP_FRONT_TORQUE, SP_N, SP_REAR_LOCK,
                                       SP_REAR_TORQUE, bias_capacity, pack_differentials, split_drive_torque)
from vdlab.road.map import RoadMap

TAU = 0.01  # the lock-up time the driveline uses (powertrain.CLUTCH_LOCK_TIME)


def _diff(front=0, rear=0, centre=0, bias=2.5, preload=0.0, stiffness=200.0, capacity=1500.0):
    d = np.zeros(DIFF_N)
    for k, kind in ((DIFF_FRONT, front), (DIFF_REAR, rear), (DIFF_CENTRE, centre)):
        d[k:k + 3] = kind, bias, preload
    d[DIFF_COUPLING_STIFFNESS] = stiffness
    d[DIFF_COUPLING_CAPACITY] = capacity
    return d


def _split(t, share, w, m, inertia, diff):
    out = np.zeros(SP_N)
    split_drive_torque(t, share, np.asarray(w, float), np.asarray(m, float), np.asarray(inertia, float), diff, TAU,
                       out)
    return out


@pytest.mark.parametrize("share", [1.0, 0.0, 0.4])
def test_open_differentials_split_bit_for_bit_as_before(share):
    """All open: T_fl = T_fr = (s/2) T, T_rl = T_rr = ((1-s)/2) T, the expressions of the open differentials
    the driveline had (k_j T with k_f = s/2, k_r = (1-s)/2), equal as floats whatever the wheel speeds."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        t = rng.normal(0.0, 2000.0)
        out = _split(t, share, rng.normal(0, 50, 4), rng.normal(0, 500, 4), rng.uniform(0.5, 2, 4), _diff())
        k_f, k_r = 0.5 * share, 0.5 * (1.0 - share)
        assert list(out[:4]) == [k_f * t, k_f * t, k_r * t, k_r * t]
        assert out[SP_FRONT_LOCK] == out[SP_REAR_LOCK] == out[SP_CENTRE_LOCK] == 0.0


def test_bias_capacity_is_the_torque_bias_ratio_or_the_preload():
    """|T_a - T_b| ≤ max(T_pre, (TBR-1)/(TBR+1)|T_in|): at the limit T_high/T_low = TBR (hand calculation:
    TBR 3, T_in 1000 N m: difference 500 N m, outputs 750 and 250 N m)."""
    assert bias_capacity(3.0, 0.0, 1000.0) == pytest.approx(500.0)
    assert bias_capacity(3.0, 0.0, -1000.0) == pytest.approx(500.0)  # overrun biases the same way
    assert bias_capacity(3.0, 80.0, 10.0) == pytest.approx(80.0)  # the preload holds at low input torque


def test_limited_slip_sends_tbr_times_the_torque_to_the_slower_wheel():
    """A front limited-slip differential whose left wheel spins (ω_l > ω_r): saturated, the right (slower)
    wheel carries TBR times the left's torque, the sum is the input (the differential's torque balance)."""
    out = _split(1200.0, 1.0, [60.0, 12.0, 12.0, 12.0], [-150.0, -900.0, 0, 0], [1.1, 1.1, 1.0, 1.0],
                 _diff(front=DIFF_LIMITED_SLIP, bias=2.5))
    assert out[1] / out[0] == pytest.approx(2.5, rel=1e-12)
    assert out[0] + out[1] == pytest.approx(1200.0, rel=1e-12)
    assert out[SP_FRONT_LOCK] == pytest.approx(out[0] - out[1])
    assert out[2] == out[3] == 0.0  # the rear axle is not driven


def test_locked_axle_makes_the_speed_difference_decay_with_the_lock_time():
    """Locked: whatever the other torques, I dω/dt = T_drive + M on each wheel gives d(ω_a - ω_b)/dt =
    -(ω_a - ω_b)/τ exactly (the constraint's Baumgarte law)."""
    w = np.array([20.3, 20.0, 19.0, 19.5])
    m = np.array([-300.0, -1200.0, -100.0, -900.0])
    inertia = np.array([1.1, 1.3, 0.9, 1.0])
    out = _split(1500.0, 0.5, w, m, inertia, _diff(front=DIFF_LOCKED, rear=DIFF_LOCKED))
    acc = (out[:4] + m) / inertia
    assert acc[0] - acc[1] == pytest.approx(-(w[0] - w[1]) / TAU, rel=1e-10)
    assert acc[2] - acc[3] == pytest.approx(-(w[2] - w[3]) / TAU, rel=1e-10)
    assert out[SP_FRONT_TORQUE] + out[SP_REAR_TORQUE] == pytest.approx(1500.0)


def test_locked_centre_makes_the_axle_speeds_meet_and_the_coupling_is_bounded_by_its_capacity():
    """Centre locked: the axles' mean speeds approach with -Δω/τ (equal inertias: the axle differentials'
    transfers do not change it). Coupling: |D_c| = min(C_max, k |Δω|) while it slips, towards the slower axle."""
    w = np.array([30.0, 30.0, 20.0, 20.0])
    m = np.array([-200.0, -200.0, -800.0, -800.0])
    inertia = np.full(4, 1.2)
    out = _split(1000.0, 0.6, w, m, inertia, _diff(centre=DIFF_LOCKED))
    acc = (out[:4] + m) / inertia
    assert 0.5 * (acc[0] + acc[1] - acc[2] - acc[3]) == pytest.approx(-10.0 / TAU, rel=1e-10)
    out = _split(1000.0, 0.6, w, m, inertia, _diff(centre=DIFF_COUPLING, stiffness=20.0, capacity=1500.0))
    assert out[SP_CENTRE_LOCK] == pytest.approx(-20.0 * 10.0)  # k Δω = 200 N m below the capacity, to the rear
    out = _split(1000.0, 0.6, w, m, inertia, _diff(centre=DIFF_COUPLING, stiffness=200.0, capacity=1500.0))
    assert out[SP_CENTRE_LOCK] == pytest.approx(-1500.0)


def test_an_undriven_axle_keeps_its_open_differential():
    """A locked rear differential on a front-drive car is a user mistake: the message names the field, the
    value and what is expected."""
    car = vdlab.load_vehicle("compact_hatchback")
    with pytest.raises((InputError, ValueError)) as err:
        car.with_changes({"transmission.rear_differential": "locked"})
    assert "rear_differential = 'locked'" in str(err.value) and "expected 'open'" in str(err.value)
    assert list(pack_differentials(car.data.transmission)) == [0, 2, 0, 0, 2, 0, 0, 2, 0, 200, 1500]


SPLIT_LOW, SPLIT_HIGH = 0.2, 1.0


@pytest.fixture(scope="module")
def split_runs(car):
    """Full throttle in first gear from 3 m/s with μ 0.2 under the left wheels and 1.0 under the right, 1.2 s
    (before the split's yaw carries the right wheels onto the low side); the traction control off."""
    road = RoadMap.from_stations(s=[0.0, 300.0], friction_left=[SPLIT_LOW] * 2, friction_right=[SPLIT_HIGH] * 2)
    man = OpenLoop(throttle=1.0, gear=1.0, initial_speed=3.0, duration=1.2, initial_gear=1, name="split launch")
    runs = {}
    for kind in ("open", "limited_slip", "locked"):
        c = car.with_changes({"brakes.tcs_enabled": False, "transmission.front_differential": kind,
                              "transmission.front_differential_bias_ratio": 2.5})
        runs[kind] = vdlab.simulate(c, man, road=road).df.reset_index()
    return runs


def test_split_launch_open_equal_torques_lsd_its_bias_ratio_locked_one_speed(split_runs):
    """Open: both front wheels get the same torque (the low side's spin sets it); limited slip (TBR 2.5): once
    the low-μ wheel spins, the high-μ wheel gets 2.5 times its torque (within 5 %: the ratio is exact while the
    differential slips; the window starts when it does); locked: one speed on both sides; and the car goes
    faster from open to limited slip to locked, as each passes more torque to the gripping wheel."""
    d = split_runs["open"]
    assert np.array_equal(d["drive_torque_fl"], d["drive_torque_fr"])
    assert (d["wheel_speed_fl"] - d["wheel_speed_fr"]).iloc[-1] > 20.0  # the low side spins
    d = split_runs["limited_slip"]
    slipping = (d["wheel_speed_fl"] - d["wheel_speed_fr"] > 1.0) & (d["time"] > 0.1)
    assert slipping.mean() > 0.8
    ratio = d["drive_torque_fr"][slipping] / d["drive_torque_fl"][slipping]
    assert np.all(np.abs(ratio / 2.5 - 1.0) < 0.05)
    diff = d["front_differential_torque_difference"][slipping]
    assert np.allclose(diff, (d["drive_torque_fl"] - d["drive_torque_fr"])[slipping])
    d = split_runs["locked"]
    late = d["time"] > 0.1  # τ = 10 ms: ten time constants after the start
    assert np.max(np.abs(d["wheel_speed_fl"] - d["wheel_speed_fr"])[late]) < 1e-3
    assert (d["drive_torque_fr"] - d["drive_torque_fl"])[late].min() > 300.0  # the high side carries more
    v = [split_runs[k]["vx"].iloc[-1] for k in ("open", "limited_slip", "locked")]
    assert v[0] < v[1] < v[2]
    for run in split_runs.values():
        assert np.all(np.isfinite(run.to_numpy(dtype=float)))
        assert math.isclose(run["front_axle_speed"].iloc[-1],
                            0.5 * (run["wheel_speed_fl"] + run["wheel_speed_fr"]).iloc[-1])


def test_awd_centre_locked_and_coupling_on_low_friction():
    """The all-wheel-drive SUV at full throttle in first gear on μ = 0.3 (its front axle, the heavier, spins
    first with the open centre's 50/50 split): locked, both axles turn at one mean speed; a hang-on coupling with
    90 % to the front moves torque to the slower rear axle (negative transfer), at most its capacity."""
    suv = vdlab.load_vehicle("suv")
    man = OpenLoop(throttle=1.0, gear=1.0, initial_speed=3.0, road_friction=0.3, duration=1.0, initial_gear=1,
                   name="awd launch")
    runs = {kind: vdlab.simulate(suv.with_changes({"brakes.tcs_enabled": False, "transmission.centre_differential":
                                                   kind, "transmission.torque_split_front": split}), man).df
            for kind, split in (("open", 0.5), ("locked", 0.5), ("coupling", 0.9))}
    assert (runs["open"]["front_axle_speed"] - runs["open"]["rear_axle_speed"]).iloc[-1] > 5.0
    late = runs["locked"].index > 0.1
    d = runs["locked"][late]
    assert np.max(np.abs(d["front_axle_speed"] - d["rear_axle_speed"])) < 1e-3
    d = runs["coupling"]
    assert d["centre_differential_transfer_torque"].iloc[-1] < -100.0
    assert d["centre_differential_transfer_torque"].min() >= -suv.data.transmission.coupling_capacity - 1e-9
    for run in runs.values():
        assert np.all(np.isfinite(run.to_numpy(dtype=float)))
