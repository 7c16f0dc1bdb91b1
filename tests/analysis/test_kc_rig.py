"""The virtual K&C rig gives back the K&C data the vehicle file holds (the model's own gradients).

The coefficients below are in the schema's typical ranges; the rig measures the model, so the bounce
test's polynomial gradients are exact up to round-off (central differences of a quadratic), the roll test
gives Gillespie's roll steer ε = −bump_steer t/2 and the roll camber 1 + camber_gain t/2 (per body roll,
the wheels on the ground), and the lateral-force test the compliances within the fixed-point error of the
compliance camber (c_γF ∂Fy/∂γ, 0.4 % here): all asked within 1 %.
"""

import numpy as np
import pytest

import vdlab
from vdlab.analysis.kc_rig import kc_curves, kc_rig
from vdlab.errors import InputError
from vdlab.model.equilibrium import default_inputs, initial_state
from vdlab.model.pack import pack_vehicle
from vdlab.model.state import X_ZU
from vdlab.params.schema import kc_cleared

CAR = vdlab.load_vehicle("compact_hatchback").with_changes(kc_cleared())  # its K&C cleared: the data below alone
KC = {"front": {"camber_gain": -0.8, "camber_gain_quadratic": 4.0, "bump_steer": -0.15,
                "lateral_force_compliance_steer": -2e-6, "aligning_moment_compliance_steer": 5e-5,
                "lateral_force_compliance_camber": -1e-6, "aligning_moment_compliance_camber": 3e-5},
      "rear": {"bump_steer": 0.05, "bump_steer_quadratic": -1.5, "lateral_force_compliance_steer": 1e-6,
               "lateral_force_compliance_camber": -2e-6}}
NAMES = ("camber_gain", "camber_gain_quadratic", "bump_steer", "bump_steer_quadratic",
         "lateral_force_compliance_steer", "lateral_force_compliance_camber", "aligning_moment_compliance_steer",
         "aligning_moment_compliance_camber")
TYPICAL = {"camber_gain": 1.0, "camber_gain_quadratic": 10.0, "bump_steer": 0.2, "bump_steer_quadratic": 5.0,
           "lateral_force_compliance_steer": 5e-6, "lateral_force_compliance_camber": 5e-6,
           "aligning_moment_compliance_steer": 2e-4, "aligning_moment_compliance_camber": 5e-5}  # the schema's


@pytest.fixture(scope="module")
def measured():
    car = CAR.with_changes({f"suspension.{a}.{k}": v for a, kv in KC.items() for k, v in kv.items()})
    return car, kc_rig(car)


def test_the_data_comes_back_within_one_percent(measured):
    car, rig = measured
    for name in NAMES:
        for w, wheel in enumerate(("fl", "fr", "rl", "rr")):
            given = getattr(car.data.suspension.corner(wheel), name)
            # 1 % of the value, or of the typical magnitude where the value is zero
            tol = 0.01 * (abs(given) if given else TYPICAL[name])
            assert getattr(rig, name)[w] == pytest.approx(given, abs=tol), (name, wheel)


def test_roll_test_gives_the_textbook_coefficients(measured):
    car, rig = measured
    g = car.data.general
    for w, (axle, t) in enumerate((("front", g.track_front),) * 2 + (("rear", g.track_rear),) * 2):
        sp = car.data.suspension.corner(("fl", "fr", "rl", "rr")[w])
        # the wheels' lean to the ground per body roll, ISO-W: the body's 1 plus the curve's g t/2 (travel t/2 φ)
        # 1e-4: the rig starts from the static equilibrium, whose travel z0 (micrometres) puts the quadratic
        # curves' slope at g + 2 g2 z0, and the travel follows sin φ (sin φ/φ − 1 = −7e-5 at 0.02 rad)
        assert rig.roll_camber[w] == pytest.approx(1.0 + sp.camber_gain * t / 2, abs=1e-4)
        assert rig.roll_steer[w] == pytest.approx(-sp.bump_steer * t / 2, abs=1e-4)  # Gillespie's ε


def test_a_car_without_kc_data_keeps_the_body_camber():
    rig = kc_rig(CAR)
    assert rig.roll_camber == pytest.approx((1.0,) * 4, abs=1e-9)
    for name in NAMES:
        assert getattr(rig, name) == pytest.approx((0.0,) * 4, abs=1e-12), name


