"""Magic Formula 6.1 (and 5.2) steady-state tyre model from a ``.tir`` file.

Equations: Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012), §4.3.2 and
Appendix 3, eqs. 4.E1–4.E78, with the MF 6.1 inflation-pressure terms and the
updated Mx, My, Mz and geometry formulas of Besselink, Schmeitz & Pacejka,
"An improved Magic Formula/Swift tyre model that can handle inflation pressure
changes", *Vehicle System Dynamics* 48 (2010) suppl. 1 (cited "A.." below for
that paper's appendix). Axes and signs are ISO-W (TYDEX W): a positive slip
angle gives a negative Fy with the usual (negative) PKY1.

Choices, which match the MF 6.1 evaluator MFeval in its mode 221:

- no turn slip (all zeta factors = 1, phi = 0); no clipping of inputs to the
  file's ranges (the caller keeps the inputs valid); the curvature factors E
  are kept <= 1 as the book requires;
- low speed: below VXLOW the shifts SHx, SVx, SHy, SVy, SVyk, the trail and
  the residual moment are multiplied by MFeval's reductionSmooth
  1 - (1 + cos(pi |Vx| / VXLOW)) / 2, so a tire at rest makes no residual
  (ply-steer, conicity, camber) force; the slips themselves are not reduced
  (the vehicle's transient tire carries the forces at standstill);
- reverse (Vx < 0): with vdlab's kappa = -Vsx/|Vx|, the curves are evaluated
  at kappa* = kappa sgn(Vx) and alpha* = tan(alpha) sgn(Vx) (braking slip
  negative in both directions) and Fx0, Fy0 mirrored back with sgn(Vx), as
  MFeval does with its signed kappa; so Fx Vsx <= 0 and Fy Vsy <= 0 beyond the
  residual forces, forwards and backwards;
- alpha* = tan(alpha) sgn(Vx), gamma* = sin(gamma) (4.E3, 4.E4), except that
  mux uses the plain gamma**2 and Bt, Dt, Mx, My use the plain gamma (A58,
  A60, A47, A48);
- cos(alpha') = Vx / (Vc + eps_V) (4.E6); eps_x = eps_y = eps_K = eps_V = 1e-6;
- friction digressiveness A_mu = 1 (4.E8), so lambda'_mu = lambda*_mu;
- ``mu_road`` multiplies LMUX and LMUY; a ``pressure`` <= 0 means INFLPRES;
- ``omega`` is an input (MFeval's reference rows use omega = (1 + kappa) Vx / Re,
  iterated on Re); it enters Re, the loaded radius and nothing else;
- Fz <= 0 gives zero forces and moments (Re is then the free radius);
- My changes sign with Vx and is zero at Vx = 0 (MFeval's extra smoothing
  of My near a locked wheel is left out).

MF 5.2 (FITTYP 5, 6, 21, 50..59), differences implemented: no pressure terms
(dpi = 0); SHy = (PHY1 + PHY2 dfz) LHY + PHY3 gamma* LKYC; Mz = -t (Fy - SVyk)
+ Mzr + s Fx; My = -R0 Fz LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/V0| +
QSY4 (Vx/V0)^4); relaxation lengths from PTX*/PTY*; contact length from
Q_A1, Q_A2 (derived from the vertical stiffness when both are absent);
PKY4 defaults to 2. Mx uses the same formula with the 6.1-only terms absent.

MF 6.2 (FITTYP 62) files are read as MF 6.1: MF 6.2 keeps MF 6.1's force and
moment equations and coefficients and changes the vertical model (the load as
a function of deflection, hence the loaded radius), adding Q_FCY2 (deflection
weight of the lateral-force term), Q_FYS1..3 (asymmetric shift for camber and
lateral force) and Q_CAM1..3 (camber deflection, with [DIMENSION]
ASPECT_RATIO), see the MF-Tyre 6.2 equation manual; MFeval likewise branches
on FITTYP 62 only for the deflection, loaded radius and vertical stiffness
(its calculateRhoRl62), not for forces, moments, contact patch, relaxation
lengths or Re. Here Fz is an input and the loaded radius comes from the MF 6.1
equation A3.3, which is the MF 6.2 one with those keys at 0: a file that gives
any of them another value packs with one warning naming them (only the
``MF_OUT_RL`` output would differ). Keys the kernel never reads (turn slip,
contact width Q_RB*, enveloping ELLIPS_*) are ignored as in MF 6.1 files.

Outputs beyond the common contract: ``MF_OUT_TWO_A`` (contact length 2a [m])
and ``MF_OUT_RL`` (loaded radius [m]).

There is one compiled copy of the Magic Formula: the lane kernel
``mf_forces_lanes_xy`` evaluates four tires at once from a lane block
(``common.LANES``) and writes what the vehicle loop reads (Fx, Fy, Mz, Mx,
mux, muy, Re) with the slip stiffnesses, trail and residual moment;
``mf_forces_lanes`` adds ``_mf_extras`` (My, relaxation lengths, contact
length, loaded radius) lane by lane, and the one-point ``mf_forces`` and the
array ``mf_evaluate_into`` go through it. (Numba re-optimizes every compiled
caller together with what it calls, so each further copy of this large kernel
costs its full compile time again.) The forces part ``_mf_forces`` is written
for the loop vectorizer: no branches (both the MF 6.1 and 5.2 terms and the
camber-free Fy0 are computed and selected; an unloaded tire is evaluated at
FNOMIN and its outputs zeroed), no coefficient read inside a select, no
``x ** 2``, and the elementary functions of :mod:`vdlab.model.tires.elementary`
(inlined arithmetic instead of C-library calls). ``_mf_extras`` (My, relaxation
lengths, geometry) stays scalar.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from vdlab.errors import InputError, Problem
from vdlab.io.tir import TirFile
from vdlab.jit import jit
from vdlab.model.tires import elementary as em
from vdlab.model.tires.common import (
    LANE_ALPHA, LANE_FZ, LANE_GAMMA, LANE_KAPPA, LANE_MU, LANE_OMEGA, LANE_OUT, LANE_PRESSURE, LANE_SIZE,
    LANE_VX, LANES, OUT_FX, OUT_FY, OUT_KXK, OUT_KYA, OUT_MUX, OUT_MUY, OUT_MX, OUT_MY, OUT_MZ, OUT_MZR, OUT_RE,
    OUT_SIGMA_X, OUT_SIGMA_Y, OUT_TRAIL, TIRE_NOUT, TIRE_NPAR, coefficients, lane_output, load_lane, set_lane_inputs,
)

__all__ = ["pack_mf", "mf_forces", "mf_forces_lanes", "mf_forces_lanes_xy", "mf_evaluate_into",
           "mf_evaluate", "mf_nominal", "MF_OUT_TWO_A", "MF_OUT_RL"]

MF_OUT_TWO_A = 14  # contact patch length 2a [m] (A3.9 / Besselink eq. 9)
MF_OUT_RL = 15  # loaded radius [m] (A3.3)

# ---------------------------------------------------------------- layout of p
# One index per .tir key, grouped by the section where the key is expected.
_LAYOUT = (
    ("MODEL", "FITTYP LONGVL VXLOW"),
    ("DIMENSION", "UNLOADED_RADIUS WIDTH RIM_RADIUS"),
    ("OPERATING_CONDITIONS", "NOMPRES INFLPRES"),
    ("VERTICAL", "FNOMIN VERTICAL_STIFFNESS BREFF DREFF FREFF Q_RE0 Q_V1 Q_V2 Q_FZ2 Q_FCX Q_FCY PFZ1 BOTTOM_OFFST"),
    ("STRUCTURAL", "LONGITUDINAL_STIFFNESS LATERAL_STIFFNESS PCFX1 PCFX2 PCFX3 PCFY1 PCFY2 PCFY3"),
    ("CONTACT_PATCH", "Q_RA1 Q_RA2 Q_A1 Q_A2"),
    ("SCALING_COEFFICIENTS", "LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LTR LRES LXAL LYKA LVYKA LS "
     "LKYC LKZC LVMX LMX LMY LMUV LSGKP LSGAL"),
    ("LONGITUDINAL_COEFFICIENTS", "PCX1 PDX1 PDX2 PDX3 PEX1 PEX2 PEX3 PEX4 PKX1 PKX2 PKX3 PHX1 PHX2 PVX1 PVX2 "
     "PPX1 PPX2 PPX3 PPX4 RBX1 RBX2 RBX3 RCX1 REX1 REX2 RHX1 PTX1 PTX2 PTX3"),
    ("OVERTURNING_COEFFICIENTS", "QSX1 QSX2 QSX3 QSX4 QSX5 QSX6 QSX7 QSX8 QSX9 QSX10 QSX11 QSX12 QSX13 QSX14 PPMX1"),
    ("LATERAL_COEFFICIENTS", "PCY1 PDY1 PDY2 PDY3 PEY1 PEY2 PEY3 PEY4 PEY5 PKY1 PKY2 PKY3 PKY4 PKY5 PKY6 PKY7 "
     "PHY1 PHY2 PHY3 PVY1 PVY2 PVY3 PVY4 PPY1 PPY2 PPY3 PPY4 PPY5 RBY1 RBY2 RBY3 RBY4 RCY1 REY1 REY2 RHY1 RHY2 "
     "RVY1 RVY2 RVY3 RVY4 RVY5 RVY6 PTY1 PTY2"),
    ("ROLLING_COEFFICIENTS", "QSY1 QSY2 QSY3 QSY4 QSY5 QSY6 QSY7 QSY8"),
    ("ALIGNING_COEFFICIENTS", "QBZ1 QBZ2 QBZ3 QBZ4 QBZ5 QBZ9 QBZ10 QCZ1 QDZ1 QDZ2 QDZ3 QDZ4 QDZ6 QDZ7 QDZ8 QDZ9 "
     "QDZ10 QDZ11 QEZ1 QEZ2 QEZ3 QEZ4 QEZ5 QHZ1 QHZ2 QHZ3 QHZ4 PPZ1 PPZ2 SSZ1 SSZ2 SSZ3 SSZ4"),
    ("DERIVED", "Q_FZ1"),
)
# fmt: off
(FITTYP, LONGVL, VXLOW, UNLOADED_RADIUS, WIDTH, RIM_RADIUS, NOMPRES, INFLPRES,
 FNOMIN, VERTICAL_STIFFNESS, BREFF, DREFF, FREFF, Q_RE0, Q_V1, Q_V2, Q_FZ2, Q_FCX, Q_FCY, PFZ1, BOTTOM_OFFST,
 LONGITUDINAL_STIFFNESS, LATERAL_STIFFNESS, PCFX1, PCFX2, PCFX3, PCFY1, PCFY2, PCFY3,
 Q_RA1, Q_RA2, Q_A1, Q_A2,
 LFZO, LCX, LMUX, LEX, LKX, LHX, LVX, LCY, LMUY, LEY, LKY, LHY, LVY, LTR, LRES, LXAL, LYKA, LVYKA, LS,
 LKYC, LKZC, LVMX, LMX, LMY, LMUV, LSGKP, LSGAL,
 PCX1, PDX1, PDX2, PDX3, PEX1, PEX2, PEX3, PEX4, PKX1, PKX2, PKX3, PHX1, PHX2, PVX1, PVX2,
 PPX1, PPX2, PPX3, PPX4, RBX1, RBX2, RBX3, RCX1, REX1, REX2, RHX1, PTX1, PTX2, PTX3,
 QSX1, QSX2, QSX3, QSX4, QSX5, QSX6, QSX7, QSX8, QSX9, QSX10, QSX11, QSX12, QSX13, QSX14, PPMX1,
 PCY1, PDY1, PDY2, PDY3, PEY1, PEY2, PEY3, PEY4, PEY5, PKY1, PKY2, PKY3, PKY4, PKY5, PKY6, PKY7,
 PHY1, PHY2, PHY3, PVY1, PVY2, PVY3, PVY4, PPY1, PPY2, PPY3, PPY4, PPY5, RBY1, RBY2, RBY3, RBY4, RCY1, REY1, REY2,
 RHY1, RHY2, RVY1, RVY2, RVY3, RVY4, RVY5, RVY6, PTY1, PTY2,
 QSY1, QSY2, QSY3, QSY4, QSY5, QSY6, QSY7, QSY8,
 QBZ1, QBZ2, QBZ3, QBZ4, QBZ5, QBZ9, QBZ10, QCZ1, QDZ1, QDZ2, QDZ3, QDZ4, QDZ6, QDZ7, QDZ8, QDZ9,
 QDZ10, QDZ11, QEZ1, QEZ2, QEZ3, QEZ4, QEZ5, QHZ1, QHZ2, QHZ3, QHZ4, PPZ1, PPZ2, SSZ1, SSZ2, SSZ3, SSZ4,
 Q_FZ1) = range(191)
# fmt: on
_NAMES = [(section, name) for section, names in _LAYOUT for name in names.split()]
for _i, (_s, _n) in enumerate(_NAMES):  # the constants above and _LAYOUT agree
    assert globals()[_n] == _i, _n
assert len(_NAMES) <= TIRE_NPAR

# keys without which the model means nothing; every other key defaults to 0,
# scale factors to 1 (LMUV, the speed decay of friction, to 0)
_REQUIRED = {"FITTYP", "LONGVL", "UNLOADED_RADIUS", "FNOMIN", "VERTICAL_STIFFNESS", "PCX1", "PDX1", "PKX1",
             "PCY1", "PDY1", "PKY1", "PKY2", "QBZ1", "QCZ1", "QDZ1"}
_REQUIRED_61 = {"NOMPRES", "PKY4"}
_DEFAULTS = {"VXLOW": 1.0, "Q_RE0": 1.0, "PKY4": 2.0, "LMUV": 0.0}
_POSITIVE = ("LONGVL", "UNLOADED_RADIUS", "FNOMIN", "VERTICAL_STIFFNESS", "LFZO")

_UNITS = {
    "LENGTH": {"meter": 1.0, "meters": 1.0, "metre": 1.0, "m": 1.0, "millimeter": 1e-3, "mm": 1e-3,
               "centimeter": 1e-2, "cm": 1e-2, "kilometer": 1e3, "km": 1e3, "inch": 0.0254, "in": 0.0254,
               "foot": 0.3048, "ft": 0.3048},
    "FORCE": {"newton": 1.0, "n": 1.0, "kilonewton": 1e3, "kn": 1e3, "pound_force": 4.4482216152605,
              "lbf": 4.4482216152605, "kilogram_force": 9.80665, "kgf": 9.80665},
    "MASS": {"kg": 1.0, "kilogram": 1.0, "gram": 1e-3, "g": 1e-3, "tonne": 1e3, "pound_mass": 0.45359237,
             "lbm": 0.45359237, "slug": 14.593902937},
    "TIME": {"second": 1.0, "sec": 1.0, "s": 1.0, "millisecond": 1e-3, "ms": 1e-3, "minute": 60.0,
             "hour": 3600.0},
    "ANGLE": {"radians": 1.0, "radian": 1.0, "rad": 1.0, "degrees": math.pi / 180, "degree": math.pi / 180,
              "deg": math.pi / 180},
    "PRESSURE": {"pascal": 1.0, "pa": 1.0, "kpa": 1e3, "kilopascal": 1e3, "mpa": 1e6, "bar": 1e5,
                 "psi": 6894.757293168},
}
# dimensions of the keys that carry units (the MF coefficients are dimensionless)
_DIMENSION = {"UNLOADED_RADIUS": "L", "WIDTH": "L", "RIM_RADIUS": "L", "BOTTOM_OFFST": "L", "FNOMIN": "F",
              "VERTICAL_STIFFNESS": "F/L", "LONGITUDINAL_STIFFNESS": "F/L", "LATERAL_STIFFNESS": "F/L",
              "LONGVL": "L/T", "VXLOW": "L/T", "NOMPRES": "P", "INFLPRES": "P", "MASS": "M", "IYY": "ML2"}


def _unit_factors(tir: TirFile) -> dict[str, float]:
    """SI factor of each dimension named in the file's [UNITS] section."""
    found = {}
    for quantity, table in _UNITS.items():
        name = tir.get("UNITS", quantity)
        if name is None:
            found[quantity] = None
            continue
        factor = table.get(str(name).strip().lower())
        if factor is None:
            raise InputError([Problem(f"[UNITS] {quantity}", f"unknown unit {name!r}; expected one of {sorted(table)}",
                                      name)], source=tir.path)
        found[quantity] = factor
    length, force = found["LENGTH"] or 1.0, found["FORCE"] or 1.0
    time, mass = found["TIME"] or 1.0, found["MASS"] or 1.0
    pressure = found["PRESSURE"] or force / length**2
    return {"L": length, "F": force, "F/L": force / length, "L/T": length / time, "P": pressure, "M": mass,
            "ML2": mass * length**2}


