"""A complete vehicle from its manufacturer data: every parameter given, or estimated by a named method.

:func:`estimate` fills the vehicle schema (:mod:`vdlab.params.schema`) group by group from the
:class:`~vdlab.estimation.specs.Specs`, with the methods of :mod:`vdlab.estimation.methods`; each value
carries a :class:`Note` (given, or the method and its uncertainty) that the written file keeps beside it
as a comment. The roll stiffness split needs the roll moment of the finished body, so the suspension is
built twice: without anti-roll bars, then with the bars that give the class's roll gradient.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import tomli_w

from vdlab.estimation import methods as m
from vdlab.errors import InputError, Problem
from vdlab.estimation.notes import Note, parse_uncertainty
from vdlab.estimation.specs import Specs, load_specs, specs_from
from vdlab.params import schema

__all__ = ["Note", "Estimate", "estimate"]

CLASS_NAMES = {"city_car": "city car", "hatchback": "compact hatchback", "sedan": "mid-size sedan",
               "estate": "estate car", "suv": "SUV", "van": "light van", "coupe": "sports car",
               "roadster": "sports car"}
RPM = math.pi / 30  # rad/s per rpm
F0, FV = 0.010, 6.5e-6  # rolling resistance of passenger radials on dry asphalt, f = f0 + fv v² (Wong ch. 1)
RC_FRONT, RC_REAR = {"front": 0.08}, {"independent": 0.12, "solid": 0.35}  # roll-centre heights [m]


@dataclass(frozen=True)
class Estimate:
    """The estimated vehicle, its plain SI data (the TOML layout) and a note per dotted path."""

    vehicle: Any  # vdlab.Vehicle
    data: dict
    notes: dict[str, Note] = field(default_factory=dict)
    specs: Specs | None = None

    def toml(self) -> str:
        """The vehicle file, each value with its note as a comment above it."""
        lines = ["# vdlab vehicle file estimated from manufacturer data (vdlab estimate). Values are SI.",
                 "# Each value says whether it was given or how it was estimated, with its uncertainty."]
        for group in schema.GROUPS:
            section = self.data[group]
            scalars = {k: v for k, v in section.items() if not isinstance(v, dict)}
            if scalars:
                lines += ["", f"[{group}]"] + self._keys(scalars, group)
            for name, sub in section.items():
                if isinstance(sub, dict):
                    lines += ["", f"[{group}.{name}]"] + self._keys(sub, f"{group}.{name}")
        return "\n".join(lines) + "\n"

    def _keys(self, values: dict, prefix: str) -> list[str]:
        out = []
        for key, value in values.items():
            note = self.notes.get(f"{prefix}.{key}")
            if note is not None:
                out.append(f"# {note}")
            out.append(_line(key, value))
        return out

    def save(self, path: str | os.PathLike) -> Path:
        """Write :meth:`toml` to ``path``."""
        path = Path(path)
        path.write_text(self.toml(), encoding="utf-8")
        return path


def _line(key: str, value) -> str:
    """``key = value`` on one line (tomli_w splits long arrays over many)."""
    if isinstance(value, list) and value and not isinstance(value[0], (str, dict)):
        items = ", ".join(tomli_w.dumps({"x": v})[4:].rstrip("\n") for v in value)
        return f"{tomli_w.dumps({key: 0}).split(' = ')[0]} = [{items}]"
    return tomli_w.dumps({key: value}).rstrip("\n")


class _Builder:
    def __init__(self):
        self.data: dict = {g: {} for g in schema.GROUPS}
        self.notes: dict[str, Note] = {}

    def put(self, path: str, value, method: str, uncertainty: str = ""):
        *parents, key = path.split(".")
        d = self.data
        for p in parents:
            d = d.setdefault(p, {})
        d[key] = value
        if uncertainty:  # a bound the written file must give back (vdlab.estimation.notes)
            parse_uncertainty(uncertainty, schema.parameter(path).unit, field=path)
        self.notes[path] = Note(method, uncertainty)

    def given(self, path: str, value, key: str):
        self.put(path, value, f"given: specs.{key}")


def estimate(specs: Specs | Mapping[str, Any] | str | os.PathLike) -> Estimate:
    """The complete vehicle of ``specs`` (a :class:`Specs`, a dict in the specs layout or a specs TOML file).

    Raises :class:`vdlab.InputError` naming the key for bad specs.
    """
    if isinstance(specs, (str, os.PathLike)):
        s = load_specs(specs)
    else:
        s = specs_from(specs)
    cv = m.CLASS_VALUES[s.body_type]
    b = _Builder()
    _info(b, s)
    geo = _general(b, s, cv)
    _tires(b, s, geo)
    _suspension(b, s, cv, geo)
    _powertrain(b, s, cv, geo)
    _brakes(b, s, geo)
    _steering(b, s)
    vehicle = _bars(b, s, cv, geo)
    return Estimate(vehicle=vehicle, data=b.data, notes=b.notes, specs=s)


def _info(b: _Builder, s: Specs):
    i = b.data["info"]
    i["name"] = s.name
    i["vehicle_class"] = CLASS_NAMES[s.body_type]
    i["description"] = s.description or f"{CLASS_NAMES[s.body_type]} estimated from manufacturer data"
    given = [k for k, v in s.model_dump().items() if v is not None and k not in ("name", "description")]
    i["sources"] = ["manufacturer data (specs): " + ", ".join(given)]
    i["estimates"] = ["every value not given, by the method and with the uncertainty written beside it "
                      "(vdlab.estimation.methods)"]


def _general(b: _Builder, s: Specs, cv) -> dict:
    L = s.wheelbase
    if s.front_axle_mass is not None:
        share, how = s.front_axle_mass / s.kerb_mass, ("given: specs.front_axle_mass", "")
    else:
        share = m.front_weight_share(s.drive)
        how = (f"front weight share {share:.2f} typical of {s.drive}-wheel drive (methods.front_weight_share)",
               f"±{0.03 * L:.3f} m (0.03 of the wheelbase)")
    l2 = share * L
    b.given("general.mass", s.kerb_mass, "kerb_mass")
    for key in ("wheelbase", "track_front", "track_rear", "width", "length", "height"):
        b.given(f"general.{key}", getattr(s, key), key)
    b.put("general.cg_to_front_axle", round(L - l2, 4), *how)
    b.put("general.cg_to_rear_axle", round(l2, 4), *how)
    h = m.cg_height(s.height)
    b.put("general.cg_height", round(h, 4), "h = 0.375 H, NHTSA inertia database (Heydinger et al., "
          "SAE 1999-01-1336)", "±10 %")  # 2σ of h/H over 18 measured cars (5.2 %: vdlab.estimation.literature)
    ix, iy, iz = m.inertias(s.kerb_mass, s.length, s.width)
    method = "radius of gyration {}, NHTSA inertia database (Heydinger et al. 1999)"
    b.put("general.roll_inertia", round(ix, 1), method.format("0.32 w"), "±15 %")
    b.put("general.pitch_inertia", round(iy, 1), method.format("0.28 length"), "±10 %")
    b.put("general.yaw_inertia", round(iz, 1), method.format("0.295 length"), "±10 %")
    tf, tr = s.tire_front, s.tire_rear
    wm_f, wm_r = m.wheel_mass(tf), m.wheel_mass(tr)
    mu_f = m.unsprung_mass(wm_f, "front")
    mu_r = m.unsprung_mass(wm_r, cv.rear_axle)
    b.put("general.unsprung_mass_front", round(mu_f, 1), "wheel mass + 20 kg of hub, upright, brake and links "
          "(methods.unsprung_mass)", "±15 %")
    b.put("general.unsprung_mass_rear", round(mu_r, 1), f"wheel mass + {mu_r - wm_r:.0f} kg for "
          f"{'an' if cv.rear_axle[0] in 'aeiou' else 'a'} {cv.rear_axle} rear axle (methods.unsprung_mass)", "±15 %")
    fz_f = share * s.kerb_mass * m.G / 2  # static wheel loads
    fz_r = (1 - share) * s.kerb_mass * m.G / 2
    return dict(share=share, l2=l2, h=h, tf=tf, tr=tr, wm_f=wm_f, wm_r=wm_r, mu_f=mu_f, mu_r=mu_r, fz_f=fz_f,
                fz_r=fz_r)


def _tires(b: _Builder, s: Specs, geo: dict):
    from vdlab.model.tires.pacejka89 import A_1987, B_1987

    for axle, tire, wm, fz, key in (("front", geo["tf"], geo["wm_f"], geo["fz_f"], "tire_size"),
                                    ("rear", geo["tr"], geo["wm_r"], geo["fz_r"],
                                     "tire_size_rear" if s.tire_size_rear else "tire_size")):
        p = f"tire.{axle}"
        kt = m.tire_vertical_stiffness(tire)
        rl = m.loaded_radius(tire, kt, fz)
        geo[f"kt_{axle}"], geo[f"rl_{axle}"] = kt, rl
        b.put(f"{p}.model", "pacejka89", "Pacejka '89 (Bakker, Nyborg & Pacejka, SAE 870421), scaled to the "
              "load index")
        b.put(f"{p}.unloaded_radius", round(tire.unloaded_radius, 4),
              f"rim radius + sidewall of specs.{key} (ISO 4000-1 nominal size)", "±1 %")
        b.put(f"{p}.loaded_radius", round(rl, 4), "R0 - Fz/kt at the static load", "±3 mm")
        b.put(f"{p}.vertical_stiffness", round(kt, -2), f"220 kN/m x load capacity {tire.load_capacity:.0f} kg "
              "/ 615 kg (load index, ISO 4000-1; Rhyne 2005)", "±15 %")
        b.put(f"{p}.relaxation_length_x", round(tire.unloaded_radius, 3), "σx ≈ R0 (Pacejka, Tyre and Vehicle "
              "Dynamics, ch. 7)", "±30 %")
        b.put(f"{p}.relaxation_length_y", round(1.6 * tire.unloaded_radius, 3), "σy ≈ 1.6 R0 (Pacejka, ch. 7)",
              "±30 %")
        b.put(f"{p}.wheel_mass", round(wm, 1), "146 kg/m² x section width x outer diameter (methods.wheel_mass)",
              "±10 %")
        b.put(f"{p}.wheel_inertia", round(m.wheel_inertia(wm, tire.unloaded_radius, axle == "front"), 3),
              f"{0.50 if axle == 'front' else 0.45} m R0² (methods.wheel_inertia)", "±15 %")
        b.put(f"{p}.pressure", 2.3e5 if axle == "front" else 2.2e5, "typical placard pressure", "±0.3 bar")
        scale = tire.load_capacity / 615.0
        a, bb = m.pacejka_similarity(A_1987, B_1987, scale)
        how = f"1987 passenger-car set scaled by λ = {scale:.3f} (load capacity / 615 kg), similarity method " \
              "(Pacejka, Tyre and Vehicle Dynamics, ch. 4; methods.pacejka_similarity)"
        b.put(f"{p}.pacejka_a", list(a), how, "±20 % of the cornering stiffness")
        b.put(f"{p}.pacejka_b", list(bb), how, "±20 % of the slip stiffness")


def _suspension(b: _Builder, s: Specs, cv, geo: dict):
    for axle, f, mu, fz, track, kind in (
            ("front", cv.ride_frequency_front, geo["mu_f"], geo["fz_f"], s.track_front, "front"),
            ("rear", cv.ride_frequency_rear, geo["mu_r"], geo["fz_r"], s.track_rear, cv.rear_axle)):
        p = f"suspension.{axle}"
        ms = fz / m.G - mu  # sprung mass on the corner
        kt = geo[f"kt_{axle}"]
        k = m.spring_rate_for_frequency(ms, f, kt)
        kr = k * kt / (k + kt)
        b.put(f"{p}.spring_rate", round(k, -1), f"ride frequency {f} Hz of a {s.body_type} (Gillespie ch. 5; "
              "methods.spring_rate_for_frequency)", "±15 %")
        vel, force = m.damper_curve(kr, ms)
        b.put(f"{p}.damper_velocity", vel, "damper test points")
        b.put(f"{p}.damper_force", force, "damping ratio 0.25, rebound:bump 3:1, digressive "
              "(methods.damper_curve)", "±25 %")
        rc = (RC_FRONT if axle == "front" else RC_REAR)[kind]
        b.put(f"{p}.transversal_bar_height", rc, f"roll centre {rc * 1000:.0f} mm, typical of a "
              f"{'McPherson front' if axle == 'front' else kind + ' rear'} axle (Milliken & Milliken ch. 17)",
              "±40 mm")
        b.put(f"{p}.transversal_bar_length", round(track / 2, 4), "pivot at the centreline: the roll centre "
              "height is the bar height")
        lb_h, lb_l = (0.05, 1.0) if axle == "front" else (0.08, 1.2)
        b.put(f"{p}.longitudinal_bar_height", lb_h, "pitch pole typical of the class (library cars)", "±50 %")
        b.put(f"{p}.longitudinal_bar_length", lb_l, "pitch pole typical of the class (library cars)", "±50 %")
        b.put(f"{p}.static_camber", round(math.radians(-0.5 if axle == "front" else -1.0), 5),
              "typical alignment", "±0.5 deg")
        b.put(f"{p}.bump_stop_clearance", 0.07 if axle == "front" else 0.08, "typical wheel travel", "±20 mm")
        b.put(f"{p}.rebound_stop_clearance", 0.09 if axle == "front" else 0.10, "typical wheel travel", "±20 mm")
        kind, kc = m.typical_kc(s.body_type, axle)
        for key, value in kc.items():
            b.put(f"{p}.{key}", value, f"K&C data typical of a {kind} (methods.TYPICAL_KC: Milliken & Milliken "
                  "ch. 17, Gillespie ch. 6)", "±50 %")


def _powertrain(b: _Builder, s: Specs, cv, geo: dict):
    plateau_end = s.max_torque_speed_end or s.max_torque_speed
    rev = s.rev_limit or s.max_power_speed + 500 * RPM
    speeds, torques = m.torque_curve(s.max_power, s.max_power_speed, s.max_torque, s.max_torque_speed,
                                     plateau_end, rev)
    how = "from specs.max_power/max_torque and their speeds: linear rise, plateau, parabolic power peak " \
          "(methods.torque_curve)"
    b.put("engine.torque_curve_speed", speeds, how)
    b.put("engine.torque_curve_torque", torques, how, "±5 % of the torque between the given points")
    b.put("engine.drag_torque_speed", [round(1000 * RPM, 3), round(rev, 3)], "closed-throttle drag points")
    b.put("engine.drag_torque", [round(-0.06 * s.max_torque, 1), round(-0.20 * s.max_torque, 1)],
          "drag 6 % of Tmax at 1000 rpm to 20 % at the rev limit (library engines)", "±30 %")
    b.put("engine.idle_speed", round(800 * RPM, 3), "idle 800 rpm", "±100 rpm")
    b.put("engine.max_speed", round(rev, 3), "given: specs.rev_limit" if s.rev_limit else
          "rev limit 500 rpm above the rated-power speed", "" if s.rev_limit else "±300 rpm")
    b.put("engine.inertia", round(min(max(0.18 * s.max_torque / 250, 0.08), 0.5), 3),
          "0.18 kg m² x Tmax / 250 N m (engine and flywheel scale with the torque)", "±30 %")
    final = s.final_drive_ratio or 3.9
    if s.final_drive_ratio:
        b.given("transmission.final_drive_ratio", final, "final_drive_ratio")
    else:
        b.put("transmission.final_drive_ratio", final, "typical final drive", "±15 %")
    n = len(s.gear_ratios) if s.gear_ratios else s.gear_count
    eff = [round(min(0.92 + 0.01 * k, 0.95), 3) for k in range(n)]
    radius = geo["rl_front" if s.drive != "rear" else "rl_rear"]
    if s.gear_ratios:
        ratios = list(s.gear_ratios)
        b.given("transmission.gear_ratios", ratios, "gear_ratios")
    else:
        area = s.frontal_area or m.frontal_area(s.width, s.height)
        cd = s.drag_coefficient or cv.drag_coefficient
        v_top = s.top_speed or m.top_speed_at_power(s.max_power * eff[-1], s.kerb_mass, F0, FV, cd * area)
        top = s.max_power_speed * radius / v_top  # top speed at the power peak
        slope = math.sin(math.atan(0.30))  # 30 % start grade
        first = s.kerb_mass * m.G * (slope + F0) * radius / (s.max_torque * eff[0])
        ratios = m.gear_ratios(n, top, first, final)
        b.put("transmission.gear_ratios", ratios, f"geometric progression from a first gear for a 30 % grade to "
              f"a top gear reaching {v_top * 3.6:.0f} km/h at the power peak (methods.gear_ratios)", "±10 %")
    b.put("transmission.reverse_ratio", round(ratios[0], 3), "reverse as first gear", "±10 %")
    b.put("transmission.efficiencies", eff, "0.92 in first to 0.95 in the direct-like gears (Wong ch. 3)",
          "±0.02")
    b.put("transmission.drive", s.drive, "given: specs.drive")
    b.put("transmission.clutch_capacity", round(1.5 * s.max_torque, 0), "1.5 x Tmax, a usual clutch reserve",
          "±20 %")
    b.put("transmission.gearbox_inertia", 0.02, "typical", "±50 %")
    b.put("transmission.driveshaft_inertia", 0.05, "typical", "±50 %")
    area_given = s.frontal_area is not None
    area = s.frontal_area if area_given else round(m.frontal_area(s.width, s.height), 3)
    if area_given:
        b.given("resistances.frontal_area", area, "frontal_area")
    else:
        b.put("resistances.frontal_area", area, "A = 0.84 w H (Hucho; methods.frontal_area)", "±5 %")
    if s.drag_coefficient is not None:
        b.given("resistances.drag_coefficient", s.drag_coefficient, "drag_coefficient")
    elif s.top_speed is not None:
        cd = m.drag_coefficient_from_top_speed(s.max_power * eff[-1], s.top_speed, s.kerb_mass, F0, FV, area)
        if not 0.2 <= cd <= 0.5:  # no passenger car lies outside: the top speed is limited, or a figure is off
            raise InputError([Problem("top_speed", f"got {s.top_speed * 3.6:.0f} km/h, which with max_power = "
                                      f"{s.max_power / 1e3:g} kW needs a drag coefficient of {cd:.2f}, expected "
                                      "0.2 to 0.5: an electronically limited top speed? give drag_coefficient",
                                      s.top_speed)])
        b.put("resistances.drag_coefficient", round(cd, 3), "from specs.top_speed at the rated power "
              "(road-load balance, methods.drag_coefficient_from_top_speed)", "±10 %")
    else:
        b.put("resistances.drag_coefficient", cv.drag_coefficient, f"typical of a {s.body_type}", "±15 %")
    b.put("resistances.rolling_resistance_f0", F0, "passenger radial tires on asphalt (Wong ch. 1)", "±20 %")
    b.put("resistances.rolling_resistance_fv", FV, "passenger radial tires on asphalt (Wong ch. 1)", "±50 %")


def _brakes(b: _Builder, s: Specs, geo: dict):
    rf, rr = geo["rl_front"], geo["rl_rear"]
    tf = m.front_brake_torque(s.kerb_mass, rf)
    phi = m.fixed_front_share(geo["l2"], geo["h"], s.wheelbase)
    rear_force = tf / rf * (1 - phi) / phi
    b.put("brakes.max_torque_front", round(tf, -1), "front force for 0.98 g at full pedal "
          "(methods.front_brake_torque)", "±15 %")
    b.put("brakes.max_torque_rear", round(rear_force * rr, -1), f"fixed front share {phi:.3f}, the ideal "
          "share at 0.85 g, inside the UN R13-H corridor (methods.fixed_front_share)", "±15 %")
    b.put("brakes.distribution", "fixed", "fixed distribution (no valve data in a brochure)")
    b.put("brakes.abs_enabled", True, "ABS is mandatory on new M1 cars in the EU (Regulation (EC) 661/2009)")


def _steering(b: _Builder, s: Specs):
    sporty = s.body_type in ("coupe", "roadster")
    b.put("steering.ratio", 14.0 if sporty else 15.5, "typical overall steering ratio of the class", "±10 %")
    b.put("steering.ackermann", 0.6, "typical partial Ackermann", "±0.3")
    b.put("steering.max_steering_wheel_angle", round(math.radians(450), 4), "450 deg lock, typical", "±15 %")


def _bars(b: _Builder, s: Specs, cv, geo: dict):
    """Anti-roll bars for the class's roll gradient, with the front share of the roll stiffness 5 points above
    the front weight share (Milliken & Milliken ch. 18: a front-biased split keeps the car understeering);
    where one axle's springs alone exceed its share, the other axle's bar makes up the total."""
    from vdlab.analysis.roll import roll_moment, roll_stiffness
    from vdlab.params.vehicle import loads_vehicle

    plain = loads_vehicle(tomli_w.dumps(b.data), source="estimate (without anti-roll bars)")
    mh = roll_moment(plain)
    ks = roll_stiffness(plain)
    target = math.radians(cv.roll_gradient) / m.G  # [rad/(m/s²)]
    total = m.required_roll_stiffness(mh, target)
    share = min(geo["share"] + 0.05, 0.8)
    d = plain.derived
    axles = {"front": (share * total, ks.tire_front, d.roll_stiffness_springs_front, s.track_front),
             "rear": ((1 - share) * total, ks.tire_rear, d.roll_stiffness_springs_rear, s.track_rear)}
    for axle, other in (("front", "rear"), ("rear", "front")):
        k_eff, kt, springs, _ = axles[axle]
        if springs * kt / (springs + kt) >= k_eff:  # its springs alone give more than its share
            spring_eff = springs * kt / (springs + kt)  # tires in series
            o = axles[other]
            axles[other] = (total - spring_eff, *o[1:])  # the other axle's bar makes up the total
            axles[axle] = (spring_eff, *axles[axle][1:])
    for axle, (k_eff, kt, springs, track) in axles.items():
        suspension = k_eff * kt / (kt - k_eff) if k_eff < kt else math.inf  # in series with the tires
        bar = suspension - springs
        if bar <= 0.02 * springs or not math.isfinite(bar):
            continue  # the springs alone are stiff enough: no bar on this axle
        p = f"suspension.{axle}"
        how = (f"bar for a roll gradient of {cv.roll_gradient} deg/g (Gillespie ch. 6), front roll-stiffness "
               f"share {axles['front'][0] / total:.2f} (methods.required_roll_stiffness, bar_polar_moment)")
        b.put(f"{p}.anti_roll_bar_lever", 0.25, "typical lever")
        b.put(f"{p}.anti_roll_bar_length", 1.0, "typical torsion length")
        b.put(f"{p}.anti_roll_bar_shear_modulus", 80e9, "spring steel")
        b.put(f"{p}.anti_roll_bar_polar_moment", float(f"{m.bar_polar_moment(bar, track):.4g}"), how,
              "±15 % of the roll gradient")
    return loads_vehicle(tomli_w.dumps(b.data), source="estimate")
