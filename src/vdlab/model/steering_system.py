"""The steering system: kingpin moments, rack force, steering-wheel torque, column, friction and assist.

The linkage (:mod:`vdlab.model.steering`) turns a steering-wheel angle into
the two road-wheel angles. This module adds what the driver feels: the
moment of each front tire's forces and moments about its steering axis, the
rack force they make through the steering arms, the torque at the steering
wheel through the steering gear, and — when the steering system moves on its
own — its dynamics (column stiffness, inertia, friction, power assist).

Kingpin moment (per front wheel, positive turning the wheel left, ISO 8855)
----------------------------------------------------------------------------
Gillespie, *Fundamentals of Vehicle Dynamics* (1992), ch. 8 "Steering
systems", eqs. (8-1) to (8-4) (vertical, lateral, tractive force and aligning
moment; equation numbers recalled [R], not checked against the book),
written per wheel with the side ``s`` (+1 left, -1 right) and the ISO signs
of the tire forces (wheel axes); Milliken & Milliken, *Race Car Vehicle
Dynamics*, ch. 19, for the steering-axis geometry::

    M_k = M_z                           aligning moment (pneumatic trail inside), eq. (8-4)
        - n F_y                         lateral force on the mechanical trail n, eq. (8-2)
        - s r_s F_x                     longitudinal force on the scrub radius r_s, eq. (8-3)
        - F_z a sin λ cos λ sin δ       vertical load, kingpin inclination λ, eq. (8-1) first term
        - s F_z a sin ν cos δ           vertical load, caster angle ν, eq. (8-1) second term

``a`` is the offset of the wheel centre from the steering axis,
``a = r_s + R tan λ`` (R the static loaded radius). The caster angle ν is
each wheel's ``caster`` channel: the suspension's static caster and its curve
against wheel travel (:mod:`vdlab.model.kinematics`); the mechanical trail n
is given at the ground (the K&C rig's output), not derived from it. Gillespie writes the
lateral offset ``d`` and ``sin λ`` in these terms; they come from the lift of
the wheel as its spindle turns about the inclined axis (by Rodrigues'
rotation its tip drops by ``a sin λ cos λ (1 - cos δ)`` through the
inclination and by ``s a sin ν sin δ`` through the caster; the body rises as
much and the load's moment is ``-dE/dδ``), and that lift is set by the
spindle's lever at the wheel centre, hence ``a`` and the exact ``sin λ cos λ``
(each term exact for its angle alone; the cross term of λ and ν is left out,
as in Gillespie). The trail term is the lateral force at the contact centre, a
distance n behind the axis' ground point (``r × F`` about the vertical); the
scrub term the longitudinal force a distance r_s outboard of it (a braking
force with positive scrub turns the wheel outwards).

Steering gear (rack and pinion, overall ratio i_s)
--------------------------------------------------
The tie rods react the kingpin moments through the steering arms of length
``l_a``, so the rack force that holds the road wheels is
``F_r = -(M_k,L + M_k,R) / l_a``. The pinion turns by ``δ_H`` while the rack
travels ``l_a δ_H / i_s``: the pinion radius is ``l_a / i_s`` (virtual work,
the linkage taken linear at its mean ratio), so the road wheels' torque at
the steering wheel is

    T_load = (M_k,L + M_k,R) / i_s

and with a rigid column, no friction and no assist the driver holds the
steering wheel with ``T_H = -T_load`` (Gillespie ch. 8, the steering-wheel
torque as the sum of the kingpin moments over the steering ratio).

Power assist: a boost table of assist torques ``T_A`` at the pinion (read at
the steering wheel) against the torsion-bar torque ``T_B`` and the speed,
bilinear, held beyond its last points, odd in ``T_B``. The pinion then sees
``T_B + T_A(T_B, v) + T_load``.

Three ways the steering system runs
-----------------------------------
1. Steer by angle, rigid column (the default): the pinion turns with the
   steering wheel; the torque is an output. The torsion-bar torque solves
   ``T_B + T_A(T_B, v) = -T_load`` (piecewise linear and increasing: solved
   on its segments). No state moves (friction needs the rack's speed, which
   the angle input does not give: it acts in the two other modes).
2. Steer by angle, compliant column (stiffness k): the pinion angle θ is a
   state driven through the column, ``T_B = k (δ_H - θ)``;
   ``J_r θ'' = T_B + T_A + T_load - c θ' - T_f tanh(θ'/ω_f)``. In a steady
   state the road wheels lag the steering wheel by ``T_B / k``.
3. Steer by torque (free steering wheel): the driver's torque ``T_H`` is the
   input, ``(J_r + J_H) θ'' = T_H + T_A(T_H, v) + T_load - c θ' - T_f
   tanh(θ'/ω_f)``; the steering-wheel angle is ``θ + T_H / k``. The
   steering wheel's inertia is lumped with the pinion, which holds below the
   column's own mode (``sqrt(k/J_H)``, some 10 Hz and more); the torsion bar
   then carries the driver's torque, which the assist reads. ``T_H = 0`` is
   the free steering wheel: the kingpin moments return it towards centre.

Friction is Coulomb's, smoothed as ``T_f tanh(θ'/ω_f)``: a discontinuous sign
would make the right-hand side jump at every reversal, which the explicit
integrators (and AB3's history) cannot follow. Its slope at rest
``T_f / ω_f`` acts as a viscous damper on the inertia J; ``ω_f`` is chosen so
that this mode's rate ``T_f / (ω_f J)`` is ``STEERING_RATE_LIMIT`` (250 1/s,
the fastest rate the default step resolves, :data:`vdlab.sim.simulate.AB3_MAX_DT`):
the smallest smoothing the integration allows. The price: under a constant
torque below the friction the steering wheel creeps at ``ω_f atanh(T/T_f)``
instead of sticking. Beyond ``±max_steering_wheel_angle`` an end stop of
rate ``STEERING_RATE_LIMIT`` (stiffness ``J λ²``, damping ratio 0.7) holds
the steering wheel.
"""

