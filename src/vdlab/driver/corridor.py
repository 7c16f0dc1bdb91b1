"""The line a skilled driver takes through a corridor of gates: the least peak curvature.

A driver who has to pass a set of gates as fast as the tires allow takes the
line whose largest curvature is smallest: at a given speed it asks the least
lateral acceleration a_y = v² κ of the tires, so it is the line with the
highest limit speed ``v = sqrt(μ g / κ_max)``. This is the minimum-curvature
line of race-driver models (Braghin, Cheli, Melzi & Sabbioni, "Race driver
model", *Computers & Structures* 86, 2008, §3: the trajectory of least
curvature between the track limits), here between the gate boundaries of a
test track instead of the road edges.

The lateral position y(x) of the vehicle's reference point (CG) is sampled
every h along the track (x forward, y left, ISO 8855) and found by one
linear programme (solved with HiGHS, :func:`scipy.optimize.linprog`):

.. math::

    \\min_{y,\\,k}\\; W k + \\sum_i |y''_i|\\,h \\quad\\text{with}\\quad
    |y''_i| \\le k,\\qquad |y''_{i+1} - y''_i| \\le k\\,h/\\ell_r,

    y_R + m \\le y_i + a\\,(y'_i - b\\,y''_i) \\pm w/2 \\le y_L - m
    \\quad\\text{for every corner } a \\in \\{l_f, -l_r\\} \\text{ inside a gate}

with y'' and y' the central differences, k the peak curvature, ℓ_r the
length over which the curvature may build from 0 to k (a driver cannot step
the steering wheel, and the tires build their force over a relaxation
length: ℓ_r = v T_r with a build-up time T_r), W a weight that makes k the
first aim (the sum then picks, among the lines of least peak curvature, the
one that turns least), and m a margin for what the body does besides
following the line (the driver's tracking error, the transient sideslip). The
body's yaw is the course less the steady-state sideslip at the CG, β = b κ
(``sideslip_gain`` b), so a corner point sits at y + a (y' − b y'').

Small-angle geometry: the curvature of y(x) is y''/(1 + y'²)^{3/2} ≤ y'',
and a corner point at a distance a ahead of the CG lies at y + a sin ψ ±
(w/2) cos ψ with |a sin ψ| ≤ |a tan ψ| = |a y'| and cos ψ ≤ 1, so both
linearisations err on the safe side. The corner point is assigned to the gate
by its longitudinal position x + a (as :func:`vdlab.maneuvers.iso3888.gate_check`
does, to first order), and so is the sample before and after it: the gate
check sees the corner at every point of its travel, the line only at the
samples, and a corner between two samples lies between their positions.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.errors import InputError, Problem

__all__ = ["least_curvature_line", "widest_line"]

PEAK_WEIGHT = 1000.0  # W [m]: k (~0.03 1/m) then outweighs the total turning Σ|y''| h (~1 rad) by ~30 times


def least_curvature_line(gates, cg_to_front: float, cg_to_rear: float, width: float, margin: float,
                         curvature_ramp: float, x_start: float, x_end: float, spacing: float = 0.5,
                         free_from: float | None = None, sideslip_gain: float = 0.0):
    """The line of least peak curvature through ``gates``; returns (x, y, peak curvature k [1/m]).

    Parameters
    ----------
    gates : sequence of (x_start, x_end, y_right, y_left)
        Gated sections [m], y_right < y_left (a Gate of :mod:`vdlab.maneuvers.iso3888` gives them).
    cg_to_front, cg_to_rear, width : float
        l_f, l_r [m] (the corner points' axle positions) and the body width w [m].
    margin : float
        m [m] ≥ 0 kept from every gate boundary.
    curvature_ramp : float
        ℓ_r [m] > 0: the distance over which the curvature may build from 0 to its peak.
    x_start, x_end : float
        The line runs from ``x_start`` to ``x_end`` [m]; it is straight (y = y' = 0) up to
        ``free_from`` (default: the first gate's start) and straight (y' = 0) at ``x_end``.
    spacing : float
        h [m], the sample spacing.
    sideslip_gain : float
        b [m]: the body's steady-state sideslip at the CG per path curvature, β = b κ (the body yaw is
        the course less β); for the linear single-track model b = l_r − m l_f v²/(l C_r) (Genta,
        *Motor Vehicle Dynamics*, §5.5; kinematic l_r at walking speed).
    """
    _check(cg_to_front, cg_to_rear, width, curvature_ramp, spacing, margin=margin)
    x, y, k, _ = _solve(gates, cg_to_front, cg_to_rear, width, curvature_ramp, x_start, x_end, spacing, free_from,
                        margin=float(margin), peak=None, b=float(sideslip_gain))
    return x, y, k


def widest_line(gates, cg_to_front: float, cg_to_rear: float, width: float, peak_curvature: float,
                curvature_ramp: float, x_start: float, x_end: float, spacing: float = 0.5,
                free_from: float | None = None, sideslip_gain: float = 0.0):
    """The line that keeps the largest margins m_g from the gate boundaries with |κ| ≤ ``peak_curvature``.

    The same programme with k fixed and one margin per gate, their sum the first aim
    (min −W k Σ m_g + Σ|y''| h); arguments as :func:`least_curvature_line`. Returns (x, y, margins [m],
    one per gate, each ≥ 0); InputError when no line of that curvature passes every gate.
    """
    _check(cg_to_front, cg_to_rear, width, curvature_ramp, spacing, peak=peak_curvature)
    x, y, _, m = _solve(gates, cg_to_front, cg_to_rear, width, curvature_ramp, x_start, x_end, spacing, free_from,
                        margin=None, peak=float(peak_curvature), b=float(sideslip_gain))
    return x, y, m


def _check(lf, lr, w, ramp, h, margin=0.0, peak=1.0):
    problems = [Problem(name, f"got {value!r}, expected a finite value > 0 {unit}", value)
                for name, value, unit in (("cg_to_front", lf, "m"), ("cg_to_rear", lr, "m"), ("width", w, "m"),
                                          ("curvature_ramp", ramp, "m"), ("spacing", h, "m"),
                                          ("peak_curvature", peak, "1/m"))
                if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0)]
    if not (isinstance(margin, (int, float)) and math.isfinite(margin) and margin >= 0):
        problems.append(Problem("margin", f"got {margin!r}, expected a finite value of at least 0 m", margin))
    if problems:
        raise InputError(problems)


def _solve(gates, lf, lr, w, ramp, x_start, x_end, h, free_from, margin, peak, b):
    """One LP: ``margin`` given and k minimised, or ``peak`` (= k) given and the margin maximised."""
    from scipy.optimize import linprog
    from scipy.sparse import coo_matrix

    lf, lr, w, ramp, h = float(lf), float(lr), float(w), float(ramp), float(h)
    gates = [tuple(float(v) for v in g) for g in gates]
    free = gates[0][0] if free_from is None else float(free_from)
    x = np.arange(x_start, x_end + 0.5 * h, h)
    n = x.size
    # variables: y_0 .. y_{n-1}, k, m_1 .. m_G (one margin per gate), a_1 .. a_{n-2} (a_i ≥ |y''_i|)
    G = len(gates)
    K, M, A0 = n, n + 1, n + 1 + G
    nv = n + 1 + G + (n - 2)
    rows, cols, vals, rhs = [], [], [], []

    def add(coeffs, bound):
        r = len(rhs)
        for c, v in coeffs:
            rows.append(r)
            cols.append(c)
            vals.append(v)
        rhs.append(bound)

    h2 = h * h
    for i in range(1, n - 1):  # ± y''_i - k ≤ 0 and ± y''_i - a_i ≤ 0 (second central difference)
        for s in (1.0, -1.0):
            d2 = [(i - 1, s / h2), (i, -2 * s / h2), (i + 1, s / h2)]
            add(d2 + [(K, -1.0)], 0.0)
            add(d2 + [(A0 + i - 1, -1.0)], 0.0)
    for i in range(1, n - 2):  # |y''_{i+1} - y''_i| ≤ k h / ℓ_r (third difference: curvature build-up)
        for s in (1.0, -1.0):
            add([(i - 1, -s / h2), (i, 3 * s / h2), (i + 1, -3 * s / h2), (i + 2, s / h2), (K, -h / ramp)], 0.0)
    for gi, (xs, xe, y_right, y_left) in enumerate(gates):  # every corner inside its gate, m_g from the edges
        for a in (lf, -lr):
            # the samples whose corner lies in the gate and the neighbour on each side: a corner between two
            # samples lies (to O(h² κ)) between their positions, so both must be inside for it to be
            for i in np.nonzero((x + a > xs - h) & (x + a < xe + h))[0]:
                if i == 0 or i == n - 1:
                    continue
                # corner y_i + a (y'_i - b y''_i) ± w/2: small-angle body geometry, body yaw = course - β,
                # β = b κ the steady-state sideslip at the CG
                c = [(i, 1.0 + 2 * a * b / h2), (i + 1, a / (2 * h) - a * b / h2), (i - 1, -a / (2 * h) - a * b / h2)]
                add(c + [(M + gi, 1.0)], y_left - w / 2)
                add([(j, -v) for j, v in c] + [(M + gi, 1.0)], -(y_right + w / 2))
    A = coo_matrix((vals, (rows, cols)), shape=(len(rhs), nv)).tocsr()
    fixed = np.nonzero(x <= free)[0]  # straight on y = 0 before the free part, straight at the end
    eq_r = list(range(fixed.size)) + [fixed.size, fixed.size]
    eq_c = list(fixed) + [n - 1, n - 2]
    eq_v = [1.0] * fixed.size + [1.0, -1.0]
    A_eq = coo_matrix((eq_v, (eq_r, eq_c)), shape=(fixed.size + 1, nv)).tocsr()
    cost = np.zeros(nv)
    cost[A0:] = h
    bounds = [(None, None)] * n + [(0, None)] + [(None, None)] * G + [(0, None)] * (n - 2)
    if peak is None:
        cost[K] = PEAK_WEIGHT
        bounds[M:M + G] = [(margin, margin)] * G
    else:
        # Σ m_g [m] against Σ|y''| h [rad]: the same ~30:1 weighting; each gate keeps the margin it can
        cost[M:M + G] = -PEAK_WEIGHT * peak
        bounds[M:M + G] = [(0, None)] * G  # no gate is given up for the others
        bounds[K] = (peak, peak)
    res = linprog(cost, A_ub=A, b_ub=np.array(rhs), A_eq=A_eq, b_eq=np.zeros(A_eq.shape[0]), bounds=bounds,
                  method="highs")
    if res.status != 0:
        what = f"margin {margin:g} m" if peak is None else f"curvature at most {peak:g} 1/m"
        raise InputError([Problem("gates", f"no line passes the gates with {what} for a body of width {w:g} m "
                                  f"({res.message})", None)])
    return x, res.x[:n].copy(), float(res.x[K]), res.x[M:M + G].copy()
