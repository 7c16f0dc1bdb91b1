"""The theory quantities an assignment's answers may name: one declaration each.

Every quantity is a number (in SI, with its unit) or a choice (a word such as
``"front"``) that a calculator of :mod:`vdlab.analysis` gives for a vehicle,
optionally with arguments (a speed, a friction coefficient...). An answer
expression names it as ``theory.NAME`` or calls it, ``theory.NAME(speed="120
km/h")``; the assignment reader checks the name, the argument names and their
units, and the sheets and the manual list this table (``vdlab assignment
quantities``). The source of each is the calculator it calls, whose docstring
names the textbook formula.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["Arg", "TheoryQuantity", "THEORY", "CHOICE", "TEXT", "theory_quantity"]

CHOICE = "choice"  # the unit of a quantity that is a word, not a number
TEXT = "text"  # the unit of an argument that is a word


@dataclass(frozen=True)
class Arg:
    """An argument of a theory quantity: its name, its SI unit (or ``TEXT``) and its default (None: required)."""

    name: str
    unit: str
    default: Any = None
    doc: str = ""


@dataclass(frozen=True)
class TheoryQuantity:
    """A quantity of theory: ``fn(vehicle, **args_in_si)`` -> float (in ``unit``) or str (``unit == CHOICE``)."""

    name: str
    unit: str
    doc: str
    fn: Callable
    args: tuple[Arg, ...] = ()
    unit_of_course: str = ""  # which course unit it belongs to (for the listing)

    def signature(self) -> str:
        if not self.args:
            return f"theory.{self.name}"
        parts = [a.name if a.default is None else f"{a.name}={a.default!r}" for a in self.args]
        return f"theory.{self.name}({', '.join(parts)})"


SPEED = Arg("speed", "m/s", None, "vehicle speed")
FRICTION = Arg("friction", "1", 1.0, "tire-road friction coefficient μ")
GRADE = Arg("grade", "1", 0.0, "road grade (rise over run)")
AXLE = Arg("axle", TEXT, "front", "'front' or 'rear'")


def _calc(module: str):
    """A calculator module of :mod:`vdlab.analysis`, imported when an answer first needs it."""
    import importlib

    return importlib.import_module(f"vdlab.analysis.{module}")


def _perf():
    return _calc("performance")


def _brakes(vehicle):
    from vdlab.analysis import braking
    return braking, braking.BrakingGeometry.from_vehicle(vehicle), braking.installed_brakes(vehicle)


def _bicycle(vehicle):
    from vdlab.analysis import lateral
    return lateral, lateral.bicycle_model(vehicle)


def _grade_limit(vehicle, friction):
    limits = _perf().max_gradient(vehicle, friction=friction)
    return max(limits, key=lambda g: g.grade)


def _quarter(vehicle, axle):
    from vdlab.analysis import vertical
    from vdlab.analysis import check_choice
    return vertical, vertical.quarter_car(vehicle, check_choice("axle", axle, ("front", "rear")))


def _lock(vehicle, friction):
    braking, geometry, brakes = _brakes(vehicle)
    return braking.lock_order(geometry, brakes, friction)


def _stopping(vehicle, speed, friction, reaction_time):
    from vdlab.analysis import braking
    return braking.stopping_distance_on(vehicle, speed, friction, reaction_time=reaction_time).total


def _road_load_power(vehicle, speed, grade):
    return float(_perf().driving_resistance(vehicle, speed, grade)) * speed


def _comfort(vehicle, speed, road_class, axle):
    vertical, qc = _quarter(vehicle, axle)
    return vertical.ride_comfort(qc, speed, road_class=road_class).weighted_rms_acceleration


def _coast_time(vehicle, speed_high, speed_low):
    """t = ∫ m_eq dv / R(v) from the lower to the upper speed, clutch open (m_eq with the wheels' inertia);
    64-point Gauss-Legendre quadrature (the integrand is smooth: exact to far below the tolerances)."""
    import numpy as np

    from vdlab.analysis import check_positive
    from vdlab.errors import InputError, Problem

    hi, lo = check_positive("speed_high", speed_high), check_positive("speed_low", speed_low)
    if not lo < hi:
        raise InputError([Problem("speed_low", f"got {lo:g} m/s, expected below speed_high ({hi:g} m/s)", lo)])
    perf = _perf()
    mass = perf.rotating_mass_factor(vehicle, None) * vehicle.data.general.mass
    nodes, weights = np.polynomial.legendre.leggauss(64)
    speeds = 0.5 * (hi - lo) * nodes + 0.5 * (hi + lo)
    return float(0.5 * (hi - lo) * np.sum(weights * mass / np.asarray(perf.driving_resistance(vehicle, speeds))))


def _steer_kind(vehicle):
    lateral, model = _bicycle(vehicle)
    gradient = lateral.understeer_gradient(model)
    return "understeer" if gradient > 0 else "oversteer" if gradient < 0 else "neutral"


_DECLARED = [
    # -- longitudinal performance --------------------------------------------------------------------
    TheoryQuantity("max_speed", "m/s", "top speed on the level (performance diagram: tractive force = resistance, "
                   "or the rev limit)", lambda v: _perf().max_speed(v).speed, unit_of_course="performance"),
    TheoryQuantity("max_speed_gear", "1", "the gear of the top speed", lambda v: float(_perf().max_speed(v).gear),
                   unit_of_course="performance"),
    TheoryQuantity("max_speed_limited_by", CHOICE, "what limits the top speed: 'resistance' or 'engine speed'",
                   lambda v: _perf().max_speed(v).limited_by, unit_of_course="performance"),
    TheoryQuantity("gradeability", "1", "steepest grade the car climbs in its best gear (the lower of the engine "
                   "and the adhesion limit)", lambda v, friction: _grade_limit(v, friction).grade, (FRICTION,),
                   unit_of_course="performance"),
    TheoryQuantity("gradeability_limited_by", CHOICE, "what limits the gradeability: 'engine' or 'adhesion'",
                   lambda v, friction: _grade_limit(v, friction).limited_by, (FRICTION,),
                   unit_of_course="performance"),
    TheoryQuantity("acceleration_time", "s", "time from rest to a speed at full throttle on the level (best gear "
                   "at each speed, rotating masses included)",
                   lambda v, speed: _perf().acceleration_run(v, target_speed=speed).time_to_target,
                   (Arg("speed", "m/s", 100 / 3.6, "target speed"),), unit_of_course="performance"),
    TheoryQuantity("acceleration_distance", "m", "distance from rest to a speed at full throttle on the level",
                   lambda v, speed: _perf().acceleration_run(v, target_speed=speed).distance_to_target,
                   (Arg("speed", "m/s", 100 / 3.6, "target speed"),), unit_of_course="performance"),
    TheoryQuantity("driving_resistance", "N", "rolling, aerodynamic and grade resistance at a speed",
                   lambda v, speed, grade: float(_perf().driving_resistance(v, speed, grade)), (SPEED, GRADE),
                   unit_of_course="performance"),
    TheoryQuantity("road_load_power", "W", "power the driven wheels must give at a steady speed (resistance × "
                   "speed)", _road_load_power, (SPEED, GRADE), unit_of_course="performance"),
    TheoryQuantity("adhesion_limit", "N", "largest tractive force the driven axle's adhesion allows",
                   lambda v, friction: _perf().adhesion_limit(v, friction), (FRICTION,),
                   unit_of_course="performance"),
    TheoryQuantity("max_power", "W", "the engine's maximum power", lambda v: _perf().engine_curves(v).max_power,
                   unit_of_course="performance"),
    TheoryQuantity("max_torque", "N*m", "the engine's maximum torque",
                   lambda v: _perf().engine_curves(v).max_torque, unit_of_course="performance"),
    TheoryQuantity("rotating_mass_factor", "1", "equivalent-mass factor δ of a gear (wheels, driveline, engine)",
                   lambda v, gear: _perf().rotating_mass_factor(v, int(round(gear))),
                   (Arg("gear", "1", 1, "gear number"),), unit_of_course="performance"),
    TheoryQuantity("coast_down_time", "s", "time to coast from one speed to a lower one with the clutch open: "
                   "∫ m_eq dv / R(v) (the wheels' inertia in m_eq)", _coast_time,
                   (Arg("speed_high", "m/s", None, "upper speed"), Arg("speed_low", "m/s", None, "lower speed")),
                   unit_of_course="performance"),
    # -- resistance and aerodynamics -------------------------------------------------------------------
    TheoryQuantity("drag_force", "N", "aerodynamic drag ½ ρ Cx A v²", lambda v, speed: float(
        _calc("aero").drag_force(v, speed)), (SPEED,),
        unit_of_course="aerodynamics"),
    TheoryQuantity("drag_power", "W", "power to overcome the drag at a speed", lambda v, speed: float(
        _calc("aero").drag_power(v, speed)), (SPEED,),
        unit_of_course="aerodynamics"),
    TheoryQuantity("rolling_resistance", "N", "rolling resistance m g (f0 + fv v²) cos θ", lambda v, speed, grade: float(
        _calc("resistance").rolling_resistance_force(v, speed, grade)),
        (SPEED, GRADE), unit_of_course="aerodynamics"),
    # -- braking -------------------------------------------------------------------------------------
    TheoryQuantity("first_locking_axle", CHOICE, "the axle that locks first with the installed brakes: 'front' "
                   "or 'rear'", lambda v, friction: _lock(v, friction).first.axle, (FRICTION,),
                   unit_of_course="braking"),
    TheoryQuantity("lock_deceleration", "m/s^2", "deceleration at which the first axle locks",
                   lambda v, friction: _lock(v, friction).first.deceleration * 9.81, (FRICTION,),
                   unit_of_course="braking"),
    TheoryQuantity("braking_efficiency", "1", "deceleration at the first lock over μ g",
                   lambda v, friction: _lock(v, friction).efficiency, (FRICTION,), unit_of_course="braking"),
    TheoryQuantity("ideal_front_share", "1", "front share of the ideal braking force at a deceleration",
                   lambda v, deceleration: float(_brakes(v)[0].ideal_front_share(_brakes(v)[1], deceleration / 9.81)),
                   (Arg("deceleration", "m/s^2", None, "deceleration"),), unit_of_course="braking"),
    TheoryQuantity("stopping_distance", "m", "reaction, build-up and full braking at the first axle's lock (no "
                   "ABS)", _stopping, (SPEED, FRICTION, Arg("reaction_time", "s", 1.0, "driver's reaction time")),
                   unit_of_course="braking"),
    # -- lateral -------------------------------------------------------------------------------------
    TheoryQuantity("static_stability_factor", "1", "half track over CG height, t / (2 h)",
                   lambda v: _calc("lateral").static_stability_factor(v),
                   unit_of_course="lateral"),
    TheoryQuantity("skid_speed", "m/s", "speed at which a curve's friction is used up, flat or banked",
                   lambda v, radius, friction, bank_angle: _calc("lateral")
                   .curve_limits(v, radius, friction, bank_angle).skid_speed,
                   (Arg("radius", "m", None, "curve radius"), FRICTION, Arg("bank_angle", "rad", 0.0, "bank angle")),
                   unit_of_course="lateral"),
    TheoryQuantity("rollover_speed", "m/s", "speed at which a rigid car tips in a curve, flat or banked",
                   lambda v, radius, friction, bank_angle: _calc("lateral")
                   .curve_limits(v, radius, friction, bank_angle).rollover_speed,
                   (Arg("radius", "m", None, "curve radius"), FRICTION, Arg("bank_angle", "rad", 0.0, "bank angle")),
                   unit_of_course="lateral"),
    TheoryQuantity("understeer_gradient", "rad/(m/s^2)", "understeer gradient of the linear single-track model "
                   "(the calculator's default terms)", lambda v: (lambda lat, m: lat.understeer_gradient(m))(
                       *_bicycle(v)), unit_of_course="lateral"),
    TheoryQuantity("steering_tendency", CHOICE, "'understeer', 'oversteer' or 'neutral' (sign of the gradient)",
                   _steer_kind, unit_of_course="lateral"),
    TheoryQuantity("characteristic_speed", "m/s", "characteristic (understeer) or critical (oversteer) speed "
                   "√(L/|U|)", lambda v: (lambda lat, m: lat.characteristic_speed(m).speed)(*_bicycle(v)),
                   unit_of_course="lateral"),
    TheoryQuantity("cornering_stiffness", "N/rad", "cornering stiffness of an axle at its static load",
                   lambda v, axle: getattr(_calc("lateral")
                                           .cornering_stiffness(v), axle), (AXLE,), unit_of_course="lateral"),
    TheoryQuantity("roll_gradient", "rad/(m/s^2)", "body roll per lateral acceleration (springs, bars and tires)",
                   lambda v: _calc("roll").roll_gradient(v),
                   unit_of_course="lateral"),
    # -- vertical ------------------------------------------------------------------------------------
    TheoryQuantity("body_frequency", "Hz", "quarter-car body (sprung) natural frequency of an axle",
                   lambda v, axle: (lambda vert, qc: vert.quarter_car_modes(qc).body_frequency)(*_quarter(v, axle)),
                   (AXLE,), unit_of_course="vertical"),
    TheoryQuantity("wheel_hop_frequency", "Hz", "quarter-car wheel-hop natural frequency of an axle",
                   lambda v, axle: (lambda vert, qc: vert.quarter_car_modes(qc).wheel_hop_frequency)(
                       *_quarter(v, axle)), (AXLE,), unit_of_course="vertical"),
    TheoryQuantity("body_damping_ratio", "1", "modal damping ratio of the quarter car's body mode",
                   lambda v, axle: (lambda vert, qc: vert.quarter_car_modes(qc).body_damping_ratio)(
                       *_quarter(v, axle)), (AXLE,), unit_of_course="vertical"),
    TheoryQuantity("weighted_rms_acceleration", "m/s^2", "ISO 2631-1 weighted RMS body acceleration of the "
                   "quarter car on an ISO 8608 road", _comfort,
                   (SPEED, Arg("road_class", TEXT, "C", "ISO 8608 class A to H"), AXLE), unit_of_course="vertical"),
]

THEORY: dict[str, TheoryQuantity] = {q.name: q for q in _DECLARED}


def theory_quantity(name: str) -> TheoryQuantity:
    """The declared quantity ``name``, or an InputError with the closest names."""
    from vdlab.errors import InputError, Problem, did_you_mean

    if name not in THEORY:
        raise InputError([Problem("theory", f"unknown theory quantity {name!r}{did_you_mean(name, THEORY)}; "
                                  "`vdlab assignment quantities` lists them", name)])
    return THEORY[name]


def evaluate(quantity: TheoryQuantity, vehicle, args: dict) -> float | str:
    """The quantity's value for ``vehicle`` with SI ``args`` (defaults filled); a number is finite."""
    from vdlab.errors import InputError, Problem

    full = {a.name: args.get(a.name, a.default) for a in quantity.args}
    value = quantity.fn(vehicle, **full)
    if quantity.unit == CHOICE:
        return str(value)
    value = float(value)
    if not math.isfinite(value):
        raise InputError([Problem(f"theory.{quantity.name}", f"is not finite for this vehicle ({value})", value)])
    return value
