"""Screen: Closed loop — the driver model, the path and the road of a closed-loop maneuver.

The driver's fields are :class:`~vdlab.maneuvers.closed_loop.DriverSettings`
(:data:`vdlab.app.closed_loop_spec.DRIVER_FIELDS`: preview time and distance,
response delay, gain, speed-loop times, dead band, rate limit, heading), with
the target speed, the gear control (automatic or a fixed gear), the simulated
time and the path-deviation stop. Path and road come from
:mod:`vdlab.app.road_screen`. Every change rebuilds the maneuver on the
server (:func:`vdlab.app.closed_loop_spec.build`) and redraws the plan and the
road profile, each problem at its field; "Use this closed-loop maneuver" makes
it the tab's maneuver, which the Execution, Model comparison and Sensitivity
screens run (the spec travels to the run worker and is rebuilt there).
"""

from __future__ import annotations

from dash import ALL, Input, Output, State, ctx, dcc, html, no_update

from vdlab.app import closed_loop_spec as cls
from vdlab.app import common, road_screen, specs, uploads
from vdlab.errors import InputError

TITLE = "Closed loop"
RUN_FIELDS = (  # (key, label, SI unit, default, help)
    ("speed", "target speed", "m/s", cls.DEFAULTS["speed"], "The speed the driver holds (km/h, or a value with a "
     "unit); the run starts at it. The speed controller asks the tires for the force m·Δv/T_speed plus the road "
     "load, as accelerator or brake."),
    ("gear", "gear", None, cls.DEFAULTS["gear"], "'auto': the automatic gearbox (shift lines from the engine, "
     "launch clutch); or a gear number held for the whole run."),
    ("duration", "simulation time", "s", cls.DEFAULTS["duration"], "Simulated time; the run also stops where the "
     "path ends."),
    ("max_lateral_deviation", "stop beyond deviation", "m", "", "Stop the run when the centre of gravity is "
     "farther than this from the path (blank: no such stop; on a road map, leaving the road stops it)."),
)


def _unit(unit, key) -> str:
    return common.display(unit, key)[0] if unit else ""


def driver_section() -> html.Div:
    rows = []
    for key, (unit, label, doc) in cls.DRIVER_FIELDS.items():
        default = cls.default_text(key)
        if unit == "text":
            control = dcc.Dropdown(id={"type": "cl", "key": f"driver.{key}"}, options=list(cls.HEADINGS),
                                   value=default, clearable=False, className="param-input")
        else:
            control = road_screen.text_input(f"driver.{key}", "", placeholder=default or "derived")
        rows.append(road_screen.field(f"driver.{key}", f"{label} ({key})", control, _unit(unit, key),
                                      f"{doc} Default: {default or 'derived'}."))
    return html.Div([html.H4(["Driver model ", common.docs_link("model/driver.md", "in the manual")]), *rows],
                    className="screen-section")


def run_section() -> html.Div:
    rows = [road_screen.field(k, label, road_screen.text_input(k, default), _unit(unit, k), doc)
            for k, label, unit, default, doc in RUN_FIELDS]
    rows.insert(1, road_screen.field(
        "speed_profile", "speed profile (s in m, v in km/h)",
        dcc.Textarea(id={"type": "cl", "key": "speed_profile"}, value="", rows=3, className="points-input",
                     placeholder="blank: the target speed above\n0, 50\n150, 80"),
        doc="A target speed that changes along the path: one 'distance, speed' pair per line, from s = 0 m, "
            "linear between the pairs (the feed-forward acceleration is the table's own). Each change is checked "
            "against what the engine, the brakes and the road's friction allow."))
    return html.Div([html.H4("Speed, gear and time"), *rows], className="screen-section")


def layout() -> html.Div:
    return html.Div([
        html.Div([
            html.Div([road_screen.path_section(), road_screen.road_section(), run_section(), driver_section()]),
            html.Div([dcc.Graph(id="cl-plan", config={"displaylogo": False}),
                      dcc.Graph(id="cl-profile", config={"displaylogo": False})]),
        ], className="two-columns"),
        html.Div([html.Button("Use this closed-loop maneuver", id="cl-apply", className="primary"),
                  html.Span(id="cl-summary", className="status")], className="toolbar"),
        html.Div(id="cl-errors"),
        html.Div(id="cl-message"),
    ])


def spec_of(ids: list, values: list, session) -> dict:
    """The closed-loop spec of the form's fields (an uploaded road's text from the session)."""
    form = {i["key"]: v for i, v in zip(ids, values)}
    part = lambda prefix: {k.split(".", 1)[1]: v for k, v in form.items() if k.startswith(prefix + ".")}  # noqa
    road = part("road")
    if road.get("name") == cls.UPLOADED:
        name, text = session.uploads.get("road", ("", ""))
        road.update(file=name, toml=text)
    spec = {"mode": cls.MODE, "path": part("path"), "road": road, "driver": part("driver")}
    spec.update({k: form.get(k) for k, *_ in RUN_FIELDS})
    spec["speed_profile"] = form.get("speed_profile")
    return spec


