"""The manufacturer data a vehicle is estimated from: a brochure or type-approval sheet, one flat table.

Every key is declared once here, with its unit and typical range, in the style of the vehicle schema
(:mod:`vdlab.params.fields`): a plain number is SI, a string may carry a unit (``"110 kW"``,
``"6000 rpm"``, ``"224 km/h"``). Unknown keys, missing keys and values out of range are reported
together, each with its key, the value and what was expected. A minimal file::

    name = "my_car"
    body_type = "hatchback"
    drive = "front"
    kerb_mass = "1380 kg"
    length = "4.284 m"
    width = "1.789 m"
    height = "1.456 m"
    wheelbase = "2.636 m"
    track_front = "1.549 m"
    track_rear = "1.520 m"
    tire_size = "205/55 R16 91V"
    max_power = "110 kW"
    max_power_speed = "5000 rpm"
    max_torque = "250 N*m"
    max_torque_speed = "1500 rpm"
    gear_count = 6
    final_drive_ratio = 3.94
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Mapping

from pydantic import Field, ValidationError, model_validator

from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.params.fields import Section, choice, curve, quantity, text

__all__ = ["Specs", "TireSize", "parse_tire_size", "load_specs", "specs_from", "BODY_TYPES", "LOAD_INDEX_KG"]

BODY_TYPES = ("city_car", "hatchback", "sedan", "estate", "suv", "van", "coupe", "roadster")

# ISO 4000-1 / ETRTO load index: the largest load of one tire [kg] at its reference pressure.
LOAD_INDEX_KG = {
    60: 250, 61: 257, 62: 265, 63: 272, 64: 280, 65: 290, 66: 300, 67: 307, 68: 315, 69: 325,
    70: 335, 71: 345, 72: 355, 73: 365, 74: 375, 75: 387, 76: 400, 77: 412, 78: 425, 79: 437,
    80: 450, 81: 462, 82: 475, 83: 487, 84: 500, 85: 515, 86: 530, 87: 545, 88: 560, 89: 580,
    90: 600, 91: 615, 92: 630, 93: 650, 94: 670, 95: 690, 96: 710, 97: 730, 98: 750, 99: 775,
    100: 800, 101: 825, 102: 850, 103: 875, 104: 900, 105: 925, 106: 950, 107: 975, 108: 1000, 109: 1030,
    110: 1060, 111: 1090, 112: 1120, 113: 1150, 114: 1180, 115: 1215, 116: 1250, 117: 1285, 118: 1320,
    119: 1360, 120: 1400,
}

_TIRE_RE = re.compile(r"^\s*(\d{3})\s*/\s*(\d{2})\s*Z?R\s*(\d{2})\s*C?\s+(\d{2,3})(?:/\d{2,3})?\s*([A-Z]{1,2})?\s*$",
                      re.IGNORECASE)


@dataclass(frozen=True)
class TireSize:
    """An ISO metric tire designation such as ``205/55 R16 91V``."""

    section_width: float  # [m]
    aspect_ratio: float  # sidewall height / section width [-]
    rim_diameter: float  # [m]
    load_index: int
    speed_symbol: str

    @property
    def sidewall_height(self) -> float:
        return self.section_width * self.aspect_ratio

    @property
    def unloaded_radius(self) -> float:
        """Free radius, rim radius plus sidewall height [m] (ISO 4000-1 nominal dimensions)."""
        return self.rim_diameter / 2 + self.sidewall_height

    @property
    def load_capacity(self) -> float:
        """Largest load of the tire from its load index [kg]."""
        return float(LOAD_INDEX_KG[self.load_index])


def parse_tire_size(value: str, field: str = "tire_size") -> TireSize:
    """The :class:`TireSize` of a designation ``"205/55 R16 91V"`` (width mm / aspect % R rim in, load index,
    speed symbol), or an InputError naming ``field``."""
    m = _TIRE_RE.match(str(value))
    if not m:
        raise InputError([Problem(field, f"got {value!r}, expected a tire size such as '205/55 R16 91V' "
                                  "(width mm / aspect ratio % R rim diameter in, load index, speed symbol)", value)])
    width, aspect, rim, li = int(m[1]), int(m[2]), int(m[3]), int(m[4])
    problems = []
    if not 125 <= width <= 355:
        problems.append(f"section width {width} mm outside 125 to 355 mm")
    if not 25 <= aspect <= 85:
        problems.append(f"aspect ratio {aspect} % outside 25 to 85 %")
    if not 12 <= rim <= 23:
        problems.append(f"rim diameter {rim} in outside 12 to 23 in")
    if li not in LOAD_INDEX_KG:
        problems.append(f"load index {li} outside {min(LOAD_INDEX_KG)} to {max(LOAD_INDEX_KG)} (passenger cars)")
    if problems:
        raise InputError([Problem(field, f"got {value!r}: {p}", value) for p in problems])
    return TireSize(width / 1000, aspect / 100, rim * 0.0254, li, (m[5] or "").upper())


class Specs(Section):
    """Manufacturer data of one vehicle (SI once validated). Optional keys are estimated where omitted."""

    name: text("Name of the vehicle (the estimated file's info.name)")
    description: text("One line on the vehicle", default="")
    body_type: choice("Body type: sets the class values of the estimates (ride frequency, roll gradient...)",
                      BODY_TYPES)
    drive: choice("Driven wheels: 'front', 'rear' or 'all'", ("front", "rear", "all"))
    kerb_mass: quantity("kg", "Mass in running order (EU: with a 75 kg driver and 90 % fuel)",
                        typical=(700, 3500), gt=0)
    front_axle_mass: quantity("kg", "Mass on the front axle in running order (type-approval sheet); "
                              "estimated from the layout where omitted", optional=True, default=None,
                              typical=(350, 2000), gt=0)
    length: quantity("m", "Overall length", typical=(3.0, 5.5), gt=0)
    width: quantity("m", "Overall width without mirrors", typical=(1.5, 2.1), gt=0)
    height: quantity("m", "Overall height", typical=(1.1, 2.2), gt=0)
    wheelbase: quantity("m", "Wheelbase", typical=(2.0, 3.5), gt=0)
    track_front: quantity("m", "Front track", typical=(1.2, 1.8), gt=0)
    track_rear: quantity("m", "Rear track", typical=(1.2, 1.8), gt=0)
    tire_size: text("Tire size, e.g. '205/55 R16 91V' (all four wheels, or the front with tire_size_rear)")
    tire_size_rear: text("Rear tire size where it differs from the front", optional=True, default=None)
    max_power: quantity("W", "Rated engine power", typical=(30e3, 400e3), gt=0)
    max_power_speed: quantity("rad/s", "Engine speed of the rated power (the upper end where a range is given)",
                              typical=(300, 800), gt=0)
    max_torque: quantity("N*m", "Largest engine torque", typical=(60, 800), gt=0)
    max_torque_speed: quantity("rad/s", "Engine speed of the largest torque (the lower end of a plateau)",
                               typical=(100, 700), gt=0)
    max_torque_speed_end: quantity("rad/s", "Upper end of the torque plateau, where one is given (turbo engines)",
                                   optional=True, default=None, typical=(150, 700), gt=0)
    rev_limit: quantity("rad/s", "Largest engine speed; estimated 500 rpm above the power speed where omitted",
                        optional=True, default=None, typical=(500, 900), gt=0)
    gear_ratios: curve("1", "Gearbox ratios, first gear first (or give gear_count)", optional=True, default=None,
                       min_length=1, limits=(0.3, 8.0))
    gear_count: Annotated[int | None, Field(default=None, ge=2, le=10,
                                            description="Number of forward gears where their ratios are not "
                                                        "known (a geometric progression is designed)")]
    final_drive_ratio: quantity("1", "Final-drive ratio (3.9 where omitted)", optional=True, default=None,
                                typical=(2.5, 4.8), gt=0)
    drag_coefficient: quantity("1", "Drag coefficient Cx, where published", optional=True, default=None,
                               typical=(0.24, 0.45), gt=0)
    frontal_area: quantity("m^2", "Frontal area, where published", optional=True, default=None,
                           typical=(1.8, 3.5), gt=0)
    top_speed: quantity("m/s", "Published top speed", optional=True, default=None, typical=(30, 90), gt=0)
    acceleration_0_100: quantity("s", "Published 0-100 km/h time (recorded with the sources)", optional=True,
                                 default=None, typical=(3, 25), gt=0)

    @model_validator(mode="after")
    def _consistent(self):
        problems = []
        if (self.gear_ratios is None) == (self.gear_count is None):
            problems.append("gear_ratios: give either gear_ratios (the gearbox ratios) or gear_count (their number), "
                            "not both and not neither")
        if self.gear_ratios is not None and any(b >= a for a, b in zip(self.gear_ratios, self.gear_ratios[1:])):
            problems.append(f"gear_ratios: must decrease from first gear up, got {list(self.gear_ratios)}")
        if self.max_torque_speed >= self.max_power_speed:
            problems.append(f"max_torque_speed: {self.max_torque_speed * 30 / math.pi:.0f} rpm must be below "
                            f"max_power_speed = {self.max_power_speed * 30 / math.pi:.0f} rpm")
        end = self.max_torque_speed_end
        if end is not None and not self.max_torque_speed <= end < self.max_power_speed:
            problems.append("max_torque_speed_end: must lie between max_torque_speed and max_power_speed")
        plateau_power = self.max_torque * (end or self.max_torque_speed)  # P = T ω at the plateau's end
        if plateau_power > self.max_power:
            problems.append(f"max_torque: max_torque x its speed ({plateau_power / 1e3:.1f} kW) exceeds max_power "
                            f"({self.max_power / 1e3:.1f} kW): the figures do not fit together")
        rated_torque = self.max_power / self.max_power_speed
        if rated_torque > self.max_torque:
            problems.append(f"max_power: the torque at the rated power ({rated_torque:.0f} N m) exceeds max_torque "
                            f"({self.max_torque:.0f} N m)")
        if self.rev_limit is not None and self.rev_limit <= self.max_power_speed:
            problems.append("rev_limit: must be above max_power_speed")
        if self.front_axle_mass is not None and not 0.3 * self.kerb_mass < self.front_axle_mass < 0.7 * self.kerb_mass:
            problems.append(f"front_axle_mass: {self.front_axle_mass:g} kg is outside 30 to 70 % of kerb_mass "
                            f"= {self.kerb_mass:g} kg")
        if self.wheelbase >= self.length:
            problems.append(f"wheelbase: {self.wheelbase:g} m is not less than length = {self.length:g} m")
        for key in ("tire_size", "tire_size_rear"):
            value = getattr(self, key)
            if value is not None:
                try:
                    parse_tire_size(value, key)
                except InputError as exc:
                    problems += [str(p) for p in exc.problems]
        if problems:
            raise ValueError("\n".join(problems))
        return self

    @property
    def tire_front(self) -> TireSize:
        return parse_tire_size(self.tire_size, "tire_size")

    @property
    def tire_rear(self) -> TireSize:
        return parse_tire_size(self.tire_size_rear or self.tire_size, "tire_size_rear")


def specs_from(raw: Mapping[str, Any] | Specs, source: str = "specs") -> Specs:
    """Validated :class:`Specs` of a dict (TOML layout), or an InputError listing every mistake."""
    if isinstance(raw, Specs):
        return raw
    if not isinstance(raw, Mapping):
        raise InputError([Problem("", f"expected a table of specs, got {type(raw).__name__}")], source=source)
    try:
        return Specs.model_validate(dict(raw))
    except ValidationError as exc:
        raise InputError(_problems(exc), source=source) from None


def load_specs(path: str | os.PathLike) -> Specs:
    """The :class:`Specs` of a TOML file."""
    from vdlab.io.input_files import parse_toml, read_text

    text_ = read_text(Path(path), "specs file")
    return specs_from(parse_toml(text_, str(path)), source=str(path))


def _problems(exc: ValidationError) -> list[Problem]:
    out = []
    for err in exc.errors(include_url=False):
        path = ".".join(str(p) for p in err["loc"])
        value = err.get("input")
        kind = err["type"]
        if kind == "extra_forbidden":
            out.append(Problem(path, f"unknown key{did_you_mean(path, Specs.model_fields)}; valid keys: "
                                     f"{', '.join(Specs.model_fields)}", value))
        elif kind == "missing":
            info = Specs.model_fields[path]
            unit = (info.json_schema_extra or {}).get("unit")
            out.append(Problem(path, f"required key missing: {info.description}" + (f" [{unit}]" if unit else "")))
        elif kind == "value_error":
            for line in err["msg"].removeprefix("Value error, ").split("\n"):
                head, sep, rest = line.partition(": ")
                if sep and head in Specs.model_fields:
                    out.append(Problem(head, rest))
                else:
                    out.append(Problem(path, line))
        elif kind == "literal_error":
            out.append(Problem(path, f"got {value!r}, expected {err['ctx']['expected']}", value))
        else:
            out.append(Problem(path, f"got {value!r}: {err['msg']}" if kind not in ("unit", "bound")
                               else err["msg"], value))
    return out
