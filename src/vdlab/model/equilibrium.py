"""The initial state: the vehicle settled in static (quasi-static) equilibrium.

Construction (straight ahead, speed v0 along the body x axis):

0. Placement: the CG above earth point (x, y) with yaw ψ (default the
   origin, heading along x). On a road map the initial guess puts the body
   parallel to the local road plane: pitch θ = -atan(grade along ψ), roll
   φ = atan(cross slope, + left side up), and the velocity along the road
   (v0 (cos ψ, sin ψ, grade) / √(1 + grade²)); the refinement below then
   settles heave, roll and pitch on the slope and bank. At rest on a slope
   the tire deflection states are solved as well, so that the tires hold the
   car against the slope's gravity component (the brake or the gear must
   then hold the wheels).

1. Design position: the springs' preloads equal the static sprung corner
   loads (pack), so at rest the wheel travels are zero and the sprung CG sits
   at its design height h_s; each tire is deflected by Fz0 / kt, carrying the
   static wheel load Fz0 = m g l2 / (2 L) (front) or m g l1 / (2 L) (rear).
2. Rolling: wheels spin at ω = v0 / R_e (R_e at the static load); the tire
   deflection states start at their steady values; the engine speed matches
   the wheels through the initial gear (idle in neutral).
3. Refinement: a few Newton steps (finite-difference Jacobian of the
   compiled rhs) on the heave, roll, pitch and wheel travels — and, when
   rolling, the wheel spins and longitudinal tire states — so that the body's
   vertical, roll and pitch accelerations and the wheel-travel accelerations
   vanish, the tire states are steady and each wheel decelerates with the
   car (ω̇ R_e = u̇). Aero lift, rolling resistance and the drive or drag
   torque are thereby balanced at t = 0, so a straight run shows no
   start-up transient.
"""

from __future__ import annotations

import numpy as np

from vdlab.model.body import rotation_body_to_earth
from vdlab.model.contact import RC_N, RC_NX, RC_NY, RC_NZ, RC_Z, pack_road, road_contact
from vdlab.model.derivatives import W_DT, W_OMEGA_EPS, W_RE, new_work, rhs
from vdlab.model.pack import (P_BRAKE_CAPACITY, P_FINAL_DRIVE, P_FRONT_SHARE, P_GEAR_COUNT, P_GEAR_OFFSET,
                              P_IDLE_SPEED, P_REVERSE_RATIO, P_STATIC_LOAD, P_WHEEL_INERTIA)
from vdlab.model.electric import ED_INITIAL_SOC
from vdlab.model.pack import P_ELECTRIC_DRIVE
from vdlab.model.state import X_STATE_OF_CHARGE
from vdlab.model.state import X_STEERING_PINION
from vdlab.model.state import (N_STATE, X_ABS, X_DRIVER_SPEED, X_DRIVER_STEER, X_R, X_X, X_Y, X_ENGINE_SPEED, X_OMEGA, X_P, X_PITCH, X_Q, X_ROLL,
                               X_TIRE_U, X_TIRE_V, X_U, X_V, X_W, X_YAW, X_Z, X_ZU, X_ZU_DOT)
from vdlab.model.tires.common import OUT_RE, TIRE_NOUT
from vdlab.sim.inputs import IN_CLUTCH, IN_GEAR, IN_ROAD_FRICTION, IN_STEERING_WHEEL, N_INPUTS

__all__ = ["initial_state", "evaluate_rhs", "fresh_work", "default_inputs", "road_slopes"]


def default_inputs(gear: int = 0) -> np.ndarray:
    """Driver inputs with no pedal, straight steering, friction 1 and ``gear``."""
    u = np.zeros(N_INPUTS)
    u[IN_GEAR] = gear
    u[IN_ROAD_FRICTION] = 1.0
    return u


def fresh_work(model, dt=1e-3) -> np.ndarray:
    """The rhs's work array as a run starts it: the tire lanes loaded, the step and the brakes' speed bands set."""
    from vdlab.model.brakes import brake_speed_band

    work = new_work(model.tire_p)
    work[W_DT] = dt
    for i in range(4):
        cap = model.P[P_BRAKE_CAPACITY + i]
        work[W_OMEGA_EPS + i] = brake_speed_band(cap if cap > 0 else 1.0, model.P[P_WHEEL_INERTIA + i], dt)
    return work


def evaluate_rhs(model, x, u_in, t=0.0, dt=1e-3, road=None, work=None, xdot=None):
    """The staged rhs at state x and inputs u_in, from Python: returns (xdot, work).

    ``road``: packed road tuple (default: the model's flat road); ``work``: a copy of :func:`fresh_work` of
    this model and step to evaluate in (a series of evaluations makes the template once), default a new one;
    ``xdot``: a float64[N_STATE] to write the rates into (zeroed first), default a new one.
    """
    work = fresh_work(model, dt) if work is None else work
    if xdot is None:
        xdot = np.zeros(N_STATE)
    else:
        xdot[:] = 0.0
    mode = np.zeros(4, dtype=np.int64)
    rhs(t, np.asarray(x, dtype=float), np.asarray(u_in, dtype=float), model.P, model.tire_model, model.tire_p,
        model.tables, model.road if road is None else road, mode, work, xdot)
    return xdot, work


