"""The four-tire lane kernel: each lane gives the numbers of its tire alone, whatever the other lanes hold.

The vehicle loop evaluates its four Magic Formula tires in one call of
``mf_forces_lanes_xy`` (``tire_forces_lanes_xy``); the one-point ``mf_forces``
and the API's arrays go through ``mf_forces_lanes`` too, so there is one
compiled copy of that large kernel. The compiler runs the four lanes in one
vector register, and the lanes must stay independent: here each lane has its
own tire (MF 6.1, MF 5.2, a speed decay of friction, a camber-free stiffness
peak) and its own inputs, spanning zero and negative loads, locked and
spinning wheels, reversing, camber and a frictionless road, and each lane
must equal, bit for bit, the same tire and inputs evaluated alone (all four
lanes holding them). That the lanes really run as packed vector instructions
is checked by ``benchmarks/bench_tire_mf.py``. Four Pacejka '89 tires go
through their own lane kernel (``pacejka89_forces_lanes_xy``) under the same
rule.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vdlab import tires
from vdlab.model.tires.common import (
    LANE_ALPHA, LANE_FZ, LANE_GAMMA, LANE_KAPPA, LANE_MU, LANE_OMEGA, LANE_OUT, LANE_PRESSURE, LANE_SIZE, LANE_VX,
    LANES, TIRE_DUGOFF, TIRE_MF, TIRE_NOUT, TIRE_NPAR, coefficients,
)
from vdlab.model.tires.kernel import XY_OUTPUTS, load_tire_lanes, tire_forces_lanes_xy, tire_point
from vdlab.model.tires.mf61 import FITTYP, LMUV, PKY5, mf_forces, mf_forces_lanes

ROOT = Path(__file__).resolve().parents[3]
TIR = ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"
INPUT_ROWS = (LANE_FZ, LANE_KAPPA, LANE_ALPHA, LANE_GAMMA, LANE_VX, LANE_OMEGA, LANE_PRESSURE, LANE_MU)


def _read_only(a):
    a = np.array(a)
    a.setflags(write=False)  # as the vehicle loop holds them: the loop's compiled signature, not a new one
    return a


@pytest.fixture(scope="module")
def four_tires():
    """(4, TIRE_NPAR): the sample MF 6.1 file, its MF 5.2 reading, with LMUV = 0.2 and with PKY5 = 0."""
    p = np.array(tires.load_tir(TIR).p)
    rows = [p.copy() for _ in range(4)]
    rows[1][FITTYP] = 52.0
    rows[2][LMUV] = 0.2
    rows[3][PKY5] = 0.0
    return _read_only(rows)


def _inputs(args, i, w):
    return [float(a[(LANES * i + w) % a.shape[0]]) for a in args]


def _fill(lanes, w, inputs):
    for row, value in zip(INPUT_ROWS, inputs):
        lanes[row * LANES + w] = value


def test_each_lane_equals_its_tire_alone_bit_for_bit(four_tires, tire_grid):
    args = tire_grid(1200, seed=11)
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(four_tires, lanes)
    alone = np.zeros(TIRE_NOUT)
    for i in range(300):
        for w in range(LANES):
            _fill(lanes, w, _inputs(args, i, w))
        mf_forces_lanes(lanes)
        mixed = lanes[LANE_OUT * LANES:].reshape(TIRE_NOUT, LANES).T
        assert np.isfinite(mixed).all()
        for w in range(LANES):
            mf_forces(coefficients(four_tires[w]), *_inputs(args, i, w), alone)
            np.testing.assert_array_equal(mixed[w], alone)


def test_the_lanes_are_not_all_one_tire(four_tires, tire_grid):
    """The four tires above really differ where the test looks (else independence would be untested)."""
    point = _inputs(tire_grid(1200, seed=11), 1, 0)
    point[0] = abs(point[0]) + 3000.0  # a loaded tire
    outs = [tire_point(TIRE_MF, four_tires[w], *point) for w in range(LANES)]
    assert all(not np.array_equal(outs[0], other) for other in outs[1:])


def test_vehicle_dispatch_mixed_models_go_tire_by_tire_with_the_same_numbers(four_tires, tire_grid):
    """Three MF tires and one Dugoff tire: the MF lanes from the vector kernel, the Dugoff lane tire by
    tire; every lane's ``XY_OUTPUTS`` equal ``tire_forces`` of that tire alone, bit for bit."""
    dug = tires.dugoff(60000.0, 80000.0, 0.9)
    tire_p = np.array(four_tires)
    tire_p[2] = np.array(dug.p)
    tire_p = _read_only(tire_p)
    model = _read_only(np.array([TIRE_MF, TIRE_MF, TIRE_DUGOFF, TIRE_MF], dtype=np.int64))
    _check_dispatch_equals_each_tire_alone(model, tire_p, tire_grid(400, seed=5), 100)


