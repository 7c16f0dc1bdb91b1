"""The kinematic curves' kernel (model.kinematics) and their data: tables against independent interpolants,
the schema's one-line refusals, the path's jacking in the staged right-hand side (its scrub:
tests/validation/test_kc_braking.py).

Independent tools: NumPy's ``interp`` (piecewise linear) and SciPy's ``PchipInterpolator`` (the monotone
cubic of Fritsch & Carlson with the same three-point ends) for the tables; the instant-centre jacking F·(X', s Y')
for the path's generalized force (kinematics.py).
"""

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import vdlab
from vdlab.errors import InputError
from vdlab.model.equilibrium import default_inputs, evaluate_rhs, initial_state
from vdlab.model.kinematics import curve_change, hermite_slopes, kinematic_curve
from vdlab.model.pack import P_LONGITUDINAL_RATIO, P_TRANSVERSAL_RATIO, P_WHEEL_PATH, pack_vehicle
from vdlab.model.state import X_TIRE_V
from vdlab.params.schema import kc_cleared
from vdlab.sim.channels import channel_index as ci

Z = np.array([-0.08, -0.05, -0.02, 0.0, 0.03, 0.07])  # m: an uneven rig sweep, as reports list it
F = np.array([0.021, 0.012, 0.004, 0.0, -0.011, -0.032])  # rad: a camber curve gaining negative camber
QUERY = np.linspace(-0.1, 0.09, 39)  # inside and beyond both ends


@pytest.fixture(scope="module")
def car():
    """The compact hatchback with its K&C data cleared and switched on (kc_cleared): the K&C below alone."""
    return vdlab.load_vehicle("compact_hatchback").with_changes(kc_cleared())


def _table(smooth):
    return np.concatenate([Z, F, hermite_slopes(Z, F, smooth)])


def test_the_linear_table_is_numpys_interpolant_and_its_end_segments_go_on():
    t = _table(False)
    for z in QUERY:
        value, slope = kinematic_curve(0.0, 0.0, t, 0, len(Z), 0.0, z)
        k = min(max(np.searchsorted(Z, z) - 1, 0), len(Z) - 2)  # the segment (the end ones beyond the ends)
        secant = (F[k + 1] - F[k]) / (Z[k + 1] - Z[k])
        expected = np.interp(z, Z, F) if Z[0] <= z <= Z[-1] else F[k] + secant * (z - Z[k])
        assert value == pytest.approx(expected, abs=1e-15)  # the same arithmetic up to round-off
        assert slope == pytest.approx(secant, rel=1e-12)


def test_the_smooth_table_is_scipys_pchip_inside_and_its_end_slope_beyond():
    t = _table(True)
    ref = PchipInterpolator(Z, F)
    d = ref.derivative()
    for z in QUERY:
        value, slope = kinematic_curve(0.0, 0.0, t, 0, len(Z), 1.0, z)
        end = 0 if z < Z[0] else -1
        inside = Z[0] <= z <= Z[-1]
        expected = ref(z) if inside else F[end] + d(Z[end]) * (z - Z[end])
        assert value == pytest.approx(float(expected), abs=1e-15)  # one cubic, evaluated two ways: round-off
        assert slope == pytest.approx(float(d(z) if inside else d(Z[end])), abs=1e-12)


def test_the_polynomial_path_is_the_old_curve_bit_for_bit():
    for z in QUERY:
        value, slope = kinematic_curve(-0.8, 4.0, np.zeros(1), -1, 0, 0.0, z)
        assert value == curve_change(-0.8, 4.0, z)
        assert slope == pytest.approx(-0.8 + 8.0 * z, abs=1e-15)  # d/dz (a z + b z²)


@pytest.mark.parametrize("changes, words", [
    ({"camber_table": [0.01, 0.0, -0.01]}, "needs kinematic_table_travel"),
    ({"kinematic_table_travel": [-0.05, 0.0, 0.05]}, "no *_table"),
    ({"kinematic_table_travel": [-0.05, 0.05, 0.0], "toe_table": [0.0, 0.0, 0.0]}, "strictly increasing"),
    ({"kinematic_table_travel": [0.01, 0.02, 0.05], "toe_table": [0.0, 0.0, 0.0]}, "span the design position"),
    ({"kinematic_table_travel": [-0.05, 0.0, 0.05], "toe_table": [0.0, 0.0]}, "has 2 points"),
    ({"kinematic_table_travel": [-0.05, 0.0, 0.05], "camber_table": [0.04, 0.01, -0.04]}, "at zero travel"),
    ({"kinematic_table_travel": [-0.05, 0.0, 0.05], "camber_table": [0.04, 0.0, -0.04], "camber_gain": -0.8},
     "both give the curve"),
    ({"kinematic_table_travel": [-50.0, 0.0, 50.0], "track_change_table": [0.0, 0.0, 0.0]}, "travel"),
    ({"kinematic_table_travel": [-0.05, 0.0, 0.05], "track_change_table": ["-20 mm", 0.0, "20 mm"]}, None),
    ({"kinematic_table_travel": [-0.005, 0.0, 0.005], "wheel_movement_table": ["-20 mm", 0.0, "20 mm"]},
     "slope of"),
    ({"kinematic_table_interpolation": "spline"}, "kinematic_table_interpolation"),
])
def test_a_bad_kinematic_table_is_one_line_naming_the_field(car, changes, words):
    change = {f"suspension.front.{k}": v for k, v in changes.items()}
    if words is None:  # a good table (units converted) is accepted
        assert car.with_changes(change).data.suspension.front.track_change_table == (-0.02, 0.0, 0.02)
        return
    with pytest.raises(InputError) as info:
        car.with_changes(change)
    text = str(info.value)
    assert words in text and "suspension.front" in text and "Traceback" not in text


