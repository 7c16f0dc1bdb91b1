"""Explicit Runge-Kutta integration: methods as data (Butcher tableaux) and pure steps.

Every method is a :class:`Tableau` entry of ``TABLEAUS`` (the scipy ``rk.py``
pattern: the method is its coefficients), run by two generic pure steps:
``rk_stage_point`` (the state at stage i from the slopes of the stages before
it) and ``rk_combine`` (the new state from all slopes). The run loop
(:func:`vdlab.sim.loop.run_loop`) is written against them and calls the rhs
once per stage, at time ``t + c[i] h``::

    for i in range(s):
        rk_stage_point(x, A, i, K, h, xs)
        rhs(t + c[i] * h, xs, ..., K[i])
    rk_combine(x, w, d, K, h, x_new)
    x[:] = x_new

The weights enter as integers over their common denominator, ``b = w / d``,
so that the classical forms are evaluated as they are written:
``x + h (k1 + 2 k2 + 2 k3 + k4) / 6`` for RK4, ``x + h (k1 + k2) / 2`` for
Heun. Zero coefficients are skipped, so a stage point of RK4 is exactly
``x + (h/2) k``.

Heun's method (Heun 1900: the explicit trapezoidal rule, order 2, two
stages; Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.1), ``method="heun"``::

    0 |
    1 | 1
    --+---------
      | 1/2  1/2

Its stability interval on the real axis is [-2, 0] (stability function
R(z) = 1 + z + z²/2, z = λ dt; Hairer & Wanner, *Solving ODEs II*, §IV.2).
The brake friction band of :mod:`vdlab.model.brakes` is sized for the step:
its eigenvalue is -1/dt at full pedal, z = -1, where R(-1) = 0.5 (RK4:
0.375), well inside.

The default method (``vdlab.sim.simulate.DEFAULT_METHOD``) is the
third-order Adams-Bashforth method, ``method="ab3"`` (Hairer, Nørsett &
Wanner, *Solving ODEs I*, §III.1, eq. (1.5) with k = 3)::

    x_{n+1} = x_n + h (23 f_n - 16 f_{n-1} + 5 f_{n-2}) / 12

one rhs evaluation per step, against Heun's two and RK4's four: the slopes
of the two steps before come from the run loop's own evaluation at each step
start (the one that fills the recorded row). A multistep formula is only as
good as its history, so the loop takes a Heun step instead (``ab3_step`` is
not used) whenever the last three slopes do not belong to one smooth piece
of the motion: the first two steps, the two steps after a discrete change
(an ABS mode, the gear) or after a corner or jump of an input signal (the
start and end of a ramp or sine, a step, a table's points:
``Signal.breakpoints``, marked in the input table's row ``IN_NEW_PIECE``),
and every step a brake holds a wheel inside its
friction band, whose eigenvalue -1/dt lies outside the Adams-Bashforth
stability region. That region reaches -6/11 on the real axis and ±0.72 on
the imaginary one (Hairer & Wanner II, §V.1); the vehicle model's fastest
modes (tire-spring wheel hop, wheel spin on the tire's slip stiffness, tire
relaxation) have |λ| of about 250 1/s, so z stays below 0.3 at dt = 1 ms:
``vdlab.sim.simulate.AB3_MAX_DT`` = 2 ms is the longest step allowed for it. On the benchmark
maneuver at 1 ms it is within 0.0001 % of RK4 at 0.1 ms (Heun: 0.0014 %)
at half of Heun's cost (``benchmarks/bench_integrators.py``).

The classical RK4 (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.1,
Table 1.2, "the" Runge-Kutta method), ``method="rk4"``::

    0   |
    1/2 | 1/2
    1/2 | 0    1/2
    1   | 0    0    1
    ----+-------------------
        | 1/6  1/3  1/3  1/6

``stage_point`` and ``rk4_step`` are the hand-written RK4 steps (kept for the
simple models of :mod:`vdlab.model.ladder`); the generic steps with the
``rk4`` tableau give the same numbers bit for bit.

The driver inputs reach a stage as the linear interpolation of the input
table (:func:`vdlab.sim.loop.interpolate_inputs`). Between two samples that
is exact only to O(h²) (h²/8 of the input's second derivative: 1.2e-6 of a
0.5 Hz sine's amplitude at h = 1 ms), which would cap every method at order
two whatever its tableau. So the table is sampled at every stage time:
``input_step(method, dt)`` is the step divided by ``Tableau.input_divisions``,
the least common denominator of the nodes ``c`` (RK4 and Kutta's RK3: 2, at
the half steps; the 3/8 rule: 3; Heun and AB3: 1), and no stage reads an
interpolated input. On the benchmark maneuver this takes RK4 at 5 ms from
0.0026 % to 0.00014 % of the peaks against RK4 at 0.1 ms (the same table
rule), near the default AB3 at 1 ms (0.00009 %).

Adding a Runge-Kutta method means adding a tableau (explicit: ``A`` strictly lower
triangular; rational coefficients, so that ``w`` and ``d`` exist) and its
source; ``tests/sim/test_integrators.py`` checks the order conditions and
the observed order of every entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from vdlab.jit import jit

__all__ = ["RK4_A", "RK4_B", "RK4_C", "stage_point", "rk4_step", "Tableau", "TABLEAUS", "rk_stage_point",
           "rk_combine", "MULTISTEP", "AB3_HISTORY", "ab3_step", "input_step"]

RK4_C = (0.0, 0.5, 0.5, 1.0)  # stage times (fractions of the step)
RK4_A = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))  # stage coefficients
RK4_B = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)  # weights


@jit
def stage_point(x, k, h, out):
    """out = x + h k (the state at an explicit stage); arrays of equal length, h [s]."""
    for i in range(x.shape[0]):
        out[i] = x[i] + h * k[i]


@jit
def rk4_step(x, dt, k1, k2, k3, k4, out):
    """out = x + dt (k1 + 2 k2 + 2 k3 + k4) / 6 (classical RK4 weights RK4_B); ``out`` may be ``x``."""
    for i in range(x.shape[0]):
        out[i] = x[i] + dt * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0


@dataclass(frozen=True)
class Tableau:
    """An explicit Runge-Kutta method: ``A`` (s x s, strictly lower triangular), weights ``b``, nodes ``c``.

    ``order`` is the classical order; ``source`` cites the coefficients. ``w`` and ``d`` are the
    weights as integers over their least common denominator (``b = w / d``), the form
    ``rk_combine`` takes. The arrays are read-only float64.
    """

    name: str
    order: int
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    source: str
    w: np.ndarray
    d: float
    input_divisions: int = 1  # input-table samples per step that put one at every node c_i (module docstring)

    @property
    def stages(self) -> int:
        """Number of rhs evaluations per step."""
        return self.b.shape[0]

    def arrays(self) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """Writable float64 copies ``(A, w, d, c)`` for the compiled loop."""
        return (np.array(self.A, dtype=np.float64), np.array(self.w, dtype=np.float64), float(self.d),
                np.array(self.c, dtype=np.float64))


def _tableau(name, order, A, b, source) -> Tableau:
    A = np.array(A, dtype=float)
    b = np.array(b, dtype=float)
    c = A.sum(axis=1)  # the usual row-sum condition c_i = sum_j a_ij
    fractions = [Fraction(v).limit_denominator(1000) for v in b]
    d = math.lcm(*(f.denominator for f in fractions))
    w = np.array([float(f * d) for f in fractions])
    assert np.allclose(w / d, b, rtol=1e-15, atol=1e-15), name  # rational weights
    for a in (A, b, c, w):
        a.setflags(write=False)
    divisions = math.lcm(*(Fraction(v).limit_denominator(1000).denominator for v in c))
    return Tableau(name=name, order=order, A=A, b=b, c=c, source=source, w=w, d=float(d),
                   input_divisions=divisions)


TABLEAUS = {
    "rk4": _tableau("rk4", 4, [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]],
                    [1 / 6, 1 / 3, 1 / 3, 1 / 6], "Hairer, Nørsett & Wanner, Solving ODEs I, §II.1, Table 1.2"),
    "rk38": _tableau("rk38", 4, [[0, 0, 0, 0], [1 / 3, 0, 0, 0], [-1 / 3, 1, 0, 0], [1, -1, 1, 0]],
                     [1 / 8, 3 / 8, 3 / 8, 1 / 8], "Kutta's 3/8 rule, Hairer, Nørsett & Wanner, §II.1, Table 1.2"),
    "rk3": _tableau("rk3", 3, [[0, 0, 0], [0.5, 0, 0], [-1, 2, 0]], [1 / 6, 2 / 3, 1 / 6],
                    "Kutta's third-order method, Hairer, Nørsett & Wanner, §II.1, Table 1.1"),
    "ssprk3": _tableau("ssprk3", 3, [[0, 0, 0], [1, 0, 0], [0.25, 0.25, 0]], [1 / 6, 1 / 6, 2 / 3],
                       "Shu & Osher (1988), strong-stability-preserving RK3"),
    "heun": _tableau("heun", 2, [[0, 0], [1, 0]], [0.5, 0.5], "Heun's method, Hairer, Nørsett & Wanner, §II.1"),
    "midpoint": _tableau("midpoint", 2, [[0, 0], [0.5, 0]], [0, 1],
                         "Runge's midpoint method, Hairer, Nørsett & Wanner, §II.1, eq. (1.4)"),
}


def input_step(method: str, dt: float) -> float:
    """The sampling interval of the input table for ``method`` at step ``dt`` [s]: a sample at every stage
    time (``Tableau.input_divisions`` per step; a multistep method by the tableau of its starting steps)."""
    return dt / TABLEAUS[MULTISTEP.get(method, method)].input_divisions


@jit
def rk_stage_point(x, A, i, K, h, out):
    """out = x + h sum_{j<i} A[i, j] K[j] (the state at explicit stage ``i``); K float64[s, n], h [s].

    Zero coefficients are skipped (stage 0 is ``x`` itself, RK4's stages are ``x + (h/2) k``
    exactly); the sum runs in the order of j from the first product. ``out`` is not a row of ``K``."""
    coef = A[i]
    count, j0, j1, j2, j3 = _nonzero4(coef, i)
    if count == 0:
        for m in range(x.shape[0]):
            out[m] = x[m]
    elif count == 1:
        a0 = coef[j0]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m])
    elif count == 2:
        a0, a1 = coef[j0], coef[j1]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m] + a1 * K[j1, m])
    elif count == 3:
        a0, a1, a2 = coef[j0], coef[j1], coef[j2]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m] + a1 * K[j1, m] + a2 * K[j2, m])
    elif count == 4:
        a0, a1, a2, a3 = coef[j0], coef[j1], coef[j2], coef[j3]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m] + a1 * K[j1, m] + a2 * K[j2, m] + a3 * K[j3, m])
    else:
        for m in range(x.shape[0]):
            out[m] = x[m] + h * _sum_nonzero(coef, i, K, m)


@jit
def rk_combine(x, w, d, K, h, out):
    """out = x + h (sum_j w[j] K[j]) / d (the step's result, weights b = w / d); ``out`` may be ``x``.

    Zero weights are skipped; the sum runs in the order of j from the first product, so RK4
    (w = 1, 2, 2, 1; d = 6) is ``rk4_step`` bit for bit. ``out`` is not a row of ``K``."""
    s = w.shape[0]
    count, j0, j1, j2, j3 = _nonzero4(w, s)
    if count == 1:
        a0 = w[j0]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m]) / d
    elif count == 2:
        a0, a1 = w[j0], w[j1]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m] + a1 * K[j1, m]) / d
    elif count == 3:
        a0, a1, a2 = w[j0], w[j1], w[j2]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m] + a1 * K[j1, m] + a2 * K[j2, m]) / d
    elif count == 4:
        a0, a1, a2, a3 = w[j0], w[j1], w[j2], w[j3]
        for m in range(x.shape[0]):
            out[m] = x[m] + h * (a0 * K[j0, m] + a1 * K[j1, m] + a2 * K[j2, m] + a3 * K[j3, m]) / d
    else:
        for m in range(x.shape[0]):
            out[m] = x[m] + h * _sum_nonzero(w, s, K, m) / d


@jit
def _nonzero4(coef, n):
    """(count, j0, j1, j2, j3): how many of coef[:n] are nonzero and the indices of the first four
    (-1: none). The steps write one to four terms out (one pass over the state, vectorised: every
    method of TABLEAUS), more through ``_sum_nonzero``."""
    count = 0
    j0 = j1 = j2 = j3 = -1
    for j in range(n):
        if coef[j] != 0.0:
            if count == 0:
                j0 = j
            elif count == 1:
                j1 = j
            elif count == 2:
                j2 = j
            elif count == 3:
                j3 = j
            count += 1
    return count, j0, j1, j2, j3


@jit
def _sum_nonzero(coef, n, K, m):
    """sum_j coef[j] K[j, m] over the nonzero coef[:n], in the order of j from the first product."""
    acc = 0.0
    first = True
    for j in range(n):
        a = coef[j]
        if a != 0.0:
            if first:
                acc = a * K[j, m]
                first = False
            else:
                acc += a * K[j, m]
    return acc


# Multistep methods: name -> the Runge-Kutta tableau of the steps it takes while its history is not valid
MULTISTEP = {"ab3": "heun"}
AB3_HISTORY = 3  # slopes in one smooth piece of the motion (this step's and the two before) for an AB3 step


@jit
def ab3_step(x, f0, f1, f2, h, out):
    """out = x + h (23 f0 - 16 f1 + 5 f2) / 12 (Adams-Bashforth, k = 3; f0 the slope at x, f1 and f2
    the slopes one and two steps before); ``out`` may be ``x``."""
    for m in range(x.shape[0]):
        out[m] = x[m] + h * (23.0 * f0[m] - 16.0 * f1[m] + 5.0 * f2[m]) / 12.0
