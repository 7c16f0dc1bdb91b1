"""Straight-line tests on split friction: braking (ISO 14512 / UN R13-H) and acceleration (a launch).

Both run on a straight road map whose left and right halves have different
friction scales (k_H, k_L) and twice: once with the steering wheel held from
the pedal application t0 (open loop: heading and lateral deviation) and once
with the path-following driver keeping the lane (closed loop: the steering
correction it needs). Each offers ``compare_controls``
(:mod:`vdlab.maneuvers.standard.controls`): the test with a control system
on and off, metrics side by side.

``shared/docs/standards.md`` §6: the scope of ISO 14512 is [V]; the UN R13-H
numbers (50 km/h, k_H ≥ 0.5, k_H/k_L ≥ 2, 120° in 2 s, 240° overall) are
[R]. No public standard text for split-μ acceleration was found; the launch
follows the general conditions of ISO 15037-1:2019 (straight level track,
the steering wheel held or the driver keeping the lane, the inputs and the
evaluation times stated) and every number of it is a design choice, tagged
[R] and overridable: a standing start at full throttle in the gear the
automatic gearbox and its launch clutch choose, evaluated 3 s after the
throttle step (a traction control's working range; an ESC acts only above
its ``brakes.esc_min_speed``).
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.analysis import metrics as mt
from vdlab.errors import InputError, Problem
from vdlab.maneuvers.signals import Constant, Ramp, Step
from vdlab.maneuvers.standard import controls
from vdlab.maneuvers.standard.braking import APPLY, BRAKE_AT
from vdlab.maneuvers.standard.common import G, M, V, declare, finish, frame, require_closed_loop, simulate_run

SPLIT_LEAD = 20.0  # m of road behind the start: the whole car stands on the map
SURFACE = [V("friction_high", "1", "1.0", "friction scale k_H of the high-μ side (≥ 0.5)", "R"),
           V("friction_low", "1", "0.3", "friction scale k_L of the low-μ side (k_H/k_L ≥ 2)", "R"),
           V("low_side", "text", "right", "side of the low-μ surface", "R", ("left", "right"))]


def split_road(values, length: float):
    """The straight road map of the test: per-side friction (k_H, k_L on the side ``low_side`` names)."""
    from vdlab.road.map import RoadMap

    hi, lo = values["friction_high"], values["friction_low"]
    left, right = (hi, lo) if values["low_side"] == "right" else (lo, hi)
    return RoadMap.from_stations(s=[0.0, length], friction_left=[left, left], friction_right=[right, right],
                                 lane_width=[20.0, 20.0], name="split-mu")


def _closed_loop(vehicle, ex, fixed: bool, t0: float, stop_on_standstill: bool, **kw):
    """One run with the driver steering up to t0 and, with ``fixed``, the wheel held from t0 (open loop),
    otherwise the driver keeping the lane to the end; the pedals are the test's signals from t0."""
    ClosedLoop = require_closed_loop()
    if fixed:
        kw["hold_steering_from"] = t0
    return simulate_run(vehicle, ClosedLoop(start=SPLIT_LEAD, stop_at_path_end=False, **kw), ex,
                        stop_on_standstill=stop_on_standstill)


def _upto(d, t_end):
    """Channels extended to ``t_end`` by holding the last sample (a run that stopped early at standstill)."""
    t = d["time"]
    if t[-1] >= t_end:
        return d
    extra = np.arange(t[-1] + 0.01, t_end + 0.01, 0.01)
    return {k: np.concatenate((a, np.full(extra.size, a[-1]) if k != "time" else extra)) for k, a in d.items()}


def surface_valid(values) -> float:
    hi, lo = values["friction_high"], values["friction_low"]
    return float(hi >= 0.5 and hi >= 2.0 * lo)  # UN R13-H: k_H ≥ 0.5, k_H/k_L ≥ 2


# -- braking -----------------------------------------------------------------------

def _braking_run(vehicle, values, ex, fixed: bool):
    v, t0 = values["speed"], values["brake_time"]
    length = SPLIT_LEAD + 20.0 + v * (t0 + 1.0) + v ** 2 / (2 * 0.3 * G)
    return _closed_loop(vehicle, ex, fixed, t0, True, path=split_road(values, length), speed=v, initial_speed=v,
                        duration=t0 + 1.0 + v / (0.25 * G),
                        brake=Ramp(start=t0, end=t0 + values["apply_time"], to_value=values["pedal"]),
                        clutch=Step(time=t0, to_value=1.0), throttle=Constant(0.0), speed_control_until=t0,
                        name="split_mu_braking")


def run_split_mu(vehicle, values, ex):
    """Split-μ stop: the yaw response with the steering wheel held, then the steering correction the
    path-following driver needs to keep the lane (two runs)."""
    t0 = values["brake_time"]
    held = _braking_run(vehicle, values, ex, fixed=True)
    driven = _braking_run(vehicle, values, ex, fixed=False)
    out = {}
    for key, val in mt.split_mu(_upto(frame(held), t0 + 2.0), t0).items():
        if key.startswith(("yaw", "lateral")):
            out[key] = val
    corr = mt.split_mu(_upto(frame(driven), t0 + 2.0), t0)
    out.update({k: corr[k] for k in ("steering_correction_2s", "steering_correction", "correction_within_limits")})
    d = frame(driven)
    d["speed"] = np.where(d["speed"] < 0.05, 0.0, d["speed"])
    try:
        out["stopping_distance"] = mt.braking(d)["stopping_distance"]
    except InputError:
        out["stopping_distance"] = math.nan
    out["surface_valid"] = surface_valid(values)
    return finish(held, out, runs=[held, driven])


