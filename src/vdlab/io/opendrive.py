"""ASAM OpenDRIVE (``.xodr``) roads read into a :class:`~vdlab.road.RoadMap`.

What is read, from one ``<road>`` (ASAM OpenDRIVE 1.6, sections 7-9):

- the plan view: ``<geometry s x y hdg length>`` records holding ``<line>``,
  ``<arc curvature>``, ``<spiral curvStart curvEnd>`` (curvature linear in
  s), ``<poly3 a b c d>`` (v = a + b u + c u^2 + d u^3 in the record's local
  u, v frame) and ``<paramPoly3 aU..dU aV..dV pRange>`` (``normalized``: p
  from 0 to 1, ``arcLength``: p from 0 to ``length``). Each record starts
  where the file says (its s, x, y, hdg): the records are not integrated
  into one another. Positions along the polynomials are found at their true
  arc length (Gauss-Legendre quadrature of |dr/dp| and Newton steps), so a
  station at s lies on the curve at arc length s - s_record from its start;
- ``<elevation s a b c d>``: the height z(s), a cubic per record (grade its
  derivative);
- ``<superelevation s a b c d>``: the roll angle theta(s) of the cross
  section (rad, positive = right side down, the sign of vdlab's bank), read
  as bank = tan(theta);
- ``<laneOffset s a b c d>`` and the ``<width sOffset a b c d>`` records of
  the lanes of the **first** ``<laneSection>``: the lane width column is the
  width of the corridor about the reference line that holds every lane
  (twice the wider side), or, with ``lane=<id>``, that lane's width, and the
  map's centreline is then that lane's centre line (t = laneOffset + the
  widths of the lanes inside it + half its own width; horizontal offset t
  cos(theta), height t sin(theta)), resampled in its own arc length, so that
  the closed-loop driver follows the lane.

Not read: junctions and road links, later lane sections (lanes that change
along s), lane heights, borders and road marks, ``<shape>`` (lateral
profile), objects, signals, surface (CRG) and road types; the road is driven
in the direction of increasing s. Friction is 1 on both sides.

Stations are uniform in s every ``ds`` (default 0.25 m); each station's
position, heading and curvature are those of the file's curve at that s (to
rounding), and the map's look-up between stations follows the osculating
circle (:meth:`RoadMap.centreline`), within 1 mm of the curve where
|dkappa/ds| ds^3 / 48 < 1 mm.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vdlab import limits
from vdlab.errors import InputError, Problem
from vdlab.io.input_files import read_bytes
from vdlab.road.map import COLUMNS, DEFAULT_FRICTION, RoadMap, _uniform
from vdlab.road.primitives import ChainState, Clothoid, primitive_pose

__all__ = ["read_opendrive", "GEOMETRY_TYPES", "DEFAULT_DS"]

GEOMETRY_TYPES = ("line", "arc", "spiral", "poly3", "paramPoly3")
DEFAULT_DS = 0.25  # m: the chord of a 20 m radius deviates 0.4 mm from its arc
_COL = {name: k for k, name in enumerate(COLUMNS)}
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)
_DIFF_STEP = 0.01  # m: central differences of a lane's centre line (error ~ h^2 kappa''' / 6, rounding ~ 1e-8)


class _Reader:
    """Numbers from attributes, with the element's name in every problem."""

    def __init__(self, source: str):
        self.source = source
        self.problems: list[Problem] = []

    def number(self, element, where: str, name: str, default=None) -> float:
        text = element.get(name)
        if text is None:
            if default is not None:
                return default
            self.problems.append(Problem(f"{where}@{name}", f"missing attribute {name!r} of <{element.tag}>"))
            return math.nan
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            self.problems.append(Problem(f"{where}@{name}", f"got {text[:40]!r}, expected a finite number", text[:40]))
            return math.nan
        return value

    def fail(self):
        if self.problems:
            raise InputError(self.problems[:50], self.source)


@dataclass
class _Cubic:
    """Records a + b ds + c ds^2 + d ds^3, each from its start s0 (m) to the next one's."""

    s0: np.ndarray
    coef: np.ndarray  # (n, 4)

    @classmethod
    def read(cls, elements, where: str, r: _Reader, offset: float = 0.0, key: str = "s") -> "_Cubic | None":
        rows = [(r.number(e, f"{where}[{k + 1}]", key) + offset,
                 *(r.number(e, f"{where}[{k + 1}]", c) for c in "abcd")) for k, e in enumerate(elements)]
        if not rows:
            return None
        rows.sort(key=lambda row: row[0])  # the spec orders them by s; a stable sort keeps ties in file order
        table = np.array(rows, dtype=float)
        return cls(table[:, 0], table[:, 1:])

    def at(self, s, piece_s=None):
        """Value and first two derivatives at ``s``, each from the record that holds ``piece_s`` (default s)."""
        s = np.asarray(s, dtype=float)
        i = np.clip(np.searchsorted(self.s0, s if piece_s is None else piece_s, side="right") - 1, 0, self.s0.size - 1)
        u = s - self.s0[i]
        a, b, c, d = self.coef[i].T
        return a + u * (b + u * (c + u * d)), b + u * (2 * c + 3 * d * u), 2 * c + 6 * d * u


