"""Magic Formula 6.1 kernel: reference rows, a naive book re-implementation,
analytic invariants, robustness, MF 5.2 differences and SI conversion."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vdlab.errors import InputError
from vdlab.io.tir import TirFile, read_tir
from vdlab.model.tires.common import (
    OUT_FX, OUT_FY, OUT_KXK, OUT_KYA, OUT_MUX, OUT_MUY, OUT_MX, OUT_MY, OUT_MZ, OUT_MZR, OUT_RE,
    OUT_SIGMA_X, OUT_SIGMA_Y, OUT_TRAIL, TIRE_NOUT, TIRE_NPAR,
)
from vdlab.model.tires.mf61 import (
    MF_OUT_RL, MF_OUT_TWO_A, UNLOADED_RADIUS, mf_evaluate, mf_forces, mf_nominal, pack_mf,
)

ROOT = Path(__file__).resolve().parents[3]
TIR = ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"
CSV = ROOT / "tests/data/MagicFormula61_reference_pure_slip.csv"


@pytest.fixture(scope="module")
def tir():
    return read_tir(TIR)


def variant(tir: TirFile, **changes) -> TirFile:
    """A copy of ``tir`` with ``SECTION__KEY=value`` entries replaced or added."""
    sections = {name: dict(entries) for name, entries in tir.sections.items()}
    for spec, value in changes.items():
        section, key = spec.split("__")
        sections.setdefault(section, {})[key] = value
    return TirFile(path=tir.path, sections=sections)


def evaluate(p, fz, kappa, alpha, gamma, vx, pressure, mu=1.0, omega=None):
    """mf_evaluate with omega = Vx / R0 unless given (omega only enters the radii)."""
    if omega is None:
        omega = np.asarray(vx) / p[UNLOADED_RADIUS]  # a plausible spin
    return mf_evaluate(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu)


# ---------------------------------------------------------------- reference CSV
# MFeval.jl outputs for the sample file (tests/data, see src/vdlab/library/tires/README.md).
# Forces and stiffnesses: 1e-9 of the column's peak |value| (the generator's own tolerance);
# moments, trail and lengths: 1e-6 of the column's peak |value|, i.e. an absolute bound, which is
# what matters for columns that cross zero (Mz, t, Mzr).
COLUMNS = {
    "Fx": (OUT_FX, 1e-9), "Fy": (OUT_FY, 1e-9), "Kxk": (OUT_KXK, 1e-9), "Kya": (OUT_KYA, 1e-9),
    "mux": (OUT_MUX, 1e-9), "muy": (OUT_MUY, 1e-9),
    "Mx": (OUT_MX, 1e-6), "My": (OUT_MY, 1e-6), "Mz": (OUT_MZ, 1e-6), "t": (OUT_TRAIL, 1e-6),
    "Mzr": (OUT_MZR, 1e-6), "sigmax": (OUT_SIGMA_X, 1e-6), "sigmay": (OUT_SIGMA_Y, 1e-6),
    "Re": (OUT_RE, 1e-6), "two_a": (MF_OUT_TWO_A, 1e-6),
}


def test_reference_rows(tir):
    ref = pd.read_csv(CSV, comment="#")
    assert len(ref) == 82
    p = pack_mf(tir)
    out = mf_evaluate(p, ref.fz, ref.kappa, ref.alpha, ref.gamma, ref.vx, ref.omega, ref.pressure, 1.0)
    for name, (index, rel) in COLUMNS.items():
        expected = ref[name].to_numpy()
        bound = rel * np.abs(expected).max()
        worst = np.abs(out[:, index] - expected).max()
        assert worst <= bound, f"{name}: max error {worst:.3e} > {bound:.3e}"


def test_single_call_matches_vectorised(tir):
    p = pack_mf(tir)
    out = np.empty(TIRE_NOUT)
    mf_forces(p, 5000.0, 0.03, -0.05, 0.02, 20.0, 52.0, 2.4e5, 0.9, out)
    row = mf_evaluate(p, 5000.0, 0.03, -0.05, 0.02, 20.0, 52.0, 2.4e5, 0.9)
    assert p.shape == (TIRE_NPAR,) and row.shape == (1, TIRE_NOUT)
    np.testing.assert_array_equal(out, row[0])


# ------------------------------------------------------- naive book reference
def params(tir: TirFile) -> dict:
    """All numeric keys of the file in one dict, absent ones defaulted as the book does."""
    P = {k: v for name, sec in tir.sections.items() if name != "UNITS" for k, v in sec.items()}
    for k in ("LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LTR LRES LXAL LYKA LVYKA LS LKYC LKZC "
              "LVMX LMX LMY").split():
        P.setdefault(k, 1.0)
    P.setdefault("LMUV", 0.0)
    return P


def naive_mf61(P, fz, kappa, alpha, gamma, vx, pres, mu):
    """Pacejka (2012) 4.E1-4.E78 with the MF 6.1 pressure terms (Besselink 2010), no turn slip,
    written plainly with NumPy from the equations; independent of the kernel's code."""
    atan, cos, sin, tan, sqrt, sign = np.arctan, np.cos, np.sin, np.tan, np.sqrt, np.sign
    R0, Fz0, V0 = P["UNLOADED_RADIUS"], P["FNOMIN"], P["LONGVL"]
    Fz0p = P["LFZO"] * Fz0
    dfz = (fz - Fz0p) / Fz0p
    dpi = (pres - P["NOMPRES"]) / P["NOMPRES"]
    a_s = tan(alpha) * sign(vx)
    g_s = sin(gamma)
    Vs = sqrt((kappa * vx) ** 2 + (tan(alpha) * vx) ** 2)
    Vc = sqrt(vx**2 + (tan(alpha) * vx) ** 2)
    cos_ap = vx / (Vc + 1e-6)
    LMUX = P["LMUX"] * mu / (1 + P["LMUV"] * Vs / V0)
    LMUY = P["LMUY"] * mu / (1 + P["LMUV"] * Vs / V0)
    # longitudinal
    SHx = (P["PHX1"] + P["PHX2"] * dfz) * P["LHX"]
    kx = kappa + SHx
    Cx = P["PCX1"] * P["LCX"]
    mux = (P["PDX1"] + P["PDX2"] * dfz) * (1 + P["PPX3"] * dpi + P["PPX4"] * dpi**2) * (1 - P["PDX3"] * gamma**2) * LMUX
    Dx = mux * fz
    Ex = (P["PEX1"] + P["PEX2"] * dfz + P["PEX3"] * dfz**2) * (1 - P["PEX4"] * sign(kx)) * P["LEX"]
    Kxk = fz * (P["PKX1"] + P["PKX2"] * dfz) * np.exp(P["PKX3"] * dfz) * (1 + P["PPX1"] * dpi + P["PPX2"] * dpi**2) * P["LKX"]
    Bx = Kxk / (Cx * Dx + 1e-6)
    SVx = fz * (P["PVX1"] + P["PVX2"] * dfz) * P["LVX"] * LMUX
    Fx0 = Dx * sin(Cx * atan(Bx * kx - Ex * (Bx * kx - atan(Bx * kx)))) + SVx

    def fy_pure(gs):
        Kya = (P["PKY1"] * Fz0p * (1 + P["PPY1"] * dpi) * (1 - P["PKY3"] * abs(gs))
               * sin(P["PKY4"] * atan(fz / Fz0p / ((P["PKY2"] + P["PKY5"] * gs**2) * (1 + P["PPY2"] * dpi)))) * P["LKY"])
        SVyg = fz * (P["PVY3"] + P["PVY4"] * dfz) * gs * P["LKYC"] * LMUY
        Kyg0 = fz * (P["PKY6"] + P["PKY7"] * dfz) * (1 + P["PPY5"] * dpi) * P["LKYC"]
        SHy = (P["PHY1"] + P["PHY2"] * dfz) * P["LHY"] + (Kyg0 * gs - SVyg) / (Kya + 1e-6 * sign(Kya))
        SVy = fz * (P["PVY1"] + P["PVY2"] * dfz) * P["LVY"] * LMUY + SVyg
        ay = a_s + SHy
        Cy = P["PCY1"] * P["LCY"]
        muy = (P["PDY1"] + P["PDY2"] * dfz) * (1 + P["PPY3"] * dpi + P["PPY4"] * dpi**2) * (1 - P["PDY3"] * gs**2) * LMUY
        Dy = muy * fz
        Ey = (P["PEY1"] + P["PEY2"] * dfz) * (1 + P["PEY5"] * gs**2 - (P["PEY3"] + P["PEY4"] * gs) * sign(ay)) * P["LEY"]
        By = Kya / (Cy * Dy + 1e-6)
        Fy0 = Dy * sin(Cy * atan(By * ay - Ey * (By * ay - atan(By * ay)))) + SVy
        return dict(Fy0=Fy0, Kya=Kya, SHy=SHy, SVy=SVy, By=By, Cy=Cy, muy=muy)

    y = fy_pure(g_s)
    y0 = fy_pure(0.0 * g_s)
    # combined slip
    Bxa = (P["RBX1"] + P["RBX3"] * g_s**2) * cos(atan(P["RBX2"] * kappa)) * P["LXAL"]
    Exa = P["REX1"] + P["REX2"] * dfz
    G = lambda B, C, E, x: cos(C * atan(B * x - E * (B * x - atan(B * x))))  # noqa: E731
    Gxa = G(Bxa, P["RCX1"], Exa, a_s + P["RHX1"]) / G(Bxa, P["RCX1"], Exa, P["RHX1"])
    Fx = Gxa * Fx0
    DVyk = y["muy"] * fz * (P["RVY1"] + P["RVY2"] * dfz + P["RVY3"] * g_s) * cos(atan(P["RVY4"] * a_s))
    SVyk = DVyk * sin(P["RVY5"] * atan(P["RVY6"] * kappa)) * P["LVYKA"]
    SHyk = P["RHY1"] + P["RHY2"] * dfz
    Byk = (P["RBY1"] + P["RBY4"] * g_s**2) * cos(atan(P["RBY2"] * (a_s - P["RBY3"]))) * P["LYKA"]
    Eyk = P["REY1"] + P["REY2"] * dfz
    Gyk = G(Byk, P["RCY1"], Eyk, kappa + SHyk) / G(Byk, P["RCY1"], Eyk, SHyk)
    Fy = Gyk * y["Fy0"] + SVyk
    # aligning moment
    Kyap = y["Kya"] + 1e-6 * sign(y["Kya"])
    ar = a_s + y["SHy"] + y["SVy"] / Kyap
    at = a_s + P["QHZ1"] + P["QHZ2"] * dfz + (P["QHZ3"] + P["QHZ4"] * dfz) * g_s
    Bt = (P["QBZ1"] + P["QBZ2"] * dfz + P["QBZ3"] * dfz**2) * (1 + P["QBZ4"] * gamma + P["QBZ5"] * abs(gamma)) * P["LKY"] / LMUY
    Ct = P["QCZ1"]
    Dt = (P["QDZ1"] + P["QDZ2"] * dfz) * (1 - P["PPZ1"] * dpi) * (1 + P["QDZ3"] * gamma + P["QDZ4"] * gamma**2) * fz * R0 / Fz0p * P["LTR"]
    Et = (P["QEZ1"] + P["QEZ2"] * dfz + P["QEZ3"] * dfz**2) * (1 + (P["QEZ4"] + P["QEZ5"] * g_s) * 2 / np.pi * atan(Bt * Ct * at))
    Br = P["QBZ9"] * P["LKY"] / LMUY + P["QBZ10"] * y["By"] * y["Cy"]
    Dr = fz * R0 * ((P["QDZ6"] + P["QDZ7"] * dfz) * P["LRES"] + ((P["QDZ8"] + P["QDZ9"] * dfz) * (1 + P["PPZ2"] * dpi)
                    + (P["QDZ10"] + P["QDZ11"] * dfz) * abs(g_s)) * g_s * P["LKZC"]) * LMUY * sign(vx) * cos(a_s)
    k2 = (Kxk / Kyap) ** 2 * kappa**2
    ar_eq = atan(sqrt(tan(ar) ** 2 + k2)) * sign(ar)
    at_eq = atan(sqrt(tan(at) ** 2 + k2)) * sign(at)
    t = Dt * cos(Ct * atan(Bt * at_eq - Et * (Bt * at_eq - atan(Bt * at_eq)))) * cos_ap
    Mzr = Dr * cos(atan(Br * ar_eq))
    s = R0 * (P["SSZ1"] + P["SSZ2"] * Fy / Fz0 + (P["SSZ3"] + P["SSZ4"] * dfz) * gamma) * P["LS"]
    Mz = -t * Gyk * y0["Fy0"] + Mzr + s * Fx
    Mx = R0 * fz * P["LMX"] * (P["QSX1"] * P["LVMX"] - P["QSX2"] * gamma * (1 + P["PPMX1"] * dpi) + P["QSX3"] * Fy / Fz0
                               + P["QSX4"] * cos(P["QSX5"] * atan((P["QSX6"] * fz / Fz0) ** 2))
                               * sin(P["QSX7"] * gamma + P["QSX8"] * atan(P["QSX9"] * Fy / Fz0))
                               + P["QSX10"] * atan(P["QSX11"] * fz / Fz0) * gamma)
    Mx = Mx + R0 * P["LMX"] * (Fy * (P["QSX13"] + P["QSX14"] * abs(gamma)) - fz * P["QSX12"] * gamma * abs(gamma))
    My = (-R0 * Fz0 * P["LMY"] * (P["QSY1"] + P["QSY2"] * Fx / Fz0 + P["QSY3"] * abs(vx / V0) + P["QSY4"] * (vx / V0) ** 4
                                  + (P["QSY5"] + P["QSY6"] * fz / Fz0) * gamma**2)
          * (fz / Fz0) ** P["QSY7"] * (pres / P["NOMPRES"]) ** P["QSY8"])
    return dict(Fx=Fx, Fy=Fy, Mz=Mz, Mx=Mx, My=My, t=t, Mzr=Mzr, Fx0=Fx0, Fy0=y["Fy0"], Gxa=Gxa, Gyk=Gyk,
                SHy=y["SHy"], SVy=y["SVy"], Kxk=Kxk, Kya=y["Kya"], mux=mux, muy=y["muy"])


