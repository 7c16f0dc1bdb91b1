"""ESC tests of FMVSS 126 / UN R140 (GTR 8): slowly increasing steer and sine with dwell; the NHTSA fishhook.

``shared/docs/standards.md`` §7. The SIS and SWD numbers (13.5 °/s, 0.3 g,
0.7 Hz, 0.5 s dwell, the amplitude series, 35 % / 20 % at COS + 1 / 1.75 s,
1.83 m at BOS + 1.07 s) are [V] from GB/T 30677; the fishhook's 720 °/s and
3 s hold are [C], the rest [R]. A simulation is deterministic, so one SIS
run per direction stands for the three the regulation asks for. The
fishhook is two passes per speed: a run with the steering held at +δ_FH
gives the time the roll rate falls to its threshold, the profile built from
it (:func:`vdlab.analysis.metrics.fishhook_profile`) is run again.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.analysis import metrics as mt
from vdlab.errors import InputError
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant, Ramp, Table
from vdlab.maneuvers.standard import controls
from vdlab.maneuvers.standard.common import DEG, G, M, V, ay_gain, declare, finish, frame, simulate_run, \
    straight_throttle

SIS_RATE = V("sis_rate", "rad/s", "13.5 deg/s", "steering rate of the slowly increasing steer", "V")


def sis_runs(vehicle, speed, rate, ex, directions=(1.0, -1.0)):
    """Slowly increasing steer at ``speed`` in each direction, to |a_y| ≈ 0.5 g; returns (A info, runs)."""
    th = straight_throttle(vehicle, speed, ex)
    target = 1.6 * 0.5 * G / ay_gain(vehicle, speed)  # past 0.5 g of the linear model: the tires saturate
    runs = []
    for s in directions:
        end = 1.0 + target / rate
        man = OpenLoop(steering_wheel=Ramp(start=1.0, end=end, to_value=s * target), throttle=Constant(th),
                       initial_speed=speed, duration=end, name="slowly_increasing_steer")
        runs.append(simulate_run(vehicle, man, ex))
    cut = []
    for r in runs:
        d = frame(r)
        k = np.flatnonzero(np.abs(d["ay"]) >= 0.5 * G)
        n = k[0] + 1 if k.size else len(d["time"])
        cut.append({c: d[c][:n] for c in ("time", "steering_wheel_angle", "ay")})
    return mt.sis_amplitude(cut), runs


def run_sis(vehicle, values, ex):
    info, runs = sis_runs(vehicle, values["speed"], values["sis_rate"], ex)
    out = {"A": info["A"], "max_ay": max(float(np.max(np.abs(frame(r)["ay"]))) for r in runs)}
    return finish(runs[0], out, runs=runs, trials=[{"A": a * DEG} for a in info["runs_deg"]])


declare("slowly_increasing_steer", "FMVSS 126 / UN R140 (GTR 8) slowly increasing steer",
        "Slowly increasing steer at 80 km/h: the steering-wheel angle A at a_y = 0.3 g",
        [V("speed", "m/s", "80 km/h", "test speed (80 ± 2 km/h)", "V"), SIS_RATE],
        [M("A", "rad", "steering-wheel angle at a_y = 0.3 g (mean of both directions, rounded to 0.1°)"),
         M("max_ay", "m/s^2", "largest |a_y| reached")], run_sis)


# -- sine with dwell -------------------------------------------------------------

def _swd_run(vehicle, values, ex, amplitude, t0=1.0):
    f, dwell = values["frequency"], values["dwell"]
    t = np.arange(0.0, t0 + 1 / f + dwell + 0.01, 0.002)
    prof = mt.swd_profile(t, amplitude, frequency=f, dwell=dwell, start=t0)
    man = OpenLoop(steering_wheel=Table(tuple(t), tuple(prof)), throttle=Constant(0.0), initial_speed=values["speed"],
                   initial_gear=None, duration=t0 + 1 / f + dwell + 2.3, name="sine_with_dwell")
    return simulate_run(vehicle, man, ex)  # coasting: accelerator released, gear engaged


def run_swd(vehicle, values, ex):
    """SIS for A, then the SWD series in both directions; ratios, displacement and pass/fail per run."""
    info, _ = sis_runs(vehicle, values["sis_speed"], values["sis_rate"], ex)
    a = info["A"]
    mass = vehicle.data.general.mass
    rows, runs = [], []
    amps = mt.swd_amplitudes(a)
    if values["max_runs"] > 0:
        amps = amps[:values["max_runs"]]
    dirs = {"both": (1.0, -1.0), "left": (1.0,), "right": (-1.0,)}[values["direction"]]
    for s in dirs:
        for amp in amps:
            r = _swd_run(vehicle, values, ex, s * amp)
            runs.append(r)
            row = {"direction": s, "amplitude": amp}
            try:
                if r.stop_reason != "end":
                    raise InputError(r.stop_reason)
                row.update(mt.sine_with_dwell(frame(r), a, amp, mass))
            except InputError as exc:
                row.update(ratio_1_00=math.nan, ratio_1_75=math.nan, lateral_displacement=math.nan, passed=0.0,
                           failure=str(exc))
            rows.append(row)
    ok = [r for r in rows if "failure" not in r]
    resp = [r["lateral_displacement"] for r in ok if r["amplitude"] >= 5 * a - 1e-12]
    out = {"A": a, "max_ratio_1_00": max((r["ratio_1_00"] for r in ok), default=math.nan),
           "max_ratio_1_75": max((r["ratio_1_75"] for r in ok), default=math.nan),
           "min_lateral_displacement": min(resp, default=math.nan),
           "lateral_limit": 1.83 if mass <= 3500 else 1.52,
           "passed": float(all(r["passed"] == 1.0 for r in rows)), "runs": len(rows)}
    worst = max(range(len(rows)), key=lambda k: (rows[k]["passed"] == 0.0, np.nan_to_num(rows[k]["ratio_1_00"])))
    out["decisive_amplitude"] = rows[worst]["amplitude"] * rows[worst]["direction"]
    return finish(runs[worst], out, runs=runs, trials=rows)


SWD_METRICS = [M("A", "rad", "SIS steering-wheel angle at 0.3 g"),
               M("max_ratio_1_00", "1", "largest ψ̇(COS + 1 s)/ψ̇_peak of the series (≤ 0.35)"),
               M("max_ratio_1_75", "1", "largest ψ̇(COS + 1.75 s)/ψ̇_peak of the series (≤ 0.20)"),
               M("min_lateral_displacement", "m", "smallest lateral displacement at BOS + 1.07 s of the runs with "
                 "δ_0 ≥ 5A"),
               M("lateral_limit", "m", "responsiveness limit (1.83 m up to 3500 kg, else 1.52 m)"),
               M("passed", "bool", "1 when every run meets the stability and responsiveness criteria"),
               M("runs", "1", "number of runs"), M("decisive_amplitude", "rad", "signed δ_0 of the decisive run")]

declare("sine_with_dwell", "FMVSS 126 / UN R140 (GTR 8) sine with dwell",
        "ESC sine with dwell: SIS for A, then 1.5A, 2A, ... to 6.5A (≥ 270°) both ways; yaw-rate ratios at "
        "COS + 1 s and + 1.75 s, lateral displacement, pass/fail",
        [V("speed", "m/s", "80 km/h", "entry speed, coasting in high gear (80 ± 2 km/h)", "V"),
         V("sis_speed", "m/s", "80 km/h", "speed of the SIS runs that give A", "V"), SIS_RATE,
         V("frequency", "Hz", "0.7 Hz", "sine frequency", "V"), V("dwell", "s", "0.5 s", "dwell at the second "
                                                                   "peak", "V"),
         V("direction", "text", "both", "series run: counter-clockwise first half-cycle (left), clockwise "
           "(right) or both", "V", ("both", "left", "right")),
         V("max_runs", "int", 0, "run only the first N amplitudes of each series (0 = all)", "R"),
         controls.compare_value()],
        SWD_METRICS + controls.off_metrics(SWD_METRICS), controls.compared(run_swd, SWD_METRICS))


# -- fishhook --------------------------------------------------------------------

def _lift(d, side):
    wheels = ("fr", "rr") if side < 0 else ("fl", "rl")
    lf, lr = (np.maximum(0.0, -d[f"tire_deflection_{w}"]) for w in wheels)  # tire-ground clearance
    return mt.two_wheel_lift(d["time"], lf, lr)


def run_fishhook(vehicle, values, ex):
    """Fishhook at each entrance speed (two passes each); two-wheel lift of the inside wheels."""
    info, _ = sis_runs(vehicle, values["sis_speed"], values["sis_rate"], ex)
    amp = values["factor"] * info["A"] * (1.0 if values["direction"] == "left" else -1.0)
    rate, t0 = values["steer_rate"], 1.0
    rows, runs = [], []
    v = values["speed_min"]
    while v <= values["speed_max"] + 1e-9:
        th = straight_throttle(vehicle, v, ex)
        throttle = Table((0.0, t0, t0 + 0.05), (th, th, 0.0))  # released at steer onset
        up = abs(amp) / rate
        first = simulate_run(vehicle, OpenLoop(steering_wheel=Ramp(start=t0, end=t0 + up, to_value=amp),
                                               throttle=throttle, initial_speed=v, duration=t0 + up + 2.0,
                                               name="fishhook_pass_1"), ex)
        d1 = frame(first)
        _, t_rev = mt.fishhook_profile(d1["time"], d1["roll_rate"], amp, steer_rate=rate,
                                       roll_rate_threshold=values["roll_rate_threshold"], hold=values["hold"],
                                       start=t0)
        if math.isnan(t_rev):
            t_rev = float(d1["time"][-1])
        t = np.arange(0.0, t_rev + 2 * up + values["hold"] + values["return_time"] + 0.5, 0.002)
        p = np.interp(t, d1["time"], d1["roll_rate"], right=0.0)
        p[t > t_rev] = 0.0  # after the reversal the profile no longer reads the roll rate
        prof, _ = mt.fishhook_profile(t, p, amp,
                                      steer_rate=rate, roll_rate_threshold=values["roll_rate_threshold"],
                                      hold=values["hold"], return_time=values["return_time"], start=t0)
        second = simulate_run(vehicle, OpenLoop(steering_wheel=Table(tuple(t), tuple(prof)), throttle=throttle,
                                                initial_speed=v, duration=float(t[-1]), name="fishhook"), ex)
        runs.append(second)
        d2 = frame(second)
        lift = _lift(d2, -np.sign(amp))  # inside wheels of the countersteer
        rows.append({"speed": v, "reversal_time": t_rev, "stop_reason": second.stop_reason,
                     "max_roll": float(np.max(np.abs(d2["roll"]))), **lift})
        v += values["speed_step"]
    lifted = [r for r in rows if r["lift"] == 1.0 or r["stop_reason"] == "rollover"]
    k = rows.index(lifted[0]) if lifted else len(rows) - 1
    out = {"A": info["A"], "steering_amplitude": abs(amp), "lift": float(bool(lifted)),
           "lift_speed": lifted[0]["speed"] if lifted else math.nan,
           "max_simultaneous_lift": max(r["max_simultaneous_lift"] for r in rows),
           "max_roll": max(r["max_roll"] for r in rows), "reversal_time": rows[k]["reversal_time"]}
    return finish(runs[k], out, runs=runs, trials=rows)


declare("fishhook", "NHTSA fishhook, roll-rate feedback (2003 NCAP rollover rule)",
        "NHTSA roll-rate-feedback fishhook at rising entrance speeds: two-wheel lift of the inside wheels",
        [V("speed_min", "m/s", "35 mph", "first entrance speed", "R"),
         V("speed_max", "m/s", "50 mph", "last entrance speed", "R"),
         V("speed_step", "m/s", "5 mph", "entrance speed step", "R"),
         V("sis_speed", "m/s", "50 mph", "speed of the SIS runs that give δ at 0.3 g", "R"), SIS_RATE,
         V("factor", "1", "6.5", "δ_FH = factor · δ(0.3 g)", "R"),
         V("steer_rate", "rad/s", "720 deg/s", "steering rate of both ramps", "C"),
         V("roll_rate_threshold", "rad/s", "1.5 deg/s", "roll rate that triggers the countersteer", "R"),
         V("hold", "s", "3 s", "hold on the countersteer", "C"),
         V("return_time", "s", "3 s", "return of the wheel to 0 after the hold", "R"),
         V("direction", "text", "left", "first steer direction", "R", ("left", "right"))],
        [M("A", "rad", "SIS steering-wheel angle at 0.3 g"),
         M("steering_amplitude", "rad", "δ_FH"),
         M("lift", "bool", "1 when both inside wheels lifted ≥ 50.8 mm at once in any run"),
         M("lift_speed", "m/s", "lowest entrance speed with two-wheel lift (nan if none)"),
         M("max_simultaneous_lift", "m", "largest simultaneous lift of the two inside wheels"),
         M("max_roll", "rad", "largest roll angle"),
         M("reversal_time", "s", "countersteer time of the decisive run")], run_fishhook)

