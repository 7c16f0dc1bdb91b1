"""ISO 3888-1 double lane change and ISO 3888-2 obstacle avoidance, closed loop, with a speed search.

Track geometry and gate check: :mod:`vdlab.maneuvers.iso3888` (standards.md
§2-3). Each trial is a closed-loop run: the path-following driver steers
along the smooth centreline through the lane centres (a design choice,
standards.md §10); the speed is held by the driver through the whole track
for ISO 3888-1 (as the MathWorks block, [V]) and, for ISO 3888-2, held up to
the entry of section 1 and then the accelerator is released with the gear
engaged (coasting, zero pedal; [V] MathWorks, [R] Annex A). A trial passes
when every corner point of the body stays inside every gate.

Speed search (standards.md §3, the verified GB/T 30677 Annex A procedure
used for both tracks): start at ``search_start``, raise the entry speed by
``speed_step`` after a pass; stop after ``max_failures`` consecutive failed
speeds (a simulation repeats itself exactly, so a repeated speed would fail
the same way: each failure moves on by one step); the result is the highest
entry speed passed.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.errors import InputError, Problem
from vdlab.maneuvers.iso3888 import gate_check, iso3888_1, iso3888_2
from vdlab.maneuvers.signals import Constant
from vdlab.maneuvers.standard.common import M, V, declare, finish, frame, require_closed_loop, simulate_run

LEAD_IN = 60.0  # m of straight before section 1: the driver settles at the entry speed
RUN_OUT = 40.0  # m after the last gate
FREE_LEAD_IN = 30.0  # m before section 1 from which the least-curvature line may leave the lane-1 centre
LINE_SPACING = 0.5  # m: sample spacing of the driver's line and of its learned steering table
LEARNED_LIMIT = 3.0  # rad: the learned steering stays within ±3 rad (172 deg) of the steering wheel


def _track(kind, vehicle, values):
    w = vehicle.data.general.width
    if kind == "3888-1":
        return iso3888_1(w, side=values["side"], offset_ref=values["offset_ref"], section_6=values["section_6"])
    return iso3888_2(w, side=values["side"], b5=values["b5"])


def trial(kind, vehicle, values, ex, speed, learned=None, line=None):
    """One closed-loop run through the track at entry ``speed`` (``learned``: the driver's learned steering
    table (s, δ), :mod:`vdlab.driver.practice`; ``line``: the driver's line (x, y) when already planned for this
    speed, else :func:`driver_line`); returns (Result, metrics row)."""
    ClosedLoop = require_closed_loop()
    from vdlab.maneuvers.closed_loop import DriverSettings
    from vdlab.sim.simulate import choose_gear

    track = _track(kind, vehicle, values)
    x, y = line if line is not None else driver_line(track, vehicle, values, speed)
    pts = np.column_stack((x + LEAD_IN, y))  # the run starts at x = 0, section 1 at x = LEAD_IN
    duration = (LEAD_IN + track.length + RUN_OUT) / speed
    kw = dict(path=pts, speed=speed, initial_speed=speed, duration=duration, name=f"iso{kind}_trial",
              stop_at_path_end=True, learned_steering=learned,
              driver=DriverSettings(preview_time=values["preview_time"], min_preview=3.0, tau=values["driver_delay"],
                                    **_limits(values)))
    if kind == "3888-2":
        kw.update(gear=choose_gear(vehicle, speed), speed_control_until=LEAD_IN / speed, throttle=Constant(0.0))
    result = simulate_run(vehicle, ClosedLoop(**kw), ex)
    d = frame(result)
    g = vehicle.data.general
    gates = gate_check(track, d["x"] - LEAD_IN, d["y"], d["yaw"], g.width, g.cg_to_front_axle, g.cg_to_rear_axle)
    entry = float(np.interp(0.0, d["x"] - LEAD_IN, d["speed"])) if d["x"][-1] > LEAD_IN else math.nan
    inside = (d["x"] >= LEAD_IN) & (d["x"] <= LEAD_IN + track.length)
    rate = np.gradient(d["steering_wheel_angle"], d["time"])
    peak = (lambda a: float(np.max(np.abs(a[inside]))) if inside.any() else math.nan)  # noqa: E731
    reached = d["x"][-1] - LEAD_IN >= track.length
    row = {"speed": speed, "entry_speed": entry,
           "passed": float(gates["all_passed"] and reached),
           "peak_ay": peak(d["ay"]), "peak_steering": peak(d["steering_wheel_angle"]), "peak_steering_rate":
           peak(rate), "peak_sideslip": peak(d["sideslip"]), "peak_yaw_rate": peak(d["yaw_rate"]),
           "exit_speed": float(np.interp(track.length, d["x"] - LEAD_IN, d["speed"])) if reached else math.nan,
           "stop_reason": result.stop_reason}
    for gate in track.gates:
        row[f"margin_{gate.name.replace(' ', '_')}"] = gates[gate.name]["margin"]
    return result, row


def _limits(values):
    """The driver's friction limits (:mod:`vdlab.driver.limits`): the tires' own, or none."""
    on = values["driver_limits"] == "tires"
    return {"lateral_limit": "tires" if on else None, "slip_limit": "tires" if on else None,
            "lead_time": values["lead_time"] if values["lead_time"] > 0 else None}


def driver_line(track, vehicle, values, speed):
    """The line the driver steers along (x, y [m], origin at section 1): the lane centres, or the line of the
    largest margin from the gates whose lateral acceleration at ``speed`` stays within ``line_share`` of the
    tires' limit, or the least-curvature line where no line does (:mod:`vdlab.driver.corridor`)."""
    if values["line"] == "centreline":
        return track.centreline(spacing=0.5, lead_in=LEAD_IN, run_out=RUN_OUT)
    from vdlab.analysis.tire_theory import axle_tires
    from vdlab.driver.corridor import least_curvature_line, widest_line
    from vdlab.params.derived import G

    from vdlab.analysis.lateral import bicycle_model

    g = vehicle.data.general
    gates = [(q.x_start, q.x_end, q.y_right, q.y_left) for q in track.gates]
    args = (gates, g.cg_to_front_axle, g.cg_to_rear_axle, g.width)
    where = (max(speed * values["build_up_time"], LINE_SPACING), -LEAD_IN, track.length + RUN_OUT, LINE_SPACING)
    bm = bicycle_model(vehicle)
    # steady-state sideslip at the CG per curvature, β/κ = l_r - m l_f v²/(l C_r) (linear single-track model)
    slip = dict(free_from=-FREE_LEAD_IN, sideslip_gain=bm.cg_to_rear_axle - bm.mass * bm.cg_to_front_axle * speed ** 2
                / (bm.wheelbase * bm.cornering_stiffness_rear))
    _, _, k_least = least_curvature_line(*args, 0.0, *where, **slip)
    front, rear = axle_tires(vehicle)
    mu_g = min(front.mu_y, rear.mu_y) * G
    k_plan = values["line_share"] * mu_g / speed ** 2  # a_y = v² κ ≤ share μ g
    # the margin the reserve buys is given up where it would ask more than line_limit μ g of the tires,
    # down to the least curvature itself
    k_line = max(k_least, min(max((1.0 + values["line_reserve"]) * k_least, k_plan), values["line_limit"] * mu_g
                              / speed ** 2))
    x, y, _ = widest_line(*args, k_line, *where, **slip)
    return x, y


