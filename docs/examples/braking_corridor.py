r"""The UN R13-H braking corridor, laden and unladen

**Question.** Does the compact hatchback's installed brake distribution
(its proportioning valve) keep the adhesion utilisation of both axles inside
the corridor of UN R13-H (Annex 10 of UN R13 for heavier vehicles), unladen
and laden, and does the vehicle model lock the axle the theory says locks
first, on a high- and a low-friction road?

**Theory** (Wong, *Theory of Ground Vehicles*, 4th ed., §3.7; Limpert,
*Brake Design and Safety*, ch. 7; UN R13-H Annex 5 / UN R13 Annex 10 in the
words of Directive 71/320/EEC Annex II, Appendix §3.1). At a deceleration
z = a/g the axles carry the dynamic loads F<sub>zf</sub> = P (l<sub>2</sub> + z h)/L,
F<sub>zr</sub> = P (l<sub>1</sub> − z h)/L, and the installed brakes give
F<sub>bf</sub>, F<sub>br</sub> with F<sub>bf</sub> + F<sub>br</sub> = z P. Each axle's
*adhesion utilisation*, the friction it needs, is

$$
f_f = \frac{F_{bf}}{F_{zf}} = \frac{F_{bf}\,L}{P\,(l_2 + z h)},\qquad
f_r = \frac{F_{br}}{F_{zr}} = \frac{F_{br}\,L}{P\,(l_1 - z h)} .
$$

The regulation asks, in every state of load, (§3.1.1) z ≥ 0.10 + 0.85 (f − 0.20)
where 0.2 ≤ f ≤ 0.8, i.e. both curves below the line f = (z + 0.07)/0.85, and
(§3.1.2, category M1) the front curve above the rear one for 0.15 ≤ z ≤ 0.8
(the rear may lie above it between z = 0.3 and 0.45 if it stays within
f = z + 0.05): the front axle must lock first, so that a locked car stays
stable and only loses its steering. On friction μ an axle locks where its
utilisation reaches μ; the first to reach it decides the *lock order*
(`lock_order`) and the braking efficiency z/μ. The laden state adds the
class payload (four occupants and luggage, 400 kg for a compact car, at
0.84 L behind the front axle; `vdlab.analysis.braking.CLASS_LOADS`) by
moments: it moves the mass centre back, so the rear carries more and its
utilisation falls.

**The answer of the theory.** Both states pass, with little to spare in
different places: unladen, the front curve stays above the rear one by only
0.011 at the narrowest (the valve's knee, near 0.4 g, lets the rear rise
almost to the front); laden, the front utilisation comes within 0.013 of the
§3.1.1 line (the front carries a smaller share of the heavier car). The
front axle locks first on every road up to the unladen car's critical
deceleration of 1.24 g.

**Simulation.** Straight braking from 100 km/h with ABS off and the clutch
open, the pedal ramped slowly from 0 to full in 2.5 s, on the tires' own
friction (road friction scale 1) and on a road at half of it (0.5). The
theory is evaluated at the tire's peak braking friction μ<sub>x</sub> at the
front wheels' dynamic load, times the road's scale. A wheel counts as locked
when its braking slip passes 0.5.

**Why they are not identical.** The theory's deceleration at the first
lock neglects the road loads (drag, rolling resistance: about 0.04 g at
100 km/h, 0.01 g near standstill), takes the load transfer as static (the
body's pitch lags the pedal) and one friction value for an axle whose two
wheels, pitching body and tire load sensitivity give slightly different
peaks; the front lock ends the rise of the simulated deceleration. The
deceleration at the lock is asserted within 0.05 g, the order exactly.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab import tires
from vdlab.analysis import braking as br
from vdlab.maneuvers import OpenLoop, Ramp
from vdlab.params.derived import G

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
WHEELS = ("fl", "fr", "rl", "rr")

car = vdlab.load_vehicle("compact_hatchback")
brakes = br.installed_brakes(car)
states = br.load_states(car)  # {'unladen': file state, 'laden': + the class payload}

# ---- theory: the corridor for both states of load
checks = {name: br.adhesion_corridor(geo, brakes, "M1") for name, geo in states.items()}
print(f"vehicle {car.name} ({car.data.info.vehicle_class}, M1), brakes: {brakes.distribution}, "
      f"knee at pedal {brakes.valve_knee}, slope {brakes.valve_slope}")
for name, geo in states.items():
    z_meet = br.critical_decelerations(geo, brakes)
    print(f"{name:8s} m = {geo.weight / G:6.1f} kg, l1 = {geo.cg_to_front_axle:.3f} m, h = {geo.cg_height:.3f} m; "
          f"installed line meets the ideal curve at z = {z_meet[-1]:.3f} g; {checks[name]}")

zs = np.array([0.15, 0.3, 0.5, 0.8])
print("\n  z [g]  " + "".join(f"{n + ' f_front':>17s}{n + ' f_rear':>16s}" for n in states))
uses = {n: br.adhesion_utilisation(g, brakes, zs) for n, g in states.items()}
for k, z in enumerate(zs):
    print(f"  {z:5.2f}  " + "".join(f"{uses[n].front[k]:17.3f}{uses[n].rear[k]:16.3f}" for n in states))

# the margin to §3.1.1's line f = (z + 0.07)/0.85 and to §3.1.2's order, over 0.15 <= z <= 0.8
margins = {}
for name, chk in checks.items():
    u = chk.utilisation
    band = (u.deceleration >= 0.15) & (u.deceleration <= 0.8)
    top = (u.deceleration + 0.07) / 0.85
    rate = (u.front >= 0.2) & (u.front <= 0.8)
    margins[name] = (float(np.min((top - u.front)[rate])), float(np.min((u.front - u.rear)[band])),
                     float(u.deceleration[band][np.argmin((u.front - u.rear)[band])]))
    print(f"{name:8s} smallest margin below the §3.1.1 line (front) {margins[name][0]:.3f}; "
          f"smallest f_front - f_rear over 0.15..0.8 g {margins[name][1]:.3f} (at z = {margins[name][2]:.2f} g)")

# ---- the corridor figure
fig, ax = plt.subplots(figsize=(7, 5))
zz = np.linspace(0.0, 1.0, 200)
ax.plot(zz, zz, color="0.5", lw=0.8, label="f = z (ideal)")
ax.plot(zz, (zz + 0.07) / 0.85, "k--", lw=1, label="§3.1.1 limit f = (z + 0.07)/0.85")
ax.fill_between([0.3, 0.45], [0.35, 0.5], [0.0, 0.0], color="0.9", label="§3.1.2 rear may exceed front (≤ z + 0.05)")
ax.axvspan(0.15, 0.8, color="C2", alpha=0.05)
for (name, chk), style in zip(checks.items(), ("-", "-.")):
    u = chk.utilisation
    ax.plot(u.deceleration, u.front, "C0" + style, label=f"front, {name}")
    ax.plot(u.deceleration, u.rear, "C3" + style, label=f"rear, {name}")
ax.set(xlim=(0, 1), ylim=(0, 1.2), xlabel="deceleration z [g]", ylabel="adhesion utilisation f [-]",
       title=f"UN R13-H adhesion utilisation: {car.name}")
ax.grid(True, alpha=0.3)
ax.legend(fontsize=7, loc="upper left")
fig.tight_layout()
fig.savefig(os.path.join(OUT, "braking_corridor.png"), dpi=90)
fig.savefig(os.path.join(OUT, "braking_corridor.svg"))

# ---- simulation: which axle locks first, at two friction levels (the file's state: unladen)
geo = states["unladen"]
fz_front = float(br.dynamic_axle_loads(geo, 0.9)[0]) / 2
tire = tires.from_params(car.data.tire.corner("fl"), car.base_dir)
kappa = np.linspace(-1.0, 0.0, 2001)
mu_tire = -float(np.min(tires.evaluate(tire, fz=fz_front, kappa=kappa, alpha=0.0).fx)) / fz_front
no_abs = car.with_changes({"brakes.abs_enabled": False})
rows = []
for scale in (1.0, 0.5):
    mu = scale * mu_tire
    theory = br.lock_order(geo, brakes, mu)
    man = OpenLoop(brake=Ramp(start=0.1, to_value=1.0, end=2.6), clutch=1.0, gear=0, road_friction=scale,
                   duration=2.7 if scale == 1.0 else 1.6, initial_speed=100 / 3.6, initial_gear=0,
                   name=f"lock_order_mu_{scale}")
    res = vdlab.simulate(no_abs, man, dt=1e-3, output_rate=500.0)
    t = res.time
    lock = {}
    for w in WHEELS:
        slip = -res["slip_ratio_" + w].to_numpy()
        lock[w] = float(t[np.argmax(slip > 0.5)]) if slip.max() > 0.5 else float("inf")
    first = min(lock, key=lock.get)
    axle = "front" if first in ("fl", "fr") else "rear"
    k_lock = int(np.searchsorted(t, lock[first]))
    z_sim = float((-res["ax"].to_numpy()[: k_lock + 1]).max() / G)
    rows.append((scale, mu, theory, lock, axle, z_sim, res))
    print(f"\nroad scale {scale}: mu = {mu:.3f}; theory: {theory.first.axle} locks first at z = "
          f"{theory.first.deceleration:.3f} g (pedal {theory.first.pedal:.3f}), efficiency {theory.efficiency:.3f}; "
          f"{theory.second.axle} at z = {theory.second.deceleration:.3f} g (pedal {theory.second.pedal:.3f})")
    print("  simulated lock times: " + ", ".join(f"{w.upper()} {v:.3f} s" if np.isfinite(v) else f"{w.upper()} none"
                                               for w, v in lock.items()))
    print(f"  first to lock: {first.upper()} ({axle} axle), deceleration reached {z_sim:.3f} g")

fig2, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
for a, (scale, mu, theory, lock, axle, z_sim, res) in zip(axes, rows):
    for w, c in (("fl", "C0"), ("rl", "C3")):
        a.plot(res.time, -res["slip_ratio_" + w], c, label=f"braking slip {w.upper()}")
    a.plot(res.time, -res["ax"] / G, "k", lw=0.8, label="deceleration z [g]")
    a.axhline(theory.first.deceleration, color="0.5", ls=":", lw=0.8, label="theory: z at the first lock")
    a.set(ylim=(0, 1.1), ylabel="[-]", title=f"road scale {scale} (μ = {mu:.2f}): {axle} axle locks first")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=7, loc="upper left")
axes[-1].set_xlabel("time [s]")
fig2.tight_layout()
fig2.savefig(os.path.join(OUT, "lock_order.png"), dpi=90)

# ---- agreement
# the corridor: both states pass, the front above the rear over 0.15..0.8 g, below the §3.1.1 line
for name, chk in checks.items():
    assert chk.passed, (name, chk)
    assert margins[name][0] > 0 and margins[name][1] > 0, (name, margins[name])
# the numbers the text quotes: the margins, the critical deceleration, the class payload, the road loads
assert 0.35 < margins["unladen"][2] < 0.45  # the narrowest point: at the knee
assert round(margins["unladen"][1], 3) == 0.011 and round(margins["laden"][0], 3) == 0.013, margins
assert round(float(br.critical_decelerations(states["unladen"], brakes)[-1]), 2) == 1.24
payload = br.CLASS_LOADS["compact hatchback"].payload
assert payload.mass == 400.0 and payload.position == 0.84
from vdlab.analysis import performance  # noqa: E402 - the road loads the theory leaves out
road_load = [float(performance.driving_resistance(car, v)) / (geo.weight) for v in (100 / 3.6, 0.0)]
assert round(road_load[0], 2) == 0.04 and abs(road_load[1] - 0.01) < 0.002, road_load
# loading moves the mass centre back: the laden rear needs less friction than the unladen at every z
assert np.all(uses["laden"].rear < uses["unladen"].rear)
for scale, mu, theory, lock, axle, z_sim, res in rows:
    # the order: the theory's axle locks first in the model, both of its wheels before either of the other axle
    assert theory.first.axle == "front" and axle == theory.first.axle, (scale, axle)
    assert max(lock["fl"], lock["fr"]) < min(lock["rl"], lock["rr"]), lock
    # the deceleration at the first lock within 0.05 g (road loads up to 0.04 g, lagging load transfer)
    assert abs(z_sim - theory.first.deceleration) < 0.05, (scale, z_sim, theory.first.deceleration)
