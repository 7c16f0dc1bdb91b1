"""The app's answers to what users met on its screens, without a browser: any number of channels, one colour
per run, every upload and download answered, units and limits of the custom signals, the sensitivity
screen's sweeps as the CLI's, edits that are never silently lost, and theory results that say what they are.

Callbacks are called in process through Flask's test client (:class:`dash_requests.DashClient`); finished
runs are made by the test server's stand-in simulation (no compilation) and put in the job queue.
"""

from __future__ import annotations

import base64
import json
import math
import time

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import downloads, jobs, outputs, sensitivity, signal_units, specs, sweep_runs, theory, vehicle_data
from vdlab.app.main import create_app
from vdlab.errors import InputError

from app_server import stand_in  # noqa: E402  (tests/app is on the path of its own tests)
from dash_requests import DashClient, ids_of  # noqa: E402

TIRES = [c.name for c in outputs.registry() if c.group == "tires"]


@pytest.fixture(scope="module")
def app():
    app = create_app(simulate=stand_in, queue=jobs.JobQueue(workers=1))
    yield app
    app.vdlab_queue.shutdown()


@pytest.fixture
def client(app):
    return DashClient(flask_client=app.server.test_client())


def finished_run(app, session_id: str, duration: float = 2.0, output_rate: float = 100.0, label: str = "stand-in"):
    """A finished run of ``session_id`` in the app's queue (the stand-in's sine steer)."""
    queue = app.vdlab_queue
    maneuver = vdlab.maneuvers.get("sine_steer_80")
    result = stand_in(vdlab.load_vehicle("compact_hatchback"), maneuver, duration=duration, output_rate=output_rate)
    with queue._lock:
        job = jobs.Job(id=f"run-t{len(queue._jobs) + 1}", label=label, session=session_id, kind="run",
                       status=jobs.DONE, progress=1.0, result=result)
        queue._jobs[job.id] = job
    return job


# -- 4: any number of channels -------------------------------------------------------------------

def test_all_tire_channels_plot_page_by_page(app):
    assert len(TIRES) > 34  # the group the users picked whole
    job = finished_run(app, "s-pages")
    runs = [(job, job.result)]
    picked = outputs._channels(TIRES)
    assert picked == TIRES  # nothing picked is dropped
    n = outputs.pages(picked)
    assert n == math.ceil(len(TIRES) / outputs.PER_PAGE)
    seen = []
    for page in range(1, n + 1):
        shown, note = outputs.page_of(picked, page)
        assert f"page {page} of {n}" in note and f"of {len(TIRES)}" in note
        seen += shown
    assert seen == TIRES
    assert outputs.page_of(picked, 99)[0] == outputs.page_of(picked, n)[0]  # past the end: the last page
    fig = outputs.time_figure(runs, TIRES)  # one figure of every channel still draws (make_subplots bounds)
    assert len(fig.data) == len(TIRES)


def test_the_draw_callback_answers_for_every_tire_channel(app, client):
    sid, _ = client.session()
    job = finished_run(app, sid)
    status, body = client.call("..output-page.options", inputs=[("output-channels", "value", TIRES)],
                               state=[("output-page", "value", 1)],
                               outputs=[("output-page", "options"), ("output-page", "value")])
    assert status == 200
    pages = body["response"]["output-page"]["options"]
    assert pages == list(range(1, outputs.pages(TIRES) + 1))
    status, body = client.call(
        "..output-time-plot.figure", inputs=[("output-runs", "value", [job.id]), ("output-channels", "value", TIRES),
                                             ("output-page", "value", pages[-1])],
        state=[("session-id", "data", sid)],
        outputs=[("output-time-plot", "figure"), ("output-page-note", "children"), ("output-trajectory", "figure"),
                 ("output-gg", "figure"), ("output-ellipses", "figure"), ("output-metrics", "children")])
    assert status == 200, body
    response = body["response"]
    assert f"page {pages[-1]} of {pages[-1]}" in response["output-page-note"]["children"]
    assert {t["name"] for t in response["output-time-plot"]["figure"]["data"]} == {f"{job.id} {job.label}"}


# -- 5: one colour per run -------------------------------------------------------------------------

