"""Suspension kinematics and compliance (K&C): the wheel's camber and toe against travel and force.

Kinematic curves (per wheel, from the axle's ``[suspension]`` section): the
camber and toe changes at wheel travel z (positive in bump) are the
polynomials

    Δcamber(z) = camber_gain z + camber_gain_quadratic z²,
    Δtoe(z) = bump_steer z + bump_steer_quadratic z²

(camber positive with the top of the wheel outwards, toe positive toe-in, as
the static alignment; Milliken & Milliken, *Race Car Vehicle Dynamics*,
ch. 17, camber and toe curves against wheel travel). In the vehicle's axes
they turn each wheel's ISO-W inclination by −s Δcamber and its steer angle by
−s Δtoe (s = +1 left, −1 right wheel), so that in body roll φ_s (wheel travel
∓ t φ_s/2 left and right) both wheels of an axle lean by camber_gain t φ_s/2
and steer by bump_steer t φ_s/2 to the left: the roll camber and the roll
steer (Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6: roll steer
coefficient ε = −dδ/dφ in the SAE sign, positive steering out of the turn).

Compliance (Gillespie ch. 6, lateral-force and aligning-torque compliance
steer): each wheel's steer changes by ``c_δF Fy + c_δM Mz`` (towards the force,
in the moment's direction) and its inclination by ``−c_γF Fy − c_γM Mz`` (the
top leaning towards the force: to the left for Fy > 0, a negative ISO-W
inclination; and the way the moment turns the wheel's front). The forces are
the tire's own, found with the kinematic angles;
the compliance angles then set the wheel once more (one fixed-point step).
The steer turns the wheel axes (force directions, slip velocities) but does
not change the tire's force at the same transient slip (to second order in
the steer), so the tire is not evaluated again for it; a compliance camber
changes the force by ∂Fy/∂γ γ_c, so the tire is evaluated once more with it
(a relative error of c_γF ∂Fy/∂γ remains, below 1 % for any bushing in the
typical range).

Caster, track change and longitudinal wheel movement (Milliken & Milliken
ch. 17; Dixon, *Suspension Geometry and Computation*, ch. 3 and 5): the
caster change C(z), the half-track change Y(z) (the wheel centre's and the
contact point's lateral movement, outwards positive) and the longitudinal
movement X(z) (forwards positive) follow the same polynomials, or any of the
five curves a table of the rig report (piecewise linear, or monotone cubic
Hermite with Fritsch-Carlson slopes, Fritsch & Carlson, SIAM J. Numer. Anal.
17, 1980; beyond the ends the end slope goes on). The wheel centre sits at
(x₀ + X, y₀ + s Y, z₀ + z); its path's slopes X' = dX/dz and s Y' enter

- the contact point's velocity, by (X' ż, s Y' ż): a wheel whose track
  changes with travel scrubs its tire sideways in heave (lateral slip
  velocity dy/dz ż, a tire force against it; Gillespie ch. 7, roll centre
  and tire scrub);
- the generalized force of the wheel travel (Kane), by F·(X', s Y', 0) of the
  tire force F (body axes) and of the unsprung weight: the jacking of the
  instant centres. Its small-motion equivalents are the bars'
  (suspension.jacking_force): Y' = h_tb/l_tb, the roll centre at
  h_rc = Y' t/2 (the line from the contact point to the front-view instant
  centre), and X' = h_lb/l_lb at the front, −h_lb/l_lb at the rear, the
  tangent of the anti-dive / anti-lift angle (Milliken ch. 17; Gillespie
  ch. 7). Where a wheel has the curve, the bar's term is left out (pack).

The unsprung mass keeps its vertical path in the mass matrix (its inertia
along the tilt, m_u a X', is left out: first order in the slope times the
unsprung mass' horizontal acceleration, 40 kg × 10 m/s² × 0.3 = 120 N at
most, 3 % of a 4 kN corner load, and its dynamic part only: the unsprung
weight's component along the path is kept).

The longitudinal force Fx turns the wheel by the toe change c_δX Fx and the
camber change c_γX Fx (braking compliance steer; Gillespie ch. 6). The wheel
centre's compliances c_x, c_y [m/N] move it by c_x Fx, c_y Fy (channels and
contact points) and lie in series with the tire's carcass stiffness
C_Fy = C_α/σ_y: the relaxation length becomes σ_y + C_α c_y (and σ_x + C_κ c_x),
the tire-plus-suspension lag of Pacejka, *Tire and Vehicle Dynamics*, §7.2.

The compliance camber needs no second tire evaluation: the tire is
linearised in the inclination about the first pass, Fy = Fy₀ + C' Δγ with
the slope C' = C_γ (Fz/Fz₀) (1 − |Fy₀|/(μ_y Fz)) (the camber stiffness C_γ at
the static load, pack, scaled with the load and faded to zero at full
sliding), and the compliance's fixed point Δγ = −c_γF Fy − s c_γX Fx − c_γM Mz
(the moment's part with the first-pass moment) is solved in closed form:
Fy = (Fy₀ + C' (−s c_γX Fx − c_γM Mz))/(1 + C' c_γF). The compliance steer
then answers that force; the aligning and overturning moments keep their
first-pass values. The limit of this linearisation: the camber thrust of the
library's tires is far from linear in the inclination, the load and the slip
(the compact car's front tire at 2.8 kN and 0.5° of slip has ∂Fy/∂γ = −3180,
−3760 and −4210 N/rad at −1°, 0° and +1° of inclination, where C' gives
−3020), so the force change of a compliance camber comes out low: the change
of the understeer gradient that a front c_γF = −1.8e-5 rad/N makes is 64 % of
the theory's, which evaluates the tire (69 % at the schema's typical
−4e-6). For the library cars' c_γF of −1e-6 to −1.5e-6 that is about 0.5 % of
their understeer gradient. A second tire evaluation at the new inclination
brings it within 1.5 % but costs 1.3× the run, and its compliance steer then
lags the final force (the K&C rig's 1 % no longer holds): the next step is
the tire kernel's own ∂Fy/∂γ.

All zero (the default) leaves the wheel with the body's camber and its static
toe: the kernels then add nothing (x + 0.0 is x), so old files give the same
results bit for bit.
"""

