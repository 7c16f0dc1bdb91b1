"""Screen 4, output variables: time plots of any channel, trajectory, g-g diagram, friction ellipses,
metrics, run overlays and downloads.

The channel picker lists the channel registry (:data:`vdlab.sim.channels.CHANNELS`)
grouped as it is declared; values are shown in display units. Any number of
channels can be picked: the time plot shows them a page of
:data:`~vdlab.app.limits.MAX_PLOTTED_CHANNELS` at a time. Several runs of this
tab can be overlaid, each in one colour on every plot (:func:`run_colors`). Runs of one vehicle and
maneuver that differ only in the switches of its control systems (ABS, ESC...: the ``brakes.*_enabled``
flags, :mod:`vdlab.maneuvers.standard.controls`) are one comparison: they share a colour, the run with
fewer systems on is dashed, and the legend names each run's switch states (:func:`run_styles`).
CSV and MAT downloads are streamed by a Flask route (:mod:`vdlab.app.downloads`,
``Result.to_csv`` and ``Result.to_mat``), so that a long run's file arrives
whatever its size.
"""

from __future__ import annotations

import math
import time

import numpy as np
import plotly.graph_objects as go
from dash import Input, Output, State, dash_table, dcc, html, no_update
from plotly.colors import qualitative
from plotly.subplots import make_subplots

from vdlab.app import common, downloads, jobs, limits, specs

TITLE = "Outputs"
G = 9.81  # standard gravity [m/s²], for the g-g diagram in g
WHEELS = ("fl", "fr", "rl", "rr")
DEFAULT_CHANNELS = ("yaw_rate", "ay", "steering_wheel_angle")
PER_PAGE = limits.MAX_PLOTTED_CHANNELS  # time plots drawn at once; more channels are shown page by page
ROW_PX = 200  # height of one time plot
GAP_PX = 36  # space between two time plots (room for the x tick labels)
RUN_PALETTE = qualitative.Plotly  # one colour per run, the same on every plot
# starts the download of a URL the server callback put in the store (the browser saves what the route streams)
DOWNLOAD_JS = """
function(info) {
    if (!info || !info.url) { return window.dash_clientside.no_update; }
    const a = document.createElement('a');
    a.href = info.url; a.download = ''; a.style.display = 'none';
    document.body.appendChild(a); a.click(); a.remove();
    return info.n;
}
"""


def registry() -> tuple:
    try:
        from vdlab.sim.channels import CHANNELS
    except ImportError:
        return ()
    return tuple(c for c in CHANNELS if c.name != "time")


def channel_options(group: str | None = None) -> list[dict]:
    out = []
    for c in registry():
        if group and group != "all" and c.group != group:
            continue
        unit = common.display(c.unit, c.name)[0]
        out.append({"label": f"{c.group} · {c.name}" + (f" [{unit}]" if unit else ""), "value": c.name,
                    "title": c.description})
    return out


def groups() -> list[str]:
    out: list[str] = []
    for c in registry():
        if c.group not in out:
            out.append(c.group)
    return out


def layout() -> html.Div:
    names = {c.name for c in registry()}
    if not names:
        return html.Div(common.note("the channel registry (vdlab.sim.channels) is not available yet", "warning"))
    return html.Div([
        html.Div([
            html.Label("Runs", htmlFor="output-runs"),
            dcc.Dropdown(id="output-runs", multi=True, placeholder="finished runs of this tab",
                         style={"minWidth": "320px"}),
            html.Button("Download CSV", id="output-csv"),
            html.Button("Download MAT", id="output-mat"),
            dcc.Store(id="output-download-url"),
            dcc.Store(id="output-download-started"),
            common.docs_link("channels.md", "channels in the manual"),
        ], className="toolbar"),
        html.Div([
            html.Label("Group", htmlFor="output-group"),
            dcc.Dropdown(id="output-group", options=["all"] + groups(), value="all", clearable=False,
                         style={"width": "160px"}),
            html.Label("Channels", htmlFor="output-channels"),
            dcc.Dropdown(id="output-channels", options=channel_options(), multi=True,
                         value=[c for c in DEFAULT_CHANNELS if c in names], style={"minWidth": "420px"}),
            html.Label("Page", htmlFor="output-page"),
            dcc.Dropdown(id="output-page", options=[1], value=1, clearable=False, style={"width": "80px"}),
            html.Span(id="output-page-note", className="muted"),
        ], className="toolbar"),
        html.Div(id="output-message"),
        dcc.Graph(id="output-time-plot", config={"displaylogo": False}),
        html.Div([dcc.Graph(id="output-trajectory", className="half"), dcc.Graph(id="output-gg", className="half")],
                 className="row"),
        dcc.Graph(id="output-ellipses", config={"displaylogo": False}),
        html.H4("Metrics"),
        html.Div(id="output-metrics"),
    ])


