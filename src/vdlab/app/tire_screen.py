"""Screen: the tires — characteristic curves of the vehicle's tires or an uploaded ``.tir`` file, and the
tire and aerodynamics theory of the vehicle.

Curves are :func:`vdlab.tires.evaluate` of the tire picked (the vehicle's
front or rear axle tire, :func:`vdlab.analysis.tire_theory.vehicle_tire`, or
an uploaded Magic Formula file): Fx(κ), Fy(α) and Mz(α) at each load and the
camber angle given, the combined-slip curves at constant slip angle with the
μ·Fz friction ellipse of each load, and the characteristic values against load
(:func:`vdlab.tires.characteristics`). The theory panels are those of
``vdlab theory tires`` and ``vdlab theory aero``.

An uploaded ``.tir`` file is parsed in memory by :func:`vdlab.io.tir.parse_tir`
and packed as a run would pack it (every problem names its line or key); it is
kept in the tab's session for this screen only (a vehicle's tire file stays a
file of the library).
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
from dash import Input, Output, State, ctx, dcc, html, no_update

from vdlab.app import common, limits, uploads
from vdlab.app import help as help_screen
from vdlab.errors import InputError, Problem

TITLE = "Tires"
SOURCES = (("front", "vehicle: front axle tire"), ("rear", "vehicle: rear axle tire"))
UPLOADED = "upload"
LOAD_FACTORS = (0.5, 1.0, 1.5)  # loads drawn by default, times the static (or nominal) load
COLORS = ("#1a56b0", "#e8590c", "#2b8a3e", "#862e9c", "#c92a2a", "#5c940d", "#0b7285", "#495057")  # per load
ELLIPSE_ALPHAS_DEG = (1.0, 2.0, 4.0, 8.0)  # slip angles of the combined-slip curves (as vdlab tire plot)
SPEEDS_KMH = (50, 100, 130, 150, 200)  # the aero table's speeds, as ``vdlab theory aero``
MAX_LOADS = 8
FIELDS = (  # (key, label, SI unit, default text, help)
    ("loads", "vertical loads", "N", "", "Loads to draw, separated by commas: numbers in N, or each with its unit "
     "('2 kN, 4 kN'). Blank: 0.5, 1 and 1.5 times the static wheel load of the axle (the nominal load FNOMIN of "
     f"an uploaded file); at most {MAX_LOADS}."),
    ("camber", "camber angle", "rad", "0", "Inclination angle γ of the wheel plane (ISO-W, positive leaning to the "
     "tire's left) for every curve, in degrees; the Magic Formula reacts to it, Dugoff and Pacejka 1989 do not."),
)


def uploaded_tire(contents, filename):
    """A TireModel from an uploaded ``.tir`` file: parsed and packed in memory, checked at its nominal load."""
    from vdlab import tires
    from vdlab.io.tir import parse_tir
    from vdlab.model.tires.common import TIRE_MF
    from vdlab.model.tires.mf61 import mf_nominal, pack_mf

    name, raw = uploads.decoded(contents, filename, "tire property file", (".tir",), field="tire file")
    problem = uploads.text_problem(raw, "tire property file")
    if problem is not None:
        raise InputError([Problem("tire file", problem, name)])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")  # as read_tir: older .tir files are Latin-1
    tir = parse_tir(text, path=name)
    p, nom = pack_mf(tir), mf_nominal(tir)
    tire = tires.TireModel(TIRE_MF, "mf", p, float(nom["UNLOADED_RADIUS"]), float(nom["FNOMIN"]),
                           float(nom["LONGVL"]), float(nom.get("INFLPRES") or nom.get("NOMPRES") or 0.0),
                           f"upload: {name}", tires.tire_side(tir))
    tires.characteristics(tire, [tire.nominal_load])  # InputError where the file leaves the model's domain
    return tire


def _plain_number(text) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def parse_loads(text) -> np.ndarray | None:
    """Loads [N] from the field (None for blank); each item a number in N or a number with its unit."""
    from vdlab.units import UnitError, to_si

    raw = limits.text_value("loads", text or "", 400).strip()
    if not raw:
        return None
    items = [x.strip() for x in raw.split(",")]
    if len(items) > MAX_LOADS or not all(items):
        raise InputError([Problem("loads", f"got {raw!r}, expected 1 to {MAX_LOADS} loads separated by commas "
                                  "(a decimal point, not a comma)", raw)])
    checked = [limits.quantity_text(f"loads[{i}]", x) for i, x in enumerate(items)]
    bare = [_plain_number(c) is not None for c in checked]
    if any(bare) and not all(bare):
        raise InputError([Problem("loads", f"got {raw!r}: some loads with a unit and some without (a decimal "
                                  "comma?); give each in N or each with its unit", raw)])
    try:
        values = np.array([_plain_number(c) if bare[0] else to_si(c, "N") for c in checked], dtype=float)
    except UnitError as exc:
        raise InputError([Problem("loads", f"{exc}; expected loads in N", raw)]) from None
    if not np.all(np.isfinite(values)) or np.any(values <= 0) or np.any(values > 1e6):
        raise InputError([Problem("loads", f"got {raw!r}, expected loads greater than 0 N (and at most 1000 kN)",
                                  raw)])
    return values


def parse_camber(text) -> float:
    value = common.to_change(text if (text or "").strip() else "0", "rad", "camber")
    from vdlab.units import UnitError, to_si

    try:
        gamma = to_si(value, "rad")
    except UnitError as exc:
        raise InputError([Problem("camber", f"{exc}; expected an angle in deg", text)]) from None
    if not math.isfinite(gamma) or abs(gamma) > math.radians(15.0):
        raise InputError([Problem("camber", f"got {text!r}, expected a camber angle within ±15 deg", text)])
    return gamma


def tire_of(session, source: str):
    """(TireModel, its default load [N], label) of the source picked."""
    from vdlab.analysis.tire_theory import vehicle_tire

    vehicle = session.vehicle
    if source == UPLOADED:
        tire = session.uploads.get("tire")
        if tire is None:
            raise InputError([Problem("tire file", "no tire file uploaded yet: upload a .tir file first")])
        return tire, tire.nominal_load, tire.source
    wheel = "rl" if source == "rear" else "fl"
    static = float(vehicle.derived.static_wheel_loads[0 if wheel == "fl" else 2])
    tire = vehicle_tire(vehicle, wheel)
    return tire, static, f"{vehicle.name}, {source} axle ({tire.name})"


def _figure(title, xlabel, ylabel, height=320) -> go.Figure:
    fig = go.Figure()
    fig.update_layout(title=title, height=height, margin=dict(l=60, r=10, t=40, b=40), legend=dict(font_size=11))
    fig.update_xaxes(title=xlabel, zeroline=True)
    fig.update_yaxes(title=ylabel, zeroline=True)
    return fig


def curve_figures(tire, loads, gamma: float, label: str) -> tuple[go.Figure, go.Figure, go.Figure, go.Figure]:
    """Fx(κ), Fy(α), Mz(α) at each load, and the combined-slip curves with the friction ellipses."""
    from vdlab import tires

    kappa = np.linspace(-1.0, 1.0, 401)
    alpha_deg = np.linspace(-20.0, 20.0, 401)
    alpha = np.radians(alpha_deg)
    cam = f"γ = {math.degrees(gamma):.3g}°"
    fx = _figure(f"Fx(κ) at α = 0, {cam}", "longitudinal slip κ [-]", "Fx [kN]")
    fy = _figure(f"Fy(α) at κ = 0, {cam}", "slip angle α [deg]", "Fy [kN]")
    mz = _figure(f"Mz(α) at κ = 0, {cam}", "slip angle α [deg]", "Mz [N·m]")
    ellipse = _figure(f"combined slip and friction ellipse μ·Fz, {cam}", "Fx [kN]", "Fy [kN]", height=460)
    ch = tires.characteristics(tire, loads)
    theta = np.linspace(0.0, 2.0 * math.pi, 181)
    for i, fz in enumerate(loads):
        name = f"Fz = {fz / 1e3:.3g} kN"
        color = COLORS[i % len(COLORS)]
        fx.add_scatter(x=kappa, y=tires.evaluate(tire, fz, kappa, 0.0, gamma).fx / 1e3, name=name, mode="lines",
                       line=dict(color=color))
        lateral = tires.evaluate(tire, fz, 0.0, alpha, gamma)
        fy.add_scatter(x=alpha_deg, y=lateral.fy / 1e3, name=name, mode="lines", line=dict(color=color))
        mz.add_scatter(x=alpha_deg, y=lateral.mz, name=name, mode="lines", line=dict(color=color))
        group = f"load{i}"
        for a, dash in zip(ELLIPSE_ALPHAS_DEG, ("solid", "dash", "dashdot", "longdash")):
            r = tires.evaluate(tire, fz, kappa, math.radians(a), gamma)
            ellipse.add_scatter(x=r.fx / 1e3, y=r.fy / 1e3, mode="lines", name=f"{name}, α = {a:g}°",
                                legendgroup=group, line=dict(width=1.3, color=color, dash=dash))
        ellipse.add_scatter(x=ch.mu_x[i] * fz * np.cos(theta) / 1e3, y=ch.mu_y[i] * fz * np.sin(theta) / 1e3,
                            mode="lines", line=dict(dash="dot", color=color, width=1), legendgroup=group,
                            name=f"{name}: μx·Fz, μy·Fz ellipse")
    ellipse.update_yaxes(scaleanchor="x", scaleratio=1)
    return fx, fy, mz, ellipse


def characteristics_table(tire, loads) -> html.Table:
    from vdlab import tires

    ch = tires.characteristics(tire, loads)
    head = ("Fz [N]", "peak μx", "κ at peak", "peak μy", "α at peak [deg]", "Cκ [kN/-]", "Cα [kN/rad]")
    rows = [html.Tr([html.Td(f"{f:.0f}"), html.Td(f"{ch.mu_x[i]:.3f}"), html.Td(f"{ch.kappa_peak[i]:.3f}"),
                     html.Td(f"{ch.mu_y[i]:.3f}"), html.Td(f"{math.degrees(ch.alpha_peak[i]):.2f}"),
                     html.Td(f"{ch.slip_stiffness[i] / 1e3:.1f}"),
                     html.Td(f"{ch.cornering_stiffness[i] / 1e3:.1f}")]) for i, f in enumerate(ch.loads)]
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(rows)],
                      className="tire-table", id="tire-characteristics")


def _table(head, rows, id_) -> html.Table:
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in head])),
                       html.Tbody([html.Tr([html.Td(c) for c in r]) for r in rows])], className="tire-table", id=id_)


def road_load_figure(vehicle) -> go.Figure:
    """Drag, rolling resistance and their sum against speed, force and power (``vdlab theory aero``'s figure)."""
    from plotly.subplots import make_subplots

    from vdlab.analysis import aero, resistance

    v = np.linspace(0.0, 250.0 / 3.6, 126)
    a = aero.aero_forces(vehicle, v)
    r = resistance.rolling_resistance(vehicle, v)
    fig = make_subplots(rows=1, cols=2, subplot_titles=("road loads [N]", "power absorbed [kW]"))
    for k, (name, force, power) in enumerate((("drag ½ρCxAf v²", a.drag, a.drag_power),
                                               ("rolling (f0 + fv v²) m g", r.force, r.power),
                                               ("total", a.drag + r.force, a.drag_power + r.power))):
        line = dict(color=COLORS[k] if k < 2 else "black")
        fig.add_scatter(x=v * 3.6, y=force, name=name, legendgroup=name, line=line, row=1, col=1)
        fig.add_scatter(x=v * 3.6, y=power / 1e3, name=name, legendgroup=name, showlegend=False, line=line, row=1,
                        col=2)
    if a.has_lift:
        fig.add_scatter(x=v * 3.6, y=a.lift_front, name="lift front", line=dict(dash="dot"), row=1, col=1)
        fig.add_scatter(x=v * 3.6, y=a.lift_rear, name="lift rear", line=dict(dash="dot"), row=1, col=1)
    fig.update_xaxes(title_text="speed [km/h]")
    fig.update_layout(height=320, margin=dict(l=60, r=10, t=40, b=40))
    return fig


def theory_panels(vehicle) -> list:
    """The tables of ``vdlab theory tires`` and ``vdlab theory aero`` for the vehicle."""
    from vdlab.analysis import aero, resistance, tire_theory

    out = [html.H4(f"Tires at the static loads: {vehicle.name}")]
    out.append(_table(("axle", "model", "load [N]", "Cα [N/rad]", "Cα/Fz [1/deg]", "Cκ [N]", "μx", "μy",
                       "α at peak [deg]"),
                      [(t.axle, t.model, f"{t.load:.0f}", f"{t.cornering_stiffness:.0f}",
                        f"{t.cornering_coefficient * math.pi / 180:.3f}", f"{t.slip_stiffness:.0f}",
                        f"{t.mu_x:.3f}", f"{t.mu_y:.3f}", f"{math.degrees(t.alpha_peak):.1f}")
                       for t in tire_theory.axle_tires(vehicle)], "tire-axles"))
    speeds = np.array([0, 50, 100, 150, 200]) / 3.6
    rr = resistance.rolling_resistance(vehicle, speeds)
    out += [html.H4("Rolling resistance f = f0 + fv v²"),
            _table(("speed [km/h]", "f [-]", "force [N]", "power [kW]"),
                   [(f"{s * 3.6:.0f}", f"{f:.4f}", f"{F:.0f}", f"{P / 1e3:.2f}")
                    for s, f, F, P in zip(rr.speed, rr.coefficient, rr.force, rr.power)], "tire-rolling")]
    r = vehicle.data.resistances
    a = aero.aero_forces(vehicle, np.array(SPEEDS_KMH) / 3.6)
    out += [html.H4(f"Aerodynamics (ρ = {r.air_density:g} kg/m³, Cx = {r.drag_coefficient:g}, "
                    f"Af = {r.frontal_area:g} m²)"),
            _table(("speed [km/h]", "drag [N]", "drag power [kW]", "lift front / rear [N]"),
                   [(f"{s * 3.6:.0f}", f"{D:.0f}", f"{P / 1e3:.2f}", f"{lf:.0f} / {lr:.0f}")
                    for s, D, P, lf, lr in zip(a.speed, a.drag, a.drag_power, a.lift_front, a.lift_rear)],
                   "aero-table"),
            dcc.Graph(id="tire-road-loads", figure=road_load_figure(vehicle), config={"displaylogo": False})]
    return out


def _field(key, label, unit, default, doc):
    return html.Div([
        html.Label(label, htmlFor=f"tire-{key}", className="param-label"),
        dcc.Input(id=f"tire-{key}", type="text", value=default, debounce=True, className="param-input"),
        html.Span(common.display(unit, key)[0], className="param-unit"),
        help_screen.tip(doc, f"tire-{key}"),
        html.Span("", className="param-typical"),
        html.Div(id=f"tire-{key}-error", className="param-error"),
    ], className="param-row")


def layout() -> html.Div:
    return html.Div([
        html.Div([
            html.Label("Tire", htmlFor="tire-source"),
            dcc.Dropdown(id="tire-source", options=[{"label": t, "value": k} for k, t in SOURCES], value="front",
                         clearable=False, style={"width": "300px"}),
            dcc.Upload(id="tire-upload", children=html.Button("Upload .tir file...", type="button"),
                       accept=".tir", max_size=limits.MAX_UPLOAD_BYTES),
            common.docs_link("model/tires.md", "tire models in the manual"),
        ], className="toolbar"),
        html.Div(id="tire-message"),
        html.Div([_field(*f) for f in FIELDS]),
        html.Div(id="tire-shown", className="status"),
        html.Div([dcc.Graph(id="tire-fx"), dcc.Graph(id="tire-fy"), dcc.Graph(id="tire-mz")],
                 className="two-columns"),
        dcc.Graph(id="tire-ellipse"),
        html.H4("Characteristic values against load"),
        html.Div(id="tire-table"),
        html.Div(id="tire-theory", className="screen-section"),
    ])


def register(app, sessions) -> None:
    @app.callback(
        Output("tire-source", "options"),
        Output("tire-source", "value"),
        Output("tire-message", "children"),
        Input("tire-upload", "contents"),
        State("tire-upload", "filename"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def upload(contents, filename, session_id):
        session = sessions.require(session_id)
        try:
            tire = uploaded_tire(contents, filename)
        except InputError as exc:
            return no_update, no_update, common.error_list([f"not loaded: {p}" for p in exc.problems],
                                                           id_="tire-upload-error")
        session.uploads["tire"] = tire
        options = [{"label": t, "value": k} for k, t in SOURCES] + \
            [{"label": f"uploaded: {tire.source[len('upload: '):]}", "value": UPLOADED}]
        return options, UPLOADED, common.note(f"loaded {tire.source[len('upload: '):]}: Magic Formula, "
                                              f"FNOMIN {tire.nominal_load:.0f} N, R0 {tire.unloaded_radius:.3f} m, "
                                              f"measured on the {tire.side or 'left'} side", "ok", id="tire-loaded")

    @app.callback(
        Output("tire-fx", "figure"), Output("tire-fy", "figure"), Output("tire-mz", "figure"),
        Output("tire-ellipse", "figure"), Output("tire-table", "children"),
        Output("tire-loads-error", "children"), Output("tire-camber-error", "children"),
        Output("tire-theory", "children"), Output("tire-shown", "children"),
        Input("tire-source", "value"), Input("tire-loads", "value"), Input("tire-camber", "value"),
        Input("vehicle-store", "data"),
        State("session-id", "data"),
    )
    def draw(source, loads_text, camber_text, _store, session_id):
        session = sessions.require(session_id)
        errors = {"loads": None, "camber": None}
        loads = gamma = None
        try:
            loads = parse_loads(loads_text)
        except InputError as exc:
            errors["loads"] = common.error_list([p.message for p in exc.problems])
        try:
            gamma = parse_camber(camber_text)
        except InputError as exc:
            errors["camber"] = common.error_list([p.message for p in exc.problems])
        theory = no_update if ctx.triggered_id not in (None, "vehicle-store") else theory_panels(session.vehicle)
        if errors["loads"] is not None or errors["camber"] is not None:
            return (no_update,) * 5 + (errors["loads"], errors["camber"], theory, no_update)
        tire, static, label = tire_of(session, source if isinstance(source, str) else "front")
        loads = loads if loads is not None else np.array(LOAD_FACTORS) * static
        figures = curve_figures(tire, loads, gamma, label)
        shown = ["curves of ", html.B(label), f" at {', '.join(f'{f:.0f}' for f in loads)} N"]
        return (*figures, characteristics_table(tire, loads), None, None, theory, shown)
