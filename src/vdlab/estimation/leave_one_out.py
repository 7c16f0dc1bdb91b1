"""Leave-one-out check of the estimation: each library car's brochure subset, estimated, against the full car.

For every library car, :func:`brochure` keeps only what a brochure gives (masses, dimensions, tire size,
engine points, gears, drag), :func:`vdlab.estimate` completes it, and :func:`key_outputs` compares the
two vehicles through the theory calculators of :mod:`vdlab.analysis` (static axle loads, roll gradient,
understeer gradient, power-limited top speed, stopping distance from 100 km/h on μ = 1 without ABS).

The goal is :data:`GOAL` (10 %) on each output, with a floor of :data:`UNDERSTEER_FLOOR` on the
understeer gradient (:func:`within`). Where a car misses it for a reason no brochure can fix, the miss is
listed in :data:`MISSES` with that reason and the sign of the error the reason predicts. The test
(tests/estimation/test_leave_one_out.py) holds every other pair to the goal and each listed miss to its
direction; the manual's Validation page shows :func:`rows` (directive ``<!-- vdlab:leave_one_out -->``).
``python -m vdlab.estimation.leave_one_out`` prints the table as text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vdlab.analysis import braking, performance, roll, understeer
from vdlab.estimation.build import estimate
from vdlab.params import list_vehicles, load_vehicle
from vdlab.errors import InputError, Problem

__all__ = ["OUTPUTS", "UNITS", "GOAL", "UNDERSTEER_FLOOR", "Miss", "MISSES", "Row", "brochure", "key_outputs",
           "comparison", "within", "rows", "table"]

BODY = {"city car": "city_car", "compact hatchback": "hatchback", "light van": "van", "mid-size sedan": "sedan",
        "sports car": "roadster", "SUV": "suv"}
# The tire size each car's file names in its sources, with the load index of that size on that car
# (a light van's 195/65 R15 is a reinforced 95 tire; the SUV's 255/55 R20 an XL 110).
TIRES = {"city_car": "165/70 R14 81T", "compact_hatchback": "205/55 R16 91V", "light_van": "195/65 R15 95T",
         "midsize_sedan": "205/65 R16 95H", "sports_car": "205/45 R17 88W", "suv": "255/55 R20 110W"}
OUTPUTS = ("front axle load", "rear axle load", "roll gradient", "understeer gradient", "top speed",
           "stopping distance")
UNITS = {"front axle load": "N", "rear axle load": "N", "roll gradient": "deg/g", "understeer gradient": "deg/g",
         "top speed": "km/h", "stopping distance": "m"}

GOAL = 0.10  # relative error aimed at on every output
# The understeer gradient is the difference of the two axles' cornering compliances (each about 3-4 deg/g in
# a passenger car), so near-neutral cars (0.1 deg/g) cannot be held to 10 % of it: 0.25 deg/g, about 7 % of
# one axle's compliance (inside the ±20 % the estimated tire states), is the floor of the goal.
UNDERSTEER_FLOOR = 0.25  # deg/g


@dataclass(frozen=True)
class Miss:
    """A known miss of the goal: why no brochure can fix it, and the sign of (estimated − full) it predicts."""

    reason: str
    direction: int


MISSES = {
    # The light van's file is laden (400 kg payload 0.2 m ahead of the rear axle, 49 % front), a brochure's
    # kerb state is 60 % front: the layout's front share cannot know the payload. Its front load comes out
    # high, and so the understeer.
    ("light_van", "front axle load"): Miss("laden file", +1),
    ("light_van", "rear axle load"): Miss("laden file", -1),
    ("light_van", "understeer gradient"): Miss("laden file", +1),
    # The city car's file rolls 6.2 deg/g, softer than the class's 5.5 deg/g (no brochure gives roll data);
    # and its Dugoff tires carry per-axle cornering stiffnesses chosen for a near-neutral car, where the
    # estimate's load-scaled Pacejka tire gives the usual understeer of a 61 %-front car.
    ("city_car", "roll gradient"): Miss("softer than its class", -1),
    ("city_car", "understeer gradient"): Miss("file's own tire stiffnesses", +1),
}


@dataclass(frozen=True)
class Row:
    """One car and output of the comparison; ``miss`` is the listed :class:`Miss`, or None."""

    car: str
    output: str
    unit: str
    full: float
    estimated: float
    miss: Miss | None

    @property
    def error(self) -> float:
        """(estimated − full) / full."""
        return (self.estimated - self.full) / self.full

    @property
    def meets_goal(self) -> bool:
        return within(self.output, self.full, self.estimated)


def brochure(vehicle) -> dict:
    """What a brochure gives of ``vehicle``: masses, dimensions, tire size, engine points, gears, drag."""
    if vehicle.data.electric_drive is not None:
        raise InputError([Problem("vehicle", f"{vehicle.name} has an electric drive: the estimation from a brochure "
                                  "knows engines and gearboxes only", vehicle.name)])
    d, g, e, t = vehicle.derived, vehicle.data.general, vehicle.data.engine, vehicle.data.transmission
    speeds, torques = np.asarray(e.torque_curve_speed), np.asarray(e.torque_curve_torque)
    plateau = speeds[torques >= 0.99 * torques.max()]
    specs = {
        "name": vehicle.name, "body_type": BODY[vehicle.data.info.vehicle_class], "drive": t.drive,
        "kerb_mass": g.mass, "length": g.length, "width": g.width, "height": g.height, "wheelbase": g.wheelbase,
        "track_front": g.track_front, "track_rear": g.track_rear, "tire_size": TIRES[vehicle.name],
        "max_power": d.max_power, "max_power_speed": d.max_power_speed, "max_torque": d.max_torque,
        "max_torque_speed": float(plateau[0]), "gear_ratios": list(t.gear_ratios),
        "final_drive_ratio": t.final_drive_ratio, "drag_coefficient": vehicle.data.resistances.drag_coefficient,
    }
    if plateau[-1] > plateau[0] * 1.02:
        specs["max_torque_speed_end"] = float(plateau[-1])
    return specs


def key_outputs(vehicle) -> dict:
    """The compared outputs (units :data:`UNITS`), from the theory calculators of :mod:`vdlab.analysis`."""
    d = vehicle.derived
    per_g = math.degrees(1.0) * 9.80665  # rad/(m/s²) -> deg/g
    return {
        "front axle load": d.static_axle_load_front,
        "rear axle load": d.static_axle_load_rear,
        "roll gradient": roll.roll_gradient(vehicle) * per_g,
        "understeer gradient": understeer.understeer_breakdown(vehicle).gradient * per_g,
        "top speed": performance.max_speed(vehicle).speed * 3.6,
        "stopping distance": braking.stopping_distance_on(vehicle, 100 / 3.6, 1.0).total,
    }


def comparison() -> dict[str, dict[str, tuple[float, float]]]:
    """{car: {output: (full, estimated)}} for every library car (about 1.5 s for six cars)."""
    out = {}
    for name in list_vehicles():
        full = load_vehicle(name)
        if full.data.electric_drive is not None:  # the estimation knows engine cars only (brochure)
            continue
        est = estimate(brochure(full)).vehicle
        a, b = key_outputs(full), key_outputs(est)
        out[name] = {k: (a[k], b[k]) for k in OUTPUTS}
    return out


def within(output: str, full: float, estimated: float) -> bool:
    """Whether ``estimated`` meets the goal for ``output``: :data:`GOAL` of ``full``, or the understeer floor."""
    if output == "understeer gradient":
        return abs(estimated - full) <= max(GOAL * abs(full), UNDERSTEER_FLOOR)
    return abs(estimated - full) <= GOAL * abs(full)


def rows(compared: dict | None = None) -> list[Row]:
    """The comparison (``compared``, default :func:`comparison`) as one :class:`Row` per car and output."""
    compared = comparison() if compared is None else compared
    return [Row(car, output, UNITS[output], *r[output], MISSES.get((car, output)))
            for car, r in compared.items() for output in OUTPUTS]


def table(compared) -> str:
    """The comparison as text: per car and output, full and estimated values and the error in %."""
    lines = [f"{'car':18s} " + " ".join(f"{o:>22s}" for o in OUTPUTS)]
    for name, r in compared.items():
        cells = [f"{r[o][0]:8.4g}->{r[o][1]:<7.4g}{100 * (r[o][1] - r[o][0]) / r[o][0]:+5.0f}%" for o in OUTPUTS]
        lines.append(f"{name:18s} " + " ".join(f"{c:>22s}" for c in cells))
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(comparison()))