def operating_grid(P):
    """fz 0.5..1.5 FNOMIN, pressure 0.8..1.2 NOMPRES, gamma -0.1..0.1, three speeds, combined slip, two roads."""
    axes = np.meshgrid(P["FNOMIN"] * np.array([0.5, 1.0, 1.5]), [-0.3, -0.05, 0.0, 0.08, 0.4],
                       [-0.25, -0.04, 0.0, 0.06, 0.3], [-0.1, 0.0, 0.1], [5.0, 16.6, 30.0],
                       P["NOMPRES"] * np.array([0.8, 1.0, 1.2]), [1.0, 0.6], indexing="ij")
    return [a.ravel() for a in axes]


SCALED = dict(SCALING_COEFFICIENTS__LFZO=1.1, SCALING_COEFFICIENTS__LCX=0.95, SCALING_COEFFICIENTS__LMUX=0.9,
              SCALING_COEFFICIENTS__LEX=0.8, SCALING_COEFFICIENTS__LKX=1.2, SCALING_COEFFICIENTS__LHX=1.3,
              SCALING_COEFFICIENTS__LVX=0.7, SCALING_COEFFICIENTS__LCY=1.05, SCALING_COEFFICIENTS__LMUY=0.85,
              SCALING_COEFFICIENTS__LEY=0.9, SCALING_COEFFICIENTS__LKY=1.15, SCALING_COEFFICIENTS__LHY=0.6,
              SCALING_COEFFICIENTS__LVY=1.4, SCALING_COEFFICIENTS__LTR=0.8, SCALING_COEFFICIENTS__LRES=1.3,
              SCALING_COEFFICIENTS__LXAL=0.9, SCALING_COEFFICIENTS__LYKA=1.1, SCALING_COEFFICIENTS__LVYKA=0.5,
              SCALING_COEFFICIENTS__LS=1.0, SCALING_COEFFICIENTS__LKYC=1.25, SCALING_COEFFICIENTS__LKZC=0.75,
              SCALING_COEFFICIENTS__LVMX=1.5, SCALING_COEFFICIENTS__LMX=0.9, SCALING_COEFFICIENTS__LMY=1.1,
              SCALING_COEFFICIENTS__LMUV=0.2, ALIGNING_COEFFICIENTS__SSZ1=0.02, ALIGNING_COEFFICIENTS__SSZ2=0.01,
              ALIGNING_COEFFICIENTS__SSZ3=0.1, ALIGNING_COEFFICIENTS__SSZ4=-0.05, ROLLING_COEFFICIENTS__QSY2=0.01,
              ROLLING_COEFFICIENTS__QSY5=0.05, ROLLING_COEFFICIENTS__QSY6=0.02,
              OVERTURNING_COEFFICIENTS__QSX12=0.1, OVERTURNING_COEFFICIENTS__QSX13=0.02,
              OVERTURNING_COEFFICIENTS__QSX14=0.03)


