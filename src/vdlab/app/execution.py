"""Screen 3, execution data and Run: initial speed and gear, simulated time, step, output rate, and a switch
for each control system of the vehicle (ABS, ESC: :data:`SYSTEMS`).

Run checks the execution data at once (``check_execution``: bad values are
shown at their fields and nothing is queued), then queues the run in the
shared :class:`~vdlab.app.jobs.JobQueue`, which runs it in a worker process.
The runs of this tab are listed with their progress, polled twice a second; a
failed run shows its reason, and a waiting or running one can be cancelled. A
standard maneuver sets its own speed, gear and simulated time from its
characteristic values: only the integration step the output rate and the
integration method apply to it.

The switches show the tab's vehicle's own settings and edit them (``brakes.abs_enabled``,
``brakes.esc_enabled``, ``brakes.tcs_enabled``: the vehicle data screen shows the same values). The vehicle and maneuver of a run are
the tab's own, from its server session;
a run larger than the app takes (:func:`vdlab.app.limits.check_run_size`) is
refused at its fields, and the queue refuses a tab that already has as many
jobs waiting as it takes.
"""

from __future__ import annotations

from dash import ALL, Input, Output, State, ctx, dcc, html, no_update

from vdlab.app import common, jobs, limits, specs, tasks
from vdlab.app.sessions import UNKNOWN
from vdlab.errors import InputError, Problem
from vdlab.params.schema import parameter
from vdlab.sim.simulate import METHODS

TITLE = "Execution"

# (key, SI unit, label, default text, help). The defaults are simulate()'s own.
FIELDS = (
    ("initial_speed", "m/s", "initial speed", "", "speed at t = 0; blank: the maneuver's"),
    ("initial_gear", None, "initial gear", "", "gear at t = 0 (-1 reverse, 0 neutral); blank: the maneuver's, "
                                              "else the highest gear at 2000 rpm or more"),
    ("duration", "s", "simulation time", "", "simulated time; blank: the maneuver's"),
    ("dt", "s", "integration step", "0.001", "0 < dt <= 0.01 s"),
    ("output_rate", "Hz", "output rate", "100", "rows per second of the channel table, at most 1/dt"),
    ("method", None, "integration method", "", "blank: ab3 (Adams-Bashforth, one rhs evaluation per step) up to "
                                               f"dt = 1 ms, rk4 above; or one of {', '.join(METHODS)}"),
)


def execution_from_form(values: dict[str, str]) -> tuple[dict, list[Problem]]:
    """simulate() keyword arguments from the form; blank fields are left to the maneuver."""
    out: dict = {}
    problems: list[Problem] = []
    for key, unit, *_ in FIELDS:
        try:
            text = limits.text_value(key, values.get(key) or "", limits.MAX_QUANTITY_CHARS).strip()
            if not text:
                continue
            if key == "method":
                out[key] = text  # a name, checked with the rest by check_execution
            elif key == "initial_gear":
                try:
                    out[key] = int(text)
                except ValueError:
                    problems.append(Problem(key, f"got {text!r}, expected an integer gear", text))
            else:
                out[key] = common.to_change(text, unit, key)
        except InputError as exc:
            problems += exc.problems
    return out, problems


STANDARD_KEYS = ("dt", "output_rate", "method")  # the execution data a standard maneuver takes

# (vehicle parameter, label): one switch per control system; its help is the parameter's own description
SYSTEMS = (("brakes.abs_enabled", "ABS"), ("brakes.esc_enabled", "ESC"), ("brakes.tcs_enabled", "TCS"))


def systems_on(vehicle) -> list[str]:
    """The switches that are on for ``vehicle``: the paths of its systems that are enabled."""
    return [path for path, _ in SYSTEMS if vehicle.get(path)]


def systems_from_form(value, vehicle):
    """``vehicle`` with each system on where its switch is in ``value`` (a list of paths), off elsewhere (the
    same vehicle where nothing changes)."""
    paths = [path for path, _ in SYSTEMS]
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) and v in paths for v in value):
        raise InputError([Problem("systems", f"got {str(value)[:80]!r}, expected a list of some of {paths}",
                                  str(value)[:80])], source="execution data")
    changes = {path: path in value for path in paths if bool(vehicle.get(path)) != (path in value)}
    return vehicle.with_changes(changes) if changes else vehicle