from __future__ import annotations

import numpy as np

from vdlab.jit import jit
from vdlab.model.suspension import table_segment

__all__ = ["curve_change", "compliance_steer", "compliance_inclination", "kinematic_curve", "hermite_slopes",
           "curve_coefficients", "LINEARISATION_TRAVEL",
           "camber_force_slope", "compliance_lateral_force", "KC_CAMBER", "KC_TOE", "KC_CASTER", "KC_TRACK",
           "KC_MOVEMENT", "KC_N"]

# the kinematic curves' order (params.schema.KINEMATIC_CURVES): P's table slots of curve k at 4 k + wheel
KC_CAMBER, KC_TOE, KC_CASTER, KC_TRACK, KC_MOVEMENT = 0, 1, 2, 3, 4
KC_N = 5


@jit
def curve_change(linear, quadratic, travel):
    """Change of a kinematic curve [rad] at wheel travel ``travel`` [m]: linear z + quadratic z²."""
    return (linear + quadratic * travel) * travel  # polynomial camber / toe curve (Milliken ch. 17)


@jit
def compliance_steer(per_lateral_force, per_aligning_moment, fy, mz):
    """Steer change [rad] of a wheel under its lateral force ``fy`` [N] and aligning moment ``mz`` [N m]
    (ISO signs, steer positive to the left): c_δF Fy + c_δM Mz (compliance steer, Gillespie ch. 6)."""
    return per_lateral_force * fy + per_aligning_moment * mz


@jit
def compliance_inclination(per_lateral_force, fy):
    """ISO-W inclination change [rad] of a wheel under its lateral force ``fy`` [N]: −c_γF Fy (the top of
    the wheel leans towards the force for c_γF > 0)."""
    return -per_lateral_force * fy


@jit
def kinematic_curve(linear, quadratic, tables, offset, n, smooth, travel):
    """(change, slope d/dz) of a kinematic curve at wheel travel ``travel`` [m]: the polynomial
    linear z + quadratic z² where ``offset`` < 0, else the table ``tables[offset:]`` (n travel points,
    n values, n knot slopes), piecewise linear or (``smooth``) cubic Hermite; the end slope beyond the ends."""
    if offset < 0:
        return curve_change(linear, quadratic, travel), linear + 2.0 * quadratic * travel
    z0, f0, d0 = offset, offset + n, offset + 2 * n
    k = table_segment(tables, z0, n, travel)
    za, zb = tables[z0 + k], tables[z0 + k + 1]
    fa, fb = tables[f0 + k], tables[f0 + k + 1]
    h = zb - za
    if smooth <= 0.0:  # piecewise linear; the end segments go on beyond the ends
        slope = (fb - fa) / h
        return fa + slope * (travel - za), slope
    if travel < za:  # beyond the first point: its knot slope goes on
        return fa + tables[d0] * (travel - za), tables[d0]
    if travel > zb:
        return fb + tables[d0 + n - 1] * (travel - zb), tables[d0 + n - 1]
    # cubic Hermite on [za, zb] (Fritsch & Carlson 1980, the basis functions h00 .. h11)
    da, db = tables[d0 + k], tables[d0 + k + 1]
    t = (travel - za) / h
    t2, t3 = t * t, t * t * t
    value = (2 * t3 - 3 * t2 + 1) * fa + (t3 - 2 * t2 + t) * h * da + (-2 * t3 + 3 * t2) * fb + (t3 - t2) * h * db
    slope = ((6 * t2 - 6 * t) * fa + (3 * t2 - 4 * t + 1) * h * da + (6 * t - 6 * t2) * fb
             + (3 * t2 - 2 * t) * h * db) / h
    return value, slope


