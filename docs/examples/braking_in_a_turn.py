r"""Braking in a turn

**Question.** The default car (`compact_hatchback`, ABS off) runs a steady
left turn of about 100 m radius at 76 km/h (a<sub>y</sub> ≈ 4.4 m/s²). The
driver then brakes (pedal to 0.5 in 0.2 s) and holds the steering wheel.
How do the four tire forces and the wheel loads change, and which tire
reaches its friction limit first?

**Theory.** In the steady turn the lateral acceleration moves load from the
inner to the outer wheels; summed over both axles the moment balance gives
(Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6; Milliken & Milliken,
ch. 18)

$$
\sum_{axles} \Delta F_{z}\,\frac{t}{2} = m\,a_y\,h ,
$$

split between the axles in proportion to their roll stiffness (the anti-roll
bar is on the front) and their roll-centre heights. Braking at a<sub>x</sub>
adds the longitudinal transfer ΔF<sub>z,front</sub> = m |a<sub>x</sub>| h / L
(Wong, *Theory of Ground Vehicles*, §3.7) from the rear axle to the front.
The inner rear wheel loses load twice: it is the inner wheel and a rear wheel.

A tire can transmit at most its friction in any direction; with the peak
friction coefficients μ<sub>x</sub>(F<sub>z</sub>), μ<sub>y</sub>(F<sub>z</sub>)
of its pure-slip curves the available force lies inside the *friction ellipse*
(Pacejka, *Tire and Vehicle Dynamics*, ch. 1; Gillespie ch. 10)

$$
\Big(\frac{F_x}{\mu_x F_z}\Big)^2 + \Big(\frac{F_y}{\mu_y F_z}\Big)^2 \le 1,
\qquad u = \sqrt{\Big(\frac{F_x}{\mu_x F_z}\Big)^2 + \Big(\frac{F_y}{\mu_y F_z}\Big)^2},
$$

and u, the *utilisation*, tells how close each tire is to its limit. Braking
adds F<sub>x</sub> to the F<sub>y</sub> a tire already carries and, on the
rear, shrinks the ellipse by taking load away. With this car's brakes (a
proportioning valve that holds the rear pressure back above its knee) the
inner rear tire, the least loaded, reaches its limit first; the inner front
follows (it carries much of the side force on a small load); the outer tires,
with the larger loads and ellipses, keep a margin. Once a rear tire saturates, the rear axle can no
longer hold its side force and the car turns in more: braking in a turn
without ABS tends to oversteer.

The longitudinal transfer m a<sub>x</sub> h / L is a quasi-static value: after
the brake step the body pitches, and the simulated front load first lags the
deceleration and then overshoots it while the pitch motion settles.

**Simulation.** Open loop: the steering wheel is ramped to 38° and held, the
throttle holds about 76 km/h until 3 s, then is released as the brake is
applied. The utilisation of each tire is computed from its simulated forces
and load, with μ<sub>x</sub>, μ<sub>y</sub> of the car's tire at that load
(`vdlab.tires.evaluate`); a tire is at its limit when u reaches 0.97 (the
combined-slip model approaches the ellipse asymptotically).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab import tires
from vdlab.maneuvers import OpenLoop, Ramp, Step
from vdlab.params.derived import G

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
WHEELS = ("fl", "fr", "rl", "rr")
NAMES = {"fl": "front left (inner)", "fr": "front right (outer)", "rl": "rear left (inner)",
         "rr": "rear right (outer)"}
V0, SWA, PEDAL, T_BRAKE, LIMIT = 76 / 3.6, np.radians(38.0), 0.5, 3.0, 0.97

car = vdlab.load_vehicle("compact_hatchback").with_changes({"brakes.abs_enabled": False})
g = car.data.general
man = OpenLoop(steering_wheel=Ramp(start=0.2, to_value=SWA, end=1.2),
               throttle=Step(time=T_BRAKE, to_value=0.0, from_value=0.2),
               brake=Ramp(start=T_BRAKE, to_value=PEDAL, end=T_BRAKE + 0.2),
               gear=4, duration=5.0, initial_speed=V0, initial_gear=4, name="braking_in_a_turn")
res = vdlab.simulate(car, man, output_rate=200.0)
t = res.time
i0 = int(np.searchsorted(t, T_BRAKE - 0.05))  # the steady turn, just before braking
v, ay, ax, r = (res[c].to_numpy() for c in ("speed", "ay", "ax", "yaw_rate"))

F = {w: {k: res[f"{k}_{w}"].to_numpy() for k in ("fx", "fy", "fz")} for w in WHEELS}
util, mu = {}, {}
for w in WHEELS:
    tire = tires.from_params(car.data.tire.corner(w), None)
    fz = np.maximum(F[w]["fz"], 1.0)
    peak = tires.evaluate(tire, fz=fz, kappa=0.0, alpha=0.0)  # pure-slip peak friction at this load
    mu[w] = (np.asarray(peak.mux), np.asarray(peak.muy))
    util[w] = np.hypot(F[w]["fx"] / (mu[w][0] * fz), F[w]["fy"] / (mu[w][1] * fz))  # friction ellipse
reach = {w: float(t[np.argmax(util[w] >= LIMIT)]) if util[w].max() >= LIMIT else float("inf") for w in WHEELS}
order = sorted(WHEELS, key=lambda w: reach[w])

# ---- load transfer: simulation vs the moment balances
fz0 = {w: F[w]["fz"][i0] for w in WHEELS}
lat_sim = (fz0["fr"] - fz0["fl"]) * g.track_front / 2 + (fz0["rr"] - fz0["rl"]) * g.track_rear / 2
lat_th = g.mass * ay[i0] * g.cg_height  # Σ ΔFz t/2 = m a_y h
ib = int(np.searchsorted(t, T_BRAKE + 0.3))  # braking established, no tire at its limit yet
front_b = F["fl"]["fz"][ib] + F["fr"]["fz"][ib]
lon_sim = front_b - (fz0["fl"] + fz0["fr"])
lon_th = g.mass * (ax[i0] - ax[ib]) * g.cg_height / g.wheelbase  # ΔFz,front = m Δa_x h / L

print(f"steady turn before braking: v = {v[i0] * 3.6:.1f} km/h, a_y = {ay[i0]:.2f} m/s², "
      f"R = v/r = {v[i0] / r[i0]:.1f} m")
print(f"lateral load transfer Σ ΔFz t/2: simulation {lat_sim:.0f} N m, m a_y h = {lat_th:.0f} N m "
      f"({100 * (lat_sim / lat_th - 1):+.1f} %)")
print(f"braking at t = {t[ib]:.2f} s: a_x = {ax[ib]:.2f} m/s²; front axle load gain: simulation {lon_sim:.0f} N, "
      f"m Δa_x h / L = {lon_th:.0f} N ({100 * (lon_sim / lon_th - 1):+.1f} %)")
print("\nwheel                  Fz turn   Fz braking   u turn   u max   reaches u >= 0.97 at")
for w in WHEELS:
    when = f"{reach[w]:.3f} s" if np.isfinite(reach[w]) else "never"
    print(f"{NAMES[w]:22s} {fz0[w]:7.0f}   {F[w]['fz'][ib]:10.0f}   {util[w][i0]:6.3f}   {util[w].max():5.3f}   {when}")
print("\norder in which the tires reach their friction limit: " + " -> ".join(w.upper() for w in order
                                                                           if np.isfinite(reach[w])))

# ---- figures: forces and loads in time, utilisation, friction ellipses
fig, axs = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
for i, w in enumerate(WHEELS):
    axs[0, 0].plot(t, F[w]["fz"] / 1e3, color=f"C{i}", label=w.upper())
    axs[0, 1].plot(t, F[w]["fx"] / 1e3, color=f"C{i}", label=f"Fx {w.upper()}")
    axs[0, 1].plot(t, F[w]["fy"] / 1e3, color=f"C{i}", ls="--")
    axs[1, 0].plot(t, util[w], color=f"C{i}", label=w.upper())
axs[1, 0].axhline(LIMIT, color="k", lw=0.8, ls=":")
axs[1, 1].plot(t, ay, label="a_y [m/s²]")
axs[1, 1].plot(t, ax, label="a_x [m/s²]")
axs[1, 1].plot(t, np.degrees(r), label="yaw rate [deg/s]")
axs[0, 0].set(ylabel="Fz [kN]", title="Wheel loads")
axs[0, 1].set(ylabel="force [kN]", title="Tire forces: Fx solid, Fy dashed")
axs[1, 0].set(xlabel="time [s]", ylabel="u [-]", title="Friction utilisation", ylim=(0, 1.1))
axs[1, 1].set(xlabel="time [s]", title="Vehicle motion")
for a in axs.ravel():
    a.axvline(T_BRAKE, color="0.6", lw=0.8)
    a.grid(True, alpha=0.3)
    a.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "braking_in_a_turn_time.png"), dpi=90)

fig2, axs2 = plt.subplots(2, 2, figsize=(10, 9))
phi = np.linspace(0, 2 * np.pi, 200)
for a, w in zip(axs2.ravel(), ("fl", "fr", "rl", "rr")):
    sel = t >= T_BRAKE - 0.5
    a.plot(F[w]["fy"][sel] / 1e3, F[w]["fx"][sel] / 1e3, "C0", label="force path")
    for j, style, label in ((i0, "k:", "limit at the turn's load"),
                            (min(int(np.argmax(util[w] >= LIMIT)) if np.isfinite(reach[w]) else len(t) - 1,
                                 len(t) - 1), "C3--", "limit at the load when u first >= 0.97 (or at the end)")):
        fz = F[w]["fz"][j]
        a.plot(mu[w][1][j] * fz * np.cos(phi) / 1e3, mu[w][0][j] * fz * np.sin(phi) / 1e3, style, lw=1,
               label=label)
    a.plot([F[w]["fy"][i0] / 1e3], [F[w]["fx"][i0] / 1e3], "ko", ms=4)
    a.set(title=NAMES[w], xlabel="Fy [kN]", ylabel="Fx [kN]", aspect="equal")
    a.grid(True, alpha=0.3)
axs2[0, 0].legend(fontsize=7, loc="lower left")
fig2.suptitle("Friction ellipses: (Fx/μx Fz)² + (Fy/μy Fz)² = 1")
fig2.tight_layout()
fig2.savefig(os.path.join(OUT, "friction_ellipses.png"), dpi=90)

# ---- agreement
assert res.stop_reason == "end"
# the turn is the one asked: ~100 m radius, a_y 4-5 m/s²
assert 4.0 <= ay[i0] <= 5.0 and 90 <= v[i0] / r[i0] <= 110
# load transfer within 10 % of the rigid-body moment balances: the body rolls (the CG moves outward and
# its height changes) and pitches, and the unsprung masses sit at their own heights
assert abs(lat_sim / lat_th - 1) < 0.10
# the longitudinal transfer is printed, not asserted: 0.3 s after a 0.2 s brake step the body is still in its
# pitch transient (the load lags the deceleration, then overshoots), so the quasi-static m a_x h / L is only
# its order of magnitude
assert 0.5 < lon_sim / lon_th < 1.5
# the inner rear tire (least load) reaches its limit first, the outer front (most load) last or never
assert order[0] == "rl" and reach["fr"] == max(reach.values())
assert all(util[w][i0] < 0.8 for w in WHEELS)  # the steady turn itself leaves every tire a margin