def check(vehicle, maneuver, execution: dict) -> None:
    """Raise InputError for bad execution data before anything is queued."""
    if specs.is_standard(maneuver):
        extra = [k for k in execution if k not in STANDARD_KEYS]
        if extra:
            raise InputError([Problem(k, f"set by the standard maneuver {maneuver.name} (its values on the Input "
                                      "signals screen); leave this field blank", execution[k]) for k in extra],
                             source="execution data")
    try:
        from vdlab.sim.simulate import check_execution
    except ImportError:
        return
    if specs.is_standard(maneuver):
        check_execution(vehicle, None, duration=1.0, **execution)  # its runs are checked in the worker, each
    else:
        checked, _ = check_execution(vehicle, maneuver, **execution)
        limits.check_run_size(checked)


def maneuver_note(maneuver) -> html.Div | None:
    if specs.is_standard(maneuver):
        return common.note(f"{maneuver.name} is a standard test: its speed, gear and simulated time come from its "
                           "values on the Input signals screen; the integration step, output rate and method apply.",
                           "info", id="exec-standard-note")
    return None


def layout() -> html.Div:
    ok, why = tasks.simulation_available()
    rows = []
    for key, unit, label, default, doc in FIELDS:
        shown_unit = common.display(unit, key)[0] if unit else ""
        rows.append(html.Div([
            html.Label(label, className="param-label", title=doc, htmlFor=common.dom_id({"type": "exec", "key": key})),
            dcc.Input(id={"type": "exec", "key": key}, type="text", value=default, debounce=False,
                      className="param-input", placeholder="from the maneuver" if not default else ""),
            html.Span(shown_unit, className="param-unit"),
            common.help_icon(doc),
            html.Span(doc, className="param-typical"),
            html.Div(id={"type": "exec-error", "key": key}, className="param-error"),
        ], className="param-row"))
    return html.Div([
        html.Div(common.note(why, "warning") if not ok else None, id="exec-availability"),
        html.Div(id="exec-maneuver-note"),
        html.Div(rows),
        html.Div([
            html.Span("control systems", className="param-label"),
            dcc.Checklist(id="exec-systems", options=[{"label": label, "value": path} for path, label in SYSTEMS],
                          value=[], inline=True, className="param-input"),
            common.help_icon("; ".join(f"{label}: {parameter(path).description}" for path, label in SYSTEMS)),
            html.Div(id="exec-systems-error", className="param-error"),
        ], className="param-row"),
        html.Div([
            html.Label("run label", htmlFor="exec-label"),
            dcc.Input(id="exec-label", type="text", placeholder="optional name for the run",
                      style={"width": "320px"}),
            html.Button("Run", id="exec-run", className="primary"),
        ], className="toolbar"),
        html.Div(id="exec-message", className="general-errors"),
        html.H4("Runs"),
        html.Div(id="jobs-table"),
    ])


def jobs_table(summaries: list[dict]) -> html.Table | html.Div:
    if not summaries:
        return html.Div("no runs yet", className="muted")
    rows = []
    for s in reversed(summaries):
        bar = html.Progress(value=str(s["progress"]), max="1", className="job-progress")
        status = html.Span(s["status"], className=f"job-status job-{s['status']}")
        elapsed = f"{s['elapsed']:.1f} s" if s["elapsed"] is not None else ""
        active = s["status"] in (jobs.QUEUED, jobs.RUNNING)
        cancel = html.Button("cancel", id={"type": "job-cancel", "job": s["id"]}, className="small-button job-cancel",
                             title="stop this job") if active else None
        rows.append(html.Tr([html.Td(s["id"]), html.Td(s["label"]), html.Td([status, " ", cancel]),
                             html.Td([bar, f" {100 * s['progress']:.0f} %"]), html.Td(elapsed),
                             html.Td(s["message"], className="job-message")], id=f"job-row-{s['id']}"))
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in ("run", "label", "status", "progress", "time",
                                                                 "reason / notes")])),
                       html.Tbody(rows)], className="jobs", id="jobs-list")


