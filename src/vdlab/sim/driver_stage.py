"""The closed-loop driver stage of the compiled run loop (:mod:`vdlab.sim.loop`).

The driver's record layout ``drv[D_*]``, the per-channel control table
``control[2, N_INPUTS]`` and the run-data slots ``run_data[RD_*]`` that the
loop and the driver share (the loop's mutable data between chunks) are
declared here, with:

- :func:`driver_step`, once per step: the road under the CG and, with a
  driver, the gearbox (gear, clutch, throttle cut; launch from standstill)
  and the engaged gear's ratio, efficiency and rotating-mass factor;
- :func:`driver_stage`, at every integration stage: ``preview_distance`` →
  ``path_preview`` → ``steering_gain`` → ``steering_rate`` →
  ``limit_steering_rate`` (the steering-wheel angle δ is the state
  ``X_DRIVER_STEER``), ``profile_lookup`` → ``speed_control``; it overrides
  the inputs it owns.

At time t an input channel is *held* if t >= ``control[CTRL_HOLD_FROM, j]``,
else set by the *driver* if t < ``control[CTRL_DRIVER_UNTIL, j]``, else taken
from the open-loop *table* (:func:`channel_source`).
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.driver.gear import GO_BLIP, GO_CLUTCH, GO_GEAR, GO_THROTTLE, GS_N, clutch_pedal_law, gear_control
from vdlab.driver.limits import limited_steering_rate
from vdlab.driver.tracking import heading_at, tracking_steering_rate
from vdlab.driver.path import path_preview
from vdlab.driver.speed import profile_lookup, speed_control
from vdlab.driver.steering import limit_steering_rate, preview_distance, steering_gain, steering_rate
from vdlab.jit import jit
from vdlab.model.brakes import ABS_BUILD
from vdlab.model.contact import RC_NX, RC_NY, RC_NZ, RC_Z, road_contact
from vdlab.model.esc import ESC_N
from vdlab.model.traction import TCS_N
from vdlab.model.pack import (P_AIR_DENSITY, P_DRAG_AREA, P_ENGINE_CURVE_SPEED_MAX, P_ENGINE_CURVE_SPEED_MIN,
                              P_ENGINE_DRAG, P_ENGINE_FULL, P_ENGINE_INERTIA, P_FINAL_DRIVE, P_GEAR_COUNT,
                              P_FRONT_SHARE, P_GEAR_OFFSET, P_GEARBOX_INERTIA, P_MASS, P_REVERSE_RATIO,
                              P_ROLLING_F0, P_ROLLING_FV)
from vdlab.model.powertrain import ENGINE_CURVE_SIZE, gear_ratio_and_efficiency, rotating_mass_factor
from vdlab.model.state import X_DRIVER_SPEED, X_DRIVER_STEER, X_ENGINE_SPEED, X_OMEGA, X_U, X_V, X_X, X_Y, X_YAW
from vdlab.model.state import X_R
from vdlab.sim.channels import (CH_LATERAL_DEVIATION, CH_PATH_DISTANCE, CH_PREVIEW_DISTANCE,
                                CH_PREVIEW_HEADING, CH_ROAD_BANK, CH_ROAD_GRADE, CH_ROAD_HEIGHT,
                                CH_TARGET_SPEED)
from vdlab.sim.inputs import IN_BRAKE, IN_CLUTCH, IN_GEAR, IN_STEERING_WHEEL, IN_THROTTLE, N_INPUTS


# run_data slots (the loop's mutable data between chunks)
RD_TIME = 0  # time at the current state [s]
RD_STEP = 1  # steps done since t = 0
RD_LIFT_TIMER = 2  # time with two or more wheels off the ground [s]
RD_ABS_MODE = 3  # ABS mode of each wheel (4 slots, integer-valued)
RD_HINT = 7  # road station hint of each tire (4)
RD_HINT_CG = 11  # road station hint under the CG
RD_PATH_HINT = 12  # driver path segment of the CG's foot point
RD_GEAR_STATE = 13  # gear_control discrete state (GS_N slots)
RD_GEAR = RD_GEAR_STATE + GS_N  # driver's gear for this step
RD_CLUTCH = RD_GEAR + 1  # driver's clutch pedal for this step
RD_CUT = RD_GEAR + 2  # throttle factor for this step: 0 during a shift, else 1
RD_RATIO = RD_GEAR + 3  # total ratio of the driver's gear
RD_EFFICIENCY = RD_GEAR + 4  # its efficiency
RD_MASS_FACTOR = RD_GEAR + 5  # rotating-mass factor λ of the gear
RD_ROAD_ANGLE = RD_GEAR + 6  # road slope angle under the CG along the heading (+ uphill) [rad]
RD_HELD = RD_GEAR + 7  # last driver value of each input channel (N_INPUTS)
RD_STOP_S = RD_HELD + N_INPUTS  # distance s at a road or path stop [m]
RD_STOP_DEVIATION = RD_STOP_S + 1  # lateral deviation at a path stop [m]
RD_SMOOTH_STEPS = RD_STOP_DEVIATION + 1  # multistep methods: slopes recorded since the last discrete change
RD_LAST_DISCRETE = RD_SMOOTH_STEPS + 1  # the discrete signature of the step before (loop.discrete_signature)
RD_YAW_DELAY_CLOCK = RD_LAST_DISCRETE + 1  # ABS: time since the front axle's first release (< 0: none yet)
RD_BLIP = RD_YAW_DELAY_CLOCK + 1  # throttle of the gearbox's rev-matching blip during a down-shift
RD_ESC = RD_BLIP + 1  # the stability control's state block (model.esc: ESC_N slots)
RD_TCS = RD_ESC + ESC_N  # the traction control's state block (model.traction: TCS_N slots)
N_RUN_DATA = RD_TCS + TCS_N

# driver record drv[D_*]
D_ACTIVE = 0  # 1: a closed-loop driver runs
D_PREVIEW_TIME = 1  # T_p [s]
D_MIN_PREVIEW = 2  # L_min [m]
D_TAU = 3  # response delay τ [s]
D_GAIN = 4  # K_d [-]; <= 0: derived (steering_gain with the effective wheelbase l + K_us v²)
D_STEERING_RATIO = 5  # i_s [-]
D_WHEELBASE = 6  # l [m]
D_UNDERSTEER = 7  # understeer gradient K_us [rad/(m/s²)] of the derived gain
D_MAX_ANGLE = 8  # steering-wheel angle limit [rad]
D_MAX_RATE = 9  # steering-wheel rate limit [rad/s]
D_COURSE = 10  # 1: the driver compares the path heading with the course angle ψ + β (else the yaw ψ)
D_SPEED_TIME = 11  # T_speed [s]
D_SPEED_INTEGRAL_TIME = 12  # T_i [s] of the speed loop's integral action (<= 0: none)
D_DEAD_BAND = 13  # force band between closed throttle and braking [N]
D_SPEED_AXIS = 14  # 0: target speed against path distance, 1: against time
D_GEAR_AUTO = 15  # 1: automatic gearbox, 0: fixed gear D_FIXED_GEAR
D_N_GEARS = 16
D_UPSHIFT = 17  # [rad/s]
D_DOWNSHIFT = 18  # [rad/s]
D_SHIFT_TIME = 19  # [s]
D_CLUTCH_OPEN = 20  # [rad/s]
D_CLUTCH_FULL = 21  # [rad/s]
D_STOP_SPEED = 22  # [m/s]
D_WHEEL_RADIUS = 23  # loaded radius of the driven wheels [m]
D_BRAKE_MAX = 24  # brake torque of all four wheels at full pedal [N m]
D_SPIN_INERTIA = 25  # spin inertia of the four wheels [kg m²]
D_PATH_DS = 26  # path table spacing [m]
D_PATH_LENGTH = 27  # path length [m]
D_STOP_AT_END = 28  # 1: stop at the end of the path
D_MAX_DEVIATION = 29  # |lateral deviation| above which the run stops [m] (inf: none)
D_ROAD_CHECK = 30  # 1: stop when the CG leaves the road map (needs a road map)
D_ROAD_MARGIN = 31  # distance allowed beyond the lane edge [m]
D_FIXED_GEAR = 32  # gear when D_GEAR_AUTO = 0
D_UPSHIFT_LIGHT = 33  # closed-throttle up-shift line [rad/s]
D_DOWNSHIFT_COAST = 34  # closed-throttle down-shift line [rad/s]
D_LATERAL_LIMIT = 35  # a_lim [m/s²] of the requested curvature (<= 0: none; driver.limits)
D_SLIP_LIMIT = 36  # α_peak [rad] of the front tires the steering stays within (<= 0: none)
D_CG_TO_FRONT = 37  # l_f [m] (front slip angle of the slip limit)
D_LEAD_TIME = 38  # T_a [s] of the tracking driver's feed-forward (<= 0: the preview-point law; driver.tracking)
D_WINDOW_TIME = 39  # T_w [s], its window
N_DRIVER = 40

CTRL_DRIVER_UNTIL = 0
CTRL_HOLD_FROM = 1
SPEED_INTEGRAL_WINDOW = 1.0  # m/s: the integral acts only within this speed error (conditional anti-windup)
SPEED_INTEGRAL_LIMIT = 2.0  # m/s²: bound of the integral action


def new_run_data() -> np.ndarray:
    """Run data at t = 0: time 0, no steps, ABS modes BUILD, road hints unknown (-1)."""
    rd = np.zeros(N_RUN_DATA)
    rd[RD_ABS_MODE:RD_ABS_MODE + 4] = ABS_BUILD
    rd[RD_YAW_DELAY_CLOCK] = -1.0
    rd[RD_HINT:RD_HINT + 4] = -1.0
    rd[RD_HINT_CG] = -1.0
    rd[RD_CUT] = 1.0
    rd[RD_EFFICIENCY] = 1.0
    rd[RD_MASS_FACTOR] = 1.0
    rd[RD_LAST_DISCRETE] = math.nan  # no step before the first
    return rd


class DriverArrays:
    """The driver's arrays for the loop: ``record`` (D_*), ``path`` [5, n] (x, y, heading, curvature and the
    tracking driver's learned steering [rad] at each point), ``profile`` [3, m],
    ``control`` [2, N_INPUTS], the initial ``gear_state`` (GS_N), ``path_hint`` (segment of s0) and
    ``held_inputs`` (N_INPUTS): the driver's values before the first step (the gearbox's shift lines read
    the accelerator from them; the run start sets them to its inputs at t = 0)."""

    def __init__(self, record, path, profile, control, gear_state=None, path_hint=0.0):
        self.held_inputs = np.zeros(N_INPUTS)
        self.record = np.ascontiguousarray(record, dtype=np.float64)
        self.path = np.ascontiguousarray(path, dtype=np.float64)
        self.profile = np.ascontiguousarray(profile, dtype=np.float64)
        self.control = np.ascontiguousarray(control, dtype=np.float64)
        self.gear_state = np.zeros(GS_N) if gear_state is None else np.asarray(gear_state, dtype=np.float64)
        self.path_hint = float(path_hint)


def open_loop_driver(road_check: bool = False, road_margin: float = 1.0) -> DriverArrays:
    """Inactive driver (every input from the table); ``road_check``: still stop when leaving a road map."""
    drv = np.zeros(N_DRIVER)
    drv[D_MAX_DEVIATION] = math.inf
    drv[D_ROAD_CHECK] = 1.0 if road_check else 0.0
    drv[D_ROAD_MARGIN] = road_margin
    control = np.empty((2, N_INPUTS))
    control[CTRL_DRIVER_UNTIL] = -math.inf
    control[CTRL_HOLD_FROM] = math.inf
    path = np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    prof = np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]])
    return DriverArrays(drv, path, prof, control)


@jit
def driver_step(t, dt, x, P, tables, road, drv, run_data, rc, gout, work):
    """Once per step at state x, time t [s]: the road under the CG (channels, road angle) and,
    with a driver, the gearbox (gear, clutch, throttle cut) and the gear's ratio, efficiency and λ.
    ``rc`` float64[RC_N], ``gout`` float64[GO_N]: scratch."""
    run_data[RD_HINT_CG] = road_contact(x[X_X], x[X_Y], road, 1.0, int(run_data[RD_HINT_CG]), rc)
    c, s = math.cos(x[X_YAW]), math.sin(x[X_YAW])
    nx, ny, nz = rc[RC_NX], rc[RC_NY], rc[RC_NZ]
    grade = -(nx * c + ny * s) / nz  # surface gradient -n_h/n_z along the heading
    work[CH_ROAD_HEIGHT] = rc[RC_Z]
    work[CH_ROAD_GRADE] = grade
    work[CH_ROAD_BANK] = (nx * s - ny * c) / nz  # ... along the left normal (-sin ψ, cos ψ)
    run_data[RD_ROAD_ANGLE] = math.atan(grade)
    if drv[D_ACTIVE] < 0.5:
        return
    we = x[X_ENGINE_SPEED]
    off = int(P[P_GEAR_OFFSET])
    n = int(P[P_GEAR_COUNT])
    if drv[D_GEAR_AUTO] > 0.5:
        gs = run_data[RD_GEAR_STATE:RD_GEAR_STATE + GS_N]
        v = x[X_U]
        radius = drv[D_WHEEL_RADIUS]
        # braking slip of the driven wheels (share-weighted mean speed against the vehicle's)
        s_f = P[P_FRONT_SHARE]
        w_driven = 0.5 * s_f * (x[X_OMEGA] + x[X_OMEGA + 1]) + 0.5 * (1.0 - s_f) * (x[X_OMEGA + 2] + x[X_OMEGA + 3])
        slip = 1.0 - w_driven * radius / v if v > 1.0 else 0.0
        # throttle request 1: GO_THROTTLE is then the shift's throttle factor (0 while shifting); the shift
        # lines follow the driver's last accelerator value
        gear_control(gs, we, v, v * P[P_FINAL_DRIVE] / radius, tables[off:off + n], run_data[RD_HELD + IN_THROTTLE],
                     slip, 1.0, t, dt, drv[D_N_GEARS], drv[D_UPSHIFT], drv[D_DOWNSHIFT], drv[D_UPSHIFT_LIGHT],
                     drv[D_DOWNSHIFT_COAST], drv[D_SHIFT_TIME], drv[D_CLUTCH_OPEN], drv[D_CLUTCH_FULL],
                     drv[D_STOP_SPEED], gout)
        gear, clutch, cut, blip = gout[GO_GEAR], gout[GO_CLUTCH], gout[GO_THROTTLE], gout[GO_BLIP]
    else:
        gear = drv[D_FIXED_GEAR]
        clutch = clutch_pedal_law(we, drv[D_CLUTCH_OPEN], drv[D_CLUTCH_FULL])
        cut, blip = 1.0, 0.0
    run_data[RD_BLIP] = blip
    ratio, eff = gear_ratio_and_efficiency(gear, tables[off:off + n], tables[off + n:off + 2 * n],
                                           P[P_REVERSE_RATIO], P[P_FINAL_DRIVE])
    run_data[RD_GEAR] = gear
    run_data[RD_CLUTCH] = clutch
    run_data[RD_CUT] = cut
    run_data[RD_RATIO] = ratio
    run_data[RD_EFFICIENCY] = eff
    # rotating-mass factor of the engaged gear (Wong ch. 3), for the speed controller's m_eq
    run_data[RD_MASS_FACTOR] = rotating_mass_factor(P[P_MASS], drv[D_WHEEL_RADIUS], P[P_ENGINE_INERTIA],
                                                    P[P_GEARBOX_INERTIA], ratio, eff, drv[D_SPIN_INERTIA])


@jit
def channel_source(t, control, j):
    """0: table, 1: driver, 2: held last driver value, for input channel j at time t [s]."""
    if t >= control[CTRL_HOLD_FROM, j]:
        return 2
    if t < control[CTRL_DRIVER_UNTIL, j]:
        return 1
    return 0


@jit
def driver_stage(t, x, u_in, P, drv, path, prof, control, run_data, work, rates):
    """The closed-loop driver at one integration stage (time t [s], stage state x).

    Overrides the inputs it owns in ``u_in``, writes the driver channels into
    ``work`` and the rates of the driver states into ``rates`` (2: dδ/dt [rad/s],
    d(integral)/dt [m/s³]). Returns the path segment of the foot point (the next hint).
    """
    rates[0] = 0.0
    rates[1] = 0.0
    if drv[D_ACTIVE] < 0.5:
        return run_data[RD_PATH_HINT]
    u = x[X_U]
    psi = x[X_YAW]
    if drv[D_COURSE] > 0.5 and u > 1.0:
        psi += math.atan2(x[X_V], u)  # course angle ν = ψ + β: the direction of travel
    L = preview_distance(u, drv[D_PREVIEW_TIME], drv[D_MIN_PREVIEW])
    psi1, dev, s_here, _s_prev, hint = path_preview(path[0], path[1], path[2], path[3], drv[D_PATH_DS],
                                                    x[X_X], x[X_Y], psi, L, run_data[RD_PATH_HINT])
    work[CH_LATERAL_DEVIATION] = dev
    work[CH_PATH_DISTANCE] = s_here
    work[CH_PREVIEW_HEADING] = psi1
    work[CH_PREVIEW_DISTANCE] = L
    # steering wheel: the preview driver's state δ
    delta = x[X_DRIVER_STEER]
    src = channel_source(t, control, IN_STEERING_WHEEL)
    if src != 0:
        u_in[IN_STEERING_WHEEL] = delta
    if src == 1:
        gain = drv[D_GAIN]
        if gain <= 0.0:
            # linear single-track steady state δ_H = i_s (l + K_us v²)/R (Wong §5.1): effective wheelbase
            gain = steering_gain(drv[D_STEERING_RATIO], drv[D_WHEELBASE] + drv[D_UNDERSTEER] * u * u, L)
        if drv[D_LEAD_TIME] > 0.0:  # the tracking driver: curvature ahead and the error at the car
            l_eff = drv[D_WHEELBASE] + drv[D_UNDERSTEER] * u * u
            rate = tracking_steering_rate(delta, psi, path[2], drv[D_PATH_DS], s_here, dev, u, x[X_V], x[X_R],
                                          drv[D_LEAD_TIME], drv[D_WINDOW_TIME], drv[D_PREVIEW_TIME], drv[D_TAU],
                                          drv[D_STEERING_RATIO], l_eff, drv[D_LATERAL_LIMIT],
                                          drv[D_SLIP_LIMIT], drv[D_CG_TO_FRONT],
                                          heading_at(path[4], drv[D_PATH_DS], s_here))
        elif drv[D_LATERAL_LIMIT] > 0.0 or drv[D_SLIP_LIMIT] > 0.0:  # the driver at the friction limit
            rate = limited_steering_rate(delta, psi, psi1, dev, L, drv[D_TAU], gain, u, x[X_V], x[X_R],
                                         drv[D_LATERAL_LIMIT], drv[D_SLIP_LIMIT], drv[D_STEERING_RATIO],
                                         drv[D_CG_TO_FRONT])
        else:
            rate = steering_rate(delta, psi, psi1, dev, L, drv[D_TAU], gain)
        rates[0] = limit_steering_rate(delta, rate, drv[D_MAX_ANGLE], drv[D_MAX_RATE])
    # pedals: speed controller with integral action
    position = s_here if drv[D_SPEED_AXIS] < 0.5 else t
    v_target, a_target = profile_lookup(prof[0], prof[1], prof[2], position)
    work[CH_TARGET_SPEED] = v_target
    src_t = channel_source(t, control, IN_THROTTLE)
    src_b = channel_source(t, control, IN_BRAKE)
    if src_t == 1 or src_b == 1:
        integral = x[X_DRIVER_SPEED]
        engaged = 1.0 if run_data[RD_CUT] > 0.5 else 0.0
        throttle, brake = speed_control(u, v_target, a_target + integral, drv[D_SPEED_TIME], P[P_MASS],
                                        run_data[RD_MASS_FACTOR], run_data[RD_ROAD_ANGLE], P[P_AIR_DENSITY],
                                        P[P_DRAG_AREA], 1.0, P[P_ROLLING_F0], P[P_ROLLING_FV],
                                        drv[D_WHEEL_RADIUS], run_data[RD_RATIO], run_data[RD_EFFICIENCY],
                                        engaged, x[X_ENGINE_SPEED], P[P_ENGINE_FULL:P_ENGINE_FULL + ENGINE_CURVE_SIZE],
                                        P[P_ENGINE_DRAG:P_ENGINE_DRAG + 2], P[P_ENGINE_CURVE_SPEED_MIN],
                                        P[P_ENGINE_CURVE_SPEED_MAX], drv[D_BRAKE_MAX], drv[D_DEAD_BAND])
        throttle = throttle * run_data[RD_CUT] + run_data[RD_BLIP]  # cut during a shift, a down-shift's blip
        if src_t == 1:
            u_in[IN_THROTTLE] = throttle
        if src_b == 1:
            u_in[IN_BRAKE] = brake
        err = v_target - u
        ti = drv[D_SPEED_INTEGRAL_TIME]
        # PI speed loop: dI/dt = e / (T_speed T_i); conditional integration (anti-windup)
        if ti > 0.0 and abs(err) < SPEED_INTEGRAL_WINDOW and throttle < 1.0 and brake < 1.0 \
                and (abs(integral) < SPEED_INTEGRAL_LIMIT or integral * err < 0.0):
            rates[1] = err / (drv[D_SPEED_TIME] * ti)
    if src_t == 2:
        u_in[IN_THROTTLE] = run_data[RD_HELD + IN_THROTTLE]
    if src_b == 2:
        u_in[IN_BRAKE] = run_data[RD_HELD + IN_BRAKE]
    src = channel_source(t, control, IN_CLUTCH)
    if src == 1:
        u_in[IN_CLUTCH] = run_data[RD_CLUTCH]
    elif src == 2:
        u_in[IN_CLUTCH] = run_data[RD_HELD + IN_CLUTCH]
    src = channel_source(t, control, IN_GEAR)
    if src == 1:
        u_in[IN_GEAR] = run_data[RD_GEAR]
    elif src == 2:
        u_in[IN_GEAR] = run_data[RD_HELD + IN_GEAR]
    return hint


__all__ = ["driver_step", "driver_stage", "channel_source", "new_run_data", "open_loop_driver", "DriverArrays",
           "N_RUN_DATA", "N_DRIVER", "SPEED_INTEGRAL_WINDOW", "SPEED_INTEGRAL_LIMIT"] + \
    [name for name in list(globals()) if name.startswith(("RD_", "D_", "CTRL_"))]