def _total_ratio(model, gear: int) -> float:
    P = model.P
    if gear == 0:
        return 0.0
    if gear < 0:
        return -P[P_REVERSE_RATIO] * P[P_FINAL_DRIVE]
    n = int(P[P_GEAR_COUNT])
    return model.tables[int(P[P_GEAR_OFFSET]) + min(gear, n) - 1] * P[P_FINAL_DRIVE]


def _engaged_ratio(model, gear, u_in) -> float:
    return 0.0 if u_in[IN_CLUTCH] > 0.5 else _total_ratio(model, gear)


def _match_engine(model, x, gear, u_in):
    """Engine speed locked to the driven wheels through the gear (left alone when disengaged)."""
    P = model.P
    i_tot = _engaged_ratio(model, gear, u_in)
    if i_tot == 0.0:
        return
    s = P[P_FRONT_SHARE]
    w_in = i_tot * (0.5 * s * (x[X_OMEGA] + x[X_OMEGA + 1]) + 0.5 * (1 - s) * (x[X_OMEGA + 2] + x[X_OMEGA + 3]))
    x[X_ENGINE_SPEED] = w_in


def _horizontal_velocity(x, v0, direction=(1.0, 0.0, 0.0), R=None):
    """Body velocity of a CG moving at v0 along the earth unit vector ``direction``: v_body = Rᵀ v0 d
    (``R``: a float[9] to write the rotation into, a new one by default)."""
    R = np.zeros(9) if R is None else R
    rotation_body_to_earth(x[X_ROLL], x[X_PITCH], x[X_YAW], R)
    ex, ey, ez = (v0 * c for c in direction)
    x[X_U] = R[0] * ex + R[3] * ey + R[6] * ez
    x[X_V] = R[1] * ex + R[4] * ey + R[7] * ez
    x[X_W] = R[2] * ex + R[5] * ey + R[8] * ez


def road_slopes(road, x, y, yaw):
    """(height [m], grade along ``yaw`` [-], cross slope, + left side up [-]) of a packed road at (x, y)."""
    out = np.zeros(RC_N)
    road_contact(float(x), float(y), road, 1.0, -1, out)
    nx, ny, nz = out[RC_NX], out[RC_NY], out[RC_NZ]
    c, s = np.cos(yaw), np.sin(yaw)
    grade = -(nx * c + ny * s) / nz  # surface gradient -n_h/n_z along the heading
    cross = (nx * s - ny * c) / nz  # ... and along the left normal (-sin ψ, cos ψ)
    return float(out[RC_Z]), float(grade), float(cross)


