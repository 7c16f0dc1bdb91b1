r"""Understeer, contribution by contribution

**Question.** The plain bicycle model gives the compact hatchback an
understeer gradient of less than 0.9 deg/g; the ISO 4138 constant-radius
test on the full model measures about 2.1 deg/g on a 100 m circle. Where does the difference
come from, term by term?

**Theory.** The linear bicycle model (Gillespie, *Fundamentals of Vehicle
Dynamics*, ch. 6) has one cornering stiffness per axle:

$$
\delta - \frac{L}{R} = U\,a_y,\qquad U = \frac{m}{L}\Big(\frac{l_2}{C_f} - \frac{l_1}{C_r}\Big)
$$

(the axle's C<sub>α</sub> at zero camber, from the vehicle's own tire at the
static load). The full model has effects this formula leaves out;
`vdlab.analysis.understeer.understeer_breakdown` switches them on one after
the other and reports each one's change of U (Gillespie ch. 6; Milliken &
Milliken, *Race Car Vehicle Dynamics*, ch. 5, 7, 16–18; Pacejka, *Tire and
Vehicle Dynamics*, ch. 1 and 3; the theory page
[Lateral dynamics](../theory/lateral.md) explains each term): the tires at
their *static camber*, the *aligning moment* of the front and rear tires in
the yaw balance (pneumatic trail), *roll camber* (the wheel leans with the
body: camber thrust out of the turn), the *load transfer* through the tire's
load sensitivity, the tires' vertical *compliance* in series with the
springs in roll, the suspension's kinematics and compliance (its *camber
curve* and *roll steer* against wheel travel, and the *force compliance*:
the wheels steered and leaned by their bushings under the tire forces), the
outer wheels' larger *rolling resistance* with open
differentials, and the front tires' *tractive force* turned by the steer
angle. At a lateral acceleration a<sub>y</sub> > 0 the breakdown takes the
tangent of the steady turn with the tires' own forces (degressive in slip
and load), so the gradient grows with a<sub>y</sub>.

**Simulation.** The standard test `constant_radius` (ISO 4138 method 1) on
a 100 m circle: steady states at a<sub>y</sub> = 0.5, 1.0, 1.5 m/s² (the held
steering angle iterated until the path radius is 100 m, the accelerator
trimmed for constant speed), the gradient by a linear fit of
δ<sub>H</sub>/i<sub>s</sub> − L/R against a<sub>y</sub>. The theory is evaluated at the
middle of the fit, a<sub>y</sub> = 1 m/s², and the speed there, √(a<sub>y</sub> R) = 10 m/s.

**The answer.** The compliance steer is the largest term after the tires
themselves (+0.85 deg/g at a<sub>y</sub> = 1 m/s²): the strut's bushings and
the steering let the front wheels steer out of the turn under their side
force (0.11 deg/kN). Roll steer adds 0.16, the aligning moments 0.13, roll
camber 0.09; the strut's camber curve, which leans the wheels back against
the body's roll, takes 0.14 back.

**Why they are not identical.** The measured gradient is the secant of
three steady states, the theory the tangent at their middle (the gradient
grows by about 0.04 deg/g per m/s² here: the load transfer and the tires'
compliance, which the degressive tire makes grow with a<sub>y</sub>, add
0.09, and the camber curve takes 0.06 back; the secant and the tangent of a
smooth curve differ in second order). The model has effects no term holds:
the Ackermann toe of the steering linkage with load-sensitive tires,
roll-centre migration with the body's heave, and the speed of each steady
state differs (rolling resistance with speed). The validation of the
manual (`tests/validation/test_cornering.py`) bounds the difference by 5 %;
here it is asserted within 5 % as well. (The theory page's table is at
60 km/h, where the rolling-resistance term is a little larger: 2.06 deg/g in
total, as here at 36 km/h to the second decimal.)
"""

import math
import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab.analysis import lateral, understeer
from vdlab.maneuvers.standard import run as run_standard
from vdlab.params.derived import G

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
DEG_G = 180 / math.pi * G  # rad/(m/s²) -> deg/g
RADIUS = 100.0
AY_MID = 1.0  # m/s², the middle of the fit (0.5 ... 1.5 m/s²)

car = vdlab.load_vehicle("compact_hatchback")
speed = math.sqrt(AY_MID * RADIUS)

# ---- theory: the plain bicycle model, then term by term (linear, a_y -> 0), then at the fit's middle
plain = lateral.understeer_gradient(lateral.bicycle_model(car, terms=("cornering",)))
linear = understeer.understeer_breakdown(car, understeer.TERMS, speed=speed)
at_mid = understeer.understeer_breakdown(car, understeer.TERMS, speed=speed, lateral_acceleration=AY_MID)
print(f"vehicle {car.name}: plain bicycle model U = {plain * DEG_G:.3f} deg/g "
      f"(m/L (l2/Cf - l1/Cr), C at zero camber)")
print(f"\n{'term':20s}{'a_y -> 0':>12s}{f'a_y = {AY_MID:g}':>12s}   [deg/g]")
for term in understeer.TERMS:
    print(f"{term:20s}{linear.contributions[term] * DEG_G:+12.3f}{at_mid.contributions[term] * DEG_G:+12.3f}")
print(f"{'total':20s}{linear.gradient * DEG_G:12.3f}{at_mid.gradient * DEG_G:12.3f}")
print(f"roll gradient {linear.roll_gradient * DEG_G:.2f} deg/g; load moved to the outer wheel per m/s^2: front "
      f"{linear.load_transfer_front:.0f} N, rear {linear.load_transfer_rear:.0f} N")

