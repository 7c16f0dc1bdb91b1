"""A virtual K&C rig: bounce, roll, lateral-force and longitudinal-force tests on the vehicle model itself.

Like a kinematics-and-compliance test rig (Milliken & Milliken, *Race Car Vehicle Dynamics*, ch. 17;
Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6 for roll steer and compliance steer), the rig holds
the body and moves the wheels quasi-statically; each test is one evaluation of the model's staged
right-hand side (:func:`vdlab.model.equilibrium.evaluate_rhs`) per position, and the gradients are
central differences of the wheels' camber and toe channels:

bounce
    all four wheels travel by ±``travel`` (and 0) against the level body: camber and toe change per
    travel (camber positive top outwards, toe positive toe-in), the linear term (z⁺ − z⁻)/2h and the
    quadratic one (z⁺ − 2 z⁰ + z⁻)/2h²; exact for the model's polynomial curves up to round-off. The same
    for the caster, the half-track change and the longitudinal wheel movement (kinematics.py). A curve given
    as a table is measured the same way: its slope and curvature about the design position.
roll
    the body rolls by ±``roll`` with the wheels kept on the ground (travel ∓ s t φ/2): the roll camber
    (inclination to the ground per body roll, ISO-W: 1 for a wheel that keeps the body's camber) and the
    roll steer coefficient ε = −dδ/dφ (Gillespie's sign: positive steering out of the turn).
lateral force
    at ``speed`` the tires' lateral deflection states are set to the slip angles ±α₁ and ±α₂: the
    wheels' steer change against their lateral force and aligning moment (two loadings with different
    pneumatic trails separate c_δF and c_δM) and their camber change against the lateral force. A tire
    whose aligning moment is proportional to its side force (the Dugoff tire's constant trail) cannot
    tell the two apart (nor one without an aligning moment): the rig then gives the effective
    c_δF + c_δM Mz/Fy and NaN for c_δM. The camber changes are separated the same way (c_γF, c_γM).
    The wheel centre's lateral movement per force gives the lateral
    compliance [m/N]; the jacking force per force the roll centre height h_rc = (t/2) (−s ΔF_jack/ΔFy), of
    the transversal bar or the track-change curve alike (kinematics.py: both are the slope dy/dz).
longitudinal force (braking and traction)
    at ``speed`` the tires' longitudinal deflection states are set to the slips ±``slip_ratio`` (traction
    and braking): the toe and camber changes per longitudinal force (braking compliance steer and camber;
    the part of them that the lateral-force compliances give to the slip's small side force taken out),
    the wheel centre's longitudinal movement per force [m/N], and from the jacking force per force the
    side-view swing arm's slope −ΔF_jack/ΔFx = dx/dz, its angle the anti-dive (front) or anti-lift / anti-
    squat (rear, negative) angle (Milliken ch. 17; Gillespie ch. 7), of the longitudinal bar or the curve.

The kinematic tests (bounce, roll) run with the pads free laterally, as on a rig: no tire force reaches
the compliances (the model's compliance pass is off for them). The compliance angles answer the force
the tire gives with the kinematic angles; the forces read back are the final ones, which the compliance
camber has moved by ∂Fy/∂γ γ_c (kinematics.py): a relative error c_γF ∂Fy/∂γ, below 1 % in the typical
range.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from vdlab.analysis import check_positive
from vdlab.errors import InputError, Problem

__all__ = ["KcRig", "kc_rig", "KcCurves", "kc_curves"]

# (lowest, highest) of each rig setting: below the lowest the central differences drown in round-off
TRAVEL_RANGE = (1e-4, 0.1)  # m: half-stroke of the bounce test (a rig's full stroke is about ±0.1 m)
ROLL_RANGE = (1e-4, 0.1)  # rad: half-stroke of the roll test (5.7 deg, beyond a car's roll at its limit)
SLIP_RANGE = (1e-3, 0.2)  # rad: slip angles of the lateral-force test (past the tire's peak, no compliance test)
SEPARABLE = 1e-3  # relative determinant below which the two loadings' trails are taken as equal
SPEED_RANGE = (2.0, 100.0)  # m/s: the lateral-force test above the tires' low-speed damping (1 m/s)
SLIP_RATIO_RANGE = (1e-3, 0.1)  # the longitudinal-force test's slip: the linear range of a car tire (peak 0.1-0.15)


def _within(name, value, bounds, unit):
    x = check_positive(name, value)
    if not bounds[0] <= x <= bounds[1]:
        raise InputError([Problem(name, f"got {x:g} {unit}, expected {bounds[0]:g} to {bounds[1]:g} {unit}", x)])
    return x


@dataclass(frozen=True)
class KcRig:
    """Gradients per wheel (FL, FR, RL, RR) measured on the model.

    camber_gain [rad/m], camber_gain_quadratic [rad/m²], bump_steer [rad/m], bump_steer_quadratic [rad/m²]
    (bounce); roll_camber [-] (ISO-W inclination per body roll), roll_steer [-] (ε = −dδ/dφ) (roll);
    lateral_force_compliance_steer [rad/N], lateral_force_compliance_camber [rad/N],
    aligning_moment_compliance_steer, aligning_moment_compliance_camber [rad/(N m)] (lateral force).
    caster_gain [rad/m], caster_gain_quadratic
    [rad/m²], track_change [1], track_change_quadratic [1/m], longitudinal_wheel_movement [1],
    longitudinal_wheel_movement_quadratic [1/m] (bounce); lateral_compliance [m/N], roll_centre_height [m]
    (lateral force); longitudinal_force_compliance_steer [rad/N] (toe-in per forward force),
    longitudinal_force_compliance_camber [rad/N], longitudinal_compliance [m/N], side_view_angle [rad]
    (atan dx/dz, the anti-dive / anti-squat angle) (longitudinal force). Each a tuple of four floats.
    """

    camber_gain: tuple
    camber_gain_quadratic: tuple
    bump_steer: tuple
    bump_steer_quadratic: tuple
    roll_camber: tuple
    roll_steer: tuple
    lateral_force_compliance_steer: tuple
    lateral_force_compliance_camber: tuple
    aligning_moment_compliance_steer: tuple
    aligning_moment_compliance_camber: tuple
    caster_gain: tuple
    caster_gain_quadratic: tuple
    track_change: tuple
    track_change_quadratic: tuple
    longitudinal_wheel_movement: tuple
    longitudinal_wheel_movement_quadratic: tuple
    lateral_compliance: tuple
    roll_centre_height: tuple
    longitudinal_force_compliance_steer: tuple
    longitudinal_force_compliance_camber: tuple
    longitudinal_compliance: tuple
    side_view_angle: tuple

    def rows(self):
        """(name, unit, FL, FR, RL, RR) for a table."""
        return [(f.name, UNITS[f.name], *getattr(self, f.name)) for f in dataclasses.fields(self)]


UNITS = {"camber_gain": "rad/m", "camber_gain_quadratic": "rad/m^2", "bump_steer": "rad/m",
         "bump_steer_quadratic": "rad/m^2", "roll_camber": "1", "roll_steer": "1",
         "lateral_force_compliance_steer": "rad/N", "lateral_force_compliance_camber": "rad/N",
         "aligning_moment_compliance_steer": "rad/(N*m)", "aligning_moment_compliance_camber": "rad/(N*m)",
         "caster_gain": "rad/m", "caster_gain_quadratic": "rad/m^2",
         "track_change": "1", "track_change_quadratic": "1/m", "longitudinal_wheel_movement": "1",
         "longitudinal_wheel_movement_quadratic": "1/m", "lateral_compliance": "m/N", "roll_centre_height": "m",
         "longitudinal_force_compliance_steer": "rad/N", "longitudinal_force_compliance_camber": "rad/N",
         "longitudinal_compliance": "m/N", "side_view_angle": "rad"}


def _channels(model, x, u):
    from vdlab.model.equilibrium import evaluate_rhs
    from vdlab.sim.channels import N_CHANNELS

    _xdot, work = evaluate_rhs(model, x, u)
    return work[:N_CHANNELS].copy()


def kc_rig(vehicle, travel: float = 0.02, roll: float = 0.02, slips=(0.01, 0.06), speed: float = 20.0,
           slip_ratio: float = 0.01) -> KcRig:
    """Run the bounce, roll, lateral-force and longitudinal-force tests on ``vehicle`` (see the module).

    ``travel`` [m] and ``roll`` [rad]: half-strokes of the bounce and roll tests; ``slips`` [rad]: the two
    slip angles of the lateral-force test; ``speed`` [m/s] of the force tests; ``slip_ratio`` [-]: the
    longitudinal-force test's slip, in braking and in traction.
    """
    from vdlab.model.equilibrium import default_inputs, initial_state
    from vdlab.model.pack import P_FORCE_COMPLIANCE, P_RELAXATION_X, P_RELAXATION_Y, P_SIDE, P_STATIC_CASTER, \
        P_WHEEL_Y, pack_vehicle
    from vdlab.model.state import X_ROLL, X_TIRE_U, X_TIRE_V, X_ZU
    from vdlab.sim.channels import channel_index as ci

    h = _within("travel", travel, TRAVEL_RANGE, "m")
    phi = _within("roll", roll, ROLL_RANGE, "rad")
    v = _within("speed", speed, SPEED_RANGE, "m/s")
    kappa = _within("slip_ratio", slip_ratio, SLIP_RATIO_RANGE, "")
    if len(slips) != 2:
        raise InputError([Problem("slips", f"got {slips!r}, expected two slip angles", slips)])
    a1, a2 = (_within("slips", s, SLIP_RANGE, "rad") for s in slips)
    if abs(a1 - a2) < 0.5 * min(a1, a2):
        raise InputError([Problem("slips", f"got {a1:g} and {a2:g} rad, expected two slip angles that differ by "
                                  "half the smaller at least (they separate the lateral-force and "
                                  "aligning-moment compliances)", slips)])
    model = pack_vehicle(vehicle)
    P = model.P.copy()
    P[P_FORCE_COMPLIANCE] = 0.0  # kinematic tests: the pads free laterally
    free = dataclasses.replace(model, P=P)
    u = default_inputs(0)
    x0 = initial_state(free, 0.0, 0, inputs=u)
    side = model.P[P_SIDE:P_SIDE + 4]
    wheels = range(4)
    incl = [ci(f"camber_{w}") for w in ("fl", "fr", "rl", "rr")]
    toe = [ci(f"toe_{w}") for w in ("fl", "fr", "rl", "rr")]
    steer = [ci(f"steer_angle_{w}") for w in ("fl", "fr", "rl", "rr")]
    fy = [ci(f"fy_{w}") for w in ("fl", "fr", "rl", "rr")]
    mz = [ci(f"mz_{w}") for w in ("fl", "fr", "rl", "rr")]
    fx = [ci(f"fx_{w}") for w in ("fl", "fr", "rl", "rr")]
    caster = [ci(f"caster_{w}") for w in ("fl", "fr", "rl", "rr")]
    half_track = [ci(f"half_track_change_{w}") for w in ("fl", "fr", "rl", "rr")]
    movement = [ci(f"wheel_movement_{w}") for w in ("fl", "fr", "rl", "rr")]
    jack = [ci(f"jacking_force_{w}") for w in ("fl", "fr", "rl", "rr")]
    half_tracks = [vehicle.data.general.track_front / 2] * 2 + [vehicle.data.general.track_rear / 2] * 2

    # bounce: every wheel at travel z against the level body
    bounce = []
    for z in (-h, 0.0, h):
        x = x0.copy()
        x[X_ZU:X_ZU + 4] = z
        bounce.append(_channels(free, x, u))
    camber = [[-side[i] * ch[incl[i]] for i in wheels] for ch in bounce]  # camber positive top outwards
    toes = [[ch[toe[i]] for i in wheels] for ch in bounce]
    casters = [[ch[caster[i]] - model.P[P_STATIC_CASTER + i] for i in wheels] for ch in bounce]
    tracks = [[ch[half_track[i]] for i in wheels] for ch in bounce]
    movements = [[ch[movement[i]] for i in wheels] for ch in bounce]

    def linear(c):
        return tuple((c[2][i] - c[0][i]) / (2 * h) for i in wheels)

    def quadratic(c):
        return tuple((c[2][i] - 2 * c[1][i] + c[0][i]) / (2 * h * h) for i in wheels)

    # roll: the body rolled by ±φ, the wheels kept on the ground (travel ∓ s (t/2) φ)
    rolled = []
    for f in (-phi, phi):
        x = x0.copy()
        x[X_ROLL] = x0[X_ROLL] + f
        for i in wheels:
            x[X_ZU + i] = x0[X_ZU + i] - model.P[P_WHEEL_Y + i] * np.sin(f)  # y_i = s t/2
        rolled.append(_channels(free, x, u))
    roll_camber = tuple((rolled[1][incl[i]] - rolled[0][incl[i]]) / (2 * phi) for i in wheels)
    roll_steer = tuple(-(rolled[1][steer[i]] - rolled[0][steer[i]]) / (2 * phi) for i in wheels)

    # lateral force: the tires' deflection states at ±α (tan α = v/σ_y), at speed, compliance on
    x1 = initial_state(model, v, 0, inputs=u)
    loads = []
    for alpha in (a1, a2):
        pair = []
        for sgn in (1.0, -1.0):
            x = x1.copy()
            for i in wheels:
                x[X_TIRE_V + i] = sgn * np.tan(alpha) * model.P[P_RELAXATION_Y + i]
            pair.append(_channels(model, x, u))
        loads.append(pair)
    c_f, c_m, c_g, c_gm, c_y, h_rc = [], [], [], [], [], []
    for i in wheels:
        d = [(p[0][steer[i]] - p[1][steer[i]], p[0][fy[i]] - p[1][fy[i]], p[0][mz[i]] - p[1][mz[i]],
              p[0][incl[i]] - p[1][incl[i]]) for p in loads]
        # Δδ = c_δF ΔFy + c_δM ΔMz at the two loadings (their pneumatic trails differ)
        M = np.array([[d[0][1], d[0][2]], [d[1][1], d[1][2]]])
        if abs(np.linalg.det(M)) <= SEPARABLE * (abs(M[0, 0] * M[1, 1]) + abs(M[0, 1] * M[1, 0])):
            # the same trail at both loadings (a constant trail, or no aligning moment): only the effective
            # compliance is seen
            c_f.append(float(d[1][0] / d[1][1]))
            c_m.append(float("nan"))
            c_g.append(float(-d[0][3] / d[0][1]))  # Δγ = −c_γF ΔFy (ISO-W), the effective value
            c_gm.append(float("nan"))
        else:
            sol = np.linalg.solve(M, np.array([d[0][0], d[1][0]]))
            c_f.append(float(sol[0]))
            c_m.append(float(sol[1]))
            sol = np.linalg.solve(M, -np.array([d[0][3], d[1][3]]))  # Δγ = −c_γF ΔFy − c_γM ΔMz (ISO-W)
            c_g.append(float(sol[0]))
            c_gm.append(float(sol[1]))
        p = loads[0]
        dfy = p[0][fy[i]] - p[1][fy[i]]
        c_y.append(float(side[i] * (p[0][half_track[i]] - p[1][half_track[i]]) / dfy))  # outwards s c_y Fy
        # the roll centre of the jacking: F_jack = −s Fy dy/dz, h_rc = (t/2) dy/dz (kinematics.py)
        h_rc.append(float(half_tracks[i] * -side[i] * (p[0][jack[i]] - p[1][jack[i]]) / dfy))

    # longitudinal force: the tires' deflection states at ±κ (κ = u/σ_x), traction and braking, compliance on
    pair = []
    for sgn in (1.0, -1.0):
        x = x1.copy()
        for i in wheels:
            x[X_TIRE_U + i] = sgn * kappa * model.P[P_RELAXATION_X + i]
        pair.append(_channels(model, x, u))
    c_tx, c_gx, c_x, angle = [], [], [], []
    for i in wheels:
        dfx = pair[0][fx[i]] - pair[1][fx[i]]
        # the slip also moves the lateral force and the aligning moment a little (a tire's κ-induced side
        # force, odd in κ): their compliances, measured above, are taken out of the toe and camber changes
        dfy = pair[0][fy[i]] - pair[1][fy[i]]
        dmz = pair[0][mz[i]] - pair[1][mz[i]]
        steer_lateral = c_f[i] * dfy + (0.0 if c_m[i] != c_m[i] else c_m[i] * dmz)  # c_δM NaN: c_f is effective
        dtoe = pair[0][toe[i]] - pair[1][toe[i]]
        c_tx.append(float((dtoe + side[i] * steer_lateral) / dfx))  # toe-in per forward force
        dcamber = -side[i] * (pair[0][incl[i]] - pair[1][incl[i]])  # camber top outwards
        camber_lateral = c_g[i] * dfy + (0.0 if c_gm[i] != c_gm[i] else c_gm[i] * dmz)
        c_gx.append(float((dcamber - side[i] * camber_lateral) / dfx))
        c_x.append(float((pair[0][movement[i]] - pair[1][movement[i]]) / dfx))
        # the side-view swing arm: F_jack = −Fx dx/dz (kinematics.py), its angle atan(dx/dz)
        angle.append(float(np.arctan(-(pair[0][jack[i]] - pair[1][jack[i]]) / dfx)))
    return KcRig(camber_gain=linear(camber), camber_gain_quadratic=quadratic(camber), bump_steer=linear(toes),
                 bump_steer_quadratic=quadratic(toes), roll_camber=roll_camber, roll_steer=roll_steer,
                 lateral_force_compliance_steer=tuple(c_f), lateral_force_compliance_camber=tuple(c_g),
                 aligning_moment_compliance_steer=tuple(c_m), aligning_moment_compliance_camber=tuple(c_gm),
                 caster_gain=linear(casters),
                 caster_gain_quadratic=quadratic(casters), track_change=linear(tracks),
                 track_change_quadratic=quadratic(tracks), longitudinal_wheel_movement=linear(movements),
                 longitudinal_wheel_movement_quadratic=quadratic(movements), lateral_compliance=tuple(c_y),
                 roll_centre_height=tuple(h_rc), longitudinal_force_compliance_steer=tuple(c_tx),
                 longitudinal_force_compliance_camber=tuple(c_gx), longitudinal_compliance=tuple(c_x),
                 side_view_angle=tuple(angle))


CURVE_CHANNELS = (("camber", "rad"), ("toe", "rad"), ("caster", "rad"), ("half_track_change", "m"),
                  ("wheel_movement", "m"))  # the curves of the bounce sweep, each a channel per wheel
SWEEP_RANGE = (0.005, 0.2)  # m: the sweep's half-stroke (a rig's full stroke is about ±0.1 m)


@dataclass(frozen=True)
class KcCurves:
    """The kinematic curves against wheel travel measured on the model (the rig's bounce sweep).

    ``travel`` [m] (n points); each of ``camber`` [rad] (top outwards), ``toe`` [rad] (toe-in), ``caster``
    [rad], ``half_track_change`` [m] (outwards) and ``wheel_movement`` [m] (forwards) an array n x 4 (FL, FR,
    RL, RR): the change from the design position.
    """

    travel: np.ndarray
    camber: np.ndarray
    toe: np.ndarray
    caster: np.ndarray
    half_track_change: np.ndarray
    wheel_movement: np.ndarray


def kc_curves(vehicle, travel: float = 0.08, points: int = 33) -> KcCurves:
    """The bounce sweep: all four wheels at ``points`` travels from −``travel`` to +``travel`` [m] against the
    level body, pads free laterally, and each kinematic curve's change read from its channel."""
    from vdlab.model.equilibrium import default_inputs, initial_state
    from vdlab.model.pack import P_FORCE_COMPLIANCE, P_SIDE, P_STATIC_CASTER, pack_vehicle
    from vdlab.model.state import X_ZU
    from vdlab.sim.channels import channel_index as ci

    h = _within("travel", travel, SWEEP_RANGE, "m")
    if isinstance(points, bool) or not isinstance(points, int) or not 3 <= points <= 401:
        raise InputError([Problem("points", f"got {points!r}, expected a whole number from 3 to 401", points)])
    model = pack_vehicle(vehicle)
    P = model.P.copy()
    P[P_FORCE_COMPLIANCE] = 0.0  # the pads free laterally, as in the bounce test
    free = dataclasses.replace(model, P=P)
    u = default_inputs(0)
    x0 = initial_state(free, 0.0, 0, inputs=u)
    z = np.linspace(-h, h, points)
    names = ("fl", "fr", "rl", "rr")
    rows = []
    for zi in z:
        x = x0.copy()
        x[X_ZU:X_ZU + 4] = zi
        rows.append(_channels(free, x, u))
    rows = np.array(rows)
    x = x0.copy()
    x[X_ZU:X_ZU + 4] = 0.0
    zero = _channels(free, x, u)  # the design position: the static toe and camber
    side = model.P[P_SIDE:P_SIDE + 4]

    def change(name):
        cols = [ci(f"{name}_{w}") for w in names]
        return rows[:, cols] - zero[cols]

    camber = -side * change("camber")  # ISO-W inclination -> camber positive top outwards
    caster = rows[:, [ci(f"caster_{w}") for w in names]] - model.P[P_STATIC_CASTER:P_STATIC_CASTER + 4]
    return KcCurves(travel=z, camber=camber, toe=change("toe"), caster=caster,
                    half_track_change=change("half_track_change"), wheel_movement=change("wheel_movement"))

