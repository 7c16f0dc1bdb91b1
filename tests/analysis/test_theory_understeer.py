"""The extended understeer gradient and the roll theory against closed forms, term by term.

The car is the compact hatchback (Pacejka '89 tires, which have an aligning moment, camber thrust and
load sensitivity). Each term is switched on alone on top of 'cornering' and compared with the balance
written out by hand: Y_f + Y_r = m, l1 Y_f − l2 Y_r + ΣMz = 0 per unit a_y (Gillespie ch. 6), U = A_f − A_r.
The tire slopes are taken here with their own central differences (step 2e-4 rad, 2 N: the library
uses 1e-4 and 1 N), so the comparison also covers the differencing: agreement 2e-5 relative, the
truncation error of a central difference, h² (d³F/dα³)/(6 dF/dα), with the Magic Formula's
B C ≈ 20/rad is (2e-4)² · 400/6 ≈ 3e-6, a few times that in the sums of differences.
For the terms that depend on the load transfer the roll centres are put on the ground
(transversal_bar_height = 0), so that λ = K φ'/t does not depend on the axle forces.
"""

import math

import numpy as np
import pytest

import vdlab
from vdlab import tires
from vdlab.analysis import lateral as lat
from vdlab.analysis import roll
from vdlab.analysis import understeer as us
from vdlab.errors import InputError
from vdlab.params.derived import G

CAR = vdlab.load_vehicle("compact_hatchback")
FLAT = CAR.with_changes({"suspension.front.transversal_bar_height": 0.0,
                         "suspension.rear.transversal_bar_height": 0.0})
WHEELS = ("fl", "fr", "rl", "rr")
SIDES = (-1.0, 1.0, -1.0, 1.0)
REL = 2e-5


def slopes(car, w, gamma):
    """(dFy/dα, dMz/dα), (dFy/dγ, dMz/dγ), (dFy/dFz, dMz/dFz) of wheel w at zero slip, by hand."""
    tm = tires.from_params(car.data.tire.corner(WHEELS[w]), car.base_dir)
    fz = car.derived.static_wheel_loads[w]
    h, hf = 2e-4, 2.0

    def f(alpha, gam, load):
        out = tires.evaluate(tm, fz=load, kappa=0.0, alpha=alpha, gamma=gam)
        return np.array([float(out.fy), float(out.mz)])

    return ((f(h, gamma, fz) - f(-h, gamma, fz)) / (2 * h), (f(0, gamma + h, fz) - f(0, gamma - h, fz)) / (2 * h),
            (f(0, gamma, fz + hf) - f(0, gamma, fz - hf)) / (2 * hf))


def gamma0(car, w):
    return -(1.0 if w % 2 == 0 else -1.0) * car.data.suspension.corner(WHEELS[w]).static_camber


def axle_sums(car, static_camber=False):
    """C, N (aligning, bicycle sign), Kγ, Nγ, KF, NF per axle (sums over the two wheels)."""
    out = {k: [0.0, 0.0] for k in ("C", "N", "Kg", "Ng", "KF", "NF")}
    for w in range(4):
        a, g, f = slopes(car, w, gamma0(car, w) if static_camber else 0.0)
        ax = w // 2
        out["C"][ax] -= a[0]
        out["N"][ax] -= a[1]
        out["Kg"][ax] += g[0]
        out["Ng"][ax] += g[1]
        out["KF"][ax] += f[0] * SIDES[w]
        out["NF"][ax] += f[1] * SIDES[w]
    return out


def geometry(car):
    g = car.data.general
    return g.mass, g.wheelbase, g.cg_to_front_axle, g.cg_to_rear_axle