def _zero(s):
    z = np.zeros_like(np.asarray(s, dtype=float))
    return z, z, z


def _curve_value(cubic, s, piece_s=None):
    return _zero(s) if cubic is None else cubic.at(s, piece_s)


# ------------------------------------------------------------------ plan view
@dataclass
class _Geometry:
    s: float
    x: float
    y: float
    hdg: float
    length: float
    kind: str
    params: dict
    where: str

    def local(self, p):
        """Local (u, v) and the first two derivatives in p of a polynomial record."""
        k = self.params
        if self.kind == "poly3":
            u, du, ddu = p, np.ones_like(p), np.zeros_like(p)
            v = k["a"] + p * (k["b"] + p * (k["c"] + p * k["d"]))
            dv, ddv = k["b"] + p * (2 * k["c"] + 3 * k["d"] * p), 2 * k["c"] + 6 * k["d"] * p
            return u, v, du, dv, ddu, ddv
        out = []
        for axis in "UV":
            a, b, c, d = (k[f"{n}{axis}"] for n in "abcd")
            out.append((a + p * (b + p * (c + p * d)), b + p * (2 * c + 3 * d * p), 2 * c + 6 * d * p))
        (u, du, ddu), (v, dv, ddv) = out
        return u, v, du, dv, ddu, ddv

    def _arc_length(self, p0, p1):
        """Arc length of the polynomial curve from p0 to p1 (arrays), 8-point Gauss-Legendre."""
        half, mid = 0.5 * (p1 - p0), 0.5 * (p1 + p0)
        p = mid[..., None] + half[..., None] * _GAUSS_X
        _, _, du, dv, _, _ = self.local(p)
        return half * np.sum(_GAUSS_W * np.hypot(du, dv), axis=-1)

    def prepare(self, r: _Reader):
        """The arc-length table of a polynomial record: parameter p at each fraction of its length."""
        if self.kind not in ("poly3", "paramPoly3"):
            return
        if self.kind == "paramPoly3":
            prange = self.params["pRange"]
            p_end = 1.0 if prange == "normalized" else self.length
            grid = np.linspace(0.0, p_end, 257)
            arc = np.concatenate([[0.0], np.cumsum(self._arc_length(grid[:-1], grid[1:]))])
        else:  # poly3: u runs until the curve is `length` long (u' = 1, so u_end <= length)
            grid = np.linspace(0.0, self.length, 257)
            arc = np.concatenate([[0.0], np.cumsum(self._arc_length(grid[:-1], grid[1:]))])
        self._grid, self._arc = grid, arc
        self._scale = arc[-1] / self.length if self.kind == "paramPoly3" else 1.0
        if self.kind == "paramPoly3" and abs(arc[-1] - self.length) > 1e-3 * max(1.0, self.length):
            r.problems.append(Problem(f"{self.where}@length", f"the paramPoly3 curve is {arc[-1]:.6g} m long, the "
                                      f"record says {self.length:.6g} m, expected them equal within 0.1 %",
                                      self.length))

    def _parameter(self, sigma):
        """p where the curve's arc length from p = 0 is sigma (m, times the table's scale)."""
        target = np.asarray(sigma, dtype=float) * self._scale
        p = np.interp(target, self._arc, self._grid, left=np.nan, right=np.nan)
        low = target < 0
        high = target > self._arc[-1]
        p = np.where(low | high, np.where(low, self._grid[0], self._grid[-1]), p)  # extrapolated: from the ends
        for _ in range(4):  # Newton on A(p) - target, A' = |dr/dp|
            k = np.clip(np.searchsorted(self._grid, p, side="right") - 1, 0, self._grid.size - 2)
            A = self._arc[k] + self._arc_length(self._grid[k], p)
            _, _, du, dv, _, _ = self.local(p)
            p = p - (A - target) / np.hypot(du, dv)
        return p

    def pose(self, sigma):
        """x, y, heading, curvature at local arc length sigma (m; beyond the ends the formulas extend)."""
        sigma = np.asarray(sigma, dtype=float)
        start = ChainState(self.x, self.y, 0.0, self.hdg)
        if self.kind in ("line", "arc", "spiral"):
            k0 = self.params.get("curvature", self.params.get("curvStart", 0.0))
            k1 = self.params.get("curvature", self.params.get("curvEnd", 0.0))
            x, y, _, psi, kappa = primitive_pose(Clothoid(self.length, curvature_start=k0, curvature_end=k1),
                                                 start, sigma)
            return x, y, psi, kappa
        p = self._parameter(sigma)
        u, v, du, dv, ddu, ddv = self.local(p)
        ch, sh = math.cos(self.hdg), math.sin(self.hdg)
        x = self.x + u * ch - v * sh
        y = self.y + u * sh + v * ch
        psi = self.hdg + np.arctan2(dv, du)
        kappa = (du * ddv - dv * ddu) / np.hypot(du, dv) ** 3  # curvature of a parametric plane curve
        return x, y, psi, kappa


