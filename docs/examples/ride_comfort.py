r"""Ride comfort on an ISO 8608 road (ISO 2631-1)

**Question.** The compact hatchback drives at 72 km/h over an ISO 8608
class B ("good") and a class C ("average") road. What are the RMS body
acceleration above the front axle and its ISO 2631-1 frequency-weighted
value a<sub>w</sub> (weighting W<sub>k</sub>, vertical, seated), how do the
passengers rate that in the comfort reactions of ISO 2631-1 Annex C, and
does the full vehicle model, driven over a generated road of the same class,
give the same numbers?

**Theory.** ISO 8608 describes a road by the one-sided displacement PSD
G<sub>d</sub>(n) = G<sub>d</sub>(n<sub>0</sub>) (n/n<sub>0</sub>)<sup>−2</sup>, n<sub>0</sub> = 0.1 cycles/m,
with the class's geometric mean G<sub>d</sub>(n<sub>0</sub>) = 64·10⁻⁶ m³ for B and
256·10⁻⁶ m³ for C (shared/docs/standards.md §8). At speed v the road
reaches the tire as G<sub>z</sub>(f) = G<sub>d</sub>(f/v)/v. The front corner is a
quarter car (sprung mass m<sub>s</sub> = static wheel load/g − m<sub>u</sub>, spring
k at the wheel, linearised damper c, tire k<sub>t</sub>; Gillespie, *Fundamentals
of Vehicle Dynamics*, ch. 5), whose body acceleration per unit road height is
H(f) = (j2πf)² Z<sub>s</sub>/Z<sub>r</sub>. The RMS values are the integrals of the
response PSD over the road band 0.011–2.83 cycles/m (Wong, *Theory of Ground
Vehicles*, 4th ed., §7.2), the weighted one with the ISO 2631-1 W<sub>k</sub>
filter:

$$
\sigma_{\ddot z}^2 = \int |H(f)|^2\,G_z(f)\,df,\qquad
a_w^2 = \int |W_k(f)|^2\,|H(f)|^2\,G_z(f)\,df
$$

(`vdlab.analysis.vertical.ride_comfort`). The response is linear in the
road, so class C's values are exactly twice class B's (√(256/64)). Annex C
rates a<sub>w</sub> < 0.315 m/s² *not uncomfortable*, 0.315–0.63 *a little
uncomfortable*, 0.5–1 *fairly uncomfortable*, 0.8–1.6 *uncomfortable* (the
ranges overlap, so a value may get two names).

**The answer.** On class B the passengers find the ride *a little* to
*fairly uncomfortable* (a<sub>w</sub> = 0.56 m/s² in theory, inside both
overlapping ranges), on class C *uncomfortable* (1.13 m/s²); the full model
gives the same reactions, with about 6 % more acceleration than the quarter
car.

**Simulation.** The full model runs at 72 km/h (the closed-loop driver
holds the speed) along a straight road whose surface is
`vdlab.road.iso8608` of the class, the same under both wheel tracks
(`correlation="identical"`: pure heave and pitch, as the quarter car sees it;
the same random phases, seed 1, for both classes). The body's vertical
acceleration above the front axle is a<sub>z</sub> − l<sub>1</sub> q̇ (CG
acceleration and pitch acceleration, pitch positive nose down); its RMS and
W<sub>k</sub>-weighted RMS are taken from its spectrum over the same frequency
band, after 1 s of settling.

**Why they are not identical.** (1) The generated road is one sample: a sum
of cosines with the class's amplitudes and random phases over 300 m, whose
mean square over a finite record differs from the PSD's integral by the
beating of neighbouring harmonics. (2) The body is not four independent
quarter cars: the rear wheels' input, delayed by the wheelbase, reaches the
front through pitch: the compact car's sprung body has a dynamic index
k<sub>y</sub>²/(l<sub>1</sub>l<sub>2</sub>) of about 0.86 (its own pitch inertia, without the wheels
carried at the axles), not 1, so front and rear are coupled, which the
simulation includes and the quarter cars leave out). (3) The damper is piecewise linear
(bump and rebound rates) and the theory uses the mean of its slopes; the
tire is a point follower. Agreement asked: 10 % on each RMS, the same
comfort reaction, and the class-C/class-B ratio within 3 % of 2 (linearity
of the model: only the damper's bump/rebound asymmetry and the tire's
nonlinearity break it).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import vdlab
from vdlab.analysis import vertical
from vdlab.maneuvers import ClosedLoop
from vdlab.road import RoadMap, Straight, iso8608

OUT = os.environ.get("VDLAB_EXAMPLE_OUT", ".")
V = 72 / 3.6  # m/s
DURATION = 15.0  # s
SETTLE = 1.0  # s discarded at the start
SEED = 1
RATE = 200.0  # Hz output
CLASSES = ("B", "C")

car = vdlab.load_vehicle("compact_hatchback")
qc = vertical.quarter_car(car, "front")
modes = vertical.quarter_car_modes(qc)
l1 = car.data.general.cg_to_front_axle
band = (V * vertical.ROAD_BAND[0], V * vertical.ROAD_BAND[1])  # Hz
print(f"vehicle {car.name}: front quarter car m_s = {qc.sprung_mass:.1f} kg, m_u = {qc.unsprung_mass:.1f} kg, "
      f"k = {qc.spring_rate:.0f} N/m, c = {qc.damping:.0f} N s/m, k_t = {qc.tire_stiffness:.0f} N/m")
dyn_index = vertical.dynamic_index(car)
print(f"dynamic index k_y^2/(l1 l2) of the sprung mass {dyn_index:.3f}")
print(f"body mode {modes.body_frequency:.2f} Hz (zeta {modes.body_damping_ratio:.3f}), wheel hop "
      f"{modes.wheel_hop_frequency:.2f} Hz; speed {V * 3.6:.0f} km/h, band {band[0]:.2f}-{band[1]:.1f} Hz")


def spectrum_rms(signal, rate, weighting=None):
    """RMS over the band from the one-sided spectrum of ``signal`` (Parseval), optionally Wk-weighted."""
    x = signal - signal.mean()
    spec = np.fft.rfft(x)
    f = np.fft.rfftfreq(x.size, 1 / rate)
    power = 2 * np.abs(spec) ** 2 / x.size ** 2  # mean square per bin (one-sided)
    keep = (f >= band[0]) & (f <= band[1])
    w2 = vertical.iso2631_weighting(f[keep], weighting) ** 2 if weighting else 1.0
    return float(np.sqrt(np.sum(power[keep] * w2))), f, power


results = {}
for cls in CLASSES:
    theory = vertical.ride_comfort(qc, V, road_class=cls)
    length = V * DURATION + 60.0
    road = RoadMap.from_primitives([Straight(length)], ds=0.5, name=f"ISO 8608 class {cls}",
                                   profile=iso8608(cls, length, seed=SEED, correlation="identical"))
    run = vdlab.simulate(car, ClosedLoop(path=road, speed=V, initial_speed=V, duration=DURATION, start=5.0,
                                         name=f"ride_{cls}"), dt=1e-3, output_rate=RATE)
    t = run.time
    q_dot = np.gradient(run["pitch_rate"].to_numpy(), t)
    a_front = run["az"].to_numpy() - l1 * q_dot  # body above the front axle (pitch + nose down)
    keep = t >= SETTLE
    rms, f, power = spectrum_rms(a_front[keep], RATE)
    aw, _, _ = spectrum_rms(a_front[keep], RATE, "Wk")
    results[cls] = dict(theory=theory, rms=rms, aw=aw, f=f, power=power, comfort=vertical.comfort_reactions(aw),
                        speed=float(run["speed"].to_numpy()[keep].mean()), stop=run.stop_reason)

print(f"\n{'class':6s}{'Gd(n0) [m^3]':>14s}{'RMS theory':>12s}{'RMS sim':>9s}{'a_w theory':>12s}{'a_w sim':>9s}"
      "   [m/s^2]")
for cls, r in results.items():
    th = r["theory"]
    print(f"{cls:6s}{th.psd_reference:14.2e}{th.rms_body_acceleration:12.3f}{r['rms']:9.3f}"
          f"{th.weighted_rms_acceleration:12.3f}{r['aw']:9.3f}")
for cls, r in results.items():
    th = r["theory"]
    print(f"class {cls}: RMS {100 * (r['rms'] / th.rms_body_acceleration - 1):+.1f} %, a_w "
          f"{100 * (r['aw'] / th.weighted_rms_acceleration - 1):+.1f} %; ISO 2631-1 Annex C: theory "
          f"{' / '.join(th.comfort)}; simulation {' / '.join(r['comfort'])} (mean speed {r['speed'] * 3.6:.1f} km/h)")
ratio_rms = results["C"]["rms"] / results["B"]["rms"]
ratio_aw = results["C"]["aw"] / results["B"]["aw"]
print(f"class C / class B, simulation: RMS x{ratio_rms:.3f}, a_w x{ratio_aw:.3f} (theory x2 exactly)")

# ---- figure: response PSD of the body acceleration, theory against the simulated spectrum
fig, ax = plt.subplots(figsize=(7, 4.5))
ff = np.geomspace(band[0], band[1], 400)
trans = vertical.transmissibility(qc, ff)
for (cls, r), c in zip(results.items(), ("C0", "C3")):
    gz = vertical.road_psd(ff / V, r["theory"].psd_reference) / V
    df = r["f"][1] - r["f"][0]
    # the simulated spectrum smoothed over 0.5 Hz bands for the figure
    edges = np.arange(0.0, band[1] + 0.5, 0.25)
    idx = np.digitize(r["f"], edges)
    fc = np.array([r["f"][idx == k].mean() for k in range(1, len(edges)) if np.any(idx == k)])
    pc = np.array([r["power"][idx == k].mean() / df for k in range(1, len(edges)) if np.any(idx == k)])
    ax.loglog(ff, trans.body_acceleration ** 2 * gz, c, label=f"class {cls}, quarter car (theory)")
    ax.loglog(fc, pc, c + ".", ms=4, label=f"class {cls}, full model (0.25 Hz bands)")
ax.set(xlim=band, xlabel="frequency [Hz]", ylabel="PSD of body acceleration [(m/s²)²/Hz]",
       title=f"Front body acceleration at {V * 3.6:.0f} km/h on ISO 8608 roads")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "ride_comfort_psd.png"), dpi=90)
fig.savefig(os.path.join(OUT, "ride_comfort_psd.svg"))

# ---- agreement
for cls, r in results.items():
    th = r["theory"]
    assert r["stop"] == "end" and abs(r["speed"] - V) < 0.5, (cls, r["stop"], r["speed"])
    # 10 %: one road sample of 300 m, pitch coupling, piecewise-linear damper (text above)
    assert abs(r["rms"] / th.rms_body_acceleration - 1) < 0.10, (cls, r["rms"], th.rms_body_acceleration)
    assert abs(r["aw"] / th.weighted_rms_acceleration - 1) < 0.10, (cls, r["aw"], th.weighted_rms_acceleration)
    assert r["comfort"] == th.comfort, (cls, r["comfort"], th.comfort)
# linearity: class C is twice class B, in the theory exactly and in the model within 3 %
assert abs(results["C"]["theory"].weighted_rms_acceleration / results["B"]["theory"].weighted_rms_acceleration
           - 2) < 1e-9
assert abs(ratio_rms - 2) < 0.06 and abs(ratio_aw - 2) < 0.06, (ratio_rms, ratio_aw)
# the class values and the Annex C ranges the text quotes
assert vertical.road_class_psd("B") == 64e-6 and vertical.road_class_psd("C") == 256e-6
assert vertical.COMFORT_REACTIONS[:4] == (("not uncomfortable", 0.0, 0.315), ("a little uncomfortable", 0.315, 0.63),
                                          ("fairly uncomfortable", 0.5, 1.0), ("uncomfortable", 0.8, 1.6))
assert 0.8 <= dyn_index < 0.95, dyn_index  # coupled through pitch, as the text says
assert V * DURATION == 300.0
# the answer as the text gives it
assert results["B"]["comfort"] == ("a little uncomfortable", "fairly uncomfortable")
assert results["C"]["comfort"] == ("uncomfortable",)
assert [round(results[c]["theory"].weighted_rms_acceleration, 2) for c in CLASSES] == [0.56, 1.13]
assert all(0.03 < results[c][k] / getattr(results[c]["theory"], a) - 1 < 0.09 for c in CLASSES
           for k, a in (("rms", "rms_body_acceleration"), ("aw", "weighted_rms_acceleration")))  # "about 6 %"
assert vertical.ROAD_BAND == (0.011, 2.83)
