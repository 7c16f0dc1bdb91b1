"""Traction control (vdlab.model.traction): the slip band on a μ = 0.3 launch, the brake on a spinning wheel on
μ-split, the 0-100 km/h time and the gradeability against analysis.performance with and without it, and a
quiet controller at rest and in reverse."""

import numpy as np
import pytest

import vdlab
from vdlab.analysis import performance as perf
from vdlab.maneuvers.open_loop import OpenLoop
from vdlab.maneuvers.standard import run
from vdlab.params.schema import kc_off
from vdlab.model.traction import drive_slip, tcs_brake_pressure, tcs_engine_reduction
from vdlab.road.map import RoadMap

TCS_CHANNELS = ["tcs_active", "tcs_slip", "tcs_torque_reduction"] + [f"tcs_pressure_{w}" for w in ("fl", "fr", "rl",
                                                                                                 "rr")]


def test_slip_and_control_laws_by_hand():
    """Drive slip (ωR - v)/max(|v|, v_min), positive spinning in the drive direction, reverse included; the PI
    reduction's first step K_p e + K_i T e; the brake's integral on the slip difference beyond the band."""
    assert drive_slip(11.0, 0.3, 3.0, 1.0, 3.0) == pytest.approx(0.1)
    assert drive_slip(11.0, 0.3, 1.0, 1.0, 3.0) == pytest.approx(2.3 / 3.0)  # below v_min: the slip speed / v_min
    assert drive_slip(-11.0, 0.3, -3.0, -1.0, 3.0) == pytest.approx(0.1)  # reverse: spinning backwards
    assert tcs_engine_reduction(0.0, 0.04, 0.0, 0.05, 2.0, 10.0, 0.01) == 0.0  # inside the band: idle
    assert tcs_engine_reduction(0.0, 0.2, 0.0, 0.05, 2.0, 10.0, 0.01) == pytest.approx(2.0 * 0.2 + 10 * 0.01 * 0.2)
    assert tcs_engine_reduction(0.99, 5.0, 0.0, 0.05, 2.0, 10.0, 0.01) == 1.0  # clipped
    assert tcs_brake_pressure(0.0, 0.5, 0.45, 0.05, 10.0, 0.01, 0.6, True) == 0.0  # both spin alike: no brake
    assert tcs_brake_pressure(0.0, 0.5, 0.0, 0.05, 10.0, 0.01, 0.6, True) == pytest.approx(10 * 0.01 * 0.45)
    assert tcs_brake_pressure(0.0, 0.5, 0.0, 0.05, 10.0, 0.01, 0.6, False) == 0.0  # no throttle: no drive slip
    assert tcs_brake_pressure(0.59, 2.0, 0.0, 0.05, 10.0, 0.01, 0.6, True) == 0.6


def _launch(car, tcs, mu=0.3, gear=1.0, speed=3.0, duration=3.0, throttle=1.0, road=None):
    man = OpenLoop(throttle=throttle, gear=gear, initial_speed=speed, road_friction=mu, duration=duration,
                   initial_gear=int(gear), name="launch")
    return vdlab.simulate(car.with_changes({"brakes.tcs_enabled": tcs}), man, road=road).df.reset_index()


@pytest.fixture(scope="module")
def low_mu(car):
    """μ = 0.3, full throttle in first gear from 3 m/s, 3 s, with and without the traction control (a rolling
    launch: from rest the idle governor holds the engine above the wheel speed the target slip allows, where a
    driver slips the clutch)."""
    return {tcs: _launch(car, tcs) for tcs in (True, False)}


def test_tcs_holds_the_driven_slip_in_its_band_on_low_friction(car, low_mu):
    """After the first 0.5 s (the engine's torque has come down from full load), the slip the controller measures stays
    inside target ± band (0.10 ± 0.05) for 95 % of the samples and its mean near the target; the car accelerates
    near the adhesion limit (F_adh - f0 W)/(m δ_1) (front drive, performance.adhesion_limit, Wong §3.1; aerodynamic
    drag below 10 N at these speeds) within 15 % (the tire's peak at κ ≈ 0.1 against the theory's μ, the slip band's
    spread), where without the control the wheels spin far beyond the tire's peak (slip ratio above 1) and it
    accelerates less."""
    br = car.data.brakes
    d = low_mu[True]
    late = d["time"] > 0.5
    s = d["tcs_slip"][late]
    inside = ((s > br.tcs_slip_target - br.tcs_slip_band) & (s < br.tcs_slip_target + br.tcs_slip_band)).mean()
    assert inside >= 0.95
    assert abs(s.mean() - br.tcs_slip_target) < br.tcs_slip_band
    assert d["tcs_torque_reduction"][late].min() > 0.0  # the engine torque is held down throughout
    g = car.data.general
    weight = g.mass * 9.81
    rolling = car.data.resistances.rolling_resistance_f0 * weight
    a_limit = (perf.adhesion_limit(car, 0.3) - rolling) / (g.mass * perf.rotating_mass_factor(car, 1))
    a_run = (d["vx"].iloc[-1] - d["vx"][late].iloc[0]) / (d["time"].iloc[-1] - d["time"][late].iloc[0])
    assert a_run == pytest.approx(a_limit, rel=0.15)
    off = low_mu[False]
    assert off["slip_ratio_fl"][late].min() > 1.0
    a_off = (off["vx"].iloc[-1] - off["vx"][late].iloc[0]) / (off["time"].iloc[-1] - off["time"][late].iloc[0])
    # spinning, the tire gives its sliding friction, 0.71 / 1.05 = 0.68 of its peak at κ = 1 (the tire_mu fixture
    # of tests/maneuvers/test_standard_closed_loop.py); 0.85 leaves room for the recovery as κ falls
    assert a_off < 0.85 * a_run
    assert np.all(off[TCS_CHANNELS].to_numpy() == 0.0)  # off: the controller's channels stay at 0


