"""Longitudinal performance tests: 0-100 km/h, elasticity 80-120 km/h, maximum speed, gradeability,
coast-down.

These are the course's performance-unit tests rather than ISO procedures;
their speeds and gears are [R] defaults. Runs are open loop with the gear
held (full throttle), except the standing start, which needs the closed-loop
driver's automatic gearbox and launch clutch.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.analysis import metrics as mt
from vdlab.analysis import performance as perf
from vdlab.errors import InputError, Problem
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant
from vdlab.maneuvers.standard.common import M, V, declare, finish, frame, require_closed_loop, simulate_run
from vdlab.params.drivetrain import final_drive_ratio, gear_ratios, max_shaft_speed


def _full_throttle(vehicle, speed, gear, duration, ex, name):
    return simulate_run(vehicle, OpenLoop(throttle=Constant(1.0), initial_speed=speed, initial_gear=gear,
                                          duration=duration, name=name), ex)


def _check_gear(vehicle, gear, name="gear"):
    n = len(gear_ratios(vehicle))
    if not 1 <= gear <= n:
        raise InputError([Problem(name, f"got {gear}, expected a gear from 1 to {n} for {vehicle.name}", gear)])
    return gear


def run_elasticity(vehicle, values, ex):
    """Full throttle from the lower to the upper speed in one gear (default: the highest gear that
    reaches the upper speed below the rev limit)."""
    lo, hi = values["speed_low"], values["speed_high"]
    n = len(gear_ratios(vehicle))
    gear = values["gear"] if values["gear"] is not None else max(
        (g for g in range(1, n + 1) if perf.gear_speed_range(vehicle, g)[1] >= hi), default=n)
    _check_gear(vehicle, gear)
    result = _full_throttle(vehicle, lo, gear, values["time_limit"], ex, "elasticity")
    d = frame(result)
    t, v = d["time"], d["speed"]
    t_hi = mt._crossing(t, v, hi)
    out = {"elasticity_time": t_hi - t[0] if not math.isnan(t_hi) else math.nan, "gear": gear,
           "final_speed": float(v[-1])}
    return finish(result, out)


declare("elasticity", "Elasticity (overtaking) test, full load in one gear",
        "Elasticity: full-throttle time from 80 to 120 km/h in a held gear",
        [V("speed_low", "m/s", "80 km/h", "start speed", "R"), V("speed_high", "m/s", "120 km/h", "end speed", "R"),
         V("gear", "int", None, "held gear (default: the highest gear reaching the end speed)", "R"),
         V("time_limit", "s", "40 s", "longest run", "R")],
        [M("elasticity_time", "s", "time from the start to the end speed (nan if not reached)"),
         M("gear", "1", "held gear"), M("final_speed", "m/s", "speed at the end of the run")], run_elasticity)


def run_max_speed(vehicle, values, ex):
    """Full throttle in the gear of the theoretical top speed, from a start speed; the top speed is
    where the a_x(v) line fitted to the last half of the run reaches 0 (the approach is asymptotic)."""
    theory = perf.max_speed(vehicle)
    gear = values["gear"] if values["gear"] is not None else theory.gear
    _check_gear(vehicle, gear)
    v0 = values["start_speed"] if values["start_speed"] is not None else 0.9 * theory.speed
    result = _full_throttle(vehicle, v0, gear, values["duration"], ex, "max_speed")
    d = frame(result)
    half = d["time"] >= 0.5 * d["time"][-1]
    slope, icpt = np.polyfit(d["speed"][half], d["ax"][half], 1)  # a_x ≈ c0 + c1 v near the top speed
    v_top = -icpt / slope if slope < 0 else math.nan
    limit = max_shaft_speed(vehicle) * perf.wheel_radius(vehicle) / (
        gear_ratios(vehicle)[gear - 1] * final_drive_ratio(vehicle))
    out = {"max_speed": float(min(v_top, limit)) if math.isfinite(v_top) else float(limit), "gear": gear,
           "final_speed": float(d["speed"][-1]), "final_ax": float(d["ax"][-1])}
    return finish(result, out)


declare("max_speed", "Maximum speed on a level road, full load",
        "Maximum speed: full throttle in the top-speed gear, top speed from the decaying a_x(v)",
        [V("gear", "int", None, "held gear (default: the gear of the theoretical top speed)", "R"),
         V("start_speed", "m/s", None, "start speed (default: 90 % of the theoretical top speed)", "R"),
         V("duration", "s", "40 s", "run length", "R")],
        [M("max_speed", "m/s", "top speed (a_x = 0 of the fitted a_x(v), at most the rev-limit speed)"),
         M("gear", "1", "held gear"), M("final_speed", "m/s", "speed at the end of the run"),
         M("final_ax", "m/s^2", "a_x at the end of the run")], run_max_speed)


def _slope_road(grade: float, length: float):
    """A straight road map climbing at ``grade`` (tan θ) over its whole ``length`` (the hill road's form)."""
    from vdlab.road import RoadMap, Straight

    return RoadMap.from_primitives([Straight(length, grade=grade)], ds=0.5, name=f"slope {grade:.1%}")


SLOPE_START = 20.0  # m: the car starts this far up the slope (its whole footprint on the grade)


def slope_trial(vehicle, grade, values, ex):
    """Start from rest on the slope and climb at the hold speed (automatic gears, launch clutch).

    Passed when the run ends normally, the car never rolls back more than 0.5 m and its mean speed over
    the last second is at least 90 % of the hold speed."""
    ClosedLoop = require_closed_loop()
    v_hold, duration = values["hold_speed"], values["duration"]
    length = SLOPE_START + 20.0 + 1.5 * v_hold * duration
    gear = values["gear"] if values["gear"] else "auto"
    man = ClosedLoop(path=_slope_road(grade, length), speed=v_hold, initial_speed=0.0, start=SLOPE_START,
                     gear=gear, duration=duration, name="gradeability")
    result = simulate_run(vehicle, man, ex)
    d = frame(result)
    t = d["time"]
    climbed = d["x"] - d["x"][0]  # the slope runs along x
    late = float(np.mean(d["speed"][t >= t[-1] - 1.0]))
    row = {"grade": float(grade), "final_speed": late, "rollback": float(max(0.0, -np.min(climbed))),
           "climbed": float(climbed[-1]), "stop_reason": result.stop_reason}
    row["passed"] = float(result.stop_reason == "end" and row["rollback"] < 0.5 and late >= 0.9 * v_hold)
    return result, row


def run_gradeability(vehicle, values, ex):
    """Start and hold on a slope: one trial at ``grade``, or a search for the steepest slope passed
    (steps of ``grade_step`` up to the first failure, then bisection to ``resolution``)."""
    rows, runs = [], []

    def trial(g):
        r, row = slope_trial(vehicle, g, values, ex)
        rows.append(row)
        runs.append(r)
        return bool(row["passed"])

    if values["grade"] is not None:
        trial(values["grade"])
        best = 0 if rows[0]["passed"] else None
    else:
        lo, hi, g = 0.0, None, values["grade_step"]
        while g <= values["grade_max"] + 1e-9:
            if not trial(g):
                hi = g
                break
            lo, g = g, g + values["grade_step"]
        while hi is not None and hi - lo > values["resolution"]:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if trial(mid) else (lo, mid)
        passed = [k for k, r in enumerate(rows) if r["passed"]]
        best = max(passed, key=lambda k: rows[k]["grade"]) if passed else None
    limits = perf.max_gradient(vehicle, values["friction"])
    engine = limits[0].engine_grade  # first gear: the steepest engine-limited grade
    adhesion = perf.adhesion_gradient(vehicle, values["friction"])
    k = best if best is not None else 0
    out = {"max_grade": rows[best]["grade"] if best is not None else math.nan,
           "passed": float(best is not None), "final_speed": rows[k]["final_speed"],
           "rollback": rows[k]["rollback"], "engine_grade": engine, "adhesion_grade": adhesion,
           "theory_grade": min(engine, adhesion), "adhesion_limited": float(adhesion < engine)}
    return finish(runs[k], out, runs=runs, trials=rows)


declare("gradeability", "Gradeability: standing start and hold on a slope (road map with a grade)",
        "Gradeability (start and hold on a slope): launch from rest on a grade and climb at the hold speed; "
        "search for the steepest grade passed, against the engine and adhesion limits",
        [V("grade", "1", None, "grade tan θ of a single trial (e.g. 0.1, the hill road; default: the search)",
           "R"),
         V("gear", "int", 1, "gear held through the launch and the climb (the gear control's launch clutch "
           "starts the car; 0 or none: automatic shifts, which upshift on wheel spin and end the climb)", "R"),
         V("hold_speed", "m/s", "15 km/h", "speed the driver climbs at (first gear, clutch closed)", "R"),
         V("duration", "s", "10 s", "length of each trial", "R"),
         V("grade_step", "1", "0.1", "grade step of the search", "R"),
         V("grade_max", "1", "1.0", "steepest grade the search tries", "R"),
         V("resolution", "1", "0.01", "bisection stops when the bracket is narrower", "R"),
         V("friction", "1", "1.0", "friction scale of the theory's adhesion limit (the road is the tires' own "
           "friction)", "R")],
        [M("max_grade", "1", "steepest grade tan θ started and held (the trial's grade without the search); "
           "nan if none"),
         M("passed", "bool", "1 when a trial was passed"),
         M("final_speed", "m/s", "mean speed over the last second of the decisive trial"),
         M("rollback", "m", "largest roll-back of the decisive trial"),
         M("engine_grade", "1", "first gear's steepest grade (analysis.performance.max_gradient)"),
         M("adhesion_grade", "1", "driven axle's adhesion limit with the load shift on the slope "
           "(analysis.performance.adhesion_gradient)"),
         M("theory_grade", "1", "the lower of the two"),
         M("adhesion_limited", "bool", "1 when the adhesion limit is the lower")], run_gradeability)


def run_coast_down(vehicle, values, ex):
    """Coast with the clutch open; road-load coefficients F = A + B v² fitted to λ m (−a_x)."""
    v_hi, v_lo = values["speed_high"], values["speed_low"]
    if not v_hi > v_lo:
        raise InputError([Problem("speed_low", f"got {v_lo:g} m/s, expected below speed_high ({v_hi:g} m/s)",
                                  v_lo)])
    man = OpenLoop(clutch=Constant(1.0), initial_speed=v_hi + 2.0, duration=values["duration"], name="coast_down")
    result = simulate_run(vehicle, man, ex)
    d = frame(result)
    t, v, ax = d["time"], d["speed"], d["ax"]
    t1, t2 = mt._crossing(t, v, v_hi), mt._crossing(t, v, v_lo)
    lam = perf.rotating_mass_factor(vehicle, None)
    sel = (v <= v_hi) & (v >= v_lo)
    force = -lam * vehicle.data.general.mass * ax[sel]  # road load = λ m (−a_x), clutch open
    b, a = np.polyfit(v[sel] ** 2, force, 1) if sel.sum() > 3 else (math.nan, math.nan)
    out = {"coast_time": t2 - t1, "resistance_constant": float(a), "resistance_quadratic": float(b)}
    return finish(result, out)


declare("coast_down_test", "Coast-down (road-load determination in the manner of SAE J2263 / UN R83)",
        "Coast-down with the clutch open: time between two speeds and the road-load coefficients",
        [V("speed_high", "m/s", "100 km/h", "upper speed", "R"), V("speed_low", "m/s", "20 km/h", "lower speed", "R"),
         V("duration", "s", "200 s", "longest run", "R")],
        [M("coast_time", "s", "time from the upper to the lower speed"),
         M("resistance_constant", "N", "A of F = A + B v²"),
         M("resistance_quadratic", "N*s^2/m^2", "B of F = A + B v²")], run_coast_down)


def run_acceleration(vehicle, values, ex):
    """Standing start at full throttle with the closed-loop driver's automatic gears and launch clutch."""
    ClosedLoop = require_closed_loop()
    length = 2000.0
    target = values["target_speed"]
    # a target far above the end speed keeps the needed force above the tractive force: full throttle
    driver_speed = values["driver_speed"] if values["driver_speed"] is not None else \
        0.95 * perf.max_speed(vehicle).speed
    man = ClosedLoop(path=np.array([[0.0, 0.0], [length, 0.0]]), speed=driver_speed, gear="auto",
                     initial_speed=0.0, duration=values["time_limit"], name="acceleration_0_100")
    result = simulate_run(vehicle, man, ex)
    d = frame(result)
    t100 = mt._crossing(d["time"], d["speed"], target)
    s = np.concatenate(([0.0], np.cumsum(0.5 * (d["speed"][1:] + d["speed"][:-1]) * np.diff(d["time"]))))
    before = d["time"] <= t100 if math.isfinite(t100) else np.ones(d["time"].size, dtype=bool)
    theory = perf.acceleration_run(vehicle, target)
    out = {"acceleration_time": t100 - d["time"][0],
           "distance": float(np.interp(t100, d["time"], s)) if math.isfinite(t100) else math.nan,
           "shifts": float(np.count_nonzero(np.diff(d["gear"][before]) > 0)),
           "theory_time": theory.time_to_target, "theory_distance": theory.distance_to_target}
    return finish(result, out)


declare("acceleration_0_100", "Standing-start acceleration 0-100 km/h, full load",
        "0-100 km/h: standing start at full throttle, automatic shifts by the driver model",
        [V("target_speed", "m/s", "100 km/h", "end speed", "R"),
         V("driver_speed", "m/s", None, "target speed given to the driver (default: 95 % of the theoretical top "
           "speed, far above the end speed: full throttle)", "R"),
         V("time_limit", "s", "30 s", "longest run", "R")],
        [M("acceleration_time", "s", "time from standstill to the end speed"),
         M("distance", "m", "distance covered to the end speed"),
         M("shifts", "1", "upshifts before the end speed"),
         M("theory_time", "s", "time of analysis.performance.acceleration_run (ideal launch, instant shifts)"),
         M("theory_distance", "m", "distance of analysis.performance.acceleration_run")], run_acceleration)