def test_each_run_has_one_colour_on_every_plot(app):
    a, b = finished_run(app, "s-colours", label="first"), finished_run(app, "s-colours", label="second")
    runs = [(a, a.result), (b, b.result)]
    figures = [outputs.time_figure(runs, ["yaw_rate", "ay", "fy_fl"]), outputs.trajectory_figure(runs),
               outputs.gg_figure(runs), outputs.ellipse_figure(runs)]
    colours: dict[str, set] = {}
    legend: dict[str, int] = {}
    for fig in figures:
        for trace in fig.data:
            if trace.name in (outputs._label(a), outputs._label(b)):
                colours.setdefault(trace.name, set()).add(trace.line.color)
                legend[trace.name] = legend.get(trace.name, 0) + (trace.showlegend is not False)
    assert all(len(c) == 1 for c in colours.values()) and len(colours) == 2
    assert colours[outputs._label(a)] != colours[outputs._label(b)]
    ellipses = [t for t in figures[3].data if t.name in colours]
    assert {t.line.color for t in ellipses if t.name == outputs._label(b)} == colours[outputs._label(b)]


# -- 6: downloads streamed, uploads answered, theory fields read ------------------------------------

def test_a_long_run_downloads_as_a_streamed_csv_of_its_own_tab(app, client):
    sid, _ = client.session()
    other, _ = DashClient(flask_client=app.server.test_client()).session()  # another browser, its own cookie
    assert other != sid
    job = finished_run(app, sid, duration=3000.0, output_rate=10.0)  # 3000 s: 30 001 rows of every channel
    status, body = client.call("..output-download-url.data", inputs=[("output-csv", "n_clicks", 1),
                                                                      ("output-mat", "n_clicks", None)],
                               state=[("output-runs", "value", [job.id]), ("session-id", "data", sid)],
                               outputs=[("output-download-url", "data"), ("output-message", "children")])
    assert status == 200
    url = body["response"]["output-download-url"]["data"]["url"]
    assert "30001 rows" in json.dumps(body["response"]["output-message"])
    flask = client.flask  # the browser of the tab: its session cookie goes with the download
    start = time.perf_counter()
    response = flask.get(url)
    elapsed = time.perf_counter() - start
    assert response.status_code == 200 and response.is_streamed
    assert "attachment" in response.headers["Content-Disposition"]
    data = response.get_data()
    assert len(data) == int(response.headers["Content-Length"]) > 10 * 2**20  # larger than a JSON payload takes
    lines = data.split(b"\n", 3)
    assert lines[0].startswith(b"time [s],") and len(data.splitlines()) == 30001 + 1  # header (units in it), rows
    print(f"3000-s run: {len(data) / 2**20:.1f} MB of CSV in {elapsed:.2f} s")
    assert flask.get(url.replace(sid, other)).status_code == 404  # another tab's run: not found
    if downloads.format_problem("mat") is None:
        mat = flask.get(url.replace(".csv?", ".mat?"))
        assert mat.status_code == 200 and mat.get_data()[:6] == b"MATLAB"
    assert flask.get(url.split("?")[0]).status_code == 404
    status, body = client.call("..output-download-url.data", inputs=[("output-csv", "n_clicks", 2),
                                                                      ("output-mat", "n_clicks", None)],
                               state=[("output-runs", "value", []), ("session-id", "data", sid)],
                               outputs=[("output-download-url", "data"), ("output-message", "children")])
    assert "pick a finished run first" in json.dumps(body)


def _data_url(raw: bytes) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(raw).decode()


def upload_call(client, sid, raw: bytes | None, filename: str, refused_bytes: int | None = None):
    """The vehicle callback as an upload arrives: the browser's check, then the contents (None when refused)."""
    check = {"name": filename, "bytes": refused_bytes if refused_bytes is not None else len(raw or b""),
             "refused": refused_bytes is not None, "at": time.time()}
    return client.call(
        "..vehicle-store.data",
        inputs=[("vehicle-library", "value", None), ("vehicle-upload-check", "data", check),
                ("vehicle-apply", "n_clicks", None), ("vehicle-confirm", "submit_n_clicks", None), [], []],
        state=[("vehicle-upload", "contents", None if raw is None else _data_url(raw)),
               ("vehicle-upload", "filename", filename), ("session-id", "data", sid), ("vehicle-store", "data", None)],
        outputs=[("vehicle-store", "data"), [], [], ("vehicle-errors", "children"), ("vehicle-confirm", "displayed"),
                 ("vehicle-confirm", "message"), ("vehicle-upload", "contents"), ("vehicle-note", "children")],
        changed=["vehicle-upload-check.data"])