def _lookup(tir: TirFile, section: str, key: str):
    """``[section] key``, or the same key from another section (files differ), or None."""
    value = tir.get(section, key)
    if value is None:
        for name, entries in tir.sections.items():
            if name != "UNITS" and key in entries:
                return name, entries[key]
    return section, value


def _fittyp(tir: TirFile) -> int:
    """52 for an MF 5.2 file, 61 for MF 6.1; anything else is an error."""
    raw = tir.number("MODEL", "FITTYP")
    code = int(raw) if float(raw).is_integer() else -1
    if code in (5, 6, 21) or 50 <= code <= 59:
        return 52
    if code in (60, 61, 62):
        return 61  # MF 6.2: the MF 6.1 kernel (see the module docstring, _MF62_VERTICAL)
    raise InputError([Problem("[MODEL] FITTYP", f"unsupported Magic Formula version {raw:g}; expected 61 (MF 6.1), "
                              "62 (MF 6.2) or 52 (MF 5.2)", raw)], source=tir.path)


# MF 6.2 vertical-model keys (MF-Tyre 6.2 equation manual) with the value that makes MF 6.2's loaded radius MF 6.1's
_MF62_VERTICAL = {("VERTICAL", "Q_FCY2"): 0.0, ("VERTICAL", "Q_FYS1"): 0.0, ("VERTICAL", "Q_FYS2"): 0.0,
                  ("VERTICAL", "Q_FYS3"): 0.0, ("VERTICAL", "Q_CAM1"): 0.0, ("VERTICAL", "Q_CAM2"): 0.0,
                  ("VERTICAL", "Q_CAM3"): 0.0}


