"""Braking tests: straight-line stop (ISO 21994 style), ISO 7975 braking in a turn (split-μ braking:
:mod:`vdlab.maneuvers.standard.split_mu`).

``shared/docs/standards.md`` §6: scopes are [V]; every speed, pedal timing,
deceleration level and evaluation time is [R] and an overridable value.
The brake pedal (0..1 of the maximum brake torques) ramps up over
``apply_time`` from ``brake_time``; the clutch opens at the same instant.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.analysis import metrics as mt
from vdlab.errors import InputError, Problem
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant, Ramp, Step, Table
from vdlab.maneuvers.standard.common import G, M, V, declare, finish, frame, simulate_run, steady_point

APPLY = V("apply_time", "s", "0.15 s", "time for the pedal to reach its level (≈ 0.1-0.2 s)", "R")
BRAKE_AT = V("brake_time", "s", "1 s", "time t0 the brake is applied", "R")


def _lock(d, t0, radius, min_speed):
    """Wheel lock: a wheel turning at < 5 % of the vehicle speed for at least 0.2 s while the vehicle moves
    above ``min_speed`` (ABS cycling dips a wheel only briefly). Returns (first lock time after t0 [s] or nan,
    share of the braking time with a wheel locked)."""
    t, v = d["time"], d["speed"]
    moving = (t >= t0) & (v > min_speed)
    locked = np.zeros_like(t, dtype=bool)
    for w in ("fl", "fr", "rl", "rr"):
        locked |= moving & (np.abs(d[f"wheel_speed_{w}"]) * radius < 0.05 * v)
    n_hold = max(1, int(round(0.2 / float(np.mean(np.diff(t))))))
    held = np.convolve(locked.astype(float), np.ones(n_hold), mode="valid") >= n_hold  # locked through 0.2 s
    k = np.flatnonzero(held)
    share = float(locked[moving].mean()) if moving.any() else 0.0
    return (float(t[k[0]] - t0), share) if k.size else (math.nan, share)


def run_stop(vehicle, values, ex):
    """Straight-line stop from v_i with the pedal held to standstill; stopping distance, MFDD, wheel lock."""
    from vdlab.analysis.performance import wheel_radius

    car = vehicle.with_changes({"brakes.abs_enabled": values["abs"]})
    v, t0 = values["speed"], values["brake_time"]
    man = OpenLoop(brake=Ramp(start=t0, end=t0 + values["apply_time"], to_value=values["pedal"]),
                   clutch=Step(time=t0, to_value=1.0), road_friction=Constant(values["friction"]),
                   initial_speed=v, duration=t0 + 1.0 + v / (0.3 * G * values["friction"]), name="stopping_distance")
    result = simulate_run(car, man, ex, stop_on_standstill=True)
    d = frame(result)
    d["speed"] = np.where(d["speed"] < 0.05, 0.0, d["speed"])  # standstill: the last ~mm of creeping ignored
    out = mt.braking(d, nominal_speed=values["nominal_speed"])
    lock_time, lock_share = _lock(d, out["t0"], wheel_radius(car), car.data.brakes.abs_min_speed + 1.0)
    out.update(wheel_lock=float(not math.isnan(lock_time)), lock_time=lock_time, lock_share=lock_share,
               mean_deceleration=out["initial_speed"] ** 2 / (2 * out["stopping_distance"]))  # v²/(2 s)
    return finish(result, out)


declare("stopping_distance", "ISO 21994:2007 (stopping distance, straight line, ABS); MFDD as UN R13-H",
        "Straight-line braking to standstill with or without ABS: stopping distance, corrected distance, MFDD",
        [V("speed", "m/s", "100 km/h", "initial speed v_i", "R"),
         V("nominal_speed", "m/s", "100 km/h", "v_nom of the correction s·(v_nom/v_i)²", "R"),
         V("pedal", "1", "1.0", "brake pedal level (1 = maximum brake torque, enough for full ABS)", "R"),
         APPLY, BRAKE_AT,
         V("abs", "bool", True, "anti-lock braking on (false: the wheels may lock)", "V"),
         V("friction", "1", "1.0", "road friction scale (1 = the tires' own high-μ friction)", "R")],
        [M("stopping_distance", "m", "distance from t0 (pedal threshold) to standstill"),
         M("corrected_distance", "m", "s·(v_nom/v_i)²"), M("stopping_time", "s", "time from t0 to standstill"),
         M("initial_speed", "m/s", "speed at t0"),
         M("mfdd", "m/s^2", "mean fully developed deceleration (v_b = 0.8 v0, v_e = 0.1 v0)"),
         M("mean_deceleration", "m/s^2", "v_i²/(2 s_stop)"),
         M("wheel_lock", "bool", "1 when a wheel locked (< 5 % of the vehicle speed for ≥ 0.2 s, above the ABS "
           "cut-out speed + 1 m/s)"),
         M("lock_time", "s", "first wheel lock after t0 (nan if none)"),
         M("lock_share", "1", "share of the braking time with a wheel locked")], run_stop)


# -- ISO 7975 braking in a turn --------------------------------------------------

TURN_METRICS = [
    M("yaw_rate_ratio", "1", "ψ̇(t0 + 1 s)/ψ̇(t0)"), M("ay_ratio", "1", "a_y(t0 + 1 s)/a_y(t0)"),
    M("radius_ratio", "1", "R(t0 + 1 s)/R(t0), R = v²/a_y"),
    M("sideslip_change", "rad", "β(t0 + 1 s) − β(t0)"),
    M("yaw_deviation", "rad", "Δψ = ψ(tn) − ψ(t0) − ψ̇(t0)·1 s"),
    M("path_deviation", "m", "distance from the reference circle at t0 + 1 s, + outwards"),
    M("speed_loss", "m/s", "v(t0) − v(t0 + 1 s)"), M("mean_ax", "m/s^2", "mean a_x from t0 to t0 + 1 s")]


def turn_series(vehicle, values, ex, levels, build):
    """The initial steady circle (R, a_y0) and one run per level; turn_response at t0 + 1 s for each.

    ``build(level, point, t0)`` returns the open-loop signals of the run after the steady state.
    """
    R, sign = values["radius"], (1.0 if values["side"] == "left" else -1.0)
    v = math.sqrt(values["initial_ay"] * R)  # v = √(a_y0 R)
    point = steady_point(vehicle, v, ex, curvature=sign / R)
    if not point.converged:
        raise InputError([Problem("initial_ay", f"no steady state at a_y0 = {values['initial_ay']:g} m/s² on "
                                  f"R = {R:g} m ({point.result.stop_reason})", values["initial_ay"])])
    t0 = 6.0  # the steady point's duration: the circle is settled by then
    rows, runs = [], []
    for level in levels:
        signals = build(level, point, t0)
        man = OpenLoop(steering_wheel=Ramp(start=0.2, end=1.2, to_value=point.steering), initial_speed=v,
                       duration=t0 + values["after"] + 1.0, name="turn_response", **signals)
        r = simulate_run(vehicle, man, ex)
        runs.append(r)
        if r.stop_time < t0 + values["after"]:
            break
        row = mt.turn_response(frame(r), t0, after=values["after"])
        row["level"] = float(level)
        rows.append(row)
    if not rows:
        raise InputError([Problem("levels", "no run reached t0 + 1 s")])
    return rows, runs, point


def run_braking_in_turn(vehicle, values, ex):
    """ISO 7975: steady circle, then a brake step with δ_H held, accelerator released and clutch open."""
    m = vehicle.data.general.mass
    b = vehicle.data.brakes
    from vdlab.analysis.performance import wheel_radius

    f_max = (b.max_torque_front + b.max_torque_rear) / wheel_radius(vehicle)  # brake force at full pedal

    def build(level, point, t0):
        pedal = min(1.0, level * m / f_max)  # pedal for the deceleration, a = p F_max / m
        return {"throttle": Table((0.0, t0, t0 + 0.1), (point.throttle, point.throttle, 0.0)),
                "brake": Ramp(start=t0, end=t0 + values["apply_time"], to_value=pedal),
                "clutch": Step(time=t0, to_value=1.0)}

    step = values["deceleration_step"]
    levels = np.arange(values["deceleration_min"], values["deceleration_max"] + 1e-9, step)
    rows, runs, _ = turn_series(vehicle, values, ex, levels, build)
    out = dict(rows[-1])
    return finish(runs[len(rows) - 1], out, runs=runs, trials=rows)


TURN_VALUES = [V("radius", "m", "100 m", "radius of the initial steady circle", "R"),
               V("side", "text", "left", "turn direction", "V", ("left", "right")),
               V("after", "s", "1 s", "evaluation time after t0", "R")]

declare("braking_in_turn", "ISO 7975:2019 (braking in a turn, open loop)",
        "ISO 7975 braking in a turn: brake steps of rising deceleration from a steady circle",
        [*TURN_VALUES, V("initial_ay", "m/s^2", "5 m/s^2", "lateral acceleration of the initial circle "
                         "(4 m/s² also used)", "R"),
         V("deceleration_min", "m/s^2", "1 m/s^2", "first deceleration level", "R"),
         V("deceleration_max", "m/s^2", "6 m/s^2", "last deceleration level (up to ABS)", "R"),
         V("deceleration_step", "m/s^2", "0.5 m/s^2", "step between levels (≤ 0.5 m/s²)", "R"), APPLY],
        TURN_METRICS + [M("level", "m/s^2", "target deceleration of the decisive (last) run")],
        run_braking_in_turn)
