"""Invariants of the driver's practice (:mod:`vdlab.driver.practice`) over generated error profiles and
settings, and of the practising ISO 3888-2 driver on the mirrored track.

- a mirrored error (the car as far right of the path as it was left) gives the negated learned steering;
- the update is linear in the error and the table below the clip (δ − g e, then a linear filter);
- the learned steering never leaves ±limit, and no error leaves a zero table at zero;
- on a symmetric library car the right-hand track gives the left-hand track's run, mirrored.
"""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from property_settings import examples
from vdlab.driver.practice import practice_update
from vdlab.maneuvers.standard import run

S = np.arange(0.0, 120.0, 0.5)


def _profile(amplitudes, centres, widths):
    """A smooth lateral-deviation profile [m]: a sum of Gaussian bumps along s."""
    e = np.zeros(S.size)
    for a, c, w in zip(amplitudes, centres, widths):
        e += a * np.exp(-0.5 * ((S - c) / w) ** 2)
    return e


bumps = st.lists(st.tuples(st.floats(-0.8, 0.8), st.floats(0.0, 120.0), st.floats(1.0, 15.0)), min_size=1,
                 max_size=4)


@examples(40)
@given(bumps=bumps, lead=st.floats(2.0, 15.0), gain=st.floats(0.05, 3.0), smoothing=st.floats(0.3, 3.0))
def test_mirrored_error_gives_negated_learning_and_the_clip_holds(bumps, lead, gain, smoothing):
    e = _profile(*zip(*bumps))
    base = _profile([0.3], [60.0], [10.0]) * 0.1  # a learned table from before, mirrored with the error
    left = practice_update(S, base, S, e, lead, gain, smoothing, 3.0)
    right = practice_update(S, -base, S, -e, lead, gain, smoothing, 3.0)
    np.testing.assert_allclose(right, -left, rtol=0, atol=1e-12)  # the filter and the clip are odd
    assert np.all(np.abs(left) <= 3.0)
    tight = practice_update(S, base, S, 50 * e, lead, gain, smoothing, 0.2)
    assert np.all(np.abs(tight) <= 0.2 + 1e-15)
    zero = practice_update(S, np.zeros(S.size), S, np.zeros(S.size), lead, gain, smoothing, 3.0)
    assert np.all(zero == 0.0)


@examples(40)
@given(a=bumps, b=bumps, ka=st.floats(-2.0, 2.0), kb=st.floats(-2.0, 2.0), lead=st.floats(2.0, 15.0))
def test_the_update_is_linear_below_the_clip(a, b, ka, kb, lead):
    ea, eb = _profile(*zip(*a)), _profile(*zip(*b))
    zero = np.zeros(S.size)
    big = 1e9  # no clip
    both = practice_update(S, zero, S, ka * ea + kb * eb, lead, 0.7, 1.0, big)
    parts = ka * practice_update(S, zero, S, ea, lead, 0.7, 1.0, big) + kb * practice_update(S, zero, S, eb, lead,
                                                                                            0.7, 1.0, big)
    np.testing.assert_allclose(both, parts, rtol=0, atol=1e-9 * (1 + np.max(np.abs(parts))))


def test_the_right_hand_track_mirrors_the_left():
    """A symmetric car on the mirrored track: the same number of practice runs and the same gate margins,
    within the rounding that the left/right order of sums and the line's LP vertex leave (0.5 mm)."""
    m = {side: run("obstacle_avoidance", "compact_hatchback", speed="65 km/h", side=side).metrics
         for side in ("left", "right")}
    assert m["left"]["passed"] == m["right"]["passed"] == 1.0
    assert m["left"]["practice_runs"] == m["right"]["practice_runs"]
    for key in ("margin_lane_1", "margin_lane_3", "margin_lane_5"):
        assert m["right"][key] == pytest.approx(m["left"][key], abs=5e-4)
    assert m["right"]["peak_ay"] == pytest.approx(m["left"]["peak_ay"], rel=1e-3)