def _mf62_vertical(tir: TirFile) -> list[str]:
    """The MF 6.2 vertical-model keys of ``tir`` whose value the MF 6.1 loaded radius cannot honour.

    A key that is not a number raises :class:`InputError` like any coefficient.
    """
    problems, differing = [], []
    for (section, key), neutral in _MF62_VERTICAL.items():
        where, value = _lookup(tir, section, key)
        if value is None:
            continue
        if isinstance(value, str):
            problems.append(Problem(f"[{where}] {key}", f"is {value!r}, expected a number", value))
        elif value != neutral:
            differing.append(f"{key} = {value:g}")
    if problems:
        raise InputError(problems, source=tir.path)
    return differing


def pack_mf(tir: TirFile) -> np.ndarray:
    """Pack a ``.tir`` file into the coefficient vector ``p`` of :func:`mf_forces`.

    Parameters
    ----------
    tir : TirFile
        From :func:`vdlab.io.tir.read_tir`.

    Returns
    -------
    numpy.ndarray
        float64, length ``TIRE_NPAR``, SI units (lengths in m, forces in N,
        pressures in Pa, speeds in m/s), indexed by this module's constants.

    Raises
    ------
    InputError
        A required key is missing ("[LATERAL_COEFFICIENTS] PCY1 is missing"),
        a value is not a number, a unit is unknown or a size is not positive.

    Warns
    -----
    UserWarning
        An MF 6.2 file gives vertical-model keys that only MF 6.2's loaded
        radius uses (one warning naming them; see the module docstring).
    """
    version = _fittyp(tir)
    mf62 = tir.number("MODEL", "FITTYP") == 62.0
    factors = _unit_factors(tir)
    required = _REQUIRED | (_REQUIRED_61 if version == 61 else set())
    p = np.zeros(TIRE_NPAR)
    problems = []
    for index, (section, key) in enumerate(_NAMES):
        if section == "DERIVED":
            continue
        where, value = _lookup(tir, section, key)
        if value is None:
            if key in required:
                problems.append(Problem(f"[{section}] {key}", "is missing"))
                continue
            value = _DEFAULTS.get(key, 1.0 if section == "SCALING_COEFFICIENTS" else 0.0)
        elif isinstance(value, str):
            problems.append(Problem(f"[{where}] {key}", f"is {value!r}, expected a number", value))
            continue
        p[index] = value * factors[_DIMENSION[key]] if key in _DIMENSION else value
    if problems:
        raise InputError(problems, source=tir.path)
    p[FITTYP] = version
    if tir.get("OPERATING_CONDITIONS", "INFLPRES") is None:
        p[INFLPRES] = p[NOMPRES]
    sections = dict(_NAMES[::-1])
    for key in _POSITIVE + (("NOMPRES",) if version == 61 else ()):
        value = p[globals()[key]]
        if not value > 0.0:
            problems.append(Problem(f"[{sections.get(key, '?')}] {key}", f"is {value:g}, must be positive", value))
    if p[LMUV] < 0.0:
        problems.append(Problem("[SCALING_COEFFICIENTS] LMUV", f"is {p[LMUV]:g}, must be >= 0", p[LMUV]))
    if problems:
        raise InputError(problems, source=tir.path)
    if version == 52:  # MF 5.2 has no pressure model
        p[NOMPRES] = p[INFLPRES] = 1.0
        if p[Q_A1] == 0.0 and p[Q_A2] == 0.0:  # MF 5.2 default contact-length coefficients (MF-Tyre manual)
            y = math.log10(p[UNLOADED_RADIUS] * p[VERTICAL_STIFFNESS] / p[FNOMIN])
            p[Q_A1] = -0.0388 * y**3 + 0.2509 * y**2 - 0.6283 * y + 0.6279
            p[Q_A2] = 1.693 * p[Q_A1] ** 2
    if mf62:
        differing = _mf62_vertical(tir)
        if differing:
            warnings.warn(f"{tir.path}: MF 6.2 vertical-model keys {', '.join(differing)} are not used: the loaded "
                          "radius follows MF 6.1 (A3.3, these keys at 0); forces and moments are unaffected",
                          UserWarning, stacklevel=2)
    # vertical stiffness coefficient of the loaded-radius equation (A3.3)
    p[Q_FZ1] = math.sqrt(max((p[VERTICAL_STIFFNESS] * p[UNLOADED_RADIUS] / p[FNOMIN]) ** 2 - 4.0 * p[Q_FZ2], 0.0))
    return p