def _check_dispatch_equals_each_tire_alone(model, tire_p, args, points):
    """``points`` rounds of the vehicle's dispatch over ``args``: every lane's ``XY_OUTPUTS`` equal
    ``tire_forces`` of that tire alone, bit for bit, and finite."""
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(tire_p, lanes)
    scratch = np.zeros(TIRE_NOUT)
    cols = list(XY_OUTPUTS)
    for i in range(points):
        for w in range(LANES):
            _fill(lanes, w, _inputs(args, i, w))
        tire_forces_lanes_xy(model, tire_p, lanes, scratch)
        for w in range(LANES):
            want = tire_point(model[w], tire_p[w], *_inputs(args, i, w))
            got = lanes[LANE_OUT * LANES + w::LANES][cols]
            np.testing.assert_array_equal(got, want[cols])
            assert np.isfinite(got).all()


def test_load_tire_lanes_puts_wheel_w_in_lane_w(four_tires):
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(four_tires, lanes)
    np.testing.assert_array_equal(lanes[:TIRE_NPAR * LANES].reshape(TIRE_NPAR, LANES).T, four_tires)


@pytest.fixture(scope="module")
def four_p89_tires():
    """(4, TIRE_NPAR): four different Pacejka '89 tires: the 1987 set, a grippier and stiffer one, one with a
    strong camber shift and curvature, one without vertical stiffness (a rigid radius)."""
    from vdlab.model.tires.pacejka89 import A_1987, B_1987, C_1987

    a2, b2 = list(A_1987), list(B_1987)
    a2[2] *= 1.3  # peak
    b2[4] *= 1.5  # slip stiffness
    a3, c3 = list(A_1987), list(C_1987)
    a3[9], a3[11], a3[6] = 0.3, 40.0, -0.2  # camber shift, camber thrust, curvature
    c3[9] = 0.2
    rows = [tires.pacejka89().p, tires.pacejka89(a=a2, b=b2, unloaded_radius=0.33).p,
            tires.pacejka89(a=a3, c=c3).p, tires.pacejka89(vertical_stiffness=2.0e5).p]
    rows = [np.array(r) for r in rows]
    from vdlab.model.tires.pacejka89 import P89_KZ

    rows[3][P89_KZ] = 0.0  # a rigid tire: the radius R0 at any load
    return _read_only(rows)


def test_four_pacejka89_tires_in_one_vector_equal_each_tire_alone_bit_for_bit(four_p89_tires, tire_grid):
    """The vehicle's dispatch sends four Pacejka '89 tires through the lane kernel: every lane's ``XY_OUTPUTS``
    equal ``tire_forces`` of that tire alone (the one-tire kernel, also branch-free), bit for bit, over the wide
    grid (no load, negative loads, zero slip, reversing, a frictionless road)."""
    from vdlab.model.tires.common import TIRE_PACEJKA89

    model = _read_only(np.full(LANES, TIRE_PACEJKA89, dtype=np.int64))
    _check_dispatch_equals_each_tire_alone(model, four_p89_tires, tire_grid(1200, seed=17), 300)


def test_a_nan_slip_stays_nan_in_the_pacejka89_lanes(four_p89_tires):
    """A NaN input gives NaN forces (the run loop's finite check stops the run), not the zero-slip residual that
    the branch-free kernel selects for a slip below 1e-12."""
    from vdlab.model.tires.common import OUT_FX, OUT_FY, TIRE_PACEJKA89

    model = _read_only(np.full(LANES, TIRE_PACEJKA89, dtype=np.int64))
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(four_p89_tires, lanes)
    for w in range(LANES):
        _fill(lanes, w, [3000.0, 0.01, 0.02, 0.0, 20.0, 60.0, 2.0e5, 1.0])
    lanes[LANE_KAPPA * LANES + 1] = np.nan
    tire_forces_lanes_xy(model, four_p89_tires, lanes, np.zeros(TIRE_NOUT))
    out = lanes[LANE_OUT * LANES:].reshape(TIRE_NOUT, LANES).T
    assert np.isnan(out[1, [OUT_FX, OUT_FY]]).all()
    assert np.isfinite(out[[0, 2, 3]][:, [OUT_FX, OUT_FY]]).all()