_GEOMETRY_ATTRIBUTES = {"line": (), "arc": ("curvature",), "spiral": ("curvStart", "curvEnd"),
                        "poly3": ("a", "b", "c", "d"),
                        "paramPoly3": tuple(f"{n}{axis}" for axis in "UV" for n in "abcd")}


def _geometries(road, where: str, r: _Reader) -> list[_Geometry]:
    plan = road.find("planView")
    records = [] if plan is None else plan.findall("geometry")
    if not records:
        r.problems.append(Problem(f"{where}.planView", "expected <planView> with at least one <geometry>"))
        return []
    out = []
    for k, g in enumerate(records):
        at = f"{where}.planView.geometry[{k + 1}]"
        values = {name: r.number(g, at, name) for name in ("s", "x", "y", "hdg", "length")}
        shapes = [child for child in g if child.tag in GEOMETRY_TYPES]
        others = [child.tag for child in g if child.tag not in GEOMETRY_TYPES and child.tag != "userData"]
        if len(shapes) != 1:
            got = ", ".join(f"<{t}>" for t in others) or "none"
            r.problems.append(Problem(at, f"got {got}, expected one of " + ", ".join(f"<{t}>" for t in GEOMETRY_TYPES),
                                      others[0] if others else None))
            continue
        shape = shapes[0]
        params = {name: r.number(shape, f"{at}.{shape.tag}", name) for name in _GEOMETRY_ATTRIBUTES[shape.tag]}
        if shape.tag == "paramPoly3":
            prange = shape.get("pRange", "normalized")
            if prange not in ("normalized", "arcLength"):
                r.problems.append(Problem(f"{at}.paramPoly3@pRange", f"got {prange[:40]!r}, expected 'normalized' or "
                                          "'arcLength'", prange[:40]))
            params["pRange"] = prange
        length = values["length"]
        if math.isfinite(length) and not length > 0:
            r.problems.append(Problem(f"{at}@length", f"got {length:g}, expected a length > 0 m", length))
        for name in ("curvature", "curvStart", "curvEnd"):
            if name in params and abs(params[name]) > 1.0:
                r.problems.append(Problem(f"{at}.{shape.tag}@{name}", f"got {params[name]:g}, expected a curvature "
                                          "with |value| <= 1 1/m (a radius of at least 1 m)", params[name]))
        out.append(_Geometry(values["s"], values["x"], values["y"], values["hdg"], length, shape.tag, params, at))
    for a, b in zip(out, out[1:]):
        if math.isfinite(a.s) and math.isfinite(b.s) and not b.s > a.s:
            r.problems.append(Problem(f"{b.where}@s", f"s = {b.s:g} m after {a.s:g} m, expected increasing s", b.s))
    return out


# ----------------------------------------------------------------------- lanes
def _lanes(road, where: str, r: _Reader):
    """(laneOffset cubic, {lane id: width cubic}) of the first lane section."""
    lanes = road.find("lanes")
    offset = None if lanes is None else _Cubic.read(lanes.findall("laneOffset"), f"{where}.lanes.laneOffset", r)
    section = None if lanes is None else lanes.find("laneSection")
    widths = {}
    if section is None:
        return offset, widths
    at = f"{where}.lanes.laneSection[1]"
    s0 = r.number(section, at, "s", default=0.0)
    for side in ("left", "right"):
        group = section.find(side)
        for k, lane in enumerate([] if group is None else group.findall("lane")):
            here = f"{at}.{side}.lane[{k + 1}]"
            text = lane.get("id")
            if text is None or not re.fullmatch(r"[+-]?\d{1,6}", text.strip()) or \
                    (int(text) > 0) != (side == "left") or int(text) == 0:
                sign = "> 0" if side == "left" else "< 0"
                r.problems.append(Problem(f"{here}@id", f"got {text!r}, expected a whole number {sign} for a "
                                          f"{side} lane", text))
                continue
            cubic = _Cubic.read(lane.findall("width"), f"{here}.width", r, offset=s0, key="sOffset")
            if cubic is None:
                r.problems.append(Problem(here, f"lane {text} has no <width> record (lanes given by <border> are not "
                                          "read)", text))
                continue
            widths[int(text)] = cubic
    return offset, widths