@pytest.mark.parametrize("changes", [{}, SCALED], ids=["file", "scaled"])
def test_combined_slip_matches_naive_reference(tir, changes):
    t2 = variant(tir, **changes)
    P = params(t2)
    fz, kappa, alpha, gamma, vx, pres, mu = operating_grid(P)
    got = evaluate(pack_mf(t2), fz, kappa, alpha, gamma, vx, pres, mu)
    want = naive_mf61(P, fz, kappa, alpha, gamma, vx, pres, mu)
    # both are the same formulas in float64 written differently (cos(atan x) vs 1/sqrt(1+x^2),
    # other operation order): agreement to 1e-9 of the column peak leaves a wide margin over rounding
    for name, index in (("Fx", OUT_FX), ("Fy", OUT_FY), ("Mz", OUT_MZ), ("Mx", OUT_MX), ("My", OUT_MY),
                        ("t", OUT_TRAIL), ("Mzr", OUT_MZR), ("Kxk", OUT_KXK), ("Kya", OUT_KYA),
                        ("mux", OUT_MUX), ("muy", OUT_MUY)):
        bound = 1e-9 * np.abs(want[name]).max()
        assert np.abs(got[:, index] - want[name]).max() <= bound, name
    if P["LMUV"] != 0.0:
        return  # with speed-dependent friction (4.E7) Fx0 itself changes with alpha through Vs
    # weighting functions: Fx(kappa, alpha) = Gxa Fx(kappa, 0) and Gxa(alpha = 0) = 1; likewise Gyk
    pure_x = evaluate(pack_mf(t2), fz, kappa, 0.0, gamma, vx, pres, mu)[:, OUT_FX]
    np.testing.assert_allclose(got[:, OUT_FX], want["Gxa"] * pure_x, rtol=1e-9, atol=1e-9 * np.abs(pure_x).max())
    np.testing.assert_allclose(pure_x, want["Fx0"], rtol=1e-9, atol=1e-9 * np.abs(pure_x).max())
    pure_y = evaluate(pack_mf(t2), fz, 0.0, alpha, gamma, vx, pres, mu)[:, OUT_FY]
    np.testing.assert_allclose(pure_y, want["Fy0"], rtol=1e-9, atol=1e-9 * np.abs(pure_y).max())


