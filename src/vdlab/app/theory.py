"""Screen 5, theory: performance diagram, braking-force distribution, lateral limits and ride for the
vehicle of this tab, computed by :mod:`vdlab.analysis` (the app only draws and tabulates).

Each part is computed on its own: a calculator that fails or is missing shows
its message and leaves the other parts intact.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
from dash import Input, Output, State, dcc, html

from vdlab.app import common
from vdlab.app import help as help_screen
from vdlab.errors import InputError

TITLE = "Theory"
G = 9.81
ROAD_CLASSES = tuple("ABCDEFGH")  # ISO 8608 road classes


def _table(rows) -> html.Table:
    return html.Table([html.Tbody([html.Tr([html.Td(k), html.Td(v, className="num"), html.Td(u)])
                                   for k, v, u in rows])], className="derived-table")


def _guard(fn, *args):
    try:
        return fn(*args)
    except ImportError as exc:
        return html.Div(common.note(f"not available yet ({exc})", "warning"))
    except InputError as exc:
        return html.Div(common.note(str(exc), "error"))
    except Exception as exc:  # one calculator's failure must not hide the others
        return html.Div(common.note(f"{type(exc).__name__}: {exc}", "error"))


def performance(vehicle, friction: float):
    from vdlab.analysis import performance as perf

    d = perf.performance_diagram(vehicle, friction=friction)
    v_kmh = np.asarray(d.speed) * 3.6
    fig = go.Figure()
    for k, row in enumerate(np.atleast_2d(d.tractive_force), start=1):
        fig.add_scatter(x=v_kmh, y=np.asarray(row) / 1e3, name=f"gear {k}", mode="lines")
    for grade, row in zip(d.grades, np.atleast_2d(d.resistance)):
        fig.add_scatter(x=v_kmh, y=np.asarray(row) / 1e3, name=f"resistance {100 * grade:.0f} %", mode="lines",
                        line=dict(dash="dash"))
    fig.add_hline(y=d.adhesion_limit / 1e3, line_dash="dot", annotation_text=f"adhesion limit μ = {d.friction:g}")
    fig.update_layout(title="Performance diagram", xaxis_title="speed [km/h]", yaxis_title="force [kN]",
                      height=420, margin=dict(l=60, r=10, t=40, b=40))
    vmax = perf.max_speed(vehicle)
    rows = [("maximum speed", common.fmt(vmax.speed * 3.6, 4), "km/h"), ("in gear", str(vmax.gear), ""),
            ("limited by", vmax.limited_by, "")]
    try:
        grades = perf.max_gradient(vehicle, friction=friction)
        first = grades[0]
        rows.append(("maximum grade in 1st gear", common.fmt(100 * first.grade, 4), "%"))
        rows.append(("  limited by", first.limited_by, ""))
    except Exception:
        pass
    try:
        run = perf.acceleration_run(vehicle, friction=friction)
        rows.append(("0-100 km/h", common.fmt(run.time_to_target, 4), "s"))
    except Exception:
        pass
    return html.Div([dcc.Graph(figure=fig, id="theory-performance-plot"), _table(rows)])


def braking(vehicle, friction: float):
    from vdlab.analysis import braking as br

    geo = br.BrakingGeometry.from_vehicle(vehicle)
    brakes = br.installed_brakes(vehicle)
    z = np.linspace(0.0, 1.2, 121)
    front, rear = br.ideal_brake_forces(geo, z)
    fig = go.Figure()
    fig.add_scatter(x=np.asarray(front) / 1e3, y=np.asarray(rear) / 1e3, name="ideal distribution", mode="lines")
    pedal = np.linspace(0.0, 1.0, 101)
    f_inst, r_inst = brakes.forces(pedal)
    fig.add_scatter(x=np.asarray(f_inst) / 1e3, y=np.asarray(r_inst) / 1e3, name="installed", mode="lines")
    fb = np.linspace(0.0, float(np.max(front)), 50)
    fig.add_scatter(x=fb / 1e3, y=np.asarray(br.front_lock_line(geo, friction, fb)) / 1e3,
                    name=f"front lock μ = {friction:g}", mode="lines", line=dict(dash="dot"))
    fig.add_scatter(x=fb / 1e3, y=np.asarray(br.rear_lock_line(geo, friction, fb)) / 1e3,
                    name=f"rear lock μ = {friction:g}", mode="lines", line=dict(dash="dot"))
    top = float(np.max(rear)) * 1.3 / 1e3
    fig.update_layout(title="Braking-force distribution", xaxis_title="front brake force Fbf [kN]",
                      yaxis_title="rear brake force Fbr [kN]", yaxis_range=[0, top], height=420,
                      margin=dict(l=60, r=10, t=40, b=40))
    order = br.lock_order(geo, brakes, friction)
    crit = br.critical_decelerations(geo, brakes)
    rows = [(f"first to lock on μ = {friction:g}", order.first.axle, ""),
            ("  at deceleration", common.fmt(order.first.deceleration, 4), "g"),
            ("braking efficiency", common.fmt(order.efficiency, 4), ""),
            ("critical deceleration(s)", ", ".join(common.fmt(c, 4) for c in crit) or "none", "g")]
    try:
        stop = br.stopping_distance_on(vehicle, 100 / 3.6, friction)
        rows.append(("stopping distance from 100 km/h", common.fmt(stop.total, 4), "m"))
    except Exception:
        pass
    return html.Div([dcc.Graph(figure=fig, id="theory-braking-plot"), _table(rows)])


def lateral(vehicle, friction: float, radius: float, bank_deg: float):
    from vdlab.analysis import lateral as lat

    limits = lat.curve_limits(vehicle, radius, friction, math.radians(bank_deg))
    rows = [("skid speed", common.fmt(limits.skid_speed * 3.6, 4), "km/h"),
            ("rollover speed", common.fmt(limits.rollover_speed * 3.6, 4), "km/h"),
            ("static stability factor t/(2h)", common.fmt(limits.static_stability_factor, 4), ""),
            ("limited by", limits.limited_by, "")]
    try:
        model = lat.bicycle_model(vehicle)
        gradient = lat.understeer_gradient(model)
        rows.append(("understeer gradient", common.fmt(lat.understeer_deg_per_g(gradient), 4), "deg/g"))
        ch = lat.characteristic_speed(model)
        rows.append((f"{ch.kind} speed", common.fmt(ch.speed * 3.6, 4), "km/h"))
    except Exception as exc:
        rows.append(("bicycle model", f"{type(exc).__name__}: {exc}", ""))
    return _table(rows)


def ride(vehicle, speed_kmh: float, road_class: str):
    from vdlab.analysis import vertical as vert

    rows = []
    for axle in ("front", "rear"):
        qc = vert.quarter_car(vehicle, axle)
        modes = vert.quarter_car_modes(qc)
        rows += [(f"{axle}: body frequency", common.fmt(modes.body_frequency, 4), "Hz"),
                 (f"{axle}: body damping ratio", common.fmt(modes.body_damping_ratio, 3), ""),
                 (f"{axle}: wheel-hop frequency", common.fmt(modes.wheel_hop_frequency, 4), "Hz")]
        comfort = vert.ride_comfort(qc, speed_kmh / 3.6, road_class=road_class)
        rows += [(f"{axle}: weighted rms acceleration (ISO 2631-1 Wk), road {comfort.road_class}",
                  common.fmt(comfort.weighted_rms_acceleration, 3), "m/s^2"),
                 (f"{axle}: comfort", ", ".join(comfort.comfort), "")]
    pb = vert.pitch_bounce(vehicle)
    rows += [("bounce frequency", common.fmt(pb.bounce_frequency, 4), "Hz"),
             ("pitch frequency", common.fmt(pb.pitch_frequency, 4), "Hz")]
    return _table(rows)


def _number(text, default: float) -> float:
    """A field's number; the default for a blank, long or unreadable one (the theory fields take plain numbers)."""
    if isinstance(text, bool) or not isinstance(text, (int, float, str)) or len(str(text)) > 32:
        return default
    try:
        value = float(text)
        return value if math.isfinite(value) else default
    except (TypeError, ValueError, OverflowError):
        return default


