"""The vehicle loop's forces-only path ``tire_forces_xy`` equals the full kernel.

For every model (Dugoff, Pacejka '89, Magic Formula 6.1 and its 5.2 branch,
and MF variants that take the kernel's shortcuts) the outputs the loop reads
(``XY_OUTPUTS``) must be equal bit for bit to ``tire_forces`` on a wide grid
of loads (zero and negative included), slips, camber, speeds (reversed and
zero), pressures and road friction (frictionless included); the outputs the
path skips are 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vdlab import tires
from vdlab.io.tir import read_tir
from vdlab.model.tires.common import TIRE_MF, TIRE_NOUT
from vdlab.model.tires.kernel import XY_OUTPUTS, tire_evaluate, tire_evaluate_xy
from vdlab.model.tires.mf61 import FITTYP, LMUV, PKY5, RHX1, RHY1, RHY2, pack_mf

ROOT = Path(__file__).resolve().parents[3]
TIR = ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"


def _mf(**set_p):
    tm = tires.load_tir(TIR)
    p = np.array(tm.p)
    for index, value in set_p.items():
        p[int(index)] = value
    return tm.model_id, p


def _cases():
    dug = tires.dugoff(60000.0, 80000.0, 0.9, friction_speed_decay=0.01, pneumatic_trail=0.03)
    pac = tires.pacejka89()
    yield "dugoff", dug.model_id, np.array(dug.p)
    yield "pacejka89", pac.model_id, np.array(pac.p)
    yield "mf61", *_mf()
    yield "mf52", *_mf(**{str(FITTYP): 52.0})
    # the shortcuts: friction speed decay on, camber-free stiffness peak, zero combined-slip shifts
    yield "mf61 lmuv", *_mf(**{str(LMUV): 0.2})
    yield "mf61 pky5=0 rh=0", *_mf(**{str(PKY5): 0.0, str(RHX1): 0.0, str(RHY1): 0.0, str(RHY2): 0.0})


CASES = list(_cases())


@pytest.mark.parametrize("name,model_id,p", CASES, ids=[c[0] for c in CASES])
def test_forces_only_path_equals_the_full_kernel_bit_for_bit(name, model_id, p, tire_grid):
    args = tire_grid()
    full = tire_evaluate(model_id, p, *args)
    xy = tire_evaluate_xy(model_id, p, *args)
    cols = list(XY_OUTPUTS)
    assert np.isfinite(full[:, cols]).all()
    np.testing.assert_array_equal(xy[:, cols], full[:, cols])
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
    out = tire_evaluate_xy(99, np.zeros(400), *(a[:3] for a in tire_grid(10)))
    assert np.isnan(out).all()


def test_forces_only_path_of_a_tir_read_from_disk(tire_grid):
    """The packed vector of the library file goes through the same path (pack_mf directly)."""
    p = pack_mf(read_tir(TIR))
    args = tire_grid(500)
    np.testing.assert_array_equal(tire_evaluate_xy(TIRE_MF, p, *args)[:, list(XY_OUTPUTS)],
                                  tire_evaluate(TIRE_MF, p, *args)[:, list(XY_OUTPUTS)])
