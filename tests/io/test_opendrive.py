"""OpenDRIVE roads written by an independent writer (scenariogeneration) read back against the closed-form
geometry the writer was asked to build, malformed files as InputErrors, and the driver on an OpenDRIVE road.

Tolerances: positions 1 mm (the brief of the reader). Heading 1e-6 rad and curvature 1e-6 1/m: the reader
evaluates each record's closed form at the station, so what is left is the rounding of the file's numbers
(the writer prints 16 digits) and the Newton inversion of the polynomials' arc length (converged to ~1e-12 m);
1e-6 rad is 1 mm of lateral offset 1 km ahead. The references here are integrated numerically (scipy quad),
not from the Fresnel integrals or the quadrature the reader uses.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from scenariogeneration import xodr

from vdlab.errors import InputError
from vdlab.io.opendrive import read_opendrive
from vdlab.io.road_files import read_road

MM = 1e-3
ANGLE = 1e-6
START = (10.0, 5.0, 0.3)  # x, y, hdg of the first record


def _write(tmp_path, geometries, name="road", start=START, elevation=(), superelevation=(), left=1, right=1,
           width=3.5):
    road = xodr.create_road(geometries, id=1, left_lanes=left, right_lanes=right, lane_width=width)
    pv = road.planview
    pv.x_start, pv.y_start, pv.h_start = start
    pv.present_x, pv.present_y, pv.present_h = start
    for record in elevation:
        road.add_elevation(*record)
    for record in superelevation:
        road.add_superelevation(*record)
    odr = xodr.OpenDrive(name)
    odr.add_road(road)
    odr.adjust_roads_and_lanes()
    path = tmp_path / f"{name}.xodr"
    odr.write_xml(str(path))
    return path


def _curvature_path(s, k0, c, start=START):
    """x, y, heading of the curve kappa = k0 + c s from ``start``, by quadrature of (cos psi, sin psi)."""
    x0, y0, h0 = start
    psi = lambda t: h0 + k0 * t + 0.5 * c * t * t  # noqa: E731
    x = x0 + quad(lambda t: math.cos(psi(t)), 0.0, s, epsabs=1e-12, epsrel=1e-12)[0]
    y = y0 + quad(lambda t: math.sin(psi(t)), 0.0, s, epsabs=1e-12, epsrel=1e-12)[0]
    return x, y, psi(s)


def _check_stations(road, expected, samples, kappa_rate=0.0):
    """The map's stations and its look-up between them against ``expected(s) -> x, y, psi, kappa``; the
    heading between stations is interpolated linearly, off by at most |dkappa/ds| ds^2 / 8."""
    for s in samples:
        x, y, psi, kappa = expected(s)
        X, Y, _ = road.centreline(np.array([s]))
        assert math.hypot(X[0] - x, Y[0] - y) < MM, s
        assert road.heading(np.array([s]))[0] == pytest.approx(psi, abs=ANGLE + kappa_rate * road.ds**2 / 8), s
        k = int(round(s / road.ds))
        row = road.stations[k]
        x, y, psi, kappa = expected(row[0])
        assert math.hypot(row[1] - x, row[2] - y) < MM and abs(row[4] - psi) < ANGLE and abs(row[5] - kappa) < ANGLE


def test_straight_and_lane_centres(tmp_path):
    path = _write(tmp_path, [xodr.Line(100.0)], left=2, right=1, width=3.25)
    road = read_opendrive(path)
    x0, y0, h = START
    assert road.length == pytest.approx(100.0, abs=1e-9)
    _check_stations(road, lambda s: (x0 + s * math.cos(h), y0 + s * math.sin(h), h, 0.0), [0.0, 33.3, 77.7, 100.0])
    assert np.allclose(road.column("lane_width"), 2 * 2 * 3.25)  # the corridor of the wider (left) side
    for lane, t in ((1, 1.625), (2, 4.875), (-1, -1.625)):
        centre = read_opendrive(path, lane=lane)
        assert centre.length == pytest.approx(100.0, abs=1e-6)
        x, y, _ = centre.centreline(np.array([0.0, 50.0]))
        assert np.hypot(x - (x0 - t * math.sin(h) + np.array([0, 50]) * math.cos(h)),
                        y - (y0 + t * math.cos(h) + np.array([0, 50]) * math.sin(h))).max() < MM
        assert np.allclose(centre.column("lane_width"), 3.25)
    assert read_road(path).length == road.length  # the road-file reader dispatches .xodr here


def test_arc_and_its_inner_lane(tmp_path):
    k = 0.02
    path = _write(tmp_path, [xodr.Arc(k, length=120.0)])
    road = read_opendrive(path)
    x0, y0, h = START

    def arc(s):
        return x0 + (math.sin(h + k * s) - math.sin(h)) / k, y0 - (math.cos(h + k * s) - math.cos(h)) / k, h + k * s, k

    _check_stations(road, arc, [0.0, 0.13, 60.07, 119.9])
    inner = read_opendrive(path, lane=1)  # the left lane's centre: radius 50 - 1.75 m, the same angle
    assert inner.length == pytest.approx((1 / k - 1.75) * 120.0 * k, abs=MM)
    assert np.allclose(inner.column("curvature"), 1 / (1 / k - 1.75), atol=ANGLE)


def test_clothoid_chained_after_a_line(tmp_path):
    k0, k1, length = 0.0, 0.025, 80.0
    path = _write(tmp_path, [xodr.Line(20.0), xodr.Spiral(k0, k1, length=length)])
    road = read_opendrive(path)
    x0, y0, h = START
    c = (k1 - k0) / length
    x1, y1 = x0 + 20.0 * math.cos(h), y0 + 20.0 * math.sin(h)

    def expected(s):
        if s < 20.0:
            return x0 + s * math.cos(h), y0 + s * math.sin(h), h, 0.0
        x, y, psi = _curvature_path(s - 20.0, k0, c, (x1, y1, h))
        return x, y, psi, k0 + c * (s - 20.0)

    _check_stations(road, expected, [10.0, 20.3, 55.5, 99.0, 100.0], kappa_rate=c)


def test_param_poly3_both_ranges(tmp_path):
    a_u, b_u, c_u, d_u, a_v, b_v, c_v, d_v = 0.0, 40.0, -2.0, 1.0, 0.0, 0.0, 8.0, -3.0
    u = lambda p: a_u + p * (b_u + p * (c_u + p * d_u))  # noqa: E731
    v = lambda p: a_v + p * (b_v + p * (c_v + p * d_v))  # noqa: E731
    du = lambda p: b_u + p * (2 * c_u + 3 * d_u * p)  # noqa: E731
    dv = lambda p: b_v + p * (2 * c_v + 3 * d_v * p)  # noqa: E731
    speed = lambda p: math.hypot(du(p), dv(p))  # noqa: E731
    length = quad(speed, 0.0, 1.0, epsabs=1e-12)[0]
    path = _write(tmp_path, [xodr.ParamPoly3(a_u, b_u, c_u, d_u, a_v, b_v, c_v, d_v, prange="normalized",
                                             length=length)])
    road = read_opendrive(path)
    x0, y0, h = START
    assert road.length == pytest.approx(length, abs=1e-9)

    def expected(s):
        p = brentq(lambda q: quad(speed, 0.0, q, epsabs=1e-13)[0] - s, 0.0, 1.0, xtol=1e-14)
        ddu, ddv = 2 * c_u + 6 * d_u * p, 2 * c_v + 6 * d_v * p
        return (x0 + u(p) * math.cos(h) - v(p) * math.sin(h), y0 + u(p) * math.sin(h) + v(p) * math.cos(h),
                h + math.atan2(dv(p), du(p)), (du(p) * ddv - dv(p) * ddu) / speed(p) ** 3)

    # |dkappa/ds| <= 3.1e-4 1/m^2 on this curve
    _check_stations(road, expected, [0.0, 5.1, 20.0, length * 0.77, length], kappa_rate=4e-4)
    # pRange arcLength: p runs over [0, length] (u = p, v = 0.002 p^2: the curve is 2.7 mm longer than the
    # file's length of 10 m, within the reader's 0.1 % check)
    path = _write(tmp_path, [xodr.ParamPoly3(0, 1, 0, 0, 0, 0, 0.002, 0, prange="arcLength", length=10.0)], "arc")
    road = read_opendrive(path)
    end = quad(lambda p: math.hypot(1.0, 0.004 * p), 0, 10.0, epsabs=1e-13)[0]
    x, y, _ = road.centreline(np.array([road.length]))
    assert road.length == pytest.approx(10.0)
    # the record's end is p = 10: the stations scale the curve's length to the file's
    assert math.hypot(x[0] - (x0 + 10.0 * math.cos(h) - 0.2 * math.sin(h)),
                      y[0] - (y0 + 10.0 * math.sin(h) + 0.2 * math.cos(h))) < MM
    assert 0.0 < end - 10.0 < 1e-3 * 10.0


def test_poly3(tmp_path):
    # v = 0.01 u^2 (poly3: u is the record's local x, not its arc length) to u = 30 m, hand-written
    length = quad(lambda u: math.hypot(1.0, 0.02 * u), 0.0, 30.0, epsabs=1e-13)[0]
    path = tmp_path / "poly3.xodr"
    path.write_text(MINIMAL.format(geometry=f'<geometry s="0" x="10" y="5" hdg="0.3" length="{length!r}">'
                                   '<poly3 a="0" b="0" c="0.01" d="0"/></geometry>', more=""))
    road = read_opendrive(path)
    x, y, _ = road.centreline(np.array([road.length]))
    assert math.hypot(x[0] - (10 + 30 * math.cos(0.3) - 9 * math.sin(0.3)),
                      y[0] - (5 + 30 * math.sin(0.3) + 9 * math.cos(0.3))) < MM
    assert road.heading(np.array([road.length]))[0] == pytest.approx(0.3 + math.atan(0.6), abs=ANGLE)
    assert road.curvature(np.array([road.length]))[0] == pytest.approx(0.02 / 1.36**1.5, abs=ANGLE)


def test_elevation_and_superelevation(tmp_path):
    path = _write(tmp_path, [xodr.Line(100.0)],
                  elevation=[(0.0, 2.0, 0.03, 1e-4, -2e-6), (50.0, 3.75, 0.025, -1e-4, 1e-6)],
                  superelevation=[(0.0, 0.0, 0.001, 0.0, 0.0), (60.0, 0.06, 0.0, -1e-5, 0.0)])
    road = read_opendrive(path)
    for s in (0.0, 25.25, 49.75, 50.0, 72.0, 100.0):  # stations (ds = 0.25 m)
        if s < 50.0:
            z, g = 2.0 + 0.03 * s + 1e-4 * s**2 - 2e-6 * s**3, 0.03 + 2e-4 * s - 6e-6 * s**2
        else:
            u = s - 50.0
            z, g = 3.75 + 0.025 * u - 1e-4 * u**2 + 1e-6 * u**3, 0.025 - 2e-4 * u + 3e-6 * u**2
        theta = 0.001 * s if s < 60.0 else 0.06 - 1e-5 * (s - 60.0) ** 2
        k = int(round(s / road.ds))
        assert road.stations[k, 0] == pytest.approx(s, abs=1e-9)
        assert road.stations[k, 3] == pytest.approx(z, abs=MM)
        assert road.grade(np.array([s]))[0] == pytest.approx(g, abs=1e-9)
        assert road.bank(np.array([s]))[0] == pytest.approx(math.tan(theta), abs=1e-9)
    right = read_opendrive(path, lane=-1)  # its centre 1.75 m right: lower by 1.75 sin(theta)
    theta = 0.06 - 1e-5 * 20.0**2
    k = int(np.argmin(np.abs(right.column("s") - 80.0)))
    z80 = 3.75 + 0.025 * 30 - 1e-4 * 900 + 1e-6 * 27000
    assert right.column("z")[k] == pytest.approx(z80 - 1.75 * math.sin(theta), abs=2 * MM)  # s off by < 1 cm


MINIMAL = ('<OpenDRIVE><header/><road id="1" length="10"><planView>{geometry}</planView>'
           '<lanes><laneSection s="0"><right><lane id="-1"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane>'
           '</right></laneSection></lanes></road>{more}</OpenDRIVE>')
LINE = '<geometry s="0" x="0" y="0" hdg="0" length="10"><line/></geometry>'


@pytest.mark.parametrize("geometry, more, kwargs, fragment", [
    ('<geometry s="0" x="0" y="0" length="10"><line/></geometry>', "", {},
     "road[id=1].planView.geometry[1]@hdg: missing attribute 'hdg' of <geometry>"),
    ('<geometry s="0" x="0" y="0" hdg="0" length="ten"><line/></geometry>', "", {},
     "geometry[1]@length: got 'ten', expected a finite number"),
    ('<geometry s="0" x="0" y="0" hdg="0" length="10"><arc curvature="nan"/></geometry>', "", {},
     "geometry[1].arc@curvature: got 'nan'"),
    ('<geometry s="0" x="0" y="0" hdg="0" length="10"><spiralx curvStart="0"/></geometry>', "", {},
     "got <spiralx>, expected one of <line>, <arc>, <spiral>, <poly3>, <paramPoly3>"),
    ('<geometry s="0" x="0" y="0" hdg="0" length="10"><paramPoly3 aU="0" bU="1" cU="0" dU="0" aV="0" bV="0" '
     'cV="0" dV="0" pRange="meters"/></geometry>', "", {}, "@pRange: got 'meters'"),
    (LINE, '<road id="2"><planView>' + LINE + '</planView></road>', {}, "holds 2 roads (id 1, 2): give road_id"),
    (LINE, "", {"road_id": 7}, "road_id: got '7', expected the id of one of the roads: 1"),
    (LINE, "", {"lane": 2}, "got lane 2, expected one of the lanes of the first lane section: [-1]"),
    ('<geometry s="0" x="0" y="0" hdg="0" length="3"><arc curvature="-0.9"/></geometry>', "", {"lane": -1},
     "lane: the centre line of lane -1 folds over itself at s = 0 m"),  # 1.75 m right of a 1.11 m radius
    (LINE + '<geometry s="0" x="10" y="0" hdg="0" length="10"><line/></geometry>', "", {},
     "geometry[2]@s: s = 0 m after 0 m, expected increasing s"),
])
def test_malformed_files_name_the_element(tmp_path, geometry, more, kwargs, fragment):
    path = tmp_path / "bad.xodr"
    path.write_text(MINIMAL.format(geometry=geometry, more=more))
    with pytest.raises(InputError) as info:
        read_opendrive(path, **kwargs)
    assert fragment in str(info.value)


def test_not_xml_and_entities_are_refused(tmp_path):
    path = tmp_path / "bad.xodr"
    path.write_text("<OpenDRIVE><road>")
    with pytest.raises(InputError, match="not well-formed XML"):
        read_opendrive(path)
    path.write_text('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]><OpenDRIVE/>')
    with pytest.raises(InputError, match="DOCTYPE or ENTITY"):
        read_opendrive(path)


def test_driver_follows_an_opendrive_arc(tmp_path, car):
    import vdlab
    from vdlab.maneuvers.closed_loop import ClosedLoop

    path = _write(tmp_path, [xodr.Line(20.0), xodr.Arc(1 / 80.0, length=120.0)], start=(0.0, 0.0, 0.0))
    road = read_opendrive(path)
    run = vdlab.simulate(car, ClosedLoop(path=road, speed="40 km/h", duration="6 s"))
    df = run.df
    assert run.stop_reason == "end"  # not "left the road": 6 s at 11.1 m/s, 47 m of it on the arc
    assert df.x.iloc[-1] > 45.0 and df.y.iloc[-1] > 10.0  # well into the left turn
    # the preview driver's transient at the curvature step (line to arc) stays inside the 3.5 m lane, and it
    # has settled to 0.15 m at the end (0.08 m measured)
    assert np.max(np.abs(df.lateral_deviation)) < 0.5
    assert abs(df.lateral_deviation.iloc[-1]) < 0.15


def test_road_id_picks_one_of_several(tmp_path):
    path = tmp_path / "two.xodr"
    second = ('<road id="b7"><planView><geometry s="0" x="0" y="0" hdg="0" length="25"><line/></geometry>'
              '</planView></road>')
    path.write_text(MINIMAL.format(geometry=LINE, more=second))
    assert read_opendrive(path, road_id="b7").length == pytest.approx(25.0)
    assert read_opendrive(path, road_id=1).length == pytest.approx(10.0)


def test_a_lane_needs_the_lanes_inside_it(tmp_path):
    path = tmp_path / "gap.xodr"
    path.write_text(MINIMAL.format(geometry=LINE, more="").replace('id="-1"', 'id="-2"'))  # no lane -1
    with pytest.raises(InputError, match="lane -2 lies outside lane -1, which has no width here"):
        read_opendrive(path, lane=-2)
    assert read_opendrive(path).column("lane_width")[0] == pytest.approx(7.0)  # the reference line's corridor