def mf_nominal(tir: TirFile) -> dict[str, float]:
    """Nominal tyre data in SI for the vehicle data: radii [m], loads [N],
    stiffness [N/m], pressures [Pa], speed [m/s], mass [kg] and IYY [kg m^2]."""
    factors = _unit_factors(tir)
    keys = (("DIMENSION", "UNLOADED_RADIUS"), ("VERTICAL", "FNOMIN"), ("VERTICAL", "VERTICAL_STIFFNESS"),
            ("OPERATING_CONDITIONS", "NOMPRES"), ("OPERATING_CONDITIONS", "INFLPRES"), ("MODEL", "LONGVL"),
            ("DIMENSION", "WIDTH"), ("DIMENSION", "RIM_RADIUS"), ("INERTIA", "MASS"), ("INERTIA", "IYY"))
    return {key: tir.number(section, key) * factors[_DIMENSION[key]] for section, key in keys}


# ------------------------------------------------------------------- kernel
EPS = 1e-6  # epsilon_x, epsilon_y, epsilon_K, epsilon_V of the book (4.E6a, 4.E16, 4.E26, 4.E39)
_inline = jit(forceinline=True)


@_inline
def _mf_curve(b, c, d, e, x):
    """The Magic Formula D sin(C atan(Bx - E (Bx - atan Bx))) (4.E9, 4.E19)."""
    bx = b * x
    return d * em.sin(c * em.atan(bx - e * (bx - em.atan(bx))))


@_inline
def _weight(b, c, e, x):
    """Combined-slip weighting cos(C atan(Bx - E (Bx - atan Bx))) (4.E51, 4.E59); exactly 1 at x = 0."""
    bx = b * x
    return em.cos(c * em.atan(bx - e * (bx - em.atan(bx))))


