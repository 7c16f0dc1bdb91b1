r"""Performance diagram, top speed and acceleration

**Question.** What are the top speed, the gradeability and the acceleration
of vdlab's default car (`compact_hatchback`) according to the performance
diagram, and does the full vehicle model at full throttle reach the same
numbers?

**Theory** (Wong, *Theory of Ground Vehicles*, 4th ed., §3.1-3.4; Gillespie,
*Fundamentals of Vehicle Dynamics*, ch. 2). In gear k the engine's full-load
torque T(ω<sub>e</sub>) gives the tractive force at the driven wheels, and the
road load on a grade tan θ is

$$
F_t = \frac{T(\omega_e)\,i_k i_0\,\eta_k}{r},\quad \omega_e = \frac{v\,i_k i_0}{r},\qquad
R = m g\,(f\cos\theta + \sin\theta) + \tfrac12\rho C_x A_f v^2 ,
$$

with r the driven wheels' loaded radius. The *top speed* is the highest speed
where a gear's F<sub>t</sub> meets the level-road R
(`analysis.performance.max_speed`); the *maximum gradient* of a gear is the
steepest θ its F<sub>t</sub> can hold, capped by the driven axle's adhesion
(`max_gradient`); and the *acceleration* in gear k at speed v is

$$
a = \frac{F_t - R}{\delta_k\,m},\qquad
\delta_k = 1 + \frac{\sum I_w + (I_e + I_{gb})\,(i_k i_0)^2\,\eta_k}{m r^2},
$$

δ<sub>k</sub> the mass factor of the rotating parts.

**Simulation.** (1) Full throttle in 6th gear (the top-speed gear) from
200 km/h for 100 s: the speed settles on the model's top speed (the run is
three times longer than the approach's time constant m δ / (dR/dv − dF<sub>t</sub>/dv) ≈ 30 s).
(2) Full throttle in 3rd gear from 70 km/h: the acceleration as the car passes
80 km/h. The diagram's gradeability is printed; the standard test
`gradeability` (`vdlab run gradeability`) simulates starts on rising grades of
the road map, and the theory's performance page explains, term by term, why
the front-driven car holds less than the diagram's adhesion limit (its front
wheels spin at the launch as the load moves back).

**Same quantities.** The diagram and the model use the same full-load curve (the
table's monotone cubic interpolant) and the same radius, the driven tires'
effective rolling radius R<sub>e</sub> (the model's wheels roll on it and its torque
balance has it as the lever arm). What is left is the drive slip of the tires
(the engine turns a little faster than v i / R<sub>e</sub>) and the body's pitch under
acceleration: a few tenths of a per cent.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab.analysis import performance as pf
from vdlab.maneuvers import OpenLoop
from vdlab.plots.diagrams import performance_diagram

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
KMH = 3.6
GEAR_A, V_A = 3, 80 / KMH  # acceleration check: 3rd gear at 80 km/h

car = vdlab.load_vehicle("compact_hatchback")
d = car.data
m = d.general.mass
tr = d.transmission

# ---- theory
top = pf.max_speed(car)
grades = pf.max_gradient(car)
delta = pf.rotating_mass_factor(car, GEAR_A)
a_theory = float((pf.tractive_force(car, GEAR_A, V_A) - pf.driving_resistance(car, V_A)) / (delta * m))


# ---- simulation (1): top speed
run_top = OpenLoop(throttle=1.0, gear=top.gear, duration=100.0, initial_speed=200 / KMH, initial_gear=top.gear,
                   name="full_throttle_top_gear")
res_top = vdlab.simulate(car, run_top, output_rate=10.0)
v_top = res_top["speed"].to_numpy()
top_sim = float(v_top[-1])
settled = abs(float(v_top[-1] - v_top[-101]))  # change over the last 10 s
# ---- simulation (2): acceleration in 3rd gear through 80 km/h
run_acc = OpenLoop(throttle=1.0, gear=GEAR_A, duration=3.0, initial_speed=70 / KMH, initial_gear=GEAR_A,
                   name="full_throttle_3rd")
res_acc = vdlab.simulate(car, run_acc, output_rate=200.0)
v_acc, ax_acc = res_acc["speed"].to_numpy(), res_acc["ax"].to_numpy()
a_sim = float(np.interp(V_A, v_acc, ax_acc))

print(f"top speed, diagram: {top.speed * KMH:.1f} km/h in gear {top.gear} "
      f"(engine {top.engine_speed * 30 / np.pi:.0f} rpm, limited by the {top.limited_by})")
print(f"wheel radius R_e = {pf.wheel_radius(car):.4f} m (effective rolling radius at the static load)")
print(f"top speed, simulation (100 s at full throttle in gear {top.gear}): {top_sim * KMH:.1f} km/h "
      f"({100 * (top_sim / top.speed - 1):+.2f} %; still changing by {settled * KMH:.2f} km/h in the last 10 s)")
print(f"\nacceleration in gear {GEAR_A} at {V_A * KMH:.0f} km/h: mass factor {delta:.4f}")
print(f"  diagram (Ft - R)/(delta m)       {a_theory:.3f} m/s²")
print(f"  simulation                       {a_sim:.3f} m/s² ({100 * (a_sim / a_theory - 1):+.2f} %)")
print("\nmaximum gradient per gear (diagram):")
for gl in grades:
    print(f"  gear {gl.gear}: tan θ = {gl.grade:.3f} ({gl.limited_by} limit; engine {gl.engine_grade:.3f} at "
          f"{gl.speed * KMH:.0f} km/h, adhesion {gl.adhesion_grade:.3f})")

# ---- figures
fig = performance_diagram(car)
ax0 = fig.axes[0]
ax0.plot([top_sim * KMH], [float(pf.driving_resistance(car, top_sim)) / 1e3], "r*", ms=12,
         label="top speed, simulation")
ax0.legend(fontsize=7)
fig.savefig(os.path.join(OUT, "performance_diagram.png"), dpi=90)

fig2, (b1, b2) = plt.subplots(1, 2, figsize=(11, 4))
b1.plot(res_top.time, v_top * KMH)
b1.axhline(top.speed * KMH, color="k", ls="--", lw=0.8, label=f"diagram {top.speed * KMH:.1f} km/h")
b1.set(xlabel="time [s]", ylabel="speed [km/h]", title=f"Full throttle in gear {top.gear}")
b1.legend(fontsize=8)
vs = np.linspace(v_acc.min(), v_acc.max(), 50)
b2.plot(v_acc * KMH, ax_acc, label="simulation")
b2.plot(vs * KMH, (pf.tractive_force(car, GEAR_A, vs) - pf.driving_resistance(car, vs)) / (delta * m), "k--",
        label="(Ft - R)/(δ m)")
b2.set(xlabel="speed [km/h]", ylabel="a_x [m/s²]", title=f"Full throttle in gear {GEAR_A}")
b2.legend(fontsize=8)
for b in (b1, b2):
    b.grid(True, alpha=0.3)
fig2.tight_layout()
fig2.savefig(os.path.join(OUT, "full_throttle_runs.png"), dpi=90)

# ---- agreement
assert res_top.stop_reason == "end" and res_acc.stop_reason == "end"
assert settled * KMH < 0.1  # the top-speed run has settled
# 1 % (asked): top speed; the drive slip moves the engine along its falling curve (-0.3 %)
assert abs(top_sim / top.speed - 1) < 0.01
# 2 %: acceleration; the driving slip and the pitch of the body under acceleration (a few tenths of a %)
assert abs(a_sim / a_theory - 1) < 0.02
