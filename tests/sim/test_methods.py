"""The integration methods of the full model: the default (AB3 at 1 ms) and Heun against a fine RK4 reference."""

import numpy as np
import pytest

import vdlab
from vdlab.sim.channels import CHANNEL_NAMES
from vdlab.sim.simulate import DEFAULT_METHOD

# The tolerance is the acceptance rule of the requirement for another method than RK4: results
# within 0.5 % of an RK4 reference at dt = 0.1 ms (relative to each channel's peak, since many
# channels cross zero). The global errors are O(dt^3) (AB3) and O(dt^2) (Heun); at 1 ms they are
# measured at about 0.002 % and 0.005 % of the peak here, so the test checks the rule, not a fitted bound.
RULE = 0.5e-2


@pytest.mark.parametrize("method", [None, "heun"])
def test_at_1_ms_within_0_5_percent_of_rk4_at_0_1_ms(method):
    man = vdlab.maneuvers.get("sine_steer_80")
    ref = vdlab.simulate("compact_hatchback", man, duration=2.0, dt=1e-4, method="rk4")
    res = vdlab.simulate("compact_hatchback", man, duration=2.0, method=method)  # None: the default, 1 ms
    assert res.settings["method"] == (method or DEFAULT_METHOD) and res.settings["dt"] == 1e-3
    assert DEFAULT_METHOD == "ab3"
    np.testing.assert_allclose(res.time, ref.time, rtol=0, atol=1e-12)  # the same 100 Hz rows
    peak = np.abs(ref.data).max(axis=0)
    error = np.abs(res.data - ref.data).max(axis=0)
    lit = peak > 0.0  # channels that are zero all through (no brake, flat road) stay exactly zero
    assert np.all(error[~lit] == 0.0), [CHANNEL_NAMES[i] for i in np.flatnonzero(~lit & (error > 0))]
    worst = error[lit] / peak[lit]
    names = np.array(CHANNEL_NAMES)[lit]
    assert worst.max() < RULE, dict(zip(names[worst >= RULE], worst[worst >= RULE]))


def test_every_stage_reads_a_sampled_input_not_an_interpolated_one():
    from vdlab.sim.integrators import MULTISTEP, TABLEAUS, input_step

    for name, tab in TABLEAUS.items():
        dt = 1e-3
        for c in tab.c:  # each stage time t + c dt falls on a sample of the table
            k = c * dt / input_step(name, dt)
            assert abs(k - round(k)) < 1e-9, (name, c)
    assert all(input_step(name, 1e-3) == 1e-3 for name in MULTISTEP)  # AB3: stages at the step points only


def test_rk4_keeps_its_order_under_a_sine_input():
    # The linear single-track model at constant speed is a smooth linear system driven by the steering-wheel
    # sine, so RK4's error falls 16-fold when its step halves (Hairer, Nørsett & Wanner I, §II.3). With the
    # input linearly interpolated between step samples, the half-step stages would read it with an O(dt²)
    # error (dt²/8 of its second derivative) and the observed order would be about 2.
    man = vdlab.maneuvers.get("sine_steer_80").with_changes(
        steering_wheel=vdlab.maneuvers.Sine(amplitude=0.4, frequency=2.0), duration=2.0)

    def run(dt):
        return vdlab.simulate_model("linear_single_track", "compact_hatchback", man, dt=dt, output_rate=25.0,
                                    hold_speed=True)

    ref, coarse, fine = run(1e-3), run(8e-3), run(4e-3)
    errors = [max(np.abs(res[name] - ref[name]).max() / np.abs(ref[name]).max() for name in ("yaw_rate", "ay"))
              for res in (coarse, fine)]
    observed = np.log2(errors[0] / errors[1])
    assert observed > 3.5, (errors, observed)


@pytest.mark.parametrize("steer", ["ramp", "sine"])
def test_ab3_keeps_its_third_order_across_the_corners_of_the_inputs(steer):
    # A ramp's start and end and a sine's start are corners of the steering input. Extrapolated across one,
    # the Adams-Bashforth polynomial is off by O(dt) of the jump in slope for two steps: an O(dt²) error in all,
    # and an observed order of 1.5 here (measured before the restarts). Starting afresh at the corner (Heun
    # steps, as after a gear change) keeps the method's third order: the error falls eightfold when the step
    # halves (2.8 for a margin: the reference's own error and the fast modes' transients)
    from vdlab.maneuvers import OpenLoop, Ramp, Sine

    signal = Ramp(start=0.5, end=0.55, to_value=0.35) if steer == "ramp" else Sine(amplitude=0.4, frequency=1.0,
                                                                                   start=0.5)
    man = OpenLoop(steering_wheel=signal, initial_speed=22.0, duration=1.5)
    ref = vdlab.simulate("compact_hatchback", man, dt=1e-4, method="rk4")
    errors = []
    for dt in (1e-3, 5e-4):
        res = vdlab.simulate("compact_hatchback", man, dt=dt)
        errors.append(max(np.abs(res[n] - ref[n]).max() / np.abs(ref[n]).max()
                          for n in ("yaw_rate", "ay", "roll", "sideslip")))
    observed = np.log2(errors[0] / errors[1])
    assert observed > 2.8, (errors, observed)


def test_ab3_meets_the_rule_through_steps_of_the_inputs():
    # Steps of the steering wheel and the throttle. Without a restart at each, the Adams-Bashforth polynomial
    # carried the slopes from before a step into the two steps after it (an error of about dt/2 times the jump
    # in the accelerations): ay was 2.6 % and the yaw rate 0.55 % off the fine RK4 run, beyond the 0.5 % rule.
    # With Heun steps there, what is left is mostly the input itself: the 1-ms table ramps a step over one step,
    # the 0.1-ms reference over a tenth of it (0.16 % of ay's peak).
    from vdlab.maneuvers import Constant, OpenLoop, Step, Sum

    man = OpenLoop(steering_wheel=Sum((Step(0.1, 0.05), Step(0.25, -0.08), Step(0.3, 0.03))),
                   throttle=Sum((Constant(0.1), Step(0.15, 0.2), Step(0.35, -0.25))), duration=0.5,
                   initial_speed=20.0, initial_gear=4)
    ref = vdlab.simulate("compact_hatchback", man, dt=1e-4, method="rk4")
    res = vdlab.simulate("compact_hatchback", man)
    for name in ("yaw_rate", "ay", "roll", "sideslip"):
        assert np.abs(res[name] - ref[name]).max() < 0.5 * RULE * np.abs(ref[name]).max(), name  # half the rule