@jit(nrt=True)
def mf_forces(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out):
    """Magic Formula 6.1 / 5.2 forces and moments at one operating point (through the lane kernel).

    Parameters
    ----------
    p : float64[TIRE_NPAR]   coefficients from :func:`pack_mf` (SI)
    fz : vertical load [N]; kappa : longitudinal slip [-]; alpha : slip angle
    [rad]; gamma : inclination angle [rad]; vx : wheel-centre longitudinal
    speed [m/s]; omega : wheel spin speed [rad/s]; pressure : inflation
    pressure [Pa] (<= 0: INFLPRES); mu_road : road friction scaling [-].
    out : float64[TIRE_NOUT]  written in place (see ``common`` and MF_OUT_*).
    """
    lanes = np.zeros(LANE_SIZE)
    for w in range(LANES):
        load_lane(lanes, w, p)
        set_lane_inputs(lanes, w, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road)
    mf_forces_lanes(lanes)
    for k in range(TIRE_NOUT):
        out[k] = lane_output(lanes, 0, k)


@jit
def mf_forces_lanes_xy(lanes):
    """Fx, Fy, Mz, Mx, mux, muy, Re, Kxk, Kya, trail and Mzr of the four tires of a lane block at once
    (layout: ``common.LANES``); the other output slots are 0.

    Reads each lane's coefficients and inputs from ``lanes`` and writes its
    outputs there. The compiler runs the four lanes in one vector register:
    the kernel is branch-free, its elementary functions are inlined
    arithmetic, and every value lives in the one array, so the lanes are
    provably independent.
    """
    for w in range(LANES):
        _mf_forces(lanes, w, LANES, lanes[LANE_FZ * LANES + w], lanes[LANE_KAPPA * LANES + w],
                   lanes[LANE_ALPHA * LANES + w], lanes[LANE_GAMMA * LANES + w], lanes[LANE_VX * LANES + w],
                   lanes[LANE_OMEGA * LANES + w], lanes[LANE_PRESSURE * LANES + w], lanes[LANE_MU * LANES + w],
                   lanes, LANE_OUT * LANES + w, LANES)


@jit
def mf_forces_lanes(lanes):
    """Every output of the four lanes of ``lanes``: the forces vectorized, then the rest lane by lane."""
    mf_forces_lanes_xy(lanes)
    for w in range(LANES):
        _mf_extras(lanes, w, LANES, lanes[LANE_FZ * LANES + w], lanes[LANE_GAMMA * LANES + w],
                   lanes[LANE_VX * LANES + w], lanes[LANE_OMEGA * LANES + w], lanes[LANE_PRESSURE * LANES + w],
                   lanes, LANE_OUT * LANES + w, LANES)


@_inline
def _conditions(C, c0, cs, omega, pressure):
    """What both parts of the kernel start from: (MF 5.2?, R0, Fz0, V0, pressure, dpi, free radius, Cz).

    Coefficient k is ``C[c0 + cs k]``. Each coefficient is read before the
    selects (a load inside a select stops the loop vectorizer).
    """
    mf52 = C[c0 + cs * FITTYP] < 60.0
    r0 = C[c0 + cs * UNLOADED_RADIUS]
    fz0 = C[c0 + cs * FNOMIN]
    v0 = C[c0 + cs * LONGVL]
    inflpres, nompres = C[c0 + cs * INFLPRES], C[c0 + cs * NOMPRES]
    press = pressure if pressure > 0.0 else inflpres
    dpi_61 = (press - nompres) / nompres
    dpi = 0.0 if mf52 else dpi_61  # 4.E2b
    romega = r0 * (C[c0 + cs * Q_RE0] + C[c0 + cs * Q_V1] * em.sq(omega * r0 / v0))  # free radius, Besselink eq. 1
    cz = C[c0 + cs * VERTICAL_STIFFNESS] * (1.0 + C[c0 + cs * PFZ1] * dpi)  # vertical stiffness, Besselink eq. 5
    return mf52, r0, fz0, v0, press, dpi, romega, cz


