"""Straight braking and heave with K&C data against hand calculations (kinematics.py).

The compact hatchback brakes from 20 m/s at a pedal of 0.25 (below the proportioning valve's knee: each front
wheel's brake torque is 0.25 × max_torque_front / 2), ramped in over 0.2 s; the quantities are read at 2 s,
in the steady deceleration (the body's pitch has settled to within 1 % of its change by then).

- braking compliance steer: each front wheel's toe changes by c_δX Fx (Gillespie ch. 6), with the hand
  calculation's Fx from the wheel's spin balance I_w ω̇ = −T_b − Fx R_e − f₀ Fz R_e at ω̇ = a_x/R_e;
  toe-in of one front wheel alone yaws the car to that wheel's opposite side (a left wheel toeing in
  steers to the right);
- anti-dive and anti-lift from the curves' slopes: the side-view slopes dx/dz jack each wheel by −F_xb dx/dz
  of the force along the (pitched) body's x axis (Milliken ch. 17; Gillespie ch. 7), so the springs carry
  that much less and the travel changes by F_xb dx/dz / k (the tire loads, set by the deceleration, stay);
  the body's pitch changes by the difference of the axles' travels over the wheelbase. The equivalent bars
  (dx/dz = ±h_lb/l_lb) give the same run;
- the track change's scrub: in heave the contact points move outwards by dy/dz ż, the tire's lateral
  deflection grows at that velocity (contact-point relaxation dv/dt = v_sy − |V| v/σ, Pacejka TVD §7.2) and
  its force (Fy = −C α, ISO) points inwards, against the movement.
"""

import numpy as np
import pytest

import vdlab

from vdlab.docs_gen import record_validation
from vdlab.model.equilibrium import default_inputs, evaluate_rhs, initial_state
from vdlab.model.pack import pack_vehicle
from vdlab.model.state import X_TIRE_V, X_ZU_DOT
from vdlab.params.schema import kc_cleared
from vdlab.sim.channels import channel_index as ci
from vdlab.sim.inputs import IN_BRAKE, IN_GEAR, IN_ROAD_FRICTION, N_INPUTS
from vdlab.sim.loop import simulate_arrays

DT = 1e-3
V0 = 20.0
PEDAL = 0.25
T_END = 2.0
C_TOE = -2e-6  # rad/N: toe-in under braking (0.11 deg per kN), a compliance-steer-stable front axle
WHEELS = ("fl", "fr", "rl", "rr")


@pytest.fixture(scope="module")
def car():
    """The compact hatchback with its K&C data cleared and switched on (kc_cleared): the K&C below alone."""
    return vdlab.load_vehicle("compact_hatchback").with_changes(kc_cleared())


def braking(vehicle):
    """The channels' last row of the braking run (10 Hz output)."""
    model = pack_vehicle(vehicle)
    n = int(round(T_END / DT)) + 1
    t = np.arange(n) * DT
    u = np.zeros((N_INPUTS, n))
    u[IN_BRAKE] = PEDAL * np.clip(t / 0.2, 0.0, 1.0)
    u[IN_GEAR] = 0
    u[IN_ROAD_FRICTION] = 1.0
    x0 = initial_state(model, V0, 0, inputs=u[:, 0])
    ch, reason, _ = simulate_arrays(model, x0, u, DT, DT, T_END, 10.0)
    assert reason == "end"
    return ch[-1]


def test_braking_compliance_steer_is_the_compliance_times_the_hand_calculated_force(car):
    kc = car.with_changes({"suspension.front.longitudinal_force_compliance_steer": C_TOE})
    row = braking(kc)
    b, tp = car.data.brakes, car.data.tire.front
    for w in ("fl", "fr"):
        re, fz = row[ci(f"rolling_radius_{w}")], row[ci(f"fz_{w}")]
        t_b = PEDAL * b.max_torque_front / 2
        wheel_accel = row[ci("ax")] / re  # the wheel decelerates with the car (no lock at this pedal)
        fx_hand = -(t_b + tp.wheel_inertia * wheel_accel + car.data.resistances.rolling_resistance_f0 * fz * re) / re
        toe_hand = C_TOE * fx_hand
        toe = row[ci(f"toe_{w}")] - kc.data.suspension.corner(w).static_toe
        # 2 %: the hand calculation leaves out the rolling resistance's speed term (fv v², 0.3 % of the force),
        # the driveline's spin inertia on the front wheels, the kernel's combined-slip and transient details
        record_validation("straight braking, pedal 0.25 from 20 m/s", f"braking compliance toe {w.upper()}",
                          toe_hand, toe, 0.02, "asked; the hand force leaves out fv v² and the driveline",
                          unit="rad", relative=True)
        assert toe == pytest.approx(toe_hand, rel=0.02)
        assert toe == pytest.approx(C_TOE * row[ci(f"fx_{w}")], rel=1e-9)  # the model's own force, exactly
    # one front wheel toeing in (the left): the car yaws to the right
    one = braking(car.with_changes({"suspension.fl.longitudinal_force_compliance_steer": C_TOE}))
    assert one[ci("yaw_rate")] < -1e-3 and abs(row[ci("yaw_rate")]) < 1e-9


