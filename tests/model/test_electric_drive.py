"""The electric drive (:mod:`vdlab.model.electric`): its kernels against their closed forms, and whole runs of
the library's compact_electric against theory.

- envelope: T = min(T_max, P_max/ω) (Ehsani §4.1), a full-throttle run follows it, and its 0-100 km/h time
  agrees with a scipy integration of the same envelope and resistances;
- energy: over a drive cycle the battery's chemical energy equals the kinetic energy gained plus the
  integrated aerodynamic, rolling, tire-slip and friction-brake losses plus the motor, reduction and
  battery losses, within 1 %;
- regeneration: series blending keeps friction + regenerative torque equal to the pedal's request, the ABS
  releases it, and a stop recovers energy;
- standstill and reverse: no energy from nothing, the state of charge never rises without braking, no NaN.

About 25 s (five short runs; the model's compile cache shared with the rest of the suite).
"""

import math

import numpy as np
import pytest
import tomli_w
from scipy.integrate import solve_ivp

import vdlab
from vdlab.errors import InputError
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant, Table
from vdlab.model import electric as el
from vdlab.model.pack import pack_vehicle
from vdlab.params.vehicle import loads_vehicle

CAR = "compact_electric"


@pytest.fixture(scope="module")
def car():
    return vdlab.load_vehicle(CAR)


@pytest.fixture(scope="module")
def block(car):
    return pack_vehicle(car).param("electric_drive")


def _run(car, duration, output_rate=200.0, **inputs):
    return vdlab.simulate(car, OpenLoop(duration=duration, name="ev", **inputs), output_rate=output_rate).df


# ---- kernels against their closed forms -------------------------------------------------------------
def test_envelope_is_constant_torque_then_constant_power():
    t_max, p_max, w_max = 310.0, 150e3, 1500.0
    base = p_max / t_max
    assert el.motor_torque_limit(0.0, t_max, p_max, w_max) == t_max
    assert el.motor_torque_limit(0.99 * base, t_max, p_max, w_max) == t_max
    assert el.motor_torque_limit(-2.0 * base, t_max, p_max, w_max) == pytest.approx(t_max / 2, rel=1e-12)
    assert el.motor_torque_limit(1.5 * base, t_max, p_max, w_max) * 1.5 * base == pytest.approx(p_max, rel=1e-12)
    assert el.motor_torque_limit(w_max, t_max, p_max, w_max) == 0.0  # the fade ends at the largest speed


@pytest.mark.parametrize("model", [0.0, 1.0])
@pytest.mark.parametrize("generating", [False, True])
def test_power_limited_torque_gives_the_limit_power(model, generating):
    # the torque the limit allows draws (or feeds back) exactly the limit: P_e(T) = ±P (root of the quadratic)
    kc, ki, kw, eta, w, limit = 0.073, 1.0, 4e-7, 0.92, 900.0, 60e3
    t = el.motor_power_limit_torque(limit, w, generating, model, eta, kc, ki, kw)
    pe, loss = el.motor_electric_power(-t if generating else t, w, model, eta, kc, ki, kw)
    assert pe == pytest.approx(-limit if generating else limit, rel=1e-9)
    assert loss > 0.0


def test_battery_current_solves_the_equivalent_circuit():
    # terminal power P = V I - R I² (Larminie & Lowry §2.2), both discharging and charging
    for p in (120e3, -60e3, 0.0):
        i = el.battery_current(p, 370.0, 0.06)
        assert 370.0 * i - 0.06 * i * i == pytest.approx(p, abs=1e-6)


