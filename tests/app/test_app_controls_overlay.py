"""The Outputs screen overlays a run with a control system switched off on the run with it on: one colour,
the same channels on the same axes, the "off" run dashed, and the legend and the metrics table name each
run's switch states. Callbacks are requested as the Dash renderer sends them (Flask's test client); the runs
are the test server's stand-in simulation (no compilation)."""

from __future__ import annotations

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import jobs
from vdlab.app.main import create_app

from app_server import stand_in  # noqa: E402  (tests/app is on the path of its own tests)
from dash_requests import DashClient  # noqa: E402

OUTPUTS = [("output-time-plot", "figure"), ("output-page-note", "children"), ("output-trajectory", "figure"),
           ("output-gg", "figure"), ("output-ellipses", "figure"), ("output-metrics", "children")]


@pytest.fixture(scope="module")
def app():
    app = create_app(simulate=stand_in, queue=jobs.JobQueue(workers=1))
    yield app
    app.vdlab_queue.shutdown()


def _finished(app, session_id, vehicle, label):
    queue = app.vdlab_queue
    result = stand_in(vehicle, vdlab.maneuvers.get("sine_steer_80"), duration=1.0, output_rate=50.0)
    with queue._lock:
        job = jobs.Job(id=f"run-c{len(queue._jobs) + 1}", label=label, session=session_id, kind="run",
                       status=jobs.DONE, progress=1.0, result=result)
        queue._jobs[job.id] = job
    return job


def _draw(client, sid, ids, channels):
    status, body = client.call("..output-time-plot.figure",
                               inputs=[("output-runs", "value", ids), ("output-channels", "value", channels),
                                       ("output-page", "value", 1)],
                               state=[("session-id", "data", sid)], outputs=OUTPUTS)
    assert status == 200, body
    return body["response"]


def test_a_run_with_esc_off_overlays_the_run_with_it_on(app):
    client = DashClient(flask_client=app.server.test_client())
    sid, _ = client.session()
    car = vdlab.load_vehicle("compact_hatchback")  # ABS, ESC and TCS on in its file
    on = _finished(app, sid, car, "swd")
    off = _finished(app, sid, car.with_changes({"brakes.esc_enabled": False}), "swd")
    response = _draw(client, sid, [off.id, on.id], ["yaw_rate", "ay"])
    traces = response["output-time-plot"]["figure"]["data"]
    name_on, name_off = f"{on.id} swd (ABS on, ESC on, TCS on)", f"{off.id} swd (ABS on, ESC off, TCS on)"
    assert {t["name"] for t in traces} == {name_on, name_off}
    by_name = {(t["name"], t["yaxis"] if "yaxis" in t else "y"): t for t in traces}
    for axis in ("y", "y2"):  # each channel's plot holds both runs, on the same axes
        a, b = by_name[(name_on, axis)], by_name[(name_off, axis)]
        assert a["line"]["color"] == b["line"]["color"]
        assert (a["line"]["dash"], b["line"]["dash"]) == ("solid", "dash")
    trajectory = {t["name"]: t["line"] for t in response["output-trajectory"]["figure"]["data"]}
    assert trajectory[name_on]["color"] == trajectory[name_off]["color"] and trajectory[name_off]["dash"] == "dash"
    table = response["output-metrics"]["children"]["props"]
    assert [c["name"] for c in table["columns"]][2:] == [name_off, name_on]
    # runs that do not differ in their switches keep their own colours and plain legend entries
    other = _finished(app, sid, car, "again")
    plain = _draw(client, sid, [on.id, other.id], ["yaw_rate"])["output-time-plot"]["figure"]["data"]
    assert {t["name"] for t in plain} == {f"{on.id} swd", f"{other.id} again"}
    assert len({t["line"]["color"] for t in plain}) == 2