def test_every_upload_answers_and_replaces_the_last_message(client):
    from vdlab.params.toml_io import dumps_vehicle

    sid, _ = client.session()
    tir = (vdlab.params.vehicle.library_path() / "tires").glob("*.tir")
    status, body = upload_call(client, sid, next(tir).read_bytes(), "MagicFormula61_Parameters.tir")
    text = json.dumps(body["response"]["vehicle-errors"])
    assert status == 200 and "tire property file" in text and "tir_file" in text
    assert body["response"]["vehicle-upload"]["contents"] is None  # the same file again is read again
    status, body = upload_call(client, sid, bytes(range(256)) * 4, "photo.toml")
    text = json.dumps(body["response"]["vehicle-errors"])
    assert "binary" in text and "tire property file" not in text  # the message of this upload only
    status, body = upload_call(client, sid, None, "big.toml", refused_bytes=50 * 2**20)
    assert "52,428,800 bytes" in json.dumps(body["response"]["vehicle-errors"])
    good = dumps_vehicle(vdlab.load_vehicle("suv").to_dict()).encode()
    for _ in range(2):  # the same file twice: read twice, answered twice
        status, body = upload_call(client, sid, good, "suv.toml")
        assert body["response"]["vehicle-store"]["data"]["name"] == "suv"
        assert body["response"]["vehicle-errors"]["children"] is None


def test_the_size_check_runs_in_the_browser_before_anything_is_sent():
    assert "refused: bytes > limit" in vehicle_data.UPLOAD_CHECK_JS
    upload = vehicle_data.layout(vdlab.load_vehicle("suv")).children[0].children[2]
    assert upload.id == "vehicle-upload" and getattr(upload, "accept", None) is None  # a .tir arrives, to be named
    assert getattr(upload, "max_size", -1) == -1  # nothing is dropped unseen


def theory_call(client, sid, friction="1.0", radius="100", bank="0", speed="80"):
    return client.call(
        "..theory-vehicle.children",
        inputs=[("vehicle-store", "data", {"revision": 1}), ("theory-friction", "value", friction),
                ("theory-radius", "value", radius), ("theory-bank", "value", bank), ("theory-speed", "value", speed),
                ("theory-road", "value", "C")],
        state=[("session-id", "data", sid)],
        outputs=[("theory-vehicle", "children"), ("theory-performance", "children"), ("theory-braking", "children"),
                 ("theory-lateral", "children"), ("theory-ride", "children"), ("theory-errors", "children")])


def test_a_theory_field_that_is_not_a_number_is_refused_at_its_name(client):
    sid, _ = client.session()
    status, body = theory_call(client, sid, friction="abc")
    text = json.dumps(body["response"], ensure_ascii=False)
    assert status == 200 and "friction μ" in text and "'abc'" in text and "theory-braking" not in text
    status, body = theory_call(client, sid, friction="0.8", radius="-5")
    assert "curve radius: got -5 m, expected more than 0" in json.dumps(body["response"])
    status, body = theory_call(client, sid, friction="0.8", speed="100 km/h", bank="2 deg")
    assert body["response"]["theory-errors"]["children"] is None
    assert "μ = 0.8" in json.dumps(body["response"], ensure_ascii=False)
    assert theory.field_value("theory-speed", "30 m/s") == (30.0, None)
    assert theory.field_value("theory-bank", "5")[0] == pytest.approx(math.radians(5))


# -- 7: units and limits of the custom signals -----------------------------------------------------