# ---------------------------------------------------------------- invariants
def shift_free(tir):
    """The sample tyre with the horizontal and vertical shifts of Fx0 and Fy0 removed."""
    return variant(tir, LONGITUDINAL_COEFFICIENTS__PHX1=0.0, LONGITUDINAL_COEFFICIENTS__PHX2=0.0,
                   LONGITUDINAL_COEFFICIENTS__PVX1=0.0, LONGITUDINAL_COEFFICIENTS__PVX2=0.0,
                   LATERAL_COEFFICIENTS__PHY1=0.0, LATERAL_COEFFICIENTS__PHY2=0.0,
                   LATERAL_COEFFICIENTS__PVY1=0.0, LATERAL_COEFFICIENTS__PVY2=0.0)


def test_slip_stiffnesses_are_the_slopes_at_zero_slip(tir):
    p = pack_mf(shift_free(tir))
    fz = np.array([3376.0, 6752.0, 10128.0])
    pres = np.array([2.1e5, 2.6e5, 3.1e5])
    h = 1e-5
    # central difference: truncation ~ K (B h)^2 ~ 1e-7 K for B ~ 30; rounding ~ 1e-16 |F| / h ~ 1e-8 N
    ky = evaluate(p, fz, 0.0, np.array([[h], [-h]]), 0.0, 16.6, pres)
    fy = ky[:, OUT_FY].reshape(2, 3)
    np.testing.assert_allclose((fy[0] - fy[1]) / (2 * h), ky[:3, OUT_KYA], rtol=1e-6)
    kx = evaluate(p, fz, np.array([[h], [-h]]), 0.0, 0.03, 16.6, pres)
    fx = kx[:, OUT_FX].reshape(2, 3)
    np.testing.assert_allclose((fx[0] - fx[1]) / (2 * h), kx[:3, OUT_KXK], rtol=1e-6)


