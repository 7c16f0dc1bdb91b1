"""The step API (vdlab.Simulator) against simulate(), the linear single-track model and bad input.

The bit-for-bit cases drive simulate() with an OpenLoop maneuver whose input table is piecewise constant on
the step grid and the Simulator with the same table columns, one step at a time: the compiled loop is the
same, so every channel of every row must be equal exactly (np.array_equal, no tolerance).
"""

import numpy as np
import pytest

import vdlab
from vdlab.analysis.lateral import bicycle_model, state_space, steady_state_gains
from vdlab.errors import InputError, VdlabError
from vdlab.maneuvers import OpenLoop
from vdlab.maneuvers.signals import Constant, Step, Sum
from vdlab.sim.stepper import Simulator

DT = 1e-3
V0 = 20.0  # m/s
GEAR = 4
# steps half a step off the grid (t = (k + 0.5) dt), so that the sampled table changes between columns k, k + 1
STEER = Sum((Step(0.1005, 0.05), Step(0.2505, -0.08), Step(0.3005, 0.03)))  # rad at the steering wheel
THROTTLE = Sum((Constant(0.1), Step(0.1505, 0.2), Step(0.3505, -0.25)))


def _maneuver(duration=0.5):
    return OpenLoop(steering_wheel=STEER, throttle=THROTTLE, duration=duration, initial_speed=V0,
                    initial_gear=GEAR)


def test_stepped_run_equals_simulate_bit_for_bit(car):
    """AB3 (the default): one evaluation per step at its start, so the held inputs are simulate()'s; the input
    changes fall on steps AB3 takes itself (its Heun steps are the first two, with constant inputs)."""
    man = _maneuver()
    ref = vdlab.simulate(car, man, output_rate=1 / DT)
    table, _ = man.inputs(man.duration, DT)
    sim = Simulator(car, output_rate=1 / DT)
    sim.reset(V0, GEAR, inputs=table[:, 0])
    for k in range(500):
        sim.step(table[:, k], 1)
    got = sim.result()
    assert sim.t == pytest.approx(0.5, abs=1e-12) and sim.stop_reason is None
    assert got.data.shape == (500, ref.data.shape[1])
    assert np.array_equal(got.data, ref.data[:500])
    # the channels now: the row simulate() records at t = 0.5 s (its inputs there are the last ones given)
    assert np.array_equal(sim.channel_vector, ref.data[500])
    assert sim.channels["speed"] == ref.data[500, ref._column["speed"]]


def test_a_jump_the_controller_names_starts_ab3_afresh_as_simulate_does(car):
    """Vectors of the inputs alone, with ``new_piece`` where the maneuver's table marks a step: the same bits
    as simulate(); left unsaid, AB3 integrates across the steps, off by its local error there (the error
    simulate() made at every step of a signal before it marked them)."""
    from vdlab.sim.inputs import IN_NEW_PIECE, N_INPUTS

    man = _maneuver()
    ref = vdlab.simulate(car, man, output_rate=1 / DT)
    table, _ = man.inputs(man.duration, DT)
    assert table[IN_NEW_PIECE].sum() == 5  # the five steps of STEER and THROTTLE
    runs = {}
    for told in (True, False):
        sim = Simulator(car, output_rate=1 / DT)
        sim.reset(V0, GEAR, inputs=table[:N_INPUTS, 0])
        for k in range(500):
            sim.step(table[:N_INPUTS, k], 1, new_piece=told and bool(table[IN_NEW_PIECE, k]))
        runs[told] = sim.result().data
    assert np.array_equal(runs[True], ref.data[:500])
    yaw = ref._column["yaw_rate"]
    off = np.abs(runs[False][:, yaw] - ref.data[:500, yaw]).max() / np.abs(ref.data[:500, yaw]).max()
    # AB3's polynomial across a jump of the slope: about dt/2 times the jump, here 0.6 % of the yaw rate's peak
    assert 1e-4 < off < 2e-2, off


def test_chunks_and_named_inputs_give_the_same_run(car):
    """RK4 (four evaluations a step): the same bits wherever the inputs keep their value over a step, here
    constant after the start; given by name, in chunks of n steps, at a 100 Hz output rate."""
    man = OpenLoop(steering_wheel=0.04, throttle=0.15, duration=0.3, initial_speed=V0, initial_gear=GEAR)
    ref = vdlab.simulate(car, man, method="rk4")
    sim = Simulator(car, method="rk4", output_rate=100.0)
    sim.reset(V0, GEAR, inputs={"steering_wheel_angle": 0.04, "throttle": 0.15})
    for n in (7, 93, 100, 100):
        sim.step({"throttle": 0.15}, n=n)
    assert np.array_equal(sim.result().data, ref.data[:-1])
    assert np.array_equal(sim.channel_vector, ref.data[-1])
    assert sim.state["u"] == sim.state_vector[sim.state_names.index("u")]


