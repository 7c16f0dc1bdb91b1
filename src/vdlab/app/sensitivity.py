"""Screen 6, sensitivity: sweep parameters over values and plot a metric of each run, sweeps overlaid.

The sweep is the command line's (:mod:`vdlab.app.sweep_runs` on :mod:`vdlab.sim.sweep`):
one or several parameters changed together by the same values, each a factor
of the vehicle's value (``0.7x, 1x, 1.4x``), a plain number in the parameter's
display unit, or a value with a unit; the maneuver is the Input signals
screen's or any catalogue maneuver with its default values (the standard tests
among them), run with this tab's execution data. The metric is a metric of the
standard test, a built-in maneuver metric (:data:`vdlab.sim.sweep.METRICS`:
``max_yaw_rate``, ``distance``...) or a statistic of a channel, named as the
CLI names them. The sweep is one job of the shared queue (in a worker process),
so the page stays responsive while it runs; each finished sweep is added to
the plot, one line per sweep with its legend, until "Clear plot".
"""

from __future__ import annotations

import math

import plotly.graph_objects as go
from dash import ALL, Input, Output, State, dcc, html, no_update

from vdlab.app import common, execution, files, input_signals, jobs, limits, outputs, specs, sweep_runs
from vdlab.app import help as help_screen
from vdlab.errors import InputError, Problem

TITLE = "Sensitivity"
STATISTICS = (("max", "peak |x|"), ("min", "min"), ("final", "final"), ("mean", "mean"))  # as the CLI names them
CURRENT = ""  # the maneuver choice "the one of the Input signals screen"
DEFAULT_PARAMETERS = ("suspension.front.spring_rate", "suspension.rear.spring_rate")
DEFAULT_VALUES = "0.7x, 1x, 1.4x"
MAX_SHOWN = limits.KEEP_PER_SESSION  # sweeps overlaid at most (the queue keeps this many finished jobs a tab)


def scalar_parameters() -> list:
    return [p for p in common.parameters() if p.unit is not None and not p.is_curve]


def _parameter(path):
    return next((p for p in scalar_parameters() if p.path == path), None)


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
    """A standard test's metrics first, then the built-in maneuver metrics, then the channels (with a
    statistic): every name the command line's ``--metric`` takes."""
    from vdlab.sim.sweep import METRICS

    options, seen = [], set()
    for m in declared_metrics(spec):
        shown = common.display(m.unit, m.name)[0]
        options.append({"label": f"test metric · {m.name}" + (f" [{shown}]" if shown else ""), "value": m.name,
                        "title": m.description})
        seen.add(m.name)
    for name, (unit, description, _) in METRICS.items():
        if name not in seen:
            shown = common.display(unit, name)[0]
            options.append({"label": f"maneuver metric · {name}" + (f" [{shown}]" if shown else ""), "value": name,
                            "title": description})
            seen.add(name)
    return options + [o for o in outputs.channel_options() if o["value"] not in seen]


def metric_name(spec: dict | None, picked: str, stat: str) -> str:
    """The CLI's name of the metric picked: a metric as it is, a channel with its statistic (``max_roll``)."""
    if picked in {o["value"] for o in metric_options(spec)} and picked not in {c.name for c in outputs.registry()}:
        return picked
    return f"{stat}_{picked}"


def metric_unit(spec: dict | None, name: str) -> str:
    """The SI unit of a metric (of the test, built in) or channel ``name`` (or ``stat_channel``)."""
    from vdlab.sim.sweep import METRICS

    for m in declared_metrics(spec):
        if m.name == name:
            return m.unit
    if name in METRICS:
        return METRICS[name][0]
    registry = {c.name: c for c in outputs.registry()}
    channel = name if name in registry else name.partition("_")[2]
    return registry[channel].unit if channel in registry else ""


