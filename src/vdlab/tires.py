"""Tire models for people: build a tire, evaluate forces, read its characteristics.

>>> from vdlab import tires
>>> t = tires.pacejka89()                       # 1987 passenger-car coefficients
>>> f = tires.evaluate(t, fz=4000.0, kappa=0.0, alpha=0.05)
>>> float(f.fy) < 0                              # ISO-W: positive alpha, negative Fy
True

Everything is SI (N, m, rad, m/s, Pa) with ISO-W signs: ``kappa`` positive when
driving, a positive slip angle gives a negative side force and a positive
aligning moment. The compiled kernels are in ``vdlab.model.tires``; this
layer validates, broadcasts and names the outputs.
"""

from __future__ import annotations

import functools

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vdlab.errors import InputError, Problem
from vdlab.model.tires import kernel as _kernel
from vdlab.model.tires.common import (
    OUT_FX, OUT_FY, OUT_KXK, OUT_KYA, OUT_MUX, OUT_MUY, OUT_MX, OUT_MY, OUT_MZ,
    OUT_RE, OUT_SIGMA_X, OUT_SIGMA_Y, OUT_TRAIL, TIRE_DUGOFF, TIRE_MF,
    TIRE_MODEL_NAMES, TIRE_PACEJKA89, coefficients,
)
from vdlab.model.tires.dugoff import pack_dugoff
from vdlab.model.tires.pacejka89 import A_1987, B_1987, C_1987, N_A, N_B, N_C, pack_pacejka89

__all__ = [
    "TireModel", "TireForces", "Characteristics", "dugoff", "pacejka89", "load_tir", "tir_nominal",
    "from_params", "evaluate", "characteristics", "cornering_stiffness",
]

DEFAULT_REFERENCE_SPEED = 60.0 / 3.6  # m/s, the usual flat-track test speed
DEFAULT_NOMINAL_LOAD = 4000.0  # N, a passenger-car corner load


@dataclass(frozen=True)
class TireModel:
    """A compiled-ready tire: model id, packed coefficients (read-only) and nominal values.

    unloaded_radius [m], nominal_load [N], reference_speed [m/s],
    pressure [Pa] (0 where the model has no pressure effect), source: where it came from.
    """

    model_id: int
    name: str
    p: np.ndarray
    unloaded_radius: float
    nominal_load: float
    reference_speed: float
    pressure: float
    source: str
    side: str = ""  # "left" or "right": the side the tire was measured on (TYRESIDE); "" symmetric

    def __post_init__(self):
        p = np.array(self.p, dtype=float)
        p.setflags(write=False)
        object.__setattr__(self, "p", p)

    @property
    def key(self) -> tuple:
        """What its forces depend on, hashable: two tires with equal keys give equal forces (for caches of
        derived tire data kept across vehicles, such as the slopes of the linear theories)."""
        return (self.model_id, self.p.tobytes(), self.unloaded_radius, self.reference_speed, self.pressure)


@dataclass(frozen=True)
class TireForces:
    """Named outputs of :func:`evaluate`, arrays of the broadcast input shape (SI, ISO-W).

    fx, fy [N]; mz, mx, my [N m]; kxk [N]; kya [N/rad]; mux, muy [-]; trail, re [m].
    """

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    mx: np.ndarray
    my: np.ndarray
    kxk: np.ndarray
    kya: np.ndarray
    mux: np.ndarray
    muy: np.ndarray
    trail: np.ndarray
    re: np.ndarray
    sigma_x: np.ndarray
    sigma_y: np.ndarray


@dataclass(frozen=True)
class Characteristics:
    """Tire characteristics per load: peaks and stiffnesses (SI).

    loads [N]; mu_x, mu_y [-] peak friction; kappa_peak [-], alpha_peak [rad] at the
    peaks; slip_stiffness dFx/dkappa [N]; cornering_stiffness -dFy/dalpha [N/rad].
    """

    loads: np.ndarray
    mu_x: np.ndarray
    mu_y: np.ndarray
    kappa_peak: np.ndarray
    alpha_peak: np.ndarray
    slip_stiffness: np.ndarray
    cornering_stiffness: np.ndarray