@jit(inline="always")
def _mf_forces(C, c0, cs, fz_in, kappa, alpha, gamma, vx, omega, pressure, mu_road, O, o0, os):
    """Fx, Fy, Mz, Mx, mux, muy, Re, Kxk, Kya, trail and Mzr into ``O``; the other slots 0.

    Coefficient k is ``C[c0 + cs k]``, output k goes to ``O[o0 + os k]``: a
    plain vector and ``out`` have cs = os = 1, a lane block its lane's offset
    and a stride of LANES.

    Branch-free (selects only) so that it vectorizes across lanes: both
    versions (MF 6.1 and 5.2) and the camber-free lateral force are always
    computed and the right one selected; an unloaded tire is computed at the
    nominal load and its outputs replaced by 0 at the end.
    """
    def p(k):  # coefficient k of this tire: C[c0 + cs k]
        return C[c0 + cs * k]

    mf52, r0, fz0, v0, press, dpi, romega, cz = _conditions(C, c0, cs, omega, pressure)
    loaded = fz_in > 0.0  # false for NaN too
    fz = fz_in if loaded else fz0
    mu = em.fmax(mu_road, 0.0)
    fz0p = p(LFZO) * fz0  # 4.E1
    dfz = (fz - fz0p) / fz0p  # 4.E2a
    sv = em.sgn(vx)
    ta = em.tan(alpha)
    alpha_s = ta * sv  # 4.E3
    # the slip ratio in the direction of travel (braking < 0 forwards and backwards): the curve's
    # braking/driving asymmetry (PEX4, SHx) keeps its meaning in reverse, where the force is mirrored
    # back with sgn(Vx) (MFeval's reverse convention, written with kappa = -Vsx/|Vx|)
    kappa_s = kappa * sv
    # low-speed reduction of the shifts and residual moments below VXLOW (MF-Tyre / MFeval
    # reductionSmooth = 1 - (1 + cos(pi Vx / VXLOW)) / 2): a tire at rest has no ply-steer, conicity or
    # camber force; exactly 1 from VXLOW on
    vxlow = p(VXLOW)
    low = abs(vx) < vxlow
    w_low = 0.5 - 0.5 * em.cos(math.pi * abs(vx) / em.fmax(vxlow, EPS))
    red = w_low if low else 1.0
    gamma_s = em.sin(gamma)  # 4.E4
    gs2 = gamma_s * gamma_s
    vsy = ta * abs(vx)  # lateral slip speed, Vcy = Vsy (book p. 67)
    vc = em.sqrt(vx * vx + vsy * vsy)
    cos_ap = vx / (vc + EPS)  # 4.E6 cos(alpha')
    vsx = -kappa * abs(vx)  # 4.E5
    vs = em.sqrt(vsx * vsx + vsy * vsy)
    # 1 + LMUV Vs / V0, exactly 1 without a speed decay of friction (LMUV = 0)
    lmuv = p(LMUV)
    lmu_decay = 1.0 + lmuv * vs / v0
    lmu_den = lmu_decay if lmuv != 0.0 else 1.0
    lmux = p(LMUX) * mu / lmu_den  # 4.E7 (lambda'_mu = lambda*_mu, 4.E8 with A_mu = 1)
    lmuy = p(LMUY) * mu / lmu_den  # 4.E7
    lmuy_div = em.fmax(lmuy, EPS)  # LKY / LMUY* in 4.E40, 4.E45 stays finite on a frictionless road

    # pure longitudinal slip, 4.E9-4.E18
    cx = p(PCX1) * p(LCX)  # 4.E11
    mux = (p(PDX1) + p(PDX2) * dfz) * (1.0 + p(PPX3) * dpi + p(PPX4) * em.sq(dpi)) * (1.0 - p(PDX3) * em.sq(gamma)) * lmux  # 4.E13
    dx = mux * fz  # 4.E12
    kxk = fz * (p(PKX1) + p(PKX2) * dfz) * em.exp(p(PKX3) * dfz) * (1.0 + p(PPX1) * dpi + p(PPX2) * em.sq(dpi)) * p(LKX)  # 4.E15
    bx = kxk / (cx * dx + EPS * em.sgn(dx))  # 4.E16
    kx = kappa_s + (p(PHX1) + p(PHX2) * dfz) * p(LHX) * red  # 4.E10, 4.E17
    svx = fz * (p(PVX1) + p(PVX2) * dfz) * p(LVX) * lmux * red  # 4.E18
    ex = em.fmin((p(PEX1) + p(PEX2) * dfz + p(PEX3) * em.sq(dfz)) * (1.0 - p(PEX4) * em.sgn(kx)) * p(LEX), 1.0)  # 4.E14
    fx0 = (_mf_curve(bx, cx, dx, ex, kx) + svx) * sv  # 4.E9

    # pure lateral slip, 4.E19-4.E30
    pky2g = p(PKY2) + p(PKY5) * gs2
    sin_ky = em.sin(p(PKY4) * em.atan(fz / fz0p / (pky2g * (1.0 + p(PPY2) * dpi))))
    kya = p(PKY1) * fz0p * (1.0 + p(PPY1) * dpi) * (1.0 - p(PKY3) * abs(gamma_s)) * p(LKY) * sin_ky  # 4.E25
    kya_p = kya + EPS * em.sgn(kya)  # 4.E39
    svyg = fz * (p(PVY3) + p(PVY4) * dfz) * gamma_s * p(LKYC) * lmuy  # 4.E28
    shy0 = (p(PHY1) + p(PHY2) * dfz) * p(LHY) * red  # 4.E27, camber-free part
    kyg0 = fz * (p(PKY6) + p(PKY7) * dfz) * (1.0 + p(PPY5) * dpi) * p(LKYC)  # 4.E30
    shy_52 = shy0 + p(PHY3) * gamma_s * p(LKYC) * red  # MF 5.2 horizontal shift
    shy_61 = shy0 + (kyg0 * gamma_s - svyg) / kya_p * red  # 4.E27
    shy = shy_52 if mf52 else shy_61
    svy0 = fz * (p(PVY1) + p(PVY2) * dfz) * p(LVY) * lmuy * red  # 4.E29, camber-free part
    svy = svy0 + svyg * red  # 4.E29
    ay = alpha_s + shy  # 4.E20
    cy = p(PCY1) * p(LCY)  # 4.E21
    muy0 = (p(PDY1) + p(PDY2) * dfz) * (1.0 + p(PPY3) * dpi + p(PPY4) * em.sq(dpi)) * lmuy  # 4.E23 at gamma = 0
    muy = muy0 * (1.0 - p(PDY3) * gs2)  # 4.E23
    dy = muy * fz  # 4.E22
    ey = em.fmin((p(PEY1) + p(PEY2) * dfz) * (1.0 + p(PEY5) * gs2 - (p(PEY3) + p(PEY4) * gamma_s) * em.sgn(ay)) * p(LEY), 1.0)  # 4.E24
    by = kya / (cy * dy + EPS * em.sgn(dy))  # 4.E26
    fy0 = (_mf_curve(by, cy, dy, ey, ay) + svy) * sv  # 4.E19

    # Fy0 at gamma = 0 for the aligning moment Mz' (4.E32, 4.E74); equal to fy0 bit for bit when gamma = 0
    sin_ky0 = em.sin(p(PKY4) * em.atan(fz / fz0p / (p(PKY2) * (1.0 + p(PPY2) * dpi))))
    kya0 = p(PKY1) * fz0p * (1.0 + p(PPY1) * dpi) * p(LKY) * sin_ky0  # 4.E25, gamma = 0
    ay0 = alpha_s + shy0  # 4.E20, gamma = 0
    ey0 = em.fmin((p(PEY1) + p(PEY2) * dfz) * (1.0 - p(PEY3) * em.sgn(ay0)) * p(LEY), 1.0)  # 4.E24, gamma = 0
    dy0 = muy0 * fz  # 4.E22, gamma = 0
    by0 = kya0 / (cy * dy0 + EPS * em.sgn(dy0))  # 4.E26, gamma = 0
    fy0g0 = (_mf_curve(by0, cy, dy0, ey0, ay0) + svy0) * sv  # 4.E19, gamma = 0
    fy0g0 = fy0 if gamma_s == 0.0 else fy0g0

    # combined slip, 4.E50-4.E67
    exa = em.fmin(p(REX1) + p(REX2) * dfz, 1.0)  # 4.E56
    bxa = (p(RBX1) + p(RBX3) * gs2) / em.sqrt(1.0 + em.sq(p(RBX2) * kappa_s)) * p(LXAL)  # 4.E54, cos(atan x) = 1/sqrt(1+x^2)
    gxa = _weight(bxa, p(RCX1), exa, alpha_s + p(RHX1)) / _weight(bxa, p(RCX1), exa, p(RHX1))  # 4.E51-4.E53, 4.E55, 4.E57
    fx = gxa * fx0  # 4.E50
    dvyk = muy * fz * (p(RVY1) + p(RVY2) * dfz + p(RVY3) * gamma_s) / em.sqrt(1.0 + em.sq(p(RVY4) * alpha_s))  # 4.E67
    svyk = dvyk * em.sin(p(RVY5) * em.atan(p(RVY6) * kappa_s)) * p(LVYKA) * red  # 4.E66
    shyk = p(RHY1) + p(RHY2) * dfz  # 4.E65
    eyk = em.fmin(p(REY1) + p(REY2) * dfz, 1.0)  # 4.E64
    byk = (p(RBY1) + p(RBY4) * gs2) / em.sqrt(1.0 + em.sq(p(RBY2) * (alpha_s - p(RBY3)))) * p(LYKA)  # 4.E62
    gyk = _weight(byk, p(RCY1), eyk, kappa_s + shyk) / _weight(byk, p(RCY1), eyk, shyk)  # 4.E59-4.E61, 4.E63
    fy = gyk * fy0 + svyk  # 4.E58

    # overturning moment, Besselink eq. A47 (TNO MF 6.1 form)
    mx = (r0 * fz * p(LMX) * (p(QSX1) * p(LVMX) - p(QSX2) * gamma * (1.0 + p(PPMX1) * dpi) + p(QSX3) * fy / fz0
                              + p(QSX4) * em.cos(p(QSX5) * em.atan(em.sq(p(QSX6) * fz / fz0)))
                              * em.sin(p(QSX7) * gamma + p(QSX8) * em.atan(p(QSX9) * fy / fz0))
                              + p(QSX10) * em.atan(p(QSX11) * fz / fz0) * gamma)
          + r0 * p(LMX) * (fy * (p(QSX13) + p(QSX14) * abs(gamma)) - fz * p(QSX12) * gamma * abs(gamma)))

    # aligning moment, 4.E31-4.E47 and 4.E71-4.E78 (A54-A56 for the equivalent slip angles)
    ar = alpha_s + shy + svy / kya_p  # 4.E37, 4.E38
    at = alpha_s + p(QHZ1) + p(QHZ2) * dfz + (p(QHZ3) + p(QHZ4) * dfz) * gamma_s  # 4.E34, 4.E35
    bt = ((p(QBZ1) + p(QBZ2) * dfz + p(QBZ3) * em.sq(dfz)) * (1.0 + p(QBZ4) * gamma + p(QBZ5) * abs(gamma))
          * p(LKY) / lmuy_div)  # A58
    ct = p(QCZ1)  # 4.E41
    dt = ((p(QDZ1) + p(QDZ2) * dfz) * (1.0 - p(PPZ1) * dpi) * (1.0 + p(QDZ3) * gamma + p(QDZ4) * em.sq(gamma))
          * fz * (r0 / fz0p) * p(LTR))  # A60
    et = em.fmin((p(QEZ1) + p(QEZ2) * dfz + p(QEZ3) * em.sq(dfz))
             * (1.0 + (p(QEZ4) + p(QEZ5) * gamma_s) * (2.0 / math.pi) * em.atan(bt * ct * at)), 1.0)  # 4.E44
    br = p(QBZ9) * p(LKY) / lmuy_div + p(QBZ10) * by * cy  # 4.E45
    dr = (fz * r0 * ((p(QDZ6) + p(QDZ7) * dfz) * p(LRES)
                     + ((p(QDZ8) + p(QDZ9) * dfz) * (1.0 + p(PPZ2) * dpi) + (p(QDZ10) + p(QDZ11) * dfz) * abs(gamma_s))
                     * gamma_s * p(LKZC)) * lmuy * sv * em.cos(alpha_s))  # 4.E47
    ratio2 = em.sq(kxk / kya_p * kappa)
    ar_eq = em.atan(em.sqrt(em.sq(em.tan(ar)) + ratio2)) * em.sgn(ar)  # A54
    at_eq = em.atan(em.sqrt(em.sq(em.tan(at)) + ratio2)) * em.sgn(at)  # A55
    s = r0 * (p(SSZ1) + p(SSZ2) * fy / fz0 + (p(SSZ3) + p(SSZ4) * dfz) * gamma) * p(LS)  # A56
    trail = _weight(bt, ct, et, at_eq) * dt * cos_ap * red  # 4.E73
    mzr = dr / em.sqrt(1.0 + em.sq(br * ar_eq)) * red  # 4.E75, Cr = 1: cos(atan x) = 1/sqrt(1+x^2)
    mz_52 = -trail * (fy - svyk) + mzr + s * fx  # MF 5.2
    mz_61 = -trail * gyk * fy0g0 + mzr + s * fx  # 4.E71, 4.E72, 4.E74
    mz = mz_52 if mf52 else mz_61
    # effective rolling radius, Besselink eq. 7 (the free radius without load)
    re = romega - fz0 / cz * (p(DREFF) * em.atan(p(BREFF) * fz / fz0) + p(FREFF) * fz / fz0)

    O[o0 + os * OUT_FX] = fx if loaded else 0.0
    O[o0 + os * OUT_FY] = fy if loaded else 0.0
    O[o0 + os * OUT_MZ] = mz if loaded else 0.0
    O[o0 + os * OUT_MX] = mx if loaded else 0.0
    O[o0 + os * OUT_MY] = 0.0
    O[o0 + os * OUT_KXK] = kxk if loaded else 0.0
    O[o0 + os * OUT_KYA] = kya if loaded else 0.0
    O[o0 + os * OUT_MUX] = mux if loaded else 0.0
    O[o0 + os * OUT_MUY] = muy if loaded else 0.0
    O[o0 + os * OUT_TRAIL] = trail if loaded else 0.0
    O[o0 + os * OUT_MZR] = mzr if loaded else 0.0
    O[o0 + os * OUT_SIGMA_X] = 0.0
    O[o0 + os * OUT_SIGMA_Y] = 0.0
    O[o0 + os * OUT_RE] = re if loaded else romega
    O[o0 + os * MF_OUT_TWO_A] = 0.0
    O[o0 + os * MF_OUT_RL] = 0.0