def _results(queue, ids, session):
    """(job, result) of the finished runs ``ids`` of ``session`` (ids of other sessions give nothing)."""
    out = []
    for job_id in dict.fromkeys(i for i in (ids if isinstance(ids, list) else []) if isinstance(i, str)):
        job = queue.get(job_id, session)
        if job is not None and job.result is not None and job.kind == "run":
            out.append((job, job.result))
    return out


MAX_PICKED_CHANNELS = 4 * 200  # a bound on what a request may name (the registry has about 190 channels)


def _channels(names) -> list[str]:
    """The picked channels that the registry declares, each once, in the order picked."""
    known = {c.name for c in registry()}
    names = names[:MAX_PICKED_CHANNELS] if isinstance(names, list) else []
    return list(dict.fromkeys(n for n in names if isinstance(n, str) and n in known))


def pages(channels: list[str]) -> int:
    """How many pages of :data:`PER_PAGE` time plots the picked channels fill (at least one)."""
    return max(1, math.ceil(len(channels) / PER_PAGE))


def page_of(channels: list[str], page) -> tuple[list[str], str]:
    """The channels of page ``page`` (1-based; an unreadable or past-the-end page reads as the last one) and
    the line that says which ones they are."""
    n = pages(channels)
    page = min(max(int(page), 1), n) if isinstance(page, int) and not isinstance(page, bool) else 1
    shown = channels[(page - 1) * PER_PAGE:page * PER_PAGE]
    if n == 1:
        return shown, ""
    first = (page - 1) * PER_PAGE + 1
    return shown, (f"channels {first}–{first + len(shown) - 1} of {len(channels)}, page {page} of {n} "
                   f"({PER_PAGE} plots a page)")


def _label(job) -> str:
    return f"{job.id} {job.label}"


DASHES = ("solid", "dash", "dot", "dashdot")  # the runs of one control comparison, most systems on first


def _switches(result) -> tuple | None:
    """The run's control switches as ((name, on), ...), or None for a run without its vehicle (a loaded file)."""
    from vdlab.maneuvers.standard import controls

    vehicle = getattr(result, "vehicle", None)
    return tuple(controls.states(vehicle).items()) if vehicle is not None else None


def run_styles(runs) -> dict[str, dict]:
    """job id -> ``{"color", "dash", "state"}`` of that run on every plot.

    Each run has its own colour (the order the runs were picked in), except that runs of one vehicle and
    maneuver whose control switches differ form a comparison: one colour, solid for the run with the most
    systems on and dashed for the others, and ``state`` the switch states for the legend (``ABS on, ESC
    off``; empty where the picked runs do not differ in them)."""
    from vdlab.maneuvers.standard import controls

    families: list[dict] = []
    of_run: dict[str, dict] = {}
    for job, result in runs:
        switches = _switches(result)
        key = (getattr(getattr(result, "vehicle", None), "name", None), getattr(result.maneuver, "name", None))
        family = next((f for f in families if switches is not None and f["key"] == key
                       and switches not in f["states"]), None)
        if family is None:
            family = {"key": key, "states": [], "color": RUN_PALETTE[len(families) % len(RUN_PALETTE)]}
            families.append(family)
        family["states"].append(switches)
        of_run[job.id] = {"family": family, "switches": switches}
    differ = len({r["switches"] for r in of_run.values() if r["switches"] is not None}) > 1
    out = {}
    for job_id, r in of_run.items():
        family, switches = r["family"], r["switches"]
        ranked = sorted(family["states"], key=lambda st: -sum(on for _, on in st) if st else 0)
        state = controls.state_text(dict(switches)) if differ and switches is not None else ""
        out[job_id] = {"color": family["color"], "dash": DASHES[ranked.index(switches) % len(DASHES)],
                       "state": state}
    return out


def run_colors(runs) -> dict[str, str]:
    """job id -> the colour of that run on every plot (see :func:`run_styles`)."""
    return {job_id: style["color"] for job_id, style in run_styles(runs).items()}