def _positive(name: str, value: Any, allow_zero: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError([Problem(name, f"expected a number, got {value!r}", value)]) from None
    ok = math.isfinite(x) and (x >= 0.0 if allow_zero else x > 0.0)
    if not ok:
        want = "a finite number >= 0" if allow_zero else "a finite number > 0"
        raise InputError([Problem(name, f"expected {want}, got {value!r}", value)])
    return x


def dugoff(cornering_stiffness: float, longitudinal_stiffness: float, friction: float,
           friction_speed_decay: float = 0.0, unloaded_radius: float = 0.3,
           vertical_stiffness: float = 2.0e5, relaxation_length_x: float = 0.3,
           relaxation_length_y: float = 0.5, pneumatic_trail: float = 0.0,
           nominal_load: float = DEFAULT_NOMINAL_LOAD) -> TireModel:
    """A Dugoff tire.

    cornering_stiffness [N/rad] and longitudinal_stiffness [N per unit slip], positive;
    friction peak mu0 [-]; friction_speed_decay A_s [s/m] in mu = mu0 (1 - A_s v_s);
    unloaded_radius [m]; vertical_stiffness [N/m]; relaxation lengths [m];
    pneumatic_trail t0 [m] at small slip (0: no aligning moment); nominal_load [N].
    """
    vals = dict(
        cornering_stiffness=_positive("cornering_stiffness", cornering_stiffness),
        longitudinal_stiffness=_positive("longitudinal_stiffness", longitudinal_stiffness),
        friction=_positive("friction", friction),
        friction_speed_decay=_positive("friction_speed_decay", friction_speed_decay, True),
        pneumatic_trail=_positive("pneumatic_trail", pneumatic_trail, True),
        unloaded_radius=_positive("unloaded_radius", unloaded_radius),
        vertical_stiffness=_positive("vertical_stiffness", vertical_stiffness),
        relaxation_length_x=_positive("relaxation_length_x", relaxation_length_x),
        relaxation_length_y=_positive("relaxation_length_y", relaxation_length_y),
    )
    return TireModel(TIRE_DUGOFF, "dugoff", pack_dugoff(**vals), vals["unloaded_radius"],
                     _positive("nominal_load", nominal_load), DEFAULT_REFERENCE_SPEED, 0.0,
                     "Dugoff, Fancher & Segel 1970")


def _coeffs(name: str, given, default, n: int) -> tuple:
    if given is None:
        return tuple(default)
    try:
        vals = tuple(float(x) for x in given)
    except (TypeError, ValueError):
        raise InputError([Problem(name, f"expected {n} numbers, got {given!r}", given)]) from None
    if len(vals) != n or not all(math.isfinite(x) for x in vals):
        raise InputError([Problem(name, f"expected {n} finite numbers ({name}0..{name}{n - 1}), "
                                        f"got {len(vals)} values {list(vals)}", given)])
    return vals


def pacejka89(a=None, b=None, c=None, unloaded_radius: float = 0.3,
              vertical_stiffness: float = 2.0e5, relaxation_length_x: float = 0.3,
              relaxation_length_y: float = 0.5,
              nominal_load: float = DEFAULT_NOMINAL_LOAD) -> TireModel:
    """A Pacejka '89 tire; ``a`` (14), ``b`` (9), ``c`` (14) coefficients, None = 1987 set.

    Coefficients use the paper's units (Fz in kN, slip in %, angles in deg);
    unloaded_radius [m], vertical_stiffness [N/m], relaxation lengths [m], nominal_load [N].
    """
    aa = _coeffs("a", a, A_1987, N_A)
    bb = _coeffs("b", b, B_1987, N_B)
    cc = _coeffs("c", c, C_1987, N_C)
    p = pack_pacejka89(aa, bb, cc, _positive("unloaded_radius", unloaded_radius),
                       _positive("vertical_stiffness", vertical_stiffness),
                       _positive("relaxation_length_x", relaxation_length_x),
                       _positive("relaxation_length_y", relaxation_length_y))
    src = "Bakker, Nyborg & Pacejka 1987 (SAE 870421)" if (a, b, c) == (None, None, None) \
        else "user coefficients"
    return TireModel(TIRE_PACEJKA89, "pacejka89", p, float(unloaded_radius),
                     _positive("nominal_load", nominal_load), DEFAULT_REFERENCE_SPEED, 0.0, src)


def load_tir(path) -> TireModel:
    """Read a Magic Formula ``.tir`` file into a :class:`TireModel`."""
    path = Path(path)
    if not path.is_file():
        raise InputError([Problem("tir_file", f"no such file: {str(path)!r}", str(path))])
    p, nom, side = _read_tir_of(path)
    return TireModel(TIRE_MF, "mf", p.copy(), float(nom["UNLOADED_RADIUS"]),
                     float(nom["FNOMIN"]), float(nom["LONGVL"]),
                     float(nom.get("INFLPRES") or nom.get("NOMPRES") or 0.0), str(path), side)


def tir_nominal(path) -> dict:
    """The nominal values of a ``.tir`` file (:func:`vdlab.model.tires.mf61.mf_nominal`), read once per version
    of the file as :func:`load_tir` reads it."""
    path = Path(path)
    if not path.is_file():  # read_tir says what is wrong with it
        from vdlab.io.tir import read_tir
        from vdlab.model.tires.mf61 import mf_nominal

        return mf_nominal(read_tir(path))
    return dict(_read_tir_of(path)[1])


def _read_tir_of(path: Path):
    """:func:`_read_tir_cached` of the regular file ``path``, keyed by its resolved path and its stamp."""
    st = path.stat()
    return _read_tir_cached(str(path.resolve()), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=64)
def _read_tir_cached(path: str, mtime_ns: int, size: int):
    """The packed coefficients and nominal values of a ``.tir`` file, read once per version of the file
    (every run packs its vehicle's tires again)."""
    from vdlab.io.tir import read_tir
    from vdlab.model.tires.mf61 import mf_nominal, pack_mf

    tir = read_tir(path)
    return pack_mf(tir), mf_nominal(tir), tire_side(tir)


def tire_side(tir) -> str:
    """The side a ``.tir`` tire was measured on, ``[MODEL] TYRESIDE``: "left" or "right"; the MF-Tyre
    default LEFT when the key is absent. The vehicle mirrors the tire on the other side."""
    raw = tir.get("MODEL", "TYRESIDE")
    side = "left" if raw is None else str(raw).strip().strip("'\"").lower()
    if side not in ("left", "right"):
        raise InputError([Problem("[MODEL] TYRESIDE", f"got {raw!r}, expected 'LEFT' or 'RIGHT'", raw)],
                         source=tir.path)
    return side


def from_params(tire_params, base_dir) -> TireModel:
    """Build the tire of a vehicle's tire section (``TireParams``, SI values).

    ``base_dir`` is the folder of the vehicle file; ``tir_file`` is relative to it.
    """
    tp = tire_params
    model = getattr(tp, "model", None)
    if model in ("dugoff", "pacejka89"):
        common = dict(unloaded_radius=tp.unloaded_radius,
                      vertical_stiffness=tp.vertical_stiffness,
                      relaxation_length_x=tp.relaxation_length_x,
                      relaxation_length_y=tp.relaxation_length_y)
    if model == "dugoff":
        if tp.friction is None:
            raise InputError([Problem("tire.friction", "the dugoff model needs a peak friction "
                                                       "coefficient, got None", None)])
        return dugoff(tp.cornering_stiffness, tp.longitudinal_stiffness, tp.friction,
                      friction_speed_decay=tp.friction_speed_decay or 0.0, **common)
    if model == "pacejka89":
        try:
            return pacejka89(tp.pacejka_a, tp.pacejka_b, tp.pacejka_c, **common)
        except InputError as err:
            names = {"a": "tire.pacejka_a", "b": "tire.pacejka_b", "c": "tire.pacejka_c"}
            raise InputError([Problem(names.get(pr.path, "tire." + pr.path), pr.message, pr.value)
                              for pr in err.problems]) from None
    if model == "mf":
        if not tp.tir_file:
            raise InputError([Problem("tire.tir_file", "the mf model needs a .tir file, got None",
                                      None)])
        path = Path(tp.tir_file)
        if not path.is_absolute():
            path = Path(base_dir) / path
        try:
            return load_tir(path)
        except InputError as err:
            raise InputError([Problem("tire.tir_file", pr.message, pr.value)
                              for pr in err.problems]) from None
    raise InputError([Problem("tire.model", f"unknown tire model {model!r}; valid names: "
                                            f"{sorted(TIRE_MODEL_NAMES.values())}", model)])


def _array(name: str, value, check_negative: bool = False) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError([Problem(name, f"expected numbers, got {value!r}", value)]) from None
    bad = ~np.isfinite(arr)
    if check_negative:
        bad |= arr < 0.0
    if bad.any():
        first = arr[bad].flat[0]
        want = "finite values >= 0" if check_negative else "finite values"
        raise InputError([Problem(name, f"expected {want}, got {first!r}"
                                        f" ({int(bad.sum())} bad of {arr.size})", first)])
    return arr


def evaluate(tire: TireModel, fz, kappa, alpha, gamma=0.0, vx=None, omega=None,
             pressure=None, mu=1.0) -> TireForces:
    """Steady-state tire forces, vectorised with NumPy broadcasting.

    fz vertical load [N] (>= 0; zero load gives zero force), kappa [-], alpha [rad],
    gamma [rad], vx wheel-centre speed [m/s] (default: the tire's reference speed),
    omega spin [rad/s] (default: (vx + kappa |vx|) / unloaded_radius), pressure [Pa]
    (default: the tire's), mu road-friction scale [-].
    """
    if not isinstance(tire, TireModel):
        raise InputError([Problem("tire", f"expected a TireModel, got {type(tire).__name__}",
                                  tire)])
    fz_a = _array("fz", fz, check_negative=True)
    ka = _array("kappa", kappa)
    al = _array("alpha", alpha)
    ga = _array("gamma", gamma)
    vxa = _array("vx", tire.reference_speed if vx is None else vx)
    pr = _array("pressure", tire.pressure if pressure is None else pressure, True)
    mua = _array("mu", mu, check_negative=True)
    om = None if omega is None else _array("omega", omega)
    try:
        parts = [fz_a, ka, al, ga, vxa, pr, mua] + ([] if om is None else [om])
        shape = np.broadcast_shapes(*(x.shape for x in parts))
    except ValueError:
        raise InputError([Problem("evaluate", "input shapes do not broadcast: " + ", ".join(
            f"{n}{x.shape}" for n, x in zip(("fz", "kappa", "alpha", "gamma", "vx", "pressure",
                                             "mu", "omega"), parts)), None)]) from None
    # fresh writeable copies, and read-only coefficients as the vehicle loop holds them: one compiled
    # signature of the kernel for every call, whichever inputs were broadcast
    flat = [np.array(np.broadcast_to(x, shape), dtype=np.float64).ravel() for x in parts]
    if om is None:
        # free rolling plus slip: omega Re = vx - v_sx = vx + kappa |vx| (forwards and backwards), Re ~ R0 here
        flat.append((flat[4] + flat[1] * np.abs(flat[4])) / tire.unloaded_radius)
    fz_f, k_f, a_f, g_f, vx_f, p_f, mu_f, om_f = flat
    res = _kernel.tire_evaluate(tire.model_id, coefficients(tire.p), fz_f, k_f, a_f, g_f, vx_f, om_f,
                                p_f, mu_f)
    if not np.isfinite(res).all():
        i = int(np.argwhere(~np.isfinite(res).all(axis=1))[0, 0])
        raise InputError([Problem("evaluate", "outside the tire model's domain at "
                                  f"fz={fz_f[i]}, kappa={k_f[i]}, alpha={a_f[i]}, "
                                  f"gamma={g_f[i]}, vx={vx_f[i]}", None)])

    def col(j):
        out = res[:, j].reshape(shape)
        out.setflags(write=False)
        return out

    return TireForces(col(OUT_FX), col(OUT_FY), col(OUT_MZ), col(OUT_MX), col(OUT_MY),
                      col(OUT_KXK), col(OUT_KYA), col(OUT_MUX), col(OUT_MUY), col(OUT_TRAIL),
                      col(OUT_RE), col(OUT_SIGMA_X), col(OUT_SIGMA_Y))


def characteristics(tire: TireModel, loads) -> Characteristics:
    """Peak friction, slip at the peak and slip stiffnesses at each load [N].

    Peaks are the numeric maxima of |F|/Fz over kappa in [0, 1] (step 0.0025,
    driving side) and alpha in [0, 30] deg (step 0.025 deg); stiffnesses are central differences at
    zero slip (h = 1e-5), at the reference speed, zero camber and mu = 1.
    """
    fz = _array("loads", loads, check_negative=True).ravel()
    if fz.size == 0 or (fz <= 0).any():
        raise InputError([Problem("loads", f"expected loads > 0 N, got {list(fz)}", list(fz))])
    kap = np.linspace(0.0, 1.0, 401)
    alp = np.radians(np.linspace(0.0, 30.0, 1201))
    fx = evaluate(tire, fz[:, None], kap[None, :], 0.0).fx
    fy = evaluate(tire, fz[:, None], 0.0, alp[None, :]).fy
    ix = np.argmax(np.abs(fx), axis=1)
    iy = np.argmax(np.abs(fy), axis=1)
    rows = np.arange(fz.size)
    h = STIFFNESS_STEP
    dfx = evaluate(tire, fz[:, None], np.array([-h, h]), 0.0).fx
    return Characteristics(
        loads=fz,
        mu_x=np.abs(fx[rows, ix]) / fz,
        mu_y=np.abs(fy[rows, iy]) / fz,
        kappa_peak=kap[ix],
        alpha_peak=alp[iy],
        slip_stiffness=(dfx[:, 1] - dfx[:, 0]) / (2 * h),
        cornering_stiffness=cornering_stiffness(tire, fz),
    )


STIFFNESS_STEP = 1e-5  # slip step of the central differences at zero slip [-, rad]


def cornering_stiffness(tire: TireModel, loads) -> np.ndarray:
    """Cornering stiffness -dFy/dα at zero slip [N/rad] at each load [N]: the central difference of
    :func:`characteristics` (same step, reference speed, zero camber, mu = 1) without its peak search, for
    callers that need only the stiffness (the linear single-track model of every packed ESC car)."""
    fz = _array("loads", loads, check_negative=True).ravel()
    h = STIFFNESS_STEP
    dfy = evaluate(tire, fz[:, None], 0.0, np.array([-h, h])).fy
    return -(dfy[:, 1] - dfy[:, 0]) / (2 * h)