def test_anti_dive_from_the_curve_slopes_is_the_hand_calculation_and_the_equivalent_bars(car):
    sp = car.data.suspension
    slope_f = sp.front.longitudinal_bar_height / sp.front.longitudinal_bar_length  # dx/dz front: anti-dive
    slope_r = -sp.rear.longitudinal_bar_height / sp.rear.longitudinal_bar_length  # rear: anti-lift
    none = car.with_changes({"suspension.front.longitudinal_bar_height": 0.0,
                             "suspension.rear.longitudinal_bar_height": 0.0})
    curves = none.with_changes({"suspension.front.longitudinal_wheel_movement": slope_f,
                                "suspension.rear.longitudinal_wheel_movement": slope_r})
    base, bars, curved = braking(none), braking(car), braking(curves)
    travel = {}
    for axle, wheel, slope, k in (("front", "fl", slope_f, sp.front.spring_rate),
                                  ("rear", "rl", slope_r, sp.rear.spring_rate)):
        # the path is fixed in the pitched body: the tire force along the body's x and z axes (pitch θ nose
        # down), F_xb = Fx cos θ − Fz sin θ, F_zb = Fz cos θ + Fx sin θ
        def body(row):
            th, fx, fz = row[ci("pitch")], row[ci(f"fx_{wheel}")], row[ci(f"fz_{wheel}")]
            return fx * np.cos(th) - fz * np.sin(th), fz * np.cos(th) + fx * np.sin(th)

        (fxb, fzb), fzb0 = body(curved), body(base)[1]
        # steady travel: the spring carries the tire's body-z force less the jacking −F_xb dx/dz (Milliken
        # ch. 17); the jacking of the transversal bar (the static camber's thrust) is the same in both runs
        hand = (fzb - fzb0 + slope * fxb) / k
        measured = curved[ci(f"suspension_deflection_{wheel}")] - base[ci(f"suspension_deflection_{wheel}")]
        travel[axle] = hand
        # 2 %: the dampers have not quite settled at 2 s (0.6 % of the force change) and the unsprung weight
        # along the path (m_u g sin θ dx/dz, 0.4 %) is left out of the hand calculation
        record_validation("straight braking, pedal 0.25 from 20 m/s", f"anti-{'dive' if axle == 'front' else 'lift'} "
                          "travel change from the curve slope", hand, measured, 0.02,
                          "2 %: unsettled dampers, the unsprung weight along the path", unit="m", relative=True)
        assert measured == pytest.approx(hand, rel=0.02)
    dpitch_hand = (travel["front"] - travel["rear"]) / car.data.general.wheelbase  # pitch nose down: z_f − z_r
    dpitch = curved[ci("pitch")] - base[ci("pitch")]
    assert dpitch < 0.0  # anti-dive and anti-lift: less nose-down pitch
    assert dpitch == pytest.approx(dpitch_hand, rel=0.03)  # 3 %: the travels' 2 %, the tires' own deflection
    # the curves and the equivalent bars: the same pitch within the path's moving of the contact points
    assert curved[ci("pitch")] == pytest.approx(bars[ci("pitch")], rel=0.01)


def test_a_track_change_scrubs_the_tire_against_its_movement(car):
    # heave into bump at ż from the rolling equilibrium: the contact points move outwards by dy/dz ż; the
    # tire's lateral deflection rate grows by that velocity (dv/dt = v_sy − |V| v/σ), a slip angle whose
    # force (Fy = −C α, ISO) points inwards
    dy_dz, zd, speed = 0.2, 0.1, 20.0
    side = np.array([1.0, -1.0, 1.0, -1.0])
    for slope, expected in ((dy_dz, side * dy_dz * zd), (0.0, np.zeros(4))):
        model = pack_vehicle(car.with_changes({"suspension.front.track_change": slope,
                                               "suspension.rear.track_change": slope}))
        u = default_inputs(4)
        x = initial_state(model, speed, 4, inputs=u)
        still, _ = evaluate_rhs(model, x, u)
        x[X_ZU_DOT:X_ZU_DOT + 4] = zd
        heave, _ = evaluate_rhs(model, x, u)
        # the wheel's y axis is the body's to the static toe and the equilibrium's pitch (cos − 1 < 1e-6):
        # 1e-8 m/s of 0.02
        assert heave[X_TIRE_V:X_TIRE_V + 4] - still[X_TIRE_V:X_TIRE_V + 4] == pytest.approx(expected, abs=1e-8)