def _line(styles, job) -> dict:
    return dict(color=styles[job.id]["color"], dash=styles[job.id]["dash"])


def _name(styles, job) -> str:
    """The legend entry of a run: its label, and its control switches where the picked runs differ in them."""
    state = styles[job.id]["state"]
    return f"{_label(job)} ({state})" if state else _label(job)


def time_figure(runs, channels) -> go.Figure:
    """One plot per channel (shared time axis), one line per run in the run's colour; any number of rows."""
    channels = [c for c in channels or []]
    if not runs or not channels:
        fig = go.Figure()
        fig.update_layout(height=200, annotations=[dict(text="pick a finished run and channels", showarrow=False)])
        return fig
    rows = len(channels)
    height = max(260, ROW_PX * rows)
    # the gap in pixels, as the fraction of the height make_subplots takes (it must stay below 1/(rows - 1))
    spacing = min(GAP_PX / height, 0.5 / max(rows - 1, 1))
    fig = make_subplots(rows=rows, cols=1, shared_xaxes=True, vertical_spacing=spacing)
    styles = run_styles(runs)
    legend = set()
    for i, name in enumerate(channels, start=1):
        for job, result in runs:
            if name not in result.df.columns:
                continue
            unit = result.units.get(name, "")
            shown, factor = common.display(unit, name)
            fig.add_scatter(x=result.df.index.values, y=result.df[name].values * factor, name=_name(styles, job),
                            legendgroup=job.id, showlegend=job.id not in legend, line=_line(styles, job),
                            row=i, col=1)
            legend.add(job.id)
            fig.update_yaxes(title_text=f"{name} [{shown}]" if shown else name, row=i, col=1, title_font_size=11)
    fig.update_xaxes(title_text="time [s]", row=rows, col=1)
    fig.update_layout(height=height, margin=dict(l=70, r=10, t=20, b=40))
    return fig


def _xy(runs, x, y, title, xlabel, ylabel, scale=1.0, equal=False) -> go.Figure:
    fig = go.Figure()
    styles = run_styles(runs)
    for job, result in runs:
        if x in result.df.columns and y in result.df.columns:
            fig.add_scatter(x=result.df[x].values * scale, y=result.df[y].values * scale, mode="lines",
                            name=_name(styles, job), line=_line(styles, job))
    fig.update_layout(title=title, height=380, margin=dict(l=60, r=10, t=40, b=40))
    fig.update_xaxes(title=xlabel)
    fig.update_yaxes(title=ylabel)
    if equal:
        fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return fig


def trajectory_figure(runs) -> go.Figure:
    """X-Y of each run; the cones and lanes of a lane-change test drawn once per distinct track."""
    from vdlab.app import input_signals

    fig = _xy(runs, "x", "y", "Trajectory", "X [m]", "Y [m]", equal=True)
    drawn = set()
    for _job, result in runs:
        found = specs.lane_change_track(result.maneuver, result.vehicle) if result.vehicle is not None else None
        if found is None:
            continue
        track, offset = found
        key = (track.name, tuple(np.round(track.cones_y, 4)), offset)
        if key in drawn:
            continue
        drawn.add(key)
        input_signals.add_track(fig, track, offset)
    if drawn:
        # a lane change is long and narrow: stretch Y so that the lane offsets and cones can be told apart
        fig.update_yaxes(scaleanchor="x", scaleratio=4)
        fig.update_layout(title="Trajectory (Y stretched 4:1) with the track's cones",
                          legend=dict(orientation="h", y=-0.2))
    return fig


def gg_figure(runs) -> go.Figure:
    fig = _xy(runs, "ay", "ax", "g-g diagram", "lateral acceleration ay [g]", "longitudinal acceleration ax [g]",
              scale=1.0 / G, equal=True)
    theta = np.linspace(0, 2 * math.pi, 181)
    fig.add_scatter(x=np.cos(theta), y=np.sin(theta), mode="lines", line=dict(dash="dot", color="grey"),
                    name="1 g")
    return fig


def tire_friction(vehicle):
    """Peak friction (mu_x, mu_y) of the front and rear tires at their static loads, or None."""
    try:
        from vdlab.analysis.tire_theory import axle_tires

        front, rear = axle_tires(vehicle)
        return {"f": (front.mu_x, front.mu_y), "r": (rear.mu_x, rear.mu_y)}
    except Exception:
        return None