def test_peak_forces_are_mu_times_load(tir):
    p = pack_mf(shift_free(tir))
    kappa = np.linspace(0.0, 0.4, 40001)
    alpha = np.linspace(-0.4, 0.0, 40001)
    for fz, pres, gamma in ((3376.0, 2.1e5, 0.0), (6752.0, 2.6e5, 0.05), (10128.0, 3.1e5, -0.08)):
        out = evaluate(p, fz, kappa, 0.0, gamma, 16.6, pres)
        # pure slip with no vertical shift: max Fx0 = Dx = mux Fz (4.E12); grid step 1e-5 in kappa
        # misses the flat top by ~ Dx (B dk)^2 / 2 < 1e-7 Dx
        np.testing.assert_allclose(out[:, OUT_FX].max(), out[0, OUT_MUX] * fz, rtol=1e-6)
        if gamma == 0.0:  # camber adds the vertical shift SVyg
            out = evaluate(p, fz, 0.0, alpha, gamma, 16.6, pres)
            np.testing.assert_allclose(out[:, OUT_FY].max(), out[0, OUT_MUY] * fz, rtol=1e-6)


def test_friction_scaling_halves_the_peak(tir):
    alpha = np.linspace(-0.5, 0.5, 50001)
    kappa = np.linspace(-0.5, 0.5, 50001)
    base = pack_mf(tir)
    half = pack_mf(variant(tir, SCALING_COEFFICIENTS__LMUY=0.5, SCALING_COEFFICIENTS__LMUX=0.5))
    peak = lambda p, mu, col, **kw: np.abs(evaluate(p, 6752.0, vx=16.6, pressure=2.6e5, mu=mu, gamma=0.02, **kw)[:, col]).max()  # noqa: E731
    # Dy and SVy are both proportional to LMUY* (4.E22, 4.E29); By ~ 1/LMUY only moves the peak.
    # Peak located on a 2e-5 rad grid: relative error < (By dalpha)^2 ~ 1e-6
    fy1 = peak(base, 1.0, OUT_FY, kappa=0.0, alpha=alpha)
    np.testing.assert_allclose(peak(half, 1.0, OUT_FY, kappa=0.0, alpha=alpha), 0.5 * fy1, rtol=2e-6)
    np.testing.assert_allclose(peak(base, 0.5, OUT_FY, kappa=0.0, alpha=alpha), 0.5 * fy1, rtol=2e-6)
    fx1 = peak(base, 1.0, OUT_FX, kappa=kappa, alpha=0.0)
    np.testing.assert_allclose(peak(half, 1.0, OUT_FX, kappa=kappa, alpha=0.0), 0.5 * fx1, rtol=2e-6)
    np.testing.assert_allclose(peak(base, 0.5, OUT_FX, kappa=kappa, alpha=0.0), 0.5 * fx1, rtol=2e-6)


