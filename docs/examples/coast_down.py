r"""Coast-down from 90 to 70 km/h.

**Question.** How long does vdlab's default car (`compact_hatchback`) need to
slow from 90 km/h to 70 km/h on a level road when it rolls freely: no brake,
no gear engaged, clutch open?

**Theory.** With the engine disconnected, only the road loads decelerate the
car: the aerodynamic drag ½ρC<sub>x</sub>A<sub>f</sub>v² and the rolling
resistance f m g with f = f<sub>0</sub> + f<sub>v</sub>v² (the course's
resistance model; Wong, *Theory of Ground Vehicles*, 4th ed., §1.2 and §3.1).
The wheels (and the half-shafts of the driven axle, which still turn with
them) must be slowed too, so the inertia of the motion is the *equivalent
mass* m<sub>eq</sub> = m + ΣI<sub>w</sub>/r² (Wong §3.4, the mass factor
δ = m<sub>eq</sub>/m with the engine side left out because the clutch is open;
Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 2):

$$
m_{eq}\,\frac{dv}{dt} = -\Big(\tfrac12\rho C_x A_f v^2 + (f_0 + f_v v^2)\,m g\Big)
\quad\Longrightarrow\quad
t_{90\to70} = \int_{70\ \mathrm{km/h}}^{90\ \mathrm{km/h}}
\frac{m_{eq}\,dv}{\tfrac12\rho C_x A_f v^2 + (f_0 + f_v v^2)\,m g}
$$

The integral is evaluated by quadrature (`scipy.integrate.quad`).

**Simulation.** The full vehicle model starts in its static equilibrium at
90 km/h in neutral with the clutch pedal pressed; the time at which the speed
crosses 70 km/h is interpolated between output samples (1 kHz).

The course reports 19.9 s analytically and 19.8 s simulated for its test car;
here the two must agree within 0.1 s (0.5 %), the course's own difference.

**Where this departs from the course's formula.** The course writes the
equation of motion with the vehicle mass m alone, m dv/dt = −(F<sub>a</sub> + F<sub>r</sub>).
Here the rotating wheels are part of the inertia (m<sub>eq</sub> = δ m); the
output prints the integral both ways: with m alone the car seems to slow a
little sooner (21.29 s against 21.88 s here: the wheels are 2.7 % of m<sub>eq</sub>),
and only the m<sub>eq</sub> integral agrees with the full model, whose wheels
really spin.

**Why they are not identical.** The model is richer than the integral in three
small ways: (1) each wheel spins at v/R<sub>e</sub> with its own *effective
rolling radius* R<sub>e</sub> = R<sub>0</sub> − F<sub>z</sub>/(3k<sub>z</sub>) at its own load, while the
integral reduces all four wheels' inertia with the driven wheels' R<sub>e</sub>
(`performance.wheel_radius`; the lighter rear wheels' R<sub>e</sub> is 0.7 % larger); (2) to push the wheels round, the tires develop a
small braking slip, so each tire's longitudinal force needs a slip that
dissipates a little energy; (3) the wheel loads are not static: the drag acts
above the ground and pitches the body, moving load between the axles (the
rolling resistance depends only on the total load, so this is a second-order
effect). The open clutch leaves no engine drag on the wheels. All these
together stay far below 0.5 %; the output below shows effect (1) alone,
reducing each wheel's inertia at its own R<sub>e</sub>.
"""

import os

import matplotlib.pyplot as plt
import numpy as np
from scipy.integrate import quad

import vdlab
from vdlab.analysis import performance
from vdlab.maneuvers import OpenLoop

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
KMH = 3.6

car = vdlab.load_vehicle("compact_hatchback")
d = car.data
m = d.general.mass
delta = performance.rotating_mass_factor(car, None)  # clutch open: wheels and half-shafts only
m_eq = delta * m
v1, v2 = 90 / KMH, 70 / KMH

# ---- theory: t = ∫ m_eq dv / R(v), R = ½ρCxAf v² + (f0 + fv v²) m g on a level road
t_theory = quad(lambda v: m_eq / float(performance.driving_resistance(car, v)), v2, v1)[0]