from __future__ import annotations

import math

from vdlab.jit import jit
from vdlab.model.pack import P_ASSIST_INPUTS, P_ASSIST_OFFSET, P_ASSIST_SPEEDS, \
    P_COLUMN_COMPLIANCE, P_KINGPIN_INCLINATION_LIFT, P_KINGPIN_LEVER, P_KINGPIN_TRAIL, P_RACK_INERTIA, \
    P_SCRUB_RADIUS, P_STEERING_ARM_INVERSE, P_STEERING_DAMPING, P_STEERING_FRICTION, P_STEERING_RATIO, \
    P_STEERING_WHEEL_INERTIA, P_STEERING_WHEEL_STOP
from vdlab.model.suspension import table_segment
from vdlab.model.state import X_STEERING_PINION, X_STEERING_PINION_RATE, X_U
from vdlab.sim.channels import CH_ASSIST_TORQUE, CH_CASTER, CH_COLUMN_TWIST, CH_FX, CH_FY, CH_FZ, CH_KINGPIN_MOMENT_FL, \
    CH_MZ, CH_RACK_FORCE, CH_STEER_ANGLE, CH_STEERING_WHEEL_ANGLE, CH_STEERING_WHEEL_TORQUE
from vdlab.sim.inputs import IN_STEERING_BY_TORQUE, IN_STEERING_TORQUE, IN_STEERING_WHEEL

__all__ = ["kingpin_moment", "assist_torque", "holding_torque", "linkage_angle", "stage_steering",
           "STEERING_RATE_LIMIT", "STOP_DAMPING_RATIO"]

STEERING_RATE_LIMIT = 250.0  # 1/s: the friction smoothing's and the end stop's rate (module docstring)
STOP_DAMPING_RATIO = 0.7  # end stop of the steering wheel: damping ratio