def value_list(text) -> list[str]:
    """The values of the field, as text for the sweep's reader (factors stay factors)."""
    text = limits.text_value("values", text if isinstance(text, str) else str(text or ""))
    items = [v.strip() for v in text.split(",")]
    if any(not v for v in items) and any(items):
        raise InputError([Problem("values", f"got {limits._shown(text)}: an empty value between commas", text)])
    return [v for v in items if v]


def explicit_values(values: list[str], p) -> list:
    """Each value for the sweep's reader: a factor (``0.7x``) as it is, a plain number in the parameter's
    display unit made explicit (``30`` kN/m -> ``"30.0 kN/m"``), a value with a unit as it is."""
    from vdlab.sim.sweep import _RELATIVE

    return [v if _RELATIVE.match(v) else common.to_change(v, p.unit, p.path) for v in values]


def parameter_paths(picked) -> list[str]:
    picked = [picked] if isinstance(picked, str) else (picked if isinstance(picked, list) else [])
    known = {p.path for p in scalar_parameters()}
    paths = list(dict.fromkeys(p for p in picked[:len(known)] if isinstance(p, str)))
    unknown = [p for p in paths if p not in known]
    if unknown:
        raise InputError([Problem("parameter", f"got {limits._shown(unknown[0])}, expected a scalar parameter "
                                  "of the vehicle")])
    return paths


def layout() -> html.Div:
    params = scalar_parameters()
    return html.Div([
        html.P("Sweep parameters of the current vehicle: several picked are changed together, by the same values. "
               "A value is a factor of the vehicle's value (0.7x), a number in the unit shown, or a value with a "
               "unit. Each value is simulated with the maneuver picked and the execution data of the Execution "
               "screen; each finished sweep is added to the plot.", className="muted"),
        html.Div([
            html.Label("parameters", htmlFor="sens-parameter"),
            dcc.Dropdown(id="sens-parameter", options=[{"label": p.path, "value": p.path, "title": p.description}
                                                       for p in params], multi=True,
                         value=list(DEFAULT_PARAMETERS), style={"minWidth": "520px"}),
            html.Span([html.Label("values", htmlFor="sens-values"),
                       dcc.Input(id="sens-values", type="text", value=DEFAULT_VALUES, size="30"),
                       html.Span(id="sens-unit", className="param-unit"),
                       help_screen.tip("Values, separated by commas: a factor of the vehicle's value (0.7x), a "
                                       "number in the unit shown, or a value with its own unit; each value is "
                                       "one run, and every picked parameter takes it.", "sens-values")],
                      className="field-with-help"),
        ], className="toolbar"),
        html.Div([
            html.Label("maneuver", htmlFor="sens-maneuver"),
            dcc.Dropdown(id="sens-maneuver", options=maneuver_options(), value=CURRENT, clearable=False,
                         style={"width": "480px"}),
        ], className="toolbar"),
        html.Div([
            html.Label("metric", htmlFor="sens-channel"),
            dcc.Dropdown(id="sens-channel", options=metric_options(None), value="max_yaw_rate", clearable=False,
                         style={"width": "380px"}),
            html.Label("statistic of a channel", htmlFor="sens-stat", className="muted"),
            dcc.Dropdown(id="sens-stat", options=[{"label": label, "value": v} for v, label in STATISTICS],
                         value="max", clearable=False, style={"width": "120px"}),
            html.Button("Run sweep", id="sens-run", className="primary"),
            html.Button("Clear plot", id="sens-clear"),
        ], className="toolbar"),
        html.Div(id="sens-message", className="general-errors"),
        html.Div(id="sens-progress"),
        dcc.Graph(id="sens-plot", figure=sweep_figure([])),
        dcc.Interval(id="sens-poll", interval=700, disabled=True),
        dcc.Store(id="sens-job"),
        dcc.Store(id="sens-shown", data=[]),
    ])


def _unit_text(paths) -> str:
    units = []
    for path in paths:
        p = _parameter(path)
        shown = common.display(p.unit, p.path)[0] if p else ""
        units.append(shown or "-")
    if not units:
        return ""
    same = len(set(units)) == 1
    return (f"numbers in {units[0]}" if same else "numbers in " + ", ".join(units)) + "; or factors such as 0.7x"