def test_tcs_brakes_the_spinning_wheel_on_split_friction(car):
    """μ 0.2 left, 1.0 right, open differential: the controller brakes the left (spinning) wheel, so the open
    differential passes the brake torque on to the gripping wheel: the car gains at least twice the speed it gains
    without it (then both wheels carry the low side's sliding friction, 2 × 0.2 × 0.68 of the peak, against 0.2 + up
    to 1.0 with the brake), and less than on μ = 1 under both sides (the ceiling)."""
    road = RoadMap.from_stations(s=[0.0, 300.0], friction_left=[0.2, 0.2], friction_right=[1.0, 1.0])
    on, off = (_launch(car, tcs, mu=1.0, duration=1.2, road=road) for tcs in (True, False))
    assert on["tcs_pressure_fl"].max() > 0.2
    # the brake also passes the left wheel's spin to the right one for an instant (the open differential), which
    # the controller catches; over the run the low side takes the brake
    assert on["tcs_pressure_fl"].mean() > 5.0 * on["tcs_pressure_fr"].mean()
    dry = _launch(car, True, mu=1.0, duration=1.2)
    gain_on, gain_off, gain_dry = (r["vx"].iloc[-1] - 3.0 for r in (on, off, dry))
    assert 2.0 * gain_off < gain_on < gain_dry


def test_tcs_quiet_at_rest_and_controls_in_reverse(car):
    """In first gear without throttle the idling engine creeps the car (its wheels turn faster than it at first): the
    controller never acts, as there is no torque to reduce and no spin difference to brake; in neutral the car stays
    put (no motion from nothing). A full-throttle reverse start on μ = 0.3 spins the wheels backwards: the
    controller cuts the torque, the car moves backwards and everything stays finite."""
    creep = _launch(car, True, speed=0.0, duration=1.0, throttle=0.0)
    assert np.all(creep[TCS_CHANNELS[:1] + TCS_CHANNELS[2:]].to_numpy() == 0.0)
    rest = _launch(car, True, gear=0.0, speed=0.0, duration=1.0, throttle=0.0)
    assert np.all(rest[TCS_CHANNELS[:1] + TCS_CHANNELS[2:]].to_numpy() == 0.0)
    assert np.abs(rest["tcs_slip"]).max() < 1e-12  # the measured slip at rest: rounding of ω R - v = 0
    assert np.abs(rest["vx"]).max() < 0.01
    back = _launch(car, True, gear=-1.0, speed=0.0, duration=2.0)
    assert np.all(np.isfinite(back.to_numpy(dtype=float)))
    assert back["tcs_torque_reduction"].max() > 0.3 and back["vx"].iloc[-1] < -0.5


@pytest.mark.parametrize("tcs", [True, False])
def test_acceleration_0_100_against_the_theory(car, tcs):
    """analysis.performance.acceleration_run launches at the adhesion limit (μ = 1, mass factor δ_k) and shifts
    instantly. With the traction control the run lies between the theory and the theory plus the two
    shifts' 0.3 s drive interruptions plus 0.1 s (the launch clutch), and beats it slightly there because the
    tire's peak μ_x (1.05 near κ = 0.1) exceeds the theory's μ = 1; without it the launch spins the front
    wheels and the run takes 9.13 s (docs/theory/performance.md; 9.15 s before the library's K&C data), 0.3 s
    (the spinning launch's loss in 0-20 km/h, same page) more than with it."""
    m = run("acceleration_0_100", car.with_changes({"brakes.tcs_enabled": tcs})).metrics
    theory, t = m["theory_time"], m["acceleration_time"]
    assert m["shifts"] == 2.0
    if tcs:
        assert theory <= t <= theory + 2 * 0.3 + 0.1
    else:
        assert t == pytest.approx(9.133, abs=0.005)
        on = run("acceleration_0_100", car.with_changes({"brakes.tcs_enabled": True})).metrics
        assert t - on["acceleration_time"] > 0.3


def test_gradeability_against_the_adhesion_limit(car):
    """The adhesion limit of the front axle on the grade, tan θ = (μ l2/L − f0)/(1 + μ h/L) = 0.496 at μ = 1
    (Wong §3.4), is a holding limit; the pass criterion (90 % of 15 km/h within 10 s) needs a reserve to
    accelerate, and the driver's launch clutch slips at the limit. With the traction control the search
    finds at least 65 % of the holding limit (0.34 measured) and 0.04 more than without it, whose spinning
    launch passes 0.288 (docs/theory/performance.md). The soft fore-aft bushings of the K&C data cost the
    control some of it: the wheel-centre compliance lengthens the tire's longitudinal relaxation (σ + C_κ c_x,
    Pacejka §7.2) and so slows the tire's answer to the controller at creeping speed; with the K&C data off
    the same control passes 0.39, at least 75 % of the limit."""
    limit = perf.adhesion_gradient(car, 1.0)
    on = run("gradeability", car.with_changes({"brakes.tcs_enabled": True})).metrics["max_grade"]
    off = run("gradeability", car.with_changes({"brakes.tcs_enabled": False})).metrics["max_grade"]
    stiff = run("gradeability", car.with_changes({**kc_off(), "brakes.tcs_enabled": True})).metrics["max_grade"]
    assert off == pytest.approx(0.288, abs=0.005)
    assert 0.65 * limit <= on <= limit
    assert on >= off + 0.04
    assert 0.75 * limit <= stiff <= limit