def test_blending_keeps_the_request_and_the_abs_releases_it(block):
    ratio = block[el.ED_RATIO]
    fade = block[el.ED_FADE_SPEED] / ratio  # wheel speed of the fade-out
    speeds = np.full(4, 40.0)
    for absf, expect_regen in ((np.ones(4), True), (np.array([1.0, 1.0, 0.6, 1.0]), False)):
        bcap = np.array([700.0, 700.0, 400.0, 400.0])
        regen = np.zeros(2)
        el.blend_regen(speeds, 0.5, block, absf, bcap, regen)
        assert regen[0] == 0.0  # rear motor only
        assert (regen[1] > 0.0) == expect_regen
        assert bcap.sum() + regen.sum() == pytest.approx(2200.0, rel=1e-12)  # friction + regen = request
    # below the fade-out speed the regeneration falls linearly with the motor speed (a constant-efficiency
    # motor: its envelope's torque alone binds there; with copper losses their largest-feedback torque
    # |ω| / (2 k_c) binds too); a full battery takes none
    constant = block.copy()
    constant[el.ED_LOSS_MODEL] = 0.0
    regen = np.zeros(2)
    el.blend_regen(np.full(4, 0.5 * fade), 0.5, constant, np.ones(4), np.array([0.0, 0.0, 1e4, 1e4]), regen)
    half = regen[1]
    assert half == pytest.approx(0.5 * 310.0 * ratio / block[el.ED_GEAR_EFFICIENCY], rel=1e-9)  # ½ T_max i / η_g
    el.blend_regen(np.full(4, 0.25 * fade), 0.5, constant, np.ones(4), np.array([0.0, 0.0, 1e4, 1e4]), regen)
    assert regen[1] == pytest.approx(0.5 * half, rel=1e-9)
    el.blend_regen(speeds, 0.96, block, np.ones(4), np.array([0.0, 0.0, 1e4, 1e4]), regen)
    assert regen[1] == 0.0


# ---- whole runs ---------------------------------------------------------------------------------------
def test_full_throttle_follows_the_envelope_and_its_0_100_time(car):
    df = _run(car, 9.0, throttle=Constant(1.0), initial_speed=0.0, initial_gear=1)
    ed = car.data.electric_drive
    w = df["motor_speed_rear"].values
    t_env = np.minimum(ed.peak_torque, ed.peak_power / np.maximum(np.abs(w), 1e-9))
    assert np.allclose(df["motor_torque_rear"].values, t_env, rtol=1e-9)  # below the top speed: no fade
    assert df["battery_power"].max() < ed.max_discharge_power  # the battery limit does not bind
    v = df["speed"].values
    t_sim = np.interp(100 / 3.6, v, df.index.values)
    # the same envelope and resistances integrated by scipy: m_eq dv/dt = T(ω) i η_g / r - ½ρ Cx A v² - f m g,
    # ω = v i / r, m_eq = m + Σ I_w / r² (the rotor reflected onto the rear wheels, as packed)
    model = pack_vehicle(car)
    r = car.derived.effective_radius_rear
    m, res = car.data.general.mass, car.data.resistances
    m_eq = m + model.param("wheel_inertia").sum() / r ** 2

    def accel(_t, y):
        wm = y[0] * ed.reduction_ratio / r
        torque = min(ed.peak_torque, ed.peak_power / max(wm, 1e-9))
        drive = torque * ed.reduction_ratio * ed.reduction_efficiency / r
        drag = 0.5 * res.air_density * res.drag_coefficient * res.frontal_area * y[0] ** 2
        rolling = (res.rolling_resistance_f0 + res.rolling_resistance_fv * y[0] ** 2) * m * 9.81
        return [(drive - drag - rolling) / m_eq]

    hit = lambda _t, y: y[0] - 100 / 3.6  # noqa: E731
    hit.terminal = True
    t_theory = solve_ivp(accel, (0, 20), [0.0], events=hit, max_step=0.01, rtol=1e-8).t_events[0][0]
    # 3 %: the model's tires slip (1-2 % of the wheel speed at 0.45 g) and its radius changes with the load
    # transfer; the theory's car rolls on its static radius
    assert t_sim == pytest.approx(t_theory, rel=0.03)
    assert 6.5 < t_sim < 8.0  # and the car is the published ID.3 class: 7.3 s


def _integral(df, values):
    return float(np.trapezoid(values, df.index.values))