def _shown_value(path: str, value) -> str:
    p = _parameter(path)
    unit, factor = common.display(p.unit, p.path) if p else ("", 1.0)
    return f"{common.fmt(value * factor, 4)} {unit}".rstrip() if isinstance(value, (int, float)) else str(value)


def sweep_figure(sweeps: list[dict]) -> go.Figure:
    """The finished sweeps overlaid: one line per sweep, x the first parameter's value in its display unit
    when every sweep has the same first parameter, else the factor of the vehicle's value."""
    fig = go.Figure()
    if not sweeps:
        fig.update_layout(height=400, annotations=[dict(text="run a sweep: each finished sweep is added here",
                                                        showarrow=False)])
        return fig
    firsts = {s["paths"][0] for s in sweeps}
    by_value = len(firsts) == 1
    first = next(iter(firsts))
    p = _parameter(first)
    unit, factor = common.display(p.unit, p.path) if p else ("", 1.0)
    metrics = list(dict.fromkeys(s["metric"] for s in sweeps))
    for k, s in enumerate(sweeps):
        points = s["points"]
        xs = [pt["values"][s["paths"][0]] * factor if by_value else pt["factor"] for pt in points]
        ys = [pt["metric"] * s["factor"] if math.isfinite(pt["metric"]) else None for pt in points]
        text = ["<br>".join([*(f"{path} = {_shown_value(path, v)}" for path, v in pt["values"].items()),
                             files.scrub(pt["reason"])]) for pt in points]
        fig.add_scatter(x=xs, y=ys, mode="lines+markers", name=s["label"], text=text, hoverinfo="text+y",
                        line=dict(color=outputs.RUN_PALETTE[k % len(outputs.RUN_PALETTE)]))
    failed = sum(1 for s in sweeps for pt in s["points"] if not math.isfinite(pt["metric"]))
    xtitle = f"{first} [{unit}]".replace(" []", "") if by_value else "factor of the vehicle's value"
    ytitle = f"{metrics[0]} [{sweeps[0]['unit']}]".replace(" []", "") if len(metrics) == 1 else \
        "metric (see the legend)"
    fig.update_layout(xaxis_title=xtitle, yaxis_title=ytitle, height=440, legend=dict(orientation="h", y=-0.25),
                      title=f"{len(sweeps)} sweep(s)" + (f", {failed} case(s) without a value" if failed else ""),
                      margin=dict(l=70, r=10, t=40, b=40))
    return fig


def sweep_line(job) -> dict | None:
    """What the plot needs of a finished sweep job of this screen (None for another job, or one not kept)."""
    result = job.result if job is not None and job.status == jobs.DONE else None
    if not isinstance(result, dict) or not isinstance(result.get("about"), dict) or not result["about"]:
        return None
    info, points_in = result["about"], result["points"]
    unit_si = info["unit"]
    shown, factor = common.display(unit_si, info["metric"])
    base = info["base"]
    points = []
    for pt in points_in:
        first = info["paths"][0]
        ratio = pt["values"][first] / base[first] if base.get(first) else math.nan
        points.append({**pt, "factor": ratio})
    paths = ", ".join(path.rsplit(".", 2)[-2] + "." + path.rsplit(".", 1)[-1] if path.count(".") > 1 else path
                      for path in info["paths"])
    return {"label": f"{job.id}: {info['metric']} vs {paths} ({info['maneuver']})", "paths": info["paths"],
            "metric": info["metric"], "unit": shown, "factor": factor, "points": points}


