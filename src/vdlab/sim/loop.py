"""The compiled time loop and its Python wrapper.

``run_loop`` integrates the vehicle model for a number of steps entirely in
compiled code, with an explicit Runge-Kutta method given as its tableau
(``A``, weights ``w`` over the denominator ``d``, nodes ``c``: a
:class:`vdlab.sim.integrators.Tableau`, e.g. Heun or ``rk4`` the classical
method) or with the default third-order Adams-Bashforth method, which takes
that tableau's steps where its history of slopes is not smooth
(:mod:`vdlab.sim.integrators`). At each stage i, at time t + c_i dt, it interpolates the
driver-input table (gear held over the step), runs the closed-loop driver
stage (path preview, steering-wheel rate, speed control; it overrides the
inputs it owns), then the staged rhs. The first stage is evaluated at the
step's start state: once per step, after it, the loop updates the discrete
states (ABS modes, whose pressure slopes then replace that stage's; the
stability control's cycle, :func:`esc_cycle`, on its own clock like the ABS; the
automatic gearbox; the road station hints), looks the road up under the CG,
records one row of channels every ``record_every`` steps (that stage's
evaluation at the recorded state, so every channel in a row is consistent)
and stops early with a code (an early stop between two rows adds the stop's
state as the last row). It can be called in chunks: the mutable data of
the run (time, step counter, discrete states, hints) live in ``run_data``
and ``x``, and rows continue at ``row0`` of the same ``out``.

Driver arrays (all float64; :func:`open_loop_driver` gives the inactive set):

- ``drv[D_*]``: the driver's parameters (``D_ACTIVE = 0``: no driver);
- ``path[5, n]``: path table x, y, heading, curvature (:class:`vdlab.driver.PathTable`) and the
  tracking driver's learned steering (:mod:`vdlab.driver.practice`);
- ``prof[3, m]``: speed profile at (distance or time), speed, acceleration;
- ``control[2, N_INPUTS]``: per input channel, row ``CTRL_DRIVER_UNTIL`` the
  time until which the driver sets it (+inf always, -inf never) and row
  ``CTRL_HOLD_FROM`` the time from which it keeps its last driver value
  (+inf never). At time t a channel is *held* if t >= hold_from, else set by
  the *driver* if t < driver_until, else taken from the open-loop *table*.

Per stage, as the driver modules prescribe: ``preview_distance`` →
``path_preview`` → ``steering_gain`` → ``steering_rate`` →
``limit_steering_rate`` (the steering-wheel angle δ is the state
``X_DRIVER_STEER``), ``profile_lookup`` → ``speed_control``; once per step
``gear_control`` (gear, clutch, throttle cut; launch from standstill).

The driver's record and control layouts, the run-data slots and the two
driver kernels (``driver_step`` once per step, ``driver_stage`` per stage)
live in :mod:`vdlab.sim.driver_stage`; their names are re-exported here.

``simulate_arrays`` is the Python wrapper (progress reporting, buffers).
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.driver.gear import GO_N, GS_N
from vdlab.jit import jit
from vdlab.model.brakes import ABS_BUILD_RATE, ABS_RELEASE_RATE, abs_mode_update, abs_pressure_rates, \
    brake_speed_band
from vdlab.model.contact import RC_LATERAL, RC_N, RC_S
from vdlab.model.derivatives import W_BCAP, W_DT, W_ESC, W_HINT, W_HINT_NEW, W_OMEGA_EPS, W_RE, new_work, rhs
from vdlab.model.esc import ESC_ACTIVE, ESC_ERROR, ESC_N, ESC_REFERENCE, ESC_SIDESLIP, esc_update
from vdlab.model.pack import P_ABS_ACCEL_HIGH_THRESHOLD, P_ABS_ACCEL_THRESHOLD, P_ABS_CYCLE_TIME, \
    P_ABS_DECEL_THRESHOLD, P_ABS_ENABLED, P_ABS_HOLD_TIME, P_ABS_MIN_SPEED, P_ABS_REAR_SELECT_LOW, \
    P_ABS_SLIP_APPLY, P_ABS_SLIP_RELEASE, P_ABS_YAW_DELAY_TIME, P_BRAKE_CAPACITY, P_LIFT_OFF_TIME, \
    P_ROLLOVER_ANGLE, P_WHEEL_INERTIA, P_ESC_ENABLED, P_ESC_CYCLE_TIME, P_ESC_MIN_SPEED, P_ESC_REFERENCE_FRICTION, \
    P_ESC_UNDERSTEER_GRADIENT, P_ESC_REFERENCE_TIME, P_ESC_YAW_DEAD_BAND, P_ESC_DEAD_BAND_SPEED_GAIN, P_ESC_YAW_GAIN, \
    P_ESC_YAW_DERIVATIVE_GAIN, P_ESC_SIDESLIP_THRESHOLD, P_ESC_SIDESLIP_GAIN, P_ESC_ACTUATOR_TIME, \
    P_ESC_MAX_PRESSURE, P_ESC_FULL_REDUCTION_ERROR, P_STEERING_RATIO, P_WHEELBASE, P_TRACK_FRONT, P_TRACK_REAR, \
    P_GRAVITY
from vdlab.model.state import N_STATE, X_ABS, X_DRIVER_SPEED, X_DRIVER_STEER, X_OMEGA, X_R, X_ROLL, X_U, X_ZU_DOT
from vdlab.road.lookup import BEFORE_START, OFF_SIDE, PAST_END, road_status
from vdlab.sim.channels import CH_AX, CH_AY, CH_AZ, CH_BRAKE_PEDAL, CH_ESC_ACTIVE, CH_ESC_PRESSURE, \
    CH_ESC_REFERENCE_YAW_RATE, CH_ESC_SIDESLIP_ESTIMATE, CH_ESC_YAW_RATE_ERROR, CH_FZ, CH_LATERAL_DEVIATION, \
    CH_PATH_DISTANCE, CH_SPEED, CH_STEERING_WHEEL_ANGLE, CH_THROTTLE, CH_WHEEL_VX, N_CHANNELS
from vdlab.sim.driver_stage import *  # noqa: F401,F403 - the driver's layouts, re-exported for callers of the loop
from vdlab.sim.driver_stage import (CTRL_DRIVER_UNTIL, CTRL_HOLD_FROM, D_ACTIVE, D_MAX_DEVIATION,  # noqa: F401
                                    D_PATH_LENGTH, D_ROAD_CHECK, D_ROAD_MARGIN, D_STOP_AT_END, N_DRIVER,
                                    N_RUN_DATA, RD_ABS_MODE, RD_CUT, RD_GEAR_STATE, RD_HELD, RD_HINT,
                                    RD_ESC, RD_LAST_DISCRETE, RD_LIFT_TIMER, RD_PATH_HINT, RD_SMOOTH_STEPS, RD_STEP,
                                    RD_STOP_DEVIATION, RD_STOP_S, RD_TIME, RD_YAW_DELAY_CLOCK, DriverArrays,
                                    driver_stage, driver_step, new_run_data, open_loop_driver)
from vdlab.sim.driver_stage import channel_source as _channel_source
from vdlab.model.derivatives import W_TCS
from vdlab.model.pack import P_FRONT_SHARE, P_TCS_ACTUATOR_TIME, P_TCS_BRAKE_GAIN, P_TCS_CYCLE_TIME, \
    P_TCS_ENABLED, P_TCS_ENGINE_GAIN, P_TCS_ENGINE_PROPORTIONAL_GAIN, P_TCS_MAX_PRESSURE, P_TCS_MIN_SPEED, \
    P_TCS_SLIP_BAND, P_TCS_SLIP_TARGET
from vdlab.model.traction import TCS_ACTIVE, TCS_N, TCS_SLIP, tcs_update
from vdlab.sim.channels import CH_GEAR, CH_TCS_ACTIVE, CH_TCS_PRESSURE, CH_TCS_SLIP
from vdlab.sim.driver_stage import RD_TCS
from vdlab.sim.inputs import IN_GEAR, IN_NEW_PIECE, N_INPUTS
from vdlab.sim.integrators import AB3_HISTORY, MULTISTEP, TABLEAUS, ab3_step, rk_combine, rk_stage_point
from vdlab.sim.simulate import DEFAULT_METHOD

__all__ = ["run_loop", "simulate_arrays", "start_run_data", "run_stop", "driver_start", "STOP_REASONS", "stop_reason_text", "STOP_RUNNING", "STOP_END",
           "STOP_STANDSTILL", "STOP_ROLLOVER", "STOP_LIFT_OFF", "STOP_NONFINITE", "STOP_LEFT_ROAD", "STOP_DIVERGED",
           "STOP_PATH_END", "STOP_ROAD_END", "new_run_data", "open_loop_driver", "DriverArrays",
           "RD_TIME", "RD_STEP", "RD_LIFT_TIMER", "RD_ABS_MODE", "SF_STANDSTILL", "SF_TOTAL_STEPS",
           "N_DRIVER", "CTRL_DRIVER_UNTIL", "CTRL_HOLD_FROM"]

# stop codes
STOP_RUNNING = -1  # chunk finished, run not ended
STOP_END = 0
STOP_STANDSTILL = 1
STOP_ROLLOVER = 2
STOP_LIFT_OFF = 3
STOP_NONFINITE = 4
STOP_LEFT_ROAD = 5  # CG beyond the lane edge + margin, or the path deviation above the allowed one
STOP_PATH_END = 6  # the CG's foot point reached the end of the driver's path
STOP_ROAD_END = 7  # the CG left the road map over one of its ends
STOP_DIVERGED = 8  # an acceleration beyond any vehicle motion: the integration diverged
STOP_REASONS = {
    STOP_END: "end",
    STOP_STANDSTILL: "standstill",
    STOP_ROLLOVER: "rollover",
    STOP_LIFT_OFF: "rollover (two wheels off the ground)",
    STOP_NONFINITE: "non-finite state",
    STOP_LEFT_ROAD: "left the road",
    STOP_PATH_END: "end of path",
    STOP_ROAD_END: "end of the road map",
    STOP_DIVERGED: "numerical divergence",
}

# stop_flags slots
SF_STANDSTILL = 0  # 1: stop when the speed < 0.01 m/s with no throttle
SF_TOTAL_STEPS = 1  # steps of the whole run (the last row is recorded there)
N_STOP_FLAGS = 2

STANDSTILL_SPEED = 0.01  # m/s
DIVERGED_ACCELERATION = 100.0 * 9.81  # m/s²: no vehicle motion comes near it (sim/stability.py)
# rad/s²: a wheel's spin acceleration beyond it (30 000 m/s² at its rim) is no braking or launch (ABS: ~1e3)
DIVERGED_SPIN_RATE = 1e5
STANDSTILL_THROTTLE = 0.01  # pedal fraction below which there is "no throttle"


def stop_reason_text(code: int, t: float, s: float = math.nan, deviation: float = math.nan,
                     max_deviation: float = math.inf) -> str:
    """Readable stop reason, e.g. ``"rollover at t = 3.21 s"``, ``"left the road at s = 123.4 m (t = 5.10 s)"``
    (``"end"`` for a full run)."""
    if code == STOP_END:
        return "end"
    if code == STOP_LEFT_ROAD:
        detail = ""
        if math.isfinite(deviation) and abs(deviation) > max_deviation:
            detail = f"lateral deviation {deviation:.2f} m beyond ±{max_deviation:g} m, "
        return f"{STOP_REASONS[code]} at s = {s:.1f} m ({detail}t = {t:.2f} s)"
    if code == STOP_ROAD_END:
        return f"{STOP_REASONS[code]} at s = {s:.1f} m (t = {t:.2f} s)"
    return f"{STOP_REASONS[code]} at t = {t:.2f} s"


@jit
def interpolate_inputs(inputs, input_dt, t, gear, u_out):
    """Linear interpolation of the input table at t [s] into u_out (the N_INPUTS inputs; a table's row
    IN_NEW_PIECE is not an input); the gear is set to ``gear``."""
    n = inputs.shape[1]
    f = t / input_dt
    k = int(math.floor(f))
    if k < 0:
        k, a = 0, 0.0
    elif k >= n - 1:
        k, a = n - 1, 0.0
    else:
        a = f - k
    k2 = k + 1 if k + 1 < n else k
    for j in range(N_INPUTS):
        u_out[j] = inputs[j, k] + a * (inputs[j, k2] - inputs[j, k])  # linear interpolation
    u_out[IN_GEAR] = gear


@jit
def new_piece(inputs, input_dt, t):
    """Whether the table marks a new smooth piece of the inputs at the sample of time t (its row
    IN_NEW_PIECE; a table without that row marks none)."""
    if inputs.shape[0] <= IN_NEW_PIECE:
        return False
    k = int(math.floor(t / input_dt + 0.5))
    return 0 <= k < inputs.shape[1] and inputs[IN_NEW_PIECE, k] > 0.5


@jit
def held_gear(inputs, input_dt, t):
    """Gear of the sample at or before t (held, not interpolated)."""
    n = inputs.shape[1]
    k = int(math.floor(t / input_dt + 1e-9))
    k = min(max(k, 0), n - 1)
    return inputs[IN_GEAR, k]


@jit
def _evaluate(t, x, inputs, input_dt, gear, P, tire_model, tire_p, tables, road, mode, drv, path, prof,
              control, run_data, work, u_in, rates, k):
    """One stage: inputs from the table, the driver's overrides, the staged rhs, the driver-state rates."""
    interpolate_inputs(inputs, input_dt, t, gear, u_in)
    hint = driver_stage(t, x, u_in, P, drv, path, prof, control, run_data, work, rates)
    rhs(t, x, u_in, P, tire_model, tire_p, tables, road, mode, work, k)
    k[X_DRIVER_STEER] = rates[0]
    k[X_DRIVER_SPEED] = rates[1]
    return hint