def _lane_offset(lane: int, offset, widths, s, piece_s):
    """Lateral position t (m, + left) of the centre of ``lane`` (a key of ``widths``) at ``s``."""
    sign = 1 if lane > 0 else -1
    t = _curve_value(offset, s, piece_s)[0].copy()
    for k in range(1, abs(lane)):
        t += sign * widths[sign * k].at(s, piece_s)[0]
    return t + sign * 0.5 * widths[lane].at(s, piece_s)[0]


# ------------------------------------------------------------------- the road
def _choose_road(root, road_id, source: str):
    roads = root.findall("road")
    if not roads:
        raise InputError([Problem("OpenDRIVE", "expected at least one <road> element")], source)
    if road_id is None:
        if len(roads) > 1:
            ids = [road.get("id", "?") for road in roads[:20]]
            raise InputError([Problem("road_id", f"the file holds {len(roads)} roads (id {', '.join(ids)}"
                                      f"{', ...' if len(roads) > 20 else ''}): give road_id")], source)
        return roads[0]
    for road in roads:
        if road.get("id") == str(road_id):
            return road
    ids = [road.get("id", "?") for road in roads[:20]]
    raise InputError([Problem("road_id", f"got {str(road_id)!r}, expected the id of one of the roads: "
                              f"{', '.join(ids)}", road_id)], source)


