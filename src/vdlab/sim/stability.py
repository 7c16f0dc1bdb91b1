"""Will a run's integration be stable, what limits its step, and is a finished run physical?

Explicit methods are stable while every eigenvalue lambda of the model's Jacobian gives z = lambda dt inside
the method's stability region: |R(z)| <= 1 with R(z) = 1 + z b^T (I - z A)^-1 1 for a Runge-Kutta tableau,
the roots of zeta^3 - zeta^2 = z (23 zeta^2 - 16 zeta + 5) / 12 inside the unit circle for Adams-Bashforth 3
(Hairer & Wanner, *Solving ODEs II*, §IV.2 and §V.1). The Jacobian is a finite-difference one of the compiled
right-hand side at the initial state; its fastest modes name the parameters that make a vehicle stiff (a tire
vertical stiffness of 1e12 N/m, a 1 kg car, dampers in kN s/m instead of N s/m), and the step that would
integrate it.

The check runs before a run (:func:`check_step`); a run that blows up anyway (a mode that only appears later,
on a bump stop, say) stops as "numerical divergence" when an acceleration passes ``DIVERGED_ACCELERATION``
(100 g: no vehicle motion comes near it) and gets the same diagnosis (:func:`divergence_hint`).
:func:`range_warnings` flags quantities of a finished run outside their physical range.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from vdlab.cache import remembered
from vdlab.errors import Problem
from vdlab.model.derivatives import W_DT, W_OMEGA_EPS, new_work, rhs
from vdlab.model.state import (N_STATE, X_ENGINE_SPEED, X_OMEGA, X_P, X_PITCH, X_Q, X_R, X_ROLL, X_TIRE_U,
                               X_TIRE_V, X_U, X_V, X_W, X_Z, X_ZU, X_ZU_DOT)

__all__ = ["jacobian", "modes", "stability_limit", "check_step", "divergence_hint", "range_warnings",
           "typical_range_warnings", "DIVERGED_ACCELERATION"]

from vdlab.sim.loop import DIVERGED_ACCELERATION  # noqa: E402 (100 g: beyond it a run has diverged)
WHEELS = ("fl", "fr", "rl", "rr")


def jacobian(model, x, u_in, dt=1e-3, road=None) -> np.ndarray:
    """The rhs Jacobian [N_STATE, N_STATE] at state ``x`` and inputs ``u_in`` (brakes released: the friction
    band of a held wheel is sized to the step and handled by the loop itself)."""
    from vdlab.model.brakes import brake_speed_band
    from vdlab.model.pack import P_BRAKE_CAPACITY, P_WHEEL_INERTIA
    from vdlab.sim.inputs import IN_BRAKE

    u = np.array(u_in, dtype=float)
    u[IN_BRAKE] = 0.0
    eps = np.array([brake_speed_band(max(model.P[P_BRAKE_CAPACITY + i], 1.0), model.P[P_WHEEL_INERTIA + i], dt)
                    for i in range(4)])
    # forward differences of the compiled rhs, called from here (a compiled loop over it would compile
    # another copy of the whole right-hand side)
    road = model.road if road is None else road
    work = new_work(model.tire_p)
    work[W_DT] = dt
    work[W_OMEGA_EPS:W_OMEGA_EPS + 4] = eps
    mode = np.zeros(4, dtype=np.int64)
    x = np.array(x, dtype=float)
    f0, f1 = np.zeros(N_STATE), np.zeros(N_STATE)
    args = (model.P, model.tire_model, model.tire_p, model.tables, road, mode, work)
    rhs(0.0, x, u, *args, f0)
    out = np.zeros((N_STATE, N_STATE))
    for j in range(N_STATE):
        h = 1e-6 * max(1.0, abs(x[j]))
        xp = x.copy()
        xp[j] += h
        rhs(0.0, xp, u, *args, f1)
        out[:, j] = (f1 - f0) / h
    return out


def _rolling(model, x):
    """The state ``x`` rolling forwards at no less than the low-speed limit: at rest the tire and brake
    models switch on the direction of travel (a sign, a friction band) that the loop handles itself and
    that a linearization cannot; the masses, springs and dampers that set the fast modes are the same."""
    from vdlab.model.pack import P_LOWSPEED_LIMIT, P_UNLOADED_RADIUS

    v_low = model.P[P_LOWSPEED_LIMIT]
    x = np.array(x, dtype=float)
    if abs(x[X_U]) < v_low:
        x[X_U] = v_low
        for i in range(4):
            x[X_OMEGA + i] = v_low / model.P[P_UNLOADED_RADIUS + i]
    return x


def modes(model, x, u_in, dt=1e-3, road=None, J=None):
    """Eigenvalues [1/s] of the Jacobian, fastest first, and for each the state that dominates its vector
    (at a start below the low-speed limit, of the same state rolling at that limit: :func:`_rolling`;
    ``J``: that Jacobian where the caller has it)."""
    J = jacobian(model, _rolling(model, x), u_in, dt, road) if J is None else J
    if not np.all(np.isfinite(J)):
        return np.array([complex(math.inf)]), np.array([int(np.argmax(~np.isfinite(J).all(axis=0)))])
    values, vectors = np.linalg.eig(J)
    order = np.argsort(-np.abs(values))
    return values[order], np.argmax(np.abs(vectors[:, order]), axis=0)


def _growth(method: str, z: np.ndarray) -> np.ndarray:
    """|amplification| of ``method`` at the points z = lambda dt (<= 1: stable)."""
    if method == "ab3":
        # zeta^3 - (1 + 23 z / 12) zeta^2 + (16 z / 12) zeta - 5 z / 12 = 0 (AB3 characteristic polynomial):
        # its roots are the eigenvalues of the companion matrices, all points at once
        zf = np.asarray(z, dtype=complex).ravel()
        companion = np.zeros((zf.size, 3, 3), dtype=complex)
        companion[:, 0, 0] = 1.0 + 23.0 * zf / 12.0
        companion[:, 0, 1] = -16.0 * zf / 12.0
        companion[:, 0, 2] = 5.0 * zf / 12.0
        companion[:, 1, 0] = companion[:, 2, 1] = 1.0
        return np.abs(np.linalg.eigvals(companion)).max(axis=1).reshape(np.shape(z))
    from vdlab.sim.integrators import TABLEAUS

    tab = TABLEAUS[method]
    s = tab.b.shape[0]
    # R(z) = 1 + sum_k z^k b^T A^(k-1) 1 (explicit: A is nilpotent, the series stops at k = s)
    r = np.ones(z.shape, dtype=complex)
    vec = np.ones(s)
    for k in range(1, s + 1):
        r = r + z ** k * float(tab.b @ vec)
        vec = tab.A @ vec
    return np.abs(r)


GROWTH_MARGIN = 0.01  # a step amplifies a mode by more than its exact growth e^z plus this: it blows up


def _unstable(method: str, z: np.ndarray) -> np.ndarray:
    """Points z = lambda dt where ``method`` amplifies a mode beyond both 1 and the exact growth |e^z| by more
    than ``GROWTH_MARGIN`` per step (a physically unstable mode, Re(lambda) > 0, grows anyway: not flagged)."""
    growth = _growth(method, z)
    return (growth > 1.0 + GROWTH_MARGIN) & (growth > np.abs(np.exp(z)) + GROWTH_MARGIN)


def _failing(method: str, z: np.ndarray) -> np.ndarray:
    """Points z = lambda dt that fail a step: not finite, or :func:`_unstable`."""
    finite = np.isfinite(z)
    return ~finite | _unstable(method, np.where(finite, z, 0.0))


def stability_limit(method: str, eigenvalues) -> float:
    """The longest step [s] for which ``method`` is stable on all ``eigenvalues`` (inf: none limits it)."""
    lam = np.asarray(eigenvalues, dtype=complex)
    lam = lam[np.abs(lam) > 1e-9]
    if lam.size == 0:
        return math.inf
    if not np.all(np.isfinite(lam)):
        return 0.0
    lo, hi = 0.0, 10.0 / np.abs(lam).max()
    for _ in range(60):  # bisection on dt: the regions are star-shaped enough along each ray for this
        mid = 0.5 * (lo + hi)
        if not np.any(_unstable(method, lam * mid)):
            lo = mid
        else:
            hi = mid
    return lo


def _state_meaning(k: int) -> str:
    """What a state's mode is, and which parameters set it."""
    def wheel(base):
        w = WHEELS[k - base]
        return w, "front" if w[0] == "f" else "rear"
    if X_ZU <= k < X_ZU + 4 or X_ZU_DOT <= k < X_ZU_DOT + 4:
        w, axle = wheel(X_ZU if k < X_ZU_DOT else X_ZU_DOT)
        return (f"the {w.upper()} wheel's hop on its tire (tire.{axle}.vertical_stiffness, "
                f"general.unsprung_mass_{axle}, the {axle} damper curve)")
    if X_OMEGA <= k < X_OMEGA + 4:
        w, axle = wheel(X_OMEGA)
        return f"the {w.upper()} wheel's spin on its tire's slip stiffness (tire.{axle}.wheel_inertia, the tire)"
    if X_TIRE_U <= k < X_TIRE_V + 4:
        w, axle = wheel(X_TIRE_U if k < X_TIRE_V else X_TIRE_V)
        return f"the {w.upper()} tire's relaxation (tire.{axle}.relaxation_length_x / _y)"
    if k in (X_Z, X_W, X_ROLL, X_P, X_PITCH, X_Q):
        return ("the body's heave, roll or pitch on the suspension (general.mass, the inertias, "
                "suspension spring_rate and damper curves, anti-roll bars)")
    if k in (X_U, X_V, X_R):
        return "the body's planar motion on the tires (general.mass, general.yaw_inertia, the tires)"
    if k == X_ENGINE_SPEED:
        return "the engine's spin on the clutch (engine.inertia, transmission.clutch_capacity)"
    return "a driver or actuator state"


