r"""Braking distribution with a proportioning valve

**Question.** A car has a proportioning valve that starts to act at 0.4 g
(point A, the *knee* of the installed line) and whose installed line meets
the ideal braking curve again at 1.2 g (point B). Where are A and B in the
braking distribution diagram (front brake force F<sub>bf</sub>, rear
F<sub>br</sub>), which axle locks first below and above B, and does the
vehicle model lock the axle the theory predicts?

**Theory** (Wong, *Theory of Ground Vehicles*, 4th ed., §3.7; Limpert,
*Brake Design and Safety*, ch. 7). Braking at z = a/g with both axles at the
same adhesion (the *ideal* distribution), with weight P, CG to front/rear axle
l<sub>1</sub>, l<sub>2</sub>, wheelbase L and CG height h:

$$
F_{bf} = P\frac{l_2}{L}z + P\frac{h}{L}z^2,\qquad
F_{br} = P\frac{l_1}{L}z - P\frac{h}{L}z^2 .
$$

Below the knee the rear and front line pressures are equal, so the installed
line is straight, F<sub>br</sub>/F<sub>bf</sub> = T<sub>rear</sub>/T<sub>front</sub>
(torques at full pedal over the rolling radius); above it the valve lets the
rear pressure grow only with the slope s of the front one, so the line bends.
A is the ideal point at 0.4 g, B the ideal point at 1.2 g; the line A-B fixes
the valve slope. The ideal curve is concave, so the straight line from the
origin to A lies *below* it, and so does the flatter line from A to B: the
installed line touches the ideal curve at A and B only, and everywhere else
below 1.2 g the rear axle gets less than its ideal share, so on any road with μ < 1.2 the **front axle
locks first** (the car stays stable, it only loses steering). Beyond B the
installed line passes *above* the ideal curve: on μ > 1.2 the **rear axle
locks first** (unstable). The *adhesion utilisation* f = F<sub>b</sub>/F<sub>z</sub>
of each axle shows the same: below 1.2 g the front uses more friction than the
deceleration (f<sub>front</sub> > z > f<sub>rear</sub>), above 1.2 g the rear does.

**The course's numbers** are A = (3948.0 N, 1779.9 N) and
B = (14789.5 N, 2497.8 N). On the ideal curve F<sub>bf</sub> + F<sub>br</sub> = zP,
so A implies P = 5727.9/0.4 = 14319.75 N and B implies P = 17287.3/1.2 = 14406 N:
the four figures are not consistent. The vehicle file
`docs/examples/data/course_valve_car.toml` honours P = 14406 N and both front
forces (as `vdlab.analysis.braking` does): l<sub>2</sub>/L = 0.599938 and
h/L = 0.212983 (wheelbase 2.636 m), the valve knee at a quarter of full
pedal and the valve slope of the chord A-B. It reproduces three of the four
figures; A's rear force is then 0.4 P − 3948.0 = 1814.4 N, 34.5 N (1.9 %) above
the course's 1779.9 N.

**Simulation.** Straight braking from 130 km/h, ABS off, clutch open, the
pedal ramped slowly to full, on a road whose friction scale puts the front
tires' peak friction at about 1.15, just below B. The theory says the front
axle locks first; the wheel speeds say which axle did.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab import tires
from vdlab.analysis import braking as br
from vdlab.maneuvers import OpenLoop, Ramp
from vdlab.model.brakes import DISTRIBUTION_CODES, brake_torques
from vdlab.params.derived import G
from vdlab.plots.diagrams import braking_distribution_diagram

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
# the script's folder; its notebook has no __file__ and runs in its own folder, where data/ goes beside it
HERE = os.path.dirname(os.path.abspath(__file__)) if "__file__" in globals() else os.getcwd()
COURSE_A, COURSE_B = (3948.0, 1779.9), (14789.5, 2497.8)  # N, the course's points at 0.4 g and 1.2 g
Z_A, Z_B = 0.4, 1.2

car = vdlab.load_vehicle(os.path.join(HERE, "data", "course_valve_car.toml"))
geo = br.BrakingGeometry.from_vehicle(car)
brakes = br.installed_brakes(car)
P = geo.weight

# ---- the inconsistency of the course's figures: the weight each point implies
p_from_a, p_from_b = sum(COURSE_A) / Z_A, sum(COURSE_B) / Z_B
print(f"weight implied by the course's A: {p_from_a:.2f} N, by its B: {p_from_b:.2f} N "
      f"(differ by {p_from_b - p_from_a:.2f} N, {100 * (p_from_b / p_from_a - 1):.2f} %)")
print(f"vehicle file: P = {P:.2f} N, l1 = {geo.cg_to_front_axle} m, l2 = {geo.cg_to_rear_axle} m, "
      f"h = {geo.cg_height} m, L = {geo.wheelbase:.3f} m")

# ---- A and B analytically: ideal curve at 0.4 g and 1.2 g
ideal_a = [float(x) for x in br.ideal_brake_forces(geo, Z_A)]
ideal_b = [float(x) for x in br.ideal_brake_forces(geo, Z_B)]
# ---- A and B from the vehicle's installed brakes: the knee, and where the installed line meets the ideal curve
knee = [float(x) for x in brakes.forces(brakes.valve_knee)]
z_meet = br.critical_decelerations(geo, brakes)
p_b = float(brakes.pedal_for(z_meet[-1] * P))
meet = [float(x) for x in brakes.forces(p_b)]
# ---- the same from the compiled brake kernel: torque capacities per wheel at those pedals, over the effective
# rolling radius (the lever arm of the tire force in the model's wheel balance)
b = car.data.brakes
radius = {"fl": car.derived.effective_radius_front, "rl": car.derived.effective_radius_rear}


def kernel_forces(pedal):
    out = np.zeros(4)
    brake_torques(pedal, np.ones(4), b.max_torque_front, b.max_torque_rear,
                  float(DISTRIBUTION_CODES[b.distribution]), b.valve_knee, b.valve_slope, out)
    return (out[0] + out[1]) / radius["fl"], (out[2] + out[3]) / radius["rl"]


kern_a, kern_b = kernel_forces(brakes.valve_knee), kernel_forces(p_b)

print(f"\n{'':28s}{'A front':>10s}{'A rear':>10s}{'B front':>10s}{'B rear':>10s}   [N]")
for label, a, bb in (("course", COURSE_A, COURSE_B), ("ideal curve (theory)", ideal_a, ideal_b),
                     ("installed line (analysis)", knee, meet), ("brake kernel (model)", kern_a, kern_b)):
    print(f"{label:28s}{a[0]:10.1f}{a[1]:10.1f}{bb[0]:10.1f}{bb[1]:10.1f}")
print(f"knee at z = {(knee[0] + knee[1]) / P:.4f} g (pedal {brakes.valve_knee}); installed line meets the ideal "
      f"curve at z = {z_meet[-1]:.4f} g (pedal {p_b:.4f})")
print(f"valve slope {brakes.valve_slope}; A's rear force differs from the course's by {knee[1] - COURSE_A[1]:+.1f} N "
      f"({100 * (knee[1] / COURSE_A[1] - 1):+.2f} %)")

# ---- lock order and adhesion utilisation
print("\nfriction   first to lock  at z [g]   efficiency z/mu")
for mu in (0.5, 0.8, 1.0, 1.15, 1.19, 1.21, 1.25):
    o = br.lock_order(geo, brakes, mu)
    print(f"{mu:8.2f}   {o.first.axle:13s}  {o.first.deceleration:8.3f}   {o.efficiency:.3f}")
zs = np.array([0.2, 0.4, 0.8, 1.0, 1.2, 1.25])
use = br.adhesion_utilisation(geo, brakes, zs)
print("\nz [g]   f front   f rear   (adhesion utilisation Fb/Fz)")
for z, f, r in zip(zs, use.front, use.rear):
    print(f"{z:5.2f}   {f:7.3f}   {r:6.3f}")

# ---- the diagram, with A and B marked
fig = braking_distribution_diagram(geo, brakes, title="Braking distribution: course valve car",
                                   max_deceleration=1.3, frictions=(0.4, 0.8, 1.2))
ax = fig.axes[0]
ax.plot([ideal_a[0] / 1e3], [ideal_a[1] / 1e3], "C1D", ms=8, label="A (knee, 0.4 g)")
ax.plot([ideal_b[0] / 1e3], [ideal_b[1] / 1e3], "C4D", ms=8, label="B (meets ideal, 1.2 g)")
ax.plot([COURSE_A[0] / 1e3, COURSE_B[0] / 1e3], [COURSE_A[1] / 1e3, COURSE_B[1] / 1e3], "kx", label="course's A, B")
ax.annotate("A", (ideal_a[0] / 1e3, ideal_a[1] / 1e3), xytext=(-14, 6), textcoords="offset points")
ax.annotate("B", (ideal_b[0] / 1e3, ideal_b[1] / 1e3), xytext=(-4, 10), textcoords="offset points")
ax.legend(fontsize=7, loc="upper right")
fig.savefig(os.path.join(OUT, "braking_distribution.png"), dpi=90)

# ---- simulation: straight braking just below B, ABS off, which axle locks first?
MU_SCALE = 1.135  # road friction scale: the tire's own peak friction ~1.01 at the front load -> ~1.15
fz_front = float(br.dynamic_axle_loads(geo, 1.15)[0]) / 2
fz_rear = float(br.dynamic_axle_loads(geo, 1.15)[1]) / 2
tire = tires.pacejka89()  # the file's tires: Pacejka '89 with the 1987 coefficients
kappa = np.linspace(-1.0, 0.0, 2001)
mu_front = MU_SCALE * -np.asarray(tires.evaluate(tire, fz=fz_front, kappa=kappa, alpha=0.0).fx).min() / fz_front
mu_rear = MU_SCALE * -np.asarray(tires.evaluate(tire, fz=fz_rear, kappa=kappa, alpha=0.0).fx).min() / fz_rear
predicted = br.lock_order(geo, brakes, mu_front)

no_abs = car.with_changes({"brakes.abs_enabled": False})
run = OpenLoop(brake=Ramp(start=0.2, to_value=1.0, end=3.2), clutch=1.0, gear=0, road_friction=MU_SCALE,
               duration=3.5, initial_speed=130 / 3.6, initial_gear=0, name="straight_braking_no_abs")
res = vdlab.simulate(no_abs, run, dt=1e-3, output_rate=1000.0, stop_on_standstill=True)
t = res.time
lock = {}
for w in ("fl", "fr", "rl", "rr"):
    slip = -res["slip_ratio_" + w].to_numpy()  # braking slip; a locking wheel runs to 1
    lock[w] = float(t[np.argmax(slip > 0.5)]) if slip.max() > 0.5 else float("inf")
first = min(lock, key=lock.get)
first_axle = "front" if first in ("fl", "fr") else "rear"
z_sim = float(-res["ax"].min() / G)  # the front axle's lock ends the rise of the deceleration
print(f"\nsimulation on friction scale {MU_SCALE}: peak friction {mu_front:.3f} front, {mu_rear:.3f} rear "
      f"(tire peak at the dynamic loads of 1.15 g)")
print(f"theory at mu = {mu_front:.3f}: {predicted.first.axle} locks first at z = {predicted.first.deceleration:.3f} g")
print("wheel lock times (braking slip > 0.5): " + ", ".join(
    f"{w.upper()} {v:.3f} s" if np.isfinite(v) else f"{w.upper()} none" for w, v in lock.items()))
print(f"first to lock: {first.upper()} ({first_axle} axle); peak deceleration {z_sim:.3f} g "
      f"(theory {predicted.first.deceleration:.3f} g)")

fig2, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
v = res["speed"].to_numpy()
for w in ("fl", "rl"):
    a1.plot(t, res["wheel_speed_" + w] * radius[w] * 3.6, label=f"wheel {w.upper()} x effective radius")
a1.plot(t, v * 3.6, "k--", lw=0.8, label="vehicle speed")
a1.set(ylabel="speed [km/h]", title=f"Straight braking, ABS off, road friction scale {MU_SCALE}")
a1.legend(fontsize=8)
a2.plot(t, -res["ax"] / G, label="deceleration z [g]")
a2.plot(t, res["brake_pedal"], label="brake pedal")
a2.axhline(Z_B, color="C4", lw=0.8, ls=":", label="B: 1.2 g")
a2.set(xlabel="time [s]", ylabel="[-]")
a2.legend(fontsize=8)
for a in (a1, a2):
    a.grid(True, alpha=0.3)
fig2.tight_layout()
fig2.savefig(os.path.join(OUT, "lock_order_simulation.png"), dpi=90)

# ---- agreement
# the file honours P = 14406 N and both front forces: A front, B front and B rear reproduce the course to
# 0.1 N (the course's own rounding), analytically and from the compiled brake kernel alike
for got in (ideal_a[0], knee[0], kern_a[0]):
    assert abs(got - COURSE_A[0]) < 0.1
for got_f, got_r in (ideal_b, meet, kern_b):
    assert abs(got_f - COURSE_B[0]) < 0.1 and abs(got_r - COURSE_B[1]) < 0.15
assert abs(z_meet[-1] - Z_B) < 1e-4 and abs((knee[0] + knee[1]) / P - Z_A) < 1e-6
# the stated inconsistency: A's rear is 0.4 P - 3948.0 N, 34.5 N above the course's (P from B)
assert abs(knee[1] - (Z_A * p_from_b - COURSE_A[0])) < 0.1 and abs(p_from_b - p_from_a - (17287.3 / 1.2 - 5727.9 / 0.4)) < 1e-9
# theory: the front locks first below B, the rear above it; front over-utilised below B
assert br.lock_order(geo, brakes, 1.15).first.axle == "front"
assert br.lock_order(geo, brakes, 1.25).first.axle == "rear"
between = (zs < Z_B) & (np.abs(zs - Z_A) > 1e-9)  # off the two points where the line touches the ideal curve
assert np.all(use.front[between] > zs[between]) and np.all(use.rear[between] < zs[between])
assert use.rear[-1] > zs[-1] > use.front[-1]  # above B the rear is over-utilised
# simulation: the predicted axle (front) locks first, and both front wheels lock before either rear one
assert predicted.first.axle == "front" and first_axle == "front"
assert max(lock["fl"], lock["fr"]) < min(lock["rl"], lock["rr"])
# the deceleration reached when the front locks, within 0.05 g of the theory's: the theory neglects the road
# loads (drag ~0.02 g at 100 km/h, rolling resistance 0.01 g) and takes the load transfer as static
assert abs(z_sim - predicted.first.deceleration) < 0.05
