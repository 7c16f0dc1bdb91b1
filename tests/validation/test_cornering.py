"""Steady cornering: linear bicycle model, roll gradient, symmetry.

Runs: constant steering-wheel angle (ramped in over 1 s, then held), constant
throttle that balances the straight-running resistances at 60 km/h in 4th
gear; quantities are read after 6 s, when yaw rate and roll have settled
(the speed drifts by less than 0.1 m/s per second; the theory uses the speed
actually reached).
"""

import numpy as np
import pytest

from vdlab.analysis.roll import roll_gradient
from vdlab.analysis.understeer import TERMS, understeer_breakdown
from vdlab.docs_gen import record_validation
from vdlab.model.equilibrium import initial_state
from vdlab.model.pack import pack_vehicle
from vdlab.params.derived import G
from vdlab.sim.channels import channel_index as ci
from vdlab.sim.inputs import IN_GEAR, IN_ROAD_FRICTION, IN_STEERING_WHEEL, IN_THROTTLE, N_INPUTS
from vdlab.sim.loop import simulate_arrays

DT = 1e-3
V0 = 60 / 3.6
GEAR = 4
T_END = 7.0


def steady_turn(model, delta_h, throttle=0.14, gear=GEAR):
    n = int(round(T_END / DT)) + 1
    t = np.arange(n) * DT
    u = np.zeros((N_INPUTS, n))
    u[IN_STEERING_WHEEL] = delta_h * np.clip(t, 0.0, 1.0)
    u[IN_THROTTLE] = throttle
    u[IN_GEAR] = gear
    u[IN_ROAD_FRICTION] = 1.0
    x0 = initial_state(model, V0, gear, inputs=u[:, 0])
    ch, reason, _ = simulate_arrays(model, x0, u, DT, DT, T_END, 50.0)
    assert reason == "end"
    return ch


@pytest.fixture(scope="module")
def left(model):
    return steady_turn(model, np.radians(11.0))  # a_y ≈ 1 m/s²


@pytest.fixture(scope="module")
def left_small(model):
    return steady_turn(model, np.radians(5.0))  # a_y ≈ 0.5 m/s²


@pytest.fixture(scope="module")
def right(model):
    return steady_turn(model, -np.radians(11.0))


def last(ch, name):
    return ch[-1, ci(name)]


def excess(car, ch):
    """δ − L/R with δ = δ_H/i_s (the mean road-wheel angle) and R = v/r: the understeer part of the steer."""
    return last(ch, "steering_wheel_angle") / car.data.steering.ratio - \
        car.data.general.wheelbase * last(ch, "yaw_rate") / last(ch, "vx")


def test_linear_bicycle_model(car, left, left_small):
    """Yaw gain and understeer gradient against the extended linear theory (ISO 4138 quantities).

    The plain bicycle model U0 = m/L (l2/Cf − l1/Cr) misses effects the full model has;
    :func:`vdlab.analysis.understeer.understeer_breakdown` adds them, every term of
    :data:`~vdlab.analysis.understeer.TERMS` at the speed reached. The gradient between two steady
    runs (a_y ≈ 0.5 and 1 m/s², ISO 4138) is compared with the theory's tangent at the mid level (the
    secant of a smooth curve: the difference is O(Δa²), < 0.1 %). The asked bound is 5 %.
    """
    g = car.data.general
    L, i_s = g.wheelbase, car.data.steering.ratio
    v, r, ay = last(left, "vx"), last(left, "yaw_rate"), last(left, "ay")
    ay_small = last(left_small, "ay")
    assert 0.9 < ay < 2.5 and 0.4 < ay_small < 0.6  # the low lateral accelerations asked for
    a_eff = 0.5 * (ay + ay_small)
    theory = understeer_breakdown(car, TERMS, speed=v, lateral_acceleration=a_eff)
    U_meas, U0 = theory.gradient, theory.contributions["cornering"]
    U_sim = (excess(car, left) - excess(car, left_small)) / (ay - ay_small)  # ISO 4138 gradient
    gain_theory = v / (i_s * (L + U_meas * v ** 2))  # steady yaw-velocity gain (Gillespie ch. 6)
    gain_sim = r / last(left, "steering_wheel_angle")
    err_gain, err_u = gain_sim / gain_theory - 1, U_sim / U_meas - 1
    print(f"yaw gain sim {gain_sim:.5f} theory {gain_theory:.5f} plain {v / (i_s * (L + U0 * v ** 2)):.5f} "
          f"(error {err_gain:+.2%}); U sim {U_sim:.6f} theory {U_meas:.6f} (plain {U0:.6f}) rad/(m/s²) "
          f"(error {err_u:+.2%})")
    reason = ("asked (linear range); left out: tire α-nonlinearity, combined slip, roll-centre migration, "
              "each < 1 %")
    record_validation("steady cornering, 60 km/h, a_y 1 m/s²", "yaw-velocity gain r/δ_H", gain_theory, gain_sim,
                      0.05, reason, unit="1/s", relative=True)
    record_validation("steady cornering, 60 km/h, a_y 0.5-1 m/s²", "understeer gradient U (ISO 4138)", U_meas,
                      U_sim, 0.05, reason, unit="rad/(m/s^2)", relative=True)
    assert gain_sim == pytest.approx(gain_theory, rel=0.05)
    assert U_sim == pytest.approx(U_meas, rel=0.05)
    assert U_sim > U0 > 0  # the added effects are understeering here