def test_camber_shifts_the_lateral_curve(tir):
    t2 = shift_free(tir)
    P, p = params(t2), pack_mf(t2)
    fz, gamma, pres = 6752.0 * np.array([0.6, 1.0, 1.4]), np.array([0.01, -0.05, 0.1]), 2.6e5
    ref = naive_mf61(P, fz, 0.0, 0.0, gamma, 16.6, pres, 1.0)
    # at alpha* = -SHy the Magic Formula sine vanishes and Fy = SVy (4.E19, 4.E20)
    out = evaluate(p, fz, 0.0, np.arctan(-ref["SHy"]), gamma, 16.6, pres)
    np.testing.assert_allclose(out[:, OUT_FY], ref["SVy"], rtol=1e-9)
    # linear range: Fy(alpha = 0) ~ Kya SHy + SVy = Kyg0 gamma* (4.E27 with no PHY terms), camber stiffness
    # (4.E30); the Magic Formula's cubic term makes it ~ (By SHy)^2 ~ 2 % off for gamma = 0.1
    out = evaluate(p, fz, 0.0, 0.0, gamma, 16.6, pres)
    kyg0 = fz * (P["PKY6"] + P["PKY7"] * (fz - 6752.0) / 6752.0)
    np.testing.assert_allclose(out[:, OUT_FY], kyg0 * np.sin(gamma), rtol=0.03)


def test_zero_load_and_no_nan_anywhere(tir):
    p = pack_mf(tir)
    axes = np.meshgrid([0.0, -100.0, 1e-3, 6752.0, 20000.0], [-1.0, -0.2, 0.0, 0.3, 1.0],
                       [-math.pi / 2, -0.3, 0.0, 0.2, math.pi / 2], [-0.1, 0.0, 0.1], [-10.0, 0.0, 0.5, 30.0],
                       [0.0, 1.5e5, 2.6e5, 4e5], [0.0, 0.3, 1.0], indexing="ij")
    fz, kappa, alpha, gamma, vx, pres, mu = (a.ravel() for a in axes)
    out = evaluate(p, fz, kappa, alpha, gamma, vx, pres, mu, omega=vx / 0.39)
    assert np.isfinite(out).all()
    unloaded = fz <= 0.0
    assert (out[unloaded][:, [OUT_FX, OUT_FY, OUT_MZ, OUT_MX, OUT_MY]] == 0.0).all()
    assert (out[~unloaded][:, OUT_RE] > 0.0).all() and (out[:, MF_OUT_RL] >= 0.0).all()