def test_a_plain_steering_amplitude_is_in_degrees_and_the_limit_applies():
    vehicle = vdlab.load_vehicle("suv")
    head, channels, problems = signal_units.with_units(
        {"duration": "10", "initial_speed": "80"},
        {"steering_wheel": {"type": "sine", "amplitude": "30", "frequency": "0.5"},
         "throttle": {"type": "table", "times": "0, 1, 2 s", "values": "0.1, 0.2, 0.3"}})
    assert problems == []
    maneuver = specs.build({"mode": "custom", "head": head, "channels": channels})
    assert maneuver.signal("steering_wheel").amplitude == pytest.approx(math.radians(30))
    assert maneuver.initial_speed == pytest.approx(80 / 3.6) and maneuver.duration == 10.0
    assert maneuver.signal("throttle").times == (0.0, 1.0, 2.0)
    assert signal_units.limit_problems(maneuver, vehicle, channels) == []
    _, channels, _ = signal_units.with_units({}, {"steering_wheel": {"type": "sine", "amplitude": "30 rad",
                                                                     "frequency": "0.5"}})
    beyond = signal_units.limit_problems(specs.build({"mode": "custom", "head": {"duration": "10 s"},
                                                      "channels": channels}), vehicle, channels)
    limit = math.degrees(vehicle.get("steering.max_steering_wheel_angle"))
    assert [p.path for p in beyond] == ["steering_wheel.amplitude"]
    assert "1719 deg" in beyond[0].message and f"{limit:.4g}" in beyond[0].message
    assert "steering.max_steering_wheel_angle" in beyond[0].message
    _, channels, _ = signal_units.with_units({}, {"brake": {"type": "step", "time": "1", "to": "1.5"}})
    beyond = signal_units.limit_problems(specs.build({"mode": "custom", "head": {"duration": "5 s"},
                                                      "channels": channels}), vehicle, channels)
    assert [p.path for p in beyond] == ["brake.to"] and "expected 0 to 1" in beyond[0].message


def test_the_custom_form_shows_each_unit_and_refuses_at_the_field(client):
    from vdlab.app import input_signals

    rows = input_signals.custom_keys("steering_wheel", "sine")
    units = {r.children[0].children: r.children[2].children for r in rows}
    assert units["amplitude"] == "deg" and units["frequency"] == "Hz" and units["start"] == "s"
    assert all(r.children[2].className == "param-unit" for r in rows)  # the grid's unit column: no wrapping
    sid, layout = client.session()
    heads = ids_of(layout, "man-head")
    kinds = ids_of(layout, "sig-type")
    keys = [("steering_wheel", "amplitude", "30 rad"), ("steering_wheel", "frequency", "0.5")]
    status, body = client.call(
        "..maneuver-store.data",
        inputs=[("maneuver-name", "value", input_signals.CUSTOM), [],
                [(h, "value", {"duration": "10", "initial_speed": "80"}.get(h["key"], "")) for h in heads],
                [(k, "value", "sine" if k["channel"] == "steering_wheel" else "none") for k in kinds],
                [({"channel": c, "key": k, "type": "sig-key"}, "value", v) for c, k, v in keys]],
        state=[("session-id", "data", sid)],
        outputs=[("maneuver-store", "data"), ("maneuver-preview", "figure"), ("maneuver-errors", "children"),
                 [({"form": "custom", "key": "steering_wheel.amplitude", "type": "man-error"}, "children")],
                 ("maneuver-summary", "children")],
        changed=['{"channel":"steering_wheel","key":"amplitude","type":"sig-key"}.value'])
    assert status == 200, body
    at_field = json.dumps(body["response"]["maneuver-errors"]) + json.dumps(body["response"])
    assert "1719 deg" in at_field and "maneuver-store" not in body["response"]


# -- 10: the sensitivity screen's sweeps -----------------------------------------------------------

def test_factors_several_parameters_and_maneuver_metrics_as_on_the_command_line():
    vehicle = vdlab.load_vehicle("compact_hatchback")
    values = sensitivity.value_list("0.5x, 1x, 1.5x")
    cases = sweep_runs.plan(vehicle, ["suspension.front.spring_rate", "suspension.rear.spring_rate"], values,
                            "understeer_gradient", ["understeer_gradient"])
    front, rear = (vehicle.get(f"suspension.{a}.spring_rate") for a in ("front", "rear"))
    assert [c["suspension.front.spring_rate"] for c in cases] == pytest.approx([0.5 * front, front, 1.5 * front])
    assert [c["suspension.rear.spring_rate"] for c in cases] == pytest.approx([0.5 * rear, rear, 1.5 * rear])
    p = sensitivity._parameter("suspension.front.spring_rate")
    assert sensitivity.explicit_values(["30", "0.7x", "25 N/mm"], p) == ["30.0 kN/m", "0.7x", "25 N/mm"]
    spec = sensitivity.maneuver_spec("constant_radius", None)
    options = [o["value"] for o in sensitivity.metric_options(spec)]
    assert options[0] == "understeer_gradient" and "max_yaw_rate" in options and "distance" in options
    assert len(options) == len(set(options))
    assert sensitivity.metric_name(spec, "understeer_gradient", "max") == "understeer_gradient"
    assert sensitivity.metric_name(spec, "roll", "final") == "final_roll"
    with pytest.raises(InputError, match="unknown metric"):
        sweep_runs.plan(vehicle, ["general.mass"], ["1x"], "no_such_metric")