@jit
def _driver_stop(drv, road, work, rc, run_data):
    """Stop code of the driver and road checks at the recorded state (STOP_RUNNING: none)."""
    if drv[D_ACTIVE] > 0.5:
        dev = work[CH_LATERAL_DEVIATION]
        if abs(dev) > drv[D_MAX_DEVIATION]:
            run_data[RD_STOP_S] = work[CH_PATH_DISTANCE]
            run_data[RD_STOP_DEVIATION] = dev
            return STOP_LEFT_ROAD
        if drv[D_STOP_AT_END] > 0.5 and work[CH_PATH_DISTANCE] >= drv[D_PATH_LENGTH]:
            return STOP_PATH_END
    if drv[D_ROAD_CHECK] > 0.5:
        status = road_status(road, rc[RC_S], rc[RC_LATERAL], drv[D_ROAD_MARGIN])
        if status == OFF_SIDE:
            run_data[RD_STOP_S] = rc[RC_S]
            return STOP_LEFT_ROAD
        if status == PAST_END or status == BEFORE_START:
            run_data[RD_STOP_S] = rc[RC_S]
            return STOP_ROAD_END
    return STOP_RUNNING


@jit
def discrete_signature(t, u_in, control, run_data):
    """One number for the discrete states of a step other than the ABS modes: the gear, the driver's
    shift cut and the source (table, driver, held) of every input channel."""
    code = 0.0
    for j in range(N_INPUTS):
        code = 3.0 * code + _channel_source(t, control, j)
    return (code * 2.0 + (1.0 if run_data[RD_CUT] > 0.5 else 0.0)) * 64.0 + u_in[IN_GEAR] + 8.0