def practised_trial(kind, vehicle, values, ex, speed, learned=None):
    """Runs at entry ``speed`` until one passes, at most ``practice_runs`` + 1 of them, the driver's learned
    steering updated after each failed run (:mod:`vdlab.driver.practice`); starts from ``learned`` (the table
    of the speed before, or None). Returns (Result, row, learned table) of the last run; ``row["practice_runs"]``
    counts the runs before it."""
    from vdlab.driver.practice import learning_gain, practice_update

    problems = [Problem(k, f"got {values[k]!r}, expected a finite value > 0", values[k])
                for k in ("learning_rate", "learning_lead", "learning_smoothing")
                if not (math.isfinite(values[k]) and values[k] > 0)]
    if values["practice_runs"] < 0:
        problems.append(Problem("practice_runs", "expected at least 0 practice runs", values["practice_runs"]))
    if problems:
        raise InputError(problems)
    g = vehicle.data.general
    gain = learning_gain(vehicle.data.steering.ratio, g.wheelbase, speed, values["learning_lead"],
                         values["learning_rate"])
    lead = speed * values["learning_lead"]
    line = driver_line(_track(kind, vehicle, values), vehicle, values, speed)  # one line for every run
    last = int(values["practice_runs"])
    for runs in range(last + 1):
        result, row = trial(kind, vehicle, values, ex, speed, learned, line)
        row["practice_runs"] = float(runs)
        if row["passed"] or runs == last:
            break
        d = frame(result)
        s_run = d["path_distance"]
        if learned is None:
            s_table = np.arange(0.0, s_run[-1] + 2 * lead + LINE_SPACING, LINE_SPACING)
            learned = (s_table, np.zeros(s_table.size))
        learned = (learned[0], practice_update(learned[0], learned[1], s_run,
                                               d["lateral_deviation"], lead, gain,
                                               values["learning_smoothing"], LEARNED_LIMIT))
    return result, row, learned