def test_two_sweeps_are_overlaid_with_a_legend_and_cleared(app, client):
    store = specs.vehicle_store(vdlab.load_vehicle("compact_hatchback"))
    spec = {"mode": "catalogue", "name": "sine_steer_80", "values": {}}
    vehicle = vdlab.load_vehicle("compact_hatchback")
    lines = []
    for k, paths in enumerate((["suspension.front.spring_rate"],
                               ["suspension.front.spring_rate", "suspension.rear.spring_rate"])):
        cases = sweep_runs.plan(vehicle, paths, ["0.7x", "1x", "1.4x"], "max_yaw_rate")
        about = {"paths": paths, "metric": "max_yaw_rate", "unit": "rad/s", "maneuver": "sine_steer_80",
                 "base": {p: vehicle.get(p) for p in paths}}
        result = sweep_runs.sweep_task(lambda *a: None, stand_in, store, spec, {"duration": 2.0}, cases,
                                       "max_yaw_rate", about)
        assert [len(pt["values"]) for pt in result["points"]] == [len(paths)] * 3
        assert all(math.isfinite(pt["metric"]) for pt in result["points"])
        job = jobs.Job(id=f"sweep-t{k}", label="sweep", session="s", kind="sweep", status=jobs.DONE, result=result)
        lines.append(sensitivity.sweep_line(job))
    fig = sensitivity.sweep_figure(lines)
    assert len(fig.data) == 2 and fig.data[0].name != fig.data[1].name
    assert fig.data[0].line.color != fig.data[1].line.color
    assert fig.layout.xaxis.title.text == "suspension.front.spring_rate [kN/m]"
    assert fig.layout.yaxis.title.text == "max_yaw_rate [deg/s]"
    status, body = client.call("sens-shown.data@", inputs=[("sens-clear", "n_clicks", 1)],
                               outputs=[("sens-shown", "data")])
    assert status == 200 and body["response"]["sens-shown"]["data"] == []


def test_the_sweep_request_takes_several_parameters_and_factors(client):
    sid, layout = client.session()
    status, body = client.call(
        "..sens-job.data", inputs=[("sens-run", "n_clicks", 1)],
        state=[("sens-parameter", "value", ["suspension.front.spring_rate", "suspension.rear.spring_rate"]),
               ("sens-values", "value", "0.5x, 1x"), ("sens-channel", "value", "no_such_metric"),
               ("sens-stat", "value", "max"), ("vehicle-store", "data", None), ("maneuver-store", "data", None),
               [], ("session-id", "data", sid), ("sens-maneuver", "value", "sine_steer_80")],
        outputs=[("sens-job", "data"), ("sens-message", "children"), ("sens-poll", "disabled")])
    assert status == 200 and "no_such_metric" in json.dumps(body)  # the factors passed; the metric is named
    status, body = client.call(
        "..sens-job.data", inputs=[("sens-run", "n_clicks", 1)],
        state=[("sens-parameter", "value", ["suspension.front.spring_rate"]), ("sens-values", "value", "0.5x, , 1x"),
               ("sens-channel", "value", "max_yaw_rate"), ("sens-stat", "value", "max"),
               ("vehicle-store", "data", None), ("maneuver-store", "data", None), [], ("session-id", "data", sid),
               ("sens-maneuver", "value", "sine_steer_80")],
        outputs=[("sens-job", "data"), ("sens-message", "children"), ("sens-poll", "disabled")])
    assert "empty value between commas" in json.dumps(body)


# -- 11: edits are never silently lost ----------------------------------------------------------------