def test_roll_gradient(car, left):
    """φ/a_y = M h/(K_f + K_r − M h g) with the tires in series with the springs (analysis.roll)."""
    grad_sim = last(left, "roll") / last(left, "ay")
    grad_theory = roll_gradient(car)
    rigid = roll_gradient(car, compliance=False)
    print(f"roll gradient sim {np.degrees(grad_sim) * G:.4f} deg/g theory {np.degrees(grad_theory) * G:.4f} "
          f"(error {grad_sim / grad_theory - 1:+.2%}; rigid tires {grad_sim / rigid - 1:+.2%})")
    # 5 % (asked): the roll centres move with the tire deflection and the body heave (jacking)
    record_validation("steady cornering, 60 km/h, a_y 1 m/s²", "roll gradient φ/a_y", grad_theory, grad_sim, 0.05,
                      "asked; the roll centres move with tire deflection and body heave", unit="rad/(m/s^2)",
                      relative=True)
    assert grad_sim == pytest.approx(grad_theory, rel=0.05)


def balancing_throttle(car, v):
    """The highest gear turning the engine above 160 rad/s at ``v`` and the throttle whose torque meets the
    level-road resistance there (analysis.performance, the model's curve and radius)."""
    from vdlab.analysis import performance as perf
    from vdlab.params.derived import drag_line, full_load_curve

    tr = car.data.transmission
    r = perf.wheel_radius(car)
    gear = max(k for k in range(1, len(tr.gear_ratios) + 1)
               if v * tr.gear_ratios[k - 1] * tr.final_drive_ratio / r > 160.0)
    i = tr.gear_ratios[gear - 1] * tr.final_drive_ratio
    we = v * i / r
    need = float(perf.driving_resistance(car, v)) * r / (i * tr.efficiencies[gear - 1])
    b = drag_line(car.data.engine)
    drag = b[0] + b[1] * we
    return gear, (need - drag) / (float(full_load_curve(car.data.engine)(we)) - drag)


@pytest.mark.parametrize("name", ["compact_hatchback", "midsize_sedan", "suv", "city_car"])
def test_understeer_of_library_cars_up_to_3_m_s2(name):
    """ISO 4138 gradient between steady turns at a_y ≈ 1 and 2 m/s² (60 km/h, throttle balancing the
    straight-line resistance) against the extended theory with every term, for front-, all-wheel-drive,
    Pacejka '89, Magic Formula and Dugoff cars. Bound: 5 % of U or 0.04 deg/g, whichever is larger
    (measured 0.4-3 %; left out: Ackermann toe with load-sensitive tires, roll-centre migration, the
    drift of the speed, each ~0.01 deg/g, which is large relative to the U of a near-neutral car)."""
    import vdlab
    from vdlab.analysis.lateral import bicycle_model, understeer_gradient

    car = vdlab.load_vehicle(name)
    model = pack_vehicle(car)
    gear, throttle = balancing_throttle(car, V0)
    L, i_s = car.data.general.wheelbase, car.data.steering.ratio
    u_guess = understeer_gradient(bicycle_model(car))
    runs = [steady_turn(model, i_s * (L * a / V0 ** 2 + u_guess * a), throttle, gear) for a in (1.0, 2.0)]
    (a1, a2), (e1, e2) = [last(c, "ay") for c in runs], [excess(car, c) for c in runs]
    assert 0.9 < a1 < 1.1 and 1.8 < a2 < 2.2
    u_sim = (e2 - e1) / (a2 - a1)
    v = 0.5 * (last(runs[0], "vx") + last(runs[1], "vx"))
    theory = understeer_breakdown(car, TERMS, speed=v, lateral_acceleration=0.5 * (a1 + a2))
    deg_g = 180 / np.pi * G
    print(f"{name}: U sim {u_sim * deg_g:.3f} theory {theory.gradient * deg_g:.3f} plain "
          f"{theory.contributions['cornering'] * deg_g:.3f} deg/g")
    bound = max(0.05 * abs(theory.gradient), 0.04 / deg_g)
    record_validation(f"steady cornering, {name}, 60 km/h, a_y 1-2 m/s²", "understeer gradient U (ISO 4138)",
                      theory.gradient, u_sim, bound, "5 % or 0.04 deg/g: Ackermann toe with load-sensitive "
                      "tires, roll-centre migration, speed drift", unit="rad/(m/s^2)", relative=False)
    assert abs(u_sim - theory.gradient) < bound


def test_stiffer_springs_roll_less(car, left):
    stiff = car.with_changes({"suspension.front.spring_rate": 40e3, "suspension.rear.spring_rate": 35e3})
    ch = steady_turn(pack_vehicle(stiff), np.radians(10.0))
    assert last(ch, "roll") / last(ch, "ay") < 0.9 * last(left, "roll") / last(left, "ay")


def test_left_and_right_turns_mirror(left, right):
    # mirrored channels: y, yaw, roll, lateral quantities change sign; x, speed, pitch keep it.
    # 1e-6 relative: the model is symmetric up to round-off
    scale = {n: np.abs(left[:, ci(n)]).max() for n in ("y", "yaw", "roll", "ay", "yaw_rate", "vy")}
    worst = max(np.abs(right[:, ci(n)] + left[:, ci(n)]).max() / s for n, s in scale.items())
    print(f"mirror symmetry: largest mirrored difference {worst:.2e} of the channel's peak")
    record_validation("left and right steady turns", "largest mirrored difference / peak", 0.0, worst, 1e-6,
                      "the model is symmetric up to round-off", relative=False)
    for n, s in scale.items():
        np.testing.assert_allclose(right[:, ci(n)], -left[:, ci(n)], atol=1e-6 * s)
    for n in ("x", "vx", "pitch", "z"):
        np.testing.assert_allclose(right[:, ci(n)], left[:, ci(n)], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(right[:, ci("fz_fr")], left[:, ci("fz_fl")], rtol=1e-6)