@jit
def kingpin_moment(fx, fy, fz, mz, delta, side, trail, scrub, lever, kpi_lift, sin_caster):
    """Moment of one front tire about its steering axis [N m], positive turning the wheel left.

    ``fx, fy`` [N] wheel-axes forces, ``fz`` [N] load, ``mz`` [N m] aligning moment (ISO signs);
    ``delta`` [rad] the road-wheel angle; ``side`` +1 left, -1 right; ``trail`` n, ``scrub`` r_s and
    ``lever`` a [m]; ``kpi_lift`` sin λ cos λ, ``sin_caster`` sin ν. Gillespie ch. 8, eqs. (8-1)-(8-4), per wheel
    (module docstring).
    """
    moment = mz - trail * fy - side * scrub * fx
    if kpi_lift == 0.0 and sin_caster == 0.0:
        return moment  # no jacking terms: the trigonometry is skipped (the default geometry, every rhs call)
    return moment - fz * lever * kpi_lift * math.sin(delta) - side * fz * lever * sin_caster * math.cos(delta)


@jit
def _held_segment(tables, off, n, x):
    """Segment k and weight u in [0, 1] of ``x`` on the increasing points ``tables[off:off + n]``, held at both
    ends (u = 0 below the first point, 1 above the last); one point: (0, 0)."""
    if n == 1:
        return 0, 0.0
    k = table_segment(tables, off, n, x)
    x0, x1 = tables[off + k], tables[off + k + 1]
    return k, min(max((x - x0) / (x1 - x0), 0.0), 1.0)


@jit
def _boost_at_point(tables, off, n_in, n_sp, j, w, k):
    """The speed-blended assist torque at input point k (rows j and j + 1 with weight w)."""
    rows = off + n_in + n_sp
    a0 = tables[rows + j * n_in + k]
    if w == 0.0:
        return a0
    return a0 + w * (tables[rows + (j + 1) * n_in + k] - a0)


@jit
def assist_torque(bar_torque, speed, tables, off, n_in, n_sp):
    """Assist torque T_A [N m] at the torsion-bar torque ``bar_torque`` [N m] and the speed [m/s]: the boost
    table at ``tables[off:]`` (n_in input points, n_sp speeds, rows of torques), bilinear, held beyond its
    last points, odd in the torque. ``off`` < 0: no assist (0)."""
    if off < 0:
        return 0.0
    j, w = _held_segment(tables, off + n_in, n_sp, abs(speed))
    k, u = _held_segment(tables, off, n_in, abs(bar_torque))
    a0 = _boost_at_point(tables, off, n_in, n_sp, j, w, k)
    a1 = _boost_at_point(tables, off, n_in, n_sp, j, w, k + 1)
    value = a0 + u * (a1 - a0)
    return value if bar_torque >= 0.0 else -value


@jit
def holding_torque(load, speed, tables, off, n_in, n_sp):
    """Torsion-bar torque T_B [N m] that holds the pinion against the road wheels' torque ``load`` [N m]:
    the root of ``T_B + T_A(T_B, v) = -load`` (rigid column, steer by angle). Piecewise linear and
    increasing in T_B (the boost rows do not decrease): solved on the segment of the input points."""
    target = -load
    if off < 0:
        return target
    j, w = _held_segment(tables, off + n_in, n_sp, abs(speed))
    goal = abs(target)
    f0 = 0.0  # T_B + T_A at the first point (0, 0)
    for k in range(n_in - 1):
        t0, t1 = tables[off + k], tables[off + k + 1]
        f1 = t1 + _boost_at_point(tables, off, n_in, n_sp, j, w, k + 1)
        if goal <= f1:
            bar = t0 + (goal - f0) * (t1 - t0) / (f1 - f0)
            return bar if target >= 0.0 else -bar
        f0 = f1
    bar = goal - _boost_at_point(tables, off, n_in, n_sp, j, w, n_in - 1)  # the boost held beyond the table
    return bar if target >= 0.0 else -bar


@jit
def _dynamic(u_in, P):
    """True when the steering system moves on its own: steer by torque or a compliant column."""
    return u_in[IN_STEERING_BY_TORQUE] > 0.5 or P[P_COLUMN_COMPLIANCE] > 0.0