@jit
def esc_to_work(esc, work):
    """The stability control's state block ``esc`` (the run data's) into the rhs's scratch and its
    cycle-held channels."""
    for k in range(ESC_N):
        work[W_ESC + k] = esc[k]
    work[CH_ESC_REFERENCE_YAW_RATE] = esc[ESC_REFERENCE]
    work[CH_ESC_YAW_RATE_ERROR] = esc[ESC_ERROR]
    work[CH_ESC_SIDESLIP_ESTIMATE] = esc[ESC_SIDESLIP]
    work[CH_ESC_ACTIVE] = esc[ESC_ACTIVE]


@jit
def esc_cycle(t, x, P, work, esc):
    """One ESC control cycle (:func:`vdlab.model.esc.esc_update`) from the step-start evaluation in ``work``;
    the new state into the scratch. True when its activity changed."""
    changed = esc_update(esc, t, x[X_R], work[CH_AY], x[X_U], work[CH_STEERING_WHEEL_ANGLE], work[W_RE:W_RE + 4],
                         P[P_BRAKE_CAPACITY:P_BRAKE_CAPACITY + 4], P[P_ESC_ENABLED], P[P_ESC_CYCLE_TIME],
                         P[P_ESC_MIN_SPEED], P[P_ESC_REFERENCE_FRICTION], P[P_ESC_UNDERSTEER_GRADIENT],
                         P[P_ESC_REFERENCE_TIME], P[P_ESC_YAW_DEAD_BAND], P[P_ESC_DEAD_BAND_SPEED_GAIN],
                         P[P_ESC_YAW_GAIN], P[P_ESC_YAW_DERIVATIVE_GAIN], P[P_ESC_SIDESLIP_THRESHOLD],
                         P[P_ESC_SIDESLIP_GAIN], P[P_ESC_ACTUATOR_TIME], P[P_ESC_MAX_PRESSURE],
                         P[P_ESC_FULL_REDUCTION_ERROR], P[P_STEERING_RATIO], P[P_WHEELBASE], P[P_TRACK_FRONT],
                         P[P_TRACK_REAR], P[P_GRAVITY])
    esc_to_work(esc, work)
    return changed


