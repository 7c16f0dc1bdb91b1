"""Pacejka '89 magic formula (the course form, Bakker, Nyborg & Pacejka).

Sources: E. Bakker, L. Nyborg, H. B. Pacejka, "Tyre modelling for use in
vehicle dynamics studies", SAE 870421 (1987), and E. Bakker, H. B. Pacejka,
L. Lidner, "A new tire model with an application in vehicle dynamics
studies", SAE 890087 (1989).

Each force is the magic formula (SAE 870421 Eq. 1-3)::

    Y = D sin(C atan(B Phi)) + Sv,   Phi = (1 - E)(X + Sh) + (E/B) atan(B (X + Sh))

with Fz in kN, X the slip angle in degrees (Fy, Mz) or the longitudinal slip
in percent (Fx), forces in N and Mz in N m. Coefficients ``a`` (Fy),
``b`` (Fx), ``c`` (Mz), index 0 being the shape factor C:

- Fy: D = a1 Fz^2 + a2 Fz; BCD = a3 sin(a4 atan(a5 Fz)) (1 - a12|gamma|);
  E = a6 Fz^2 + a7 Fz + a8; Sh = a9 gamma; Sv = (a10 Fz^2 + a11 Fz) gamma.
  (SAE 890087 writes the stiffness as a3 sin(2 atan(Fz/a4)); that is the
  case a4 = 2, a5 = 1/a4' of the 1987 form used here.)
- Fx: D = b1 Fz^2 + b2 Fz; BCD = (b3 Fz^2 + b4 Fz) exp(-b5 Fz);
  E = b6 Fz^2 + b7 Fz + b8; no shifts.
- Mz: D = c1 Fz^2 + c2 Fz; BCD = (c3 Fz^2 + c4 Fz) exp(-c5 Fz) (1 - c12|gamma|);
  E = (c6 Fz^2 + c7 Fz + c8) / (1 - c13|gamma|); Sh = c9 gamma;
  Sv = (c10 Fz^2 + c11 Fz) gamma.  (gamma in degrees.)

B = BCD / (C D). ``mu_road`` scales D (the slip stiffness BCD is kept).

Signs: the 1987 paper uses SAE axes (y right, z down), where its Fy and a
positive slip angle share a sign. At the boundary the kernel takes ISO-W
inputs in SI, converts ``alpha`` and ``gamma`` to degrees and ``kappa`` to
percent, and returns ``Fy = -Fy_SAE``, ``Mz = -Mz_SAE``: a positive slip
angle gives a negative side force and a positive (restoring) aligning moment,
as in the Magic Formula 6.1 reference data.

Combined slip: the normalised-slip similarity method (Pacejka & Sharp,
"Shear force development by pneumatic tyres in steady state conditions",
Vehicle System Dynamics 20 (1991); Pacejka TVD 3rd ed. §4.3.2). With the
normalised slips ``sx = kappa Kx / Dx``, ``sy = tan(alpha) Ky / Dy`` and
``rho = hypot(sx, sy)``, each pure curve is evaluated at the equivalent
slip of magnitude ``rho`` and weighted by its share of the slip::

    Fx = (|sx|/rho) Fx0(sign(sx) rho Dx/Kx)
    Fy = (|sy|/rho) [Fy0(sign(sy) atan(rho Dy/Ky)) - Fy0(0)] + Fy0(0) sqrt(1 - (Fx/Dx)^2)

The residual camber force ``Fy0(0)`` is reduced with the friction ellipse
(our choice, which keeps the force continuous at zero slip); Mz is
treated like Fy. Mx = My = 0 (rolling resistance is added by the wheel
model).
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.jit import jit
from vdlab.model.tires import elementary as em
from vdlab.model.tires.common import (
    LANE_ALPHA,
    LANE_FZ,
    LANE_GAMMA,
    LANE_KAPPA,
    LANE_MU,
    LANE_OUT,
    LANE_VX,
    LANES,
    approximate_rolling_radius,
    OUT_FX,
    OUT_FY,
    OUT_KXK,
    OUT_KYA,
    OUT_MUX,
    OUT_MUY,
    OUT_MZ,
    OUT_RE,
    OUT_SIGMA_X,
    OUT_SIGMA_Y,
    OUT_TRAIL,
    RESIDUAL_FADE_SPEED,
    TIRE_NOUT,
    TIRE_NPAR,
)

__all__ = [
    "A_1987",
    "B_1987",
    "C_1987",
    "pack_pacejka89",
    "pacejka89_forces",
    "pacejka89_forces_xy",
    "pacejka89_forces_lanes_xy",
    "magic_formula",
]

# Bakker, Nyborg & Pacejka, SAE 870421 (1987), Tables 2-4: passenger-car tire,
# Fz in kN, slip in %, angles in deg. Index 0 is the shape factor C. Values
# cross-checked in two independent public course implementations.
A_1987 = (1.30, -22.1, 1011.0, 1078.0, 1.82, 0.208, 0.000, -0.354, 0.707,
          0.028, 0.000, 14.8, 0.022, 0.000)  # lateral force, a0..a13
B_1987 = (1.65, -21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486)  # b0..b8
C_1987 = (2.40, -2.72, -2.28, -1.86, -2.73, 0.110, -0.070, 0.643, -4.04,
          0.015, -0.066, 0.945, 0.030, 0.070)  # aligning moment, c0..c13

N_A = 14
N_B = 9
N_C = 14
# indices into the packed vector p
P89_A = 0  # a0..a13 at P89_A + i
P89_B = 20  # b0..b8 at P89_B + i
P89_C = 40  # c0..c13 at P89_C + i
P89_R0 = 60  # unloaded radius [m]
P89_KZ = 61  # vertical stiffness [N/m] (0: rigid)
P89_SIGMA_X = 62  # longitudinal relaxation length [m]
P89_SIGMA_Y = 63  # lateral relaxation length [m]

_DEG = 180.0 / math.pi


def pack_pacejka89(a, b, c, unloaded_radius, vertical_stiffness,
                   relaxation_length_x, relaxation_length_y) -> np.ndarray:
    """Pack coefficient lists ``a`` (14), ``b`` (9), ``c`` (14) and SI nominal values."""
    p = np.zeros(TIRE_NPAR)
    p[P89_A:P89_A + N_A] = np.asarray(a, dtype=float)
    p[P89_B:P89_B + N_B] = np.asarray(b, dtype=float)
    p[P89_C:P89_C + N_C] = np.asarray(c, dtype=float)
    p[P89_R0] = unloaded_radius
    p[P89_KZ] = vertical_stiffness
    p[P89_SIGMA_X] = relaxation_length_x
    p[P89_SIGMA_Y] = relaxation_length_y
    return p


_inline = jit(forceinline=True)


@_inline
def magic_formula(x, b, c, d, e, sh, sv):
    """Y = D sin(C atan(B Phi)) + Sv, Phi = (1-E)(x+Sh) + (E/B) atan(B(x+Sh)) (SAE 870421 Eq. 1)."""
    xs = x + sh
    phi = (1.0 - e) * xs + (e / b) * em.atan(b * xs)  # SAE 870421 Eq. 2
    return d * em.sin(c * em.atan(b * phi)) + sv


@jit
def pacejka89_forces(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out):
    """Pacejka '89 forces into ``out`` (common kernel contract, SI, ISO-W signs).

    ``omega`` and ``pressure`` are not used by this model; ``vx`` only fades the camber shifts at standstill.
    """
    _p89_forces(p, 0, 1, fz, kappa, alpha, gamma, vx, mu_road, out, 0, 1, True)


@jit
def pacejka89_forces_xy(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out):
    """:func:`pacejka89_forces` restricted to Fx, Fy, Mz, Mx (= 0), mux, muy and Re (equal bit for bit);
    the slip and cornering stiffnesses, the trail and the relaxation lengths are left at 0."""
    _p89_forces(p, 0, 1, fz, kappa, alpha, gamma, vx, mu_road, out, 0, 1, False)


@jit
def pacejka89_forces_lanes_xy(lanes):
    """:func:`pacejka89_forces_xy` of the four tires of a lane block at once (layout: ``common.LANES``), equal
    bit for bit to the one-tire call: the same branch-free arithmetic, which the compiler runs for the four
    lanes in one vector register (as :func:`vdlab.model.tires.mf61.mf_forces_lanes_xy`)."""
    for w in range(LANES):
        _p89_forces(lanes, w, LANES, lanes[LANE_FZ * LANES + w], lanes[LANE_KAPPA * LANES + w],
                    lanes[LANE_ALPHA * LANES + w], lanes[LANE_GAMMA * LANES + w], lanes[LANE_VX * LANES + w],
                    lanes[LANE_MU * LANES + w], lanes, LANE_OUT * LANES + w, LANES, False)


@jit(inline="always")
def _p89_forces(C, c0, cs, fz, kappa, alpha, gamma, vx, mu_road, O, o0, os, full):
    """Body of :func:`pacejka89_forces` (``full``) and :func:`pacejka89_forces_xy`: coefficient k is
    ``C[c0 + cs k]``, output k goes to ``O[o0 + os k]`` (a plain vector: cs = os = 1; a lane block: the
    lane's offset and a stride of LANES).

    Branch-free (selects only, the elementary functions of :mod:`vdlab.model.tires.elementary`) so that it
    vectorizes across lanes: a tire without load or grip is computed like any other and its outputs replaced
    by 0 at the end; the combined-slip forces are computed at zero slip too and the pure residuals selected.
    """
    def p(k):  # coefficient k of this tire
        return C[c0 + cs * k]

    # every coefficient read before the selects (a load inside a select stops the loop vectorizer)
    r0, kz = p(P89_R0), p(P89_KZ)
    sigma_x, sigma_y = p(P89_SIGMA_X), p(P89_SIGMA_Y)
    a0, a1, a2, a3, a4, a5, a6 = p(P89_A), p(P89_A + 1), p(P89_A + 2), p(P89_A + 3), p(P89_A + 4), \
        p(P89_A + 5), p(P89_A + 6)
    a7, a8, a9, a10, a11, a12 = p(P89_A + 7), p(P89_A + 8), p(P89_A + 9), p(P89_A + 10), p(P89_A + 11), \
        p(P89_A + 12)
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = p(P89_B), p(P89_B + 1), p(P89_B + 2), p(P89_B + 3), p(P89_B + 4), \
        p(P89_B + 5), p(P89_B + 6), p(P89_B + 7), p(P89_B + 8)
    k0, k1, k2, k3, k4, k5, k6 = p(P89_C), p(P89_C + 1), p(P89_C + 2), p(P89_C + 3), p(P89_C + 4), \
        p(P89_C + 5), p(P89_C + 6)
    k7, k8, k9, k10, k11, k12, k13 = p(P89_C + 7), p(P89_C + 8), p(P89_C + 9), p(P89_C + 10), p(P89_C + 11), \
        p(P89_C + 12), p(P89_C + 13)
    re = approximate_rolling_radius(r0, kz, fz)
    fzk = fz * 1e-3  # kN inside, as in SAE 870421
    dy_pos = a1 * fzk * fzk + a2 * fzk
    dx_pos = b1 * fzk * fzk + b2 * fzk
    dead = (fz <= 0.0) | (mu_road <= 0.0) | (dy_pos <= 0.0) | (dx_pos <= 0.0)  # no force: outputs 0
    gd = gamma * _DEG
    agd = abs(gd)
    # longitudinal coefficients (SAE 870421)
    cx = b0
    dx = mu_road * dx_pos
    bcdx = (b3 * fzk * fzk + b4 * fzk) * em.exp(-b5 * fzk)
    bx = bcdx / (cx * dx)
    ex = b6 * fzk * fzk + b7 * fzk + b8
    # lateral coefficients (SAE 870421)
    cy = a0
    dy = mu_road * (a1 * fzk * fzk + a2 * fzk)  # peak factor
    bcdy = a3 * em.sin(a4 * em.atan(a5 * fzk))  # cornering stiffness
    bcdy *= 1.0 - a12 * agd  # camber reduction of stiffness
    ey = a6 * fzk * fzk + a7 * fzk + a8  # curvature factor
    by = bcdy / (cy * dy)
    kx = bcdx * 100.0  # slip stiffness [N per unit slip] (N per % * 100)
    ky = bcdy * _DEG  # cornering stiffness [N/rad]
    sx = kappa * kx / dx  # normalised slips (Pacejka & Sharp 1991)
    sy = em.tan(alpha) * ky / dy
    rho = em.sqrt(sx * sx + sy * sy)
    # aligning-moment coefficients (one exp for Mz and the trail)
    cz = k0
    dz = mu_road * (k1 * fzk * fzk + k2 * fzk)  # peak factor
    bcdz = (k3 * fzk * fzk + k4 * fzk) * em.exp(-k5 * fzk)  # stiffness at zero camber
    bcdm = bcdz * (1.0 - k12 * agd)  # camber reduction of stiffness
    ez = (k6 * fzk * fzk + k7 * fzk + k8) / (1.0 - k13 * agd)
    bz = bcdm / (cz * dz)
    # the camber shifts fade out at standstill (a parked tire has no camber thrust; common.residual_fade)
    avx = abs(vx)
    fade = 1.0 if avx >= RESIDUAL_FADE_SPEED else 0.5 - 0.5 * em.cos(math.pi * avx / RESIDUAL_FADE_SPEED)
    gds = gd * fade  # camber of the shifts Sh, Sv of Fy
    shy = a9 * gds  # camber horizontal shift, SAE 870421
    svy = (a10 * fzk * fzk + a11 * fzk) * gds  # camber vertical shift
    shz = k9 * gd * fade
    svz = (k10 * fzk * fzk + k11 * fzk) * gd * fade
    no_mz = dz == 0.0  # no aligning moment but its camber shift
    fy_res = magic_formula(0.0, by, cy, dy, ey, shy, svy)  # camber force at zero slip
    mz_res = svz if no_mz else magic_formula(0.0, bz, cz, dz, ez, shz, svz)
    # combined slip at the equivalent slips (computed at any slip, used above 1e-12)
    slipping = not (rho <= 1e-12)  # (a NaN slip stays NaN, for the run loop's finite check)
    rs = rho if slipping else 1.0
    wx = abs(sx) / rs
    wy = abs(sy) / rs
    k_eq = math.copysign(rs * dx / kx, sx) * 100.0  # equivalent slip [%]
    a_eq = math.copysign(em.atan(rs * dy / ky), sy) * _DEG  # [deg]
    fx_c = wx * magic_formula(k_eq, bx, cx, dx, ex, 0.0, 0.0)
    ell = em.sqrt(em.fmax(0.0, 1.0 - em.sq(fx_c / dx)))  # friction ellipse on the residual
    fy_c = wy * (magic_formula(a_eq, by, cy, dy, ey, shy, svy) - fy_res) + fy_res * ell
    mz_eq = svz if no_mz else magic_formula(a_eq, bz, cz, dz, ez, shz, svz)
    mz_c = wy * (mz_eq - mz_res) + mz_res * ell
    fx = fx_c if slipping else 0.0
    fy = fy_c if slipping else fy_res
    mz = mz_c if slipping else mz_res
    for k in range(TIRE_NOUT):
        O[o0 + os * k] = 0.0
    O[o0 + os * OUT_RE] = re
    O[o0 + os * OUT_FX] = 0.0 if dead else fx
    O[o0 + os * OUT_FY] = 0.0 if dead else -fy  # SAE -> ISO-W
    O[o0 + os * OUT_MZ] = 0.0 if dead else -mz  # SAE -> ISO-W
    O[o0 + os * OUT_MUX] = 0.0 if dead else dx / fz
    O[o0 + os * OUT_MUY] = 0.0 if dead else dy / fz
    if full:
        O[o0 + os * OUT_SIGMA_X] = sigma_x
        O[o0 + os * OUT_SIGMA_Y] = sigma_y
        O[o0 + os * OUT_KXK] = 0.0 if dead else kx
        O[o0 + os * OUT_KYA] = 0.0 if dead else -ky  # ISO sign
        # pneumatic trail t = -Mz/Fy; at small slip the ratio of slopes (bcdz: Mz stiffness at zero camber)
        trail = -mz / fy if abs(fy) > 1e-3 * fz else -bcdz / bcdy
        O[o0 + os * OUT_TRAIL] = 0.0 if dead else trail