def test_energy_balance_of_a_drive_cycle_closes(car):
    # accelerate, ease off, brake into a stop; the output at 1 kHz keeps the trapezoid rule's error small
    df = _run(car, 16.0, output_rate=1000.0, throttle=Table((0.0, 6.0, 6.2), (0.6, 0.6, 0.0)),
              brake=Table((0.0, 8.0, 8.2), (0.0, 0.0, 0.3)),
              initial_speed=0.0, initial_gear=1)
    model = pack_vehicle(car)
    inertia = model.param("wheel_inertia")
    wheels = ("fl", "fr", "rl", "rr")
    v = df["vx"].values
    kinetic = 0.5 * car.data.general.mass * v ** 2
    for i, c in enumerate(wheels):
        kinetic = kinetic + 0.5 * inertia[i] * df[f"wheel_speed_{c}"].values ** 2
    res = car.data.resistances
    aero = df["aero_drag"].values * v
    rolling = slip = brake = drive = 0.0
    for c in wheels:
        w, re, vx, fx = (df[f"{k}_{c}"].values for k in ("wheel_speed", "rolling_radius", "wheel_vx", "fx"))
        f = res.rolling_resistance_f0 + res.rolling_resistance_fv * vx ** 2
        rolling = rolling + f * df[f"fz_{c}"].values * re * np.abs(w)  # M_rr ω (wheels.rolling_resistance_moment)
        slip = slip + fx * (w * re - vx)  # F_x times the slip speed
        brake = brake - df[f"brake_torque_{c}"].values * w
        drive = drive + df[f"drive_torque_{c}"].values * w
    eta = car.data.electric_drive.reduction_efficiency
    p_m = df["motor_torque_rear"].values * df["motor_speed_rear"].values
    gear = np.where(p_m >= 0.0, (1.0 - eta) * p_m, -p_m * (1.0 / eta - 1.0))  # reduction loss from η_g
    losses = {name: _integral(df, p) for name, p in (
        ("aero", aero), ("rolling", rolling), ("slip", slip), ("brake", brake), ("gear", gear),
        ("motor", df["motor_loss_power"].values), ("battery", df["battery_loss_power"].values))}
    used = float(df["battery_energy_used"].values[-1])
    assert df["regen_torque_rear"].max() > 0.0 and losses["brake"] > 0.0  # the cycle does brake both ways
    closure = kinetic[-1] - kinetic[0] + sum(losses.values())
    # 1 %: what is left out is the pitch and heave motion (damper losses, spring energy) of the starts and stops
    assert closure == pytest.approx(used, rel=0.01), losses
    # and the battery side on its own: chemical energy = ∫ (terminal power + Joule loss)
    chem = _integral(df, df["battery_power"].values + df["battery_loss_power"].values)
    assert chem == pytest.approx(used, rel=1e-3)  # 0.1 %: the trapezoid rule at 1 kHz


def test_a_stop_recovers_energy_and_the_blend_keeps_the_request(car):
    df = _run(car, 6.0, brake=Constant(0.3), initial_speed=80 / 3.6, initial_gear=1)
    soc = df["state_of_charge"].values
    assert soc[-1] > soc[0]  # a stop charges the battery
    assert df["battery_energy_used"].values[-1] < 0.0
    assert df["speed"].values[-1] < 0.1
    moving = (df["speed"].values > 3.0)
    friction = -sum(df[f"brake_torque_{c}"].values * np.sign(df[f"wheel_speed_{c}"].values)
                    for c in ("fl", "fr", "rl", "rr"))
    total = friction + df["regen_torque_rear"].values
    # series blending: friction + regeneration = the pedal's request while the wheels roll (no ABS at 0.3)
    assert np.allclose(total[moving], df["brake_torque_request"].values[moving], rtol=1e-9)
    assert df["regen_torque_rear"].values[moving].min() > 0.0
    recovered = -df["battery_energy_used"].values[-1]
    kinetic = 0.5 * car.data.general.mass * (80 / 3.6) ** 2
    assert 0.05 * kinetic < recovered < 0.5 * kinetic  # the rear axle's share of the braking, less its losses


def test_standstill_and_reverse_give_no_energy_from_nothing(car):
    parked = _run(car, 2.0, initial_speed=0.0, initial_gear=0)
    assert np.all(np.isfinite(parked.values))
    assert np.ptp(parked["state_of_charge"].values) == 0.0  # nothing drawn, nothing gained
    back = _run(car, 4.0, throttle=Constant(0.3), initial_speed=0.0, initial_gear=-1)
    assert np.all(np.isfinite(back.values))
    assert back["vx"].values[-1] < -2.0  # reverse drives backwards
    assert np.all(np.diff(back["state_of_charge"].values) <= 0.0)  # no braking: the charge never rises


