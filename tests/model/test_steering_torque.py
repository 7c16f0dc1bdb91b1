"""The steering system (vdlab.model.steering_system): kingpin moments, steering torque, column, assist, steering
by torque, and the old results with the features off.

Hand calculations and theory: the kingpin moment's vertical-load terms against the lift of the spindle turned
about the inclined axis (rotation by Rodrigues' formula, the load's work); the steady-state steering torque of a
held steer against the front axle's side force from the steady-state moment balance (m a_y l_r / L) on the
tire's pneumatic trail plus the mechanical trail, through the ratio; the assist against its table; the column's
lag T/k; steering by torque against steering by angle at the angle it reaches.

``tests/data/steering_reference_<car>.csv`` hold the catalogue's ``step_steer`` (1.5 s, 10 Hz) of two library
cars as commit 54189a2 (the last one without the steering system) computed it, every value written as the
shortest decimal that reads back to the same float64.
"""

import math
from pathlib import Path

import numpy as np
import pytest

import vdlab
from vdlab.errors import InputError
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Ramp, Table
from vdlab.model.steering_system import assist_torque, holding_torque, kingpin_moment
from vdlab.params.schema import kc_off

DATA = Path(__file__).parents[1] / "data"
STEER_CHANNELS = ("steering_wheel_torque", "rack_force", "kingpin_moment_fl", "kingpin_moment_fr", "assist_torque",
                  "column_twist", "steering_by_torque")
SPEED = 50.0 / 3.6  # m/s: the held steer's speed
HELD = math.radians(25.0)  # steering-wheel angle of the held steer: a_y about 2 m/s² (linear range)
TRAIL, ARM = 0.02, 0.13  # m: mechanical trail and steering arm of the test geometry (a McPherson strut's order)


def _held_steer(angle=HELD, duration=4.0):
    # clutch open: the car coasts without the engine's drag torque on the front tires
    return OpenLoop(steering_wheel=Ramp(start=0.2, end=1.2, to_value=angle), clutch=1.0, initial_speed=SPEED,
                    duration=duration, name="held_steer")


# the library car's own steering geometry and power assist taken out: each test puts in what it checks
NO_GEOMETRY = {"steering.kingpin_inclination": 0.0, "steering.scrub_radius": 0.0, "steering.caster_trail": 0.0,
               "steering.steering_arm": None, "steering.assist_input_torque": None, "steering.assist_speed": None,
               "steering.assist_torque": None}


@pytest.fixture(scope="module")
def geometry_car(car):
    """The default car with a mechanical trail and a steering arm (no inclination, caster angle or scrub)."""
    return car.with_changes({**NO_GEOMETRY, "steering.caster_trail": TRAIL, "steering.steering_arm": ARM})


@pytest.fixture(scope="module")
def manual(geometry_car):
    """The held steer, rigid column, manual steering: the result's data frame."""
    return vdlab.simulate(geometry_car, _held_steer()).df


# ---- kernels -----------------------------------------------------------------------------------------------------
def _rotate(v, axis, angle):
    """Rodrigues' rotation of v about the unit vector axis."""
    return v * math.cos(angle) + np.cross(axis, v) * math.sin(angle) + axis * (axis @ v) * (1 - math.cos(angle))