def register(app, queue: jobs.JobQueue, simulate_fn) -> None:
    @app.callback(Output("sens-unit", "children"), Input("sens-parameter", "value"))
    def unit(paths):
        try:
            return _unit_text(parameter_paths(paths))
        except InputError:
            return ""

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
    def start(_n, picked, text, channel, stat, _vehicle_revision, _maneuver_revision, exec_values, session, choice):
        from dash import ctx

        try:
            tab = app.vdlab_sessions.require(session)  # this tab's vehicle and maneuver, kept by the server
            paths = parameter_paths(picked)
            if not paths:
                raise InputError([Problem("parameter", "pick at least one parameter to sweep")])
            texts = value_list(text)
            values = {path: explicit_values(texts, _parameter(path)) for path in paths}
            mspec = maneuver_spec(choice, tab.maneuver_spec)
            maneuver = tab.maneuver if not choice else input_signals.build(mspec)
            stat = stat if stat in dict(STATISTICS) else "max"
            if not isinstance(channel, str) or channel not in {o["value"] for o in metric_options(mspec)}:
                raise InputError([Problem("metric", f"{limits._shown(channel)} is neither a channel nor a metric "
                                          f"of {getattr(maneuver, 'name', 'the maneuver')}", channel)])
            metric = metric_name(mspec, channel, stat)
            cases = []
            for path in paths:  # each parameter's values read in its own unit; the cases change them together
                resolved = sweep_runs.plan(tab.vehicle, [path], values[path], metric,
                                           [m.name for m in declared_metrics(mspec)])
                cases = [{**(cases[i] if cases else {}), **case} for i, case in enumerate(resolved)]
            for case in cases:
                tab.vehicle.with_changes(case)  # the parameters changed together: still a valid vehicle
            form = {s["id"]["key"]: v for s, v in zip(ctx.states_list[6], exec_values)}
            exec_args, problems = execution.execution_from_form(form)
            if problems:
                raise InputError(problems)
            if specs.is_standard(maneuver):
                exec_args = {k: v for k, v in exec_args.items() if k in execution.STANDARD_KEYS}
            execution.check(tab.vehicle, maneuver, exec_args)
        except InputError as exc:
            return no_update, common.error_list(str(pr) for pr in exc.problems), no_update
        about = {"paths": paths, "metric": metric, "unit": metric_unit(mspec, metric),
                 "base": {path: tab.vehicle.get(path) for path in paths}, "maneuver": specs.summary(maneuver)}
        job = queue.submit(sweep_runs.sweep_task, simulate_fn, tab.vehicle_store, mspec, exec_args, cases, metric,
                           about, label=f"sweep {', '.join(paths)}", session=session or "", kind="sweep")
        return {"id": job.id}, common.note(f"queued {job.id}: {len(cases)} case(s), {metric}"), False

    @app.callback(
        Output("sens-shown", "data"),
        Output("sens-progress", "children"),
        Output("sens-poll", "disabled", allow_duplicate=True),
        Input("sens-poll", "n_intervals"),
        State("sens-job", "data"),
        State("sens-shown", "data"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def poll(_n, info, shown, session):
        job_id = info.get("id") if isinstance(info, dict) else None
        job = queue.get(job_id, session or "") if isinstance(job_id, str) else None
        if job is None:
            return no_update, None, True
        status = execution.jobs_table([job.summary()])
        if job.status != jobs.DONE:
            return no_update, status, job.status == jobs.FAILED
        shown = [s for s in shown if isinstance(s, str)] if isinstance(shown, list) else []
        return (shown + [job.id] if job.id not in shown else shown)[-MAX_SHOWN:], status, True

    @app.callback(Output("sens-shown", "data", allow_duplicate=True), Input("sens-clear", "n_clicks"),
                  prevent_initial_call=True)
    def clear(_n):
        return []

    @app.callback(Output("sens-plot", "figure"), Input("sens-shown", "data"), State("session-id", "data"))
    def draw(shown, session):
        tab = app.vdlab_sessions.get(session)
        ids = [s for s in shown if isinstance(s, str)][:MAX_SHOWN] if isinstance(shown, list) else []
        lines = []
        for job_id in ids:
            line = sweep_line(queue.get(job_id, tab.id)) if tab is not None else None
            if line is not None:
                lines.append(line)
        return sweep_figure(lines)