def run_search(kind):
    def runner(vehicle, values, ex):
        if not values["search"]:
            result, row, _ = practised_trial(kind, vehicle, values, ex, values["speed"])
            return finish(result, {**_summary(row), "max_speed_passed": row["entry_speed"] if row["passed"]
                                   else math.nan}, trials=[row])
        step, fails_max = values["speed_step"], values["max_failures"]
        if not step > 0 or fails_max < 1:
            raise InputError([Problem("speed_step" if not step > 0 else "max_failures",
                                      "expected a speed step > 0 and at least 1 failure", step)])
        v, fails, rows, runs, best, learned = values["search_start"], 0, [], [], None, None
        while fails < fails_max and v <= values["search_max"] + 1e-9:
            result, row, tried = practised_trial(kind, vehicle, values, ex, v, learned)
            rows.append(row)
            runs.append(result)
            if row["passed"]:
                best, fails, learned = len(rows) - 1, 0, tried  # the next speed starts from what passed
            else:
                fails += 1
            v += step
        k = best if best is not None else 0
        out = {**_summary(rows[k]), "max_speed_passed": rows[best]["entry_speed"] if best is not None else math.nan}
        return finish(runs[k], out, runs=runs, trials=rows)
    return runner


def _summary(row):
    return {k: v for k, v in row.items() if k not in ("stop_reason", "speed")}


COMMON = [
    V("speed", "m/s", "80 km/h", "entry speed of a single trial (no verified test speed in the track standard)",
      "R"),
    V("side", "text", "left", "direction of the first lane change", "R", ("left", "right")),
    V("search", "bool", False, "run the speed search instead of one trial", "V"),
    V("search_start", "m/s", "30 km/h", "first speed of the search", "V"),
    V("speed_step", "m/s", "5 km/h", "speed step of the search (≤ 5 km/h)", "V"),
    V("max_failures", "int", 5, "the search stops after this many consecutive failed speeds", "V"),
    V("search_max", "m/s", "160 km/h", "highest speed the search tries", "R"),
]


