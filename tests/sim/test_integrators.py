"""Explicit Runge-Kutta methods: order conditions, observed order on closed-form problems,
the generic steps (those of the run loop) against the hand-written RK4 step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vdlab.jit import jit
from vdlab.sim.integrators import RK4_A, RK4_B, RK4_C, TABLEAUS, rk4_step, rk_combine, rk_stage_point, \
    stage_point

# order conditions up to order 4 (Hairer, Nørsett & Wanner, Solving ODEs I, §II.2, Table 2.2)
CONDITIONS = {
    1: [lambda A, b, c: b.sum() - 1.0],
    2: [lambda A, b, c: b @ c - 1 / 2],
    3: [lambda A, b, c: b @ c**2 - 1 / 3, lambda A, b, c: b @ A @ c - 1 / 6],
    4: [lambda A, b, c: b @ c**3 - 1 / 4, lambda A, b, c: (b * c) @ A @ c - 1 / 8,
        lambda A, b, c: b @ A @ c**2 - 1 / 12, lambda A, b, c: b @ A @ A @ c - 1 / 24],
}


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_tableau_is_explicit_and_meets_its_order_conditions(name):
    tab = TABLEAUS[name]
    A, b, c = tab.A, tab.b, tab.c
    assert A.shape == (tab.stages, tab.stages) and c.shape == b.shape
    assert not np.triu(A).any(), "explicit: A strictly lower triangular"
    np.testing.assert_allclose(c, A.sum(axis=1), atol=1e-15)
    for order in range(1, tab.order + 1):
        for cond in CONDITIONS[order]:
            assert abs(cond(A, b, c)) < 1e-14, (name, order)
    if tab.order < 4:  # the stated order is the order, not more
        assert max(abs(cond(A, b, c)) for cond in CONDITIONS[tab.order + 1]) > 1e-3
    assert not A.flags.writeable and not b.flags.writeable
    np.testing.assert_array_equal(tab.w, np.round(tab.w))  # integer weights over their denominator
    np.testing.assert_allclose(tab.w / tab.d, b, rtol=1e-15)


def test_rk4_entry_is_the_loops_rk4():
    tab = TABLEAUS["rk4"]
    np.testing.assert_allclose(tab.b, RK4_B, rtol=1e-15)
    np.testing.assert_allclose(tab.c, RK4_C, rtol=1e-15)
    for i, row in enumerate(RK4_A):
        np.testing.assert_allclose(tab.A[i, :len(row)], row, rtol=1e-15)


# closed-form problems: (rhs kind, x0, t_end, exact solution at t_end)
# 0: damped rotation x' = [[-a, -w], [w, -a]] x, x = e^{-at} R(wt) x0 (linear, autonomous)
# 1: y' = y^2, y(0) = 1 -> y = 1/(1 - t) (nonlinear)
# 2: y' = -2 t y, y(0) = 1 -> y = exp(-t^2) (time-dependent: exercises the nodes c)
A_DECAY, W_ROT = 0.3, 2.0


@jit
def _f(kind, t, x, out):
    if kind == 0:
        out[0] = -A_DECAY * x[0] - W_ROT * x[1]
        out[1] = W_ROT * x[0] - A_DECAY * x[1]
    elif kind == 1:
        out[0] = x[0] * x[0]
        out[1] = 0.0
    else:
        out[0] = -2.0 * t * x[0]
        out[1] = 0.0


@jit(nrt=True)
def _integrate(kind, A, w, d, c, x0, t_end, n):
    """n steps of the tableau (A, b = w / d, c) with the generic pure steps, as the run loop takes them."""
    s = w.shape[0]
    x = x0.copy()
    xs = np.zeros_like(x)
    K = np.zeros((s, x.shape[0]))
    h = t_end / n
    for step in range(n):
        t = step * h
        for i in range(s):
            rk_stage_point(x, A, i, K, h, xs)
            _f(kind, t + c[i] * h, xs, K[i])
        rk_combine(x, w, d, K, h, x)
    return x


@jit(nrt=True)
def _integrate_rk4_loop_helpers(kind, x0, t_end, n):
    """n classical RK4 steps with the helpers the run loop uses (stage_point, rk4_step)."""
    x = x0.copy()
    xs = np.zeros_like(x)
    k1, k2, k3, k4 = np.zeros_like(x), np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)
    h = t_end / n
    for step in range(n):
        t = step * h
        _f(kind, t, x, k1)
        stage_point(x, k1, 0.5 * h, xs)
        _f(kind, t + 0.5 * h, xs, k2)
        stage_point(x, k2, 0.5 * h, xs)
        _f(kind, t + 0.5 * h, xs, k3)
        stage_point(x, k3, h, xs)
        _f(kind, t + h, xs, k4)
        rk4_step(x, h, k1, k2, k3, k4, x)
    return x


def _exact(kind, t):
    if kind == 0:
        e = math.exp(-A_DECAY * t)
        return np.array([e * math.cos(W_ROT * t), e * math.sin(W_ROT * t)])
    if kind == 1:
        return np.array([1.0 / (1.0 - t), 1.0])
    return np.array([math.exp(-t * t), 1.0])


PROBLEMS = [(0, np.array([1.0, 0.0]), 2.0), (1, np.array([1.0, 1.0]), 0.5), (2, np.array([1.0, 1.0]), 1.5)]


@pytest.mark.parametrize("name", sorted(TABLEAUS))
@pytest.mark.parametrize("kind,x0,t_end", PROBLEMS)
def test_observed_order_on_closed_form_problems(name, kind, x0, t_end):
    tab = TABLEAUS[name]
    exact = _exact(kind, t_end)
    errs = [np.max(np.abs(_integrate(kind, *tab.arrays(), x0, t_end, n) - exact)) for n in (40, 80)]
    observed = math.log2(errs[0] / errs[1])
    assert observed == pytest.approx(tab.order, abs=0.3), (name, kind, errs)


@pytest.mark.parametrize("kind,x0,t_end", PROBLEMS)
def test_generic_rk4_equals_the_hand_written_rk4_bit_for_bit(kind, x0, t_end):
    # the run loop's RK4 is the generic steps with the rk4 tableau; they evaluate the same expressions
    # (x + (h/2) k, x + h (k1 + 2 k2 + 2 k3 + k4) / 6) as stage_point / rk4_step, so the numbers are equal
    tab = TABLEAUS["rk4"]
    generic = _integrate(kind, *tab.arrays(), x0, t_end, 64)
    hand = _integrate_rk4_loop_helpers(kind, x0, t_end, 64)
    np.testing.assert_array_equal(generic, hand)
    assert np.max(np.abs(hand - _exact(kind, t_end))) < 1e-6


def test_combine_may_write_into_the_state():
    x = np.array([1.0, 2.0])
    K = np.array([[1.0, -1.0], [3.0, 1.0]])
    rk_combine(x, np.array([1.0, 1.0]), 2.0, K, 0.1, x)  # Heun: x + h (k1 + k2) / 2
    np.testing.assert_allclose(x, [1.2, 2.0], rtol=1e-15)
    out = np.zeros(2)
    rk_stage_point(x, np.array([[0.0, 0.0], [1.0, 0.0]]), 0, K, 0.1, out)
    np.testing.assert_array_equal(out, x)  # stage 0 is the state itself


def test_steps_with_many_nonzero_terms_and_zero_weights():
    # more than four nonzero terms take the general path; zero coefficients are skipped
    rng = np.random.default_rng(1)
    s, n = 6, 5
    K = rng.normal(size=(s, n))
    x = rng.normal(size=n)
    A = np.tril(rng.uniform(0.1, 1.0, size=(s, s)), -1)
    A[5, 2] = 0.0
    out = np.zeros(n)
    for i in range(s):
        rk_stage_point(x, A, i, K, 0.01, out)
        np.testing.assert_allclose(out, x + 0.01 * A[i, :i] @ K[:i], rtol=1e-14)
    w = np.array([1.0, 0.0, 3.0, 2.0, 5.0, 1.0])
    rk_combine(x, w, 12.0, K, 0.01, out)
    np.testing.assert_allclose(out, x + 0.01 * (w @ K) / 12.0, rtol=1e-14)
