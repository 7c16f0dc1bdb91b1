"""The vdlab web app: a thin Dash layer over the Python API.

``create_app()`` builds the Dash application (one tab per screen);
``serve(host, port)`` runs it. Per-tab state lives on the server, in the
session a page load opens (:mod:`vdlab.app.sessions`: the vehicle, the
maneuver); the page holds the session id and revision numbers only. The job
queue is shared; its jobs are independent and run in worker processes
(:mod:`vdlab.app.jobs`).

Every callback request is bounded before Dash reads it
(:func:`vdlab.app.limits.check_request`), and an exception that a callback
lets through is shown in the page (``app-error``), never as a traceback. The
app binds to 127.0.0.1 unless told otherwise; it checks the ``Host`` header of
every request, and requires a token when bound beyond loopback
(:mod:`vdlab.app.access`).
"""

from __future__ import annotations

import logging
import socket
from pathlib import Path
from typing import Callable, Iterable

import dash
from dash import dcc, html

import vdlab
from vdlab.app import access, common, execution, help as help_screen, input_signals, jobs, limits, outputs, \
    sensitivity, sessions as tab_sessions, theory, vehicle_data
from vdlab.errors import InputError

log = logging.getLogger(__name__)

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8050

ASSETS = Path(__file__).with_name("assets")  # vdlab.css (page frame, light and dark scheme) and vdlab.js

SCREENS = (
    ("vehicle", vehicle_data.TITLE), ("signals", input_signals.TITLE), ("execution", execution.TITLE),
    ("outputs", outputs.TITLE), ("theory", theory.TITLE), ("sensitivity", sensitivity.TITLE),
    ("help", help_screen.TITLE),
)


def _layout(sessions: tab_sessions.Sessions):
    """The page of one browser tab: built per page load, with a new server session and the default vehicle."""
    session = sessions.open()
    if session is None:
        return html.Div([html.H1("vdlab"), common.note(
            f"The app has {len(sessions)} tabs open, as many as it keeps, all in use within the last "
            f"{limits.SESSION_IDLE_S / 60:g} minutes: close a tab, or try again later.", "error", id="app-full")])
    bodies = {
        "vehicle": vehicle_data.layout(session.vehicle), "signals": input_signals.layout(),
        "execution": execution.layout(), "outputs": outputs.layout(), "theory": theory.layout(),
        "sensitivity": sensitivity.layout(), "help": help_screen.layout(),
    }
    return html.Div([
        dcc.Store(id="session-id", data=session.id),
        dcc.Store(id="vehicle-store", data=session.page_store()),
        dcc.Store(id="maneuver-store"),
        dcc.Store(id="runs-store", data=[]),
        dcc.Interval(id="jobs-poll", interval=500, disabled=False),
        html.A("Skip to content", href="#screen-panel", className="skip-link"),
        html.Header([
            html.H1(["vdlab ", html.Span(f"vehicle dynamics laboratory {vdlab.__version__}", className="muted")]),
            html.Button([html.Span("Screen: ", className="visually-hidden"), html.Span(id="screens-menu-current")],
                        id="screens-menu", className="menu-button", type="button",
                        **{"aria-controls": "screens", "aria-expanded": "false"}),
        ], className="app-header"),
        html.Main([
            html.Div(id="app-error", role="alert"),
            dcc.Tabs(id="screens", value="vehicle", children=[
                dcc.Tab(label=title, value=key, id=f"tab-{key}", children=html.Div(
                    [html.H2(title, className="visually-hidden"), bodies[key]], id=f"screen-{key}"))
                for key, title in SCREENS
            ]),
        ]),
    ])


def _on_error(err: Exception):
    """What a callback's escaping exception becomes: a message at the top of the page (outputs unchanged)."""
    if isinstance(err, InputError):
        text = str(err)
    else:
        log.error("callback failed", exc_info=err)
        text = f"the server could not answer this request ({type(err).__name__}: {err})"
    dash.set_props("app-error", {"children": common.note(text, "error", id="app-error-note")})


