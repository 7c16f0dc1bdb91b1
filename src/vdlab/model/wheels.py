"""Wheels: spin dynamics, tire vertical force and contact kinematics.

Spin (one wheel)::

    I_w dω/dt = T_drive + T_brake - Fx R_e + M_rr,
    M_rr = -sign(ω) (f0 + fv v²) Fz R_e

(the rolling-resistance moment uses the effective rolling radius as its arm,
so that at the road the resistance is exactly f Fz, as the course's
longitudinal-dynamics equations assume; sign(ω) is smoothed below 0.1 rad/s).

Vertical tire force: Fz = kt δ + ct δ̇ for δ > 0, never negative (lift-off).

Contact kinematics: the wheel's longitudinal axis on the road x_w = normalize(a × n)
(a: spin axis, n: road normal), y_w = n × x_w; the inclination angle to
the road γ = asin(a·n) (ISO-W sign: top of the wheel to its right is positive).
"""

from __future__ import annotations

import math

from vdlab.jit import jit

__all__ = ["tire_vertical_force", "rolling_resistance_moment", "wheel_spin_acceleration", "wheel_axes",
           "friction_torque"]

OMEGA_SMOOTH = 0.1  # rad/s, width of the smoothed sign of the rolling-resistance moment


@jit
def tire_vertical_force(stiffness, damping, deflection, deflection_rate):
    """Tire load [N] from deflection [m] and its rate [m/s]; zero when lifted, never pulling."""
    if deflection <= 0.0:
        return 0.0
    fz = stiffness * deflection + damping * deflection_rate  # linear radial spring and damper
    return fz if fz > 0.0 else 0.0


@jit
def rolling_resistance_moment(f0, fv, speed, fz, radius, omega):
    """Rolling-resistance moment on the wheel [N m]: -sign(ω) (f0 + fv v²) Fz R."""
    s = omega / OMEGA_SMOOTH
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    return -s * (f0 + fv * speed * speed) * fz * radius  # f = f0 + fv v² (course, resistances)


@jit
def friction_torque(capacity, inertia, omega, other_torque, dt):
    """Torque [N m] of a friction brake of ``capacity`` [N m] on a wheel.

    Slipping: -sign(ω) capacity. Near zero speed the torque is the one that
    stops the wheel within one step ``dt`` [s] given the ``other_torque`` [N m]
    acting on it, limited to ±capacity, so a locked wheel stays locked
    without chatter.
    """
    need = -(inertia * omega / dt + other_torque)  # torque that brings ω to 0 within dt
    if need > capacity:
        return capacity
    if need < -capacity:
        return -capacity
    return need


@jit
def wheel_spin_acceleration(inertia, drive_torque, brake_torque, fx, radius, rr_moment):
    """dω/dt [rad/s²] = (T_drive + T_brake - Fx R_e + M_rr) / I_w."""
    return (drive_torque + brake_torque - fx * radius + rr_moment) / inertia  # wheel spin balance


@jit
def wheel_axes(R, cd, sd, cos_incl0, sin_incl0, nx, ny, nz, out7):
    """Wheel axes on the road and inclination.

    R : float64[9] body -> earth rotation; cd, sd : cosine and sine of the steer angle;
    cos_incl0, sin_incl0 : cosine and sine of the inclination (ISO-W);
    n : road normal (earth). Writes x_w (3), y_w (3) in earth axes and γ [rad] into out7.
    """
    cg, sg = cos_incl0, sin_incl0
    # spin axis in body axes: (0, 1, 0) tilted by the inclination about x, then steered about z
    ab0, ab1, ab2 = -sd * cg, cd * cg, sg
    ax = R[0] * ab0 + R[1] * ab1 + R[2] * ab2
    ay = R[3] * ab0 + R[4] * ab1 + R[5] * ab2
    az = R[6] * ab0 + R[7] * ab1 + R[8] * ab2
    # x_w = a × n, normalised
    xx = ay * nz - az * ny
    xy = az * nx - ax * nz
    xz = ax * ny - ay * nx
    s = math.sqrt(xx * xx + xy * xy + xz * xz)
    xx /= s
    xy /= s
    xz /= s
    out7[0], out7[1], out7[2] = xx, xy, xz
    out7[3] = ny * xz - nz * xy  # y_w = n × x_w
    out7[4] = nz * xx - nx * xz
    out7[5] = nx * xy - ny * xx
    d = ax * nx + ay * ny + az * nz
    out7[6] = math.asin(max(-1.0, min(1.0, d)))  # inclination to the road, ISO-W