def test_a_vehicle_has_an_engine_or_an_electric_drive(car):
    data = car.to_dict()
    both = {**data, "engine": vdlab.load_vehicle("compact_hatchback").to_dict()["engine"]}
    with pytest.raises(InputError, match="engine given with electric_drive"):
        loads_vehicle(tomli_w.dumps(both))
    neither = {k: v for k, v in data.items() if k != "electric_drive"}
    with pytest.raises(InputError, match="engine and transmission missing"):
        loads_vehicle(tomli_w.dumps(neither))


def test_the_theory_uses_the_motor_envelope(car):
    from vdlab.analysis import performance as perf

    top = perf.max_speed(car)
    ed = car.data.electric_drive
    r = car.derived.effective_radius_rear
    # the top speed is the motor's: its torque fades from 98 % of the largest speed (el.TOP_SPEED_BAND)
    assert top.speed == pytest.approx(ed.max_speed * (1 - el.TOP_SPEED_BAND) * r / ed.reduction_ratio, rel=0.02)
    (grade,) = perf.max_gradient(car)  # one gear
    assert grade.grade == pytest.approx(perf.adhesion_gradient(car), rel=1e-9) or grade.limited_by == "engine"
    assert math.isfinite(perf.acceleration_run(car).time_to_target)


@pytest.mark.parametrize("layout, front", [("front", 1.0), ("dual", 0.4)])
def test_each_motor_drives_its_axle_with_its_share(car, layout, front):
    data = car.to_dict()
    data["electric_drive"] = {**data["electric_drive"], "layout": layout, "front_power_share": 0.4}
    other = loads_vehicle(tomli_w.dumps(data))
    theta = 0.5  # half the available torque: the front wheels do not spin
    df = _run(other, 1.5, throttle=Constant(theta), initial_speed=5.0, initial_gear=1)
    ed = other.data.electric_drive
    i, eta = ed.reduction_ratio, ed.reduction_efficiency
    torque = {}
    for axle, share in (("front", front), ("rear", 1 - front)):
        w = np.abs(df[f"motor_speed_{axle}"].values)
        # each motor: the accelerator's fraction of its share of the envelope at its own speed
        torque[axle] = theta * share * np.minimum(ed.peak_torque, ed.peak_power / np.maximum(w, 1e-9))
        assert np.allclose(df[f"motor_torque_{axle}"].values, torque[axle], rtol=1e-9, atol=1e-9)
        a = axle[0]
        wheels = df[f"drive_torque_{a}l"].values + df[f"drive_torque_{a}r"].values
        assert np.allclose(wheels, torque[axle] * i * eta, rtol=1e-9, atol=1e-9)  # through its own reduction
    # the losses of the shares add up to the drive's (k_c / s, s k_i, s k_w per motor, model.electric)
    expected = 0.0
    for axle, share in (("front", front), ("rear", 1 - front)):
        if share == 0.0:
            continue
        w = np.abs(df[f"motor_speed_{axle}"].values)
        expected = expected + (ed.copper_loss_coefficient / share * torque[axle] ** 2
                               + share * (ed.iron_loss_coefficient * w + ed.windage_loss_coefficient * w ** 3))
    assert np.allclose(df["motor_loss_power"].values, expected, rtol=1e-9)


def test_an_engine_car_leaves_the_electric_drive_alone():
    # a vehicle file without [electric_drive] packs no electric block and records zero on its channels (its
    # runs were checked bit for bit against the model before the electric drive: identical on every channel)
    hatch = vdlab.load_vehicle("compact_hatchback")
    model = pack_vehicle(hatch)
    assert model.param("electric") == 0.0 and not model.param("electric_drive").any()
    df = _run(hatch, 1.0, throttle=Constant(0.5), brake=Table((0.0, 0.5), (0.0, 0.3)), initial_speed=10.0,
              initial_gear=2)
    from vdlab.sim.channels import CHANNELS

    electric = [c.name for c in CHANNELS if c.group == "electric"]
    assert len(electric) == 14 and not df[electric].values.any()
    assert df["engine_speed"].values.min() > 0.0  # the engine runs as before
