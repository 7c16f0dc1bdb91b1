"""Steady cornering with suspension kinematics: roll steer and roll camber against the textbook terms.

The compact hatchback in the steady turns of test_cornering.py (60 km/h, steering-wheel angle ramped
in over 1 s and held, quantities after 7 s), at a_y ≈ 0.5 and 1 m/s² (ISO 4138 gradient between the
two). The change of the understeer gradient that one K&C coefficient makes in the simulation is
compared with its term in :func:`vdlab.analysis.understeer.understeer_breakdown`:

- roll steer (bump_steer alone): ΔU = (ε_f − ε_r) φ' with ε = −dδ/dφ = −bump_steer (t/2) φ_s'/φ'
  (Gillespie ch. 6; φ_s the suspension roll, the body roll less the tires' own);
- roll camber (camber_gain alone, per axle): the camber thrust of the wheels' lean camber_gain (t/2) φ_s'
  per a_y over the axle cornering stiffness (Milliken ch. 7, Gillespie ch. 6);
- compliance steer and camber: each wheel's c_δF Fy + c_δM Mz and −c_γF Fy under its own forces.

5 % is the asked bound; the difference of two simulated gradients cancels the model's departures from
the linear theory that both runs share (test_cornering.py: each within a few per cent).
"""

import dataclasses

import numpy as np
import pytest

import vdlab

from vdlab.analysis.understeer import TERMS, understeer_breakdown
from vdlab.docs_gen import record_validation
from vdlab.model.equilibrium import initial_state
from vdlab.model.pack import P_FORCE_COMPLIANCE, pack_vehicle
from vdlab.params.schema import kc_cleared
from vdlab.sim.channels import channel_index as ci
from vdlab.sim.inputs import IN_GEAR, IN_ROAD_FRICTION, IN_STEERING_WHEEL, IN_THROTTLE, N_INPUTS
from vdlab.sim.loop import simulate_arrays

DT = 1e-3
V0 = 60 / 3.6
GEAR = 4
T_END = 7.0
BUMP_STEER_FRONT = -0.15  # rad/m: toe-out in bump, roll understeer (0.09 deg per 10 mm)
CAMBER_GAIN = -0.8  # rad/m: negative camber in bump (0.46 deg per 10 mm, a double wishbone)


@pytest.fixture(scope="module")
def car():
    """The compact hatchback with its K&C data cleared and switched on (kc_cleared): the K&C below alone."""
    return vdlab.load_vehicle("compact_hatchback").with_changes(kc_cleared())


def steady_turn(model, delta_h, throttle=0.14):
    n = int(round(T_END / DT)) + 1
    t = np.arange(n) * DT
    u = np.zeros((N_INPUTS, n))
    u[IN_STEERING_WHEEL] = delta_h * np.clip(t, 0.0, 1.0)
    u[IN_THROTTLE] = throttle
    u[IN_GEAR] = GEAR
    u[IN_ROAD_FRICTION] = 1.0
    x0 = initial_state(model, V0, GEAR, inputs=u[:, 0])
    ch, reason, _ = simulate_arrays(model, x0, u, DT, DT, T_END, 50.0)
    assert reason == "end"
    return ch


def gradient(car, model):
    """(U_sim, runs, a_mid): ISO 4138 gradient of δ − L/R between the two steady turns."""
    runs = [steady_turn(model, np.radians(d)) for d in (5.0, 10.0)]
    L, i_s = car.data.general.wheelbase, car.data.steering.ratio
    exc = [ch[-1, ci("steering_wheel_angle")] / i_s - L * ch[-1, ci("yaw_rate")] / ch[-1, ci("vx")] for ch in runs]
    ay = [ch[-1, ci("ay")] for ch in runs]
    return (exc[1] - exc[0]) / (ay[1] - ay[0]), runs, 0.5 * (ay[0] + ay[1])


@pytest.fixture(scope="module")
def base(car, model):
    return gradient(car, model)


def kc_case(car, changes):
    kc = car.with_changes(changes)
    return kc, gradient(kc, pack_vehicle(kc))