def register(app, queue: jobs.JobQueue, simulate_fn, sessions) -> None:
    """``simulate_fn`` (or None for ``vdlab.simulate``) runs in the worker: a module-level function.
    ``sessions`` holds each tab's vehicle and maneuver."""

    @app.callback(Output("exec-maneuver-note", "children"),
                  Output({"type": "exec", "key": ALL}, "disabled"),
                  Input("maneuver-store", "data"),
                  State({"type": "exec", "key": ALL}, "id"),
                  State("session-id", "data"))
    def about(_spec, ids, session_id):
        maneuver = sessions.require(session_id).maneuver
        standard = specs.is_standard(maneuver)
        return maneuver_note(maneuver), [standard and i["key"] not in STANDARD_KEYS for i in ids]

    @app.callback(Output("exec-systems", "value"),
                  Output("vehicle-store", "data", allow_duplicate=True),
                  Output("exec-systems-error", "children"),
                  Input("vehicle-store", "data"),
                  Input("exec-systems", "value"),
                  State("session-id", "data"),
                  prevent_initial_call="initial_duplicate")
    def systems(_vehicle, switches, session_id):
        """A new vehicle sets the switches; a switch edits the vehicle (one callback: they depend on each other)."""
        session = sessions.require(session_id)
        if ctx.triggered_id != "exec-systems":
            return systems_on(session.vehicle), no_update, None
        try:
            vehicle = systems_from_form(switches, session.vehicle)
            if vehicle is session.vehicle:
                return no_update, no_update, None
            return no_update, session.set_vehicle(vehicle, edited=True), None
        except InputError as exc:
            return systems_on(session.vehicle), no_update, common.error_list([str(p) for p in exc.problems])

    @app.callback(
        Output("exec-message", "children"),
        Output({"type": "exec-error", "key": ALL}, "children"),
        Output("jobs-poll", "disabled", allow_duplicate=True),
        Input("exec-run", "n_clicks"),
        State({"type": "exec", "key": ALL}, "value"),
        State("exec-label", "value"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def run(_n, values, label, session_id):
        keys = [o["id"]["key"] for o in ctx.outputs_list[1]]
        form = {s["id"]["key"]: v for s, v in zip(ctx.states_list[0], values)}
        try:
            session = sessions.require(session_id)
            execution, problems = execution_from_form(form)
            label = limits.text_value("label", label or "", 200).strip()
            if problems:
                raise InputError(problems, source="execution data")
            vehicle, maneuver = session.vehicle, session.maneuver
            if specs.is_standard(maneuver):  # the other fields are disabled: the test sets them
                execution = {k: v for k, v in execution.items() if k in STANDARD_KEYS}
            check(vehicle, maneuver, execution)
            name = label or f"{vehicle.name} / {specs.summary(maneuver)}"
            job = queue.submit(tasks.run_task, simulate_fn, session.vehicle_store, session.maneuver_spec, execution,
                               label=name, session=session.id,
                               finish=lambda data: tasks.result_from_payload(data, vehicle, maneuver),
                               record={"vehicle": session.vehicle_store, "maneuver_spec": session.maneuver_spec,
                                       "execution": execution})
        except InputError as exc:
            by_key: dict[str, list[str]] = {}
            rest = []
            for p in exc.problems:
                (by_key.setdefault(p.path, []).append(p.message) if p.path in keys else rest.append(str(p)))
            return (html.Div([html.B("not run: "), common.error_list(rest)] if rest else
                             [html.B("not run: "), "fix the marked fields"],
                             className="error-box", id="exec-error-box"),
                    [common.error_list(by_key[k]) if k in by_key else None for k in keys], no_update)
        return common.note(f"queued {job.id}: {name}", "ok"), [None] * len(keys), False

    @app.callback(
        Output("exec-message", "children", allow_duplicate=True),
        Output("jobs-poll", "disabled", allow_duplicate=True),
        Input({"type": "job-cancel", "job": ALL}, "n_clicks"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def cancel(_clicks, session_id):
        target = ctx.triggered_id
        clicked = ctx.triggered[0].get("value") if ctx.triggered else None
        if not isinstance(target, dict) or not clicked:
            return no_update, no_update  # the buttons were drawn again, not clicked
        job = queue.cancel(target.get("job"), sessions.require(session_id).id)
        if job is None:
            return common.note("that job has already finished", "info"), False
        return common.note(f"cancelled {job.id}: {job.label}", "ok"), False

    @app.callback(
        Output("jobs-table", "children"),
        Output("runs-store", "data"),
        Output("jobs-poll", "disabled"),
        Input("jobs-poll", "n_intervals"),
        State("session-id", "data"),
        State("runs-store", "data"),
    )
    def poll(_n, session_id, known):
        session = sessions.get(session_id)
        if session is None:
            return common.note(UNKNOWN, "error"), no_update, True
        mine = queue.of_session(session.id)
        summaries = queue.summaries(session.id, "run")
        finished = [{"id": j.id, "label": j.label} for j in mine if j.kind == "run" and j.status == jobs.DONE]
        busy = any(j.status in (jobs.QUEUED, jobs.RUNNING) for j in mine)
        return jobs_table(summaries), (finished if finished != (known or []) else no_update), not busy