@pytest.mark.parametrize("kwargs, field", [({"travel": 0.0}, "travel"), ({"travel": 1e-300}, "travel"),
                                           ({"roll": 0.5}, "roll"), ({"slips": (0.05, 0.05)}, "slips"),
                                           ({"slips": (0.05,)}, "slips"), ({"speed": -1.0}, "speed"),
                                           ({"speed": 1e300}, "speed"), ({"speed": float("nan")}, "speed")])
def test_bad_rig_options_name_the_field(kwargs, field):
    with pytest.raises(InputError) as info:
        kc_rig(CAR, **kwargs)
    assert info.value.problems[0].path == field


def test_a_tire_without_aligning_moment_gives_the_lateral_force_compliance_alone():
    # the city car's Dugoff tires have no pneumatic trail (no aligning moment): the two loadings cannot
    # separate the compliances; the rig gives the lateral-force compliance steer (within 1 %, as above) and
    # NaN for the aligning-moment one, which has no moment to answer here
    city = vdlab.load_vehicle("city_car").with_changes(kc_cleared())
    c_f = -2e-6
    car = city.with_changes({"suspension.front.lateral_force_compliance_steer": c_f,
                             "suspension.front.aligning_moment_compliance_steer": 5e-5})
    rig = kc_rig(car)
    assert rig.lateral_force_compliance_steer[:2] == pytest.approx((c_f, c_f), rel=0.01)
    assert all(x != x for x in rig.aligning_moment_compliance_steer)  # NaN: not separable
    assert all(x != x for x in rig.aligning_moment_compliance_camber)


# the rest of the K&C data (kinematics.py), in the schema's typical ranges; the rig measures each from its
# own channel (bounce: caster, half-track change, wheel movement; longitudinal force: toe, camber, wheel
# movement per Fx; lateral force: half-track change per Fy)
KC2 = {"front": {"caster_gain": 0.3, "caster_gain_quadratic": -4.0, "track_change": 0.12,
                 "longitudinal_wheel_movement": 0.1, "longitudinal_force_compliance_steer": -2e-6,
                 "lateral_compliance": 5e-7, "longitudinal_force_compliance_camber": 1e-6},
       "rear": {"track_change": 0.05, "track_change_quadratic": 2.0, "longitudinal_wheel_movement": -0.15,
                "longitudinal_wheel_movement_quadratic": 1.5, "longitudinal_force_compliance_steer": 1.5e-6,
                "longitudinal_compliance": 2e-6, "lateral_force_compliance_camber": -2e-6}}
TYPICAL2 = {"caster_gain": 0.5, "caster_gain_quadratic": 10.0, "track_change": 0.2, "track_change_quadratic": 5.0,
            "longitudinal_wheel_movement": 0.3, "longitudinal_wheel_movement_quadratic": 5.0,
            "longitudinal_force_compliance_steer": 5e-6, "longitudinal_force_compliance_camber": 3e-6,
            "lateral_compliance": 1.5e-6, "longitudinal_compliance": 5e-6}  # the schema's typical magnitudes


@pytest.fixture(scope="module")
def measured2():
    car = CAR.with_changes({f"suspension.{a}.{k}": v for a, kv in KC2.items() for k, v in kv.items()})
    return car, kc_rig(car)


def test_the_new_curves_and_compliances_come_back_within_one_percent(measured2):
    car, rig = measured2
    for name, typical in TYPICAL2.items():
        for w, wheel in enumerate(("fl", "fr", "rl", "rr")):
            given = getattr(car.data.suspension.corner(wheel), name)
            # 1 % of the value, or of the typical magnitude where the value is zero
            tol = 0.01 * (abs(given) if given else typical)
            assert getattr(rig, name)[w] == pytest.approx(given, abs=tol), (name, wheel)


