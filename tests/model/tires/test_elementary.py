"""The branch-free elementary functions of the vectorized tire kernels against the C library.

Tolerances: the Cephes algorithms are accurate to about one unit in the last
place (ulp). The reference here is NumPy (the C library, correctly rounded to
within 0.5-1 ulp), so the difference may reach two of them for atan and exp;
sin, cos and tan carry the error of the three-part pi/4 of the reduction,
which is relative to the argument: near a zero of the function the error is
a few 1e-16 of |x| (checked as such), elsewhere a few ulp of the value.
"""

from __future__ import annotations

import numpy as np
import pytest

from vdlab.jit import jit
from vdlab.model.tires import elementary as em


def _vectorized(f):
    @jit
    def loop(xs, out):
        for i in range(xs.shape[0]):
            out[i] = f(xs[i])

    def apply(xs):
        out = np.empty_like(xs)
        loop(xs, out)
        return out
    return apply


RNG = np.random.default_rng(7)
WIDE = np.concatenate([np.linspace(-40.0, 40.0, 200001), RNG.uniform(-1e4, 1e4, 50000),
                       np.logspace(-300, 8, 5000), -np.logspace(-300, 8, 5000), [0.0, -0.0]])


def _ulps(got, want):
    return np.abs(got - want) / np.spacing(np.abs(want))


def test_atan_within_two_ulp_everywhere():
    xs = np.concatenate([WIDE, np.logspace(8, 300, 2000), -np.logspace(8, 300, 2000)])
    assert _ulps(_vectorized(em.atan)(xs), np.arctan(xs)).max() <= 2.0


@pytest.mark.parametrize("name", ["sin", "cos", "tan"])
def test_sin_cos_tan_within_a_few_ulp_and_absolute_error_of_the_reduction(name):
    got = _vectorized(getattr(em, name))(WIDE)
    want = getattr(np, name)(WIDE)
    err = np.abs(got - want)
    # the reduction's error: |x| times the precision of pi/4 in three parts, scaled by |f'| (tan: 1 + tan^2)
    slope = 1.0 + want**2 if name == "tan" else 1.0
    assert (err <= 4.0 * np.spacing(np.abs(want)) + 4e-16 * np.abs(WIDE) * slope).all()
    # away from the zeros (|f| > 0.1) the relative error is a few ulp
    far = np.abs(want) > 0.1
    assert _ulps(got[far], want[far]).max() <= 4.0


def test_exp_within_two_ulp_over_the_whole_range():
    xs = np.concatenate([np.linspace(-708.0, 709.7, 200001), np.linspace(-5.0, 5.0, 100001), [0.0, -0.0, 1e-300]])
    assert _ulps(_vectorized(em.exp)(xs), np.exp(xs)).max() <= 2.0


def test_exp_overflow_underflow_and_subnormal_results():
    got = _vectorized(em.exp)(np.array([710.0, 1e5, np.inf, -746.0, -1e5, -np.inf, -740.0]))
    assert got[0] == np.inf and got[1] == np.inf and got[2] == np.inf
    assert got[3] == 0.0 and got[4] == 0.0 and got[5] == 0.0
    np.testing.assert_allclose(got[6], np.exp(-740.0), rtol=1e-12)  # subnormal, one rounding


@pytest.mark.parametrize("name", ["atan", "sin", "cos", "tan", "exp", "sqrt"])
def test_nan_gives_nan(name):
    assert np.isnan(_vectorized(getattr(em, name))(np.array([np.nan]))).all()


def test_exact_values_the_magic_formula_relies_on():
    """cos(0) = 1 and sin(0) = atan(0) = 0 exactly: the combined-slip weights are exactly 1 at zero shift."""
    zero = np.array([0.0, -0.0])
    assert (_vectorized(em.cos)(zero) == 1.0).all()
    assert (_vectorized(em.sin)(zero) == 0.0).all()
    assert (_vectorized(em.atan)(zero) == 0.0).all()
    assert (_vectorized(em.exp)(zero) == 1.0).all()


def test_sqrt_is_the_ieee_square_root():
    xs = np.abs(WIDE)
    np.testing.assert_array_equal(_vectorized(em.sqrt)(xs), np.sqrt(xs))
    assert np.isnan(_vectorized(em.sqrt)(np.array([-1.0]))).all()


def test_select_helpers_follow_pythons_min_and_max():
    pairs = [(1.0, 2.0), (2.0, 1.0), (np.nan, 1.0), (1.0, np.nan), (-0.0, 0.0)]

    @jit
    def both(a, b):
        return em.fmin(a, b), em.fmax(a, b), em.sgn(a)

    for a, b in pairs:
        lo, hi, s = both(a, b)
        np.testing.assert_array_equal([lo, hi], [min(a, b), max(a, b)])
        assert s == (1.0 if a >= 0.0 else -1.0)