def initial_state(model, initial_speed: float = 0.0, initial_gear: int = 0, inputs=None,
                  iterations: int = 8, road=None, position=(0.0, 0.0, 0.0), inputs_of=None,
                  hold_acceleration=None) -> np.ndarray:
    """Initial state vector [N_STATE] in equilibrium at ``initial_speed`` [m/s] in ``initial_gear``.

    ``inputs``: the driver inputs at t = 0 (IN_* layout, e.g. ``table[:, 0]``);
    default: no pedals, straight ahead, friction 1. ``road``: a RoadMap or packed
    road (default: the model's flat road); ``position``: (x [m], y [m], yaw [rad]) of the CG.
    The driver states start at zero except the steering-wheel state, which starts
    at the steering-wheel input of ``inputs``.

    A closed-loop driver sets its inputs from the state: ``inputs_of(x)`` returns them
    (IN_* layout) and the equilibrium is solved with them. With ``hold_acceleration``
    [m/s²] (a rolling start) the driver's speed-integral state ``X_DRIVER_SPEED`` is an
    unknown too, found so that the car accelerates as the driver intends: the integral
    then holds the bias of its speed loop, as it does in a steady state.
    """
    from vdlab.model.tires.kernel import tire_point

    P = model.P
    road = model.road if road is None else pack_road(road)
    u_in = default_inputs(initial_gear) if inputs is None else np.array(inputs, dtype=float)
    u_in[IN_GEAR] = initial_gear
    v0 = float(initial_speed)
    x = np.zeros(N_STATE)
    x0, y0, yaw0 = (float(c) for c in position)
    z_road, grade, cross = road_slopes(road, x0, y0, yaw0)
    x[X_X], x[X_Y], x[X_YAW] = x0, y0, yaw0
    x[X_PITCH] = -np.arctan(grade)  # body parallel to the road plane: nose up uphill (θ < 0)
    x[X_ROLL] = np.arctan(cross / np.sqrt(1.0 + grade * grade))  # left side up: right side down, φ > 0
    x[X_Z] = z_road + model.derived.sprung_cg_height
    x[X_DRIVER_STEER] = u_in[IN_STEERING_WHEEL]
    x[X_STEERING_PINION] = u_in[IN_STEERING_WHEEL]  # the steering gear's pinion with the steering wheel
    norm = np.sqrt(1.0 + grade * grade)
    direction = (np.cos(yaw0) / norm, np.sin(yaw0) / norm, grade / norm)  # along the road surface
    sloped = abs(grade) > 1e-9 or abs(cross) > 1e-9
    x[X_U] = v0
    for i in range(4):
        out = tire_point(model.tire_model[i], model.tire_p[i], P[P_STATIC_LOAD + i], 0.0, 0.0, 0.0, v0, 0.0, 0.0,
                         1.0)
        x[X_OMEGA + i] = v0 / out[OUT_RE]  # free rolling ω = v / R_e
    x[X_ABS:X_ABS + 4] = 1.0
    x[X_ENGINE_SPEED] = P[P_IDLE_SPEED]
    x[X_STATE_OF_CHARGE] = P[P_ELECTRIC_DRIVE + ED_INITIAL_SOC]  # 0 without an electric drive
    _match_engine(model, x, initial_gear, u_in)
    rolling = abs(v0) > 0.5
    free_engine = _engaged_ratio(model, initial_gear, u_in) == 0.0
    unknowns = [X_Z, X_ROLL, X_PITCH] + [X_ZU + i for i in range(4)]
    holding = inputs_of is not None and hold_acceleration is not None and rolling
    if holding:
        unknowns += [X_DRIVER_SPEED]
    if rolling:
        unknowns += [X_TIRE_U + i for i in range(4)] + [X_TIRE_V + i for i in range(4)]
        unknowns += [X_OMEGA + i for i in range(4)]
    elif sloped:
        unknowns += [X_TIRE_U + i for i in range(4)] + [X_TIRE_V + i for i in range(4)]
    if free_engine:
        # a disengaged engine settles on its idle governor on its own: solve ω̇_e = 0 in one dimension
        from scipy.optimize import brentq

        def engine_accel(we):
            xx = x.copy()
            xx[X_ENGINE_SPEED] = we
            return evaluate_rhs(model, xx, u_in, road=road)[0][X_ENGINE_SPEED]

        lo, hi = 0.5 * P[P_IDLE_SPEED], 1.5 * P[P_IDLE_SPEED]
        if engine_accel(lo) > 0.0 > engine_accel(hi):
            x[X_ENGINE_SPEED] = brentq(engine_accel, lo, hi, xtol=1e-12)
    unknowns = np.array(unknowns)

    def inputs(xx):
        if inputs_of is None:
            return u_in
        u = np.array(inputs_of(xx), dtype=float)
        u[IN_GEAR] = initial_gear
        return u

    template = fresh_work(model)  # each evaluation starts from a copy, as from a new work array
    rotation = np.zeros(9)
    # the residual: rates that vanish in the steady state, then (holding) the intended acceleration, then
    # (rolling) each wheel's free rolling ω R_e = u
    # (in this order: the least-squares step's rounding depends on it)
    balanced = [X_W, X_P, X_Q] + [X_ZU_DOT + i for i in range(4)]
    transient = [X_TIRE_U + i for i in range(4)] + [X_TIRE_V + i for i in range(4)] if rolling else \
        [X_U, X_V, X_R] if sloped else []  # at rest on a slope: the tires hold the car
    n_res = len(balanced) + (1 if holding else 0) + len(transient) + (4 if rolling else 0)
    at_hold = len(balanced)
    at_transient = at_hold + (1 if holding else 0)
    balanced, transient = np.array(balanced), np.array(transient, dtype=np.int64)
    rates = np.zeros(N_STATE)

    def residual(xx):
        _horizontal_velocity(xx, v0, direction, rotation)
        u = inputs(xx)
        _match_engine(model, xx, initial_gear, u)
        xd, work = evaluate_rhs(model, xx, u, road=road, work=template.copy(), xdot=rates)
        res = np.empty(n_res)
        res[:at_hold] = xd[balanced]
        if holding:
            res[at_hold] = xd[X_U] - hold_acceleration
        res[at_transient:at_transient + len(transient)] = xd[transient]
        if rolling:
            res[n_res - 4:] = xd[X_OMEGA:X_OMEGA + 4] * work[W_RE:W_RE + 4] - xd[X_U]
        return res

    best, best_norm = x.copy(), np.max(np.abs(residual(x)))
    for _ in range(iterations):
        r0 = residual(x)
        norm = np.max(np.abs(r0))
        if not np.isfinite(norm):
            break
        if norm < best_norm:
            best, best_norm = x.copy(), norm
        if norm < 1e-10:
            break
        J = np.zeros((len(r0), len(unknowns)))
        for j, k in enumerate(unknowns):
            h = 1e-7 * max(1.0, abs(x[k]))
            xp = x.copy()
            xp[k] += h
            J[:, j] = (residual(xp) - r0) / h
        dx = np.linalg.lstsq(J, -r0, rcond=None)[0]
        x[unknowns] += dx
    # keep the best iterate: inputs with no quasi-static state (e.g. a locking brake) do not diverge it
    norm = np.max(np.abs(residual(x)))
    if not (np.isfinite(norm) and norm <= best_norm):
        x = best
    _horizontal_velocity(x, v0, direction)
    _match_engine(model, x, initial_gear, inputs(x))
    return x