def driver_values(preview_time, line, limits, lead_time, practice_runs=0):
    """The driver's characteristic values with a maneuver's defaults (the driver is a design choice,
    not part of the standard)."""
    return [
        V("preview_time", "s", preview_time, "driver preview time T_p (preview-point driver: distance "
          "max(3 m, T_p v); tracking driver: error frequency ω = 1/T_p)", "R"),
        V("driver_delay", "s", "0.05 s", "driver response delay τ", "R"),
        V("line", "text", line, "the driver's line: the widest line through the gates within the lateral "
          "acceleration the driver plans with, the least-curvature line above it (a skilled driver's), or "
          "the smooth centreline through the lane centres", "R", ("least_curvature", "centreline")),
        V("line_share", "1", 0.5, "share of the tires' lateral limit μ_y g the driver plans the line with", "R"),
        V("line_reserve", "1", 0.2, "curvature the line may ask above the least peak curvature, for margin", "R"),
        V("build_up_time", "s", "0.25 s", "time over which the line builds its curvature", "R"),
        V("driver_limits", "text", limits, "the driver's lateral-acceleration and front-slip limits: the "
          "tires' peak friction and slip angle, or none", "R", ("tires", "none")),
        V("lead_time", "s", lead_time, "lead T_a of the tracking driver's feed-forward (0: the preview-point "
          "driver)", "R"),
        V("line_limit", "1", 0.95, "largest share of μ_y g the line's margin may ask; above it the line gives up "
          "margin, down to the least curvature", "R"),
        V("practice_runs", "int", practice_runs, "runs the driver may repeat at a speed after a failed one, "
          "learning the steering from each (iterative learning; 0: one run per speed)", "R"),
        V("learning_rate", "1", 0.5, "share γ of the last run's error the learned steering corrects", "R"),
        V("learning_lead", "s", "0.5 s", "lead T_L: the steering at s corrects the error v T_L ahead", "R"),
        V("learning_smoothing", "m", "1 m", "width of the zero-phase filter on the learned steering", "R")]


# ISO 3888-1: the preview-point driver on the centreline; a short preview keeps its corner cutting
# (≈ κ L²/2) inside the lane margins of ~0.2-0.3 m
DLC_DRIVER = driver_values("0.45 s", "centreline", "none", "0 s")
# ISO 3888-2: the tracking driver at the friction limit on the planned line (tuned on the library cars'
# speed searches: the widest contiguous range of passed speeds, see the driver's manual page)
OBSTACLE_DRIVER = driver_values("0.35 s", "least_curvature", "tires", "0.12 s", practice_runs=8)

METRICS = [
    M("passed", "bool", "1 when every gate was passed (decisive run)"),
    M("max_speed_passed", "m/s", "highest entry speed passed (nan when none)"),
    M("entry_speed", "m/s", "speed at the entry of section 1"), M("exit_speed", "m/s", "speed at the track end"),
    M("peak_ay", "m/s^2", "largest |a_y| on the track"),
    M("peak_steering", "rad", "largest |δ_H|"), M("peak_steering_rate", "rad/s", "largest |dδ_H/dt|"),
    M("peak_sideslip", "rad", "largest |β|"), M("peak_yaw_rate", "rad/s", "largest |ψ̇|"),
    M("margin_lane_1", "m", "smallest distance of a corner point inside lane 1 (negative: outside)"),
    M("margin_lane_3", "m", "same for lane 3"), M("margin_lane_5", "m", "same for lane 5"),
    M("practice_runs", "1", "runs the driver repeated at the decisive speed before the decisive run")]

declare("double_lane_change", "ISO 3888-1:2018 (double lane change, track)",
        "ISO 3888-1 double lane change, closed loop at a held speed; gates passed, peaks, speed search",
        [*COMMON, *DLC_DRIVER,
         V("offset_ref", "text", "right_edges", "reference lines of the 3.5 m lane offset", "R",
           ("right_edges", "centreline")),
         V("section_6", "bool", True, "include the second 15 m exit section (110-125 m)", "R")],
        METRICS + [M("margin_lane_6", "m", "same for lane 6")], run_search("3888-1"))

declare("obstacle_avoidance", "ISO 3888-2:2011 (obstacle avoidance, 'moose test')",
        "ISO 3888-2 obstacle avoidance, closed loop, coasting from section 1; gates passed, peaks, speed search",
        [*COMMON, *OBSTACLE_DRIVER, V("b5", "text", "at_least_3", "rule for the exit-lane width", "R",
                    ("at_least_3", "flat_3", "capped_3"))],
        METRICS, run_search("3888-2"))