def check_step(model, x0, u0, dt: float, method: str, road=None) -> Problem | None:
    """A Problem naming the stiff mode when ``method`` at ``dt`` [s] is unstable on the model at (x0, u0)."""
    J = jacobian(model, _rolling(model, x0), u0, dt, road)
    if np.all(np.isfinite(J)):  # the eigenvalues alone decide; the vectors only name the mode of a failure
        z = np.linalg.eigvals(J) * dt
        if not np.any(_failing(method, z)):
            return None
    values, states = modes(model, x0, u0, dt, road, J)
    z = values * dt
    bad = np.flatnonzero(_failing(method, z))
    if bad.size == 0:  # eigvals and eig disagree in the last bits at the very edge of the region: stable
        return None
    k = int(bad[0])
    limit = stability_limit(method, values)
    lam = values[k]
    rate = f"{abs(lam):.3g} 1/s" if np.isfinite(lam) else "unbounded"
    advice = (f"use dt <= {limit:.3g} s (or a method with a larger stability region, e.g. 'rk4')"
              if limit > 0 else "the model's rates are not finite at the start")
    return Problem("dt", f"dt = {dt:g} s is beyond the stability limit of '{method}' for this vehicle: its "
                   f"fastest mode ({rate}) is {_state_meaning(int(states[k]))}; {advice}, or check those "
                   "parameters", dt)