def read_opendrive(path, road_id=None, lane: int | None = None, ds: float = DEFAULT_DS) -> RoadMap:
    """The road ``road_id`` (its ``id`` attribute; may be left out when the file holds one road) of the
    OpenDRIVE file ``path`` as a RoadMap sampled every ``ds`` (m), its centreline the reference line, or
    with ``lane`` (a lane id of the first lane section, + left, - right) that lane's centre line.

    Raises :class:`InputError` naming the element, attribute and value of what it cannot read.
    """
    source = str(path)[:200]
    data = read_bytes(path, "OpenDRIVE file", limits.MAX_TABLE_FILE_BYTES, where="OpenDRIVE file")
    if re.search(rb"<!(DOCTYPE|ENTITY)", data, re.IGNORECASE):  # no entity expansion ("billion laughs")
        raise InputError([Problem("OpenDRIVE file", "holds a DOCTYPE or ENTITY declaration, expected none "
                                  "(OpenDRIVE uses neither)")], source)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise InputError([Problem("OpenDRIVE file", f"not well-formed XML: {exc}")], source) from None
    if root.tag != "OpenDRIVE":
        raise InputError([Problem("OpenDRIVE file", f"the root element is <{root.tag[:40]}>, expected <OpenDRIVE>",
                                  root.tag[:40])], source)
    road = _choose_road(root, road_id, source)
    where = f"road[id={road.get('id', '?')}]"
    r = _Reader(source)
    geometries = _geometries(road, where, r)
    elevation = _Cubic.read(road.findall("elevationProfile/elevation"), f"{where}.elevationProfile.elevation", r)
    superelevation = _Cubic.read(road.findall("lateralProfile/superelevation"),
                                 f"{where}.lateralProfile.superelevation", r)
    offset, widths = _lanes(road, where, r)
    if lane is not None and not (isinstance(lane, (int, np.integer)) and not isinstance(lane, bool) and lane != 0):
        r.problems.append(Problem("lane", f"got {lane!r}, expected a lane id (a whole number, + left, - right, not 0)",
                                  lane))
    elif lane is not None and int(lane) not in widths:
        r.problems.append(Problem("lane", f"got lane {lane}, expected one of the lanes of the first lane section: "
                                  f"{sorted(widths)}", lane))
    elif lane is not None:
        sign = 1 if lane > 0 else -1
        inner = [sign * k for k in range(1, abs(int(lane))) if sign * k not in widths]
        if inner:
            r.problems.append(Problem(f"{where}.lanes.laneSection[1]", f"lane {lane} lies outside lane {inner[0]}, "
                                      "which has no width here (expected the lanes 1, 2, ... on each side)", lane))
    r.fail()
    for g in geometries:
        g.prepare(r)
    r.fail()
    starts = np.array([g.s for g in geometries])
    s_begin, s_end = starts[0], geometries[-1].s + geometries[-1].length

    def at(s, piece_s):
        """Reference-line x, y, heading, curvature, z, grade, theta at s, from the pieces that hold piece_s."""
        i = np.clip(np.searchsorted(starts, piece_s, side="right") - 1, 0, len(geometries) - 1)
        x, y, psi, kappa = (np.empty_like(s) for _ in range(4))
        for k in np.unique(i):
            rows = i == k
            x[rows], y[rows], psi[rows], kappa[rows] = geometries[k].pose(s[rows] - geometries[k].s)
        z, grade, _ = _curve_value(elevation, s, piece_s)
        theta = _curve_value(superelevation, s, piece_s)[0]
        return x, y, psi, kappa, z, grade, theta

    name = road.get("name") or f"{Path(path).stem} road {road.get('id', '')}".strip()
    if lane is None:
        s = s_begin + _uniform(s_end - s_begin, ds)
        x, y, psi, kappa, z, grade, theta = at(s, s)
        if widths:
            corridor = np.zeros_like(s)
            for sign in (1, -1):
                side = sum(w.at(s)[0] for k, w in widths.items() if k * sign > 0)
                corridor = np.maximum(corridor, 2.0 * np.asarray(side, dtype=float))
            lane_width = corridor
        else:
            lane_width = None
    else:
        lane = int(lane)

        def centre(s, piece_s):
            x, y, psi, kappa, z, grade, theta = at(s, piece_s)
            t = _lane_offset(lane, offset, widths, s, piece_s)
            n = t * np.cos(theta)
            return x - n * np.sin(psi), y + n * np.cos(psi), z + t * np.sin(theta), theta, psi

        # the lane's own arc length against the reference s, on a fine grid (chords of ds/8)
        coarse = _uniform(s_end - s_begin, ds)  # checks the station count against the limit at the given ds
        fine = s_begin + np.linspace(0.0, coarse[-1], 8 * (coarse.size - 1) + 1)
        fx, fy, _, _, fpsi = centre(fine, fine)
        dx, dy = np.diff(fx), np.diff(fy)
        along = dx * np.cos(fpsi[:-1]) + dy * np.sin(fpsi[:-1])
        if not np.all(along > 0):  # the offset curve runs backwards where the offset exceeds the radius
            k = int(np.argmax(~(along > 0)))
            raise InputError([Problem("lane", f"the centre line of lane {lane} folds over itself at s = {fine[k]:g} m "
                                      "(its offset exceeds the reference line's radius of curvature)", lane)], source)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(dx, dy))])
        sigma = _uniform(float(arc[-1]), ds)
        s = np.interp(sigma, arc, fine)
        x, y, z, theta, _ = centre(s, s)
        h = _DIFF_STEP
        xp, yp, zp, _, _ = centre(s + h, s)
        xm, ym, zm, _, _ = centre(s - h, s)
        dx, dy, ddx, ddy = (xp - xm) / (2 * h), (yp - ym) / (2 * h), (xp - 2 * x + xm) / h**2, (yp - 2 * y + ym) / h**2
        speed = np.hypot(dx, dy)
        psi = np.unwrap(np.arctan2(dy, dx))
        kappa = (dx * ddy - dy * ddx) / speed**3
        grade = (zp - zm) / (2 * h) / speed
        lane_width = widths[lane].at(s)[0]
        s = s_begin + sigma  # the lane's stations: uniform in its own length
    if lane_width is not None and not np.all(lane_width > 1e-3):
        k = int(np.argmax(~(lane_width > 1e-3)))
        raise InputError([Problem(f"{where}.lanes", f"the lane width is {lane_width[k]:g} m at s = {s[k]:g} m, "
                                  "expected more than 1 mm", float(lane_width[k]))], source)
    table = np.zeros((s.size, len(COLUMNS)))
    table[:, _COL["s"]] = s - s[0]
    for key, column in (("x", x), ("y", y), ("z", z), ("heading", psi), ("curvature", kappa), ("grade", grade),
                        ("bank", np.tan(theta))):
        table[:, _COL[key]] = column
    table[:, _COL["lane_width"]] = 3.5 if lane_width is None else lane_width
    table[:, _COL["friction_left"]] = table[:, _COL["friction_right"]] = DEFAULT_FRICTION
    table[:, _COL["heading"]] = np.unwrap(table[:, _COL["heading"]])
    try:
        return RoadMap(table, name=name)
    except InputError as exc:
        raise InputError(exc.problems, source) from None