@jit
def _mf_extras(C, c0, cs, fz, gamma, vx, omega, pressure, O, o0, os):
    """My, relaxation lengths, contact length and loaded radius (after :func:`_mf_forces`).

    Indexing as in :func:`_mf_forces`; reads Fx, Fy, Kxk and Kya from ``O``. Not vectorized (powers, branches):
    the vehicle loop does not use these outputs.
    """
    def p(k):  # coefficient k of this tire: C[c0 + cs k]
        return C[c0 + cs * k]

    mf52, r0, fz0, v0, press, dpi, romega, cz = _conditions(C, c0, cs, omega, pressure)
    if not fz > 0.0:
        O[o0 + os * MF_OUT_RL] = romega
        return
    fz0p = p(LFZO) * fz0  # 4.E1
    dfz = (fz - fz0p) / fz0p  # 4.E2a
    fx, fy, kxk, kya = O[o0 + os * OUT_FX], O[o0 + os * OUT_FY], O[o0 + os * OUT_KXK], O[o0 + os * OUT_KYA]

    # rolling resistance moment
    vr = vx / v0
    if mf52:
        my = -r0 * fz * p(LMY) * (p(QSY1) + p(QSY2) * fx / fz0 + p(QSY3) * abs(vr) + p(QSY4) * vr**4)  # MF 5.2
    else:
        my = (-r0 * fz0 * p(LMY) * (p(QSY1) + p(QSY2) * fx / fz0 + p(QSY3) * abs(vr) + p(QSY4) * vr**4
                                    + (p(QSY5) + p(QSY6) * fz / fz0) * gamma**2)
              * (fz / fz0) ** p(QSY7) * (1.0 if press == p(NOMPRES) else (press / p(NOMPRES)) ** p(QSY8)))  # Besselink eq. A48
    my = 0.0 if vx == 0.0 else my * em.sgn(vx)

    # relaxation lengths
    if mf52:
        sigma_x = (p(PTX1) + p(PTX2) * dfz) * math.exp(-p(PTX3) * dfz) * p(LSGKP) * r0 * fz / fz0  # MF 5.2
        sigma_y = 0.0
        if p(PTY2) != 0.0:
            sigma_y = (p(PTY1) * math.sin(2.0 * math.atan(fz / (p(PTY2) * fz0p))) * (1.0 - p(PKY3) * abs(gamma))
                       * r0 * p(LFZO) * p(LSGAL))  # MF 5.2
    else:
        cxs = p(LONGITUDINAL_STIFFNESS) * (1.0 + p(PCFX1) * dfz + p(PCFX2) * dfz**2) * (1.0 + p(PCFX3) * dpi)  # Besselink eq. 17
        cys = p(LATERAL_STIFFNESS) * (1.0 + p(PCFY1) * dfz + p(PCFY2) * dfz**2) * (1.0 + p(PCFY3) * dpi)  # Besselink eq. 18
        sigma_x = abs(kxk) / cxs if cxs > 0.0 else 0.0  # Besselink eq. 19
        sigma_y = abs(kya) / cys if cys > 0.0 else 0.0  # Besselink eq. 19

    # geometry: contact length, loaded radius
    fz_patch = fz
    if r0 - fz / cz < p(RIM_RADIUS) + p(BOTTOM_OFFST):
        fz_patch = em.fmax((r0 - p(RIM_RADIUS) - p(BOTTOM_OFFST)) * cz, 0.0)  # bottoming: patch stops growing
    if mf52:
        a = r0 * (p(Q_A2) * fz_patch / fz0 + p(Q_A1) * math.sqrt(fz_patch / fz0))  # MF 5.2 contact half length
    else:
        nz = fz_patch / (cz * r0)
        a = r0 * (p(Q_RA2) * nz + p(Q_RA1) * math.sqrt(nz))  # Besselink eq. 9
    fz_scale = ((1.0 + p(Q_V2) * r0 / v0 * abs(omega) - (p(Q_FCX) * fx / fz0) ** 2 - (p(Q_FCY) * fy / fz0) ** 2)
                * (1.0 + p(PFZ1) * dpi) * fz0)  # A3.3 correction factor times Fz0
    c = fz / em.fmax(fz_scale, EPS)
    if p(Q_FZ2) != 0.0:
        x = (-p(Q_FZ1) + math.sqrt(p(Q_FZ1) ** 2 + 4.0 * p(Q_FZ2) * c)) / (2.0 * p(Q_FZ2))  # A3.3 solved for rho/R0
    else:
        x = c / p(Q_FZ1) if p(Q_FZ1) > 0.0 else 0.0  # A3.3, linear
    rl = em.fmax(romega - em.fmax(x * r0, 0.0), 0.0)

    O[o0 + os * OUT_MY] = my
    O[o0 + os * OUT_SIGMA_X] = sigma_x
    O[o0 + os * OUT_SIGMA_Y] = sigma_y
    O[o0 + os * MF_OUT_TWO_A] = 2.0 * a
    O[o0 + os * MF_OUT_RL] = rl