@jit
def linkage_angle(x, u_in, P, work):
    """The angle that turns the linkage [rad]: the steering-wheel input (steer by angle, rigid column) or
    the pinion state. Steering by torque, the steering-wheel angle channel gets the pinion angle plus the
    column's twist."""
    if not _dynamic(u_in, P):
        return u_in[IN_STEERING_WHEEL]
    if u_in[IN_STEERING_BY_TORQUE] > 0.5:
        work[CH_STEERING_WHEEL_ANGLE] = x[X_STEERING_PINION] + P[P_COLUMN_COMPLIANCE] * u_in[IN_STEERING_TORQUE]
    return x[X_STEERING_PINION]


@jit
def stage_steering(x, u_in, P, tables, work, xdot):
    """Kingpin moments of the front tires, rack force, assist, torsion-bar torque and column twist into
    their channels; the pinion's rates into ``xdot`` (zero when the steering system does not move on its
    own). Runs after the tires (their forces in ``work``)."""
    m_sum = 0.0
    for i in range(2):
        side = 1.0 if i == 0 else -1.0
        caster = work[CH_CASTER + i]  # the suspension's caster at this travel (kinematics stage)
        m = kingpin_moment(work[CH_FX + i], work[CH_FY + i], work[CH_FZ + i], work[CH_MZ + i],
                           work[CH_STEER_ANGLE + i], side, P[P_KINGPIN_TRAIL], P[P_SCRUB_RADIUS],
                           P[P_KINGPIN_LEVER], P[P_KINGPIN_INCLINATION_LIFT],
                           0.0 if caster == 0.0 else math.sin(caster))
        work[CH_KINGPIN_MOMENT_FL + i] = m
        m_sum += m
    work[CH_RACK_FORCE] = -m_sum * P[P_STEERING_ARM_INVERSE]
    load = m_sum / P[P_STEERING_RATIO]  # the road wheels' torque at the steering wheel (virtual work)
    speed = x[X_U]
    off, n_in, n_sp = int(P[P_ASSIST_OFFSET]), int(P[P_ASSIST_INPUTS]), int(P[P_ASSIST_SPEEDS])
    if not _dynamic(u_in, P):
        bar = holding_torque(load, speed, tables, off, n_in, n_sp)
        work[CH_STEERING_WHEEL_TORQUE] = bar
        work[CH_ASSIST_TORQUE] = -load - bar
        work[CH_COLUMN_TWIST] = 0.0
        xdot[X_STEERING_PINION] = 0.0
        xdot[X_STEERING_PINION_RATE] = 0.0
        return
    theta, rate = x[X_STEERING_PINION], x[X_STEERING_PINION_RATE]
    inertia = P[P_RACK_INERTIA]
    if u_in[IN_STEERING_BY_TORQUE] > 0.5:
        bar = u_in[IN_STEERING_TORQUE]
        inertia += P[P_STEERING_WHEEL_INERTIA]  # the steering wheel turns with the pinion (lumped)
        twist = P[P_COLUMN_COMPLIANCE] * bar
    else:
        twist = u_in[IN_STEERING_WHEEL] - theta
        bar = twist / P[P_COLUMN_COMPLIANCE]  # the column's torsion: T_B = k (δ_H - θ)
    assist = assist_torque(bar, speed, tables, off, n_in, n_sp)
    torque = bar + assist + load - P[P_STEERING_DAMPING] * rate
    friction = P[P_STEERING_FRICTION]
    if friction > 0.0:
        smoothing = friction / (inertia * STEERING_RATE_LIMIT)  # ω_f: the friction mode at the rate limit
        torque -= friction * math.tanh(rate / smoothing)
    excess = abs(theta) - P[P_STEERING_WHEEL_STOP]
    if excess > 0.0:  # the end stop: a spring-damper of rate STEERING_RATE_LIMIT
        stiffness = inertia * STEERING_RATE_LIMIT * STEERING_RATE_LIMIT
        sign = 1.0 if theta > 0.0 else -1.0
        torque -= sign * stiffness * excess + 2.0 * STOP_DAMPING_RATIO * inertia * STEERING_RATE_LIMIT * rate
    work[CH_STEERING_WHEEL_TORQUE] = bar
    work[CH_ASSIST_TORQUE] = assist
    work[CH_COLUMN_TWIST] = twist
    xdot[X_STEERING_PINION] = rate
    xdot[X_STEERING_PINION_RATE] = torque / inertia
