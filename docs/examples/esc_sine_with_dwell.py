r"""Electronic stability control in the FMVSS 126 sine with dwell

**Question.** The mid-size sedan is driven through the FMVSS 126 / UN R140 sine with dwell at 80 km/h, the
steering-wheel amplitude 6.5 times the angle A that gives 0.3 g in the slowly increasing steer (at least
270°), once with its electronic stability control (ESC) and once without. Does it meet the regulation's
criteria? What does the ESC do, on which wheels, and when?

**Theory** (van Zanten, Erhardt, Pfaff, SAE 950759; Rajamani, *Vehicle Dynamics and Control*, ch. 8; the
regulation's criteria in the catalogue's `sine_with_dwell`). The ESC compares the yaw rate r with the
steady-state yaw rate of the linear single-track model at the same speed and road-wheel angle δ = δ_H/i_s,
limited by what the road carries in a steady turn:

$$
r_{ref} = \mathrm{sat}\!\left(\frac{v\,\delta}{L + U v^2},\ \frac{\mu g}{v}\right)
$$

with the car's own understeer gradient U. Beyond a dead band e₀ + k_v v it brakes one wheel: the outer front
wheel when the car yaws more than the reference (oversteer), the inner rear when it yaws less (understeer),
with the yaw moment M = −I_z (k_p e + k_d ė) of a PD law on the error e beyond the band (plus a sideslip
term); a brake force F at half a track t/2 gives M = F t/2. FMVSS 126 asks that the yaw rate has fallen to
≤ 35 % of its first peak 1 s after the end of the steering (COS) and to ≤ 20 % at 1.75 s, and that the car
has moved sideways ≥ 1.83 m 1.07 s after the start of the steering (BOS), so that stability is not bought by
refusing to turn.

**The answer.** Without ESC the sedan spins: 1 s after the steering ends its yaw rate is still 77 % of its
peak (the criterion is 35 %), it fails. With ESC the yaw rate is back to zero by then (ratio 0.00), the
lateral displacement is 2.9 m, it passes. The ESC brakes the outer front wheel of each half-cycle (FR in
the first, left, half-cycle, FL in the dwell) where the car yaws more than the reference, and the inner rear
wheel where it lags the reference: RR hard (0.8 of the full-pedal pressure) as the car turns into the dwell,
RL only a little at the first turn-in.

**Simulation.** The slowly increasing steer gives A; the sine with dwell at 6.5 A (0.7 Hz, 0.5 s dwell,
coasting from 80 km/h) is run with the ESC on and off, and the regulation's metric
(`vdlab.analysis.metrics.sine_with_dwell`) evaluated on each. The reference yaw-rate channel is checked
against the single-track formula by hand before the steering starts.

**Why they are not identical to the reference.** The reference is a steady-state yaw rate and the car has
its own yaw response time: in the sine's turn-in the car lags the reference by about a tenth of a second.
The ESC's reference therefore passes a first-order lag of that time (`brakes.esc_reference_time`), and the
dead band leaves the car alone while the error stays small.
"""

import math
import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab.analysis import metrics as mt
from vdlab.maneuvers.standard import esc as swd
from vdlab.model.pack import pack_vehicle

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
SPEED = 80 / 3.6
EX = {"dt": 1e-3, "output_rate": 100.0, "method": None}
WHEELS = ("fl", "fr", "rl", "rr")

car = vdlab.load_vehicle("midsize_sedan")
b = car.data.brakes
print(f"{car.name}: ESC {'on' if b.esc_enabled else 'off'}, cycle {b.esc_cycle_time * 1e3:.0f} ms, dead band "
      f"{math.degrees(b.esc_yaw_dead_band):.1f} deg/s + {math.degrees(b.esc_dead_band_speed_gain):.3f} deg/s per m/s, "
      f"reference limit {b.esc_reference_friction:g} g, actuator lag {b.esc_actuator_time * 1e3:.0f} ms")

# ---- the slowly increasing steer: A at 0.3 g
info, _ = swd.sis_runs(car, SPEED, math.radians(13.5), EX)
A = info["A"]
amplitude = max(6.5 * A, math.radians(270.0))
print(f"SIS: A = {math.degrees(A):.1f} deg; sine with dwell at {math.degrees(amplitude):.0f} deg")

# ---- the sine with dwell, ESC on and off
values = {"frequency": 0.7, "dwell": 0.5, "speed": SPEED}
runs, verdicts = {}, {}
for on in (True, False):
    c = car.with_changes({"brakes.esc_enabled": on})
    r = swd._swd_run(c, values, EX, amplitude)
    runs[on] = r
    m = mt.sine_with_dwell(r.df.reset_index(), A, amplitude, c.data.general.mass)
    verdicts[on] = m
    print(f"ESC {'on ' if on else 'off'}: yaw rate at COS + 1 s {m['ratio_1_00']:.2f} of its peak (<= 0.35), at "
          f"COS + 1.75 s {m['ratio_1_75']:.2f} (<= 0.20), lateral displacement {m['lateral_displacement']:.2f} m "
          f"(>= 1.83): {'passes' if m['passed'] else 'fails'}")