@jit
def tcs_to_work(tcs, work):
    """The traction control's state block ``tcs`` (the run data's) into the rhs's scratch and its cycle-held
    channels."""
    for k in range(TCS_N):
        work[W_TCS + k] = tcs[k]
    work[CH_TCS_ACTIVE] = tcs[TCS_ACTIVE]
    work[CH_TCS_SLIP] = tcs[TCS_SLIP]


@jit
def tcs_cycle(t, x, P, work, tcs):
    """One traction-control cycle (:func:`vdlab.model.traction.tcs_update`) from the step-start evaluation in
    ``work``; the new state into the scratch. True when its activity changed."""
    changed = tcs_update(tcs, t, x[X_OMEGA:X_OMEGA + 4], work[W_RE:W_RE + 4], work[CH_WHEEL_VX:CH_WHEEL_VX + 4],
                         work[CH_GEAR], work[CH_THROTTLE], P[P_FRONT_SHARE], P[P_TCS_ENABLED], P[P_TCS_CYCLE_TIME],
                         P[P_TCS_SLIP_TARGET], P[P_TCS_SLIP_BAND], P[P_TCS_MIN_SPEED], P[P_TCS_ENGINE_GAIN],
                         P[P_TCS_ENGINE_PROPORTIONAL_GAIN], P[P_TCS_BRAKE_GAIN], P[P_TCS_MAX_PRESSURE],
                         P[P_TCS_ACTUATOR_TIME])
    tcs_to_work(tcs, work)
    return changed


