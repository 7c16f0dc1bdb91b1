"""The monotone cubic (vdlab.monotone_cubic) is SciPy's PchipInterpolator to the last bit.

The engine's full-load curve is packed from its knots' values and slopes, and stored reference runs
(tests/data) compare the model to 0 ulp, so the two must agree exactly, not to a tolerance: values and slopes
at the knots and between them, below and above the table (extrapolation), over many generated tables with
plateaus, sign changes and uneven spacing.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import PchipInterpolator

import vdlab
from vdlab.monotone_cubic import MonotoneCubic, pchip_slopes
from vdlab.params.derived import full_load_curve

values = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False, allow_subnormal=False)


@st.composite
def tables(draw):
    n = draw(st.integers(2, 12))
    steps = draw(st.lists(st.floats(1e-3, 1e3, allow_nan=False), min_size=n - 1, max_size=n - 1))
    x = np.cumsum([draw(st.floats(-100.0, 100.0))] + steps)
    y = draw(st.lists(values | st.sampled_from([0.0, 100.0]), min_size=n, max_size=n))  # repeats: plateaus
    return x, np.array(y)


def _same(a, b):
    np.testing.assert_array_max_ulp(np.asarray(a), np.asarray(b), maxulp=0)


@settings(max_examples=300, deadline=None)
@given(tables(), st.lists(st.floats(0.0, 1.0), min_size=1, max_size=20))
def test_equals_scipy_to_the_last_bit(table, fractions):
    x, y = table
    ours, theirs = MonotoneCubic(x, y), PchipInterpolator(x, y)
    span = x[-1] - x[0]
    points = np.concatenate([x, x[0] + span * np.array(fractions), [x[0] - 0.1 * span, x[-1] + 0.1 * span]])
    _same(ours(points), theirs(points))
    _same(ours.derivative()(points), theirs.derivative()(points))
    _same(pchip_slopes(x, y)[:-1], theirs.derivative()(x[:-1]))  # a knot's own interval starts at its slope


def test_library_engines_pack_the_same_curve():
    for name in vdlab.list_vehicles():
        engine = vdlab.load_vehicle(name).data.engine
        if engine is None:
            continue
        w, t = np.asarray(engine.torque_curve_speed), np.asarray(engine.torque_curve_torque)
        ours, theirs = full_load_curve(engine), PchipInterpolator(w, t)
        fine = np.linspace(w[0], w[-1], 2001)
        _same(ours(fine), theirs(fine))
        _same(ours.derivative()(w), theirs.derivative()(w))


def test_a_plateau_is_not_overshot_and_a_scalar_gives_a_float():
    curve = MonotoneCubic([100.0, 200.0, 300.0, 400.0], [150.0, 250.0, 250.0, 200.0])
    fine = np.linspace(200.0, 300.0, 101)
    assert np.all(curve(fine) == 250.0)  # the flat stretch stays flat: both knot slopes are 0
    assert isinstance(curve(150.0), float) and 150.0 < curve(150.0) < 250.0


@pytest.mark.parametrize("x, y", [([1.0], [2.0]), ([1.0, 1.0], [2.0, 3.0]), ([2.0, 1.0], [0.0, 1.0]),
                                  ([1.0, 2.0], [1.0])])
def test_bad_tables_are_refused(x, y):
    with pytest.raises(ValueError, match="strictly increasing"):
        MonotoneCubic(x, y)
