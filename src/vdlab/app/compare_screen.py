"""Screen: the model comparison — the tab's vehicle and maneuver through the model ladder, overlaid.

The screen of ``vdlab compare``: the models picked run as one job of the
shared queue (:func:`vdlab.app.compare_runs.compare_task`); yaw rate, lateral
acceleration and sideslip against time and the trajectories are drawn one
line per model, with the table of peaks of :func:`vdlab.sim.ladder.peaks`.
The models and their descriptions are those the ladder declares
(:data:`vdlab.sim.ladder.MODELS`, :data:`~vdlab.sim.ladder.MODEL_DESCRIPTIONS`).
"""

from __future__ import annotations

import math

from dash import Input, Output, State, dcc, html, no_update
from plotly.subplots import make_subplots

from vdlab.app import common, compare_runs, jobs, limits, specs, tasks
from vdlab.app import help as help_screen
from vdlab.errors import InputError, Problem

TITLE = "Model comparison"
DEFAULT_MODELS = ("kinematic", "single_track", "full")
DEG = 180.0 / math.pi
COLORS = ("#1a56b0", "#e8590c", "#2b8a3e", "#862e9c")  # one per model, the same in every panel


def models() -> tuple[tuple[str, str], ...]:
    from vdlab.sim.ladder import MODEL_DESCRIPTIONS, MODELS

    return tuple((m, MODEL_DESCRIPTIONS.get(m, "")) for m in MODELS)


def execution_of(duration_text) -> dict:
    """The comparison's execution data: the simulated time when given (blank: the maneuver's)."""
    text = limits.text_value("duration", duration_text or "", limits.MAX_QUANTITY_CHARS).strip()
    if not text:
        return {}
    from vdlab.units import UnitError, to_si

    value = common.to_change(text, "s", "duration")
    try:
        seconds = to_si(value, "s")
    except UnitError as exc:
        raise InputError([Problem("duration", f"{exc}; expected a time in s", text)]) from None
    if not (math.isfinite(seconds) and seconds > 0):
        raise InputError([Problem("duration", f"got {text!r}, expected a time greater than 0 s", text)])
    return {"duration": seconds}


def picked(values) -> list[str]:
    known = [m for m, _ in models()]
    chosen = [m for m in known if isinstance(values, list) and m in values]
    if not chosen:
        raise InputError([Problem("models", f"pick at least one model ({', '.join(known)})")])
    return chosen


def figure(results: dict):
    """Yaw rate, lateral acceleration and sideslip against time, and the trajectory, one line per model."""
    fig = make_subplots(rows=2, cols=2, subplot_titles=("yaw rate [deg/s]", "lateral acceleration [m/s²]",
                                                        "sideslip [deg]", "trajectory"))
    for k, (name, res) in enumerate(results.items()):
        t = res.time
        line = dict(color=COLORS[k % len(COLORS)])
        for (row, col, y) in ((1, 1, res["yaw_rate"] * DEG), (1, 2, res["ay"]), (2, 1, res["sideslip"] * DEG)):
            fig.add_scatter(x=t, y=y, name=name, legendgroup=name, showlegend=(row, col) == (1, 1), row=row, col=col,
                            mode="lines", line=line)
        fig.add_scatter(x=res["x"], y=res["y"], name=name, legendgroup=name, showlegend=False, row=2, col=2,
                        mode="lines", line=line)
    for row, col in ((1, 1), (1, 2), (2, 1)):
        fig.update_xaxes(title_text="time [s]", row=row, col=col)
    fig.update_xaxes(title_text="X [m]", row=2, col=2)
    fig.update_yaxes(title_text="Y [m]", row=2, col=2)
    fig.update_layout(height=640, margin=dict(l=60, r=10, t=40, b=40))
    return fig


def peaks_table(results: dict, errors: dict) -> html.Table:
    from vdlab.sim.ladder import peaks

    head = ("model", "max |yaw rate| [deg/s]", "max |a_y| [m/s²]", "max |sideslip| [deg]", "final speed [km/h]",
            "stop")
    rows = [html.Tr([html.Td(r["model"]), html.Td(f"{r['max_yaw_rate_deg_s']:.3f}"),
                     html.Td(f"{r['max_ay_m_s2']:.3f}"), html.Td(f"{r['max_sideslip_deg']:.3f}"),
                     html.Td(f"{r['final_speed_km_h']:.2f}"), html.Td(r["stop_reason"])]) for r in peaks(results)]
    rows += [html.Tr([html.Td(m), html.Td(common.error_list([why]), colSpan=5)]) for m, why in errors.items()]
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(rows)], className="peaks-table",
                      id="compare-peaks")