@jit(nrt=True)
def run_loop(x, P, tire_model, tire_p, tables, road, inputs, input_dt, dt, n_steps, record_every, out, row0,
             stop_flags, run_data, drv, path, prof, control, A, w, d, c, multistep, history):
    """Integrate up to ``n_steps`` steps of ``dt`` [s] of the explicit Runge-Kutta method (A, w, d, c)
    from state ``x`` (updated in place), or with ``multistep`` = 3 of the Adams-Bashforth method with
    the tableau for the steps it cannot take (:mod:`vdlab.sim.integrators`).

    Parameters: x float64[N_STATE]; P, tire_model, tire_p, tables: the VehicleModel arrays;
    road: packed road tuple (:mod:`vdlab.model.contact`); inputs float64[N_INPUTS, n] (or
    [N_TABLE_ROWS, n] with the new-piece marks of :mod:`vdlab.sim.inputs`) sampled every
    ``input_dt`` [s]; record_every: steps per output row; out float64[rows, N_CHANNELS];
    row0: first row to write; stop_flags float64[2] (SF_*); run_data float64[N_RUN_DATA] (RD_*,
    updated); drv, path, prof, control: the driver arrays (module docstring); A float64[s, s]
    (strictly lower triangular), w float64[s], d, c float64[s]: the method's tableau with the
    weights b = w / d (:meth:`vdlab.sim.integrators.Tableau.arrays`); multistep: 0 (Runge-Kutta)
    or 3 (AB3); history float64[2, N_STATE]: the slopes of the two steps before (AB3; kept between
    chunks with the count ``run_data[RD_SMOOTH_STEPS]``).
    Returns (rows_written, stop_code, steps_done); stop_code STOP_RUNNING when the
    chunk ended without the run ending.
    """
    n_stages = w.shape[0]
    work = new_work(tire_p)
    K = np.zeros((n_stages, N_STATE))  # the stage slopes
    k1 = K[0]  # the first stage: the rhs at the step's start (the recorded row)
    xs = np.zeros(N_STATE)
    u_in = np.zeros(N_INPUTS)
    mode = np.zeros(4, dtype=np.int64)
    rc = np.zeros(RC_N)
    gout = np.zeros(GO_N)
    rates = np.zeros(2)
    for i in range(4):
        mode[i] = int(run_data[RD_ABS_MODE + i])
        cap = P[P_BRAKE_CAPACITY + i]
        work[W_OMEGA_EPS + i] = brake_speed_band(cap if cap > 0.0 else 1.0, P[P_WHEEL_INERTIA + i], dt)
    work[W_DT] = dt
    # the ABS is a sampled controller: its modes change at the steps on its own clock, whatever dt
    abs_every = max(1, int(round(P[P_ABS_CYCLE_TIME] / dt)))
    # so is the stability control, on its clock (its cycle time as packed: a whole number of steps)
    esc_on = P[P_ESC_ENABLED] > 0.5
    esc_every = max(1, int(round(P[P_ESC_CYCLE_TIME] / dt)))
    esc = run_data[RD_ESC:RD_ESC + ESC_N]
    esc_to_work(esc, work)
    # and the traction control, on its own
    tcs_on = P[P_TCS_ENABLED] > 0.5
    tcs_every = max(1, int(round(P[P_TCS_CYCLE_TIME] / dt)))
    tcs = run_data[RD_TCS:RD_TCS + TCS_N]
    tcs_to_work(tcs, work)
    total = int(stop_flags[SF_TOTAL_STEPS])
    rows = 0
    steps = 0
    code = STOP_RUNNING
    while True:
        if steps >= n_steps:
            # chunk done before any work on this step: the next call starts the same step
            # afresh, so a chunked run records and updates exactly as an unchunked one
            break
        t = run_data[RD_TIME]
        step = int(run_data[RD_STEP])
        gear = held_gear(inputs, input_dt, t)
        # discrete states of the driver, once per step
        driver_step(t, dt, x, P, tables, road, drv, run_data, rc, gout, work)
        for i in range(4):
            work[W_HINT + i] = run_data[RD_HINT + i]
        hint = _evaluate(t, x, inputs, input_dt, gear, P, tire_model, tire_p, tables, road, mode, drv, path,
                         prof, control, run_data, work, u_in, rates, k1)
        run_data[RD_PATH_HINT] = hint
        for i in range(4):  # road station hints, once per step
            run_data[RD_HINT + i] = work[W_HINT_NEW + i]
            work[W_HINT + i] = work[W_HINT_NEW + i]
        for j in range(N_INPUTS):  # the last driver value of each channel the driver sets now
            if _channel_source(t, control, j) == 1:
                run_data[RD_HELD + j] = u_in[j]
        # stop checks at the current state; a non-finite state or row is not recorded (|v| < inf is false
        # for inf and NaN; without an early exit the compiler checks several values at once)
        bad = False
        for i in range(N_STATE):
            bad |= not abs(x[i]) < math.inf
        for ch in range(N_CHANNELS):
            bad |= not abs(work[ch]) < math.inf
        if bad:
            code = STOP_NONFINITE
            break
        diverged = abs(work[CH_AX]) > DIVERGED_ACCELERATION or abs(work[CH_AY]) > DIVERGED_ACCELERATION \
            or abs(work[CH_AZ]) > DIVERGED_ACCELERATION
        for i in range(4):  # a wheel hop or spin blowing up shows first there (lifted wheels cut the body's)
            if abs(k1[X_ZU_DOT + i]) > 10.0 * DIVERGED_ACCELERATION or abs(k1[X_OMEGA + i]) > DIVERGED_SPIN_RATE:
                diverged = True
        if diverged:
            code = STOP_DIVERGED
            break
        if step % record_every == 0 and row0 + rows < out.shape[0]:
            for ch in range(N_CHANNELS):
                out[row0 + rows, ch] = work[ch]
            rows += 1
        if abs(x[X_ROLL]) > P[P_ROLLOVER_ANGLE]:
            code = STOP_ROLLOVER
            break
        lifted = 0
        for i in range(4):
            if work[CH_FZ + i] <= 0.0:
                lifted += 1
        run_data[RD_LIFT_TIMER] = run_data[RD_LIFT_TIMER] + dt if lifted >= 2 else 0.0
        if run_data[RD_LIFT_TIMER] > P[P_LIFT_OFF_TIME]:
            code = STOP_LIFT_OFF
            break
        if stop_flags[SF_STANDSTILL] > 0.5 and work[CH_SPEED] < STANDSTILL_SPEED \
                and work[CH_THROTTLE] < STANDSTILL_THROTTLE and step > 0:
            code = STOP_STANDSTILL
            break
        code = _driver_stop(drv, road, work, rc, run_data)
        if code != STOP_RUNNING:
            break
        if step >= total:
            code = STOP_END
            break
        # discrete states: ABS modes from the wheel slips and accelerations, once per control cycle
        changed = False
        if esc_on and step % esc_every == 0:
            changed = esc_cycle(t, x, P, work, esc)
        if tcs_on and step % tcs_every == 0:
            changed = tcs_cycle(t, x, P, work, tcs) or changed
        if step % abs_every == 0:
            pedal = work[CH_BRAKE_PEDAL]
            if esc_on:  # a wheel the ESC brakes is under the ABS as one the driver brakes
                for i in range(4):
                    pedal = max(pedal, work[CH_ESC_PRESSURE + i])
            if tcs_on:  # and so is one the traction control brakes
                for i in range(4):
                    pedal = max(pedal, work[CH_TCS_PRESSURE + i])
            abs_new = abs_mode_update(mode, x[X_OMEGA:X_OMEGA + 4], k1[X_OMEGA:X_OMEGA + 4], work[W_RE:W_RE + 4],
                                      work[CH_WHEEL_VX:CH_WHEEL_VX + 4], x[X_ABS:X_ABS + 4], work[CH_SPEED],
                                      work[CH_AX], pedal, P[P_ABS_ENABLED], P[P_ABS_REAR_SELECT_LOW],
                                      P[P_ABS_SLIP_RELEASE], P[P_ABS_SLIP_APPLY], P[P_ABS_DECEL_THRESHOLD],
                                      P[P_ABS_ACCEL_THRESHOLD], P[P_ABS_ACCEL_HIGH_THRESHOLD], P[P_ABS_HOLD_TIME],
                                      abs_every * dt, P[P_ABS_MIN_SPEED], P[P_ABS_YAW_DELAY_TIME],
                                      run_data[RD_YAW_DELAY_CLOCK:RD_YAW_DELAY_CLOCK + 1])
            changed = changed or abs_new
            # the valve slopes of the new modes replace the rhs's (between cycles the modes are the ones it used)
            abs_pressure_rates(mode, x[X_ABS:X_ABS + 4], ABS_RELEASE_RATE, ABS_BUILD_RATE, k1[X_ABS:X_ABS + 4])
        multistep_ok = False
        if multistep > 0:
            # AB3 needs this step's slope and the two before from one smooth piece of the motion: a
            # discrete change (ABS mode, the ESC starting or ending an intervention, gear, shift cut, an
            # input passing between table, driver and hold), a corner or jump of a table input (extrapolated
            # across, the slopes' polynomial would be off by O(dt) of the jump in slope for two steps, an
            # O(dt²) error in all) or a wheel held in its brake band starts the count again
            signature = discrete_signature(t, u_in, control, run_data)
            changed = changed or signature != run_data[RD_LAST_DISCRETE] or new_piece(inputs, input_dt, t)
            for i in range(4):
                changed = changed or (work[W_BCAP + i] > 0.0 and abs(x[X_OMEGA + i]) < work[W_OMEGA_EPS + i])
            smooth = 1.0 if changed else run_data[RD_SMOOTH_STEPS] + 1.0
            run_data[RD_SMOOTH_STEPS] = smooth
            run_data[RD_LAST_DISCRETE] = signature
            multistep_ok = smooth >= AB3_HISTORY
        if multistep_ok:
            ab3_step(x, k1, history[0], history[1], dt, x)
        else:
            # the later stages at t + c_i dt from the stage points x + dt sum_j a_ij k_j (integrators)
            for i in range(1, n_stages):
                rk_stage_point(x, A, i, K, dt, xs)
                _evaluate(t + c[i] * dt, xs, inputs, input_dt, gear, P, tire_model, tire_p, tables, road, mode,
                          drv, path, prof, control, run_data, work, u_in, rates, K[i])
            rk_combine(x, w, d, K, dt, x)
        if multistep > 0:
            for m in range(N_STATE):  # the slopes at this step and the one before, for the next steps
                history[1, m] = history[0, m]
                history[0, m] = k1[m]
        steps += 1
        run_data[RD_STEP] = step + 1
        run_data[RD_TIME] = (step + 1) * dt
    off_grid = int(run_data[RD_STEP]) % record_every != 0
    if code != STOP_RUNNING and code != STOP_END and code != STOP_NONFINITE and code != STOP_DIVERGED \
            and off_grid and row0 + rows < out.shape[0]:
        # an early stop between two output rows: its state is the last row (a non-finite or diverged one is
        # not kept)
        for ch in range(N_CHANNELS):
            out[row0 + rows, ch] = work[ch]
        rows += 1
    for i in range(4):
        run_data[RD_ABS_MODE + i] = mode[i]
    return rows, code, steps