def ellipse_figure(runs) -> go.Figure:
    fig = make_subplots(rows=1, cols=4, subplot_titles=[w.upper() for w in WHEELS], horizontal_spacing=0.05)
    theta = np.linspace(0, 2 * math.pi, 181)
    styles = run_styles(runs)
    friction = {job.id: tire_friction(result.vehicle) if result.vehicle is not None else None for job, result in runs}
    for k, wheel in enumerate(WHEELS, start=1):
        for job, result in runs:
            df = result.df
            fx, fy, fz = (f"{n}_{wheel}" for n in ("fx", "fy", "fz"))
            if not {fx, fy, fz} <= set(df.columns):
                continue
            fig.add_scatter(x=df[fy].values / 1e3, y=df[fx].values / 1e3, mode="lines", name=_name(styles, job),
                            legendgroup=job.id, showlegend=k == 1, line=_line(styles, job), row=1, col=k)
            mu = friction[job.id]
            if mu:
                mux, muy = mu[wheel[0]]
                for load, dash in ((float(np.nanmean(df[fz].values)), "dot"), (float(np.nanmax(df[fz].values)),
                                                                               "dash")):
                    fig.add_scatter(x=muy * load * np.cos(theta) / 1e3, y=mux * load * np.sin(theta) / 1e3,
                                    mode="lines", line=dict(dash=dash, color="grey", width=1), showlegend=False,
                                    hovertext=f"μ·Fz at Fz = {load:.0f} N", row=1, col=k)
        fig.update_xaxes(title_text="Fy [kN]", row=1, col=k)
    fig.update_yaxes(title_text="Fx [kN]", row=1, col=1)
    fig.update_layout(title="Friction ellipses (μ·Fz at the mean load dotted, at the peak load dashed)",
                      height=340, margin=dict(l=60, r=10, t=60, b=40))
    return fig


def _declared_metrics(maneuver) -> dict:
    """name -> Metric declaration of a standard maneuver's metrics (empty for other maneuvers)."""
    entry = getattr(maneuver, "entry", None) if specs.is_standard(maneuver) else None
    return {m.name: m for m in (getattr(entry, "metrics", ()) or ())}


def metric_text(value, unit: str, name: str) -> tuple[str, str]:
    """(shown unit, text) of a metric value: pass/fail for a bool metric, display units for a number."""
    if unit == "bool" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return "", ("passed" if value >= 0.5 else "failed") if math.isfinite(value) else "—"
    if isinstance(value, bool):
        return "", "yes" if value else "no"
    if isinstance(value, (int, float)):
        shown, factor = common.display(unit, name)
        if not math.isfinite(value):
            return shown, "—"  # nan: not reached or not defined (e.g. no speed passed)
        return shown, common.fmt(value * factor, 5)
    return unit or "", str(value)


def metrics_table(runs) -> html.Div | dash_table.DataTable:
    if not runs:
        return html.Div("no run selected", className="muted")
    rows: dict[str, dict] = {}
    about: dict[str, str] = {}

    def put(key, unit, label, value, doc=""):
        row = rows.setdefault(key, {"quantity": key, "unit": unit})
        if unit and not row["unit"]:
            row["unit"] = unit
        row[label] = value
        if doc:
            about[key] = doc

    styles = run_styles(runs)
    for job, result in runs:  # the metrics of standard maneuvers first, in their declared order
        label = _name(styles, job)
        declared = _declared_metrics(result.maneuver)
        metrics = dict(result.metrics or {})
        for name, decl in declared.items():
            if name in metrics:
                shown, text = metric_text(metrics.pop(name), decl.unit, name)
                put(name, shown, label, text, decl.description)
        trials = metrics.pop("trials", None)
        if isinstance(trials, list):
            put("trials", "", label, str(len(trials)), "runs of the test (a speed search runs several)")
        for key, value in metrics.items():
            unit = ""
            if isinstance(value, dict):
                unit, value = value.get("unit", ""), value.get("value")
            shown, text = metric_text(value, unit, key)
            put(key, shown, label, text)
    for job, result in runs:
        label = _name(styles, job)
        put("stop reason", "", label, result.stop_reason)
        put("stop time", "s", label, common.fmt(result.stop_time, 5))
        summary = result.summary()
        for name, entry in summary["channels"].items():
            shown, factor = common.display(entry["unit"], name)
            for stat in ("max", "min"):
                if entry.get(stat) is not None:
                    put(f"{stat} {name}", shown, label, common.fmt(entry[stat] * factor, 5))
    columns = [{"id": "quantity", "name": "quantity"}, {"id": "unit", "name": "unit"}] + \
        [{"id": _name(styles, job), "name": _name(styles, job)} for job, _ in runs]
    data = list(rows.values())
    return dash_table.DataTable(id="metrics-table", columns=columns, data=data,
                                tooltip_data=[{"quantity": about.get(r["quantity"], "")} for r in data],
                                tooltip_delay=300, tooltip_duration=None,
                                style_table={"maxHeight": "420px", "overflowY": "auto"},
                                style_cell={"fontSize": "13px", "textAlign": "left"}, page_action="none")