BRAKING_METRICS = [
    M("yaw_1s", "rad", "yaw angle change (heading deviation) 1 s after t0, steering fixed"),
    M("yaw_2s", "rad", "yaw angle change 2 s after t0, steering fixed"),
    M("lateral_deviation_1s", "m", "lateral deviation 1 s after t0, steering fixed (+ left)"),
    M("lateral_deviation_2s", "m", "lateral deviation 2 s after t0, steering fixed"),
    M("steering_correction_2s", "rad", "largest steering correction in the first 2 s (≤ 120°)"),
    M("steering_correction", "rad", "largest steering correction (≤ 240°)"),
    M("correction_within_limits", "bool", "1 when both corrections are inside the limits"),
    M("stopping_distance", "m", "stopping distance of the driven run"),
    M("surface_valid", "bool", "1 when the surface meets k_H ≥ 0.5 and k_H/k_L ≥ 2 (UN R13-H)")]

declare("split_mu_braking", "ISO 14512:1999 (straight-line braking on split μ); limits of UN R13-H Annex 6",
        "Split-μ braking: yaw and lateral deviation with the steering fixed, steering correction closed loop",
        [V("speed", "m/s", "50 km/h", "initial speed v0", "R"), *SURFACE,
         V("pedal", "1", "1.0", "brake pedal level (full ABS)", "R"), APPLY, BRAKE_AT, controls.compare_value()],
        BRAKING_METRICS + controls.off_metrics(BRAKING_METRICS), controls.compared(run_split_mu, BRAKING_METRICS))


# -- acceleration --------------------------------------------------------------------

def _launch_run(vehicle, values, ex, fixed: bool):
    v0, t0, after = values["speed"], values["throttle_time"], values["after"]
    end = t0 + after
    length = SPLIT_LEAD + 20.0 + v0 * (end + 1.0) + 0.5 * 0.6 * G * (after + 1.0) ** 2  # a_x < 0.6 g
    return _closed_loop(vehicle, ex, fixed, t0, False, path=split_road(values, length), speed=v0 + 0.6 * G * end,
                        initial_speed=v0, duration=end + 0.2, gear="auto",
                        throttle=Ramp(start=t0, end=t0 + values["apply_time"], to_value=values["pedal"]),
                        brake=Constant(0.0), name="split_mu_acceleration")


def _check_launch(values):
    """The launch's values inside their domain: an InputError naming every one outside it."""
    rules = (("speed", " m/s", 0.0, False, None), ("throttle_time", " s", 0.0, False, None),
             ("after", " s", 0.0, True, None), ("apply_time", " s", 0.0, True, None),
             ("friction_high", "", 0.0, True, None), ("friction_low", "", 0.0, True, None),
             ("pedal", "", 0.0, True, 1.0))
    problems = []
    for name, unit, low, strict, high in rules:
        x = values[name]
        if (x <= low if strict else x < low) or (high is not None and x > high):
            want = (f"greater than {low:g}{unit}" if strict else f"{low:g}{unit} or more") + \
                (f" and at most {high:g}{unit}" if high is not None else "")
            problems.append(Problem(name, f"got {x:g}{unit}, expected {want}", x))
    if problems:
        raise InputError(problems, source="split_mu_acceleration")


def run_split_mu_launch(vehicle, values, ex):
    """Split-μ launch: heading and lateral deviation with the steering wheel held, the steering correction
    and the speed gained with the driver keeping the lane (two runs)."""
    _check_launch(values)
    t0, after = values["throttle_time"], values["after"]
    held = _launch_run(vehicle, values, ex, fixed=True)
    driven = _launch_run(vehicle, values, ex, fixed=False)
    fixed_m = mt.split_mu_launch(frame(held), t0, after)
    driven_m = mt.split_mu_launch(frame(driven), t0, after)
    out = {"heading_deviation": fixed_m["heading_deviation"], "lateral_deviation": fixed_m["lateral_deviation"],
           "steering_correction": driven_m["steering_correction"], "speed_gained": driven_m["speed_gained"],
           "speed_gained_fixed": fixed_m["speed_gained"], "surface_valid": surface_valid(values)}
    return finish(held, out, runs=[held, driven])


LAUNCH_METRICS = [
    M("heading_deviation", "rad", "yaw angle change from t0 to t0 + after, steering fixed (+ left)"),
    M("lateral_deviation", "m", "lateral deviation at t0 + after from the line of t0, steering fixed (+ left)"),
    M("steering_correction", "rad", "largest steering correction from t0 to t0 + after, driver keeping the lane"),
    M("speed_gained", "m/s", "speed gained from t0 to t0 + after, driver keeping the lane"),
    M("speed_gained_fixed", "m/s", "speed gained from t0 to t0 + after, steering fixed"),
    M("surface_valid", "bool", "1 when the surface meets k_H ≥ 0.5 and k_H/k_L ≥ 2 (as UN R13-H for braking)")]

declare("split_mu_acceleration", "ISO 15037-1:2019 general conditions; straight-line acceleration on split μ "
        "(set-up and evaluation times: design choices [R])",
        "Split-μ acceleration (launch): heading and lateral deviation with the steering fixed, steering "
        "correction and speed gained closed loop",
        [V("speed", "m/s", "0 km/h", "initial speed v0 (0: a standing start with the launch clutch)", "R"),
         *SURFACE,
         V("pedal", "1", "1.0", "accelerator level (full throttle)", "R"),
         V("apply_time", "s", "0.2 s", "time for the accelerator to reach its level", "R"),
         V("throttle_time", "s", "1 s", "time t0 the accelerator is applied", "R"),
         V("after", "s", "3 s", "evaluation time after t0", "R"), controls.compare_value()],
        LAUNCH_METRICS + controls.off_metrics(LAUNCH_METRICS),
        controls.compared(run_split_mu_launch, LAUNCH_METRICS))
