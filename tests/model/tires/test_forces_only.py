"""The vehicle loop's tire path ``tire_forces_lanes_xy`` equals the full kernel on what the loop reads.

For every model (Dugoff, Pacejka '89, Magic Formula 6.1 and its 5.2 branch,
and MF variants that take the kernel's shortcuts) the outputs the loop reads
(``XY_OUTPUTS``) must be equal bit for bit to ``tire_evaluate`` (every output,
the API's path) on a wide grid of loads (zero and negative included), slips,
camber, speeds (reversed and zero), pressures and road friction
(frictionless included). The closed-form models take their forces-only
kernels there, which leave the other outputs at 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vdlab import tires
from vdlab.io.tir import read_tir
from vdlab.model.tires.common import (
    LANE_ALPHA, LANE_FZ, LANE_GAMMA, LANE_KAPPA, LANE_MU, LANE_OMEGA, LANE_OUT, LANE_PRESSURE, LANE_SIZE, LANE_VX,
    LANES, TIRE_MF, TIRE_NOUT, coefficients,
)
from vdlab.model.tires.kernel import XY_OUTPUTS, load_tire_lanes, tire_evaluate, tire_forces_lanes_xy
from vdlab.model.tires.mf61 import FITTYP, LMUV, PKY5, RHX1, RHY1, RHY2, pack_mf

ROOT = Path(__file__).resolve().parents[3]
TIR = ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"
INPUT_ROWS = (LANE_FZ, LANE_KAPPA, LANE_ALPHA, LANE_GAMMA, LANE_VX, LANE_OMEGA, LANE_PRESSURE, LANE_MU)


def _mf(**set_p):
    tm = tires.load_tir(TIR)
    p = np.array(tm.p)
    for index, value in set_p.items():
        p[int(index)] = value
    return tm.model_id, coefficients(p)


def _cases():
    dug = tires.dugoff(60000.0, 80000.0, 0.9, friction_speed_decay=0.01, pneumatic_trail=0.03)
    pac = tires.pacejka89()
    yield "dugoff", dug.model_id, coefficients(dug.p)
    yield "pacejka89", pac.model_id, coefficients(pac.p)
    yield "mf61", *_mf()
    yield "mf52", *_mf(**{str(FITTYP): 52.0})
    # the shortcuts: friction speed decay on, camber-free stiffness peak, zero combined-slip shifts
    yield "mf61 lmuv", *_mf(**{str(LMUV): 0.2})
    yield "mf61 pky5=0 rh=0", *_mf(**{str(PKY5): 0.0, str(RHX1): 0.0, str(RHY1): 0.0, str(RHY2): 0.0})


CASES = list(_cases())


def loop_path(model_id, p, args) -> np.ndarray:
    """(N, TIRE_NOUT): the grid through the vehicle loop's call, four points (one tire on every wheel) at a time
    (the arrays read-only, as the loop holds them: its compiled signature)."""
    model = np.full(LANES, model_id, dtype=np.int64)
    model.setflags(write=False)
    tire_p = coefficients(np.tile(p, (LANES, 1)))
    lanes, scratch = np.zeros(LANE_SIZE), np.zeros(TIRE_NOUT)
    load_tire_lanes(tire_p, lanes)
    n = args[0].shape[0]
    out = np.zeros((n, TIRE_NOUT))
    for start in range(0, n, LANES):
        for w in range(LANES):
            for row, values in zip(INPUT_ROWS, args):
                lanes[row * LANES + w] = values[(start + w) % n]
        tire_forces_lanes_xy(model, tire_p, lanes, scratch)
        count = min(LANES, n - start)
        out[start:start + count] = lanes[LANE_OUT * LANES:].reshape(TIRE_NOUT, LANES).T[:count]
    return out


@pytest.mark.parametrize("name,model_id,p", CASES, ids=[c[0] for c in CASES])
def test_the_loops_path_equals_the_full_kernel_bit_for_bit(name, model_id, p, tire_grid):
    args = tire_grid(4000)
    full = tire_evaluate(model_id, p, *args)
    xy = loop_path(model_id, p, args)
    cols = list(XY_OUTPUTS)
    assert np.isfinite(full[:, cols]).all()
    np.testing.assert_array_equal(xy[:, cols], full[:, cols])
    if model_id != TIRE_MF:  # the closed-form forces-only kernels skip the rest
        skipped = [i for i in range(TIRE_NOUT) if i not in XY_OUTPUTS]
        assert not xy[:, skipped].any()


def test_shortcut_variants_change_the_forces(tire_grid):
    """The variants above really exercise other branches (their forces differ from the sample file's)."""
    args = tire_grid(2000)
    base = tire_evaluate(*_mf(), *args)
    for index in (LMUV, PKY5):
        value = 0.2 if index == LMUV else 0.0
        other = tire_evaluate(*_mf(**{str(index): value}), *args)
        assert not np.array_equal(other[:, list(XY_OUTPUTS)], base[:, list(XY_OUTPUTS)])


def test_unknown_model_id_gives_nan(tire_grid):
    out = tire_evaluate(99, coefficients(np.zeros(400)), *(a[:3] for a in tire_grid(10)))
    assert np.isnan(out).all()


def test_the_loops_path_of_a_tir_read_from_disk(tire_grid):
    """The packed vector of the library file goes through the same path (pack_mf directly)."""
    p = coefficients(pack_mf(read_tir(TIR)))
    args = tire_grid(500)
    np.testing.assert_array_equal(loop_path(TIRE_MF, p, args)[:, list(XY_OUTPUTS)],
                                  tire_evaluate(TIRE_MF, p, *args)[:, list(XY_OUTPUTS)])