def _guard_requests(server) -> None:
    """Refuse a callback request that is too large before Dash decodes its values (413, with the reason), and
    answer one that fits no callback (an exception in Dash before the callback runs) with 400, not a traceback."""
    from flask import request
    from werkzeug.exceptions import HTTPException

    @server.errorhandler(Exception)
    def malformed(err):
        if isinstance(err, HTTPException):
            return err
        log.warning("request refused: %s: %s", type(err).__name__, err)
        if request.path.endswith("/_dash-update-component"):
            return "400: the request does not fit the app's callbacks", 400, {"Content-Type": "text/plain"}
        return "500: the server could not answer this request", 500, {"Content-Type": "text/plain"}

    @server.before_request
    def check_size():
        if not request.path.endswith("/_dash-update-component") or request.method != "POST":
            return None
        body = request.get_json(silent=True)  # Flask keeps it: Dash reads the same decoded body
        why = "the request is not JSON" if body is None else limits.check_request(body)
        if why is None:
            return None
        return f"413: {why}", 413, {"Content-Type": "text/plain; charset=utf-8"}


def create_app(simulate: Callable | None = None, queue: jobs.JobQueue | None = None, workers: int = 1,
               warm: bool = False, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, token: str | None = None,
               allowed_hosts: Iterable[str] = ()) -> dash.Dash:
    """The Dash app.

    ``simulate`` replaces ``vdlab.simulate`` (same signature) for the runs of
    open- and closed-loop maneuvers; it is called in the worker process, so it
    must be a module-level function (it is pickled by reference). ``queue`` is
    the job queue (default: one of ``workers`` processes, started on the first
    job); ``warm`` queues the warm-up run at once, so that the worker compiles
    the run loop while the first page loads. ``host`` and ``allowed_hosts``
    are the names requests may give in their ``Host`` header; ``token``, when
    given, is required of every request (:mod:`vdlab.app.access`).
    """
    app = dash.Dash(__name__, title="vdlab", suppress_callback_exceptions=True, update_title=None,
                    on_error=_on_error, assets_folder=str(ASSETS))
    app.index_string = app.index_string.replace("<html>", '<html lang="en">', 1)
    queue = queue or jobs.JobQueue(workers=workers)
    if warm:
        queue.warm()
    sessions = tab_sessions.Sessions(on_close=queue.drop_session)
    app.server.config["MAX_CONTENT_LENGTH"] = limits.MAX_REQUEST_BYTES
    access.install(app.server, host, port, token, allowed_hosts)
    _guard_requests(app.server)
    app.layout = lambda: _layout(sessions)
    app.vdlab_queue, app.vdlab_sessions = queue, sessions  # for the screens, scripts and tests
    vehicle_data.register(app, sessions)
    input_signals.register(app, sessions)
    execution.register(app, queue, simulate, sessions)
    outputs.register(app, queue, sessions)
    theory.register(app, sessions)
    sensitivity.register(app, queue, simulate)
    _docs_route(app)
    return app


def _docs_route(app) -> None:
    """Serve the manual's markdown pages (``/docs/<page>``) as text, or say that a page is still to come."""
    from flask import abort, send_from_directory

    folder = common.repo_docs_dir()

    @app.server.route("/docs/<path:page>")
    def docs(page):  # pragma: no cover - exercised through the browser
        if not page.endswith(".md") or ".." in Path(page).parts:
            abort(404)
        if not (folder / page).is_file():
            return (f"The manual page docs/{page} is not written yet.", 404, {"Content-Type": "text/plain"})
        return send_from_directory(folder, page, mimetype="text/plain")


def start_message(host: str, port: int, token: str | None) -> str:
    """What the server prints at start: its address, with the token it requires (if any)."""
    shown = host if host not in access.WILDCARDS else socket.gethostname()
    shown = f"[{shown}]" if ":" in shown else shown
    address = f"http://{shown}:{port}/" + (f"?token={token}" if token else "")
    text = f"vdlab app on {address} (Ctrl+C to stop)"
    if token:
        text += "\n  the address carries the token this server requires: give it only to the people who may use it"
    return text


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, debug: bool = False, workers: int = 1,
          token: str | None = None, allowed_hosts: Iterable[str] = ()) -> None:
    """Run the app until interrupted; prints the address. The worker warms up while the server starts.

    Bound to loopback (the default), the app needs no token; bound to any
    other address it requires ``token``, or one it makes and prints in the
    address (``http://host:port/?token=...``). ``allowed_hosts`` adds names the
    server answers to besides the bound one (e.g. the machine's DNS name).
    """
    import signal
    import sys
    import threading

    token = access.token_for(host, token)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # stop the worker processes on terminate too
    app = create_app(workers=workers, warm=True, host=host, port=port, token=token, allowed_hosts=allowed_hosts)
    print(start_message(host, port, token), flush=True)
    try:
        app.run(host=host, port=port, debug=debug)
    finally:
        app.vdlab_queue.shutdown()