# ---- simulation: ISO 4138 constant radius, three steady states
test = run_standard("constant_radius", car, radius=f"{RADIUS} m", ay_step="0.5 m/s^2", ay_max="1.5 m/s^2",
                    ay_fit_max="1.6 m/s^2")
u_sim = test.metrics["understeer_gradient"]
trials = test.metrics["trials"]
ay = np.array([r["ay"] for r in trials])
i_s, L = car.data.steering.ratio, car.data.general.wheelbase
excess = np.array([r["steering_wheel_angle"] / i_s - L * r["yaw_rate"] / r["speed"] for r in trials])
print(f"\nconstant_radius R = {RADIUS:.0f} m: steady states at a_y = " + ", ".join(f"{a:.2f}" for a in ay)
      + " m/s^2, speeds " + ", ".join(f"{r['speed'] * 3.6:.1f}" for r in trials) + " km/h")
print(f"measured understeer gradient {u_sim * DEG_G:.3f} deg/g; theory at a_y = {AY_MID:g} m/s^2 "
      f"{at_mid.gradient * DEG_G:.3f} deg/g ({100 * (u_sim / at_mid.gradient - 1):+.1f} %); linear theory "
      f"{linear.gradient * DEG_G:.3f}; plain bicycle model {plain * DEG_G:.3f} "
      f"({100 * (u_sim / plain - 1):+.0f} % more in the model)")

# ---- figures: the bars of the breakdown, and the steer excess against a_y
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
names = list(understeer.TERMS)
vals = [at_mid.contributions[t] * DEG_G for t in names]
base = np.concatenate(([0.0], np.cumsum(vals)[:-1]))
a1.bar(names + ["total"], vals + [at_mid.gradient * DEG_G], bottom=list(base) + [0.0],
       color=["C0"] + ["C2" if v > 0 else "C3" for v in vals[1:]] + ["0.4"])
a1.axhline(u_sim * DEG_G, color="k", ls="--", lw=1, label=f"constant_radius: {u_sim * DEG_G:.2f} deg/g")
a1.set(ylabel="understeer gradient [deg/g]", title=f"Breakdown at a_y = {AY_MID:g} m/s², {speed * 3.6:.0f} km/h")
a1.tick_params(axis="x", rotation=60, labelsize=8)
a1.set_ylim(0.0, 2.4)
a1.legend(fontsize=8)
aa = np.linspace(0.0, 1.6, 20)
a2.plot(ay, np.degrees(excess), "ko", label="constant_radius steady states")
a2.plot(aa, np.degrees(np.polyval(np.polyfit(ay, excess, 1), aa)), "k-", lw=0.8, label="ISO 4138 linear fit")
a2.plot(aa, np.degrees(plain * aa), "C0--", label="plain bicycle model")
a2.plot(aa, np.degrees(excess[1] + at_mid.gradient * (aa - ay[1])), "C1:", label="theory's tangent at 1 m/s²")
a2.set(xlabel="a_y [m/s²]", ylabel="δ_H/i_s − L/R [deg]", title="Steer beyond the Ackermann angle")
a2.legend(fontsize=8)
for a in (a1, a2):
    a.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "understeer_breakdown.png"), dpi=90)
fig.savefig(os.path.join(OUT, "understeer_breakdown.svg"))

# ---- agreement
# the contributions add up to the total, and the first one is the plain bicycle model
for b in (linear, at_mid):
    assert abs(sum(b.contributions.values()) - b.gradient) < 1e-12
    assert abs(b.contributions["cornering"] - plain) < 0.02 * plain
assert plain * DEG_G < 0.9 and round(u_sim * DEG_G, 1) == 2.1  # the question's numbers
# the answer: the compliance steer first (0.85), then roll steer, aligning, roll camber; the camber curve back
c = {t: v * DEG_G for t, v in at_mid.contributions.items()}
assert round(c["force_compliance"], 2) == 0.85 and round(c["roll_steer"], 2) == 0.16
assert round(c["aligning"], 2) == 0.13 and round(c["roll_camber"], 2) == 0.09 and round(c["camber_gain"], 2) == -0.14
assert max(c, key=lambda t: c[t] if t != "cornering" else 0.0) == "force_compliance"
growth = (at_mid.gradient - linear.gradient) * DEG_G / AY_MID
assert 0.02 < growth < 0.06  # "about 0.04 deg/g per m/s²"
grown = {t: c[t] - linear.contributions[t] * DEG_G for t in c}
assert round(grown["load_transfer"] + grown["compliance"], 2) == 0.09 and round(grown["camber_gain"], 2) == -0.06
assert round(linear.gradient * DEG_G, 2) == 2.06 and round(
    understeer.understeer_breakdown(car, understeer.TERMS, speed=60 / 3.6).gradient * DEG_G, 2) == 2.06
assert len(trials) == 3 and np.all(np.abs(ay - [0.5, 1.0, 1.5]) < 0.1), ay
# the test against the theory at the fit's middle: 5 % (the validation's bound; the text's reasons)
assert abs(u_sim / at_mid.gradient - 1) < 0.05, (u_sim * DEG_G, at_mid.gradient * DEG_G)
# the gradient grows with a_y, and the model understeers more than the plain bicycle model
assert at_mid.gradient > linear.gradient > plain > 0 and u_sim > 1.3 * plain