@jit(nrt=True)
def mf_evaluate_into(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out):
    """Row i of ``out`` = :func:`mf_forces` at the i-th inputs, four points at a time through the lanes."""
    lanes = np.zeros(LANE_SIZE)
    for w in range(LANES):
        load_lane(lanes, w, p)
    n = fz.shape[0]
    for start in range(0, n, LANES):
        count = min(LANES, n - start)
        for w in range(LANES):
            i = start + (w if w < count else 0)  # a short last block repeats its first point
            set_lane_inputs(lanes, w, fz[i], kappa[i], alpha[i], gamma[i], vx[i], omega[i], pressure[i], mu_road[i])
        mf_forces_lanes(lanes)
        for w in range(count):
            for k in range(TIRE_NOUT):
                out[start + w, k] = lane_output(lanes, w, k)


def mf_evaluate(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road) -> np.ndarray:
    """Evaluate :func:`mf_forces` on arrays (scalars broadcast); SI units as there.

    Returns
    -------
    numpy.ndarray
        shape (N, TIRE_NOUT), N the broadcast length of the inputs.
    """
    args = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=np.float64))
                                 for a in (fz, kappa, alpha, gamma, vx, omega, pressure, mu_road)))
    flat = [np.array(a, dtype=np.float64).ravel() for a in args]  # writeable copies: one compiled signature
    out = np.zeros((flat[0].shape[0], TIRE_NOUT))
    mf_evaluate_into(coefficients(p), *flat, out)
    return out