@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("kpi, caster, tolerance", [(0.2, 0.0, 1e-7), (0.0, 0.1, 1e-7), (0.2, 0.1, 0.03)])
def test_vertical_load_terms_are_the_work_of_the_lifting_spindle(side, kpi, caster, tolerance):
    # the spindle (lever a, outboard) turns about the steering axis, leaning inboard by λ and rearward by ν; its
    # tip drops by -Δz, the body rises as much, the load Fz does work -Fz Δz: M = -dE/dδ = Fz dz/dδ
    a, fz, delta, h = 0.08, 4000.0, 0.15, 1e-6
    axis = np.array([-math.tan(caster), -side * math.tan(kpi), 1.0])  # the angles as seen from side and front
    axis /= np.linalg.norm(axis)
    spindle = np.array([0.0, side * a, 0.0])

    def height(d):
        return _rotate(spindle, axis, d)[2]

    theory = fz * (height(delta + h) - height(delta - h)) / (2 * h)
    kernel = kingpin_moment(0.0, 0.0, fz, 0.0, delta, side, 0.0, 0.0, a, math.sin(kpi) * math.cos(kpi),
                            math.sin(caster))
    # each angle alone: exact (the central difference's error, h² and rounding, is below 1e-9 relative); both:
    # the λ-ν cross term the kernel leaves out (Gillespie's eq. 8-1 has none), some 2 % at λ = 0.2, ν = 0.1
    assert kernel == pytest.approx(theory, rel=tolerance)
    assert math.copysign(1.0, kernel) == math.copysign(1.0, theory)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_force_terms_are_the_moments_of_the_forces_about_the_axis_ground_point(side):
    # contact centre from the axis' ground point: n behind, r_s outboard; M = (r × F)_z + Mz (ISO axes)
    n, rs, fx, fy, mz = 0.025, 0.012, -1500.0, 2000.0, -30.0
    r = np.array([-n, side * rs, 0.0])
    expected = np.cross(r, np.array([fx, fy, 0.0]))[2] + mz
    kernel = kingpin_moment(fx, fy, 0.0, mz, 0.0, side, n, rs, 0.0, 0.0, 0.0)
    assert kernel == pytest.approx(expected, rel=1e-12)  # the same two products, rounding only


# boost table: torsion-bar torques 0, 2, 6 N m; speeds 0 and 30 m/s; rows of assist torques
INPUTS, SPEEDS = (0.0, 2.0, 6.0), (0.0, 30.0)
ROWS = (0.0, 4.0, 20.0, 0.0, 1.0, 5.0)
TABLE = np.array(INPUTS + SPEEDS + ROWS)


def test_assist_table_is_bilinear_odd_and_held():
    args = (TABLE, 0, 3, 2)
    assert assist_torque(1.0, 0.0, *args) == pytest.approx(2.0, rel=1e-15)  # half of segment 0, row 0
    assert assist_torque(4.0, 15.0, *args) == pytest.approx(0.5 * 12.0 + 0.5 * 3.0, rel=1e-15)  # both halves
    assert assist_torque(-4.0, 15.0, *args) == -assist_torque(4.0, 15.0, *args)
    assert assist_torque(9.0, 40.0, *args) == 5.0  # beyond both ends: the last value held
    assert assist_torque(3.0, 10.0, TABLE, -1, 3, 2) == 0.0  # no table: manual


@pytest.mark.parametrize("load", [-1.5, -15.0, 12.0, -40.0])
@pytest.mark.parametrize("speed", [0.0, 12.0, 45.0])
def test_holding_torque_balances_the_load_with_the_assist(load, speed):
    bar = holding_torque(load, speed, TABLE, 0, 3, 2)
    assert bar + assist_torque(bar, speed, TABLE, 0, 3, 2) == pytest.approx(-load, rel=1e-12)
    assert holding_torque(load, speed, TABLE, -1, 3, 2) == -load  # manual: the driver holds it all


# ---- runs --------------------------------------------------------------------------------------------------------
def test_held_steer_torque_is_the_trails_times_the_front_side_force(manual, geometry_car):
    from vdlab.model.pack import pack_vehicle
    from vdlab.model.tires.common import OUT_FY, OUT_MZ
    from vdlab.model.tires.kernel import tire_point

    last = manual.iloc[-1]
    gen = geometry_car.data.general
    lr = gen.wheelbase - gen.cg_to_front_axle
    fy_front = gen.mass * last["ay"] * lr / gen.wheelbase  # steady state: moments about the rear axle
    model = pack_vehicle(geometry_car)
    fz0 = model.param("static_load")[0]
    r0 = model.param("unloaded_radius")[0]
    slip = 0.5 * (last["slip_angle_fl"] + last["slip_angle_fr"])
    inclination = 0.5 * (last["camber_fl"] + last["camber_fr"])
    # the front tire alone on a rig: its pneumatic trail at the static load, the front slip angle and inclination
    out = tire_point(model.tire_model[0], model.tire_p[0], fz0, 0.0, slip, inclination, last["vx"],
                     last["vx"] / r0, 0.0, 1.0)
    pneumatic_trail = -out[OUT_MZ] / out[OUT_FY]
    ratio = geometry_car.data.steering.ratio
    hand = (pneumatic_trail + TRAIL) * fy_front / ratio  # T_H = -(Σ Mz - n Σ Fy) / i_s with Mz = -t_p Fy
    assert 1.0 < last["ay"] < 2.5 and abs(manual["yaw_rate"].iloc[-10:].diff().max()) < 1e-4  # low a_y, steady
    # 5 %: the side force along the wheels is not quite m a_y l_r / L (the car coasts, the wheels are steered;
    # 2.6 % here) and the load transfer moves each tire's pneumatic trail off its static-load value (0.5 %)
    assert last["steering_wheel_torque"] == pytest.approx(hand, rel=0.05)
    assert last["rack_force"] == pytest.approx(last["steering_wheel_torque"] * ratio / ARM, rel=1e-12)  # the gear
    assert (manual["assist_torque"] == 0.0).all() and (manual["column_twist"] == 0.0).all()