# the same integral with the wheel inertia reduced at the tires' effective rolling radius
# R_e = R0 - Fz/(3 kz) (the Pacejka '89 kernel's, at the static wheel loads): part (1) of the residual
fz_static = car.derived.static_wheel_loads  # FL, FR, RL, RR [N]
spin = [d.tire.corner(w).wheel_inertia for w in ("fl", "fr", "rl", "rr")]
spin = [i + (d.transmission.driveshaft_inertia / 2 if w < 2 else 0.0) for w, i in enumerate(spin)]  # front drive
r_e = [d.tire.corner(w).unloaded_radius - fz / (3 * d.tire.corner(w).vertical_stiffness)
       for w, fz in zip(("fl", "fr", "rl", "rr"), fz_static)]
m_eq_re = m + sum(i / r ** 2 for i, r in zip(spin, r_e))
t_theory_re = quad(lambda v: m_eq_re / float(performance.driving_resistance(car, v)), v2, v1)[0]

# the course's formula: the vehicle mass alone (no rotating inertia)
t_theory_m = quad(lambda v: m / float(performance.driving_resistance(car, v)), v2, v1)[0]

# ---- simulation: neutral, clutch open, from 90 km/h
coast = OpenLoop(clutch=1.0, gear=0, duration=t_theory + 2.0, initial_speed=v1, initial_gear=0,
                 name="coast_down")
res = vdlab.simulate(car, coast, dt=1e-3, output_rate=1000.0)
t, v = res["time"].to_numpy(), res["speed"].to_numpy()
t_sim = float(np.interp(-v2, -v, t))  # speed falls monotonically: interpolate the 70 km/h crossing

print(f"vehicle                     {car.name}: m = {m:.0f} kg, Cx = {d.resistances.drag_coefficient}, "
      f"Af = {d.resistances.frontal_area} m^2")
print(f"rolling resistance          f0 = {d.resistances.rolling_resistance_f0}, "
      f"fv = {d.resistances.rolling_resistance_fv:.2e} s^2/m^2")
print(f"equivalent mass             m_eq = {m_eq:.1f} kg (mass factor {delta:.4f})")
print(f"time 90 -> 70 km/h, theory      {t_theory:.2f} s")
print(f"  with the inertia at R_e       {t_theory_re:.2f} s (m_eq = {m_eq_re:.1f} kg, "
      f"R_e = {min(r_e):.4f}..{max(r_e):.4f} m instead of r = {performance.wheel_radius(car):.4f} m)")
print(f"  the course's formula, m alone {t_theory_m:.2f} s ({100 * (t_theory_m / t_theory - 1):+.2f} %: "
      "no wheel inertia)")
print(f"time 90 -> 70 km/h, simulation  {t_sim:.2f} s")
print(f"difference                      {t_sim - t_theory:+.3f} s ({100 * (t_sim - t_theory) / t_theory:+.2f} %)")
print(f"(course, its test car: 19.9 s theory, 19.8 s simulation)")

# theory curve v(t) for the figure: t(v) = ∫_v^v1 m_eq dv / R(v)
vs = np.linspace(v1, v2, 60)
ts = [quad(lambda x: m_eq / float(performance.driving_resistance(car, x)), s, v1)[0] for s in vs]
fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(t, v * KMH, label="simulation (full model)")
ax.plot(ts, vs * KMH, "--", label="theory (quadrature)")
ax.axhline(70, color="0.6", lw=0.8)
ax.axvline(t_sim, color="0.6", lw=0.8)
ax.set_xlabel("time [s]")
ax.set_ylabel("speed [km/h]")
ax.set_title(f"Coast-down 90 -> 70 km/h: theory {t_theory:.2f} s, simulation {t_sim:.2f} s")
ax.grid(True, alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(OUT, "coast_down.png"), dpi=100)

# the course's agreement, 0.1 s (0.5 %): the residual effects above are each ~0.1 %
assert res.stop_reason == "end"
assert abs(t_sim - t_theory) <= 0.1, (t_sim, t_theory)
assert abs(t_sim - t_theory) / t_theory <= 0.005
# each wheel's own R_e changes the integral by well under the tolerance (the wheels are ~0.3 % of m_eq)
assert abs(t_theory_re - t_theory) / t_theory < 0.001
# the course's m-only formula is short by the wheels' share of the inertia, delta - 1
assert abs(t_theory_m / t_theory - 1 / delta) < 1e-9
# the numbers the text above quotes
assert round(t_theory_m, 2) == 21.29 and round(t_theory, 2) == 21.88, (t_theory_m, t_theory)