def hermite_slopes(travel, values, smooth: bool) -> np.ndarray:
    """Knot slopes of a kinematic table: Fritsch-Carlson's monotone ones (the shape-preserving cubic of
    SciPy's PchipInterpolator, three-point end formula) for ``smooth``, else the secants (unused by the
    piecewise-linear kernel, kept for the layout)."""
    z, f = np.asarray(travel, dtype=float), np.asarray(values, dtype=float)
    h = np.diff(z)
    delta = np.diff(f) / h
    d = np.zeros(len(z))
    if not smooth or len(z) == 2:
        d[:-1] = delta
        d[-1] = delta[-1]
        return d
    for k in range(1, len(z) - 1):  # weighted harmonic mean of the secants, 0 at a local extremum
        if delta[k - 1] * delta[k] > 0.0:
            w1, w2 = 2 * h[k] + h[k - 1], h[k] + 2 * h[k - 1]
            d[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k])
    for k, (i0, i1) in ((0, (0, 1)), (-1, (-1, -2))):  # non-centred three-point ends, kept shape-preserving
        h0, h1, m0, m1 = h[i0], h[i1], delta[i0], delta[i1]
        e = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        if e * m0 <= 0.0:
            e = 0.0
        elif m0 * m1 <= 0.0 and abs(e) > 3 * abs(m0):
            e = 3 * m0
        d[k] = e
    return d


LINEARISATION_TRAVEL = 0.01  # m: half-stroke of a table's linearisation (a wheel's travel in a 0.3-0.4 g turn)


def curve_coefficients(sp, curve: str) -> tuple[float, float]:
    """(linear, quadratic) terms of the kinematic ``curve`` ('camber', 'toe', 'caster', 'track_change',
    'wheel_movement') of the suspension corner ``sp`` as the model uses it: its polynomial, or where a table
    is given the table's central differences over ±:data:`LINEARISATION_TRAVEL` about the design position
    (f(h) − f(−h))/2h and (f(h) − 2 f(0) + f(−h))/2h², evaluated by the model's own table kernel (the
    K&C rig measures a table the same way). For the linear theories (understeer, the simple models)."""
    from vdlab.params.schema import KINEMATIC_CURVES

    _name, table, linear, quadratic, _limit, _unit = next(c for c in KINEMATIC_CURVES if c[0] == curve)
    values = getattr(sp, table)
    if values is None:
        return float(getattr(sp, linear)), float(getattr(sp, quadratic))
    smooth = sp.kinematic_table_interpolation == "smooth"
    travel = np.asarray(sp.kinematic_table_travel, dtype=float)
    packed = np.concatenate([travel, np.asarray(values, dtype=float), hermite_slopes(travel, values, smooth)])
    h, n = LINEARISATION_TRAVEL, len(travel)
    up, mid, down = (kinematic_curve(0.0, 0.0, packed, 0, n, 1.0 if smooth else 0.0, z)[0] for z in (h, 0.0, -h))
    return (up - down) / (2 * h), (up - 2 * mid + down) / (2 * h * h)


@jit
def camber_force_slope(camber_stiffness, fz, fz0, fy, mu_y):
    """dFy/dγ [N/rad] of a tire at load ``fz`` and lateral force ``fy`` (ISO-W inclination): the camber
    stiffness at the static load ``fz0`` scaled with the load and faded to zero at full sliding,
    C_γ (Fz/Fz₀) (1 − |Fy|/(μ_y Fz)) (module docstring)."""
    if fz <= 0.0 or fz0 <= 0.0 or mu_y <= 0.0:
        return 0.0
    fade = 1.0 - abs(fy) / (mu_y * fz)
    if fade <= 0.0:
        return 0.0
    return camber_stiffness * (fz / fz0) * fade


@jit
def compliance_lateral_force(fy0, slope, per_lateral_force, d_inclination_fx):
    """The lateral force [N] at the compliance camber's fixed point with the tire linearised in the
    inclination: Fy = Fy₀ + C' (−c_γF Fy + Δγ_X) → (Fy₀ + C' Δγ_X)/(1 + C' c_γF), with the first pass's
    ``fy0``, the slope C' (:func:`camber_force_slope`), c_γF and the longitudinal force's inclination change
    Δγ_X. A denominator below 1/2 (a compliance camber that would more than double the force, far beyond
    the schema's typical range) is held at 1/2."""
    denominator = 1.0 + slope * per_lateral_force
    if denominator < 0.5:
        denominator = 0.5
    return (fy0 + slope * d_inclination_fx) / denominator
