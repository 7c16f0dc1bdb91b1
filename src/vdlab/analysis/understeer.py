"""The understeer gradient with the effects the linear bicycle model leaves out, term by term.

Sources: Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6 (the
understeer gradient as a sum of contributions: cornering stiffness, camber
thrust and roll camber, roll steer, lateral load transfer with load-sensitive
tires, aligning torque); Milliken & Milliken, *Race Car Vehicle Dynamics*,
ch. 5 and 7 (pneumatic trail and the aligning moment in the yaw balance) and
ch. 16-18 (tire compliance in the roll rate); Pacejka, *Tire and Vehicle
Dynamics*, 3rd ed., ch. 1 and 3 (camber thrust and the tire's load
sensitivity).

A steady turn at small lateral acceleration a_y, everything per unit a_y.
Unknowns: the axle slip angles A_f, A_r (bicycle sign, side force = C A);
then δ − L/R = (A_f − A_r) a_y and U = A_f − A_r (Gillespie ch. 6). Each
wheel's tire is the vehicle's own tire kernel, linearised at its static
load F_z0 and inclination γ0 (the slopes by central differences):

    Fy_w = C_w A + (∂Fy/∂γ)_w φ' + (∂Fy/∂Fz)_w s λ,
    Mz_w = N_w A + (∂Mz/∂γ)_w φ' + (∂Mz/∂Fz)_w s λ

(s = −1 inner, +1 outer wheel; φ' the roll gradient, :mod:`vdlab.analysis.roll`;
λ the load moved to the outer wheel per a_y). Balance about the CG:
Y_f + Y_r = m and l1 Y_f − l2 Y_r + Σ Mz + M_rr = 0. The terms
(:data:`TERMS`, switched on in this order for the breakdown):

``cornering``
    C_w at zero camber (:func:`vdlab.analysis.lateral.cornering_stiffness`):
    U = m/L (l2/C_f − l1/C_r), the classic bicycle model.
``static_camber``
    the tires are linearised at their static inclination γ0 (the model's
    wheels keep it): C_w and every slope at γ0 instead of 0.
``aligning``
    the aligning moment of the slip force N_w A = −t C_w A (t the pneumatic
    trail) in the yaw balance: the front's moment turns the car out of the
    turn (Milliken ch. 5; Gillespie's aligning-torque understeer).
``roll_camber``
    the wheel keeps the body's camber (100 % roll camber): γ = γ0 + φ, camber
    thrust (∂Fy/∂γ) φ' and camber moment (∂Mz/∂γ) φ' (Gillespie ch. 6).
``load_transfer``
    the lateral load transfer λ changes each tire's force at the same slip:
    first order through (∂Fy/∂Fz, ∂Mz/∂Fz) at γ0 (left and right have opposite
    inclinations); at a_y > 0 also through the degressive C(Fz) (two wheels at
    F_z0 ± λ a_y carry less than 2 C(F_z0); Gillespie ch. 6, load sensitivity).
``compliance``
    the tires' vertical compliance in series with the springs in roll: a
    larger roll gradient (more roll camber) and another front/rear split of
    the transfer (:mod:`vdlab.analysis.roll`). Off: rigid tires.
``camber_gain``
    the camber curve against wheel travel (:mod:`vdlab.model.kinematics`): in
    the suspension roll φ_s' = φ' − λ t/K_t per a_y (the body roll less the
    tires' own, K_t = k_t t²/2; φ' without 'compliance') the wheels travel
    ∓ t φ_s'/2 and both lean by camber_gain t φ_s'/2 besides the body's φ':
    camber thrust and moment as in 'roll_camber' (Milliken ch. 7, Gillespie
    ch. 6: roll camber = body roll + camber change with travel).
``roll_steer``
    the toe curve against wheel travel: each wheel steers by
    δ' = bump_steer t φ_s'/2 to the left, which adds to its slip (A + δ'); alone
    it gives ΔU = (ε_f − ε_r) φ' with ε = −δ'/φ' (Gillespie ch. 6, roll steer,
    ε positive steering out of the turn).
``force_compliance``
    compliance steer and camber: each wheel steers by c_δF Fy + c_δM Mz and
    leans by −c_γF Fy − c_γM Mz (ISO-W) under its own forces per a_y (Gillespie ch. 6,
    lateral-force and aligning-torque compliance steer), found with the
    balances by the same fixed-point iteration.
``rolling_resistance`` (needs ``speed``)
    the rolling-resistance force f Fz of each tire (f = f0 + fv v²) with an
    open differential: the outer wheels lose more, a yaw moment −f t λ per axle.
``tractive_force`` (needs ``speed``)
    the front tires' longitudinal force (drag and rolling resistance, shared
    by the drive layout) turned by the steer angle δ = L/R + A_f − A_r: a side
    force Fx_f δ at the front axle.

λ depends on the axle forces (their roll-centre part), solved by fixed-point
iteration (a few steps: the roll-centre part is a small correction).

At ``lateral_acceleration`` a > 0 the gradient is the tangent d(δ − L/R)/da of
the same steady turn with the tires themselves instead of their slopes: each
wheel at its slip A, inclination γ0 + φ' a and load F_z0 ± λ a (the roll and
the transfer stay linear in a, as in the model), the two balances solved for
A_f, A_r at a ± 0.05 m/s². It holds the tire's nonlinearity in slip, load
and camber (together +10 to +15 % on U between a_y = 1 and 2 m/s² for the
front-driven cars); a → 0 gives the linear result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.analysis import check_nonnegative, check_positive
from vdlab.analysis.roll import load_transfer_per_ay, roll_gradient
from vdlab.cache import remembered
from vdlab.errors import InputError, Problem
from vdlab.params.derived import G

__all__ = ["TERMS", "DEFAULT_TERMS", "SPEED_TERMS", "UndersteerBreakdown", "check_terms", "axle_slips",
           "understeer_breakdown"]

TERMS = ("cornering", "static_camber", "aligning", "roll_camber", "load_transfer", "compliance", "camber_gain",
         "roll_steer", "force_compliance", "rolling_resistance", "tractive_force")
KC_TERMS = ("camber_gain", "roll_steer", "force_compliance")  # suspension kinematics and compliance
SPEED_TERMS = ("rolling_resistance", "tractive_force")  # these need the speed of the turn
DEFAULT_TERMS = tuple(t for t in TERMS if t not in SPEED_TERMS)
WHEELS = ("fl", "fr", "rl", "rr")
SIDES = (-1.0, 1.0, -1.0, 1.0)  # s: left wheels inner, right wheels outer in a left turn
STEP_SLIP = 1e-4  # rad: central-difference step of α and γ
STEP_LOAD = 1.0  # N: central-difference step of Fz
NONLINEAR_STEP = 0.05  # m/s²: half-step of the tangent d(δ − L/R)/da_y at a_y > 0
COMPLIANCE_ITERATIONS = 60  # fixed-point steps of a wheel's compliance angles (contraction c C < 0.5)


class _Kinematics:
    """Each wheel's K&C coefficients (schema: suspension section) and the axles' tire roll stiffness."""

    def __init__(self, vehicle, compliance):
        from vdlab.analysis.roll import roll_stiffness

        from vdlab.model.kinematics import curve_coefficients
        from vdlab.params.schema import kc_in_use

        sp = [kc_in_use(vehicle.data.suspension.corner(w)) for w in WHEELS]  # the K&C switch as in the model
        # a curve given as a table: its slope and curvature about the design position (as the K&C rig)
        self.camber = [curve_coefficients(c, "camber") for c in sp]
        self.toe = [curve_coefficients(c, "toe") for c in sp]
        self.steer_force = [c.lateral_force_compliance_steer for c in sp]
        self.camber_force = [c.lateral_force_compliance_camber for c in sp]
        self.steer_moment = [c.aligning_moment_compliance_steer for c in sp]
        self.camber_moment = [c.aligning_moment_compliance_camber for c in sp]
        k = roll_stiffness(vehicle, compliance)
        self.tire_roll = (k.tire_front, k.tire_rear) if compliance else None

    def suspension_roll(self, phi, lam, tracks):
        """φ_s' per axle: the body roll per a_y less the tires' roll λ t/K_t (rigid tires: φ')."""
        if self.tire_roll is None:
            return [phi, phi]
        return [phi - lam[a] * tracks[a] / self.tire_roll[a] for a in range(2)]

    def gains(self, w, on):
        """d(inclination, steer)/d(travel) [rad/m] of wheel w at the design position, the curves on."""
        side = -SIDES[w]
        return (-side * self.camber[w][0] if "camber_gain" in on else 0.0,
                -side * self.toe[w][0] if "roll_steer" in on else 0.0)

    def angles(self, w, travel, on):
        """(inclination, steer) changes [rad] of wheel w at wheel travel ``travel`` [m] from the curves on."""
        side = -SIDES[w]  # +1 left, −1 right (kinematics.py)
        incl = -side * _curve(self.camber[w], travel) if "camber_gain" in on else 0.0
        steer = -side * _curve(self.toe[w], travel) if "roll_steer" in on else 0.0
        return incl, steer


def _curve(coefficients, z):
    linear, quadratic = coefficients
    return (linear + quadratic * z) * z  # the camber / toe polynomial of vdlab.model.kinematics


@dataclass(frozen=True)
class UndersteerBreakdown:
    """Understeer gradient and the contribution of each term [rad/(m/s²)].

    gradient: U with every term of ``terms``; contributions: term -> ΔU when it is switched on after
    the ones before it in :data:`TERMS` (they add up to ``gradient``); slip_front, slip_rear: axle slip
    angles per lateral acceleration A_f, A_r [rad/(m/s²)] (U = A_f − A_r); load_transfer_front/rear:
    load moved to each outer wheel per a_y [N/(m/s²)]; roll_gradient φ/a_y [rad/(m/s²)]; speed [m/s]
    (None without the speed terms); lateral_acceleration [m/s²] where the gradient is taken.
    """

    gradient: float
    contributions: dict
    terms: tuple
    slip_front: float
    slip_rear: float
    load_transfer_front: float
    load_transfer_rear: float
    roll_gradient: float
    speed: float | None
    lateral_acceleration: float


def check_terms(terms, speed) -> tuple[str, ...]:
    """The terms as a tuple in :data:`TERMS` order, or an InputError (unknown name, no 'cornering', a
    speed term without ``speed``)."""
    if isinstance(terms, str):
        terms = (terms,)
    terms = tuple(terms)
    problems = [Problem("terms", f"unknown term {t!r}; valid terms: {', '.join(TERMS)}", t)
                for t in terms if t not in TERMS]
    if "cornering" not in terms:
        problems.append(Problem("terms", f"got {terms!r}: 'cornering' (the bicycle model itself) is needed",
                                terms))
    if speed is None and any(t in SPEED_TERMS for t in terms):
        problems.append(Problem("speed", f"the terms {', '.join(t for t in terms if t in SPEED_TERMS)} need the "
                                "speed of the turn, got None", None))
    if problems:
        raise InputError(problems)
    return tuple(t for t in TERMS if t in terms)


_SLOPES: dict = {}  # (tire model, its coefficients, Fz0, γ0, pressure, speed) -> slopes (see _Tires.slopes)


class _Tires:
    """The four tires' slopes at zero slip and their static loads, at γ0 or at zero camber."""

    def __init__(self, vehicle, speed):
        from vdlab import tires

        d = vehicle.data
        self.fz0 = np.array(vehicle.derived.static_wheel_loads)
        self.models = [tires.from_params(d.tire.corner(w), vehicle.base_dir) for w in WHEELS]
        self.pressure = [d.tire.corner(w).pressure for w in WHEELS]
        # ISO-W inclination of the static camber (top outwards positive): left wheels −γ0, right +γ0
        self.gamma0 = np.array([-s * d.suspension.corner(w).static_camber for w, s in zip(WHEELS, (1, -1, 1, -1))])
        self.speed = speed
        self._cache = {}

    def _eval(self, w, fz, alpha, gamma):
        from vdlab import tires

        tm = self.models[w]
        vx = self.speed if self.speed is not None else tm.reference_speed
        f = tires.evaluate(tm, fz=fz, kappa=0.0, alpha=alpha, gamma=gamma, vx=vx, pressure=self.pressure[w])
        return np.asarray(f.fy), np.asarray(f.mz)

    def slopes(self, w, static_camber: bool):
        """d(Fy, Mz)/dα, d(Fy, Mz)/dγ, d(Fy, Mz)/dFz of wheel w at zero slip (ISO signs: Fy < 0 for α > 0)."""
        key = (w, static_camber)
        if key not in self._cache:
            g0 = self.gamma0[w] if static_camber else 0.0
            tm = self.models[w]
            # the same tire at the same load, camber, pressure and speed has the same slopes: kept across
            # vehicles, since a sweep of a suspension or ESC parameter builds this model once per case
            shared = (tm.key, float(self.fz0[w]), float(g0), self.pressure[w], self.speed)
            self._cache[key] = remembered(_SLOPES, shared, lambda: self._differences(w, g0), 256)
        return self._cache[key]

    def _differences(self, w, g0):
        """The slopes of wheel w at inclination ``g0`` by central differences in α, γ and Fz."""
        fz, h, hf = self.fz0[w], STEP_SLIP, STEP_LOAD
        fy, mz = self._eval(w, np.array([fz, fz, fz, fz, fz + hf, fz - hf]), np.array([h, -h, 0.0, 0.0, 0.0, 0.0]),
                            np.array([g0, g0, g0 + h, g0 - h, g0, g0]))
        return (np.array([fy[0] - fy[1], mz[0] - mz[1]]) / (2 * h), np.array([fy[2] - fy[3], mz[2] - mz[3]]) / (2 * h),
                np.array([fy[4] - fy[5], mz[4] - mz[5]]) / (2 * hf))

    def forces(self, w, slip, gamma, fz) -> tuple[float, float]:
        """(Fy, Mz) of wheel w at the bicycle-sign slip A (α = −A), inclination γ and load Fz [N, N m]."""
        fy, mz = self._eval(w, fz, -slip, gamma)
        return float(fy), float(mz)


def _solve(vehicle, tires_, on, speed, lateral_acceleration):
    """Axle slips per a_y (A_f, A_r), transfers per a_y and roll gradient with the terms ``on``."""
    g = vehicle.data.general
    res = vehicle.data.resistances
    m, L, l1, l2 = g.mass, g.wheelbase, g.cg_to_front_axle, g.cg_to_rear_axle
    tracks = (g.track_front, g.track_rear)
    compliance = "compliance" in on
    camber0 = "static_camber" in on
    phi = roll_gradient(vehicle, compliance) if "roll_camber" in on else 0.0
    kc = _Kinematics(vehicle, compliance)
    travel_on = "camber_gain" in on or "roll_steer" in on
    phi_body = roll_gradient(vehicle, compliance) if travel_on else 0.0  # the roll that moves the wheels
    forced = "force_compliance" in on
    fyw, mzw = [0.0] * 4, [0.0] * 4  # each wheel's Fy, Mz per a_y (ISO), for the compliance angles
    phis = [0.0, 0.0]
    f_roll = 0.0
    fx = 0.0
    if speed is not None:
        f_roll = res.rolling_resistance_f0 + res.rolling_resistance_fv * speed ** 2
    if "tractive_force" in on:
        from vdlab.model.powertrain import front_torque_share

        tr = vehicle.data.transmission
        if tr is None:  # an electric drive: its front motor's share (1 front, 0 rear)
            from vdlab.model.electric import motor_shares

            s = motor_shares(vehicle.data.electric_drive)[0]
        else:
            s = front_torque_share(tr.drive, tr.torque_split_front)
        drag = 0.5 * res.air_density * res.drag_coefficient * res.frontal_area * speed ** 2
        fz_f = vehicle.derived.static_axle_load_front
        # front tires' Fx: their share of the drive force (drag + all rolling resistance) less their own
        # rolling-resistance force (wheels.py: M_rr = f Fz R_e on every wheel)
        fx = s * (drag + f_roll * m * G) - f_roll * fz_f
    y = (m * l2 / L, m * l1 / L)
    lam = (0.0, 0.0)
    for _ in range(200 if forced else 50):
        if "load_transfer" in on or "rolling_resistance" in on:
            lam = load_transfer_per_ay(vehicle, y[0], y[1], compliance)
        if travel_on:
            lam_roll = lam if ("load_transfer" in on or "rolling_resistance" in on) else \
                load_transfer_per_ay(vehicle, y[0], y[1], compliance)
            phis = kc.suspension_roll(phi_body, lam_roll, tracks)
        C, Gy, Na, Gn = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
        wheel = []
        for w in range(4):
            axle = w // 2
            d_a, d_g, d_f = tires_.slopes(w, camber0)
            C[axle] -= d_a[0]  # bicycle sign: A = −α
            if "aligning" in on:
                Na[axle] -= d_a[1]
            # per a_y: the curves' angles at the travel SIDES t φ_s'/2 (linear part), the compliance angles
            incl, steer = kc.gains(w, on)  # d(inclination, steer)/dz: the curves' linear terms
            travel = SIDES[w] * tracks[axle] / 2 * phis[axle]  # wheel travel per a_y, + in bump
            incl, steer = incl * travel, steer * travel
            if forced:
                steer += kc.steer_force[w] * fyw[w] + kc.steer_moment[w] * mzw[w]
                incl -= kc.camber_force[w] * fyw[w] + kc.camber_moment[w] * mzw[w]
            gy = d_g[0] * (phi + incl) - d_a[0] * steer  # roll camber: γ = γ0 + φ (+ curve, compliance)
            gn = d_g[1] * (phi + incl) - (d_a[1] * steer if "aligning" in on else 0.0)  # steer: slip A + δ
            if "load_transfer" in on:
                gy += d_f[0] * SIDES[w] * lam[axle]
                gn += d_f[1] * SIDES[w] * lam[axle]
            Gy[axle] += gy
            Gn[axle] += gn
            wheel.append((-d_a[0], -d_a[1] if "aligning" in on else 0.0, gy, gn))
        if "rolling_resistance" in on:
            for axle in range(2):
                Gn[axle] -= f_roll * tracks[axle] * lam[axle]  # outer wheel's larger f Fz, open differential
        turn = L / speed ** 2 if speed is not None else 0.0  # δ = L/R + A_f − A_r per a_y: L/v² from L/R
        fxd = fx * turn
        # Y_f = C_f A_f + G_f + Fx_f (L/v² + A_f − A_r), Y_r = C_r A_r + G_r; Y_f + Y_r = m;
        # l1 Y_f − l2 Y_r + N_f A_f + N_r A_r + G_n = 0 (yaw balance about the CG)
        M = np.array([[C[0] + fx, C[1] - fx], [l1 * (C[0] + fx) + Na[0], -l1 * fx - l2 * C[1] + Na[1]]])
        b = np.array([m - Gy[0] - Gy[1] - fxd, -l1 * (Gy[0] + fxd) + l2 * Gy[1] - Gn[0] - Gn[1]])
        A = np.linalg.solve(M, b)
        new_y = (C[0] * A[0] + Gy[0] + fx * (turn + A[0] - A[1]), C[1] * A[1] + Gy[1])
        moved = 0.0
        if forced:  # each wheel's own forces per a_y for the next compliance angles
            for w, (cw, nw, gy, gn) in enumerate(wheel):
                fy_new, mz_new = cw * A[w // 2] + gy, nw * A[w // 2] + gn
                moved = max(moved, abs(fy_new - fyw[w]), abs(mz_new - mzw[w]) / L)
                fyw[w], mzw[w] = fy_new, mz_new
        if max(abs(new_y[0] - y[0]), abs(new_y[1] - y[1]), moved) < 1e-9 * m:
            break
        y = new_y
    slips = [float(A[0]), float(A[1])]
    if lateral_acceleration > 0.0:
        h = min(NONLINEAR_STEP, 0.5 * lateral_acceleration)
        args = (phi, lam, fx, f_roll, slips, kc, phis)
        lo = _nonlinear_slips(vehicle, tires_, on, speed, lateral_acceleration - h, *args)
        hi = _nonlinear_slips(vehicle, tires_, on, speed, lateral_acceleration + h, *args)
        slips = [(hi[k] - lo[k]) / (2 * h) for k in range(2)]  # tangent dA/da at the level asked
    return slips, lam, phi


def _nonlinear_slips(vehicle, tires_, on, speed, a, phi, lam, fx, f_roll, linear, kc, phis):
    """Axle slips (A_f, A_r) [rad] of the steady turn at a_y = ``a`` with the tires' own forces: each wheel
    at inclination γ0 + φ' a and load F_z0 ± λ a, its camber and toe curves at the travel ∓ t φ_s' a/2 and
    its compliance angles under its own forces; Y_f + Y_r = m a, l1 Y_f − l2 Y_r + ΣMz + M_rr = 0."""
    from scipy.optimize import fsolve

    g = vehicle.data.general
    m, L, l1, l2 = g.mass, g.wheelbase, g.cg_to_front_axle, g.cg_to_rear_axle
    tracks = (g.track_front, g.track_rear)
    turn = L / speed ** 2 if speed is not None else 0.0
    gamma = [(tires_.gamma0[w] if "static_camber" in on else 0.0) + phi * a for w in range(4)]
    steer = [0.0] * 4
    for w in range(4):
        incl, steer[w] = kc.angles(w, SIDES[w] * tracks[w // 2] / 2 * phis[w // 2] * a, on)
        gamma[w] += incl
    forced = "force_compliance" in on
    fz = [tires_.fz0[w] + (SIDES[w] * lam[w // 2] * a if "load_transfer" in on else 0.0) for w in range(4)]
    m_rr = -f_roll * (tracks[0] * lam[0] + tracks[1] * lam[1]) * a if "rolling_resistance" in on else 0.0

    def residual(A):
        y, mz = [0.0, 0.0], 0.0
        for w in range(4):
            slip, incl = A[w // 2] + steer[w], gamma[w]
            fy_w, mz_w = tires_.forces(w, slip, incl, fz[w])
            for _ in range(COMPLIANCE_ITERATIONS if forced else 0):  # the wheel under its own forces
                d_steer = kc.steer_force[w] * fy_w + kc.steer_moment[w] * mz_w
                d_incl = -kc.camber_force[w] * fy_w - kc.camber_moment[w] * mz_w
                fy_new, mz_new = tires_.forces(w, slip + d_steer, incl + d_incl, fz[w])
                done = abs(fy_new - fy_w) < 1e-10 * m
                fy_w, mz_w = fy_new, mz_new
                if done:
                    break
            if "aligning" not in on:  # the moment of camber and load only, not of the slip
                mz_w = tires_.forces(w, 0.0, gamma[w], fz[w])[1]
            y[w // 2] += fy_w
            mz += mz_w
        y[0] += fx * (turn * a + A[0] - A[1])  # the front tires' Fx turned by the steer angle
        return [y[0] + y[1] - m * a, l1 * y[0] - l2 * y[1] + mz + m_rr]

    sol, _info, ok, msg = fsolve(residual, [linear[0] * a, linear[1] * a], xtol=1e-13, full_output=True)
    # converged when both balances hold to 1e-9 of the side force (fsolve may stop at its round-off floor)
    if ok != 1 and max(abs(r) for r in residual(sol)) > 1e-9 * m * max(a, 1.0) * max(L, 1.0):
        raise InputError([Problem("lateral_acceleration", f"no steady turn found at {a:g} m/s² ({msg})", a)])
    return sol


def axle_slips(vehicle, terms=DEFAULT_TERMS, speed=None, lateral_acceleration: float = 0.0):
    """Axle slip angles per lateral acceleration (A_f, A_r) [rad/(m/s²)] with ``terms`` (see the module)."""
    on = check_terms(terms, speed)
    v = None if speed is None else check_positive("speed", speed)
    a = check_nonnegative("lateral_acceleration", lateral_acceleration)
    slips, _lam, _phi = _solve(vehicle, _Tires(vehicle, v), on, v, a)
    return slips[0], slips[1]


def understeer_breakdown(vehicle, terms=DEFAULT_TERMS, speed=None,
                         lateral_acceleration: float = 0.0) -> UndersteerBreakdown:
    """Understeer gradient of ``vehicle`` with ``terms`` and the contribution of each.

    ``speed`` [m/s] of the turn (needed by the speed terms; the tires are evaluated there, else at
    their reference speed); ``lateral_acceleration`` [m/s²]: where the gradient (the tangent of
    δ − L/R versus a_y) is taken, 0 for the linear limit.
    """
    on = check_terms(terms, speed)
    v = None if speed is None else check_positive("speed", speed)
    a = check_nonnegative("lateral_acceleration", lateral_acceleration)
    tires_ = _Tires(vehicle, v)
    contributions, before, used = {}, 0.0, []
    for term in on:
        used.append(term)
        slips, lam, phi = _solve(vehicle, tires_, tuple(used), v, a)
        u = slips[0] - slips[1]
        contributions[term] = u - before
        before = u
    for axle, s in enumerate(slips):
        if s <= 0.0:
            raise InputError([Problem("terms", f"with {on!r} the {('front', 'rear')[axle]} axle needs no slip "
                                      "to turn: the linear model does not hold for this vehicle", on)])
    return UndersteerBreakdown(gradient=before, contributions=contributions, terms=on, slip_front=slips[0],
                               slip_rear=slips[1], load_transfer_front=lam[0], load_transfer_rear=lam[1],
                               roll_gradient=phi, speed=v, lateral_acceleration=a)
