"""The vehicle data schema: every parameter of a vehicle, declared once.

Groups follow the input modules of the course's simulation program:
General, Suspension, Tire, Steering, Engine, Transmission, Brakes and
Resistances, plus a free-text Info block (name, class, sources).
Suspension and Tire are given per axle (``front``, ``rear``) and may be
overridden per wheel (``fl``, ``fr``, ``rl``, ``rr``) with only the keys
that differ.

Axes are ISO 8855 (x forward, y left, z up); every value is SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterator

import numpy as np
from pydantic import BaseModel, PrivateAttr, ValidationError, create_model, model_validator

from vdlab.params.fields import Section, choice, curve, flag, numbers, quantity, text, texts
from vdlab.params.derived import CURVE_MAX_POINTS

WHEELS = ("fl", "fr", "rl", "rr")


class Info(Section):
    """Who the vehicle is and where its numbers come from."""

    name: text("Name of the vehicle")
    vehicle_class: text("Class: city car, compact hatchback, mid-size sedan, SUV, sports car, light van...",
                        default="unspecified")
    description: text("One line on the vehicle and what it represents", default="")
    sources: texts("Where the main figures come from (manufacturer data sheets, ...)")
    estimates: texts("Which values are estimates, and by which method")


class General(Section):
    """Masses, dimensions, centre of gravity and inertia of the complete vehicle."""

    mass: quantity("kg", "Total vehicle mass in running order, m", typical=(700, 3500), gt=0, symbol="m")
    unsprung_mass_front: quantity("kg", "Unsprung mass of one front corner (wheel, tire, hub, brake, "
                                  "part of the links), mu1", typical=(25, 70), gt=0, symbol="mu1")
    unsprung_mass_rear: quantity("kg", "Unsprung mass of one rear corner, mu2", typical=(20, 70), gt=0,
                                 symbol="mu2")
    wheelbase: quantity("m", "Wheelbase, L", typical=(2.0, 3.5), gt=0, symbol="L")
    track_front: quantity("m", "Front track width, t1", typical=(1.2, 1.8), gt=0, symbol="t1")
    track_rear: quantity("m", "Rear track width, t2", typical=(1.2, 1.8), gt=0, symbol="t2")
    cg_to_front_axle: quantity("m", "Horizontal distance from the centre of gravity to the front axle, l1",
                               typical=(0.8, 1.8), gt=0, symbol="l1")
    cg_to_rear_axle: quantity("m", "Horizontal distance from the centre of gravity to the rear axle, l2",
                              typical=(0.8, 1.8), gt=0, symbol="l2")
    cg_height: quantity("m", "Height of the centre of gravity above the ground, h", typical=(0.4, 0.9),
                        gt=0, symbol="h")
    roll_inertia: quantity("kg*m^2", "Moment of inertia about the x axis through the CG, Ix",
                           typical=(250, 1200), gt=0, symbol="Ix")
    pitch_inertia: quantity("kg*m^2", "Moment of inertia about the y axis through the CG, Iy",
                            typical=(800, 5000), gt=0, symbol="Iy")
    yaw_inertia: quantity("kg*m^2", "Moment of inertia about the z axis through the CG, Iz",
                          typical=(900, 5500), gt=0, symbol="Iz")
    product_inertia_xy: quantity("kg*m^2", "Product of inertia Ixy = ∫xy dm (usually 0 by symmetry)",
                                 default=0.0, typical=(-50, 50), symbol="Ixy")
    product_inertia_xz: quantity("kg*m^2", "Product of inertia Ixz = ∫xz dm", default=0.0,
                                 typical=(-150, 150), symbol="Ixz")
    product_inertia_yz: quantity("kg*m^2", "Product of inertia Iyz = ∫yz dm (usually 0 by symmetry)",
                                 default=0.0, typical=(-50, 50), symbol="Iyz")
    width: quantity("m", "Overall body width without mirrors, w", typical=(1.5, 2.1), gt=0, symbol="w")
    length: quantity("m", "Overall length", typical=(3.0, 5.5), gt=0)
    height: quantity("m", "Overall height", typical=(1.1, 2.2), gt=0)

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        if abs(self.cg_to_front_axle + self.cg_to_rear_axle - self.wheelbase) > 1e-3:
            problems.append(
                f"cg_to_front_axle + cg_to_rear_axle = {self.cg_to_front_axle + self.cg_to_rear_axle:.4f} m "
                f"differs from wheelbase = {self.wheelbase:.4f} m (l1 + l2 must equal L within 1 mm)"
            )
        if self.cg_height >= self.height:
            problems.append(f"cg_height = {self.cg_height} m is not below the vehicle height = {self.height} m")
        unsprung = 2 * (self.unsprung_mass_front + self.unsprung_mass_rear)
        if unsprung >= self.mass:
            problems.append(f"the four unsprung masses ({unsprung} kg) are not less than mass = {self.mass} kg")
        tensor = inertia_tensor(self)
        eig = np.linalg.eigvalsh(tensor)
        if eig.min() <= 0:
            problems.append(
                "the inertia tensor [[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]] is not positive "
                f"definite (eigenvalues {np.array2string(eig, precision=1)} kg m^2)"
            )
        elif any(2 * e >= eig.sum() for e in eig):
            problems.append("the principal moments of inertia violate the triangle inequality (I1 < I2 + I3)")
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        return self


def inertia_tensor(general: General) -> np.ndarray:
    """Inertia tensor of the vehicle about its CG in vehicle axes [kg m²]."""
    g = general
    return np.array([
        [g.roll_inertia, -g.product_inertia_xy, -g.product_inertia_xz],
        [-g.product_inertia_xy, g.pitch_inertia, -g.product_inertia_yz],
        [-g.product_inertia_xz, -g.product_inertia_yz, g.yaw_inertia],
    ])


# The kinematic curves against wheel travel, declared once (model.kinematics reads them in this order):
# (curve, its table, its polynomial's linear and quadratic terms, |slope| limit of a table [unit/m], unit)
KINEMATIC_CURVES = (
    ("camber", "camber_table", "camber_gain", "camber_gain_quadratic", 10.0, "rad"),
    ("toe", "toe_table", "bump_steer", "bump_steer_quadratic", 5.0, "rad"),
    ("caster", "caster_table", "caster_gain", "caster_gain_quadratic", 10.0, "rad"),
    ("track_change", "track_change_table", "track_change", "track_change_quadratic", 2.0, "m"),
    ("wheel_movement", "wheel_movement_table", "longitudinal_wheel_movement",
     "longitudinal_wheel_movement_quadratic", 2.0, "m"),
)


# the compliances (kinematics.py): with the curves above, the K&C data that kinematics_and_compliance switches
KC_COMPLIANCES = ("lateral_force_compliance_steer", "lateral_force_compliance_camber",
                  "aligning_moment_compliance_steer", "aligning_moment_compliance_camber",
                  "longitudinal_force_compliance_steer",
                  "longitudinal_force_compliance_camber", "lateral_compliance", "longitudinal_compliance")


def without_kc(sp):
    """The suspension corner ``sp`` with its K&C data (curves, tables, compliances) at their defaults (zero):
    what the model uses where kinematics_and_compliance is false."""
    zero = {name: 0.0 for c in KINEMATIC_CURVES for name in c[2:4]}
    zero.update({c[1]: None for c in KINEMATIC_CURVES})
    zero.update({name: 0.0 for name in KC_COMPLIANCES})
    zero["kinematic_table_travel"] = None
    return sp.model_copy(update=zero)


def kc_cleared() -> dict:
    """Changes (for ``Vehicle.with_changes``) that set both axles' K&C coefficients to zero and switch their
    K&C on: a car whose wheels keep the body's camber and their static toe, ready for K&C data of one's own."""
    names = [name for c in KINEMATIC_CURVES for name in c[2:4]] + list(KC_COMPLIANCES)
    changes = {f"suspension.{axle}.{name}": 0.0 for axle in ("front", "rear") for name in names}
    changes.update({f"suspension.{axle}.kinematics_and_compliance": True for axle in ("front", "rear")})
    return changes


def kc_off() -> dict:
    """Changes (for ``Vehicle.with_changes``) that switch both axles' K&C data off, keeping them in the file:
    the wheels keep the body's camber and their static toe and move vertically (100 % roll camber), the car
    as the model ran it before it had K&C curves (an on/off comparison of the suspension's kinematics)."""
    return {f"suspension.{axle}.kinematics_and_compliance": False for axle in ("front", "rear")}


def kc_in_use(sp):
    """The suspension corner as the model uses it: ``sp``, or :func:`without_kc` of it where its
    kinematics_and_compliance switch is off."""
    return sp if sp.kinematics_and_compliance else without_kc(sp)


def kinematic_table_problems(sp) -> list:
    """What is wrong with a suspension's kinematic tables (one line each: field, value, what was expected)."""
    problems = []
    travel = sp.kinematic_table_travel
    given = [c for c in KINEMATIC_CURVES if getattr(sp, c[1]) is not None]
    if travel is None:
        problems += [f"{c[1]} needs kinematic_table_travel, the wheel travel points of the table" for c in given]
        return problems
    z = np.asarray(travel)
    if not given:
        problems.append("kinematic_table_travel is given but no *_table (camber_table, toe_table, caster_table, "
                        "track_change_table, wheel_movement_table) uses it")
    if np.any(np.diff(z) <= 0):
        return problems + [f"kinematic_table_travel must be strictly increasing, got {list(z)} m"]
    if not z[0] <= 0.0 <= z[-1]:
        problems.append(f"kinematic_table_travel must span the design position 0, got {z[0]:g} to {z[-1]:g} m")
    for _curve, table, linear, quadratic, slope_limit, unit in given:
        f = np.asarray(getattr(sp, table))
        if len(f) != len(z):
            problems.append(f"{table} has {len(f)} points but kinematic_table_travel has {len(z)}")
            continue
        if getattr(sp, linear) != 0.0 or getattr(sp, quadratic) != 0.0:
            problems.append(f"{table} and {linear}/{quadratic} both give the curve: expected one of them "
                            f"(got {linear} = {getattr(sp, linear):g}, {quadratic} = {getattr(sp, quadratic):g})")
        if z[0] <= 0.0 <= z[-1]:
            at0 = float(np.interp(0.0, z, f))
            if abs(at0) > 1e-6:  # a micro-radian / micrometre: a rounding of the report, not a static offset
                problems.append(f"{table}: got {at0:g} {unit} at zero travel, expected 0 (the table gives the "
                                "change from the design position; the static value is a setting of its own)")
        slopes = np.diff(f) / np.diff(z)
        if np.any(np.abs(slopes) > slope_limit):
            problems.append(f"{table}: got a slope of {slopes[np.argmax(np.abs(slopes))]:g} {unit}/m, expected "
                            f"at most {slope_limit:g} {unit}/m in magnitude (a wrong unit or travel column?)")
    return problems


class SuspensionAxle(Section):
    """Suspension of one corner, given per axle."""

    spring_rate: quantity("N/m", "Spring rate at the wheel (motion ratio included), Km", typical=(12e3, 60e3),
                          gt=0, symbol="Km")
    damper_velocity: curve("m/s", "Damper curve: velocity points at the wheel, negative in rebound, "
                           "positive in bump (compression), increasing", min_length=2,
                           limits=(-20.0, 20.0))  # no damper test rig goes beyond 20 m/s
    damper_force: curve("N", "Damper curve: force at each velocity point, same sign as the velocity",
                        min_length=2, limits=(-1e6, 1e6))  # 100 t: beyond any road-vehicle damper
    longitudinal_bar_height: quantity("m", "Height above the ground of the body-side pivot of the "
                                      "longitudinal bar (pitch pole); sets anti-dive / anti-squat (ignored where "
                                      "longitudinal_wheel_movement or wheel_movement_table is given)",
                                      default=0.0, typical=(0.0, 0.5), ge=0)
    longitudinal_bar_length: quantity("m", "Horizontal distance from the wheel centre to the body-side pivot "
                                      "of the longitudinal bar, towards the vehicle centre", default=1.0,
                                      typical=(0.3, 5.0), gt=0)
    transversal_bar_height: quantity("m", "Height above the ground of the body-side pivot of the transversal "
                                     "bar; with its lateral position it sets the roll centre height (its jacking is "
                                     "ignored where track_change or track_change_table is given)",
                                     typical=(0.0, 0.6), ge=0)
    transversal_bar_length: quantity("m", "Lateral distance from the tire contact point to the body-side "
                                     "pivot of the transversal bar (swing-arm length, towards the centre)",
                                     typical=(0.3, 5.0), gt=0)
    anti_roll_bar_lever: quantity("m", "Anti-roll bar lever arm length, lb", optional=True, default=None,
                                  typical=(0.15, 0.35), gt=0, symbol="lb")
    anti_roll_bar_length: quantity("m", "Anti-roll bar torsion length, Lb", optional=True, default=None,
                                   typical=(0.8, 1.4), gt=0, symbol="Lb")
    anti_roll_bar_shear_modulus: quantity("Pa", "Shear modulus of the bar material, G (steel: 79-81 GPa)",
                                          optional=True, default=None, typical=(75e9, 82e9), gt=0, symbol="G")
    anti_roll_bar_polar_moment: quantity("m^4", "Polar second moment of area of the bar section, "
                                         "I0 = π d⁴ / 32 for a solid bar", optional=True, default=None,
                                         typical=(2e-9, 3e-8), gt=0, symbol="I0")
    static_camber: quantity("rad", "Static camber angle, positive with the top of the wheel outwards",
                            default=0.0, typical=(-0.04, 0.01),
                            limits=(-0.2, 0.2))  # 11.5 deg: beyond any road-vehicle setting
    static_toe: quantity("rad", "Static toe angle of the wheel, positive toe-in (the front of the wheel "
                         "towards the vehicle centreline); an alignment setting, per wheel to trim a drift",
                         default=0.0, typical=(-0.005, 0.005), limits=(-0.05, 0.05))  # 2.9 deg
    # suspension kinematics and compliance (K&C): zero reproduces a wheel that keeps the body's camber and toe
    camber_gain: quantity("rad/m", "Camber change per unit wheel travel in bump, dγ/dz (camber positive with the "
                          "top of the wheel outwards; a double wishbone gains negative camber in bump)",
                          default=0.0, typical=(-1.0, 0.2),
                          limits=(-10.0, 10.0))  # 5.7 deg per 10 mm: beyond any road suspension
    camber_gain_quadratic: quantity("rad/m^2", "Quadratic term of the camber curve: camber change "
                                    "camber_gain z + camber_gain_quadratic z² at wheel travel z",
                                    default=0.0, typical=(-10.0, 10.0), limits=(-500.0, 500.0))
    bump_steer: quantity("rad/m", "Toe change per unit wheel travel in bump (positive toe-in, the front of the "
                         "wheel towards the centreline); in roll it gives the roll steer",
                         default=0.0, typical=(-0.2, 0.2),
                         limits=(-5.0, 5.0))  # 2.9 deg per 10 mm: beyond any road suspension
    bump_steer_quadratic: quantity("rad/m^2", "Quadratic term of the toe curve: toe change "
                                   "bump_steer z + bump_steer_quadratic z² at wheel travel z",
                                   default=0.0, typical=(-5.0, 5.0), limits=(-500.0, 500.0))
    lateral_force_compliance_steer: quantity("rad/N", "Steer change of the wheel per unit lateral tire force, "
                                             "positive turning the wheel towards the force (a force behind "
                                             "the steering axis turns it away: negative)", default=0.0,
                                             typical=(-5e-6, 5e-6),
                                             limits=(-1e-4, 1e-4))  # 5.7 deg per kN: beyond any bushing
    lateral_force_compliance_camber: quantity("rad/N", "Camber change of the wheel per unit lateral tire force, "
                                              "positive leaning the top of the wheel towards the force "
                                              "(bushings let it lean away: negative)", default=0.0,
                                              typical=(-5e-6, 0.0), limits=(-1e-4, 1e-4))
    aligning_moment_compliance_steer: quantity("rad/(N*m)", "Steer change of the wheel per unit aligning "
                                               "moment, in the moment's direction (steering and bushing "
                                               "compliance at the road wheel)", default=0.0,
                                               typical=(0.0, 2e-4), ge=0,
                                               limits=(0.0, 1e-2))  # 0.6 deg per N m: a broken linkage
    aligning_moment_compliance_camber: quantity("rad/(N*m)", "Camber change of the wheel per unit aligning "
                                                "moment, positive leaning the top of the wheel the way the "
                                                "moment turns its front (the moment in the place of the force "
                                                "of lateral_force_compliance_camber; a strut's top mount and "
                                                "bushings couple the two)", default=0.0,
                                                typical=(-5e-5, 5e-5),
                                                limits=(-1e-3, 1e-3))  # 0.06 deg per N m: beyond any mount
    # the rest of the K&C data (kinematics.py): caster, track and wheelbase change against wheel travel,
    # compliance under the longitudinal force and of the wheel centre; zero (the default) changes nothing
    static_caster: quantity("rad", "Static caster angle of the steering axis, positive with its top rearwards "
                            "(reported in the caster channel with the caster curve's change)", default=0.0,
                            typical=(0.0, 0.15), limits=(-0.3, 0.5))  # 29 deg: beyond any road vehicle
    caster_gain: quantity("rad/m", "Caster change per unit wheel travel in bump, dcaster/dz (positive: the "
                          "axis' top moves rearwards in bump)", default=0.0, typical=(-0.5, 0.5),
                          limits=(-10.0, 10.0))  # 5.7 deg per 10 mm: beyond any road suspension
    caster_gain_quadratic: quantity("rad/m^2", "Quadratic term of the caster curve: caster change "
                                    "caster_gain z + caster_gain_quadratic z² at wheel travel z", default=0.0,
                                    typical=(-10.0, 10.0), limits=(-500.0, 500.0))
    track_change: quantity("1", "Half-track change per unit wheel travel in bump, dy/dz (lateral movement of "
                           "the wheel centre and contact point, positive outwards). It scrubs the tire "
                           "(lateral slip velocity dy/dz ż) and sets the roll centre height dy/dz t/2 "
                           "(Milliken ch. 17): where it is given (or track_change_table) it replaces the "
                           "transversal bar's jacking, which is then ignored", default=0.0, typical=(-0.2, 0.4),
                           limits=(-2.0, 2.0))  # a 63 deg swing arm: beyond any road suspension
    track_change_quadratic: quantity("1/m", "Quadratic term of the half-track change: track_change z + "
                                     "track_change_quadratic z² at wheel travel z", default=0.0,
                                     typical=(-5.0, 5.0), limits=(-100.0, 100.0))
    longitudinal_wheel_movement: quantity("1", "Longitudinal movement of the wheel centre and contact point per "
                                          "unit wheel travel in bump, dx/dz, positive forwards: the side-view "
                                          "swing arm's slope, tan of the anti-dive (front) or anti-lift/anti-"
                                          "squat (rear, negative) angle (Milliken ch. 17; Gillespie ch. 7). "
                                          "Where it is given (or wheel_movement_table) it replaces the "
                                          "longitudinal bar, which is then ignored", default=0.0,
                                          typical=(-0.3, 0.3), limits=(-2.0, 2.0))
    longitudinal_wheel_movement_quadratic: quantity("1/m", "Quadratic term of the longitudinal wheel movement: "
                                                    "longitudinal_wheel_movement z + ..._quadratic z²",
                                                    default=0.0, typical=(-5.0, 5.0), limits=(-100.0, 100.0))
    kinematic_table_travel: curve("m", "Wheel travel points of the kinematic tables (positive in bump, "
                                  "increasing, through the design position 0), as a K&C rig report lists "
                                  "them; each *_table below gives one curve's change at these points instead "
                                  "of its polynomial", optional=True, default=None, min_length=2,
                                  limits=(-0.3, 0.3))  # a rig's stroke is about ±0.1 m
    camber_table: curve("rad", "Camber change at each kinematic_table_travel point (top outwards positive, "
                        "0 at zero travel), instead of camber_gain", optional=True, default=None, min_length=2,
                        limits=(-0.2, 0.2))
    toe_table: curve("rad", "Toe change at each kinematic_table_travel point (toe-in positive, 0 at zero "
                     "travel), instead of bump_steer", optional=True, default=None, min_length=2,
                     limits=(-0.1, 0.1))
    caster_table: curve("rad", "Caster change at each kinematic_table_travel point (0 at zero travel), instead "
                        "of caster_gain", optional=True, default=None, min_length=2, limits=(-0.3, 0.3))
    track_change_table: curve("m", "Half-track change at each kinematic_table_travel point (outwards positive, "
                              "0 at zero travel), instead of track_change", optional=True, default=None,
                              min_length=2, limits=(-0.1, 0.1))
    wheel_movement_table: curve("m", "Longitudinal wheel-centre movement at each kinematic_table_travel point "
                                "(forwards positive, 0 at zero travel), instead of longitudinal_wheel_movement",
                                optional=True, default=None, min_length=2, limits=(-0.1, 0.1))
    kinematics_and_compliance: flag("Use this axle's K&C data (the camber, toe, caster, track-change and "
                                    "wheel-movement curves or tables, the compliances); false keeps them in the "
                                    "file unused: the wheels then keep the body's camber and their static toe, "
                                    "move vertically, and the bars alone give roll centre and anti-dive",
                                    default=True)
    kinematic_table_interpolation: choice("Interpolation of the kinematic tables: 'linear' (piecewise linear) or "
                                          "'smooth' (monotone cubic, Fritsch-Carlson: a continuous slope and no "
                                          "overshoot between the points); beyond the ends the end slope goes on",
                                          ("linear", "smooth"), default="linear")
    longitudinal_force_compliance_steer: quantity("rad/N", "Toe change of the wheel per unit longitudinal tire "
                                                  "force (toe-in positive for a forward force: a wheel that "
                                                  "toes in under braking has a negative value)", default=0.0,
                                                  typical=(-5e-6, 5e-6), limits=(-1e-4, 1e-4))
    longitudinal_force_compliance_camber: quantity("rad/N", "Camber change of the wheel per unit longitudinal "
                                                   "tire force (top outwards positive for a forward force)",
                                                   default=0.0, typical=(-3e-6, 3e-6), limits=(-1e-4, 1e-4))
    lateral_compliance: quantity("m/N", "Lateral movement of the wheel centre per unit lateral tire force, "
                                 "towards the force (bushings); in series with the tire's lateral stiffness it "
                                 "lengthens the relaxation length by C_alpha times it", default=0.0,
                                 typical=(0.0, 1.5e-6), ge=0, limits=(0.0, 1e-4))  # 100 mm per kN: no link
    longitudinal_compliance: quantity("m/N", "Longitudinal movement of the wheel centre per unit longitudinal "
                                      "tire force, in its direction (the recession bushings); in series with "
                                      "the tire it lengthens the longitudinal relaxation length by C_kappa times "
                                      "it", default=0.0, typical=(0.0, 5e-6), ge=0, limits=(0.0, 1e-4))
    bump_stop_clearance: quantity("m", "Wheel travel in bump from the static position to the bump stop",
                                  typical=(0.04, 0.12), gt=0)
    rebound_stop_clearance: quantity("m", "Wheel travel in rebound from the static position to the rebound "
                                     "stop", typical=(0.05, 0.15), gt=0)
    bump_stop_stiffness: quantity("N/m", "Stiffness of the bump and rebound stops", default=5e5,
                                  typical=(1e5, 2e6), gt=0)

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        v, f = np.asarray(self.damper_velocity), np.asarray(self.damper_force)
        if len(v) != len(f):
            problems.append(f"damper_velocity has {len(v)} points but damper_force has {len(f)}")
        elif np.any(np.diff(v) <= 0):
            problems.append(f"damper_velocity must be strictly increasing, got {list(v)}")
        elif np.any(np.diff(f) < 0):
            problems.append(f"damper_force must not decrease with velocity (a passive damper), got {list(f)}")
        elif np.any(v * f < 0):
            problems.append("damper_force must have the sign of damper_velocity (it opposes the motion)")
        bar = [self.anti_roll_bar_lever, self.anti_roll_bar_length, self.anti_roll_bar_shear_modulus,
               self.anti_roll_bar_polar_moment]
        if any(b is not None for b in bar) and any(b is None for b in bar):
            problems.append("an anti-roll bar needs all of anti_roll_bar_lever, anti_roll_bar_length, "
                            "anti_roll_bar_shear_modulus and anti_roll_bar_polar_moment (or none of them)")
        problems += kinematic_table_problems(self)
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        return self

    @property
    def anti_roll_bar_torsional_stiffness(self) -> float:
        """Torsional stiffness of the bar, G I0 / Lb [N m/rad] (0 without a bar)."""
        if self.anti_roll_bar_polar_moment is None:
            return 0.0
        return self.anti_roll_bar_shear_modulus * self.anti_roll_bar_polar_moment / self.anti_roll_bar_length


class TireAxle(Section):
    """Tire and wheel of one corner, given per axle."""

    model: choice("Tire model: 'dugoff', 'pacejka89' (Pacejka 1989 magic formula) or 'mf' (Magic Formula "
                  "5.2/6.1 from tir_file)", ("dugoff", "pacejka89", "mf"))
    tir_file: text("Path of the .tir tire property file, relative to the vehicle file (model = 'mf')",
                   optional=True, default=None)
    friction: quantity("1", "Peak tire-road friction coefficient (adherence), mu, of the Dugoff model (Pacejka and "
                       "Magic Formula tires carry their friction in their coefficients)",
                       optional=True, default=None, typical=(0.3, 1.2), gt=0, symbol="mu")
    unloaded_radius: quantity("m", "Unloaded (free) tire radius, R0", optional=True, default=None,
                              typical=(0.25, 0.45), gt=0, symbol="R0")
    loaded_radius: quantity("m", "Static loaded radius at the nominal load, Rl", optional=True, default=None,
                            typical=(0.24, 0.44), gt=0, symbol="Rl")
    vertical_stiffness: quantity("N/m", "Tire vertical stiffness, kt", optional=True, default=None,
                                 typical=(150e3, 400e3), gt=0, symbol="kt")
    vertical_damping: quantity("N*s/m", "Tire vertical damping", default=100.0, typical=(0, 1000), ge=0)
    longitudinal_stiffness: quantity("N", "Longitudinal slip stiffness dFx/dκ at κ = 0 and nominal load, Cx",
                                     optional=True, default=None, typical=(5e4, 3e5), gt=0, symbol="Cx")
    cornering_stiffness: quantity("N/rad", "Cornering stiffness dFy/dα at α = 0 and nominal load, Cα",
                                  optional=True, default=None, typical=(3e4, 1.5e5), gt=0, symbol="Cα")
    relaxation_length_x: quantity("m", "Longitudinal relaxation length, σx", optional=True, default=None,
                                  typical=(0.1, 0.8), gt=0, symbol="σx")
    relaxation_length_y: quantity("m", "Lateral relaxation length, σy", optional=True, default=None,
                                  typical=(0.2, 1.0), gt=0, symbol="σy")
    wheel_mass: quantity("kg", "Mass of the wheel and tire (part of the unsprung mass)", typical=(10, 35),
                         gt=0)
    wheel_inertia: quantity("kg*m^2", "Spin moment of inertia of the wheel, tire, hub and brake disc, Iw",
                            typical=(0.5, 2.5), gt=0, symbol="Iw")
    pressure: quantity("Pa", "Inflation pressure (Magic Formula files use it)", optional=True, default=None,
                       typical=(1.6e5, 3.5e5), gt=0)
    friction_speed_decay: quantity("s/m", "Dugoff friction reduction with sliding speed, As: "
                                   "mu = mu0 (1 - As vs)", default=0.01, typical=(0.0, 0.03), ge=0, symbol="As")
    pacejka_a: numbers("Pacejka '89 lateral coefficients a0..a13, 14 numbers (Fz in kN, angles in deg); "
                       "omitted: the 1987 passenger-car set (Bakker, Nyborg & Pacejka, SAE 870421)", count=14)
    pacejka_b: numbers("Pacejka '89 longitudinal coefficients b0..b8, 9 numbers (Fz in kN, slip in %); "
                       "omitted: the 1987 passenger-car set", count=9)
    pacejka_c: numbers("Pacejka '89 aligning-moment coefficients c0..c13, 14 numbers; omitted: the 1987 set",
                       count=14)

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        if self.model == "mf" and not self.tir_file:
            problems.append("model = 'mf' needs tir_file, the path of a .tir tire property file")
        if self.model != "mf":
            for name in ("unloaded_radius", "loaded_radius", "vertical_stiffness", "relaxation_length_x",
                         "relaxation_length_y"):
                if getattr(self, name) is None:
                    problems.append(f"{name} is required for model = '{self.model}'")
        if self.model == "dugoff":
            for name in ("friction", "longitudinal_stiffness", "cornering_stiffness"):
                if getattr(self, name) is None:
                    problems.append(f"{name} is required for model = 'dugoff'")
        if (self.unloaded_radius is not None and self.loaded_radius is not None
                and self.loaded_radius >= self.unloaded_radius):
            problems.append(f"loaded_radius = {self.loaded_radius} m must be less than "
                            f"unloaded_radius = {self.unloaded_radius} m")
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        return self



def _annotated_override(axle: type[Section]) -> type[Section]:
    # Keep unit conversion in the overrides: reuse the axle's validators by
    # validating the merged corner (see corner()), and accept raw values here.
    fields = {name: (Any, None) for name in axle.model_fields}
    model = create_model(f"{axle.__name__}Override", __base__=Section, **fields)
    model.__doc__ = f"Per-wheel override of {axle.__name__}: only the keys that differ from the axle."
    return model


SuspensionOverride = _annotated_override(SuspensionAxle)
TireOverride = _annotated_override(TireAxle)


_WHEEL_INDEX = {w: i for i, w in enumerate(WHEELS)}


class _PerWheel(Section):
    """Shared logic of the per-axle groups with per-wheel overrides."""

    _corners: tuple = PrivateAttr(default=())

    def corner(self, wheel: str):
        """The section that applies to ``wheel`` ('fl', 'fr', 'rl', 'rr')."""
        # read from pydantic's private-attribute slot: ``self._corners`` goes through pydantic's __getattr__,
        # five times slower, and a run's set-up asks for a corner a hundred times
        return self.__pydantic_private__["_corners"][_WHEEL_INDEX[wheel]]

    @property
    def corners(self) -> tuple:
        return self.__pydantic_private__["_corners"]

    @model_validator(mode="after")
    def _merge(self):
        corners = []
        problems = []
        for wheel in WHEELS:
            axle = self.front if wheel[0] == "f" else self.rear
            override = getattr(self, wheel)
            if override is None:
                corners.append(axle)
                continue
            # the axle's values without its unset optional keys (None is not a value to validate again)
            given = override.model_dump(exclude_none=True)
            try:
                corners.append(type(axle).model_validate({**axle.model_dump(exclude_none=True), **given}))
            except ValidationError as exc:
                for err in exc.errors():
                    loc = ".".join(str(p) for p in err["loc"])
                    for line in err["msg"].removeprefix("Value error, ").split("\n"):
                        problems.append(f"{wheel}.{loc}: {line}" if loc else f"{wheel}: {line}")
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        self._corners = tuple(corners)
        return self


class Suspension(_PerWheel):
    """Suspension per axle, overridable per wheel."""

    front: SuspensionAxle
    rear: SuspensionAxle
    fl: SuspensionOverride | None = None
    fr: SuspensionOverride | None = None
    rl: SuspensionOverride | None = None
    rr: SuspensionOverride | None = None


class Tire(_PerWheel):
    """Tires and wheels per axle, overridable per wheel."""

    front: TireAxle
    rear: TireAxle
    fl: TireOverride | None = None
    fr: TireOverride | None = None
    rl: TireOverride | None = None
    rr: TireOverride | None = None


COLUMN_MODE_LIMIT = 500.0  # rad/s: the fastest mode of the rack on a compliant column (Steering._column_mode)


class Steering(Section):
    """Steering-wheel angle to road-wheel angles; the steering system's geometry, column, gear and assist
    (the steering torque, :mod:`vdlab.model.steering_system`)."""

    ratio: quantity("1", "Overall steering ratio, steering-wheel angle / mean road-wheel angle, i_s",
                    typical=(12, 20), gt=1, symbol="i_s")
    ackermann: quantity("1", "Ackermann fraction of the steering geometry: 1 = full Ackermann, 0 = parallel "
                        "steer, negative = anti-Ackermann; used when no geometry table is given", default=1.0,
                        typical=(-0.2, 1.2), ge=-1, le=1.5)
    geometry_inner: curve("rad", "Steering geometry table: inner road-wheel angle (optional; replaces "
                          "ackermann)", optional=True, default=None, min_length=2,
                          limits=(-1.5, 1.5))  # a road wheel turns less than 86 deg
    geometry_outer: curve("rad", "Steering geometry table: outer road-wheel angle at each inner angle",
                          optional=True, default=None, min_length=2, limits=(-1.5, 1.5))
    max_steering_wheel_angle: quantity("rad", "Largest steering-wheel angle from straight ahead",
                                       typical=(7.0, 10.0), gt=0)
    # the steering system (model.steering_system): front steering-axis geometry, column, gear and assist
    kingpin_inclination: quantity("rad", "Kingpin (steering-axis) inclination of the front wheels, seen from the "
                                  "front: the axis leans inboard at the top, λ", default=0.0, typical=(0.09, 0.26),
                                  ge=-0.2, le=0.35, symbol="λ")
    caster_trail: quantity("m", "Mechanical (caster) trail at the ground: how far ahead of the contact centre the "
                           "front steering axis meets the ground (K&C rig output; the pneumatic trail is in the "
                           "tire's aligning moment; the caster angle, for the caster's jacking moment, is the "
                           "suspension's static_caster with its curve), n", default=0.0, typical=(0.005, 0.04),
                           ge=-0.05, le=0.15, symbol="n")
    scrub_radius: quantity("m", "Scrub radius (kingpin offset at the ground): how far outboard of the point where "
                           "the front steering axis meets the ground the contact centre lies (negative: inboard), "
                           "r_s", default=0.0, typical=(-0.02, 0.06), ge=-0.1, le=0.15, symbol="r_s")
    steering_arm: quantity("m", "Steering-arm length: rack travel per road-wheel angle (the rack force is the "
                           "kingpin moments over it; optional, without it the rack force is not computed)",
                           optional=True, default=None, typical=(0.10, 0.16), gt=0, le=0.5)
    column_stiffness: quantity("N*m/rad", "Torsional stiffness between steering wheel and pinion (column and "
                               "torsion bar); optional, without it the column is rigid (give steering_damping "
                               "with it: the rack then swings on the column)", optional=True, default=None,
                               typical=(80.0, 400.0), gt=0, le=1e5)
    steering_wheel_inertia: quantity("kg*m^2", "Steering-wheel inertia about the column (used when steering by "
                                     "torque; default a passenger car's)", default=0.04, typical=(0.02, 0.07),
                                     gt=0, le=1.0)
    rack_inertia: quantity("kg*m^2", "Inertia of pinion, rack, tie rods and road wheels about their kingpins, read "
                           "at the steering wheel (through the ratio squared; used when the steering system "
                           "moves on its own; default a passenger car's)", default=0.01, typical=(0.004, 0.03),
                           gt=0, le=1.0)
    steering_damping: quantity("N*m*s/rad", "Viscous damping of the steering gear, read at the steering wheel",
                               default=0.0, typical=(0.05, 0.5), ge=0, le=100.0)
    friction_torque: quantity("N*m", "Coulomb friction of rack and column, read at the steering wheel (acts when "
                              "the steering system moves on its own: steer by torque or a compliant column)",
                              default=0.0, typical=(0.5, 2.5), ge=0, le=50.0)
    assist_input_torque: curve("N*m", "Power-assist boost table: torsion-bar torque points, increasing from 0 "
                               "(optional; without it the steering is manual)", optional=True, default=None,
                               min_length=2, limits=(0.0, 100.0))
    assist_speed: curve("m/s", "Power-assist boost table: vehicle speeds, increasing (one row of assist torques "
                        "per speed)", optional=True, default=None, min_length=1, limits=(0.0, 150.0))
    assist_torque: curve("N*m", "Power-assist boost table: assist torque at the pinion, read at the steering "
                         "wheel, one row per assist_speed with one value per assist_input_torque point, rows one "
                         "after the other", optional=True, default=None, min_length=2, limits=(0.0, 1000.0))

    @model_validator(mode="after")
    def _column_mode(self):
        # the rack swings on the column at sqrt(k / J_r): the explicit step of 1 ms follows a mode up to some
        # 700 rad/s (AB3 on the imaginary axis, |z| < 0.72); 500 rad/s leaves the tires' share of the stiffness
        k, j = self.column_stiffness, self.rack_inertia
        if k is not None and math.sqrt(k / j) > COLUMN_MODE_LIMIT:
            raise ValueError(f"column_stiffness {k:g} N*m/rad on rack_inertia {j:g} kg*m^2 swings at "
                             f"{math.sqrt(k / j):.0f} rad/s, expected at most {COLUMN_MODE_LIMIT:.0f} rad/s (the "
                             f"integration step's reach): a column of at most {COLUMN_MODE_LIMIT ** 2 * j:g} "
                             "N*m/rad, or leave it out for a rigid column")
        return self

    @model_validator(mode="after")
    def _assist_table(self):
        given = [n for n in ("assist_input_torque", "assist_speed", "assist_torque") if getattr(self, n) is not None]
        if given and len(given) < 3:
            missing = sorted({"assist_input_torque", "assist_speed", "assist_torque"} - set(given))
            raise ValueError(f"the power-assist table needs assist_input_torque, assist_speed and assist_torque "
                             f"together; got {', '.join(given)} without {', '.join(missing)}")
        if given:
            inputs, speeds, torque = self.assist_input_torque, self.assist_speed, self.assist_torque
            if inputs[0] != 0.0 or np.any(np.diff(inputs) <= 0):
                raise ValueError(f"assist_input_torque must start at 0 and increase, got {list(inputs)} N*m")
            if np.any(np.diff(speeds) <= 0):
                raise ValueError(f"assist_speed must increase, got {list(speeds)} m/s")
            if len(torque) != len(inputs) * len(speeds):
                raise ValueError(f"assist_torque has {len(torque)} values, expected {len(speeds)} speeds x "
                                 f"{len(inputs)} torque points = {len(inputs) * len(speeds)}")
            rows = np.reshape(torque, (len(speeds), len(inputs)))
            if np.any(rows[:, 0] != 0.0) or np.any(np.diff(rows, axis=1) < 0):
                raise ValueError("each row of assist_torque must start at 0 N*m and not decrease with the "
                                 f"torsion-bar torque (a boost curve), got rows {rows.tolist()}")
        return self

    @model_validator(mode="after")
    def _consistent(self):
        inner, outer = self.geometry_inner, self.geometry_outer
        if (inner is None) != (outer is None):
            raise ValueError("geometry_inner and geometry_outer must be given together")
        if inner is not None:
            if len(inner) != len(outer):
                raise ValueError(f"geometry_inner has {len(inner)} points but geometry_outer has {len(outer)}")
            if np.any(np.diff(inner) <= 0) or np.any(np.diff(outer) <= 0):
                raise ValueError("geometry_inner and geometry_outer must be strictly increasing")
        return self


class Engine(Section):
    """Engine torque curves and limits."""

    torque_curve_speed: curve("rad/s", "Full-load torque curve: engine speeds, increasing (e.g. '1000, 2000, "
                              "3000 rpm')", min_length=5,
                              limits=(0.0, 2100.0))  # 20 000 rpm: beyond any road-vehicle engine
    torque_curve_torque: curve("N*m", "Full-load torque at each speed (the model interpolates the points with a "
                               "monotone cubic, PCHIP)", min_length=5, limits=(0.0, 1e5))  # ten times a truck engine
    drag_torque_speed: curve("rad/s", "Minimum (drag, closed throttle) torque curve: engine speeds, "
                             "increasing", min_length=2, limits=(0.0, 2100.0))
    drag_torque: curve("N*m", "Drag torque at each speed, zero or negative (fitted with a line)", min_length=2,
                       limits=(-1e5, 0.0))
    idle_speed: quantity("rad/s", "Idle speed", typical=(70, 110), gt=0)
    max_speed: quantity("rad/s", "Maximum engine speed (rev limiter)", typical=(500, 900), gt=0)
    inertia: quantity("kg*m^2", "Moment of inertia of the engine and flywheel, Ie", typical=(0.1, 0.4), gt=0,
                      symbol="Ie")

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        for speed, value, name in ((self.torque_curve_speed, self.torque_curve_torque, "torque_curve"),
                                   (self.drag_torque_speed, self.drag_torque, "drag_torque")):
            if len(speed) != len(value):
                problems.append(f"{name}: {len(speed)} speeds but {len(value)} torques")
            elif len(speed) > CURVE_MAX_POINTS:
                problems.append(f"{name}: {len(speed)} points, at most {CURVE_MAX_POINTS} are used by the model")
            elif np.any(np.diff(speed) <= 0):
                problems.append(f"{name}: engine speeds must be increasing, got "
                                f"{[round(s * 30 / np.pi) for s in speed]} rpm")
        if np.any(np.asarray(self.torque_curve_torque) <= 0):
            problems.append("torque_curve_torque must be positive")
        if np.any(np.asarray(self.drag_torque) > 0):
            problems.append("drag_torque must be zero or negative (it brakes the engine)")
        if self.idle_speed >= self.max_speed:
            problems.append(f"idle_speed ({self.idle_speed:.1f} rad/s) must be below max_speed "
                            f"({self.max_speed:.1f} rad/s)")
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        return self


class Transmission(Section):
    """Gearbox, final drive and driveline."""

    gear_ratios: curve("1", "Gear ratios, first gear first (engine speed / gearbox output speed)",
                       min_length=1, limits=(0.05, 50.0))  # crawler first gears stay below 20
    reverse_ratio: quantity("1", "Reverse gear ratio (given positive)", typical=(2.8, 4.5), gt=0)
    final_drive_ratio: quantity("1", "Final-drive (differential) ratio", typical=(2.5, 4.8), gt=0)
    efficiencies: curve("1", "Driveline efficiency in each gear, final drive included", min_length=1,
                        limits=(0.0, 1.0))
    drive: choice("Driven wheels: 'front', 'rear' or 'all'", ("front", "rear", "all"))
    torque_split_front: quantity("1", "Share of the drive torque sent to the front axle (all-wheel drive)",
                                 default=0.5, ge=0, le=1)
    gearbox_inertia: quantity("kg*m^2", "Inertia of the clutch disc and gearbox input, on the engine side",
                              default=0.02, typical=(0.005, 0.08), ge=0)
    driveshaft_inertia: quantity("kg*m^2", "Inertia of the final drive and half-shafts per driven axle, at "
                                 "the wheels", default=0.05, typical=(0.0, 0.3), ge=0)
    clutch_capacity: quantity("N*m", "Largest torque the engaged clutch transmits before it slips",
                              typical=(150, 800), gt=0)
    # differentials (vdlab.model.differentials); the defaults are open differentials and the fixed split
    front_differential: choice("Front axle differential: 'open' (equal torques), 'limited_slip' (torque bias "
                               "ratio and preload) or 'locked' (both wheels at one speed)",
                               ("open", "limited_slip", "locked"), default="open")
    front_differential_bias_ratio: quantity("1", "Torque bias ratio TBR of a limited-slip front differential: "
                                            "the slower wheel carries at most TBR times the faster one's torque",
                                            default=2.0, typical=(1.5, 4.0), ge=1, limits=(1.0, 20.0),
                                            symbol="TBR")
    front_differential_preload: quantity("N*m", "Preload torque of a limited-slip front differential: the "
                                         "torque difference it carries whatever the input torque", default=0.0,
                                         typical=(0.0, 150.0), ge=0, limits=(0.0, 2000.0))
    rear_differential: choice("Rear axle differential: 'open', 'limited_slip' or 'locked'",
                              ("open", "limited_slip", "locked"), default="open")
    rear_differential_bias_ratio: quantity("1", "Torque bias ratio TBR of a limited-slip rear differential",
                                           default=2.0, typical=(1.5, 4.0), ge=1, limits=(1.0, 20.0), symbol="TBR")
    rear_differential_preload: quantity("N*m", "Preload torque of a limited-slip rear differential", default=0.0,
                                        typical=(0.0, 150.0), ge=0, limits=(0.0, 2000.0))
    centre_differential: choice("Centre differential of an all-wheel drive: 'open' (torque_split_front), "
                                "'limited_slip', 'locked' (both axles at one speed) or 'coupling' (a hang-on "
                                "clutch moving torque to the slower axle with the axles' speed difference)",
                                ("open", "limited_slip", "locked", "coupling"), default="open")
    centre_differential_bias_ratio: quantity("1", "Torque bias ratio of a limited-slip centre differential",
                                             default=2.0, typical=(1.5, 4.0), ge=1, limits=(1.0, 20.0),
                                             symbol="TBR")
    centre_differential_preload: quantity("N*m", "Preload torque of a limited-slip centre differential",
                                          default=0.0, typical=(0.0, 300.0), ge=0, limits=(0.0, 5000.0))
    coupling_stiffness: quantity("N*m*s/rad", "Torque of a centre coupling per rad/s of the axles' speed "
                                 "difference (at the wheels)", default=200.0, typical=(50.0, 1000.0), gt=0,
                                 limits=(0.0, 1e5))
    coupling_capacity: quantity("N*m", "Largest torque the centre coupling moves between the axles (at the "
                                "wheels)", default=1500.0, typical=(500.0, 4000.0), gt=0, limits=(0.0, 1e5))

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        if len(self.efficiencies) != len(self.gear_ratios):
            problems.append(f"efficiencies has {len(self.efficiencies)} values for {len(self.gear_ratios)} gears")
        if any(not 0 < e <= 1 for e in self.efficiencies):
            problems.append(f"efficiencies must lie in (0, 1], got {list(self.efficiencies)}")
        if any(r <= 0 for r in self.gear_ratios):
            problems.append("gear_ratios must be positive")
        elif np.any(np.diff(self.gear_ratios) >= 0):
            problems.append(f"gear_ratios must decrease from first gear up, got {list(self.gear_ratios)}")
        for axle, driven in (("front", self.drive != "rear"), ("rear", self.drive != "front")):
            kind = getattr(self, f"{axle}_differential")
            if not driven and kind != "open":
                problems.append(f"{axle}_differential = {kind!r} on a {self.drive}-wheel drive: expected 'open' "
                                f"(the {axle} axle is not driven)")
        if self.drive != "all" and self.centre_differential != "open":
            problems.append(f"centre_differential = {self.centre_differential!r} with drive = {self.drive!r}: "
                            "expected 'open' (a centre differential needs drive = 'all')")
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        return self


class Brakes(Section):
    """Brake torques, force distribution, ABS, electronic stability control (ESC) and traction control (TCS)."""

    max_torque_front: quantity("N*m", "Braking torque of the front axle (both wheels) at full pedal",
                               typical=(2000, 8000), gt=0)
    max_torque_rear: quantity("N*m", "Braking torque of the rear axle (both wheels) at full pedal, before the "
                              "proportioning valve", typical=(800, 5000), gt=0)
    distribution: choice("Braking-force distribution: 'fixed' (rear torque proportional to the pedal) or "
                         "'valve' (a proportioning valve reduces the rear torque above its knee point)",
                         ("fixed", "valve"), default="fixed")
    valve_knee: quantity("1", "Proportioning valve cut-in point, as a fraction of full pedal", default=0.5,
                         typical=(0.1, 0.8), gt=0, lt=1)
    valve_slope: quantity("1", "Slope of the rear pressure after the knee point (d p_rear / d p_front)",
                          default=0.3, typical=(0.1, 0.6), ge=0, le=1)
    abs_enabled: flag("Anti-lock braking on", default=True)
    abs_rear_select_low: flag("ABS select-low on the rear axle: both rear wheels get the pressure of the one "
                              "nearer to locking (stability on split friction); off: each wheel on its own",
                              default=True)
    abs_slip_release: quantity("1", "ABS slip threshold λ1: a wheel whose braking slip (its speed against the "
                               "wheel centre's) exceeds it is released; about the tire's peak slip",
                               default=0.15, typical=(0.08, 0.3), gt=0, lt=1, symbol="λ1")
    abs_slip_apply: quantity("1", "ABS slip λ2 below which a released wheel counts as recovered (its pressure "
                             "is built up again in stages even without a marked re-acceleration, on low "
                             "friction); a deceleration beyond -a in the stepped build releases only above it",
                             default=0.05, typical=(0.02, 0.1), gt=0, lt=1, symbol="λ2")
    abs_decel_threshold: quantity("m/s^2", "ABS wheel-deceleration threshold a (the signal -a): a wheel that "
                                  "decelerates this much more than the vehicle is held, released once its slip "
                                  "passes λ1, and released until its deceleration is back within it",
                                  default=16.0, typical=(8, 30), gt=0, symbol="-a")
    abs_accel_threshold: quantity("m/s^2", "ABS wheel-acceleration threshold +a: a recovering wheel's pressure is "
                                  "held while it accelerates this much more than the vehicle, and built up in "
                                  "stages once it does not", default=8.0, typical=(3, 20), gt=0, symbol="+a")
    abs_accel_high_threshold: quantity("m/s^2", "ABS high wheel-acceleration threshold +A: pressure is built up "
                                       "at the full rate while a recovering wheel (slip below λ1) accelerates "
                                       "this much more than the vehicle", default=40.0, typical=(20, 100), gt=0,
                                       symbol="+A")
    abs_hold_time: quantity("s", "ABS hold after a release: a wheel that has not re-accelerated past +a within "
                            "it is released by one more cycle while its slip is above λ2 (low friction); in "
                            "the stepped build a deceleration beyond -a counts only after it (the wheel's "
                            "ringing on its tire after a pressure change)", default=0.02, typical=(0.01, 0.05),
                            gt=0)
    abs_min_speed: quantity("m/s", "ABS is inactive below this vehicle speed", default=2.0, typical=(1, 5), ge=0)
    abs_cycle_time: quantity("s", "ABS control-loop period: the controller reads the wheel speeds and "
                             "accelerations and sets the valve modes once per cycle (production units "
                             "run every 5-10 ms)", default=0.005, typical=(0.002, 0.01), gt=0, le=0.05)
    abs_yaw_delay_time: quantity("s", "ABS yaw-moment build-up delay (GMA): after the first release of one front "
                                 "wheel, the other front wheel's pressure ratio may exceed it by at most the "
                                 "elapsed time over this time, so that on split friction the yaw moment of "
                                 "the brakes grows slowly enough for the driver to counter-steer; 0: off",
                                 default=1.5, typical=(0.5, 2.0), ge=0, le=5.0)
    # electronic stability control (vdlab.model.esc); off by default, so that files without it run as before
    esc_enabled: flag("Electronic stability control (yaw-rate control by braking single wheels, engine torque "
                      "reduction) on", default=False)
    esc_cycle_time: quantity("s", "ESC control-loop period: the controller reads the yaw rate, lateral "
                             "acceleration, steering-wheel angle and speed and sets its requests once per cycle "
                             "(production units: 10-20 ms)", default=0.01, typical=(0.005, 0.02), gt=0, le=0.05)
    esc_min_speed: quantity("m/s", "ESC is inactive below this vehicle speed", default=5.0, typical=(2, 8), ge=0)
    esc_reference_friction: quantity("1", "Friction coefficient μ of the reference's limit: the reference yaw "
                                     "rate is at most μ g / v, the yaw rate of a steady turn at the adhesion "
                                     "limit", default=0.9, typical=(0.7, 1.1), gt=0, le=2.0, symbol="μ")
    esc_understeer_gradient: quantity("rad/(m/s^2)", "Understeer gradient U of the reference single-track "
                                      "model, r = v δ / (L + U v²), at least 0 (an oversteering reference has no "
                                      "steady state above its critical speed); not given: the vehicle's own, from "
                                      "its linear single-track model (vdlab.analysis.lateral), 0 for a car that "
                                      "oversteers", optional=True, default=None, typical=(0.0, 0.006), ge=0,
                                      limits=(0.0, 0.05), symbol="U")
    esc_reference_time: quantity("s", "Time constant of the first-order lag on the reference yaw rate: the "
                                 "car's own yaw response time, so that a normal transient is not read as "
                                 "understeer", default=0.12, typical=(0.05, 0.3), ge=0, le=1.0)
    esc_yaw_dead_band: quantity("rad/s", "Yaw-rate error the ESC tolerates at standstill (dead band at v = 0)",
                                default=0.035, typical=(0.015, 0.07), ge=0, le=0.5)
    esc_dead_band_speed_gain: quantity("rad/m", "Growth of the yaw-rate dead band with speed: dead band = "
                                       "esc_yaw_dead_band + this × v", default=0.001, typical=(0.0, 0.003), ge=0,
                                       le=0.02)
    esc_yaw_gain: quantity("1/s", "Proportional gain of the yaw-moment law per yaw inertia: M = Iz (k_p e + k_d "
                           "de/dt) on the yaw-rate error e beyond the dead band", default=15.0,
                           typical=(5.0, 40.0), gt=0, le=200.0, symbol="k_p")
    esc_yaw_derivative_gain: quantity("1", "Derivative gain of the yaw-moment law per yaw inertia, k_d",
                                      default=0.3, typical=(0.0, 1.0), ge=0, le=10.0, symbol="k_d")
    esc_sideslip_threshold: quantity("rad", "Sideslip estimate beyond which the ESC adds a stabilising yaw "
                                     "moment whatever the yaw-rate error", default=0.07, typical=(0.04, 0.12),
                                     gt=0, le=0.5, symbol="β_max")
    esc_sideslip_gain: quantity("1/s^2", "Gain of the sideslip term per yaw inertia: M = Iz k_β (|β| - β_max)",
                                default=30.0, typical=(0.0, 100.0), ge=0, le=1000.0, symbol="k_β")
    esc_actuator_time: quantity("s", "Time constant of the first-order lag of the ESC's wheel-pressure build "
                                "and release (hydraulic unit with return pump)", default=0.08,
                                typical=(0.03, 0.2), gt=0, le=1.0)
    esc_max_pressure: quantity("1", "Largest brake pressure the ESC builds at one wheel, as a fraction of the "
                               "full-pedal pressure", default=0.8, typical=(0.3, 1.0), gt=0, le=1.0)
    esc_full_reduction_error: quantity("rad/s", "Yaw-rate error beyond the dead band at which the engine torque "
                                       "is cut completely (the throttle is scaled down in proportion below it)",
                                       default=0.15, typical=(0.05, 0.5), gt=0, le=5.0)
    # traction control (vdlab.model.traction); off by default, so that files without it run as before
    tcs_enabled: flag("Traction control (drive-slip control: engine torque reduction, brake on a single spinning "
                      "driven wheel) on", default=False)
    tcs_cycle_time: quantity("s", "Traction-control loop period: the controller reads the wheel speeds and sets "
                             "its requests once per cycle (production units: 10-20 ms)", default=0.01,
                             typical=(0.005, 0.02), gt=0, le=0.05)
    tcs_slip_target: quantity("1", "Drive slip the traction control holds the driven wheels at, about the "
                              "tire's peak slip", default=0.10, typical=(0.05, 0.2), gt=0, lt=1, symbol="λ*")
    tcs_slip_band: quantity("1", "Slip above the target at which the traction control starts (its band: "
                            "target ± band); also the slip difference of an axle's wheels that starts its brake "
                            "intervention", default=0.05, typical=(0.02, 0.1), gt=0, lt=1, symbol="Δλ")
    tcs_min_speed: quantity("m/s", "Speed below which the drive slip is referred to this speed, (ω R - v) / "
                            "max(|v|, this): a launch from rest is controlled on its slip speed",
                            default=3.0, typical=(1.0, 5.0), gt=0, le=20.0)
    tcs_engine_gain: quantity("1/s", "Integral gain of the engine torque reduction: its rate per unit slip above "
                              "the target", default=10.0, typical=(3.0, 30.0), gt=0, le=500.0, symbol="K_i")
    tcs_engine_proportional_gain: quantity("1", "Proportional gain of the engine torque reduction per unit slip "
                                           "above the target", default=2.0, typical=(0.0, 4.0), ge=0, le=50.0,
                                           symbol="K_p")
    tcs_brake_gain: quantity("1/s", "Integral gain of the brake intervention: the rate of the spinning wheel's "
                             "pressure (fraction of full pedal) per unit slip above the target", default=10.0,
                             typical=(2.0, 40.0), gt=0, le=500.0, symbol="K_b")
    tcs_max_pressure: quantity("1", "Largest brake pressure the traction control builds at one wheel, as a "
                               "fraction of the full-pedal pressure", default=0.6, typical=(0.3, 1.0), gt=0,
                               le=1.0)
    tcs_actuator_time: quantity("s", "Time constant of the first-order lag of the traction control's requests "
                                "(engine management and hydraulic unit)", default=0.04, typical=(0.02, 0.15),
                                gt=0, le=1.0)

    @model_validator(mode="after")
    def _consistent(self):
        if self.abs_slip_apply >= self.abs_slip_release:
            raise ValueError(f"abs_slip_apply ({self.abs_slip_apply}) must be below abs_slip_release "
                             f"({self.abs_slip_release})")
        if self.abs_accel_threshold >= self.abs_accel_high_threshold:
            raise ValueError(f"abs_accel_threshold ({self.abs_accel_threshold} m/s²) must be below "
                             f"abs_accel_high_threshold ({self.abs_accel_high_threshold} m/s²)")
        return self


class Resistances(Section):
    """Aerodynamic and rolling resistance."""

    air_density: quantity("kg/m^3", "Air density, ρ (1.225 kg/m³: ISO standard atmosphere at sea level)",
                          default=1.225, typical=(1.0, 1.3), gt=0, symbol="ρ")
    frontal_area: quantity("m^2", "Frontal area, Af", typical=(1.8, 3.5), gt=0, symbol="Af")
    drag_coefficient: quantity("1", "Aerodynamic drag coefficient, Cx", typical=(0.24, 0.45), gt=0,
                               symbol="Cx")
    lift_coefficient_front: quantity("1", "Aerodynamic lift coefficient at the front axle, positive upwards "
                                     "(0: no lift data)", default=0.0, typical=(-0.3, 0.3),
                                     limits=(-3.0, 3.0))  # a racing car's downforce stays within -3
    lift_coefficient_rear: quantity("1", "Aerodynamic lift coefficient at the rear axle, positive upwards",
                                    default=0.0, typical=(-0.3, 0.3), limits=(-3.0, 3.0))
    side_force_slope: quantity("1/rad", "Aerodynamic side-force slope dC_S/dβ per radian of aerodynamic yaw "
                               "angle, reference area Af; the force pushes the car away from the wind (passenger "
                               "cars 2-3 /rad, Hucho; 0: no side-force data)", default=0.0, typical=(2.0, 3.0),
                               limits=(-10.0, 10.0))
    yaw_moment_slope: quantity("1/rad", "Aerodynamic yaw-moment slope dC_N/dβ about the wheelbase mid-point, "
                               "reference Af and the wheelbase; positive turns the nose away from the wind "
                               "(centre of pressure ahead of the mid-point; passenger cars 0.5-0.8 /rad, Hucho)",
                               default=0.0, typical=(0.5, 0.8), limits=(-5.0, 5.0))
    roll_moment_slope: quantity("1/rad", "Aerodynamic roll-moment slope dC_L/dβ about the wheelbase mid-point on "
                                "the ground, reference Af and the wheelbase; positive leans the car away from "
                                "the wind", default=0.0, typical=(0.2, 1.0), limits=(-5.0, 5.0))
    aero_yaw_angles: curve("rad", "Aerodynamic yaw angles β of measured coefficient tables, strictly increasing "
                           "(optional; with the three coefficient tables they replace the slopes, held beyond "
                           "their ends)", optional=True, default=None, min_length=2, limits=(-math.pi, math.pi))
    side_force_coefficients: curve("1", "Side-force coefficient C_S at each aero_yaw_angles angle (away from "
                                   "the wind positive, as the slope)", optional=True, default=None, min_length=2,
                                   limits=(-10.0, 10.0))
    yaw_moment_coefficients: curve("1", "Yaw-moment coefficient C_N at each aero_yaw_angles angle (about the "
                                   "wheelbase mid-point, as the slope)", optional=True, default=None,
                                   min_length=2, limits=(-5.0, 5.0))
    roll_moment_coefficients: curve("1", "Roll-moment coefficient C_L at each aero_yaw_angles angle (about the "
                                    "wheelbase mid-point on the ground, as the slope)", optional=True,
                                    default=None, min_length=2, limits=(-5.0, 5.0))
    drag_coefficients: curve("1", "Drag coefficient C_x at each aero_yaw_angles angle, on the relative air speed "
                             "(optional; without it the drag acts on the longitudinal relative speed); at "
                             "β = 0 it must equal drag_coefficient", optional=True, default=None, min_length=2,
                             limits=(-2.0, 3.0))
    rolling_resistance_f0: quantity("1", "Rolling-resistance coefficient at zero speed, f0 (f = f0 + fv v²)",
                                    typical=(0.007, 0.015), ge=0, symbol="f0")
    rolling_resistance_fv: quantity("s^2/m^2", "Speed term of the rolling-resistance coefficient, fv",
                                    typical=(0.0, 1e-5), ge=0, symbol="fv")

    @model_validator(mode="after")
    def _aero_tables(self):
        beta = self.aero_yaw_angles
        tables = {"side_force_coefficients": self.side_force_coefficients,
                  "yaw_moment_coefficients": self.yaw_moment_coefficients,
                  "roll_moment_coefficients": self.roll_moment_coefficients,
                  "drag_coefficients": self.drag_coefficients}
        if beta is None:
            given = [k for k, v in tables.items() if v is not None]
            if given:
                raise ValueError(f"{given[0]} needs aero_yaw_angles (the angles of its values)")
            return self
        if np.any(np.diff(beta) <= 0):
            raise ValueError(f"aero_yaw_angles must be strictly increasing, got {list(beta)}")
        for key, values in tables.items():
            if values is None:
                if key != "drag_coefficients":
                    raise ValueError(f"{key} is missing: aero_yaw_angles needs the side-force, yaw- and "
                                     "roll-moment tables")
            elif len(values) != len(beta):
                raise ValueError(f"{key} has {len(values)} values but aero_yaw_angles has {len(beta)}")
        cx = self.drag_coefficients
        if cx is not None:
            if not beta[0] <= 0.0 <= beta[-1]:
                raise ValueError("drag_coefficients needs aero_yaw_angles that include 0")
            cx0 = float(np.interp(0.0, beta, cx))
            if abs(cx0 - self.drag_coefficient) > 1e-3:
                raise ValueError(f"drag_coefficients gives C_x = {cx0:g} at β = 0 but drag_coefficient is "
                                 f"{self.drag_coefficient:g}: they must agree (within 0.001)")
        return self


class ElectricDrive(Section):
    """Electric motor(s), single-speed reduction, battery and regenerative braking (instead of an engine and
    a gearbox; :mod:`vdlab.model.electric`)."""

    layout: choice("Driven axles: 'front' or 'rear' (one motor), 'dual' (one motor per axle)",
                   ("front", "rear", "dual"))
    peak_power: quantity("W", "Peak (rated) mechanical power of the drive, all motors together, P_max: the "
                         "constant-power part of the envelope", typical=(40e3, 400e3), gt=0, symbol="P_max")
    peak_torque: quantity("N*m", "Peak torque at the motor shaft, all motors together, T_max: the constant-torque "
                          "part of the envelope up to the base speed P_max / T_max", typical=(150, 700), gt=0,
                          symbol="T_max")
    max_speed: quantity("rad/s", "Largest motor speed (the torque fades to zero over the last 2 %)",
                        typical=(900, 2100), gt=0)
    front_power_share: quantity("1", "Share of the power and torque of the front motor (layout 'dual')",
                                default=0.5, gt=0, lt=1)
    reduction_ratio: quantity("1", "Single-speed reduction ratio, motor speed / wheel speed, i", typical=(7, 12),
                              gt=1, symbol="i")
    reduction_efficiency: quantity("1", "Efficiency of the reduction gear and differential", default=0.97,
                                   typical=(0.94, 0.99), gt=0, le=1)
    rotor_inertia: quantity("kg*m^2", "Spin inertia of one rotor (the reduction's input side)", default=0.04,
                            typical=(0.01, 0.15), ge=0)
    efficiency_model: choice("Motor losses: 'constant' (one efficiency) or 'losses' (copper k_c T², iron "
                             "k_i ω, windage k_w ω³; Larminie & Lowry, Electric Vehicle Technology Explained, "
                             "ch. 7)", ("constant", "losses"), default="constant")
    motor_efficiency: quantity("1", "Constant efficiency of motor and inverter, motoring and generating",
                               default=0.92, typical=(0.85, 0.97), gt=0, le=1)
    copper_loss_coefficient: quantity("W/(N*m)^2", "Copper loss per torque squared, k_c (losses model, all "
                                      "motors together)", default=0.0, typical=(0.02, 0.3), ge=0, symbol="k_c")
    iron_loss_coefficient: quantity("W/(rad/s)", "Iron loss per motor speed, k_i (losses model)", default=0.0,
                                    typical=(0.1, 2.0), ge=0, symbol="k_i")
    windage_loss_coefficient: quantity("W/(rad/s)^3", "Friction and windage loss per motor speed cubed, k_w "
                                       "(losses model)", default=0.0, typical=(1e-7, 3e-6), ge=0, symbol="k_w")
    battery_energy: quantity("J", "Usable energy content of the battery, E (e.g. '52 kWh')",
                             typical=(60e6, 400e6), gt=0, symbol="E")
    initial_state_of_charge: quantity("1", "State of charge at the start of a run, SOC0", default=0.9, ge=0,
                                      le=1, symbol="SOC0")
    open_circuit_voltage_empty: quantity("V", "Open-circuit voltage at SOC = 0", typical=(250, 750), gt=0)
    open_circuit_voltage_full: quantity("V", "Open-circuit voltage at SOC = 1 (linear in between)",
                                        typical=(300, 850), gt=0)
    internal_resistance: quantity("ohm", "Internal resistance of the battery pack, R_i", typical=(0.03, 0.3),
                                  ge=0, symbol="R_i")
    max_discharge_power: quantity("W", "Largest power the battery delivers at its terminals",
                                  typical=(50e3, 450e3), gt=0)
    max_charge_power: quantity("W", "Largest power the battery accepts at its terminals (limits regeneration)",
                               typical=(20e3, 250e3), ge=0)
    regen_fade_speed: quantity("m/s", "Vehicle speed below which the regenerative torque fades linearly to zero "
                               "(the friction brakes take over)", default=2.0, typical=(1.0, 5.0), gt=0)
    regen_max_state_of_charge: quantity("1", "State of charge above which the battery takes no regeneration",
                                        default=0.95, gt=0, le=1)

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        base = self.peak_power / self.peak_torque
        if base >= self.max_speed:
            problems.append(f"peak_power / peak_torque = {base:.1f} rad/s (the base speed) is not below "
                            f"max_speed = {self.max_speed:.1f} rad/s")
        if self.open_circuit_voltage_full < self.open_circuit_voltage_empty:
            problems.append(f"open_circuit_voltage_full = {self.open_circuit_voltage_full} V is below "
                            f"open_circuit_voltage_empty = {self.open_circuit_voltage_empty} V")
        # the most a source V with internal resistance R delivers is V²/(4R) (matched load)
        if self.internal_resistance > 0:
            p_max = self.open_circuit_voltage_empty ** 2 / (4 * self.internal_resistance)
            if self.max_discharge_power >= p_max:
                problems.append(f"max_discharge_power = {self.max_discharge_power:.0f} W is not below V²/(4 R_i) "
                                f"= {p_max:.0f} W, the most the empty battery can deliver")
        if self.efficiency_model == "losses" and self.copper_loss_coefficient <= 0:
            problems.append("efficiency_model = 'losses' needs copper_loss_coefficient > 0")
        if problems:
            raise ValueError("\n".join(problems))  # one problem a line
        return self


class VehicleData(Section):
    """Every parameter of one vehicle, validated and in SI."""

    info: Info
    general: General
    suspension: Suspension
    tire: Tire
    steering: Steering
    engine: Engine | None = None
    transmission: Transmission | None = None
    brakes: Brakes
    resistances: Resistances
    electric_drive: ElectricDrive | None = None

    @model_validator(mode="after")
    def _one_drive(self):
        # a vehicle is driven either by an engine through a gearbox or by the electric drive
        if self.electric_drive is not None:
            given = [name for name in ("engine", "transmission") if getattr(self, name) is not None]
            if given:
                raise ValueError(f"{' and '.join(given)} given with electric_drive: a vehicle has either "
                                 "[engine] and [transmission] or [electric_drive]")
        else:
            missing = [name for name in ("engine", "transmission") if getattr(self, name) is None]
            if missing:
                raise ValueError(f"{' and '.join(missing)} missing: a vehicle needs [engine] and [transmission], "
                                 "or [electric_drive] instead")
        return self


GROUPS = ("info", "general", "suspension", "tire", "steering", "engine", "transmission", "brakes",
          "resistances")
OPTIONAL_GROUPS = ("electric_drive",)  # sections a vehicle file gives only when it has them


@dataclass(frozen=True)
class ParameterInfo:
    """What the declaration of one parameter says (for forms, help, docs)."""

    path: str
    unit: str | None
    description: str
    typical: tuple[float, float] | None
    default: Any
    required: bool
    symbol: str | None
    options: tuple[str, ...] | None
    is_curve: bool
    limits: tuple[float | None, float | None] | None = None  # smallest and largest accepted value (SI)


def iter_parameters(model: type[BaseModel] = VehicleData, prefix: str = "") -> Iterator[ParameterInfo]:
    """Every declared parameter, depth first, with its dotted path.

    Per-wheel override sections are skipped: they repeat the axle sections.
    """
    for name, info in model.model_fields.items():
        path = f"{prefix}{name}"
        sub = _section_type(info.annotation)
        if sub is not None:
            if name in WHEELS:
                continue
            yield from iter_parameters(sub, path + ".")
            continue
        extra = info.json_schema_extra or {}
        default = None if info.is_required() else info.default
        typical = extra.get("typical")
        options = extra.get("options")
        yield ParameterInfo(path=path, unit=extra.get("unit"), description=info.description or "",
                            typical=tuple(typical) if typical else None, default=default,
                            required=info.is_required(), symbol=extra.get("symbol"),
                            options=tuple(options) if options else None, is_curve=bool(extra.get("curve")),
                            limits=tuple(extra["limits"]) if extra.get("limits") else None)


def _section_type(annotation) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        if isinstance(arg, type) and issubclass(arg, BaseModel):
            return arg
    return None


def parameter(path: str) -> ParameterInfo:
    """The declaration of the parameter at ``path`` (per-wheel paths map to their axle)."""
    parts = path.split(".")
    if len(parts) == 3 and parts[0] in ("suspension", "tire") and parts[1] in WHEELS:
        parts[1] = "front" if parts[1][0] == "f" else "rear"
    key = ".".join(parts)
    for p in iter_parameters():
        if p.path == key:
            return p
    raise KeyError(path)
