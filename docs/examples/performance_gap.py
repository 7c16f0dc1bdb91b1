r"""Gradeability and 0–100 km/h: the gap between theory and simulation, term by term

**Question.** The theory of `vdlab.analysis.performance` gives the compact
hatchback (front drive) a gradeability of about 0.50 and 0–100 km/h in about
8.3 s; the standard tests `gradeability` and `acceleration_0_100` on the full
model give less. Which effect costs how much? (The theory page
[Longitudinal performance](../theory/performance.md) measures the same
split; this script recomputes its terms.)

**Theory** (Wong, *Theory of Ground Vehicles*, 4th ed., §3.1–3.4; Gillespie,
*Fundamentals of Vehicle Dynamics*, ch. 2). On a grade θ the front axle's
load falls as the load moves back, F<sub>zf</sub> = m g (l<sub>2</sub> cos θ − h sin θ)/L,
so the front-drive adhesion limit is

$$
\tan\theta_{adh} = \frac{\mu\, l_2/L - f_0}{1 + \mu h/L}
$$

(`adhesion_gradient`), and the engine's limit in first gear is the steepest
grade with F<sub>t</sub> − D ≥ m g (f cos θ + sin θ) (`max_gradient`). The
acceleration run integrates δ<sub>k</sub> m dv/dt = F<sub>t</sub> − R in the gear of
highest acceleration, with the force capped at the adhesion limit, instant
shifts and the mass factor δ<sub>k</sub> = 1 + (ΣI<sub>w</sub> + I<sub>shaft</sub> +
(I<sub>e</sub> + I<sub>gb</sub>)(i<sub>k</sub> i<sub>0</sub>)² η<sub>k</sub>)/(m r²) (`acceleration_run`).

**Simulation.** `gradeability` as single trials (the standard's search
bisects to 0.01 with a dozen trials; the theory page reports its result): a
standing start on 0.25 and on 0.30 in first gear, the driver climbing at
15 km/h, 6 s each. `acceleration_0_100`: the closed-loop driver at full
throttle, automatic gears (shift time 0.3 s, up-shift at 95 % of the
max-power speed) and its launch clutch.

**The terms of the gap: gradeability.** On 0.25 the front slip stays below
0.1 and the car climbs at the hold speed; on 0.30 the launch spins the
front wheels (the grade has moved load to the rear: at the theory's limit
the front axle carries 74 % of its static load) and they do not recover, as
the car's traction control is switched off here (with it on, as the library car
has it, the search passes 0.34 and 0–100 km/h takes 8.73 s: the exercise page on
[traction control](../exercises/traction.md)). A spinning tire delivers its
sliding friction: μ<sub>x</sub> = 0.74 at κ = 1 gives a grade of 0.38 in the
formula above, and μ<sub>x</sub> = 0.60 at the slip it runs at on 0.30 (about 7)
gives 0.31, between the two trials. The theory's 0.50 is the grade of a
perfect traction control, the model's the one of a car that spins its wheels.

**The terms of the gap: 0–100 km/h**, speed band by speed band (the run's
time minus the theory's time between the same speeds): the launch
(+0.31 s: the clutch slips, then the front wheels spin up to a slip ratio of
2.6: sliding friction instead of the peak) and each shift (+0.24 s and
+0.27 s: 0.3 s with the clutch open and no drive); in the gears the model
stays within 0.15 s of the theory (drive slip, the driveline inertias
against δ<sub>k</sub>). The shift points differ too: the driver shifts at 43 and
74 km/h (the up-shift line), the theory to second gear at 18 km/h already,
because with the force at the adhesion cap in both gears second gear's
smaller mass factor (1.13 against 1.31) accelerates more; that costs the
model nothing measurable (−0.00 s from 20 to 43 km/h). Two terms are *not*
in the gap, because theory and model share them: the mass factor (without
it, with m instead of δ<sub>k</sub> m, the theory would take 7.42 s instead of
8.27 s) and the torque curve (one PCHIP curve through the table in both: it
never rises above the bracketing points, its largest departure from
straight lines between them is 16.4 N m at 1290 rpm, and the theory with the
straight lines takes 0.03 s longer).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab import tires
from vdlab.analysis import performance as perf
from vdlab.driver.gear import gear_params
from vdlab.maneuvers.standard import run as run_standard
from vdlab.params.derived import G

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
KMH = 3.6

# the car that spins its wheels: its traction control off (tests/model/test_traction_control.py has it on)
car = vdlab.load_vehicle("compact_hatchback").with_changes({"brakes.tcs_enabled": False})
g = car.data.general
derived = car.derived
fz_static = derived.static_wheel_loads

# ---------------------------------------------------------------- gradeability
first = perf.max_gradient(car)[0]
adh = perf.adhesion_gradient(car, 1.0)
tire = tires.from_params(car.data.tire.corner("fl"), car.base_dir)
theta = np.arctan(adh)
fz_front = g.mass * G * (g.cg_to_rear_axle * np.cos(theta) - g.cg_height * np.sin(theta)) / g.wheelbase / 2
kappa = np.linspace(0.0, 1.0, 2001)
fx = np.asarray(tires.evaluate(tire, fz=fz_front, kappa=kappa, alpha=0.0).fx) / fz_front
mu_peak, mu_slide = float(fx.max()), float(fx[-1])
adh_slide = perf.adhesion_gradient(car, mu_slide)
print(f"vehicle {car.name}: front drive, m = {g.mass:.0f} kg, l2/L = {g.cg_to_rear_axle / g.wheelbase:.3f}, "
      f"h/L = {g.cg_height / g.wheelbase:.3f}, f0 = {car.data.resistances.rolling_resistance_f0}")
print("\nGRADEABILITY")
print(f"  theory, engine in 1st gear (max_gradient)           {first.engine_grade:.3f}")
print(f"  theory, front adhesion at mu = 1 (adhesion_gradient) {adh:.3f}  (the limit: {first.limited_by})")
print(f"  front axle load there: {2 * fz_front:.0f} N, {100 * 2 * fz_front / (fz_static[0] + fz_static[1]):.1f} % "
      "of the static front load")
print(f"  the front tire at that load: peak mu_x {mu_peak:.3f} at slip {kappa[np.argmax(fx)]:.3f}, "
      f"sliding mu_x {mu_slide:.3f} at slip 1")
print(f"  adhesion limit with the sliding friction (spinning wheels)  {adh_slide:.3f}")
trials = {}
V_HOLD = 15 / KMH  # the standard's default hold speed
for grade in (0.25, 0.30):
    r = run_standard("gradeability", car, grade=grade, duration="6 s")
    row = r.metrics["trials"][0]
    slip = np.maximum(r["slip_ratio_fl"].to_numpy(), r["slip_ratio_fr"].to_numpy())
    late = r.time >= r.time[-1] - 2.0
    trials[grade] = dict(passed=bool(row["passed"]), speed=row["final_speed"], slip_max=float(slip.max()),
                         slip_late=float(slip[late].mean()), result=r)
    print(f"  trial on {grade:.2f}: {'passed' if row['passed'] else 'failed'}; speed over the last second "
          f"{row['final_speed'] * KMH:.1f} km/h (hold 15 km/h), front slip ratio max {slip.max():.2f}, "
          f"mean of the last 2 s {slip[late].mean():.2f}")
spin = trials[0.30]
mu_run = float(tires.evaluate(tire, fz=fz_front, kappa=spin["slip_late"], alpha=0.0, vx=max(spin["speed"], 0.5)).fx
               ) / fz_front
adh_run = perf.adhesion_gradient(car, mu_run)
print(f"  the tire at the slip it runs at on 0.30 ({spin['slip_late']:.2f}): mu_x {mu_run:.3f} -> grade {adh_run:.3f}")

# ---------------------------------------------------------------- 0-100 km/h
V100 = 100 / KMH
theory = perf.acceleration_run(car, V100)
table = perf.acceleration_run(car, V100, torque="table")
# the course's formula without the rotating masses: dt = (delta_k m dv / F_net) / delta_k
deltas = {k: perf.rotating_mass_factor(car, k) for k in range(1, len(car.data.transmission.gear_ratios) + 1)}
delta_run = np.array([perf.rotating_mass_factor(car, None) if k == 0 else deltas[int(k)] for k in theory.gear])
t_m_only = float(np.trapezoid(1.0 / delta_run, theory.time))
run = run_standard("acceleration_0_100", car, time_limit="12 s")
t_sim = run.metrics["acceleration_time"]
t, v, gear, clutch = run.time, run["speed"].to_numpy(), run["gear"].to_numpy(), run["clutch_pedal"].to_numpy()
shift_time = gear_params(car).shift_time

# bands: the launch to 20 km/h, then each gear and each shift: from the gear change (clutch opens) to 0.3 s
# after the clutch has closed again (its re-engagement); the times to reach each band's speeds
v_mono = np.maximum.accumulate(v)  # the speed dips a little in a shift: time to first reach each speed
ups = [i for i in np.flatnonzero(np.diff(gear) > 0) + 1 if v[i] < V100]
edges, labels = [0.0, 20 / KMH], ["launch: clutch slip and wheel spin"]
open_times = []
for i in ups:
    k = i + int(np.argmax(clutch[i:] > 0.99))  # clutch open
    j = k + int(np.argmax(clutch[k:] < 0.01))  # clutch closed again
    open_times.append(float(t[j] - t[k]))
    after = int(np.searchsorted(t, t[j] + 0.3))
    edges += [float(v_mono[i - 1]), float(v_mono[after])]
    labels += [f"model gear {int(gear[i - 1])}: drive slip, driveline inertias",
               f"shift {int(gear[i - 1])}->{int(gear[i])}: clutch open {t[j] - t[k]:.2f} s, no drive"]
edges.append(V100)
labels.append(f"model gear {int(gear[ups[-1]]) if ups else 1}: drive slip, driveline inertias")


def time_at(speed, times, speeds):
    return float(np.interp(speed, speeds, times))


rows = []
for (lo, hi), label in zip(zip(edges[:-1], edges[1:]), labels):
    ts = time_at(hi, t, v_mono) - time_at(lo, t, v_mono)
    tt = time_at(hi, theory.time, theory.speed) - time_at(lo, theory.time, theory.speed)
    band = (theory.speed >= lo) & (theory.speed <= hi)
    th_gears = "/".join("slip" if k == 0 else str(int(k)) for k in np.unique(theory.gear[band]))
    rows.append((lo, hi, ts, tt, f"{label} (theory: gear {th_gears})"))
launch = (v < 20 / KMH) & (t > t[0])
launch_slip = float(np.max(np.maximum(run["slip_ratio_fl"].to_numpy(), run["slip_ratio_fr"].to_numpy())[launch]))
t0 = time_at(0.05, t, v_mono)  # the run's own start: the speed leaves zero
print("\n0-100 km/h")
print(f"  theory (acceleration_run: ideal launch at the adhesion limit, instant shifts)  {theory.time_to_target:.2f} s, "
      f"shifts at " + ", ".join(f"{s * KMH:.0f}" for s in theory.shift_speeds) + " km/h")
print(f"  simulation (acceleration_0_100)                                              {t_sim:.2f} s, "
      f"{run.metrics['shifts']:.0f} shifts, at " + ", ".join(f"{v[i - 1] * KMH:.0f}" for i in ups)
      + " km/h")
print(f"  gap {t_sim - theory.time_to_target:+.2f} s, band by band:")
print(f"  {'band [km/h]':>14s}{'sim [s]':>9s}{'theory [s]':>11s}{'gap [s]':>9s}   what happens")
for lo, hi, ts, tt, label in rows:
    print(f"  {lo * KMH:6.0f}-{hi * KMH:<6.0f} {ts:9.2f}{tt:11.2f}{ts - tt:+9.2f}   {label}")
gap_sum = sum(ts - tt for _, _, ts, tt, _ in rows)
print(f"  {'sum':>14s}{sum(r[2] for r in rows):9.2f}{sum(r[3] for r in rows):11.2f}{gap_sum:+9.2f}")
print(f"  the launch: the front wheels spin up to a slip ratio of {launch_slip:.1f} below 20 km/h")
print("  not in the gap (shared by theory and model):")
print(f"    mass factor: delta = " + ", ".join(f"{deltas[k]:.3f}" for k in (1, 2, 3)) + " in gears 1-3; "
      f"with m instead of delta_k m the theory would take {t_m_only:.2f} s ({t_m_only - theory.time_to_target:+.2f} s)")
print(f"    torque curve: PCHIP through the table, overshoot {derived.torque_curve_overshoot:.1f} N m, largest "
      f"departure from straight lines {derived.torque_curve_deviation:.1f} N m at "
      f"{derived.torque_curve_deviation_speed * 30 / np.pi:.0f} rpm; theory with the straight lines "
      f"{table.time_to_target:.2f} s ({table.time_to_target - theory.time_to_target:+.2f} s)")

# ---------------------------------------------------------------- figures
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
a1.plot(t - t0, v * KMH, label=f"simulation {t_sim:.2f} s")
a1.plot(theory.time, theory.speed * KMH, "--", label=f"theory {theory.time_to_target:.2f} s")
a1.set(xlabel="time [s]", ylabel="speed [km/h]", title="0-100 km/h, compact hatchback")
a1.legend()
for grade, tr in trials.items():
    r = tr["result"]
    a2.plot(r.time, r["slip_ratio_fl"], label=f"grade {grade:.2f}: front-left slip ratio")
a2.set(xlabel="time [s]", ylabel="slip ratio [-]", yscale="symlog", title="Standing start on a grade")
a2.legend(fontsize=8)
for a in (a1, a2):
    a.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "performance_gap.png"), dpi=90)
fig.savefig(os.path.join(OUT, "performance_gap.svg"))

# ---------------------------------------------------------------- agreement
# gradeability: the theory's limit and the order of the terms: engine >> adhesion(mu = 1) > sliding > running slip
assert round(adh, 2) == 0.50 and first.limited_by == "adhesion" and first.engine_grade > 1.0
assert adh > adh_slide > adh_run > 0.25
assert trials[0.25]["passed"] and trials[0.25]["slip_max"] < 0.1 and trials[0.25]["speed"] >= 0.9 * V_HOLD
assert not trials[0.30]["passed"] and trials[0.30]["slip_late"] > 1.0  # the wheels spin and do not recover
# 0-100 km/h: the theory's 8.3 s; the run and the theory as the theory page measured them (9.13 s, 8.27 s),
# within 0.05 s
assert round(theory.time_to_target, 1) == 8.3
assert abs(t_sim - 9.13) < 0.05 and abs(theory.time_to_target - 8.27) < 0.05, (t_sim, theory.time_to_target)
# the bands add up to the whole gap (the run's clock starts where the speed leaves zero)
assert abs(gap_sum - (t_sim - theory.time_to_target)) < 0.1, (gap_sum, t_sim, theory.time_to_target)
# the terms: the launch and each shift cost 0.15-0.4 s; in the gears the model is within 0.15 s of the theory
shift_gap = [ts - tt for _, _, ts, tt, lab in rows if lab.startswith("shift")]
gear_gap = [ts - tt for _, _, ts, tt, lab in rows if lab.startswith("model gear")]
assert 0.2 < rows[0][2] - rows[0][3] < 0.4 and launch_slip > 1.0
assert len(shift_gap) == 2 and all(0.15 < x < 0.4 for x in shift_gap), shift_gap
assert all(abs(x) < 0.15 for x in gear_gap), gear_gap
assert gear_params(car).shift_time == 0.3 and all(abs(x - 0.3) < 0.02 for x in open_times), open_times
# not in the gap: the mass factor (both have it) and the torque curve (the same PCHIP curve in both)
assert t_m_only < theory.time_to_target - 0.5
assert derived.torque_curve_overshoot == 0.0 and round(derived.torque_curve_deviation, 1) == 16.4
assert abs(table.time_to_target - theory.time_to_target) < 0.05
# the numbers the text quotes
assert round(2 * fz_front / (fz_static[0] + fz_static[1]), 2) == 0.74 and round(mu_slide, 2) == 0.74
assert round(adh_slide, 2) == 0.38 and round(mu_run, 2) == 0.60 and round(adh_run, 2) == 0.31
assert 0.25 < adh_run < 0.35  # near the two trials
assert [f"{ts - tt:+.2f}" for _, _, ts, tt, _ in rows[:1]] == ["+0.31"] and round(launch_slip, 1) == 2.6
assert [f"{x:+.2f}" for x in shift_gap] == ["+0.24", "+0.27"]
assert [round(v[i - 1] * KMH) for i in ups] == [43, 74] and round(theory.shift_speeds[0] * KMH) == 18
assert round(deltas[2], 2) == 1.13 and round(deltas[1], 2) == 1.31 and f"{gear_gap[0]:+.2f}" == "-0.00"
assert round(t_m_only, 2) == 7.42 and round(theory.time_to_target, 2) == 8.27
assert abs(derived.torque_curve_deviation_speed * 30 / np.pi - 1290) < 5
assert round(table.time_to_target - theory.time_to_target, 2) == 0.03