def driver_start(model, inputs, input_dt, dt, driver, road=None):
    """What the closed-loop driver does at t = 0, as functions of the state, for the initial equilibrium.

    Returns ``(inputs_of, intended_acceleration)``: ``inputs_of(x)`` gives the inputs at t = 0 after the
    driver's overrides (its gear, clutch, pedals and steering from state ``x``, the loop's own kernels
    :func:`driver_step` and :func:`driver_stage`), and ``intended_acceleration(x)`` the acceleration its
    speed loop asks for, (v_target - v) / T_speed + a_target [m/s²], or None when the driver does not
    control the pedals.
    """
    from vdlab.driver.speed import profile_lookup
    from vdlab.model.contact import pack_road
    from vdlab.model.state import X_U
    from vdlab.sim.driver_stage import D_SPEED_AXIS, D_SPEED_TIME
    from vdlab.sim.inputs import IN_BRAKE, IN_THROTTLE

    road = model.road if road is None else pack_road(road)
    inputs = np.ascontiguousarray(inputs, dtype=float)
    rc, gout, u_in, rates = np.zeros(RC_N), np.zeros(GO_N), np.zeros(N_INPUTS), np.zeros(2)
    work = new_work(model.tire_p)

    def inputs_of(x):
        x = np.array(x, dtype=float)
        run_data = new_run_data()
        run_data[RD_GEAR_STATE:RD_GEAR_STATE + GS_N] = driver.gear_state
        run_data[RD_PATH_HINT] = driver.path_hint
        run_data[RD_HELD:RD_HELD + N_INPUTS] = driver.held_inputs
        driver_step(0.0, float(dt), x, model.P, model.tables, road, driver.record, run_data, rc, gout, work)
        interpolate_inputs(inputs, float(input_dt), 0.0, held_gear(inputs, float(input_dt), 0.0), u_in)
        driver_stage(0.0, x, u_in, model.P, driver.record, driver.path, driver.profile, driver.control,
                     run_data, work, rates)
        return u_in.copy()

    pedals = _channel_source(0.0, driver.control, IN_THROTTLE) == 1 or \
        _channel_source(0.0, driver.control, IN_BRAKE) == 1
    if driver.record[D_ACTIVE] < 0.5 or not pedals:
        return inputs_of, None

    def intended_acceleration(x):
        inputs_of(x)  # fills the path distance of the start point
        prof = driver.profile
        position = work[CH_PATH_DISTANCE] if driver.record[D_SPEED_AXIS] < 0.5 else 0.0
        v_target, a_target = profile_lookup(prof[0], prof[1], prof[2], position)
        return (v_target - x[X_U]) / driver.record[D_SPEED_TIME] + a_target  # speed_control's a_req

    return inputs_of, intended_acceleration