def check_term(car, base, kc, result, term, what):
    u_base, runs_base, _a = base
    u_kc, runs, a_mid = result
    v = runs[1][-1, ci("vx")]
    theory = understeer_breakdown(kc, TERMS, speed=v, lateral_acceleration=a_mid).contributions[term]
    measured = u_kc - u_base
    print(f"{term}: ΔU sim {measured:.6e} theory {theory:.6e} rad/(m/s²) (error {measured / theory - 1:+.2%})")
    record_validation("steady cornering, 60 km/h, a_y 0.5-1 m/s²", f"{what} ΔU", theory, measured, 0.05,
                      "asked; the difference of two simulated gradients", unit="rad/(m/s^2)", relative=True)
    assert measured == pytest.approx(theory, rel=0.05)
    return runs


def test_roll_steer_understeer(car, base):
    kc, result = kc_case(car, {"suspension.front.bump_steer": BUMP_STEER_FRONT})
    runs = check_term(car, base, kc, result, "roll_steer", "roll steer (bump steer 0.15 rad/m toe-out)")
    # Gillespie's term with the simulation's own roll steer ε_f = −dδ_f/dφ (the front wheels' mean steer less
    # the linkage's δ_H/i_s) and roll gradient dφ/da_y, between the two turns: the same 5 %
    i_s = kc.data.steering.ratio

    def secant(name):
        return (runs[1][-1, ci(name)] - runs[0][-1, ci(name)]) / (runs[1][-1, ci("ay")] - runs[0][-1, ci("ay")])

    roll_steer = 0.5 * (secant("steer_angle_fl") + secant("steer_angle_fr")) - secant("steering_wheel_angle") / i_s
    eps_f = -roll_steer / secant("roll")
    print(f"roll_steer: ΔU sim {result[0] - base[0]:.6e}, Gillespie (ε_f φ' of the run) "
          f"{eps_f * secant('roll'):.6e}")
    assert result[0] - base[0] == pytest.approx(eps_f * secant("roll"), rel=0.05)
    ch = runs[1]
    # the toe channel is the static toe plus the toe curve at the wheel's travel (kinematics.py), exactly
    for w in ("fl", "fr"):
        toe0 = kc.data.suspension.corner(w).static_toe
        z = ch[-1, ci(f"suspension_deflection_{w}")]
        assert ch[-1, ci(f"toe_{w}")] == pytest.approx(toe0 + BUMP_STEER_FRONT * z, rel=1e-12, abs=1e-15)
    # in the left turn the outer (right) front wheel is in bump, the inner in rebound: both steer right
    assert ch[-1, ci("suspension_deflection_fr")] > 0 > ch[-1, ci("suspension_deflection_fl")]
    assert ch[-1, ci("toe_fr")] < 0 < ch[-1, ci("toe_fl")] - kc.data.suspension.corner("fl").static_toe


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_roll_camber_understeer(car, base, axle):
    # per axle: with the gain on both axles their contributions (−1.3e-3 front, +1.1e-3 rear at −2.4 rad/m)
    # nearly cancel and the 5 % would be asked of a small difference
    kc, result = kc_case(car, {f"suspension.{axle}.camber_gain": CAMBER_GAIN})
    runs = check_term(car, base, kc, result, "camber_gain", f"roll camber ({axle} camber gain −0.8 rad/m)")
    ch, ch0 = runs[1], base[1][1]
    # the wheel leans with the body (inclination ≈ γ0 + φ, as without the curve) and by the camber curve,
    # −s camber_gain z (ISO-W): 2e-4 rad holds the second-order terms (pitch × steer, roll², the road normal)
    wheels = (("fl", 1.0), ("fr", -1.0)) if axle == "front" else (("rl", 1.0), ("rr", -1.0))
    for w, side in wheels:
        z = ch[-1, ci(f"suspension_deflection_{w}")]
        lean = ch[-1, ci(f"camber_{w}")] - ch[-1, ci("roll")]
        lean0 = ch0[-1, ci(f"camber_{w}")] - ch0[-1, ci("roll")]
        assert lean - lean0 == pytest.approx(-side * CAMBER_GAIN * z, abs=2e-4)
        assert abs(CAMBER_GAIN * z) > 1e-3  # the curve's share is well above that tolerance


