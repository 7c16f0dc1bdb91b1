"""Screen 6, sensitivity: sweep one parameter over values and plot a metric of each run.

A simple loop: for each value, ``vehicle.with_changes({path: value})`` and a
simulation of the chosen maneuver (by default the Input signals screen's;
or any catalogue maneuver with its default values, the standard tests
among them) with this tab's execution data; the metric is a statistic of
one channel, or a metric of the standard test (listed with the channels
when the maneuver is one). The sweep is one job of the shared queue
(:func:`vdlab.app.jobs.sweep_task`, in a worker process), so the page stays
responsive while it runs.
"""

from __future__ import annotations

import plotly.graph_objects as go
from dash import ALL, Input, Output, State, dcc, html, no_update

from vdlab.app import common, execution, input_signals, jobs, outputs, specs
from vdlab.app import help as help_screen
from vdlab.errors import InputError, Problem

TITLE = "Sensitivity"
STATISTICS = ("max", "min", "max |x|", "final", "mean")
CURRENT = ""  # the maneuver choice "the one of the Input signals screen"


def scalar_parameters() -> list:
    return [p for p in common.parameters() if p.unit is not None and not p.is_curve]


def maneuver_options() -> list[dict]:
    """The maneuver choices: the Input signals screen's, then every catalogue maneuver (standard tests
    with their standard)."""
    options = [{"label": "the maneuver of the Input signals screen", "value": CURRENT}]
    for e in specs.catalogue():
        label = f"{e.name} — {e.standard}" if e.kind == "standard" and e.standard else e.name
        options.append({"label": label, "value": e.name, "title": e.description})
    return options


def maneuver_spec(choice: str | None, current: dict | None) -> dict | None:
    """The maneuver spec the sweep runs: the Input signals screen's, or a catalogue maneuver's defaults."""
    if not choice:
        return current
    return {"mode": "catalogue", "name": choice, "values": {}}


def declared_metrics(spec: dict | None) -> list:
    """The declared metrics of the standard test a spec names (none for other maneuvers)."""
    if spec and spec.get("mode") != "custom":
        found = specs.entry(spec.get("name", ""))
        if found is not None and found.kind == "standard":
            return list(found.metrics)
    return []


def metric_options(spec: dict | None) -> list[dict]:
    """A standard test's metrics first (``result.metrics`` by name), then the channels of the run."""
    options = []
    for m in declared_metrics(spec):
        shown = common.display(m.unit, m.name)[0]
        options.append({"label": f"metric · {m.name}" + (f" [{shown}]" if shown else ""), "value": m.name,
                        "title": m.description})
    return options + outputs.channel_options()


def metric_unit(spec: dict | None, name: str) -> str:
    """The SI unit of a metric (of the test) or channel ``name``."""
    for m in declared_metrics(spec):
        if m.name == name:
            return m.unit
    registry = {c.name: c for c in outputs.registry()}
    return registry[name].unit if name in registry else ""


metric = jobs.metric  # a maneuver metric of that name, else a statistic of a channel


def layout() -> html.Div:
    params = scalar_parameters()
    return html.Div([
        html.P("Sweep one parameter of the current vehicle; each value is simulated with the maneuver of the "
               "Input signals screen and the execution data of the Execution screen.", className="muted"),
        html.Div([
            html.Label("parameter", htmlFor="sens-parameter"),
            dcc.Dropdown(id="sens-parameter", options=[{"label": p.path, "value": p.path, "title": p.description}
                                                       for p in params],
                         value="suspension.front.spring_rate", clearable=False, style={"width": "360px"}),
            html.Span([html.Label("values", htmlFor="sens-values"),
                       dcc.Input(id="sens-values", type="text", value="20, 25, 30, 35", size="30"),
                       html.Span(id="sens-unit", className="param-unit"),
                       help_screen.tip("Values of the parameter, separated by commas, each a number in the unit "
                                       "shown or with its own unit; each value is one run.", "sens-values")],
                      className="field-with-help"),
        ], className="toolbar"),
        html.Div([
            html.Label("maneuver", htmlFor="sens-maneuver"),
            dcc.Dropdown(id="sens-maneuver", options=maneuver_options(), value=CURRENT, clearable=False,
                         style={"width": "480px"}),
        ], className="toolbar"),
        html.Div([
            html.Label("metric channel", htmlFor="sens-channel"),
            dcc.Dropdown(id="sens-channel", options=outputs.channel_options(), value="yaw_rate", clearable=False,
                         style={"width": "320px"}),
            dcc.Dropdown(id="sens-stat", options=list(STATISTICS), value="max |x|", clearable=False,
                         style={"width": "120px"}),
            html.Button("Run sweep", id="sens-run", className="primary"),
        ], className="toolbar"),
        html.Div(id="sens-message", className="general-errors"),
        html.Div(id="sens-progress"),
        dcc.Graph(id="sens-plot"),
        dcc.Interval(id="sens-poll", interval=700, disabled=True),
        dcc.Store(id="sens-job"),
    ])


