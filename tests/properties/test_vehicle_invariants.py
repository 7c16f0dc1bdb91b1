"""Invariants of the whole vehicle model over generated cars, speeds, grades and inputs.

- a parked, braked car on a grade its brakes and tires can hold stays within 1 cm;
- mirrored inputs on a mirrored car give mirrored outputs (each car is built of mirror-image halves, and its
  tires are mirrored where they were measured on the other side);
- with no drive, brakes, drag and rolling resistance the mechanical energy never rises (the tires only
  dissipate), forwards and in reverse;
- a run that starts in the steady state of its inputs shows no start-up transient: |ax|, |ay| < 0.05 m/s²
  in the first 100 ms of a closed-loop run holding its speed, flat or on a grade, and ax steady within
  0.05 m/s² in an open-loop run at constant inputs.
"""

import math

import numpy as np
from hypothesis import given, strategies as st

import vdlab
from property_settings import examples
from vdlab.maneuvers import ClosedLoop, OpenLoop
from vdlab.maneuvers.signals import Sine, Step
from vdlab.road import RoadMap

CARS = ("city_car", "compact_hatchback", "midsize_sedan", "sports_car", "suv", "light_van")  # Dugoff, P89, MF
G = 9.81
COUNT = {}


def _count(name):
    COUNT[name] = COUNT.get(name, 0) + 1


def _road(grade, length=300.0):
    s = np.arange(0.0, length + 1.0, 10.0)
    return RoadMap.from_stations(s=s, grade=np.full(s.size, grade))


def _holdable_grade(car):
    """A grade the brakes hold with margin: half of the full-pedal brake force over the weight, at most 30 %."""
    d = car.data
    radius = d.tire.front.unloaded_radius or 0.3
    force = (d.brakes.max_torque_front + d.brakes.max_torque_rear) / radius
    return min(0.5 * force / (d.general.mass * G), 0.30)


@examples(12)
@given(name=st.sampled_from(CARS), fraction=st.floats(-1.0, 1.0))
def test_a_braked_car_stays_put_on_a_grade_it_can_hold(name, fraction):
    car = vdlab.load_vehicle(name)
    grade = fraction * _holdable_grade(car)
    r = vdlab.simulate(car, OpenLoop(duration=3.0, brake=1.0), road=_road(grade), output_rate=100)
    df = r.df
    moved = np.hypot(df.x - df.x.iloc[0], df.y - df.y.iloc[0])
    assert r.stop_reason == "end"
    assert moved.max() < 0.01, (name, grade, moved.max())
    _count("parked")


def _mirror(car, sign, changes):
    """The car with per-wheel changes on the left (sign 1) or on the right (sign -1, the mirror image)."""
    side = {1: ("fl", "rl"), -1: ("fr", "rr")}[sign]
    return car.with_changes({f"suspension.{side[0]}.spring_rate": changes["front"],
                             f"suspension.{side[1]}.static_toe": changes["toe"]})


@examples(8)
@given(name=st.sampled_from(CARS), speed=st.floats(30.0, 120.0), amplitude=st.floats(5.0, 90.0),
       frequency=st.floats(0.2, 1.0), stiffer=st.floats(0.7, 1.4), toe=st.floats(-0.3, 0.3))
def test_mirrored_inputs_on_a_mirrored_car_give_mirrored_outputs(name, speed, amplitude, frequency, stiffer, toe):
    car = vdlab.load_vehicle(name)
    changes = {"front": stiffer * car.data.suspension.front.spring_rate, "toe": math.radians(toe)}
    runs = []
    for sign in (1, -1):
        steer = Sine(amplitude=sign * math.radians(amplitude), frequency=frequency, start=0.3, cycles=1)
        m = OpenLoop(duration=2.5, initial_speed=speed / 3.6, steering_wheel=steer)
        runs.append(vdlab.simulate(_mirror(car, sign, changes), m, output_rate=100).df)
    for channel, odd in (("y", True), ("yaw_rate", True), ("ay", True), ("roll", True), ("vx", False),
                         ("fz_fl", None)):
        a, b = runs[0][channel].values, runs[1][channel].values
        if odd is None:  # a left wheel's load is the mirrored right wheel's
            b = runs[1]["fz_fr"].values
        scale = max(np.abs(a).max(), 1e-6)
        err = np.abs(a + b if odd else a - b).max() / scale
        assert err < 1e-6, (name, channel, err)
    _count("mirrored")