def _placed(problems, keys) -> tuple[dict, list]:
    at: dict[str, list[str]] = {}
    rest = []
    for p in problems:
        key = (p.path or "").split("[", 1)[0]
        if key in keys:
            at.setdefault(key, []).append(f"{p.path[len(key):]} {p.message}".strip() if p.path != key else p.message)
        else:
            rest.append(str(p))
    return at, rest


def register(app, sessions) -> None:
    @app.callback(
        Output({"type": "cl", "key": "road.name"}, "options"),
        Output({"type": "cl", "key": "road.name"}, "value"),
        Output("road-upload-message", "children"),
        Input("road-upload", "contents"), State("road-upload", "filename"), State("session-id", "data"),
        prevent_initial_call=True,
    )
    def upload(contents, filename, session_id):
        session = sessions.require(session_id)
        try:
            name, raw = uploads.decoded(contents, filename, "road file", (".toml", ".csv", ".xodr"),
                                        field="road.file")
            text = uploads.text(raw, "road file", name, field="road.file")
            road = cls.road_of({"name": cls.UPLOADED, "file": name, "toml": text})
        except InputError as exc:
            return no_update, no_update, common.error_list([f"not loaded: {p}" for p in exc.problems],
                                                           id_="road-upload-error")
        session.uploads["road"] = (name, text)
        return road_screen.road_options(name), cls.UPLOADED, common.note(
            f"loaded {name}: {road_screen.road_info(road, 'none')}", "ok", id="road-loaded")

    @app.callback(
        Output({"type": "cl", "key": "path.points"}, "value"),
        Input("cl-plan", "clickData"), Input("path-clear", "n_clicks"), Input("path-undo", "n_clicks"),
        State({"type": "cl", "key": "path.points"}, "value"),
        prevent_initial_call=True,
    )
    def edit_points(click, _clear, _undo, text):
        lines = [r for r in (text or "").splitlines() if r.strip()]
        if ctx.triggered_id == "path-clear":
            return ""
        if ctx.triggered_id == "path-undo":
            return "\n".join(lines[:-1])
        try:
            point = click["points"][0]
            x, y = float(point["x"]), float(point["y"])
        except (TypeError, KeyError, IndexError, ValueError):
            return no_update
        if len(lines) >= cls.MAX_POINTS:
            return no_update
        return "\n".join(lines + [f"{x:g}, {y:g}"])

    @app.callback(
        Output("cl-plan", "figure"), Output("cl-profile", "figure"), Output("road-info", "children"),
        Output({"type": "cl-error", "key": ALL}, "children"), Output("cl-errors", "children"),
        Output("cl-summary", "children"), Output("maneuver-store", "data", allow_duplicate=True),
        Output("cl-message", "children"),
        Input({"type": "cl", "key": ALL}, "value"), Input("cl-apply", "n_clicks"),
        State({"type": "cl", "key": ALL}, "id"), State("session-id", "data"),
        prevent_initial_call="initial_duplicate",
    )
    def update(values, _apply, ids, session_id):
        session = sessions.require(session_id)
        keys = [o["id"]["key"] for o in ctx.outputs_list[3]]
        spec = spec_of(ids, values, session)
        road = points = None
        try:
            road = cls.road_of(spec["road"])
        except InputError:
            pass  # reported with the rest by build()
        try:
            points = cls.parse_points(spec["path"].get("points"))
        except InputError:
            pass
        try:
            maneuver = cls.build_for(spec, session.vehicle)
        except InputError as exc:
            at, rest = _placed(exc.problems, keys)
            figure = road_screen.plan_figure(road, points)
            return (figure, road_screen.profile_figure(road), road_screen.road_info(road, spec["road"].get(
                "roughness", "")), [common.error_list(at[k]) if k in at else None for k in keys],
                common.error_list(rest, id_="cl-general-errors") if rest else None,
                "not a valid maneuver: fix the marked fields", no_update,
                common.note("not applied: fix the marked fields", "error", id="cl-not-applied")
                if ctx.triggered_id == "cl-apply" else None)
        store, message = no_update, None
        if ctx.triggered_id == "cl-apply":
            store = session.set_maneuver(spec, maneuver)
            message = common.note(f"the maneuver of this tab is now {specs.summary(maneuver)}: run it on the "
                                  "Execution screen", "ok", id="cl-applied")
        figure = road_screen.plan_figure(road, points if spec["path"].get("source") != "road" else None,
                                         maneuver.path)
        return (figure, road_screen.profile_figure(maneuver.road), road_screen.road_info(
            maneuver.road, spec["road"].get("roughness", "")), [None] * len(keys), None,
            ["ready: ", html.B(specs.summary(maneuver)), f", starting at {maneuver.initial_speed * 3.6:.4g} km/h"],
            store, message)