def test_pressure_and_loaded_radius(tir):
    p = pack_mf(tir)
    P = params(tir)
    # free rolling, no forces, omega = 0, nominal pressure: rho from A3.3 must give back Fz
    fz = np.array([2000.0, 6752.0, 12000.0])
    rho = P["UNLOADED_RADIUS"] * P["Q_RE0"] - evaluate(p, fz, 0.0, 0.0, 0.0, 0.0, 2.6e5, omega=0.0)[:, MF_OUT_RL]
    x = rho / P["UNLOADED_RADIUS"]
    q_fz1 = math.sqrt((P["VERTICAL_STIFFNESS"] * P["UNLOADED_RADIUS"] / P["FNOMIN"]) ** 2 - 4 * P["Q_FZ2"])
    # at vx = 0 the fit still has Fx = SVx etc.; the Fx, Fy terms of A3.3 are O(1e-4) here
    np.testing.assert_allclose((q_fz1 * x + P["Q_FZ2"] * x**2) * P["FNOMIN"], fz, rtol=1e-3)
    # higher pressure stiffens: Kxk grows by (1 + PPX1 dpi + PPX2 dpi^2) (4.E15)
    out = evaluate(p, 6752.0, 0.0, 0.0, 0.0, 16.6, np.array([2.6e5, 3.12e5]))
    dpi = 0.2
    np.testing.assert_allclose(out[1, OUT_KXK] / out[0, OUT_KXK], 1 + P["PPX1"] * dpi + P["PPX2"] * dpi**2, rtol=1e-12)


# ---------------------------------------------------------------- MF 5.2 path
def test_mf52_variant(tir):
    t52 = variant(tir, MODEL__FITTYP=52.0, LONGITUDINAL_COEFFICIENTS__PTX1=2.3, LONGITUDINAL_COEFFICIENTS__PTX2=1.0,
                  LONGITUDINAL_COEFFICIENTS__PTX3=0.3, LATERAL_COEFFICIENTS__PTY1=2.1, LATERAL_COEFFICIENTS__PTY2=1.9,
                  LATERAL_COEFFICIENTS__PHY3=0.02)
    p = pack_mf(t52)
    R0 = 0.3943
    out = evaluate(p, 6752.0, 0.0, 0.0, 0.0, 16.6, np.array([2.0e5, 2.6e5, 3.5e5]))
    assert np.ptp(out[:, :OUT_RE], axis=0).max() == 0.0  # no pressure terms in MF 5.2
    # nominal load (dfz = 0): sigma_x = PTX1 R0, sigma_y = PTY1 sin(2 atan(1/PTY2)) R0 (MF 5.2 relaxation lengths)
    np.testing.assert_allclose(out[0, OUT_SIGMA_X], 2.3 * R0, rtol=1e-12)
    np.testing.assert_allclose(out[0, OUT_SIGMA_Y], 2.1 * math.sin(2 * math.atan(1 / 1.9)) * R0, rtol=1e-12)
    # My = -R0 Fz (QSY1 + QSY3 Vx/V0 + QSY4 (Vx/V0)^4) at Vx = LONGVL, QSY2 = 0
    np.testing.assert_allclose(out[0, OUT_MY], -R0 * 6752.0 * (0.01 + 0.0004 + 4e-5), rtol=1e-12)


# ---------------------------------------------------------------- packing
def test_units_are_converted_to_si(tir):
    mm_kn = variant(tir, UNITS__LENGTH="mm", UNITS__FORCE="kN", DIMENSION__UNLOADED_RADIUS=394.3,
                    DIMENSION__WIDTH=255.0, DIMENSION__RIM_RADIUS=254.0, VERTICAL__FNOMIN=6.752,
                    VERTICAL__BOTTOM_OFFST=10.0, VERTICAL__VERTICAL_STIFFNESS=0.3149312969,
                    STRUCTURAL__LONGITUDINAL_STIFFNESS=0.3912198116, STRUCTURAL__LATERAL_STIFFNESS=0.189871776,
                    MODEL__LONGVL=16600.0, MODEL__VXLOW=1000.0, OPERATING_CONDITIONS__NOMPRES=2.6e-4,
                    OPERATING_CONDITIONS__INFLPRES=2.6e-4)
    np.testing.assert_allclose(pack_mf(mm_kn), pack_mf(tir), rtol=1e-12)
    nominal = mf_nominal(tir)
    assert nominal == pytest.approx(dict(UNLOADED_RADIUS=0.3943, FNOMIN=6752.0, VERTICAL_STIFFNESS=314931.2969,
                                         NOMPRES=2.6e5, INFLPRES=2.6e5, LONGVL=16.6, WIDTH=0.255, RIM_RADIUS=0.254,
                                         MASS=17.451, IYY=0.7), rel=1e-15)