def vehicle_call(client, sid, trigger: str, library=None, fields=()):
    fields = list(fields)
    changed = {"library": "vehicle-library.value", "confirm": "vehicle-confirm.submit_n_clicks",
               "apply": "vehicle-apply.n_clicks"}.get(trigger) or \
        json.dumps({"path": fields[0][0], "type": "param"}, sort_keys=True, separators=(",", ":")) + ".value"
    return client.call(
        "..vehicle-store.data",
        inputs=[("vehicle-library", "value", library), ("vehicle-upload-check", "data", None),
                ("vehicle-apply", "n_clicks", 1 if trigger == "apply" else None),
                ("vehicle-confirm", "submit_n_clicks", 1 if trigger == "confirm" else None),
                [({"path": p, "type": "param"}, "value", v) for p, v in fields], []],
        state=[("vehicle-upload", "contents", None), ("vehicle-upload", "filename", None),
               ("session-id", "data", sid), ("vehicle-store", "data", None)],
        outputs=[("vehicle-store", "data"), [({"path": p, "type": "param-error"}, "children") for p, _ in fields], [],
                 ("vehicle-errors", "children"), ("vehicle-confirm", "displayed"), ("vehicle-confirm", "message"),
                 ("vehicle-upload", "contents"), ("vehicle-note", "children")],
        changed=[changed])


def test_an_entered_edit_is_the_vehicle_in_use_and_a_pick_over_edits_asks(app, client):
    sid, _ = client.session()
    session = app.vdlab_sessions.get(sid)
    status, body = vehicle_call(client, sid, "library", library="suv")
    assert body["response"]["vehicle-store"]["data"]["name"] == "suv"
    for mass in ("2100", "2150"):  # entered in the field, no Apply: the tab's vehicle at once
        status, body = vehicle_call(client, sid, "edit", fields=[("general.mass", mass)])
        assert status == 200 and body["response"]["vehicle-store"]["data"]["form"] is False
        assert session.vehicle.get("general.mass") == pytest.approx(float(mass))
    assert session.vehicle.source == "library vehicle suv, edited"  # once, however many edits
    status, body = vehicle_call(client, sid, "edit", fields=[("general.mass", "heavy")])
    text = json.dumps(body["response"])
    assert "the runs and the theory use the last valid vehicle" in text and "vehicle-store" not in body["response"]
    assert session.vehicle.get("general.mass") == pytest.approx(2150.0)
    status, body = vehicle_call(client, sid, "library", library="compact_hatchback",
                                fields=[("general.mass", "2150")])
    response = body["response"]
    assert response["vehicle-confirm"]["displayed"] is True and "vehicle-store" not in response
    assert "discards the edits of" in response["vehicle-confirm"]["message"]
    assert session.vehicle.name == "suv"
    status, body = vehicle_call(client, sid, "confirm", library="compact_hatchback")
    assert body["response"]["vehicle-store"]["data"]["name"] == "compact_hatchback"
    assert session.vehicle.source == "library vehicle compact_hatchback"
    status, body = vehicle_call(client, sid, "library", library="suv")  # no edits: no question
    assert body["response"]["vehicle-store"]["data"]["name"] == "suv"
    shown = json.dumps(vehicle_data._status(session.vehicle), default=str)
    assert "/" not in session.vehicle.source and "library vehicle suv" in shown


# -- 12: what the theory's numbers are ---------------------------------------------------------------

def test_each_grade_names_its_limit_and_the_stopping_distance_what_it_includes():
    from vdlab.analysis.performance import GradeLimit

    engine_bound = GradeLimit(gear=1, grade=0.496, angle=0.46, speed=10.0, engine_grade=1.587, adhesion_grade=0.496,
                              limited_by="adhesion")
    rows = theory.grade_rows(engine_bound, 1.0)
    assert rows[0][1] == "158.7" and "engine" in rows[0][0]
    assert rows[1][1] == "49.6" and "adhesion" in rows[1][0]
    assert rows[2][1] == "49.6" and rows[2][0].endswith("limited by adhesion (μ = 1)")
    stops = theory.stopping_rows(vdlab.load_vehicle("suv"), 1.0)
    first = stops[0][0]
    assert "no ABS" in first and "1 s reaction" in first and "0.2 s brake build-up" in first
    parts = [float(r[1]) for r in stops[1:4]]
    assert sum(parts) == pytest.approx(float(stops[0][1]), rel=1e-3)
    assert "ideal ABS" in stops[4][0] and float(stops[4][1]) <= float(stops[0][1])