def balance(car, C, Gy=(0.0, 0.0), Gn=0.0, N=(0.0, 0.0)):
    """U from Y_i = C_i A_i + Gy_i, Y_f + Y_r = m, l1 Y_f − l2 Y_r + N_f A_f + N_r A_r + Gn = 0 (Cramer)."""
    m, L, l1, l2 = geometry(car)
    M = np.array([[C[0], C[1]], [l1 * C[0] + N[0], -l2 * C[1] + N[1]]])
    b = np.array([m - Gy[0] - Gy[1], -l1 * Gy[0] + l2 * Gy[1] - Gn])
    A = np.linalg.solve(M, b)
    return A[0] - A[1]


def test_cornering_alone_is_the_bicycle_model():
    m, L, l1, l2 = geometry(CAR)
    c = lat.cornering_stiffness(CAR)
    b = us.understeer_breakdown(CAR, ("cornering",))
    # 1e-5: tires.characteristics differentiates with a step of 1e-5 rad, the breakdown with 1e-4 (the
    # slope's O(h²) truncation and round-off differ by ~2e-6)
    assert b.gradient == pytest.approx(m / L * (l2 / c.front - l1 / c.rear), rel=1e-5)  # Gillespie ch. 6
    plain = lat.bicycle_model(CAR, terms=("cornering",))
    assert lat.understeer_gradient(plain) == pytest.approx(b.gradient, rel=REL)


def test_aligning_moment_closed_form():
    # Mz = −t Y per axle (t the pneumatic trail): (l1 − t_f) Y_f = (l2 + t_r) Y_r, so
    # U = m/L' ((l2 + t_r)/C_f − (l1 − t_f)/C_r), L' = L − t_f + t_r (Milliken ch. 5)
    m, L, l1, l2 = geometry(CAR)
    s = axle_sums(CAR)
    tf, tr = -s["N"][0] / s["C"][0], -s["N"][1] / s["C"][1]
    assert 0.01 < tf < 0.05 and 0.01 < tr < 0.05  # a passenger-car tire's trail: centimetres
    lp = L - tf + tr
    hand = m / lp * ((l2 + tr) / s["C"][0] - (l1 - tf) / s["C"][1])
    assert us.understeer_breakdown(CAR, ("cornering", "aligning")).gradient == pytest.approx(hand, rel=REL)


def test_static_camber_changes_the_cornering_stiffness():
    m, L, l1, l2 = geometry(CAR)
    s = axle_sums(CAR, static_camber=True)
    hand = m / L * (l2 / s["C"][0] - l1 / s["C"][1])
    assert us.understeer_breakdown(CAR, ("cornering", "static_camber")).gradient == pytest.approx(hand, rel=REL)


def roll_gradient_by_hand(car, compliance):
    """M h / (K_f + K_r − M h g) from the data: springs k t²/2, bar (G I0/Lb/lb²) t², tires kt t²/2."""
    d, g = car.derived, car.data.general
    L = g.wheelbase
    hf, hr = d.roll_center_height_front, d.roll_center_height_rear
    mh = d.sprung_mass * (d.sprung_cg_height - (hf + (hr - hf) * d.sprung_cg_to_front_axle / L))
    k = 0.0
    for axle, t, hrc, mu in (("front", g.track_front, hf, g.unsprung_mass_front),
                             ("rear", g.track_rear, hr, g.unsprung_mass_rear)):
        sp = getattr(car.data.suspension, axle)
        tire = getattr(car.data.tire, axle)
        fz = d.static_wheel_loads[0 if axle == "front" else 2]
        mh += 2 * mu * (tire.unloaded_radius - fz / tire.vertical_stiffness - hrc)
        bar = 0.0 if sp.anti_roll_bar_lever is None else sp.anti_roll_bar_torsional_stiffness / sp.anti_roll_bar_lever ** 2
        ks = sp.spring_rate * t ** 2 / 2 + bar * t ** 2
        kt = tire.vertical_stiffness * t ** 2 / 2
        k += ks * kt / (ks + kt) if compliance else ks
    return mh / (k - mh * G)