def test_assist_lowers_the_drivers_torque_by_its_table(manual, geometry_car):
    car = geometry_car.with_changes({"steering.assist_input_torque": [0.0, 10.0], "steering.assist_speed": [0.0, 30.0],
                                     "steering.assist_torque": [0.0, 20.0, 0.0, 5.0]})
    df = vdlab.simulate(car, _held_steer()).df
    motion = [c for c in df.columns if c not in STEER_CHANNELS]
    assert np.array_equal(df[motion].to_numpy(), manual[motion].to_numpy())  # the torque does not steer the car
    gain = 2.0 - 1.5 * df["vx"] / 30.0  # the boost gain at each speed: rows 20/10 and 5/10, blended
    # T_B + g T_B = T_manual: a third of the manual torque at rest, 1/(1 + g) at the run's speed
    np.testing.assert_allclose(df["steering_wheel_torque"], manual["steering_wheel_torque"] / (1.0 + gain),
                               rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(df["assist_torque"], gain * df["steering_wheel_torque"], rtol=1e-12, atol=1e-14)
    assert df["steering_wheel_torque"].max() < 10.0  # inside the table's one segment


def test_column_compliance_lags_the_road_wheels_by_the_torque_over_the_stiffness(geometry_car):
    # the K&C data off: the compliance steer of the two runs' different side forces would add to the lag
    stiffness = 100.0
    rigid_car = geometry_car.with_changes(kc_off())
    car = rigid_car.with_changes({"steering.column_stiffness": stiffness, "steering.steering_damping": 0.3})
    df = vdlab.simulate(car, _held_steer()).df
    last, rigid = df.iloc[-1], vdlab.simulate(rigid_car, _held_steer()).df.iloc[-1]
    ratio = car.data.steering.ratio
    torque = last["steering_wheel_torque"]
    assert last["column_twist"] == pytest.approx(torque / stiffness, rel=1e-12)  # T_B = k (δ_H - θ)
    lag = 0.5 * (rigid["steer_angle_fl"] + rigid["steer_angle_fr"] - last["steer_angle_fl"] - last["steer_angle_fr"])
    # the mean road-wheel angle is the pinion angle over i_s (steering.road_wheel_angles): lag T / (k i_s); 3 %:
    # the two runs' toe from wheel travel differs with their slightly different roll
    assert lag == pytest.approx(torque / (stiffness * ratio), rel=0.03)
    assert torque < rigid["steering_wheel_torque"]  # less road-wheel angle, less side force, less torque


def test_steering_by_torque_returns_to_centre_and_agrees_with_steering_by_angle(geometry_car):
    car = geometry_car.with_changes({"steering.steering_damping": 0.3})
    torque, release = 2.0, 3.0
    free = OpenLoop(steering_torque=Table((0.0, 0.2, 0.4, release, release + 0.01, 6.0),
                                          (0.0, 0.0, torque, torque, 0.0, 0.0)),
                    clutch=1.0, initial_speed=SPEED, duration=6.0, name="torque_release")
    df = vdlab.simulate(car, free).df
    held = df[(df.index > release - 0.5) & (df.index <= release)]
    angle = held["steering_wheel_angle"].iloc[-1]
    # turned left and settled: the angle follows only the speed's slow decay (3 % in the last 0.5 s)
    assert angle > 0.05 and np.ptp(held["steering_wheel_angle"]) < 0.05 * angle
    assert held["steering_wheel_torque"].iloc[-1] == torque
    after = df[df.index > release]
    # released: it turns back towards centre at once (overshooting it, the free-control oscillation of a
    # lightly damped steering) and the oscillation dies out about the centre
    assert after["steering_wheel_angle"].iloc[:5].is_monotonic_decreasing
    assert abs(after["steering_wheel_angle"].iloc[-50:]).max() < 0.1 * angle
    # the angle the torque reached, held by angle: the torque it then takes is the torque that held it; 2 %:
    # the two runs coast from the same speed by different paths (speed differs by < 0.1 %) and settle differently
    by_angle = vdlab.simulate(car, _held_steer(angle, release)).df
    assert by_angle["steering_wheel_torque"].iloc[-1] == pytest.approx(torque, rel=0.02)


@pytest.mark.parametrize("name", ["compact_hatchback", "compact_electric"])
def test_features_off_reproduce_the_runs_from_before_the_steering_system(name, assert_reproduces):
    reference = DATA / f"steering_reference_{name}.csv"
    names = reference.read_text().split("\n", 1)[0].split(",")
    ref = np.loadtxt(reference, delimiter=",", skiprows=1)  # decimal to float64: correctly rounded, exact here
    # the reference predates the library's K&C data too
    car = vdlab.load_vehicle(name).with_changes(kc_off())
    df = vdlab.simulate(car, "step_steer", duration=1.5, output_rate=10.0).df
    assert np.array_equal(df.index.to_numpy(), ref[:, 0])
    # on every old channel the same floats, or the same to round-off through Pacejka '89 tires
    # (conftest.assert_reproduces)
    assert_reproduces(car, df[names[1:]].to_numpy(), ref[:, 1:], names[1:])
    assert set(STEER_CHANNELS) <= set(df.columns) - set(names)  # the steering system's channels are new
    assert (df["steering_wheel_torque"].abs() > 1.0).any()  # the torque is an output even without geometry


def test_bad_steering_data_names_the_field():
    car = vdlab.load_vehicle("compact_hatchback").with_changes(NO_GEOMETRY)
    with pytest.raises(InputError, match="assist_torque has 3 values, expected 1 speeds x 2 torque points"):
        car.with_changes({"steering.assist_input_torque": [0.0, 5.0], "steering.assist_speed": [0.0],
                          "steering.assist_torque": [0.0, 5.0, 6.0]})
    with pytest.raises(InputError, match="assist_speed"):
        car.with_changes({"steering.assist_input_torque": [0.0, 5.0]})
    with pytest.raises(InputError, match="steering.column_stiffness"):
        car.with_changes({"steering.column_stiffness": -5.0})
    with pytest.raises(InputError, match="swings at 1000 rad/s, expected at most 500 rad/s"):
        car.with_changes({"steering.column_stiffness": 1e4})  # sqrt(1e4 / 0.01): beyond the step's reach
    with pytest.raises(InputError, match="steering_torque"):
        OpenLoop(steering_wheel=0.1, steering_torque=1.0)


def test_mirrored_steer_gives_mirrored_kingpin_moments(car):
    # the full geometry, so that every term of the kingpin moment is in play; the car is built of mirror-image
    # halves, so a right turn is a left turn mirrored: the torque is odd and each wheel's moment is the other's
    full = car.with_changes({"steering.caster_trail": TRAIL, "steering.kingpin_inclination": "13 deg",
                             "suspension.front.kinematics_and_compliance": True,
                             "suspension.front.static_caster": "5 deg", "steering.scrub_radius": "10 mm",
                             "steering.steering_arm": ARM})
    left, right = (vdlab.simulate(full, _held_steer(sign * HELD, 2.0)).df for sign in (1.0, -1.0))
    scale = left["kingpin_moment_fl"].abs().max()
    # 1e-6 of the scale: the two halves' arithmetic rounds in a different order (as in the properties tests)
    np.testing.assert_allclose(left["steering_wheel_torque"], -right["steering_wheel_torque"], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(left["kingpin_moment_fl"], -right["kingpin_moment_fr"], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(left["rack_force"], -right["rack_force"], rtol=0, atol=1e-6 * scale / ARM)
    assert left["steering_wheel_torque"].iloc[-1] > 0.0  # a left turn is held by a torque to the left
