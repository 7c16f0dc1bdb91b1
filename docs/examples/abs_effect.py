r"""The effect of ABS: stopping distance, wheel lock and steering

**Question.** The compact hatchback brakes with full pedal from 100 km/h
(the `stopping_distance` standard test, ISO 21994 style) on a high-friction
road (the tires' own friction) and on a low-friction one (half of it), once
with ABS and once without. How long are the stops, do the wheels lock, and
can the driver still steer while braking?

**Theory** (Wong, *Theory of Ground Vehicles*, 4th ed., §3.7; Gillespie,
*Fundamentals of Vehicle Dynamics*, ch. 3). A tire transmits its largest
braking force at a small slip (κ = 0.11 for this tire on the high-friction road, the *peak* friction
μ<sub>p</sub>)
and less when it slides (κ = 1, μ<sub>s</sub>). The stop from v with full
deceleration μ g after a linear build-up of t<sub>b</sub> is

$$
s = v t_b - \frac{\mu g\, t_b^2}{6} + \frac{(v - \mu g t_b/2)^2}{2 \mu g}
\;\approx\; \frac{v^2}{2\mu g} + \frac{v t_b}{2}
$$

(`vdlab.analysis.braking.stopping_distance`, no reaction time). With μ = μ<sub>p</sub>
it is the shortest stop any brake control can reach; with μ = μ<sub>s</sub> it
is the stop on four locked wheels. ABS holds the wheels near the peak, so
its stop lies near the first bound; a car without ABS with full pedal locks
its wheels and slides, towards the second. A locked front wheel has no slip
angle to work with: the sliding force points against the wheel's velocity,
so turning the steering wheel does not turn the car.

Friction values here are the vehicle's own Pacejka '89 tire (`vdlab.tires.evaluate`
with the road's friction scale), μ<sub>p</sub> the maximum of F<sub>x</sub>/F<sub>z</sub>
and μ<sub>s</sub> its value at κ = 1, first at the mean static wheel load (the
textbook bounds), then refined: each axle at its dynamic load
F<sub>zf,r</sub> = P (l<sub>2,1</sub> ± z h)/L, and no axle braking more than its brakes
give at full pedal.

**The answer.** ABS shortens the stop by a quarter on both roads (24 %);
without it the front wheels lock and the rear ones do not (see below why),
and with the steering wheel turned 90° the car with locked front wheels
keeps its heading within 1°, while the car with ABS has turned by 17° at
the end of the 2.5 s run.

**Simulation.** Four `stopping_distance` runs (pedal 1 reached in 0.15 s,
clutch open) and two runs braking at full pedal on the low-friction road
while the driver steers 90° to the left from 0.5 s: with ABS the car turns,
locked it goes straight on.

**Why they are not identical.** *With ABS* the textbook bound takes one
friction value at the static load; under braking the load moves forward and
the tire's friction falls with load (load sensitivity), so the heavier front
wheels give less than μ<sub>p</sub> and the lighter rear more; the refined bound
holds that, and what is left is ABS cycling around the peak rather than
sitting on it, a little farther below it with the suspension's fore-aft
bushings (their compliance lengthens the tire's longitudinal relaxation,
σ + C<sub>κ</sub> c<sub>x</sub>, so the tire answers the ABS later: the catalogue's
`stopping_distance` stops 0.5 m longer with them, 41.7 m against 41.2 m). *Without ABS* the car does not slide on four wheels: the
front axle locks first (the installed distribution, see the braking-corridor
example), and once it slides the deceleration falls, the rear axle gets its
load back and the proportioning valve's rear brake force at full pedal is
then less than the rear tires carry, so the rear wheels keep rolling near
their peak. The refined locked bound is therefore *front sliding, rear at
its full-pedal brake force*. The run is a little shorter than that bound
because each wheel brakes at its peak before it locks, the pitch lags the
pedal, and the road loads (drag, rolling resistance) add a little.
Asserted: each ABS stop between the textbook bounds, within 12 % of the
peak one and within 5 % of the refined one; each stop without ABS within
7 % of the refined locked bound, longer than with ABS.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab import tires
from vdlab.analysis import braking as br
from vdlab.analysis import performance as perf
from vdlab.maneuvers import OpenLoop, Ramp
from vdlab.maneuvers.standard import run as run_standard
from vdlab.params.derived import G

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
V0 = 100 / 3.6
APPLY = 0.15  # s, the test's pedal apply time
FRICTIONS = (1.0, 0.5)

car = vdlab.load_vehicle("compact_hatchback")
fz = car.derived.static_wheel_loads
tire = tires.from_params(car.data.tire.corner("fl"), car.base_dir)
kappa = np.linspace(-1.0, 0.0, 4001)
fz_mean = float(np.mean(fz))


def friction(scale, load=fz_mean):
    """(peak mu_x, its slip, sliding mu_x at slip 1) of the vehicle's tire on the road's friction scale."""
    fx = -np.asarray(tires.evaluate(tire, fz=load, kappa=kappa, alpha=0.0, mu=scale).fx) / load
    return float(fx.max()), float(-kappa[np.argmax(fx)]), float(fx[0])


mu_peak, kappa_peak, mu_slide = friction(1.0)
print(f"vehicle {car.name}: tire at the mean static load {fz_mean:.0f} N: peak mu_x {mu_peak:.3f} at slip "
      f"{kappa_peak:.3f}, sliding mu_x {mu_slide:.3f} at slip 1")
mu_half = friction(0.5)
print(f"  on the road scaled 0.5: peak mu_x {mu_half[0]:.3f} at slip {mu_half[1]:.3f}, sliding mu_x {mu_half[2]:.3f}")

# the bound refined: each axle at its own dynamic load z -> Fz = P (l2 + z h)/L, P (l1 - z h)/L, its tires at
# their peak there (load sensitivity), and at most the brake force of the full pedal (the valve limits the rear)
geo = br.BrakingGeometry.from_vehicle(car)
f_full = [float(x) for x in br.installed_brakes(car).forces(1.0)]


def refined_peak(scale):
    z = friction(scale)[0]
    for _ in range(50):
        loads = [float(x) / 2 for x in br.dynamic_axle_loads(geo, z)]  # per wheel, front and rear
        peak = [-float(np.min(tires.evaluate(tire, fz=f, kappa=kappa, alpha=0.0, mu=scale).fx)) * 2 for f in loads]
        z = sum(min(p, cap) for p, cap in zip(peak, f_full)) / geo.weight
    return z


def refined_locked(scale):
    """Front wheels locked (sliding friction at their dynamic load), the rear braked at the lesser of its
    tires' peak and its full-pedal brake force: with the front sliding the deceleration falls, the rear gets
    load back, and the valve-limited rear brake can no longer lock it."""
    z = friction(scale)[2]
    for _ in range(50):
        f_load, r_load = (float(x) / 2 for x in br.dynamic_axle_loads(geo, z))
        slide_f = -2 * float(tires.evaluate(tire, fz=f_load, kappa=-1.0, alpha=0.0, mu=scale).fx)
        peak_r = -2 * float(np.min(tires.evaluate(tire, fz=r_load, kappa=kappa, alpha=0.0, mu=scale).fx))
        rear = min(peak_r, f_full[1])
        z = (slide_f + rear) / geo.weight
    return z, rear < peak_r


rows = []
print(f"\n{'road':>5s} {'ABS':>4s} {'stop [m]':>9s} {'time [s]':>9s} {'MFDD':>6s} {'lock':>5s} {'lock share':>10s}   "
      "bounds v^2/(2 mu g) + build-up [m]: peak / sliding")
for scale in FRICTIONS:
    mp, _, ms = friction(scale)
    peak = br.stopping_distance(V0, mp * G, reaction_time=0.0, build_up_time=APPLY).total
    slide = br.stopping_distance(V0, ms * G, reaction_time=0.0, build_up_time=APPLY).total
    z_ref = refined_peak(scale)
    refined = br.stopping_distance(V0, z_ref * G, reaction_time=0.0, build_up_time=APPLY).total
    z_lock, rear_brake_limited = refined_locked(scale)
    refined_lock = br.stopping_distance(V0, z_lock * G, reaction_time=0.0, build_up_time=APPLY).total
    for abs_on in (True, False):
        r = run_standard("stopping_distance", car, abs=abs_on, friction=scale, brake_time="0.2 s",
                         apply_time=f"{APPLY} s")
        m = r.metrics
        # which wheels locked: spin below 5 % of the vehicle speed while it moves above 3 m/s (after t0)
        sp = r["speed"].to_numpy()
        moving = (r.time > 0.5) & (sp > 3.0)
        locked = {w: bool(np.any(np.abs(r[f"wheel_speed_{w}"].to_numpy()[moving]) * perf.wheel_radius(car)
                                 < 0.05 * sp[moving])) for w in ("fl", "fr", "rl", "rr")}
        rows.append(dict(scale=scale, abs=abs_on, peak=peak, slide=slide, refined=refined, z_ref=z_ref,
                         refined_lock=refined_lock, rear_limited=rear_brake_limited, locked=locked, **m))
        print(f"{scale:5.2f} {'on' if abs_on else 'off':>4s} {m['stopping_distance']:9.2f} {m['stopping_time']:9.2f} "
              f"{m['mfdd']:6.2f} {'yes' if m['wheel_lock'] else 'no':>5s} {m['lock_share']:10.2f}   "
              f"{peak:.2f} / {slide:.2f}   locked: {' '.join(w.upper() for w, x in locked.items() if x) or '-'}")
    print(f"      refined, dynamic axle loads and full-pedal brake forces: all at the peak z = {z_ref:.3f} g, "
          f"{refined:.2f} m; front locked, rear {'brake-limited' if rear_brake_limited else 'at its peak'} "
          f"z = {z_lock:.3f} g, {refined_lock:.2f} m")

for scale in FRICTIONS:
    on, off = (next(r for r in rows if r["scale"] == scale and r["abs"] == a) for a in (True, False))
    print(f"road {scale}: ABS shortens the stop by {off['stopping_distance'] - on['stopping_distance']:.2f} m "
          f"({100 * (1 - on['stopping_distance'] / off['stopping_distance']):.1f} %); ABS at "
          f"{100 * (on['stopping_distance'] / on['peak'] - 1):+.1f} % of the peak bound "
          f"({100 * (on['stopping_distance'] / on['refined'] - 1):+.1f} % of the refined one); without ABS at "
          f"{100 * (off['stopping_distance'] / off['slide'] - 1):+.1f} % of the four-wheel sliding bound "
          f"({100 * (off['stopping_distance'] / off['refined_lock'] - 1):+.1f} % of the refined one)")

# ---- steering while braking, low friction: 90 deg at the steering wheel from 0.5 s
STEER = np.radians(90.0)
turns = {}
for abs_on in (True, False):
    # the ABS alone: the car's ESC would brake single wheels to make it follow the steering wheel as well
    c = car.with_changes({"brakes.abs_enabled": abs_on, "brakes.esc_enabled": False})
    man = OpenLoop(brake=Ramp(start=0.0, end=APPLY, to_value=1.0), clutch=1.0, gear=0, road_friction=0.5,
                   steering_wheel=Ramp(start=0.5, end=0.8, to_value=STEER), duration=2.5, initial_speed=V0,
                   initial_gear=0, name="brake_and_steer")
    res = vdlab.simulate(c, man, dt=1e-3, output_rate=200.0, stop_on_standstill=True)
    turns[abs_on] = res
    print(f"\nbrake and steer 90 deg on road 0.5, ABS {'on' if abs_on else 'off'}: after {res.time[-1]:.1f} s "
          f"heading {np.degrees(res['yaw'].iloc[-1]):+.1f} deg, lateral offset {res['y'].iloc[-1]:+.2f} m, "
          f"speed {res['speed'].iloc[-1] * 3.6:.1f} km/h, peak yaw rate {np.degrees(res['yaw_rate'].max()):.1f} deg/s")

# ---- figures
fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
labels = [f"μ×{r['scale']}\nABS {'on' if r['abs'] else 'off'}" for r in rows]
a1.bar(labels, [r["stopping_distance"] for r in rows], color=["C0" if r["abs"] else "C3" for r in rows])
for k, r in enumerate(rows):
    a1.plot([k - 0.4, k + 0.4], [r["peak"]] * 2, "k-", lw=1)
    a1.plot([k - 0.4, k + 0.4], [r["slide"]] * 2, "k:", lw=1)
    a1.plot([k - 0.4, k + 0.4], [r["refined"] if r["abs"] else r["refined_lock"]] * 2, "C1--", lw=1.5)
a1.set(ylabel="stopping distance [m]", title="Stops from 100 km/h (— peak, ··· sliding, - - refined bound)")
for abs_on, res in turns.items():
    a2.plot(res["x"], res["y"], "C0" if abs_on else "C3", label=f"ABS {'on' if abs_on else 'off'}")
a2.set(xlabel="x [m]", ylabel="y [m]", title="Braking and steering 90° on μ × 0.5")
a2.set_aspect("equal", adjustable="datalim")
a2.legend()
for a in (a1, a2):
    a.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "abs_effect.png"), dpi=90)
fig.savefig(os.path.join(OUT, "abs_effect.svg"))

# ---- agreement
for r in rows:
    assert r["peak"] < r["slide"]
    if r["abs"]:
        # ABS: no wheel locks; the stop between the bounds and within 12 % of the peak bound (ABS cycling,
        # load transfer against the tire's load sensitivity)
        assert r["wheel_lock"] == 0.0, r
        assert r["peak"] <= r["stopping_distance"] < r["slide"], r
        assert r["stopping_distance"] / r["peak"] - 1 < 0.12, r
        # against the refined bound within 5 %: what is left is the ABS cycling below the peak
        assert abs(r["stopping_distance"] / r["refined"] - 1) < 0.05, r
    else:
        # no ABS: a wheel locks; the stop within 7 % of the refined bound (front sliding, rear at its brake
        # limit): each wheel is at its peak before it locks, the pitch lags, the road loads add a little
        assert r["wheel_lock"] == 1.0 and r["rear_limited"], r
        assert r["locked"] == {"fl": True, "fr": True, "rl": False, "rr": False}, r["locked"]  # front only
        assert abs(r["stopping_distance"] / r["refined_lock"] - 1) < 0.07, r
        assert r["peak"] < r["stopping_distance"], r
for scale in FRICTIONS:
    on, off = (next(r for r in rows if r["scale"] == scale and r["abs"] == a) for a in (True, False))
    assert on["stopping_distance"] < off["stopping_distance"]
# steering: with ABS the car turns (heading > 10 deg), locked it keeps its heading within 2 deg
heading = {a: float(np.degrees(res["yaw"].iloc[-1])) for a, res in turns.items()}
assert heading[True] > 10.0 and abs(heading[False]) < 2.0, heading
assert mu_slide < mu_peak and round(kappa_peak, 2) == 0.11
# the answer as the text gives it
for scale in FRICTIONS:
    on, off = (next(r for r in rows if r["scale"] == scale and r["abs"] == a) for a in (True, False))
    assert round(100 * (1 - on["stopping_distance"] / off["stopping_distance"])) == 24, (on, off)
assert abs(heading[False]) < 1.0 and round(heading[True]) == 17, heading