def layout() -> html.Div:
    def field(key, label, value, unit, doc):
        return html.Span([html.Label(label, htmlFor=key), dcc.Input(id=key, type="text", value=value,
                                                                    debounce=True, size="6"), f" {unit} ",
                          help_screen.tip(doc, key)], className="field-with-help")

    return html.Div([
        html.Div([field("theory-friction", "friction μ", "1.0", "", "Tire-road friction coefficient for the "
                        "braking and lateral limits (1 dry asphalt, 0.5 wet, 0.1 ice)."),
                  field("theory-radius", "curve radius", "100", "m", "Radius of the curve of the skid and rollover "
                        "speeds."),
                  field("theory-bank", "bank angle", "0", "deg", "Superelevation of the curve (positive raises its "
                        "outer edge)."),
                  field("theory-speed", "ride speed", "80", "km/h", "Speed over the random road of the ride "
                        "comfort results."),
                  html.Label("road class", htmlFor="theory-road"),
                  dcc.Dropdown(id="theory-road", options=list(ROAD_CLASSES), value="C", clearable=False,
                               style={"width": "80px"})], className="toolbar"),
        html.Div(id="theory-vehicle", className="status"),
        html.Div([html.Div([html.H4("Longitudinal performance"), html.Div(id="theory-performance")],
                           className="half"),
                  html.Div([html.H4("Braking"), html.Div(id="theory-braking")], className="half")], className="row"),
        html.Div([html.Div([html.H4("Lateral limits"), html.Div(id="theory-lateral")], className="half"),
                  html.Div([html.H4("Ride"), html.Div(id="theory-ride")], className="half")], className="row"),
    ])


def register(app, sessions) -> None:
    @app.callback(
        Output("theory-vehicle", "children"),
        Output("theory-performance", "children"),
        Output("theory-braking", "children"),
        Output("theory-lateral", "children"),
        Output("theory-ride", "children"),
        Input("vehicle-store", "data"),
        Input("theory-friction", "value"),
        Input("theory-radius", "value"),
        Input("theory-bank", "value"),
        Input("theory-speed", "value"),
        Input("theory-road", "value"),
        State("session-id", "data"),
    )
    def compute(_store, friction, radius, bank, speed, road, session_id):
        vehicle = sessions.require(session_id).vehicle
        mu = _number(friction, 1.0)
        road = road if isinstance(road, str) and road in ROAD_CLASSES else "C"
        return ([html.B(vehicle.name), f" — μ = {mu:g}"],
                _guard(performance, vehicle, mu), _guard(braking, vehicle, mu),
                _guard(lateral, vehicle, mu, _number(radius, 100.0), _number(bank, 0.0)),
                _guard(ride, vehicle, _number(speed, 80.0), road))