def register(app, queue: jobs.JobQueue, sessions) -> None:
    @app.callback(
        Output("output-runs", "options"),
        Output("output-runs", "value"),
        Input("runs-store", "data"),
        State("output-runs", "value"),
        State("output-runs", "options"),
        State("session-id", "data"),
    )
    def runs(_finished, selected, options, session_id):
        session = sessions.require(session_id)  # the runs the server keeps for this tab, not the page's list
        finished = [{"id": j.id, "label": j.label} for j in queue.of_session(session.id, "run")
                    if j.status == jobs.DONE]
        opts = [{"label": f"{r['id']} {r['label']}", "value": r["id"]} for r in finished]
        selected = [s for s in selected if isinstance(s, str)] if isinstance(selected, list) else []
        known = {o.get("value") for o in options if isinstance(o, dict) and isinstance(o.get("value"), str)} \
            if isinstance(options, list) else set()
        new = [r["id"] for r in finished if r["id"] not in known]
        selected = [s for s in (selected or []) if s in {r["id"] for r in finished}]
        if new:
            selected = [new[-1]]  # a run just finished: show it
        return opts, selected

    @app.callback(Output("output-channels", "options"), Input("output-group", "value"),
                  State("output-channels", "value"))
    def filter_group(group, selected):
        options = channel_options(group if isinstance(group, str) else None)
        have = {o["value"] for o in options}
        extra = [o for o in channel_options() if o["value"] in _channels(selected) and o["value"] not in have]
        return extra + options

    @app.callback(Output("output-page", "options"), Output("output-page", "value"),
                  Input("output-channels", "value"), State("output-page", "value"))
    def paging(channels, page):
        n = pages(_channels(channels))
        page = page if isinstance(page, int) and not isinstance(page, bool) and 1 <= page <= n else 1
        return list(range(1, n + 1)), page

    @app.callback(
        Output("output-time-plot", "figure"),
        Output("output-page-note", "children"),
        Output("output-trajectory", "figure"),
        Output("output-gg", "figure"),
        Output("output-ellipses", "figure"),
        Output("output-metrics", "children"),
        Input("output-runs", "value"),
        Input("output-channels", "value"),
        Input("output-page", "value"),
        State("session-id", "data"),
    )
    def draw(ids, channels, page, session_id):
        runs = _results(queue, ids, sessions.require(session_id).id)
        shown, note = page_of(_channels(channels), page)
        return (time_figure(runs, shown), note, trajectory_figure(runs), gg_figure(runs),
                ellipse_figure(runs), metrics_table(runs))

    @app.callback(
        Output("output-download-url", "data"),
        Output("output-message", "children"),
        Input("output-csv", "n_clicks"),
        Input("output-mat", "n_clicks"),
        State("output-runs", "value"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def download(_csv, _mat, ids, session_id):
        from dash import ctx

        session = sessions.require(session_id)
        runs = _results(queue, ids, session.id)
        fmt = "csv" if ctx.triggered_id == "output-csv" else "mat"
        if not runs:
            return no_update, common.note(f"pick a finished run first: {fmt.upper()} downloads one run", "warning",
                                          id="output-download-note")
        why = downloads.format_problem(fmt)
        if why is not None:
            return no_update, common.note(why, "error", id="output-download-note")
        job, result = runs[0]
        rows, columns = result.data.shape
        more = f" (the first of the {len(runs)} runs picked)" if len(runs) > 1 else ""
        text = f"downloading {job.id}.{fmt}: {job.label}, {rows} rows of {columns} channels{more}"
        return {"url": downloads.url(app, job.id, fmt, session.id), "n": time.time()}, \
            common.note(text, "ok", id="output-download-note")

    app.clientside_callback(DOWNLOAD_JS, Output("output-download-started", "data"),
                            Input("output-download-url", "data"), prevent_initial_call=True)
    downloads.register(app, queue, sessions)
