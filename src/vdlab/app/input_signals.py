"""Screen 2, input signals: catalogue maneuvers with their characteristic values, or custom open-loop signals.

Both forms are generated from declarations: a catalogue maneuver that declares
its characteristic values (name, unit, default, description) gets one field
per value; an open-loop file gets one field per key of its ``[maneuver]``
table (:data:`vdlab.maneuvers.open_loop.MANEUVER_KEYS`) and of its signal
tables (:data:`vdlab.maneuvers.signals.SIGNAL_TYPES`). The custom form offers
every input channel of :data:`vdlab.maneuvers.INPUT_CHANNELS` with the keys of
the signal type picked, each key in its display unit (:mod:`vdlab.app.signal_units`:
a plain number is in the unit shown, deg for the steering wheel; a value with
a unit is converted), and a signal that leaves the declared limits (the
vehicle's steering-wheel angle limit, the pedals' 0 to 1) is refused at its
field. A preview plots each open-loop input over time.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from dash import ALL, MATCH, Input, Output, State, ctx, dcc, html, no_update
from plotly.subplots import make_subplots

from vdlab.app import common, signal_units, specs
from vdlab.errors import InputError

TITLE = "Input signals"
CUSTOM = specs.CUSTOM
DEFAULT_MANEUVER_PREFERENCE = specs.DEFAULT_MANEUVER_PREFERENCE
PENDING = "default pending the standard text"  # what an [R] tag means next to a value

# the builders are Dash-free (the run worker rebuilds the tab's maneuver with them)
catalogue = specs.catalogue
default_name = specs.default_name
build_catalogue = specs.build_catalogue
build_custom = specs.build_custom
build = specs.build


def declared_values(entry) -> list[dict]:
    """The characteristic values a catalogue entry declares: dicts of key, unit, default, description
    (and, for a standard maneuver, status tag and choices)."""
    decl = getattr(entry, "values", None)
    if decl:
        out = []
        for v in decl:
            out.append({"key": v.name, "unit": v.unit, "default": v.default, "description": v.description or "",
                        "status": getattr(v, "status", ""), "choices": tuple(getattr(v, "choices", ()) or ()),
                        "decl": v})
        return out
    if entry.kind == "open_loop" and entry.source is not None:
        return specs.file_values(entry)
    return []


def _text(value) -> str:
    return "" if value is None else str(value)


def _message_figure(text: str, height: int = 160) -> go.Figure:
    fig = go.Figure()
    fig.add_annotation(text=text, showarrow=False, font=dict(size=13), xref="paper", yref="paper", x=0.5, y=0.5)
    fig.update_xaxes(visible=False)
    fig.update_yaxes(visible=False)
    fig.update_layout(height=height, margin=dict(l=10, r=10, t=10, b=10), plot_bgcolor="white")
    return fig


def add_track(fig: go.Figure, track, x_offset: float = 0.0, row=None, col=None) -> None:
    """Cones and gate boundaries of an ISO 3888 track (X shifted by ``x_offset``) on a figure."""
    where = {} if row is None else {"row": row, "col": col}
    xs, ys = [], []
    for gate in track.gates:
        for y in (gate.y_right, gate.y_left):
            xs += [gate.x_start + x_offset, gate.x_end + x_offset, None]
            ys += [y, y, None]
    fig.add_scatter(x=xs, y=ys, mode="lines", line=dict(color="#d9822b", width=1), name="lane boundaries",
                    hoverinfo="skip", **where)
    fig.add_scatter(x=np.asarray(track.cones_x) + x_offset, y=np.asarray(track.cones_y), mode="markers",
                    marker=dict(symbol="triangle-up", size=7, color="#e8590c"), name="cones", **where)


def track_figure(maneuver, vehicle) -> go.Figure | None:
    """The lane-change track of a standard maneuver for this vehicle (cones, lanes, the driver's path)."""
    found = specs.lane_change_track(maneuver, vehicle)
    if found is None:
        return None
    track, _ = found
    fig = go.Figure()
    add_track(fig, track)
    try:
        x, y = track.centreline(spacing=0.5, lead_in=10.0, run_out=10.0)
        fig.add_scatter(x=x, y=y, mode="lines", line=dict(dash="dot", color="#1a56b0", width=1),
                        name="driver's reference path")
    except Exception:  # the path is a design choice of the runner; the cones are what matters here
        pass
    fig.update_layout(title=f"{track.name}: track for {vehicle.name} (width {vehicle.data.general.width:.3g} m)",
                      height=320, margin=dict(l=60, r=10, t=40, b=40), legend=dict(orientation="h", y=-0.25))
    fig.update_xaxes(title="X from the start of section 1 [m]")
    fig.update_yaxes(title="Y [m]", scaleanchor="x", scaleratio=4)
    return fig


def preview_figure(maneuver, vehicle=None) -> go.Figure:
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS

    if specs.is_standard(maneuver):
        fig = track_figure(maneuver, vehicle) if vehicle is not None else None
        if fig is not None:
            return fig
        standard = getattr(getattr(maneuver, "entry", None), "standard", "") or "a standard test"
        return _message_figure(f"{standard}: the test's runner sets the inputs of its run(s) from the values "
                               "above")
    if not hasattr(maneuver, "signal"):
        return _message_figure("a closed-loop maneuver: the driver model computes the inputs during the run")
    duration = maneuver.duration or 10.0
    t = np.linspace(0.0, duration, 801)
    fig = make_subplots(rows=len(INPUT_CHANNELS), cols=1, shared_xaxes=True, vertical_spacing=0.02)
    for i, channel in enumerate(INPUT_CHANNELS, start=1):
        unit, factor = common.display(channel.unit, channel.name)
        y = np.broadcast_to(maneuver.signal(channel.name).value(t), t.shape) * factor
        fig.add_scatter(x=t, y=y, name=channel.name, row=i, col=1, line_shape="linear")
        fig.update_yaxes(title_text=f"{channel.name} [{unit}]" if unit else channel.name, row=i, col=1,
                         title_font_size=10)
    fig.update_xaxes(title_text="time [s]", row=len(INPUT_CHANNELS), col=1)
    fig.update_layout(height=140 * len(INPUT_CHANNELS), margin=dict(l=70, r=10, t=10, b=40), showlegend=False)
    return fig


def _tag(status: str):
    from vdlab.maneuvers import STATUS_TAGS

    if not status:
        return None
    return html.Span(f"[{status}]", className=f"tag tag-{status}", title=STATUS_TAGS.get(status, ""))


def _standard_row(v: dict, saved: dict | None = None) -> html.Div:
    decl = v["decl"]
    key, unit = v["key"], decl.unit
    default = specs.standard_default_text(decl)
    shown = _saved(saved, key, default)
    if unit in ("text", "bool"):
        options = list(v["choices"]) if unit == "text" else ["true", "false"]
        field = dcc.Dropdown(id={"type": "man-value", "key": key}, options=options, value=shown or None,
                             clearable=False, className="param-input param-choice")
    else:
        field = dcc.Input(id={"type": "man-value", "key": key}, type="text", value=shown, debounce=True,
                          className="param-input", placeholder="derived by the test" if not default else default)
    shown_unit = common.display(unit, key)[0]
    about = [_tag(v["status"])]
    if v["status"] == "R":
        about.append(html.Span(PENDING, className="pending"))
    about.append(html.Span(v["description"], className="value-doc"))
    return html.Div([
        html.Label(key, className="param-label", title=v["description"],
                   htmlFor=common.dom_id({"type": "man-value", "key": key})),
        field,
        html.Span(shown_unit, className="param-unit"),
        common.help_icon(v["description"]),
        html.Span([a for a in about if a is not None], className="param-typical value-about"),
        html.Div(id={"type": "man-error", "key": key, "form": "catalogue"}, className="param-error"),
    ], className="param-row standard-row")


def metrics_list(entry) -> html.Details | None:
    """The metrics a standard maneuver writes, with their display units."""
    metrics = getattr(entry, "metrics", ()) or ()
    if not metrics:
        return None
    rows = []
    for m in metrics:
        unit = "1 pass / 0 fail" if m.unit == "bool" else common.display(m.unit, m.name)[0]
        rows.append(html.Tr([html.Td(m.name), html.Td(unit), html.Td(m.description)]))
    return html.Details([html.Summary(f"metrics of this test ({len(metrics)}), shown on the Outputs screen"),
                         html.Table([html.Thead(html.Tr([html.Th(h) for h in ("metric", "unit", "description")])),
                                     html.Tbody(rows)], className="help-table")], className="metric-list")


def _saved(saved: dict | None, key: str, default):
    """The text a session saved for a field (a reload shows the student's values), else the default."""
    value = (saved or {}).get(key)
    return value if isinstance(value, str) else default


def value_fields(name: str, saved: dict | None = None) -> list:
    """The fields of catalogue maneuver ``name``; ``saved``: the texts a session holds for them."""
    from vdlab.maneuvers import STATUS_TAGS

    found = specs.entry(name)
    if found is None:
        return []
    rows = [html.P(found.description, className="muted")]
    if found.kind == "standard":
        statuses = sorted({v.status for v in found.values if v.status})
        rows = [html.P([html.B(found.standard), " — ", found.description], className="muted"),
                html.P(["tags: "] + [html.Span([_tag(s), f" {STATUS_TAGS.get(s, '')}  "]) for s in statuses],
                       className="tag-legend")]
        rows += [_standard_row(v, saved) for v in declared_values(found)]
        listed = metrics_list(found)
        return rows + ([listed] if listed is not None else [])
    for v in declared_values(found):
        unit = v["unit"] if v["unit"] not in (None, "1", "gear") else ""
        rows.append(html.Div([
            html.Label(v["key"], className="param-label", title=v["description"],
                       htmlFor=common.dom_id({"type": "man-value", "key": v["key"]})),
            dcc.Input(id={"type": "man-value", "key": v["key"]}, type="text",
                      value=_saved(saved, v["key"], _text(v["default"])),
                      debounce=True, className="param-input", placeholder=_text(v["default"])),
            html.Span(unit, className="param-unit"),
            common.help_icon(v["description"]),
            html.Span(v["description"], className="param-typical"),
            html.Div(id={"type": "man-error", "key": v["key"], "form": "catalogue"}, className="param-error"),
        ], className="param-row"))
    return rows


def _unit_help(shown: str) -> str:
    return (f"a plain number is in {shown}; or give a value with a unit" if shown else
            "a plain number (a fraction: 0.5 or 50 %)")


def custom_keys(channel: str, kind: str | None, saved: dict | None = None) -> list:
    if kind not in specs.custom_signal_types():
        return []
    out = []
    for key in specs.custom_keys(kind):
        _, shown, _ = signal_units.key_unit(channel, key.kind)
        listed = " (numbers separated by commas)" if key.kind in ("times", "values") else ""
        out.append(html.Div([
            html.Label(key.name, className="param-label", title=key.doc,
                       htmlFor=common.dom_id({"type": "sig-key", "channel": channel, "key": key.name})),
            dcc.Input(id={"type": "sig-key", "channel": channel, "key": key.name}, type="text", debounce=True,
                      className="param-input", placeholder=("required" if key.required else "optional"),
                      value=_saved(saved, key.name, None)),
            html.Span(shown, className="param-unit"),
            common.help_icon(f"{key.doc}{listed}; {_unit_help(shown)}"),
            html.Span(key.doc, className="param-typical"),
            html.Div(id={"type": "man-error", "key": f"{channel}.{key.name}", "form": "custom"},
                     className="param-error"),
        ], className="param-row"))
    return out


def custom_form(saved: dict | None = None) -> html.Div:
    """The custom open-loop form; ``saved``: a session's custom spec (its head and signal types)."""
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS, MANEUVER_KEYS

    head_saved = (saved or {}).get("head") if isinstance((saved or {}).get("head"), dict) else None
    types = {c: v.get("type") for c, v in ((saved or {}).get("channels") or {}).items() if isinstance(v, dict)}

    head = []
    for key, (unit, doc) in MANEUVER_KEYS.items():
        if unit == "text":
            continue
        shown = signal_units.head_unit(key)[1]
        head.append(html.Div([
            html.Label(key, className="param-label", title=doc, htmlFor=common.dom_id({"type": "man-head", "key": key})),
            dcc.Input(id={"type": "man-head", "key": key}, type="text", debounce=True, className="param-input",
                      value=_saved(head_saved, key, "10" if key == "duration" else
                                   ("80" if key == "initial_speed" else ""))),
            html.Span(shown, className="param-unit"),
            common.help_icon(f"{doc}; {_unit_help(shown)}" if shown else doc),
            html.Span(doc, className="param-typical"),
            html.Div(id={"type": "man-error", "key": key, "form": "custom"}, className="param-error"),
        ], className="param-row"))
    channels = []
    kinds = ["none"] + specs.custom_signal_types()
    for channel in INPUT_CHANNELS:
        channels.append(html.Div([
            html.H4([channel.name, html.Span(f" — {channel.description}", className="group-doc")]),
            html.Label(f"{channel.name} signal type", className="visually-hidden",
                       htmlFor=common.dom_id({"type": "sig-type", "channel": channel.name})),
            dcc.Dropdown(id={"type": "sig-type", "channel": channel.name}, options=kinds,
                         value=types.get(channel.name) if types.get(channel.name) in kinds else "none",
                         clearable=False, style={"width": "200px"}),
            html.Div(id={"type": "sig-keys", "channel": channel.name}),
        ], className="signal-block"))
    return html.Div([html.Div(head), *channels])


def layout(spec: dict | None = None) -> html.Div:
    """The screen, showing the session's maneuver ``spec`` (a reload keeps the student's maneuver)."""
    names = [e.name for e in catalogue()]
    spec = spec if isinstance(spec, dict) else {}
    custom = spec.get("mode") == "custom"
    name = CUSTOM if custom else spec.get("name") if spec.get("name") in names else default_name()
    saved = spec.get("values") if not custom and isinstance(spec.get("values"), dict) else None
    return html.Div([
        html.Div([
            html.Label("Maneuver", htmlFor="maneuver-name"),
            dcc.Dropdown(id="maneuver-name", options=names + [CUSTOM], value=name, clearable=False,
                         style={"width": "300px"}),
            common.docs_link("maneuvers.md", "maneuvers in the manual"),
        ], className="toolbar"),
        html.Div(value_fields(name, saved) if not custom else [], id="maneuver-values",
                 style={"display": "none"} if custom else {}),
        html.Div(custom_form(spec if custom else None), id="maneuver-custom",
                 style={} if custom else {"display": "none"}),
        html.Div(id="maneuver-summary", className="status"),
        html.Div(id="maneuver-errors", className="general-errors"),
        dcc.Graph(id="maneuver-preview", config={"displaylogo": False}),
    ])


def register(app, sessions) -> None:
    """``sessions`` holds each tab's maneuver: the spec is checked and built here, kept on the server."""

    @app.callback(
        Output("maneuver-values", "children"),
        Output("maneuver-values", "style"),
        Output("maneuver-custom", "style"),
        Input("maneuver-name", "value"),
        State("session-id", "data"),
    )
    def pick(name, session_id):
        if name == CUSTOM:
            return [], {"display": "none"}, {}
        session = sessions.get(session_id)
        spec = session.maneuver_spec if session is not None and isinstance(session.maneuver_spec, dict) else {}
        saved = spec.get("values") if spec.get("mode") == "catalogue" and spec.get("name") == name else None
        return value_fields(name, saved if isinstance(saved, dict) else None) if isinstance(name, str) else [], \
            {}, {"display": "none"}

    @app.callback(
        Output({"type": "sig-keys", "channel": MATCH}, "children"),
        Input({"type": "sig-type", "channel": MATCH}, "value"),
        State({"type": "sig-type", "channel": MATCH}, "id"),
        State("session-id", "data"),
    )
    def keys(kind, sid, session_id):
        session = sessions.get(session_id)
        spec = session.maneuver_spec if session is not None and isinstance(session.maneuver_spec, dict) else {}
        saved = (spec.get("channels") or {}).get(sid["channel"]) if spec.get("mode") == "custom" else None
        return custom_keys(sid["channel"], kind, saved if isinstance(saved, dict) and saved.get("type") == kind
                           else None)

    @app.callback(
        Output("maneuver-store", "data"),
        Output("maneuver-preview", "figure"),
        Output("maneuver-errors", "children"),
        Output({"type": "man-error", "key": ALL, "form": ALL}, "children"),
        Output("maneuver-summary", "children"),
        Input("maneuver-name", "value"),
        Input({"type": "man-value", "key": ALL}, "value"),
        Input({"type": "man-head", "key": ALL}, "value"),
        Input({"type": "sig-type", "channel": ALL}, "value"),
        Input({"type": "sig-key", "channel": ALL, "key": ALL}, "value"),
        State("session-id", "data"),
    )
    def update(name, values, head, kinds, keyvals, session_id):
        session = sessions.require(session_id)
        form = "custom" if name == CUSTOM else "catalogue"
        error_ids = [o["id"]["key"] if o["id"]["form"] == form else None for o in ctx.outputs_list[3]]
        if name == CUSTOM:
            channels: dict[str, dict] = {}
            for s, kind in zip(ctx.inputs_list[3], kinds):
                channels.setdefault(s["id"]["channel"], {})["type"] = kind
            for s, v in zip(ctx.inputs_list[4], keyvals):
                channels.setdefault(s["id"]["channel"], {})[s["id"]["key"]] = v
            head_values = {s["id"]["key"]: v for s, v in zip(ctx.inputs_list[2], head)}
            head_values, channels, unit_problems = signal_units.with_units(head_values, channels)
            spec = {"mode": "custom", "head": head_values, "channels": channels}
        else:
            stale = ctx.triggered_id == "maneuver-name"  # the fields of the previous maneuver
            spec = {"mode": "catalogue", "name": name,
                    "values": {} if stale else {s["id"]["key"]: v for s, v in zip(ctx.inputs_list[1], values)}}
        try:
            if name == CUSTOM and unit_problems:
                raise InputError(unit_problems, source="custom signals")
            maneuver = build(spec)
            if name == CUSTOM:
                beyond = signal_units.limit_problems(maneuver, session.vehicle, spec["channels"])
                if beyond:
                    raise InputError(beyond, source="custom signals")
        except InputError as exc:
            by_key: dict[str, list[str]] = {}
            rest = []
            for p in exc.problems:
                if p.path and p.path in error_ids:
                    by_key.setdefault(p.path, []).append(p.message)
                else:
                    rest.append(str(p))
            return no_update, no_update, common.error_list(rest) if rest else \
                common.note("fix the marked fields", "error"), \
                [common.error_list(by_key[k]) if k in by_key else None for k in error_ids], \
                "not changed: fix the marked fields"
        vehicle = session.vehicle if specs.is_standard(maneuver) else None
        return session.set_maneuver(spec, maneuver), preview_figure(maneuver, vehicle), None, \
            [None] * len(error_ids), ["maneuver to run: ", html.B(specs.summary(maneuver))]
