"""The suspension kinematics and compliance terms of the understeer breakdown against closed forms.

Each K&C term is switched on alone on top of 'cornering' (rigid tires, so the suspension roll is the
body roll φ' of :func:`vdlab.analysis.roll.roll_gradient` with ``compliance=False``), and compared with
Gillespie's formulas (*Fundamentals of Vehicle Dynamics*, ch. 6) written out by hand from the car's
own numbers. The camber term is compared with the axle balance written out with the tire slopes taken
here (central differences, step 2e-4 rad against the library's 1e-4: agreement 2e-5, as
test_theory_understeer.py explains).
"""

import numpy as np
import pytest

import vdlab
from vdlab import tires
from vdlab.analysis import lateral as lat
from vdlab.analysis import roll
from vdlab.analysis import understeer as us
from vdlab.errors import InputError
from vdlab.params.schema import kc_cleared

CAR = vdlab.load_vehicle("compact_hatchback").with_changes(kc_cleared())  # its K&C cleared: the terms alone
WHEELS = ("fl", "fr", "rl", "rr")


def kc_car(**axles):
    """CAR with suspension.<axle>.<key> = value for ``front_<key>`` / ``rear_<key>`` keywords."""
    changes = {}
    for key, value in axles.items():
        axle, name = key.split("_", 1)
        changes[f"suspension.{axle}.{name}"] = value
    return CAR.with_changes(changes)


def geometry(car):
    g = car.data.general
    return g.mass, g.wheelbase, g.cg_to_front_axle, g.cg_to_rear_axle, g.track_front, g.track_rear


def test_zero_coefficients_add_nothing():
    # the default K&C (all zero) leaves every other term and the gradient exactly as without the terms
    full = us.understeer_breakdown(CAR, us.TERMS, speed=60 / 3.6)
    without = us.understeer_breakdown(CAR, tuple(t for t in us.TERMS if t not in us.KC_TERMS), speed=60 / 3.6)
    assert all(full.contributions[t] == 0.0 for t in us.KC_TERMS)
    assert full.gradient == without.gradient


def test_roll_steer_is_gillespies_term():
    # ΔU = (ε_f − ε_r) φ', ε = −dδ/dφ = −bump_steer t/2 (both wheels steer by bump_steer t φ/2 to the
    # left; Gillespie ch. 6, roll steer). Linear and additive: the steer adds to the slip, the forces stay.
    bf, br = -0.15, 0.05  # rad/m: front toe-out and rear toe-in in bump, both roll understeer
    car = kc_car(front_bump_steer=bf, rear_bump_steer=br)
    _m, _L, _l1, _l2, tf, tr = geometry(car)
    phi = roll.roll_gradient(car, compliance=False)
    eps_f, eps_r = -bf * tf / 2, -br * tr / 2
    b = us.understeer_breakdown(car, ("cornering", "roll_steer"))
    assert b.contributions["roll_steer"] == pytest.approx((eps_f - eps_r) * phi, rel=1e-9)  # round-off only
    assert b.contributions["roll_steer"] > 0
    # the quadratic term has no first-order effect
    quad = kc_car(front_bump_steer=bf, rear_bump_steer=br, front_bump_steer_quadratic=3.0)
    assert us.understeer_breakdown(quad, ("cornering", "roll_steer")).gradient == pytest.approx(b.gradient,
                                                                                             rel=1e-12)


