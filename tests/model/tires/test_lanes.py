"""The four-tire lane kernel equals the one-tire kernel bit for bit, and really runs as vector code.

The vehicle loop evaluates its four Magic Formula tires in one call of
``mf_forces_lanes_xy`` (``tire_forces_lanes_xy``); the API evaluates arrays
four points at a time through ``mf_forces_lanes``. Both must give exactly the
numbers of ``mf_forces_xy`` / ``mf_forces`` at each point, whatever the other
lanes hold: each lane here has its own tire (MF 6.1, MF 5.2, a speed decay of
friction, a camber-free stiffness peak), and the inputs span zero and
negative loads, locked and spinning wheels, reversing, camber and a
frictionless road.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vdlab import tires
from vdlab.jit import jit
from vdlab.model.tires.common import (
    LANE_ALPHA, LANE_FZ, LANE_GAMMA, LANE_KAPPA, LANE_MU, LANE_OMEGA, LANE_OUT, LANE_PRESSURE, LANE_SIZE, LANE_VX,
    LANES, TIRE_DUGOFF, TIRE_MF, TIRE_NOUT, TIRE_NPAR,
)
from vdlab.model.tires.kernel import load_tire_lanes, tire_forces_lanes_xy, tire_forces_xy
from vdlab.model.tires.mf61 import FITTYP, LMUV, PKY5, mf_forces, mf_forces_lanes, mf_forces_lanes_xy, mf_forces_xy

ROOT = Path(__file__).resolve().parents[3]
TIR = ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"
INPUT_ROWS = (LANE_FZ, LANE_KAPPA, LANE_ALPHA, LANE_GAMMA, LANE_VX, LANE_OMEGA, LANE_PRESSURE, LANE_MU)


@pytest.fixture(scope="module")
def four_tires():
    """(4, TIRE_NPAR): the sample MF 6.1 file, its MF 5.2 reading, with LMUV = 0.2 and with PKY5 = 0."""
    p = np.array(tires.load_tir(TIR).p)
    rows = [p.copy() for _ in range(4)]
    rows[1][FITTYP] = 52.0
    rows[2][LMUV] = 0.2
    rows[3][PKY5] = 0.0
    return np.array(rows)


def _lane_results(kernel, tire_p, args, n):
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(tire_p, lanes)
    res = np.zeros((n, LANES, TIRE_NOUT))
    for i in range(n):
        for w in range(LANES):
            for row, values in zip(INPUT_ROWS, args):
                lanes[row * LANES + w] = values[(LANES * i + w) % values.shape[0]]
        kernel(lanes)
        res[i] = lanes[LANE_OUT * LANES:].reshape(TIRE_NOUT, LANES).T
    return res


def _point_results(kernel, tire_p, args, n):
    res = np.zeros((n, LANES, TIRE_NOUT))
    out = np.zeros(TIRE_NOUT)
    for i in range(n):
        for w in range(LANES):
            kernel(tire_p[w], *(float(a[(LANES * i + w) % a.shape[0]]) for a in args), out)
            res[i, w] = out
    return res


@pytest.mark.parametrize("lane_kernel,point_kernel", [(mf_forces_lanes_xy, mf_forces_xy), (mf_forces_lanes, mf_forces)],
                         ids=["forces only", "full"])
def test_each_lane_equals_the_one_tire_kernel_bit_for_bit(four_tires, lane_kernel, point_kernel, tire_grid):
    args = tire_grid(1200, seed=11)
    n = 300
    lanes = _lane_results(lane_kernel, four_tires, args, n)
    points = _point_results(point_kernel, four_tires, args, n)
    np.testing.assert_array_equal(lanes, points)
    assert np.isfinite(lanes).all()


def test_vehicle_dispatch_mixed_models_go_tire_by_tire_with_the_same_numbers(four_tires, tire_grid):
    """Three MF tires and one Dugoff tire: the MF lanes from the vector kernel, the Dugoff lane tire by
    tire; every lane equals tire_forces_xy bit for bit."""
    dug = tires.dugoff(60000.0, 80000.0, 0.9)
    tire_p = four_tires.copy()
    tire_p[2] = np.array(dug.p)
    model = np.array([TIRE_MF, TIRE_MF, TIRE_DUGOFF, TIRE_MF], dtype=np.int64)
    args = tire_grid(400, seed=5)
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(tire_p, lanes)
    out = np.zeros(TIRE_NOUT)
    want = np.zeros(TIRE_NOUT)
    for i in range(100):
        inputs = [[float(a[(LANES * i + w) % a.shape[0]]) for a in args] for w in range(LANES)]
        for w in range(LANES):
            for row, value in zip(INPUT_ROWS, inputs[w]):
                lanes[row * LANES + w] = value
        tire_forces_lanes_xy(model, tire_p, lanes, out)
        for w in range(LANES):
            tire_forces_xy(model[w], tire_p[w], *inputs[w], want)
            np.testing.assert_array_equal(lanes[LANE_OUT * LANES + w::LANES], want)


def test_load_tire_lanes_puts_wheel_w_in_lane_w(four_tires):
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(four_tires, lanes)
    np.testing.assert_array_equal(lanes[:TIRE_NPAR * LANES].reshape(TIRE_NPAR, LANES).T, four_tires)


def test_the_forces_only_lane_kernel_compiles_to_vector_instructions():
    """The point of the lane block: LLVM's loop vectorizer turned the four lanes into packed arithmetic.

    A change that brings back a branch, a library call or ``x ** 2`` into the
    kernel silently falls back to scalar code four times slower; this fails
    instead. Packed double divisions (vdivpd / divpd) appear only when the
    lanes are vectorized; the scalar loop has vdivsd / divsd alone.
    """
    fresh = jit(cache=False)(mf_forces_lanes_xy.py_func)  # compiled here: cached code has no assembly
    fresh(np.zeros(LANE_SIZE))
    asm = fresh.inspect_asm(fresh.signatures[0])
    assert "divpd" in asm