def simulate_arrays(model, x0, inputs, input_dt, dt, duration, output_rate, stop_on_standstill=False,
                    progress=None, road=None, driver=None, method=DEFAULT_METHOD):
    """Run the compiled loop over ``duration`` [s] and return the channel rows.

    model : VehicleModel; x0 : initial state (not modified); inputs : float64[N_INPUTS, n]
    table at ``input_dt`` [s]; dt : step [s]; output_rate [Hz] (rounded to a whole
    number of steps per row); progress : optional callable(t, duration) called
    between chunks; road : packed road tuple or RoadMap (default: the model's flat road);
    driver : :class:`DriverArrays` (default: none, :func:`open_loop_driver`);
    method : a name of :data:`vdlab.sim.integrators.TABLEAUS` or ``MULTISTEP`` (default AB3;
    checked by :func:`vdlab.sim.simulate.check_execution`, here a KeyError).
    Returns (channels [rows, N_CHANNELS], stop_reason str, stop_time [s]).
    """
    from vdlab.model.contact import pack_road

    from vdlab.errors import InputError
    from vdlab.sim import stability

    road = model.road if road is None else pack_road(road)
    driver = open_loop_driver() if driver is None else driver
    inputs = np.ascontiguousarray(inputs, dtype=float)
    problem = stability.check_step(model, x0, inputs[:, 0], dt, method, road=road)
    if problem is not None:  # the method would blow up on the vehicle's fastest mode: say so before running
        raise InputError([problem], source="simulate")
    multistep = 3 if method in MULTISTEP else 0
    A, w, d, c = TABLEAUS[MULTISTEP.get(method, method)].arrays()
    history = np.zeros((2, N_STATE))
    x = np.array(x0, dtype=float)
    total = int(round(duration / dt))
    record_every = max(1, int(round(1.0 / (output_rate * dt))))
    n_rows = total // record_every + 1
    out = np.zeros((n_rows, N_CHANNELS))
    flags = np.array([1.0 if stop_on_standstill else 0.0, float(total)])
    rd = start_run_data(driver)
    chunk = total + 1 if progress is None else max(record_every, int(round(0.5 / dt)))
    row = 0
    code = STOP_RUNNING
    while code == STOP_RUNNING:
        rows, code, _steps = run_loop(x, model.P, model.tire_model, model.tire_p, model.tables, road,
                                      inputs, float(input_dt), float(dt), chunk, record_every, out, row,
                                      flags, rd, driver.record, driver.path, driver.profile, driver.control,
                                      A, w, d, c, multistep, history)
        row += rows
        if progress is not None:
            progress(rd[RD_TIME], duration)
    reason, t_stop = run_stop(code, rd, driver, model, x0, inputs, dt, road)
    # a run to its end fills every row: no copy (a copy of a long run's rows is a second array of its size)
    return (out if row == n_rows else out[:row].copy()), reason, t_stop


def start_run_data(driver) -> np.ndarray:
    """The run data at t = 0 (:func:`new_run_data`) with the driver's start: its gearbox state, path hint
    and the inputs it holds."""
    rd = new_run_data()
    rd[RD_GEAR_STATE:RD_GEAR_STATE + GS_N] = driver.gear_state
    rd[RD_PATH_HINT] = driver.path_hint
    rd[RD_HELD:RD_HELD + N_INPUTS] = driver.held_inputs
    return rd


def run_stop(code: int, rd, driver, model, x0, inputs, dt, road) -> tuple[str, float]:
    """The stop reason's text and the stop time [s] of a run that ended with ``code`` and run data ``rd``
    (a diverged run's reason says which mode of the start state the step could not follow)."""
    from vdlab.sim import stability

    t_stop = float(rd[RD_TIME])
    reason = stop_reason_text(code, t_stop, float(rd[RD_STOP_S]), float(rd[RD_STOP_DEVIATION]),
                              float(driver.record[D_MAX_DEVIATION]))
    if code in (STOP_DIVERGED, STOP_NONFINITE):
        reason += f" ({stability.divergence_hint(model, x0, inputs[:, 0], dt, road=road)})"
    return reason, t_stop