def test_camber_gain_closed_form():
    # roll camber with the camber curve: both wheels lean by (1 + camber_gain t/2) φ' (ISO-W) instead of φ';
    # Y_i = C_i A_i + Kγ_i Δγ_i, camber moment Nγ Δγ in the yaw balance (Milliken ch. 7, Gillespie ch. 6)
    gain = -0.8  # rad/m: negative camber in bump, a double wishbone
    car = kc_car(front_camber_gain=gain, rear_camber_gain=gain)
    m, L, l1, l2, tf, tr = geometry(car)
    phi = roll.roll_gradient(car, compliance=False)
    C, Kg, Ng = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
    for w, name in enumerate(WHEELS):
        tm = tires.from_params(car.data.tire.corner(name), car.base_dir)
        fz, h = car.derived.static_wheel_loads[w], 2e-4

        def f(alpha, gam):
            out = tires.evaluate(tm, fz=fz, kappa=0.0, alpha=alpha, gamma=gam)
            return np.array([float(out.fy), float(out.mz)])

        C[w // 2] -= (f(h, 0.0) - f(-h, 0.0))[0] / (2 * h)
        g = (f(0.0, h) - f(0.0, -h)) / (2 * h)
        Kg[w // 2] += g[0]
        Ng[w // 2] += g[1]
    dg = ((1 + gain * tf / 2) * phi, (1 + gain * tr / 2) * phi)  # inclination per a_y, each axle
    Gy = (Kg[0] * dg[0], Kg[1] * dg[1])
    M = np.array([[C[0], C[1]], [l1 * C[0], -l2 * C[1]]])
    rhs = np.array([m - Gy[0] - Gy[1], -l1 * Gy[0] + l2 * Gy[1] - Ng[0] * dg[0] - Ng[1] * dg[1]])
    A = np.linalg.solve(M, rhs)
    b = us.understeer_breakdown(car, ("cornering", "roll_camber", "camber_gain"))
    assert b.gradient == pytest.approx(A[0] - A[1], rel=2e-5)
    # the camber gain takes back part of the roll camber's understeer
    assert -b.contributions["roll_camber"] < b.contributions["camber_gain"] < 0


def test_lateral_force_compliance_steer():
    # each wheel steers by c Fy towards its force; with symmetric axles Fy = Y/2 = m l2/(2L) per a_y at the
    # front: ΔU = −c_f m l2/(2L) + c_r m l1/(2L) (Gillespie ch. 6, lateral-force compliance steer)
    cf, cr = -2e-6, 1e-6  # rad/N: front out of the turn, rear into it (both understeer)
    car = kc_car(front_lateral_force_compliance_steer=cf, rear_lateral_force_compliance_steer=cr)
    m, L, l1, l2, _tf, _tr = geometry(car)
    b = us.understeer_breakdown(car, ("cornering", "force_compliance"))
    # 1e-7: the fixed-point iteration stops at 1e-9 m of the wheel forces
    assert b.contributions["force_compliance"] == pytest.approx(-cf * m * l2 / (2 * L) + cr * m * l1 / (2 * L),
                                                                rel=1e-7)


def test_aligning_moment_compliance_turns_out_of_the_turn():
    # the front wheels' aligning moment Mz_w (< 0 in a left turn: −t Fy, pneumatic trail t) turns them out of
    # the turn through a compliant steering: δ_f = c_M Mz_w, so the front slip grows by −c_M Mz_w and
    # ΔU = −c_M Mz_w (Gillespie ch. 6, aligning-torque compliance steer), Mz_w per a_y of the aligning balance
    c = 5e-5  # rad/(N m)
    car = kc_car(front_aligning_moment_compliance_steer=c)
    base = us.understeer_breakdown(car, ("cornering", "aligning"))
    b = us.understeer_breakdown(car, ("cornering", "aligning", "force_compliance"))
    assert b.contributions["force_compliance"] > 0
    tm = tires.from_params(car.data.tire.corner("fl"), car.base_dir)
    fz, h = car.derived.static_wheel_loads[0], 2e-4
    dmz = (float(tires.evaluate(tm, fz=fz, kappa=0.0, alpha=h, gamma=0.0).mz) -
           float(tires.evaluate(tm, fz=fz, kappa=0.0, alpha=-h, gamma=0.0).mz)) / (2 * h)
    mz_w = -dmz * base.slip_front  # per a_y, ISO sign (negative: the moment turns the wheel right)
    # exact: the axle force fixes each wheel's whole slip A + δ, so its Mz stays that of the aligning balance;
    # 2e-5 for the differencing (module docstring)
    assert b.contributions["force_compliance"] == pytest.approx(-c * mz_w, rel=2e-5)


def test_kc_values_are_validated():
    with pytest.raises(Exception, match="bump_steer"):
        kc_car(front_bump_steer="1 rad/mm")
    with pytest.raises(Exception, match="aligning_moment_compliance_steer"):
        kc_car(front_aligning_moment_compliance_steer=-1e-5)
    assert kc_car(front_camber_gain="-1 deg/in").data.suspension.front.camber_gain == pytest.approx(
        -np.radians(1) / 0.0254, rel=1e-12)
    with pytest.raises(InputError):
        us.understeer_breakdown(CAR, ("cornering", "roll_stear"))
    assert lat.understeer_gradient(lat.bicycle_model(CAR)) == pytest.approx(us.understeer_breakdown(CAR).gradient,
                                                                              rel=2e-5)