def divergence_hint(model, x0, u0, dt: float, road=None) -> str:
    """The fastest mode of the model at its start, and the step it needs, as one sentence."""
    values, states = modes(model, x0, u0, dt, road)
    lam = values[0]
    if not np.isfinite(lam):
        return "the model's rates are not finite at the start"
    return (f"the fastest mode at the start ({abs(lam):.3g} 1/s) is {_state_meaning(int(states[0]))}; "
            f"RK4 would need dt <= {stability_limit('rk4', values):.3g} s")


# quantities of a finished run and their physical range: (channel, low, high, unit, what)
def range_warnings(result, vehicle) -> list[str]:
    """Warnings for a run that ended with quantities outside their physical range, and for parameters of the
    vehicle outside their typical range (``vdlab check`` accepts them; results may not mean much)."""
    warnings = []
    eng = vehicle.data.engine
    rpm = 30.0 / math.pi
    def column(name):  # the recorded values of one channel, without building the DataFrame
        return result.data[:, result._index(name)]

    if "engine_speed" in result.names and len(result) and eng is not None:
        w = column("engine_speed")
        if w.max() > 1.1 * eng.max_speed:
            warnings.append(f"the engine reached {w.max() * rpm:.0f} rpm, beyond its limit of "
                            f"{eng.max_speed * rpm:.0f} rpm (the gear or the throttle input over-revs it)")
        if w.min() < -0.05 * eng.idle_speed:
            warnings.append(f"the engine turned backwards, down to {w.min() * rpm:.0f} rpm (the wheels drove it "
                            "through a gear against their direction, e.g. a reverse gear while rolling forwards)")
    if len(result):
        for name in ("ax", "ay"):
            if name in result.names:
                peak = float(np.abs(column(name)).max())
                if peak > 3.0 * 9.81:
                    warnings.append(f"|{name}| reached {peak:.3g} m/s² ({peak / 9.81:.1f} g), beyond what tires "
                                    "give a road vehicle")
    return warnings + typical_range_warnings(vehicle)


TYPICAL_SPANS = 3.0  # a value further than this many typical-range widths outside the range gets a warning


@functools.lru_cache(maxsize=1)
def _declared() -> dict:
    """Every declared parameter by its path (the declarations do not change while the process runs)."""
    from vdlab.params.schema import iter_parameters

    return {p.path: p for p in iter_parameters()}


def typical_range_warnings(vehicle) -> list[str]:
    """One warning per parameter far outside the typical range its declaration gives (a drag coefficient of
    320, a spring of 3 N/m): valid input, but not a road vehicle, so its results say little."""
    # found once per vehicle content: every run of a vehicle ends with them, and they walk all its parameters
    return list(remembered(_TYPICAL_WARNINGS, vehicle.fingerprint, lambda: _typical_range_warnings(vehicle), 32))


_TYPICAL_WARNINGS: dict = {}


def _typical_range_warnings(vehicle) -> tuple[str, ...]:
    declared = _declared()
    out = []
    for path, value in vehicle.flat().items():
        parts = path.split(".")
        if len(parts) == 3 and parts[0] in ("suspension", "tire") and parts[1] in WHEELS:
            parts[1] = "front" if parts[1][0] == "f" else "rear"
        info = declared.get(".".join(parts))
        if info is None or not info.typical or info.is_curve or isinstance(value, bool) \
                or not isinstance(value, (int, float)):
            continue
        lo, hi = info.typical
        span = TYPICAL_SPANS * (hi - lo)
        if not lo - span <= value <= hi + span:
            unit = f" {info.unit}" if info.unit and info.unit != "1" else ""
            out.append(f"{path} = {value:g}{unit} is far outside its typical range {lo:g} to {hi:g}{unit}")
    return tuple(out)