def _mechanical_energy(df, car):
    """Mechanical energy [J] about the static equilibrium, per output row: the kinetic energy of the sprung body
    (translation and rotation), of each unsprung mass (moving with the body and along its z axis,
    v + ω × r_i + ż_i e_z) and of the wheel spins, plus the springs' energy about the static position
    (½ k z², gravity's share cancelling the preloads; anti-roll bars ½ k_b (z_l − z_r)², tires ½ k_t (δ − δ0)²)
    and the tires' slip springs, ½ F u with the deflection u = σ κ' (σ tan α' laterally)."""
    from vdlab.model.pack import pack_vehicle

    model = pack_vehicle(car)
    wheels = ("fl", "fr", "rl", "rr")
    v = np.stack([df.vx, df.vy, df.vz], axis=1)
    w = np.stack([df.roll_rate, df.pitch_rate, df.yaw_rate], axis=1)
    J = model.param("inertia_sprung").reshape(3, 3)
    energy = 0.5 * model.param("sprung_mass") * np.sum(v * v, axis=1) + 0.5 * np.einsum("ni,ij,nj->n", w, J, w)
    t = df.index.values
    mu, iw = model.param("unsprung_mass"), model.param("wheel_inertia")
    kt, fz0, sx, sy = (model.param(n) for n in ("tire_vertical_stiffness", "static_load", "relaxation_x",
                                                 "relaxation_y"))
    bar = model.param("bar_rate")
    z = np.stack([df[f"suspension_deflection_{c}"].values for c in wheels], axis=1)
    for i, c in enumerate(wheels):
        r = np.stack([np.full(len(t), model.param("wheel_x")[i]), np.full(len(t), model.param("wheel_y")[i]),
                      model.param("wheel_z0")[i] + z[:, i]], axis=1)
        vi = v + np.cross(w, r)
        vi[:, 2] += np.gradient(z[:, i], t)
        energy += 0.5 * mu[i] * np.sum(vi * vi, axis=1) + 0.5 * iw[i] * df[f"wheel_speed_{c}"].values ** 2
        energy += 0.5 * car.data.suspension.corner(c).spring_rate * z[:, i] ** 2
        energy += 0.5 * kt[i] * (df[f"tire_deflection_{c}"].values - fz0[i] / kt[i]) ** 2
        energy += 0.5 * np.abs(df[f"fx_{c}"].values) * sx[i] * np.abs(df[f"slip_ratio_{c}"].values)
        energy += 0.5 * np.abs(df[f"fy_{c}"].values) * sy[i] * np.abs(np.tan(df[f"slip_angle_{c}"].values))
    for left, right in ((0, 1), (2, 3)):
        energy += 0.5 * bar[left] * (z[:, left] - z[:, right]) ** 2
    return energy


@examples(10)
@given(name=st.sampled_from(CARS), speed=st.floats(20.0, 120.0), amplitude=st.floats(0.0, 120.0),
       reverse=st.booleans())