def test_a_curve_replaces_its_bar_and_the_bars_stay_where_no_curve_is_given(car):
    plain = pack_vehicle(car).P
    curved = pack_vehicle(car.with_changes({"suspension.front.track_change": 0.1,
                                            "suspension.rear.longitudinal_wheel_movement": -0.1})).P
    sp = car.data.suspension
    assert plain[P_TRANSVERSAL_RATIO] == sp.front.transversal_bar_height / sp.front.transversal_bar_length != 0
    assert curved[P_TRANSVERSAL_RATIO:P_TRANSVERSAL_RATIO + 2].tolist() == [0.0, 0.0]  # the curve wins
    assert curved[P_LONGITUDINAL_RATIO] == plain[P_LONGITUDINAL_RATIO] != 0.0  # front: no curve, the bar
    assert curved[P_LONGITUDINAL_RATIO + 2:P_LONGITUDINAL_RATIO + 4].tolist() == [0.0, 0.0]
    assert curved[P_WHEEL_PATH:P_WHEEL_PATH + 4].tolist() == [1.0] * 4


def test_the_path_jacks_like_its_equivalent_bar(car):
    # the same lateral and longitudinal tire forces (slip states) on a car with bars and on one whose curves
    # have the bars' slopes (X' = h_lb/l_lb front, −h_lb/l_lb rear; Y' = h_tb/l_tb): the same jacking force
    sp = car.data.suspension
    curves = {}
    for axle, a in (("front", sp.front), ("rear", sp.rear)):
        curves[f"suspension.{axle}.track_change"] = a.transversal_bar_height / a.transversal_bar_length
        sign = 1.0 if axle == "front" else -1.0
        curves[f"suspension.{axle}.longitudinal_wheel_movement"] = sign * a.longitudinal_bar_height / \
            a.longitudinal_bar_length
    jacks = []
    for vehicle in (car, car.with_changes(curves)):
        model = pack_vehicle(vehicle)
        u = default_inputs(4)
        x = initial_state(model, 20.0, 4, inputs=u)
        x[X_TIRE_V:X_TIRE_V + 4] = 0.02  # a lateral deflection of 20 mm: a slip angle of a few degrees
        _xdot, work = evaluate_rhs(model, x, u)
        jacks.append(np.array([work[ci(f"jacking_force_{w}")] for w in ("fl", "fr", "rl", "rr")]))
    assert np.abs(jacks[0]).min() > 50.0  # the loading does jack
    # the same slopes in both: equal up to the path's moving of the wheels at their travel z0 (their
    # equilibria differ by it: 8e-5 of the force here), so 2e-4
    assert jacks[1] == pytest.approx(jacks[0], rel=2e-4)


def test_a_mirrored_turn_gives_mirrored_kc_motion():
    # the city car's Dugoff tires are symmetric: with every K&C curve (one as a smooth table) and compliance on,
    # a turn to the right mirrors a turn to the left (the design's mirror invariant)
    from vdlab.maneuvers import OpenLoop
    from vdlab.maneuvers.signals import Ramp, Table

    z = [-0.06, -0.03, 0.0, 0.03, 0.06]
    kc = {"camber_gain": -0.6, "bump_steer": -0.05, "caster_gain": 0.2, "longitudinal_wheel_movement": 0.1,
          "kinematic_table_travel": z, "track_change_table": [-0.0066, -0.0033, 0.0, 0.0036, 0.0075],
          "kinematic_table_interpolation": "smooth", "lateral_force_compliance_steer": -2e-6,
          "lateral_force_compliance_camber": -1.5e-6, "aligning_moment_compliance_steer": 5e-5,
          "longitudinal_force_compliance_steer": -1e-6, "longitudinal_force_compliance_camber": 1e-6,
          "lateral_compliance": 5e-7, "longitudinal_compliance": 2e-6}
    car = vdlab.load_vehicle("city_car").with_changes(kc_cleared()).with_changes(
        {f"suspension.{a}.{k}": v for a in ("front", "rear") for k, v in kc.items()})
    runs = []
    for sign in (1.0, -1.0):
        man = OpenLoop(steering_wheel=Ramp(start=0.2, end=0.6, to_value=sign * 1.2),
                       brake=Table((0.0, 1.0, 1.2, 2.0), (0.0, 0.0, 0.3, 0.3)), initial_speed=20.0, duration=1.6,
                       name="mirror")
        runs.append(vdlab.simulate(car, man, dt=1e-3, output_rate=20.0).df)
    left, right = runs
    assert left["yaw_rate"].abs().max() > 0.2  # it does turn
    # 1e-9 of each channel's scale: the mirrored runs differ by the rounding of left/right sums only
    for name in ("yaw_rate", "ay", "roll", "vy"):
        scale = left[name].abs().max()
        np.testing.assert_allclose(left[name], -right[name], atol=1e-9 * scale)
    for w, m in (("fl", "fr"), ("rl", "rr")):
        for name, sign in (("fy", -1.0), ("toe", 1.0), ("camber", -1.0), ("half_track_change", 1.0),
                           ("wheel_movement", 1.0), ("caster", 1.0), ("jacking_force", 1.0), ("fx", 1.0)):
            a, b = left[f"{name}_{w}"], right[f"{name}_{m}"]
            np.testing.assert_allclose(a, sign * b, atol=1e-9 * max(a.abs().max(), 1e-12), err_msg=f"{name}_{w}")