def register(app, queue: jobs.JobQueue, simulate_fn) -> None:
    @app.callback(Output("sens-unit", "children"), Input("sens-parameter", "value"))
    def unit(path):
        p = next((p for p in scalar_parameters() if p.path == path), None)
        return common.display(p.unit, p.path)[0] if p else ""

    @app.callback(Output("sens-channel", "options"), Input("sens-maneuver", "value"),
                  Input("maneuver-store", "data"), State("session-id", "data"))
    def metrics(choice, _revision, session):
        tab = app.vdlab_sessions.get(session)  # the tab's maneuver is the server's, never the page's
        return metric_options(maneuver_spec(choice, tab.maneuver_spec if tab is not None else None))

    @app.callback(
        Output("sens-job", "data"),
        Output("sens-message", "children"),
        Output("sens-poll", "disabled"),
        Input("sens-run", "n_clicks"),
        State("sens-parameter", "value"),
        State("sens-values", "value"),
        State("sens-channel", "value"),
        State("sens-stat", "value"),
        State("vehicle-store", "data"),
        State("maneuver-store", "data"),
        State({"type": "exec", "key": ALL}, "value"),
        State("session-id", "data"),
        State("sens-maneuver", "value"),
        prevent_initial_call=True,
    )
    def start(_n, path, text, channel, stat, _vehicle_revision, _maneuver_revision, exec_values, session, choice):
        from dash import ctx

        try:
            p = next(p for p in scalar_parameters() if p.path == path)
            values = [common.to_change(v, p.unit, p.path) for v in str(text or "").split(",") if v.strip()]
            if not values:
                raise InputError([Problem("values", "give at least one value")])
            tab = app.vdlab_sessions.require(session)  # this tab's vehicle and maneuver, kept by the server
            vehicle = tab.vehicle
            for v in values:
                vehicle.with_changes({path: v})  # every value valid before anything runs
            mspec = maneuver_spec(choice, tab.maneuver_spec)
            maneuver = tab.maneuver if not choice else input_signals.build(mspec)
            if channel not in {o["value"] for o in metric_options(mspec)}:
                raise InputError([Problem("metric", f"{channel!r} is neither a channel nor a metric of "
                                          f"{getattr(maneuver, 'name', 'the maneuver')}", channel)])
            form = {s["id"]["key"]: v for s, v in zip(ctx.states_list[6], exec_values)}
            exec_args, problems = execution.execution_from_form(form)
            if problems:
                raise InputError(problems)
            if specs.is_standard(maneuver):
                exec_args = {k: v for k, v in exec_args.items() if k in execution.STANDARD_KEYS}
            execution.check(vehicle, maneuver, exec_args)
        except InputError as exc:
            return no_update, common.error_list(str(pr) for pr in exc.problems), no_update
        job = queue.submit(jobs.sweep_task, simulate_fn, tab.vehicle_store, mspec, exec_args, path, values, channel,
                           stat, label=f"sweep {path}", session=session or "", kind="sweep")
        return {"id": job.id, "path": path, "channel": channel, "stat": stat, "maneuver": mspec}, \
            common.note(f"queued {job.id}"), False

    @app.callback(
        Output("sens-plot", "figure"),
        Output("sens-progress", "children"),
        Output("sens-poll", "disabled", allow_duplicate=True),
        Input("sens-poll", "n_intervals"),
        State("sens-job", "data"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def poll(_n, info, session):
        job = queue.get(info["id"], session or "") if info else None
        if job is None:
            return no_update, None, True
        status = execution.jobs_table([job.summary()])
        if job.status == jobs.FAILED or job.status != jobs.DONE:
            return no_update, status, job.status == jobs.FAILED
        p = next(p for p in scalar_parameters() if p.path == info["path"])
        unit, factor = common.display(p.unit, p.path)
        cunit = metric_unit(info.get("maneuver"), info["channel"])
        cshown, cfactor = common.display(cunit, info["channel"])
        xs = [x * factor for x, _, _ in job.result]
        ys = [y * cfactor for _, y, _ in job.result]
        fig = go.Figure(go.Scatter(x=xs, y=ys, mode="lines+markers",
                                   text=[r for _, _, r in job.result]))
        is_metric = info["channel"] in {m.name for m in declared_metrics(info.get("maneuver"))}
        what = info["channel"] if is_metric else f"{info['stat']} {info['channel']}"
        fig.update_layout(xaxis_title=f"{p.path} [{unit}]", yaxis_title=f"{what} [{cshown}]", height=400)
        return fig, status, True