def test_the_anti_geometry_comes_back_from_the_curves_and_from_the_bars(measured2):
    car, rig = measured2
    g = car.data.general
    half = (g.track_front / 2,) * 2 + (g.track_rear / 2,) * 2
    # the force tests hold the car at its rolling equilibrium at 20 m/s, whose travel z0 (aerodynamic lift and
    # drag pitch, -0.6 mm at the rear) sets the curves' slopes there: g + 2 g2 z0
    z0 = initial_state(pack_vehicle(car), 20.0, 0, inputs=default_inputs(0))[X_ZU:X_ZU + 4]
    for w, wheel in enumerate(("fl", "fr", "rl", "rr")):
        sp = car.data.suspension.corner(wheel)
        # the curve replaces the bars: h_rc = (t/2) dy/dz, the side-view angle atan(dx/dz) (Milliken ch. 17);
        # 1 % asked (the rig's central differences of the jacking force are exact to 1e-5 here)
        dy_dz = sp.track_change + 2 * sp.track_change_quadratic * z0[w]
        dx_dz = sp.longitudinal_wheel_movement + 2 * sp.longitudinal_wheel_movement_quadratic * z0[w]
        assert rig.roll_centre_height[w] == pytest.approx(half[w] * dy_dz, rel=0.01)
        assert rig.side_view_angle[w] == pytest.approx(np.arctan(dx_dz), rel=0.01)
    plain = kc_rig(CAR)
    for w, wheel in enumerate(("fl", "fr", "rl", "rr")):
        sp = CAR.data.suspension.corner(wheel)
        # the bars alone: h_rc = h_tb (t/2)/l_tb, the anti-dive (front) / anti-lift (rear) angle ±atan(h_lb/l_lb)
        assert plain.roll_centre_height[w] == pytest.approx(
            sp.transversal_bar_height * half[w] / sp.transversal_bar_length, rel=0.01)
        sign = 1.0 if wheel[0] == "f" else -1.0
        assert plain.side_view_angle[w] == pytest.approx(
            sign * np.arctan(sp.longitudinal_bar_height / sp.longitudinal_bar_length), rel=0.01)


@pytest.mark.parametrize("smooth", ["linear", "smooth"])
def test_a_curve_given_as_a_table_comes_back_as_its_polynomial(smooth):
    # a camber and a track-change curve sampled from their polynomials every 5 mm over ±50 mm: the rig's
    # slope at the design position is the polynomial's within 1 % (the chords of a quadratic: its slope at
    # the midpoint exactly, the ±20 mm stroke averaging the linear table's kinks; the cubic's slopes err by
    # h² g2/3-ish, 1e-4 of these slopes)
    z = np.round(np.arange(-0.05, 0.0501, 0.005), 6)
    camber = -0.8 * z + 4.0 * z * z
    track = 0.12 * z + 1.0 * z * z
    car = CAR.with_changes({"suspension.front.kinematic_table_travel": z.tolist(),
                            "suspension.front.camber_table": camber.tolist(),
                            "suspension.front.track_change_table": track.tolist(),
                            "suspension.front.kinematic_table_interpolation": smooth})
    rig = kc_rig(car)
    assert rig.camber_gain[:2] == pytest.approx((-0.8, -0.8), rel=0.01)
    assert rig.track_change[:2] == pytest.approx((0.12, 0.12), rel=0.01)
    assert rig.camber_gain[2:] == pytest.approx((0.0, 0.0), abs=1e-12)  # the rear keeps the body's camber


def test_the_bounce_sweep_draws_the_polynomials(measured2):
    # kc_curves sets the travel and reads the channels: the polynomials' values at each point, up to round-off
    car, _rig = measured2
    curves = kc_curves(car, travel=0.05, points=11)
    z = curves.travel
    assert z[0] == pytest.approx(-0.05) and z[-1] == pytest.approx(0.05) and len(z) == 11
    for w, wheel in enumerate(("fl", "fr", "rl", "rr")):
        sp = car.data.suspension.corner(wheel)
        assert curves.caster[:, w] == pytest.approx(sp.caster_gain * z + sp.caster_gain_quadratic * z * z, abs=1e-15)
        assert curves.half_track_change[:, w] == pytest.approx(sp.track_change * z + sp.track_change_quadratic * z * z,
                                                               abs=1e-15)
        assert curves.wheel_movement[:, w] == pytest.approx(
            sp.longitudinal_wheel_movement * z + sp.longitudinal_wheel_movement_quadratic * z * z, abs=1e-15)
        assert curves.camber[:, w] == pytest.approx(0.0, abs=1e-15)  # no camber curve in this set
    with pytest.raises(InputError) as info:
        kc_curves(car, points=2)
    assert info.value.problems[0].path == "points"
