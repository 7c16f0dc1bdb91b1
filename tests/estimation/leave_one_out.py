"""The leave-one-out comparison: each library car's brochure subset, estimated, against the full car.

Shared by the test (tests/estimation/test_leave_one_out.py) and usable as a script that prints the table:
``python tests/estimation/leave_one_out.py``.
"""

from __future__ import annotations

import math

import numpy as np

import vdlab
from vdlab.analysis import braking, performance, roll, understeer
from vdlab.estimation import estimate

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


def brochure(vehicle) -> dict:
    """What a brochure gives of ``vehicle``: masses, dimensions, tire size, engine points, gears, drag."""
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
    """The compared outputs, from the theory calculators of :mod:`vdlab.analysis`."""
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
    """{car: {output: (full, estimated)}} for every library car."""
    out = {}
    for name in vdlab.list_vehicles():
        full = vdlab.load_vehicle(name)
        est = estimate(brochure(full)).vehicle
        a, b = key_outputs(full), key_outputs(est)
        out[name] = {k: (a[k], b[k]) for k in OUTPUTS}
    return out


def table(rows) -> str:
    """The comparison as text: per car and output, full and estimated values and the error in %."""
    lines = [f"{'car':18s} " + " ".join(f"{o:>22s}" for o in OUTPUTS)]
    for name, r in rows.items():
        cells = [f"{r[o][0]:8.4g}->{r[o][1]:<7.4g}{100 * (r[o][1] - r[o][0]) / r[o][0]:+5.0f}%" for o in OUTPUTS]
        lines.append(f"{name:18s} " + " ".join(f"{c:>22s}" for c in cells))
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(comparison()))