def finished(data: dict, vehicle, maneuver) -> dict:
    """What a finished comparison keeps in the server: model -> Result or the reason it did not run."""
    out = {}
    for model, item in data.items():
        out[model] = tasks.result_from_payload(item["payload"], vehicle, maneuver) if "payload" in item \
            else str(item.get("error", "did not run"))
    return out


def layout() -> html.Div:
    options = [{"label": html.Span([html.B(m), f" — {d}"]), "value": m} for m, d in models()]
    return html.Div([
        html.P("The vehicle and maneuver of this tab (Vehicle data, Input signals or Closed loop) through the "
               "models picked; each model reads the same inputs and fills the same channels."),
        html.Div([
            html.Fieldset([html.Legend("Models"),
                           dcc.Checklist(id="compare-models", options=options, value=list(DEFAULT_MODELS))]),
        ]),
        html.Div([
            html.Label("simulation time", htmlFor="compare-duration", className="param-label"),
            dcc.Input(id="compare-duration", type="text", value="", placeholder="from the maneuver",
                      className="param-input"),
            html.Span("s", className="param-unit"),
            help_screen.tip("Simulated time of every model; blank: the maneuver's own (a standard test sets its "
                            "own).", "compare-duration"),
            html.Span("", className="param-typical"),
            html.Div(id="compare-duration-error", className="param-error"),
        ], className="param-row"),
        html.Div([html.Button("Compare", id="compare-run", className="primary"),
                  common.docs_link("models.md", "the model ladder in the manual")], className="toolbar"),
        html.Div(id="compare-message"),
        dcc.Store(id="compare-job"),
        dcc.Interval(id="compare-poll", interval=500, disabled=True),
        dcc.Graph(id="compare-figure", config={"displaylogo": False}),
        html.Div(id="compare-table"),
    ])


def register(app, queue: jobs.JobQueue, simulate_fn, sessions) -> None:
    @app.callback(
        Output("compare-job", "data"), Output("compare-message", "children"),
        Output("compare-duration-error", "children"), Output("compare-poll", "disabled"),
        Input("compare-run", "n_clicks"),
        State("compare-models", "value"), State("compare-duration", "value"), State("session-id", "data"),
        prevent_initial_call=True,
    )
    def run(_n, chosen, duration, session_id):
        session = sessions.require(session_id)
        try:
            execution = execution_of(duration)
        except InputError as exc:
            return no_update, no_update, common.error_list([p.message for p in exc.problems]), no_update
        try:
            names = picked(chosen)
            vehicle, maneuver = session.vehicle, session.maneuver
            if specs.is_standard(maneuver) and execution:
                raise InputError([Problem("duration", f"set by the standard maneuver {maneuver.name}; leave it "
                                          "blank", duration)])
            label = f"compare {', '.join(names)}: {vehicle.name} / {specs.summary(maneuver)}"
            job = queue.submit(compare_runs.compare_task, simulate_fn, session.vehicle_store, session.maneuver_spec,
                               names, execution, label=label, session=session.id, kind="compare",
                               finish=lambda data: finished(data, vehicle, maneuver))
        except InputError as exc:
            return no_update, html.Div([html.B("not compared: "), common.error_list([str(p) for p in exc.problems])],
                                       className="error-box", id="compare-error"), None, no_update
        return job.id, common.note(f"queued {job.id}: {label}", "info", id="compare-queued"), None, False

    @app.callback(
        Output("compare-figure", "figure"), Output("compare-table", "children"),
        Output("compare-message", "children", allow_duplicate=True), Output("compare-poll", "disabled",
                                                                            allow_duplicate=True),
        Input("compare-poll", "n_intervals"),
        State("compare-job", "data"), State("session-id", "data"),
        prevent_initial_call=True,
    )
    def poll(_n, job_id, session_id):
        job = queue.get(job_id, sessions.require(session_id).id) if isinstance(job_id, str) else None
        if job is None:
            return no_update, no_update, no_update, True
        if job.status in (jobs.QUEUED, jobs.RUNNING):
            return no_update, no_update, common.note(f"{job.id} {job.status}: {100 * job.progress:.0f} % "
                                                     f"{job.message}", "info", id="compare-progress"), False
        if job.status != jobs.DONE or not isinstance(job.result, dict):
            return no_update, no_update, common.note(f"{job.id} {job.status}: {job.message}", "error",
                                                     id="compare-failed"), True
        results = {m: r for m, r in job.result.items() if not isinstance(r, str)}
        errors = {m: r for m, r in job.result.items() if isinstance(r, str)}
        return figure(results), peaks_table(results, errors), \
            common.note(f"{job.id} done: {len(results)} of {len(job.result)} models ran", "ok",
                        id="compare-done"), True