@pytest.mark.parametrize("compliance", [False, True])
def test_roll_gradient_closed_form(compliance):
    assert roll.roll_gradient(CAR, compliance) == pytest.approx(roll_gradient_by_hand(CAR, compliance), rel=1e-12)


def test_tire_compliance_raises_the_roll_gradient():
    # tires in series soften the roll: compact car 18-21 % more roll than with rigid tires
    ratio = roll.roll_gradient(CAR) / roll.roll_gradient(CAR, compliance=False)
    assert 1.1 < ratio < 1.3


def test_load_transfer_closed_form():
    # ΔFz t = K φ' + Y h_rc K_t/(K_s + K_t) per axle (Gillespie ch. 6, tires in series)
    g, d = CAR.data.general, CAR.derived
    k = roll.roll_stiffness(CAR)
    phi = roll.roll_gradient(CAR)
    yf, yr = 700.0, 500.0
    front, rear = roll.load_transfer_per_ay(CAR, yf, yr)
    assert front == pytest.approx((k.front * phi + yf * d.roll_center_height_front * k.tire_front
                                   / (k.suspension_front + k.tire_front)) / g.track_front, rel=1e-12)
    assert rear == pytest.approx((k.rear * phi + yr * d.roll_center_height_rear * k.tire_rear
                                  / (k.suspension_rear + k.tire_rear)) / g.track_rear, rel=1e-12)


def test_roll_camber_closed_form():
    # γ = γ0 + φ on every wheel: Y_i = C_i A_i + Kγ_i φ', camber moment Σ Nγ φ' in the yaw balance
    # (without 'compliance' the tires are rigid in roll)
    phi = roll.roll_gradient(CAR, compliance=False)
    s = axle_sums(CAR)
    hand = balance(CAR, s["C"], Gy=(s["Kg"][0] * phi, s["Kg"][1] * phi), Gn=(s["Ng"][0] + s["Ng"][1]) * phi)
    b = us.understeer_breakdown(CAR, ("cornering", "roll_camber"))
    assert b.gradient == pytest.approx(hand, rel=REL)
    assert b.contributions["roll_camber"] > 0  # the wheels lean out of the turn with the body: understeer


def test_load_transfer_term_closed_form():
    # roll centres on the ground: λ = K φ'/t per axle; ΔFy = Σ s (∂Fy/∂Fz) λ, ΔMz = Σ s (∂Mz/∂Fz) λ
    # (first order: the left and right static inclinations have opposite signs)
    g = FLAT.data.general
    k, phi = roll.roll_stiffness(FLAT, False), roll.roll_gradient(FLAT, False)  # rigid tires: no 'compliance'
    lam = (k.front * phi / g.track_front, k.rear * phi / g.track_rear)
    s = axle_sums(FLAT, static_camber=True)
    hand = balance(FLAT, s["C"], Gy=(s["KF"][0] * lam[0], s["KF"][1] * lam[1]),
                   Gn=s["NF"][0] * lam[0] + s["NF"][1] * lam[1])
    b = us.understeer_breakdown(FLAT, ("cornering", "static_camber", "load_transfer"))
    assert b.gradient == pytest.approx(hand, rel=REL)
    assert b.load_transfer_front == pytest.approx(lam[0], rel=1e-12)


def test_gradient_at_a_lateral_acceleration_tends_to_the_linear_one():
    # the tangent of the nonlinear steady turn (the tires' own forces) at a small a_y is the linear result
    # (the difference is O(a²): 1e-3 relative at 0.02 m/s²)
    linear = us.understeer_breakdown(CAR).gradient
    assert us.understeer_breakdown(CAR, lateral_acceleration=0.02).gradient == pytest.approx(linear, rel=1e-3)
    # degressive tires (in slip, load and camber): the front-heavy car understeers more as a_y grows
    assert us.understeer_breakdown(CAR, lateral_acceleration=2.0).gradient > 1.05 * linear


