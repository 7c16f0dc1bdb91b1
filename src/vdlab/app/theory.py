"""Screen 5, theory: performance diagram, braking-force distribution, lateral limits and ride for the
vehicle of this tab, computed by :mod:`vdlab.analysis` (the app only draws and tabulates).

Each part is computed on its own: a calculator that fails or is missing shows
its message and leaves the other parts intact. The fields read a plain number
in the unit shown beside them, or a value with a unit (``0.8``, ``150 m``,
``5 deg``); a value that is not one, or out of its range, is refused at the
field with the reason, and nothing is computed until it is fixed. Every result
says what it includes: each grade what limits it, the stopping distance its
reaction and build-up times and whether the wheels lock or ABS holds the peak.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
from dash import Input, Output, State, dcc, html, no_update

from vdlab.app import common, files
from vdlab.app import help as help_screen
from vdlab.errors import InputError

TITLE = "Theory"
G = 9.81
ROAD_CLASSES = tuple("ABCDEFGH")  # ISO 8608 road classes
STOP_SPEED = 100 / 3.6  # m/s: the stopping distance is given from 100 km/h
# the fields: id -> (label, SI unit, default text, low, high, whether low itself is allowed)
FIELDS = {
    "theory-friction": ("friction μ", "1", "1.0", 0.0, 3.0, False),
    "theory-radius": ("curve radius", "m", "100", 0.0, 1e5, False),
    "theory-bank": ("bank angle", "rad", "0", -math.radians(45), math.radians(45), True),
    "theory-speed": ("ride speed", "m/s", "80", 0.0, 100.0, False),
}

FIELD_HELP = {
    "theory-friction": "Tire-road friction coefficient for the braking and lateral limits (1 dry asphalt, 0.5 wet, "
                       "0.1 ice).",
    "theory-radius": "Radius of the curve of the skid and rollover speeds.",
    "theory-bank": "Superelevation of the curve (positive raises its outer edge).",
    "theory-speed": "Speed over the random road of the ride comfort results.",
}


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
        rows += grade_rows(perf.max_gradient(vehicle, friction=friction)[0], friction)
    except Exception as exc:
        rows.append(("maximum grade", f"not computed: {type(exc).__name__}: {exc}", ""))
    try:
        run = perf.acceleration_run(vehicle, friction=friction)
        rows.append(("0-100 km/h", common.fmt(run.time_to_target, 4), "s"))
    except Exception as exc:
        rows.append(("0-100 km/h", f"not computed: {type(exc).__name__}: {exc}", ""))
    return html.Div([dcc.Graph(figure=fig, id="theory-performance-plot"), _table(rows)])


def grade_rows(limit, friction: float) -> list[tuple[str, str, str]]:
    """The grades of one gear, each labelled with what limits it (:class:`~vdlab.analysis.performance.GradeLimit`):
    the engine's, the driven axle's adhesion, and the climbable one (the lower) with its limit named."""
    engine = f"grade the engine holds in gear {limit.gear} (at {common.fmt(limit.speed * 3.6, 4)} km/h)"
    adhesion = f"grade the driven axle's adhesion holds (μ = {friction:g})"
    which = "the engine" if limit.limited_by == "engine" else f"adhesion (μ = {friction:g})"
    return [(engine, common.fmt(100 * limit.engine_grade, 4), "%"),
            (adhesion, common.fmt(100 * limit.adhesion_grade, 4), "%"),
            (f"climbable grade in gear {limit.gear}, limited by {which}", common.fmt(100 * limit.grade, 4), "%")]


def stopping_rows(vehicle, friction: float) -> list[tuple[str, str, str]]:
    """The stopping distance from 100 km/h as the calculator splits it (reaction, build-up, full braking), saying
    what it includes: its reaction and build-up times, and braking at the first axle's lock (no ABS); beside
    it the same stop at μ g, as an ideal ABS holds the peak friction on both axles."""
    import inspect

    from vdlab.analysis import braking as br

    defaults = inspect.signature(br.stopping_distance_on).parameters  # the calculator's own times
    reaction_s, build_s = (float(defaults[k].default) for k in ("reaction_time", "build_up_time"))
    locked = br.stopping_distance_on(vehicle, STOP_SPEED, friction, reaction_s, build_s)
    ideal = br.stopping_distance(STOP_SPEED, friction * G, reaction_s, build_s)
    z = common.fmt(locked.deceleration / G, 3)
    return [(f"stopping distance from 100 km/h, no ABS: braking at the first axle's lock ({z} g), with "
             f"{reaction_s:g} s reaction and {build_s:g} s brake build-up", common.fmt(locked.total, 4), "m"),
            (f"  reaction ({reaction_s:g} s at 100 km/h)", common.fmt(locked.reaction, 4), "m"),
            (f"  brake build-up ({build_s:g} s)", common.fmt(locked.build_up, 4), "m"),
            (f"  full braking at {z} g", common.fmt(locked.full_braking, 4), "m"),
            (f"stopping distance from 100 km/h, ideal ABS ({friction:g} g), same reaction and build-up",
             common.fmt(ideal.total, 4), "m")]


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
        rows += stopping_rows(vehicle, friction)
    except Exception as exc:
        rows.append(("stopping distance", f"not computed: {type(exc).__name__}: {exc}", ""))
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


def field_value(key: str, text) -> tuple[float | None, str | None]:
    """(SI value, None) of a theory field, or (None, why not): a plain number is in the unit shown beside the
    field, a value with a unit is converted (:func:`vdlab.app.specs.to_change`, :func:`vdlab.units.to_si`)."""
    from vdlab.units import UnitError, to_si

    label, unit, _, low, high, low_ok = FIELDS[key]
    shown, factor = common.display(unit, key)
    if text is None or (isinstance(text, str) and not text.strip()):
        return None, f"{label}: a value is required (e.g. {FIELDS[key][2]} {shown})".replace(" )", ")")
    try:
        value = to_si(common.to_change(text, unit, key), unit)
    except (InputError, UnitError) as exc:
        message = exc.problems[0].message if isinstance(exc, InputError) and exc.problems else str(exc)
        return None, f"{label}: {message}"
    if not (low <= value <= high) or (value == low and not low_ok):
        bound = "at least" if low_ok else "more than"
        return None, (f"{label}: got {common.fmt(value * factor)} {shown}".rstrip() +
                      f", expected {bound} {common.fmt(low * factor)} and at most {common.fmt(high * factor)} "
                      f"{shown}".rstrip())
    return value, None


def layout() -> html.Div:
    def field(key, label, value, unit):
        return html.Span([html.Label(label, htmlFor=key), " ", dcc.Input(id=key, type="text", value=value,
                                                                         debounce=True, size="6"), f" {unit} ",
                          help_screen.tip(FIELD_HELP[key], key)], className="field-with-help",
                         style={"whiteSpace": "nowrap"})

    fields = [field(key, label, default, common.display(unit, key)[0]) for key, (label, unit, default, *_)
              in FIELDS.items()]
    return html.Div([
        html.Div([*fields,
                  html.Label("road class", htmlFor="theory-road"),
                  dcc.Dropdown(id="theory-road", options=list(ROAD_CLASSES), value="C", clearable=False,
                               style={"width": "80px"})], className="toolbar"),
        html.Div(id="theory-errors", className="general-errors"),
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
        Output("theory-errors", "children"),
        Input("vehicle-store", "data"),
        Input("theory-friction", "value"),
        Input("theory-radius", "value"),
        Input("theory-bank", "value"),
        Input("theory-speed", "value"),
        Input("theory-road", "value"),
        State("session-id", "data"),
    )
    def compute(_store, friction, radius, bank, speed, road, session_id):
        session = sessions.require(session_id)
        vehicle = session.vehicle
        read = {key: field_value(key, text) for key, text in zip(FIELDS, (friction, radius, bank, speed))}
        problems = [why for _, why in read.values() if why]
        if problems:  # nothing is computed from a value that is not one: the parts keep what they showed
            return (no_update, no_update, no_update, no_update, no_update,
                    html.Div([html.B("not computed: fix the field(s); the results below are still those of the "
                                     "last values that read"), common.error_list(problems)],
                             className="error-box", id="theory-error-box"))
        mu, r, b, v = (read[k][0] for k in FIELDS)
        road = road if isinstance(road, str) and road in ROAD_CLASSES else "C"
        return ([html.B(vehicle.name), html.Span(f" ({files.scrub(vehicle.source)})", className="muted"),
                 f" — μ = {mu:g}"],
                _guard(performance, vehicle, mu), _guard(braking, vehicle, mu),
                _guard(lateral, vehicle, mu, r, math.degrees(b)),
                _guard(ride, vehicle, v * 3.6, road), None)
