"""The planned line through gates (vdlab.driver.corridor) against the bang-bang bound and the ISO 3888-2 gate check."""

import numpy as np
import pytest

from vdlab.driver.corridor import least_curvature_line, widest_line
from vdlab.errors import InputError
from vdlab.maneuvers.iso3888 import gate_check, iso3888_2

TINY = 1e-3  # m: a point-sized body (axle distances and width)


def test_least_peak_curvature_of_an_offset_is_the_bang_bang_bound():
    """From y = y' = 0 at x = 0 to a narrow gate at y = D from x = X on: the least max |y''| is that of
    two parabolic halves, y'' = +k then -k, D = k X²/4, so k = 4 D / X² (the ramp ℓ_r = 0.25 m softens the
    switch: the bound grows by about ℓ_r/X; tolerance 3 % for that and the 0.05 m sampling)."""
    D, X = 2.0, 20.0
    gates = [(X, X + 20.0, D - 0.0005, D + 0.0005)]
    x, y, k = least_curvature_line(gates, TINY, TINY, TINY, 0.0, 0.25, -5.0, X + 30.0, spacing=0.05, free_from=0.0)
    assert k == pytest.approx(4 * D / X ** 2, rel=0.03)
    assert k >= 4 * D / X ** 2 * (1 - 1e-6)  # no line can turn harder than the bound allows
    assert np.interp(X + 5.0, x, y) == pytest.approx(D, abs=0.0006)
    assert np.all(np.abs(y[x <= 0.0]) < 1e-9)  # straight before free_from


def test_iso3888_2_line_passes_the_standard_gate_check():
    w, lf, lr = 1.789, 1.028, 1.608
    track = iso3888_2(w)
    gates = [(g.x_start, g.x_end, g.y_right, g.y_left) for g in track.gates]
    x, y, k = least_curvature_line(gates, lf, lr, w, 0.05, 4.0, -60.0, 100.0)
    yaw = np.arctan(np.gradient(y, x))  # the body along the line (no sideslip)
    res = gate_check(track, x, y, yaw, w, lf, lr)
    assert res["all_passed"]
    # the LP's small-angle corners are conservative; it assigns a corner to a gate by x + a, where the
    # check uses x + a cos ψ ∓ (w/2) sin ψ: a corner up to (w/2) sin ψ beyond the LP's range, on a line of
    # slope tan ψ, may lose (w/2) sin ψ tan ψ of the planned 0.05 m
    psi = float(np.max(np.abs(yaw)))
    assert min(res[g.name]["margin"] for g in track.gates) > 0.05 - 0.5 * w * np.sin(psi) * np.tan(psi)
    # more curvature buys more margin; lane 1's own width bounds its margin: (b1 - w)/2 = (0.1 w + 0.25)/2,
    # lane 3's: (b3 - w)/2 = 0.5 m
    _, _, m1 = widest_line(gates, lf, lr, w, 1.2 * k, 4.0, -60.0, 100.0)
    _, _, m2 = widest_line(gates, lf, lr, w, 3.0 * k, 4.0, -60.0, 100.0)
    assert np.all(m1 >= 0.0) and m2.sum() > m1.sum()
    assert m2[0] <= (0.1 * w + 0.25) / 2 + 1e-9 and m2[1] <= 0.5 + 1e-9


def test_bad_line_options_name_the_field():
    with pytest.raises(InputError, match="margin"):
        least_curvature_line([(0.0, 10.0, -1.0, 1.0)], 1.0, 1.5, 1.8, -0.1, 4.0, -10.0, 20.0)
    with pytest.raises(InputError, match="curvature_ramp"):
        least_curvature_line([(0.0, 10.0, -1.0, 1.0)], 1.0, 1.5, 1.8, 0.0, 0.0, -10.0, 20.0)
    with pytest.raises(InputError, match="gates"):  # a 1.8 m body in a 1 m lane
        least_curvature_line([(0.0, 10.0, -0.5, 0.5)], 1.0, 1.5, 1.8, 0.0, 4.0, -10.0, 20.0)