def test_rolling_resistance_term_closed_form():
    # outer wheel's larger f Fz with an open differential: yaw moment −f Σ t λ (against the turn)
    v = 20.0
    r = FLAT.data.resistances
    f = r.rolling_resistance_f0 + r.rolling_resistance_fv * v ** 2
    k, phi = roll.roll_stiffness(FLAT, False), roll.roll_gradient(FLAT, False)
    moment = -f * (k.front * phi + k.rear * phi)  # Σ t λ = Σ K φ'
    s = axle_sums(FLAT)
    b = us.understeer_breakdown(FLAT, ("cornering", "rolling_resistance"), speed=v)
    assert b.gradient == pytest.approx(balance(FLAT, s["C"], Gn=moment), rel=REL)


def test_tractive_force_term_closed_form():
    # front drive: the front tires' Fx = drag + f W_r, turned by δ = L/v² + A_f − A_r (per a_y):
    # C_f A_f + Fx (L/v² + A_f − A_r) + C_r A_r = m and l1 (C_f A_f + Fx (...)) − l2 C_r A_r = 0
    v = 20.0
    m, L, l1, l2 = geometry(CAR)
    r = CAR.data.resistances
    f = r.rolling_resistance_f0 + r.rolling_resistance_fv * v ** 2
    fx = 0.5 * r.air_density * r.drag_coefficient * r.frontal_area * v ** 2 + f * CAR.derived.static_axle_load_rear
    s = axle_sums(CAR)
    cf, cr = s["C"]
    M = np.array([[cf + fx, cr - fx], [l1 * (cf + fx), -l1 * fx - l2 * cr]])
    A = np.linalg.solve(M, [m - fx * L / v ** 2, -l1 * fx * L / v ** 2])
    b = us.understeer_breakdown(CAR, ("cornering", "tractive_force"), speed=v)
    assert b.gradient == pytest.approx(A[0] - A[1], rel=REL)


def test_breakdown_adds_up_and_the_bicycle_model_carries_it():
    b = us.understeer_breakdown(CAR, us.TERMS, speed=60 / 3.6)
    assert sum(b.contributions.values()) == pytest.approx(b.gradient, rel=1e-12)
    assert tuple(b.contributions) == us.TERMS
    # the default bicycle model's effective stiffnesses give the default terms' gradient
    model = lat.bicycle_model(CAR)
    # (its 'cornering' stiffness is tires.characteristics', differenced with another step: REL)
    assert lat.understeer_gradient(model) == pytest.approx(us.understeer_breakdown(CAR).gradient, rel=REL)
    assert model.terms == us.DEFAULT_TERMS


def test_dugoff_tires_have_only_the_cornering_term():
    # the Dugoff model has no aligning moment, camber thrust or load sensitivity of C_α
    city = vdlab.load_vehicle("city_car")
    b = us.understeer_breakdown(city)
    for term, du in b.contributions.items():
        if term not in ("cornering",) + us.KC_TERMS:  # the K&C terms are the suspension's: roll and compliance
            assert du == pytest.approx(0.0, abs=1e-9 * abs(b.gradient))   # steer act through C_α alone
    assert b.contributions["roll_steer"] > 0.0 and b.contributions["force_compliance"] > 0.0


def test_bad_terms_are_named():
    with pytest.raises(InputError, match="unknown term 'camber'"):
        us.understeer_breakdown(CAR, ("cornering", "camber"))
    with pytest.raises(InputError, match="'cornering'"):
        us.understeer_breakdown(CAR, ("aligning",))
    with pytest.raises(InputError, match="speed"):
        lat.bicycle_model(CAR, terms=us.TERMS)
    with pytest.raises(InputError, match="lateral_acceleration"):
        us.understeer_breakdown(CAR, lateral_acceleration=-1.0)
    assert math.isfinite(us.understeer_breakdown(CAR, "cornering").gradient)
