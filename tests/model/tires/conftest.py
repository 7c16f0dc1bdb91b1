"""Shared operating points for the tire-kernel tests."""

from __future__ import annotations

import numpy as np
import pytest


def grid(n=20000, seed=3):
    """Wide random operating points with exact zeros sprinkled in."""
    rng = np.random.default_rng(seed)
    fz = rng.uniform(-500.0, 15000.0, n)
    fz[::50] = 0.0
    kappa = rng.uniform(-1.0, 1.0, n)
    kappa[::7] = 0.0
    alpha = rng.uniform(-0.5, 0.5, n)
    alpha[::11] = 0.0
    gamma = rng.uniform(-0.1, 0.1, n)
    gamma[::3] = 0.0
    vx = rng.uniform(-40.0, 40.0, n)
    vx[::13] = 0.0
    omega = vx / 0.3 * (1.0 + kappa)
    pressure = rng.choice([0.0, 2.2e5, 2.6e5, 3.0e5], n)
    mu = rng.choice([0.0, 0.3, 1.0, 1.2], n)
    return fz, kappa, alpha, gamma, vx, omega, pressure, mu


@pytest.fixture(scope="session")
def tire_grid():
    """``tire_grid(n=20000, seed=3)``: wide random operating points (fz, kappa, alpha, gamma, vx, omega,
    pressure, mu) with exact zeros, negative loads, reversing and a frictionless road."""
    return grid
