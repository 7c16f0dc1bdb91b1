"""The monotone piecewise-cubic interpolant of a table (PCHIP), in NumPy.

Fritsch & Carlson, "Monotone piecewise cubic interpolation", SIAM J. Numer.
Anal. 17 (1980): the knot slopes are the weighted harmonic mean of the two
secants (0 where they differ in sign or one is 0) and a shape-preserving
three-point formula at the ends (Moler, *Numerical Computing with MATLAB*,
3.6); between two knots the cubic Hermite polynomial. It passes through every
point and never overshoots a plateau of the table.

These are SciPy's ``PchipInterpolator`` numbers operation for operation (its
slopes, its polynomial coefficients and its power-sum evaluation), so a
curve here and there are equal to the last bit: the compiled engine model
packs the knots and slopes (:func:`vdlab.model.powertrain.pack_full_load_curve`)
and its stored reference runs stay exact. Written out because the engine's
full-load curve is needed by every run's set-up, and ``scipy.interpolate``
costs a run's process about 20 MB and a tenth of a second to import
(tests/params/test_monotone_cubic.py compares the two).
"""

from __future__ import annotations

import numpy as np

__all__ = ["MonotoneCubic", "pchip_slopes"]


def _end_slope(h0, h1, m0, m1):
    """One-sided three-point slope at an end, kept shape-preserving."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


def pchip_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Knot slopes dy/dx of the monotone cubic through the points (x strictly increasing, two or more)."""
    h = x[1:] - x[:-1]
    m = (y[1:] - y[:-1]) / h
    if y.size == 2:  # a straight line
        return np.array([m[0], m[0]])
    d = np.zeros_like(y)
    flat = (np.sign(m[1:]) != np.sign(m[:-1])) | (m[1:] == 0) | (m[:-1] == 0)
    w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        mean_inverse = (w1 / m[:-1] + w2 / m[1:]) / (w1 + w2)  # weighted harmonic mean, as its inverse
    inner = d[1:-1]
    inner[~flat] = 1.0 / mean_inverse[~flat]
    d[0] = _end_slope(h[0], h[1], m[0], m[1])
    d[-1] = _end_slope(h[-1], h[-2], m[-1], m[-2])
    return d


class MonotoneCubic:
    """y(x) of the table's monotone cubic; outside the table the end cubics continue (as SciPy extrapolates).
    ``derivative()`` gives dy/dx as a curve of the same kind."""

    def __init__(self, x, y, _coefficients=None):
        self.x = np.asarray(x, dtype=float)
        if _coefficients is not None:
            self.c = _coefficients
            return
        yv = np.asarray(y, dtype=float)
        if self.x.ndim != 1 or self.x.size < 2 or self.x.shape != yv.shape or np.any(np.diff(self.x) <= 0.0):
            raise ValueError("a monotone cubic needs two or more points with strictly increasing x")
        d = pchip_slopes(self.x, yv)
        h = np.diff(self.x)
        secant = np.diff(yv) / h
        t = (d[:-1] + d[1:] - 2 * secant) / h
        # coefficients of (x - x_k)^3, ^2, ^1, ^0 on each interval
        self.c = np.stack((t / h, (secant - d[:-1]) / h - t, d[:-1], yv[:-1]))

    def __call__(self, x):
        xv = np.asarray(x, dtype=float)
        k = np.clip(np.searchsorted(self.x, xv, side="right") - 1, 0, self.x.size - 2)
        s = xv - self.x[k]
        degree = self.c.shape[0] - 1
        value = np.zeros_like(s)
        power = np.ones_like(s)
        for j in range(degree + 1):  # the lowest power first, s^j accumulated (SciPy's order of operations)
            value = value + self.c[degree - j, k] * power
            if j < degree:
                power = power * s
        return value if value.ndim else float(value)

    def derivative(self) -> "MonotoneCubic":
        degree = self.c.shape[0] - 1
        factors = np.arange(degree, 0, -1, dtype=float)[:, None]
        return MonotoneCubic(self.x, None, _coefficients=self.c[:-1] * factors)