df = runs[True].df
pressures = {w: float(df[f"esc_pressure_{w}"].max()) for w in WHEELS}
active = df.index[df["esc_active"] > 0.5]
print("largest ESC pressure per wheel (fraction of full pedal): "
      + ", ".join(f"{w.upper()} {p:.2f}" for w, p in pressures.items()))
print(f"ESC active from {active[0]:.2f} s to {active[-1]:.2f} s ({len(active) / 100:.2f} s in all)")
first_front = df.index[(df["esc_pressure_fr"] > 0.05)][0]
first_dwell = df.index[(df["esc_pressure_fl"] > 0.05)][0]
print(f"outer front wheels: FR from {first_front:.2f} s (first half-cycle, to the left), FL from {first_dwell:.2f} s "
      "(the dwell, to the right)")

# ---- the reference by hand, before the steering (t < 1 s: straight, r_ref = 0) and in the first half-cycle
model = pack_vehicle(car)
U, L, i_s = model.param("esc_understeer_gradient"), model.param("wheelbase"), model.param("steering_ratio")
row = df.loc[1.3]
by_hand = row["vx"] * row["steering_wheel_angle"] / i_s / (L + U * row["vx"] ** 2)
limit = b.esc_reference_friction * 9.81 / row["vx"]
print(f"at 1.3 s: v = {row['vx']:.2f} m/s, delta_H = {math.degrees(row['steering_wheel_angle']):.0f} deg -> "
      f"single-track r = {by_hand:.3f} rad/s, limited to mu g / v = {limit:.3f} rad/s; the channel shows "
      f"{row['esc_reference_yaw_rate']:.3f} rad/s (after its lag)")

# ---- figure
fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
for on, r in runs.items():
    a1.plot(r.time, np.degrees(r["yaw_rate"]), "C0" if on else "C3", label=f"yaw rate, ESC {'on' if on else 'off'}")
a1.plot(df.index, np.degrees(df["esc_reference_yaw_rate"]), "k--", lw=1, label="ESC reference yaw rate")
a1.axvline(verdicts[True]["cos"], color="0.5", lw=0.8)
for k, frac in ((1.0, 0.35), (1.75, 0.20)):
    t_k = verdicts[True]["cos"] + k
    a1.plot([t_k], [np.degrees(frac * verdicts[True]["yaw_rate_peak"])], "kv")
a1.set(ylabel="yaw rate [deg/s]", title=f"{car.name}: sine with dwell at {math.degrees(amplitude):.0f}°, 80 km/h "
       "(▼ the limits at COS + 1 s and + 1.75 s)")
a1.legend(fontsize=8)
for w in WHEELS:
    a2.plot(df.index, df[f"esc_pressure_{w}"], label=w.upper())
a2.set(xlabel="time [s]", ylabel="ESC pressure [of full pedal]", xlim=(0.5, 5.0))
a2.legend(fontsize=8, ncol=4)
for a in (a1, a2):
    a.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "esc_sine_with_dwell.png"), dpi=90)

# ---- agreement
# the regulation's verdict: with ESC every criterion met, without it the yaw-rate ratio at COS + 1 s exceeded
assert verdicts[True]["passed"] == 1.0 and verdicts[False]["passed"] == 0.0
assert verdicts[True]["ratio_1_00"] <= 0.35 and verdicts[True]["ratio_1_75"] <= 0.20
assert verdicts[False]["ratio_1_00"] > 0.35
assert verdicts[True]["lateral_displacement"] >= 1.83
# the answer as the text gives it
assert round(verdicts[False]["ratio_1_00"], 2) == 0.77 and round(verdicts[True]["ratio_1_00"], 2) == 0.0
assert round(verdicts[True]["lateral_displacement"], 1) == 2.9
assert first_front < first_dwell  # FR (outer in the left half-cycle) before FL (outer in the dwell)
assert min(pressures["fl"], pressures["fr"], pressures["rr"]) > 0.5 and pressures["rl"] < 0.2
# straight ahead before the steering the reference is 0 (δ = 0), and nothing is requested
assert (df.loc[:0.99, "esc_reference_yaw_rate"] == 0.0).all() and (df.loc[:0.99, "esc_active"] == 0.0).all()
# at 1.3 s the single-track value exceeds μ g / v, so the reference sits at the limit once its lag has caught up;
# the channel is the lagged one, at most the limit (the lag only approaches it)
assert by_hand > limit and row["esc_reference_yaw_rate"] <= limit * (1 + 1e-9)