def test_compliance_steer_understeer(car, base):
    # front lateral-force and aligning-moment compliance steer, rear compliance camber: the breakdown's
    # 'force_compliance' term (Gillespie ch. 6, compliance steer) against the simulated change
    kc, result = kc_case(car, {"suspension.front.lateral_force_compliance_steer": -2e-6,
                               "suspension.front.aligning_moment_compliance_steer": 5e-5,
                               "suspension.rear.lateral_force_compliance_camber": -2e-6})
    runs = check_term(car, base, kc, result, "force_compliance", "compliance steer and camber")
    ch = runs[1]
    # the toe channel: both front wheels steer out of the turn (to the right), toe-in on the inner (left)
    # wheel and toe-out on the outer
    toe = {w: ch[-1, ci(f"toe_{w}")] - kc.data.suspension.corner(w).static_toe for w in ("fl", "fr")}
    assert toe["fl"] > 0 > toe["fr"]


def test_aligning_moment_compliance_camber_leans_the_wheels_by_their_moment(car, base):
    # the front wheels leaned by their aligning moments (a strut's top mount): each front wheel's inclination
    # changes by −c Mz (ISO-W) of its own first-pass moment, besides the body's roll, which the smaller a_y of the
    # run with the compliance lowers (the wheels keep the body's camber: inclination + φ). 2 %: the recorded
    # moment is the first pass's (the moment keeps its value, kinematics.py), the roll's share is exact
    c = 5e-4
    kc, (u_kc, runs, _a) = kc_case(car, {"suspension.front.aligning_moment_compliance_camber": c})
    ch, ref = runs[1], base[1][1]
    for w in ("fl", "fr"):
        change = ch[-1, ci(f"camber_{w}")] - ref[-1, ci(f"camber_{w}")] - (ch[-1, ci("roll")] - ref[-1, ci("roll")])
        assert change == pytest.approx(-c * ch[-1, ci(f"mz_{w}")], rel=0.02), w
    # the front tires' moment leans them away from the turn (top outwards): camber thrust out of the turn,
    # more understeer, as the theory's term says (its size: see docs/model/suspension.md, a known limit of the
    # linearised camber thrust)
    assert u_kc > base[0]
    assert understeer_breakdown(kc, TERMS, speed=60 / 3.6).contributions["force_compliance"] > 0.0


@pytest.mark.parametrize("mode", [1.0, 2.0])
def test_second_tire_pass_without_compliance_changes_nothing(car, model, base, mode):
    # the force-compliance pass sets the wheels again with the compliance angles (mode 1: axes only, mode 2:
    # the tire kernel as well); with every coefficient zero it must give the same channels, bit for bit
    # (x + 0.0 is x)
    P = model.P.copy()
    P[P_FORCE_COMPLIANCE] = mode
    ch = steady_turn(dataclasses.replace(model, P=P), np.radians(10.0))
    assert np.array_equal(ch, base[1][1])


def test_left_and_right_turns_mirror_with_kc(car):
    # every K&C coefficient on (quadratic terms and compliance camber included): a right turn mirrors the left
    # one, wheel for wheel (left ↔ right; camber and steer change sign, toe keeps it); 1e-6 of the peaks: the
    # model is symmetric up to round-off (as test_cornering.py asks without K&C)
    kc = car.with_changes({"suspension.front.camber_gain": -0.8, "suspension.front.camber_gain_quadratic": 4.0,
                           "suspension.front.bump_steer": -0.15, "suspension.rear.bump_steer_quadratic": -1.5,
                           "suspension.front.lateral_force_compliance_steer": -2e-6,
                           "suspension.front.aligning_moment_compliance_steer": 5e-5,
                           "suspension.front.aligning_moment_compliance_camber": 5e-5,
                           "suspension.rear.lateral_force_compliance_camber": -2e-6})
    model = pack_vehicle(kc)
    left, right = steady_turn(model, np.radians(10.0)), steady_turn(model, -np.radians(10.0))
    for n in ("y", "yaw", "roll", "ay", "yaw_rate", "vy"):
        np.testing.assert_allclose(right[:, ci(n)], -left[:, ci(n)], atol=1e-6 * np.abs(left[:, ci(n)]).max())
    for a, b in (("fl", "fr"), ("fr", "fl"), ("rl", "rr"), ("rr", "rl")):
        for n, sign in (("toe", 1.0), ("camber", -1.0), ("steer_angle", -1.0), ("fz", 1.0)):
            scale = np.abs(left[:, ci(f"{n}_{a}")]).max()
            np.testing.assert_allclose(right[:, ci(f"{n}_{b}")], sign * left[:, ci(f"{n}_{a}")], atol=1e-6 * scale,
                                       err_msg=f"{n}_{a}")
