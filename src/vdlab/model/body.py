"""Newton-Euler equations of the sprung mass with the unsprung masses attached.

Frames and angles: ISO 8855; Euler angles z-y'-x'' (yaw ψ, pitch θ, roll φ);
``R = Rz(ψ) Ry(θ) Rx(φ)`` turns body components into earth components.

Equations (Kane's method; generalized speeds: the sprung-CG velocity v = (u, v, w)
and angular velocity ω = (p, q, r) in body axes, and the wheel-travel rates ż_i).
Each unsprung mass m_u,i is a point at r_i = (x_i, y_i, z0_i + z_i) from the
sprung CG that moves with the body in its x/y plane and along the body z axis::

    a_s = v̇ + ω × v                                   (sprung CG acceleration)
    a_i = v̇ + ω̇ × r_i + z̈_i e_z + c_i,
    c_i = ω × v + ω × (ω × r_i) + 2 ω × (ż_i e_z)      (unsprung corner acceleration)

    m_s a_s + Σ m_u a_i = F                           (translation; F: all external forces)
    I_s ω̇ + ω × (I_s ω) + Σ r_i × m_u a_i = M_S       (rotation about the sprung CG)
    m_u e_z·a_i = e_z·(F_tire,i + m_u g) - S_i        (wheel travel; S_i: suspension force)

In body components these read Fx = m (du/dt + q w - r v), Fy = m (dv/dt + r u - p w),
Fz = m (dw/dt + p v - q u) for the sprung part, with the full inertia tensor
(Ix, Iy, Iz, Ixy, Ixz, Iyz) and the gyroscopic term ω × (I ω). The mass matrix
of (v̇, ω̇, z̈_i) is assembled and inverted once at the design position
(:func:`vdlab.model.pack.mass_matrix`); the velocity terms use the current r_i.
The unsprung masses' inertia is thus carried exactly in translation and in
rotation (their own spin inertias apart from the wheel spin are neglected).
"""

from __future__ import annotations

import math

from vdlab.jit import jit

__all__ = ["rotation_body_to_earth", "rotation_from_trig", "euler_rates", "body_accelerations"]


@jit
def rotation_body_to_earth(phi, theta, psi, R):
    """Fill R (float64[9], row-major) with Rz(ψ) Ry(θ) Rx(φ) [angles in rad]."""
    rotation_from_trig(math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi),
                       math.sin(psi), R)


@jit
def rotation_from_trig(cf, sf, ct, st, cp, sp, R):
    """Fill R (float64[9], row-major) with Rz(ψ) Ry(θ) Rx(φ) from the cosines and sines of φ, θ, ψ (the rhs
    computes them once and reuses them)."""
    # z-y'-x'' rotation matrix (Diebel 2006, eq. 67, transposed to body -> earth)
    R[0] = cp * ct
    R[1] = cp * st * sf - sp * cf
    R[2] = cp * st * cf + sp * sf
    R[3] = sp * ct
    R[4] = sp * st * sf + cp * cf
    R[5] = sp * st * cf - cp * sf
    R[6] = -st
    R[7] = ct * sf
    R[8] = ct * cf


@jit
def euler_rates(cf, sf, ct, tt, p, q, r, out3):
    """Euler-angle rates (φ̇, θ̇, ψ̇) [rad/s] from body rates p, q, r (z-y'-x'' kinematics), given cos φ,
    sin φ, cos θ and tan θ (the rhs computes them once with the rotation)."""
    out3[0] = p + (q * sf + r * cf) * tt  # roll rate, z-y'-x'' kinematic equation
    out3[1] = q * cf - r * sf  # pitch rate
    out3[2] = (q * sf + r * cf) / ct  # yaw rate


@jit
def body_accelerations(P, p_ms, p_mu, p_inertia, p_minv, vel, omega, rw, zdot, force, moment, qz, b, acc):
    """Solve the coupled equations for (v̇ [m/s²], ω̇ [rad/s²], z̈_i [m/s²]) into ``acc`` (10).

    P : packed parameters; p_ms, p_mu, p_inertia, p_minv : offsets of m_s, m_u[4],
    I_s (9) and the inverse mass matrix (100) in P; vel, omega : float64[3] body
    velocity [m/s] and rates [rad/s]; rw : float64[12] unsprung positions r_i [m]
    (body axes, from the sprung CG); zdot : float64[4] travel rates [m/s];
    force, moment : float64[3] external force [N] and moment about the sprung CG
    [N m] in body axes; qz : float64[4] generalized wheel-travel forces [N];
    b : float64[10] scratch.
    """
    u, v, w = vel[0], vel[1], vel[2]
    p, q, r = omega[0], omega[1], omega[2]
    ms = P[p_ms]
    # ω × v (transport term of the sprung CG acceleration)
    wvx = q * w - r * v
    wvy = r * u - p * w
    wvz = p * v - q * u
    # I_s ω and gyroscopic term ω × (I_s ω)
    I = p_inertia
    hx = P[I] * p + P[I + 1] * q + P[I + 2] * r
    hy = P[I + 3] * p + P[I + 4] * q + P[I + 5] * r
    hz = P[I + 6] * p + P[I + 7] * q + P[I + 8] * r
    b[0] = force[0] - ms * wvx
    b[1] = force[1] - ms * wvy
    b[2] = force[2] - ms * wvz
    b[3] = moment[0] - (q * hz - r * hy)  # Euler's equation, gyroscopic term ω × (I ω)
    b[4] = moment[1] - (r * hx - p * hz)
    b[5] = moment[2] - (p * hy - q * hx)
    for i in range(4):
        m = P[p_mu + i]
        rx, ry, rz = rw[3 * i], rw[3 * i + 1], rw[3 * i + 2]
        # ω × r_i, then ω × (ω × r_i)
        ox = q * rz - r * ry
        oy = r * rx - p * rz
        oz = p * ry - q * rx
        cx = wvx + (q * oz - r * oy) + 2.0 * q * zdot[i]  # c_i = ω×v + ω×(ω×r) + 2 ω×(ż e_z)
        cy = wvy + (r * ox - p * oz) - 2.0 * p * zdot[i]
        cz = wvz + (p * oy - q * ox)
        b[0] -= m * cx
        b[1] -= m * cy
        b[2] -= m * cz
        b[3] -= m * (ry * cz - rz * cy)  # r_i × m_u c_i
        b[4] -= m * (rz * cx - rx * cz)
        b[5] -= m * (rx * cy - ry * cx)
        b[6 + i] = qz[i] - m * cz
    for k in range(10):
        s = 0.0
        row = p_minv + 10 * k
        for j in range(10):
            s += P[row + j] * b[j]
        acc[k] = s