def test_coasting_without_resistances_never_gains_energy(name, speed, amplitude, reverse):
    """Neutral (or the clutch pressed), no brake, rolling resistance removed and drag at the least the data
    accept (1 % of a car's, which only takes energy): the mechanical energy never
    rises (a margin of 1e-7 E(t0) for the sampled wheel-travel rates)."""
    car = vdlab.load_vehicle(name).with_changes({"resistances.drag_coefficient": 0.0024,  # the least accepted
                                                 "resistances.rolling_resistance_f0": 0.0,
                                                 "resistances.rolling_resistance_fv": 0.0})
    steer_at = 4.0 if reverse else 0.5
    steer = Sine(amplitude=math.radians(amplitude), frequency=0.5, start=steer_at, cycles=1)
    if reverse:  # back up at part throttle, then press the clutch and steer
        m = OpenLoop(duration=7.0, initial_gear=-1, throttle=Step(time=3.0, to_value=0.0, from_value=0.5),
                     clutch=Step(time=3.0, to_value=1.0), steering_wheel=steer)
        start = 3.5
    else:
        m = OpenLoop(duration=3.5, initial_speed=speed / 3.6, initial_gear=0, steering_wheel=steer)
        start = 0.0
    r = vdlab.simulate(car, m, output_rate=100)
    df = r.df[r.df.index >= start]
    e = _mechanical_energy(df, car)
    assert e[0] > 100.0  # it moves
    assert np.max(e - e[0]) <= 1e-7 * e[0], (name, speed, amplitude, reverse, np.max(e - e[0]) / e[0])
    _count("energy")


@examples(10)
@given(name=st.sampled_from(CARS), speed=st.floats(30.0, 130.0), grade=st.floats(-0.06, 0.08))
def test_a_closed_loop_run_starts_without_transient(name, speed, grade):
    road = _road(grade, length=800.0)
    m = ClosedLoop(path=road, road=road, speed=f"{speed} km/h", duration="0.2 s")
    df = vdlab.simulate(name, m, output_rate=1000).df.iloc[:101]
    assert np.abs(df.ax).max() < 0.05 and np.abs(df.ay).max() < 0.05, (name, speed, grade)
    _count("closed-loop start")


def _engine_map_change(car, df, throttle):
    """An upper bound of how far ax moves because the engine's static torque follows its speed: the largest
    change of θ T_full + (1 - θ) T_drag (the model's map, at the recorded engine speed clipped to the table)
    over the run, through the gear at 100 % efficiency, over R_e m (the wheels' and engine's inertia would
    only take some of it)."""
    from vdlab.analysis.performance import wheel_radius
    from vdlab.params.derived import drag_line, full_load_curve
    from vdlab.params.drivetrain import final_drive_ratio, gear_ratios

    e = car.data.engine
    w = np.clip(df.engine_speed.to_numpy(), e.torque_curve_speed[0], e.torque_curve_speed[-1])
    b0, b1 = drag_line(e)
    torque = throttle * full_load_curve(e)(w) + (1.0 - throttle) * (b0 + b1 * w)
    gear = int(df.gear.iloc[0])
    ratio = gear_ratios(car)[gear - 1] * final_drive_ratio(car) if gear > 0 else 0.0
    return float(np.abs(torque - torque[0]).max()) * ratio / (wheel_radius(car) * car.data.general.mass)


@examples(8)
@given(name=st.sampled_from(CARS), speed=st.floats(10.0, 130.0), throttle=st.floats(0.0, 1.0),
       grade=st.floats(-0.06, 0.08))
def test_an_open_loop_run_starts_in_the_steady_state_of_its_inputs(name, speed, throttle, grade):
    """Constant inputs: ax moves only as the engine's torque follows its rising speed (at most 2 % of ax in the
    first 100 ms, plus what the engine map's change at the recorded engine speeds explains: a turbo-diesel's
    torque rises 16 % over its first 100 ms at full load from 1100 rpm), so a start transient (one was
    0.65 m/s² within 50 ms at constant engine torque) is caught, and ay stays at zero."""
    m = OpenLoop(duration=0.2, initial_speed=speed / 3.6, throttle=throttle)
    df = vdlab.simulate(name, m, road=_road(grade), output_rate=1000).df.iloc[:101]
    drift = np.abs(df.ax - df.ax.iloc[0]).max()
    allowed = 0.05 + 0.02 * abs(df.ax.iloc[0]) + _engine_map_change(vdlab.load_vehicle(name), df, throttle)
    assert drift < allowed and np.abs(df.ay).max() < 0.05, (name, speed, throttle, drift, allowed)
    _count("open-loop start")
