r"""Split-μ braking with and without ABS: the yaw moment of the brakes and the heading

**Question.** The compact hatchback brakes at full pedal from 50 km/h with its left wheels on the
tires' own friction (k<sub>H</sub> = 1) and its right wheels on 30 % of it (k<sub>L</sub> = 0.3), the
`split_mu_braking` standard test (ISO 14512; UN R13-H limits). How large is the yaw moment of the
brakes, how far does the car turn with the steering wheel held, and how much must the driver
counter-steer, with ABS and without it? (`compare_controls = "abs"` runs the test both ways; ESC is
switched off here so that the ABS acts alone.)

**Theory.** A braked wheel transmits at most k μ F<sub>z</sub>. With each side carrying half the weight,
the brake forces of the two sides differ by ΔF = (k<sub>H</sub> − k<sub>L</sub>) μ m g/2, which acts at
half the track t:

$$
M_z = \Delta F \, \frac{t}{2}
$$

Locked wheels slide at the tire's sliding friction μ<sub>s</sub> (its F<sub>x</sub>/F<sub>z</sub> at
κ = −1, `vdlab.tires.evaluate`). A free body turns under this moment as ψ = M<sub>z</sub> t²/(2 I<sub>z</sub>);
the tires' cornering forces resist it, fully for free-rolling tires (the linear single-track model with
the moment as an input) and not at all for locked ones, so the simulated heading lies between the two
responses. The ABS holds each wheel near its own peak and, with its yaw-moment build-up delay
(`brakes.abs_yaw_delay_time`), lets the high-μ front wheel's pressure rise slowly, so that the driver has
time to counter-steer.

**The answer.** Without ABS the wheels lock within 0.2 s and the brakes' yaw moment settles near
ΔF t/2 of the sliding friction (8 % below it: as the car yaws the load moves to the low-μ side); with
ABS the moment grows slowly and the heading after 1 s is about half. Overall the driver of the locked
car needs more steering correction, since its sliding front wheels cannot steer it.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab import tires
from vdlab.analysis.tire_theory import vehicle_tire
from vdlab.maneuvers.standard import controls, run
from vdlab.maneuvers.standard.common import frame

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
G = 9.81
T0 = 1.0  # the test's brake time

car = vdlab.load_vehicle("compact_hatchback").with_changes({"brakes.esc_enabled": False})
g = car.data.general

# ---- the test with ABS on and off
result = run("split_mu_braking", car, compare_controls="abs")
print(controls.table(result).to_string(float_format=lambda x: f"{x:.3f}"))
held = {"on": frame(result.runs[0]), "off": frame(result.compared.runs[0])}  # steering wheel held from t0
driven = {"on": frame(result.runs[1]), "off": frame(result.compared.runs[1])}  # the driver keeps the lane


def brake_moment(d):
    """Yaw moment of the longitudinal tire forces, left wheels at y = +t/2."""
    return 0.5 * g.track_front * (d["fx_fr"] - d["fx_fl"]) + 0.5 * g.track_rear * (d["fx_rr"] - d["fx_rl"])


# ---- the yaw moment of the locked brakes by hand
locked = (held["off"]["time"] >= T0 + 0.25) & (held["off"]["time"] <= T0 + 0.45)
speed = float(np.mean(held["off"]["speed"][locked]))
fz = car.derived.static_wheel_loads[0]
mu_s = -float(tires.evaluate(vehicle_tire(car, "fl"), fz, -1.0, 0.0, vx=speed).fx) / fz
by_hand = (1.0 - 0.3) * mu_s * g.mass * G / 2 * 0.5 * (g.track_front + g.track_rear) / 2
simulated = float(np.mean(brake_moment(held["off"])[locked]))
print(f"locked wheels at {speed:.1f} m/s: sliding friction {mu_s:.3f}; yaw moment by hand {by_hand:.0f} N·m, "
      f"simulated {simulated:.0f} N·m ({simulated / by_hand - 1:+.1%})")

# ---- figure
fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
for state, colour in (("on", "C0"), ("off", "C3")):
    d = held[state]
    a1.plot(d["time"], brake_moment(d) / 1e3, colour, label=f"ABS {state}")
    a2.plot(d["time"], np.degrees(d["yaw"] - np.interp(T0, d["time"], d["yaw"])), colour, label=f"ABS {state}")
    a3.plot(driven[state]["time"], np.degrees(driven[state]["steering_wheel_angle"]), colour, label=f"ABS {state}")
a1.axhline(by_hand / 1e3, color="k", ls="--", lw=1, label="ΔF·t/2 at the sliding friction")
a1.set(ylabel="brakes' yaw moment [kN·m]",
       title=f"{car.name}: split-μ braking from 50 km/h (k_H = 1 left, k_L = 0.3 right)")
a2.set(ylabel="heading change [deg]\n(wheel held)")
a3.set(xlabel="time [s]", ylabel="steering wheel [deg]\n(driver)", xlim=(0.5, 4.5))
for a in (a1, a2, a3):
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "split_mu_controls.png"), dpi=90)

# ---- agreement
m = result.metrics
assert abs(simulated / by_hand - 1) < 0.10  # ΔF t/2, the load moving to the low-μ side: -8 %
assert 0.0 < m["yaw_1s"] < 0.6 * m["yaw_1s_off"]  # with ABS about half the heading at t0 + 1 s
assert m["steering_correction"] < m["steering_correction_off"]  # the locked car needs more correction
assert m["yaw_1s"] > 0 and m["lateral_deviation_1s"] > 0  # towards the high-μ (left) side
