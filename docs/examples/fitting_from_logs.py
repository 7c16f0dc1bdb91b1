r"""Road load and understeer fitted to test logs

**Question.** A coast-down and a slow ramp steer were logged on the compact
hatchback. What road load, rolling-resistance coefficient, drag coefficient,
understeer gradient and axle cornering stiffnesses do the logs give, how
sure are they, and do they agree with the car's own data?

The "measurements" are vdlab runs of the car with seeded sensor noise, written
as the CSV files a logger gives (a names row, a units row): so the right answer
is known. With real logs only the files change; the command line does the same:
`vdlab fit coast-down coast.csv --vehicle compact_hatchback -o fitted.toml` and
`vdlab fit handling ramp.csv --ay-min 0.5 --ay-max 2`.

**Coast-down (SAE J2263, ISO 10521).** In neutral, clutch open, the car slows
under its road load alone:

$$
\delta m\,\frac{dv}{dt} = -(F_0 + F_1 v + F_2 v^2) - m g \sin\theta
$$

(δ the clutch-open mass factor of the wheels, Wong, *Theory of Ground
Vehicles*, §3.4). `vdlab.fitting.fit_coast_down` fits the solution v(t) of
this equation to the logged speed by nonlinear least squares and gives 95 %
intervals from the covariance of the fit. vdlab's road load has no F1, so
the car's values are F0 = f0 m g and F2 = f<sub>v</sub> m g + ½ρC<sub>x</sub>A<sub>f</sub>:
a coast-down cannot tell f<sub>v</sub> from the drag, and f<sub>v</sub> is kept from the vehicle file.

**Ramp steer (Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6).** At
60 km/h the steering wheel turns slowly (20 s to about 30°), so each sample
is nearly a steady turn: δ<sub>H</sub>/i<sub>s</sub> − L r/v = K a<sub>y</sub>, and with the sideslip
β the rear axle's slip l<sub>2</sub>r/v − β = A<sub>r</sub> a<sub>y</sub>; then
C<sub>f</sub> = m l<sub>2</sub>/(L A<sub>f</sub>),
C<sub>r</sub> = m l<sub>1</sub>/(L A<sub>r</sub>) with A<sub>f</sub> = K + A<sub>r</sub>
(`vdlab.fitting.fit_handling`). The reference is vdlab's steady-state theory
with every term at the middle of the fitted range (`understeer_breakdown`).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab.analysis.understeer import TERMS, understeer_breakdown
from vdlab.fitting import COAST_DOWN_COLUMNS, HANDLING_COLUMNS, fit_coast_down, fit_handling, read_log
from vdlab.fitting.handling import DEG_PER_G
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Ramp
from vdlab.params.derived import G

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
car = vdlab.load_vehicle("compact_hatchback")
rng = np.random.default_rng(2263)


def write_log(path, columns, units):
    lines = [",".join(columns), ",".join(units[c] for c in columns)]
    lines += [",".join(f"{x:.6g}" for x in row) for row in zip(*columns.values())]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


# ---- the coast-down log: 120 km/h for 40 s, speed in km/h with 0.05 m/s of noise, 10 samples a second
coast = OpenLoop(clutch=1.0, gear=0, duration=40.0, initial_speed=120 / 3.6, initial_gear=0)
res = vdlab.simulate(car, coast, dt=1e-3, output_rate=10.0)
t, v = res["time"].to_numpy(), res["speed"].to_numpy()
write_log(os.path.join(OUT, "coast.csv"), {"time": t, "speed": 3.6 * (v + rng.normal(0.0, 0.05, v.size))},
          {"time": "s", "speed": "km/h"})

# ---- fit the road load
log = read_log(os.path.join(OUT, "coast.csv"), COAST_DOWN_COLUMNS, 10)
fit = fit_coast_down(log, car)
r, m = car.data.resistances, car.data.general.mass
f0_true = r.rolling_resistance_f0 * m * G
f2_true = r.rolling_resistance_fv * m * G + 0.5 * r.air_density * r.drag_coefficient * r.frontal_area
print(f"coast-down {fit.speed_range[1] * 3.6:.0f} -> {fit.speed_range[0] * 3.6:.0f} km/h, {fit.points} samples, "
      f"residual {fit.residual_rms:.3f} m/s")
print(f"F0  = {fit.f0:8.2f} ± {fit.half_width[0]:.2f} N          (vehicle file {f0_true:.2f})")
print(f"F2  = {fit.f2:8.5f} ± {fit.half_width[2]:.5f} N/(m/s)^2 (vehicle file {f2_true:.5f})")
print(f"f0  = {fit.rolling_resistance_f0:8.5f} ± {fit.rolling_resistance_f0_half_width:.5f}     "
      f"(vehicle file {r.rolling_resistance_f0})")
print(f"Cx  = {fit.drag_area / r.frontal_area:8.4f} ± {fit.drag_area_half_width / r.frontal_area:.4f}      "
      f"(vehicle file {r.drag_coefficient}, Af = {r.frontal_area} m^2 kept)")

# ---- the ramp-steer log: 60 km/h, steering-wheel angle and yaw rate in degrees, with noise
v0, i_s, L = 60 / 3.6, car.data.steering.ratio, car.data.general.wheelbase
ramp = OpenLoop(steering_wheel=Ramp(start=1.0, end=21.0, to_value=np.radians(30.0)), throttle=0.14, gear=4,
                initial_gear=4, duration=21.0, initial_speed=v0)
res = vdlab.simulate(car, ramp, dt=1e-3, output_rate=20.0)
noise = {"steering_wheel_angle": np.radians(0.1), "yaw_rate": np.radians(0.1), "ay": 0.05, "speed": 0.05,
         "sideslip": np.radians(0.05)}
cols = {"time": res["time"].to_numpy()}
for name, sigma in noise.items():
    x = res[name].to_numpy() + rng.normal(0.0, sigma, res["time"].size)
    cols[name] = np.degrees(x) if name in ("steering_wheel_angle", "yaw_rate", "sideslip") else x
write_log(os.path.join(OUT, "ramp.csv"), cols, {"time": "s", "steering_wheel_angle": "deg", "yaw_rate": "deg/s",
                                                "ay": "m/s^2", "speed": "m/s", "sideslip": "deg"})

# ---- fit the understeer gradient and the cornering stiffnesses in the linear range
hlog = read_log(os.path.join(OUT, "ramp.csv"), HANDLING_COLUMNS, 10)
h = fit_handling(hlog, car, ay_min=0.5, ay_max=2.0)
theory = understeer_breakdown(car, TERMS, speed=h.speed_mean, lateral_acceleration=1.25)
print(f"ramp steer at {h.speed_mean * 3.6:.1f} km/h, |a_y| {h.ay_range[0]:.2f}-{h.ay_range[1]:.2f} m/s^2, "
      f"{h.points} samples")
print(f"K   = {h.understeer_gradient_deg_per_g:.3f} ± {h.understeer_gradient_half_width * DEG_PER_G:.3f} deg/g "
      f"(theory at 1.25 m/s^2: {theory.gradient * DEG_PER_G:.3f} deg/g)")
print(f"C_f = {h.cornering_stiffness_front:.0f} ± {h.cornering_stiffness_front_half_width:.0f} N/rad, "
      f"C_r = {h.cornering_stiffness_rear:.0f} ± {h.cornering_stiffness_rear_half_width:.0f} N/rad (per axle)")

# ---- figures: the coast-down and its fit, the understeer part of the steer against a_y
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
ax1.plot(log["time"], log["speed"] * 3.6, ".", ms=2, color="C0", label="speed log")
ax1b = ax1.twinx()
ax1b.plot(log["time"], fit.force(log["speed"]), "C1", label="fitted road load")
ax1.set_xlabel("time [s]")
ax1.set_ylabel("speed [km/h]")
ax1b.set_ylabel("road load F0 + F2 v² [N]")
ax1.set_title("coast-down")
fig.legend(loc="upper right", bbox_to_anchor=(0.48, 0.9))
ax1.grid(True, alpha=0.3)
use = (np.abs(hlog["ay"]) >= 0.5) & (np.abs(hlog["ay"]) <= 2.0)
excess = hlog["steering_wheel_angle"] / i_s - L * hlog["yaw_rate"] / hlog["speed"]
ax2.plot(hlog["ay"], np.degrees(excess), ".", ms=2, color="0.6", label="log")
a = np.linspace(0.5, 2.0, 2)
ax2.plot(a, np.degrees(h.understeer_gradient * a + h.steer_offset), "C3",
         label=f"fit, K = {h.understeer_gradient_deg_per_g:.2f} deg/g")
ax2.set_xlabel("lateral acceleration [m/s²]")
ax2.set_ylabel("δ_H/i_s − L r/v [deg]")
ax2.set_title("ramp steer at 60 km/h")
ax2.grid(True, alpha=0.3)
ax2.legend()
fig.tight_layout()
fig.savefig(os.path.join(OUT, "fitting_from_logs.png"), dpi=100)

# the vehicle file's values lie inside the 95 % intervals; the intervals are a few per cent wide
assert abs(fit.f0 - f0_true) <= fit.half_width[0] and abs(fit.f2 - f2_true) <= fit.half_width[2]
assert fit.half_width[0] < 0.05 * f0_true and fit.half_width[2] < 0.025 * f2_true
# K within the 5 % of the theory's own validation plus the fit's interval
assert abs(h.understeer_gradient - theory.gradient) <= 0.05 * theory.gradient + h.understeer_gradient_half_width
