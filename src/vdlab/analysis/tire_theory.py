"""Tire characteristics of a vehicle's tires at its own loads.

Built on the tire API :mod:`vdlab.tires` (``from_params``, ``evaluate``,
``characteristics``); this module only chooses the loads and slips a course
needs. Sources: Pacejka, *Tire and Vehicle Dynamics*, ch. 1 (characteristic
curves, cornering and slip stiffness, peak friction) and §4.3 (combined
slip); Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 10 (cornering
stiffness and its coefficient C/Fz, the friction ellipse).

Signs are the tire API's (ISO-W): a positive slip angle gives a negative Fy;
stiffnesses are reported positive.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.analysis import check_array, check_choice
from vdlab.errors import InputError, Problem

__all__ = ["AxleTire", "TireCurves", "CombinedSlip", "WHEELS", "vehicle_tire", "axle_tires", "tire_curves",
           "combined_slip"]

WHEELS = ("fl", "fr", "rl", "rr")


@dataclass(frozen=True)
class AxleTire:
    """One axle's tire at its static wheel load.

    axle 'front'/'rear'; model name; load [N] per wheel; cornering_stiffness [N/rad] and
    slip_stiffness [N] per tire; cornering_coefficient C/Fz [1/rad]; mu_x, mu_y peak [-];
    kappa_peak [-] and alpha_peak [rad] where the peaks occur.
    """

    axle: str
    model: str
    load: float
    cornering_stiffness: float
    slip_stiffness: float
    cornering_coefficient: float
    mu_x: float
    mu_y: float
    kappa_peak: float
    alpha_peak: float


@dataclass(frozen=True)
class TireCurves:
    """Pure-slip curves of one tire: loads [N] (rows), kappa [-], alpha [rad] (columns);
    fx [N] vs kappa, fy [N] and mz [N m] vs alpha, per load."""

    wheel: str
    loads: np.ndarray
    kappa: np.ndarray
    alpha: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray


@dataclass(frozen=True)
class CombinedSlip:
    """Combined-slip forces of one tire at one load: load [N]; alpha [rad] (rows), kappa [-] (columns);
    fx, fy [N] per (alpha, kappa); fx_peak, fy_peak [N] the pure-slip peaks mu_x Fz and mu_y Fz, the
    semi-axes of the friction ellipse (fx/fx_peak)² + (fy/fy_peak)² = 1."""

    wheel: str
    load: float
    alpha: np.ndarray
    kappa: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    fx_peak: float
    fy_peak: float


def vehicle_tire(vehicle, wheel: str):
    """The :class:`vdlab.tires.TireModel` of ``wheel`` ('fl', 'fr', 'rl', 'rr')."""
    from vdlab import tires

    check_choice("wheel", wheel, WHEELS)
    return tires.from_params(vehicle.data.tire.corner(wheel), vehicle.base_dir)


def axle_tires(vehicle) -> tuple[AxleTire, AxleTire]:
    """Front and rear tire characteristics at the static wheel loads (left wheels of each axle)."""
    from vdlab import tires

    loads = vehicle.derived.static_wheel_loads
    out = []
    for axle, wheel, fz in (("front", "fl", loads[0]), ("rear", "rl", loads[2])):
        tire = vehicle_tire(vehicle, wheel)
        c = tires.characteristics(tire, [fz])
        ca = float(c.cornering_stiffness[0])
        out.append(AxleTire(axle=axle, model=tire.name, load=float(fz), cornering_stiffness=ca,
                            slip_stiffness=float(c.slip_stiffness[0]),
                            cornering_coefficient=ca / fz,  # Gillespie ch. 10, CC = Cα / Fz
                            mu_x=float(c.mu_x[0]), mu_y=float(c.mu_y[0]), kappa_peak=float(c.kappa_peak[0]),
                            alpha_peak=float(c.alpha_peak[0])))
    return out[0], out[1]


def tire_curves(vehicle, wheel: str = "fl", loads=None, kappa=None, alpha=None) -> TireCurves:
    """Fx(κ), Fy(α), Mz(α) of ``wheel`` at ``loads`` [N] (default: 0.5, 1, 1.5 × its static load)."""
    from vdlab import tires

    tire = vehicle_tire(vehicle, wheel)
    static = vehicle.derived.static_wheel_loads[WHEELS.index(wheel)]
    fz = check_array("loads", np.array([0.5, 1.0, 1.5]) * static if loads is None else loads,
                     minimum=0.0, strict=True).ravel()
    k = check_array("kappa", np.linspace(-0.5, 0.5, 201) if kappa is None else kappa).ravel()
    a = check_array("alpha", np.radians(np.linspace(-15, 15, 201)) if alpha is None else alpha).ravel()
    fx = tires.evaluate(tire, fz[:, None], k[None, :], 0.0).fx
    lat = tires.evaluate(tire, fz[:, None], 0.0, a[None, :])
    return TireCurves(wheel=wheel, loads=fz, kappa=k, alpha=a, fx=np.asarray(fx), fy=np.asarray(lat.fy),
                      mz=np.asarray(lat.mz))


def combined_slip(vehicle, wheel: str = "fl", load=None, alpha=None, kappa=None) -> CombinedSlip:
    """Fx and Fy of ``wheel`` under combined slip at ``load`` [N] (default: its static load), for each slip
    angle ``alpha`` [rad] (default 1, 2, 4, 8 deg) over the longitudinal slip ``kappa`` [-] (default -1, the
    locked wheel, to +1, spinning), with the friction ellipse of its pure-slip peaks (Gillespie ch. 10)."""
    from vdlab import tires

    tire = vehicle_tire(vehicle, wheel)
    if load is None:
        fz = float(vehicle.derived.static_wheel_loads[WHEELS.index(wheel)])
    else:
        given = check_array("load", load, minimum=0.0, strict=True)
        if given.size != 1:
            raise InputError([Problem("load", f"expected one load [N], got {given.size}", load)])
        fz = float(given.ravel()[0])
    a = check_array("alpha", np.radians([1.0, 2.0, 4.0, 8.0]) if alpha is None else alpha).ravel()
    k = check_array("kappa", np.linspace(-1.0, 1.0, 401) if kappa is None else kappa).ravel()
    f = tires.evaluate(tire, fz, k[None, :], a[:, None])
    peaks = tires.characteristics(tire, [fz])
    return CombinedSlip(wheel=wheel, load=fz, alpha=a, kappa=k, fx=np.asarray(f.fx), fy=np.asarray(f.fy),
                        fx_peak=float(peaks.mu_x[0]) * fz, fy_peak=float(peaks.mu_y[0]) * fz)