def test_a_run_off_the_road_map_stops_as_simulate_stops(car):
    """On a 40-m road map the car at 20 m/s leaves it over its end after about 2 s: the Simulator stops with
    simulate()'s reason at its time, with the same rows (the early-stop row too), and then takes no step."""
    from vdlab.road import RoadMap, Straight

    road = RoadMap.from_primitives([Straight(40.0)], lane_width=8.0)
    man = OpenLoop(throttle=0.12, duration=5.0, initial_speed=V0, initial_gear=GEAR)
    ref = vdlab.simulate(car, man, road=road)
    sim = Simulator(car, road=road, output_rate=100.0)
    sim.reset(V0, GEAR, inputs={"throttle": 0.12})
    while sim.stop_reason is None and sim.t < 5.0:
        sim.step(None, 37)  # chunks off the 10-step output grid
    assert ref.stop_reason.startswith("end of the road map")
    assert sim.stop_reason == ref.stop_reason and sim.t == ref.stop_time
    assert np.array_equal(sim.result().data, ref.data)
    with pytest.raises(VdlabError, match="the run has stopped \\(end of the road map"):
        sim.step(None, 1)


def test_reading_the_channels_does_not_touch_the_run(car):
    """The channels are computed on a copy of the run data: asking for them between steps changes nothing."""
    a, b = Simulator(car), Simulator(car)
    for sim in (a, b):
        sim.reset(V0, GEAR)
    for k in range(30):
        u = {"steering_wheel_angle": 0.02 * np.sin(k), "throttle": 0.1}
        a.step(u, 5)
        a.channels["yaw_rate"]
        b.step(u, 5)
    assert np.array_equal(a.state_vector, b.state_vector)


def test_linearization_at_a_straight_run_is_the_single_track_model(car):
    """Steer -> yaw-rate gain -C A⁻¹ B and the lateral eigenvalues at 20 m/s against vdlab.analysis.lateral.

    The positions x, y, yaw are left out (nothing depends on them on a flat road: A is singular with them)
    and the unused driver states. The theory is the extended bicycle model (effective axle stiffnesses with
    roll steer and camber, load transfer, compliance, aligning moments: its steady state); its yaw gain agrees
    within 3 % (observed 0.5 %; the same theory meets a simulated steady turn within 5 % at 1 m/s²,
    tests/validation/test_cornering.py, where the tires are already slightly nonlinear). The eigenvalues are
    compared after static condensation of the 14-DOF model onto (v, r) (every other state in its steady state,
    as the theory assumes for roll and tire relaxation): within 8 % of |λ|, as the theory has no roll-mode
    coupling or unsprung yaw inertia and its aligning-moment terms are steady (observed 4.7 %).
    """
    sim = Simulator(car)
    sim.reset(V0)
    keep = [n for n in sim.state_names if n not in ("x", "y", "yaw", "driver_steering_wheel",
                                                    "driver_speed_integral", "state_of_charge",
                                                    "steering_pinion_angle", "steering_pinion_rate")]
    lin = sim.linearize(outputs=("yaw_rate", "ay"), states=keep, inputs=("steering_wheel_angle",))
    A, B, C, D = lin
    assert A.shape == (len(keep), len(keep)) and B.shape == (len(keep), 1) and C.shape == (2, len(keep))
    theory = bicycle_model(car, speed=V0)
    gain = steady_state_gains(theory, [V0]).yaw_rate[0]  # per rad of steering wheel
    assert lin.steady_state_gain()[0, 0] == pytest.approx(gain, rel=0.03)
    assert np.all(lin.eigenvalues().real < 0)  # a stable straight run
    k = [lin.states.index("v"), lin.states.index("r")]
    o = [i for i in range(len(keep)) if i not in k]
    condensed = A[np.ix_(k, k)] - A[np.ix_(k, o)] @ np.linalg.solve(A[np.ix_(o, o)], A[np.ix_(o, k)])
    got = np.sort_complex(np.linalg.eigvals(condensed))
    want = np.sort_complex(np.linalg.eigvals(state_space(theory, V0)[0]))
    assert np.all(np.abs(got - want) < 0.08 * np.abs(want))


def test_bad_inputs_name_the_field(car):
    sim = Simulator(car)
    with pytest.raises(VdlabError, match="reset"):
        sim.step({"throttle": 0.1})
    sim.reset("72 km/h", GEAR)
    with pytest.raises(InputError, match="throtle.*did you mean 'throttle'"):
        sim.step({"throtle": 0.5})
    with pytest.raises(InputError, match="brake_pedal: got 1.5, expected a pedal position from 0 to 1"):
        sim.step({"brake_pedal": 1.5})
    assert sim.inputs["brake_pedal"] == 0.0  # the bad step changed nothing
    with pytest.raises(InputError, match="gear: got 9, expected an integer gear from -1"):
        sim.step({"gear": 9})
    with pytest.raises(InputError, match="gear: got nan, expected an integer gear"):
        sim.step({"gear": float("nan")})
    with pytest.raises(InputError, match="inputs: got \\(3,\\) values, expected"):
        sim.step(np.zeros(3))
    with pytest.raises(InputError, match="n: got 0"):
        sim.step(None, 0)
    with pytest.raises(InputError, match="initial_speed"):
        sim.reset(-1.0)
    with pytest.raises(InputError, match="dt"):
        Simulator(car, dt=0.5)
    with pytest.raises(InputError, match="state.*'yaw_rat'"):
        sim.reset(V0, state={"yaw_rat": 0.1})
    with pytest.raises(InputError, match="outputs.*'yawrate'"):
        sim.linearize(outputs=("yawrate",))
