"""Suspension corner forces: spring, damper, stops, anti-roll bar and bar geometry.

Per wheel w, with the wheel travel z (positive in bump, from the design
position) and its rate ż, the force the suspension puts on the body
(positive upwards; the unsprung mass gets the opposite)::

    F_spring = F_preload + k z                       (linear spring, preload = static corner load)
    F_damper = f_d(ż)                                (tabulated curve, linear interpolation)
    F_stop   = k_s (z - c_b) for z > c_b; k_s (z + c_r) for z < -c_r   (bump/rebound stops)
    F_bar    = k_bar (z - z_other)                   (anti-roll bar, k_bar = G I0 / Lb / lb²)
    F_jack   = -side Fy h_tb/l_tb + axle_sign Fx h_lb/l_lb     (bar geometry)

The last term is the vertical component of the horizontal tire forces
(body axes) carried along each bar's line from the contact point to its
body-side pivot: it produces the roll centre (h_rc = h_tb (t/2) / l_tb) and
anti-dive / anti-squat. Signs: in a left turn the outer (right, side = -1)
wheel's Fy > 0 lifts the body there (a high roll centre jacks the outer side
up); braking (Fx < 0) lifts the front at its pivot (axle_sign = -1,
anti-dive) and pulls the rear down (anti-lift). The bar force acts between
the sprung and the unsprung masses, so its roll stiffness is k_bar t²
(Gillespie, *Fundamentals of Vehicle Dynamics*, §8, roll stiffness).
"""

from __future__ import annotations

from vdlab.jit import jit

__all__ = ["damper_force", "spring_force", "stop_force", "jacking_force", "table_segment"]


@jit
def table_segment(tables, start, n, x):
    """Segment k (0 .. n - 2) of ``x`` on the increasing points ``tables[start:start + n]``: the first segment
    below them, the last above (so that the end slopes continue), else the one with its points around x."""
    if x <= tables[start]:
        return 0
    if x >= tables[start + n - 1]:
        return n - 2
    k = 0
    while tables[start + k + 1] < x:
        k += 1
    return k


@jit
def damper_force(tables, offset, n, velocity):
    """Damper force [N] at ``velocity`` [m/s] from the curve at tables[offset:offset+2n].

    Linear interpolation; beyond the end points the end slopes continue.
    """
    v0 = offset
    f0 = offset + n
    k = table_segment(tables, v0, n, velocity)
    va, vb = tables[v0 + k], tables[v0 + k + 1]
    fa, fb = tables[f0 + k], tables[f0 + k + 1]
    return fa + (fb - fa) * (velocity - va) / (vb - va)  # piecewise-linear damper curve


@jit
def spring_force(preload, rate, travel):
    """Spring force on the body [N]: preload [N] + rate [N/m] * travel [m]."""
    return preload + rate * travel  # linear coil spring at the wheel


@jit
def stop_force(stiffness, bump_clearance, rebound_clearance, travel):
    """Bump/rebound stop force [N] (positive up on the body) beyond the clearances [m]."""
    if travel > bump_clearance:
        return stiffness * (travel - bump_clearance)  # linear bump stop
    if travel < -rebound_clearance:
        return stiffness * (travel + rebound_clearance)  # linear rebound stop
    return 0.0


@jit
def jacking_force(side, axle_sign, transversal_ratio, longitudinal_ratio, fx_body, fy_body):
    """Vertical force [N] on the body of the tire forces (body axes) along the bars."""
    # force along the line contact point -> pivot: vertical part = horizontal part * h_bar / l_bar
    return -side * fy_body * transversal_ratio + axle_sign * fx_body * longitudinal_ratio