def test_pack_errors_name_section_key_and_value(tir):
    sections = {name: dict(entries) for name, entries in tir.sections.items()}
    del sections["LATERAL_COEFFICIENTS"]["PCY1"]
    with pytest.raises(InputError, match=r"\[LATERAL_COEFFICIENTS\] PCY1: is missing"):
        pack_mf(TirFile(path="x.tir", sections=sections))
    with pytest.raises(InputError, match=r"FITTYP.*unsupported.*63.*62 \(MF 6\.2\)"):
        pack_mf(variant(tir, MODEL__FITTYP=63.0))
    with pytest.raises(InputError, match=r"\[UNITS\] LENGTH.*unknown unit.*furlong"):
        pack_mf(variant(tir, UNITS__LENGTH="furlong"))
    with pytest.raises(InputError, match=r"FNOMIN.*must be positive"):
        pack_mf(variant(tir, VERTICAL__FNOMIN=0.0))
    with pytest.raises(InputError, match=r"\[LATERAL_COEFFICIENTS\] PDY1.*expected a number"):
        pack_mf(variant(tir, LATERAL_COEFFICIENTS__PDY1="high"))


# ---------------------------------------------------------------- MF 6.2 files
def mf62_text(vertical: dict[str, float]) -> str:
    """The sample file rewritten as an MF 6.2 property file: FITTYP 62 and the MF 6.2 vertical-model keys
    ``vertical`` (the sample, an OptimumTire export, already has the ASPECT_RATIO, Q_RB*, ELLIPS_* and turn-slip
    keys that MF 6.2 files carry and the kernel does not read)."""
    text = TIR.read_text()
    rows = "".join(f"{key:<25}=    {value!r}\n" for key, value in vertical.items())
    for old, new in [
        ("FITTYP                   =    61", "FITTYP                   =    62"),
        ("Q_FCY                    =    0.26033", rows + "Q_FCY                    =    0.26033"),
    ]:
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def _grid(p):
    """Outputs over combined slip, camber, load, pressure and both directions of travel."""
    k, a, g, fz, vx, pr = (x.ravel() for x in np.meshgrid(
        [-0.2, 0.0, 0.05], [-0.1, 0.0, 0.08], [0.0, 0.05], [0.0, 3000.0, 9000.0], [-5.0, 0.5, 20.0], [2.2e5, 2.9e5]))
    return evaluate(p, fz, k, a, g, vx, pr)


def test_mf62_file_packs_and_evaluates_as_mf61(tmp_path, recwarn):
    mf62 = tmp_path / "mf62.tir"
    mf62.write_text(mf62_text({"Q_FCY2": 0.0, "Q_FYS1": 0.0, "Q_FYS2": 0.0, "Q_CAM1": 0.0, "Q_CAM3": 0.0}))
    tir62 = read_tir(mf62)
    assert tir62.get("MODEL", "FITTYP") == 62.0 and tir62.get("VERTICAL", "Q_CAM3") == 0.0
    p61, p62 = pack_mf(read_tir(TIR)), pack_mf(tir62)
    assert not [w for w in recwarn if issubclass(w.category, UserWarning)]  # 6.2 keys at their 6.1 values: silent
    assert np.array_equal(p62, p61)  # same coefficients, FITTYP packed as 61: the same kernel path
    out61, out62 = _grid(p61), _grid(p62)
    assert np.isfinite(out62).all() and np.abs(out62[:, OUT_FY]).max() > 1000.0
    assert np.array_equal(out62, out61)  # bit for bit


def test_mf62_vertical_keys_warn_once_and_leave_forces_alone(tmp_path):
    mf62 = tmp_path / "mf62.tir"
    mf62.write_text(mf62_text({"Q_FCY2": 0.5, "Q_FYS1": 0.0, "Q_CAM1": 0.9, "Q_CAM2": 0.0, "Q_CAM3": 0.6}))
    with pytest.warns(UserWarning) as caught:
        p62 = pack_mf(read_tir(mf62))
    assert len(caught) == 1
    message = str(caught[0].message)
    assert "mf62.tir" in message and "Q_FCY2 = 0.5, Q_CAM1 = 0.9, Q_CAM3 = 0.6 are not used" in message
    assert "Q_FYS1" not in message and "Q_CAM2" not in message  # at 0 MF 6.2 agrees with MF 6.1
    assert np.array_equal(_grid(p62), _grid(pack_mf(read_tir(TIR))))


def test_mf62_vertical_key_that_is_not_a_number(tmp_path):
    mf62 = tmp_path / "mf62.tir"
    mf62.write_text(mf62_text({"Q_CAM1": 0.9}).replace("Q_CAM1                   =    0.9", "Q_CAM1 = 'stiff'"))
    with pytest.raises(InputError, match=r"\[VERTICAL\] Q_CAM1.*'stiff', expected a number"):
        pack_mf(read_tir(mf62))
