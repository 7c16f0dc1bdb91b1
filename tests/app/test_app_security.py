"""The holes found by probing the web app, each tried again with the forged request itself.

A server (``tests/app/app_server.py --stand-in``: runs take the stand-in
simulation, no compilation; a job's wall-clock limit of :data:`TIME_LIMIT`)
runs on loopback in a subprocess for the module, so that a request that froze
it would fail the test by its timeout instead of freezing the test. Every
request goes to ``/_dash-update-component`` as the Dash renderer would send it
(:mod:`dash_requests`), with the forged values in place of the form's.

1. file read: a forged vehicle (``base_dir`` at the root, ``tir_file`` naming
   the password file), a library pick, an upload or a form edit naming a file
   outside the library, a table signal's ``file`` key;
2. denial of service: ``9**9**9`` in every kind of field, oversized values,
   runs too long to record, a burst of jobs, a stuck job (cancelled from the
   page; stopped by the wall-clock limit);
3. exposure: a foreign ``Host`` or ``Origin`` header.
"""

from __future__ import annotations

import base64
import json
import time
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import app_process  # noqa: E402  (tests/app is on the path of its own tests)
from dash_requests import DashClient, find  # noqa: E402

from vdlab.app import limits  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TIME_LIMIT = 8.0  # s: the test server's wall-clock limit of a job (a stand-in run takes ~0.1 s, the first one in a
#   fresh worker ~2 s of imports, and several times that on a loaded 2-core machine)
ANSWER_S = 10.0  # s: every request below must be answered within this (a loaded 2-core machine: ~0.1-1 s)
STUCK = "255"  # s of simulated time: the test server's stuck run (app_server.STUCK_RUN)
PASSWD = "root:x:0:0"  # the first line of the system's password file
EXEC_KEYS = ("initial_speed", "initial_gear", "duration", "dt", "output_rate", "method")


@pytest.fixture(scope="module")
def server():
    proc, url = app_process.start("--stand-in", "--no-warm", "--time-limit", str(TIME_LIMIT))
    yield url
    # after every forged request above, SIGTERM still stops it (the probe's froze it for good)
    if not app_process.stop(proc, within=15):
        pytest.fail("the app server did not stop on SIGTERM within 15 s")


@pytest.fixture(scope="module")
def client(server):
    return DashClient(server, timeout=ANSWER_S)


@pytest.fixture(scope="module")
def tab(client):
    """One page load shared by the tests that leave its vehicle and maneuver as they found them."""
    return open_tab(client)


# -- the callbacks, as the page calls them --------------------------------------------------

def open_tab(client) -> str:
    """A new page load whose maneuver is the open-loop sine steer (its runs take the stand-in)."""
    sid, _ = client.session()
    status, body = maneuver_update(client, sid, "sine_steer_80")
    assert status == 200 and "maneuver-store" in body["response"], body
    return sid


def run(client, sid, **fields):
    """Press Run with the execution fields ``fields`` (the others blank, dt 1 ms, 100 Hz)."""
    values = {"dt": "0.001", "output_rate": "100", **fields}
    return client.call(
        "..exec-message.children...",
        inputs=[("exec-run", "n_clicks", 1)],
        state=[[({"key": k, "type": "exec"}, "value", values.get(k, "")) for k in EXEC_KEYS],
               ("exec-label", "value", fields.get("label")), ("session-id", "data", sid)],
        outputs=[("exec-message", "children"), [({"key": k, "type": "exec-error"}, "children") for k in EXEC_KEYS],
                 ("jobs-poll", "disabled")])


def jobs_of(client, sid) -> dict[str, tuple[str, str]]:
    """job id -> (status, reason) of the tab's runs, from the jobs table the page polls."""
    status, body = client.call("..jobs-table.children", inputs=[("jobs-poll", "n_intervals", 1)],
                               state=[("session-id", "data", sid), ("runs-store", "data", [])],
                               outputs=[("jobs-table", "children"), ("runs-store", "data"),
                                        ("jobs-poll", "disabled")])
    assert status == 200, body
    rows = {}
    stack = [body]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            props = node.get("props", {})
            if isinstance(props.get("id"), str) and props["id"].startswith("job-row-"):
                cells = props["children"]
                state = cells[2]["props"]["children"][0]["props"]["children"]
                rows[props["id"][len("job-row-"):]] = (state, cells[5]["props"]["children"])
                continue
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)
    return rows


def wait_for(client, sid, job_id, statuses=("done", "failed"), timeout=60.0) -> tuple[str, str]:
    end = time.time() + timeout
    while time.time() < end:
        found = jobs_of(client, sid).get(job_id)
        if found and found[0] in statuses:
            return found
        time.sleep(0.2)
    pytest.fail(f"{job_id} did not reach {statuses} in {timeout} s: {jobs_of(client, sid)}")


def queued_id(body) -> str | None:
    text = json.dumps(body)
    if "queued run-" not in text:
        return None
    return "run-" + text.split("queued run-", 1)[1].split(":", 1)[0]


def vehicle_action(client, sid, trigger, value, fields=(), filename=None):
    """The vehicle screen's callback: a library pick, an upload or Apply with ``fields`` (path, text)."""
    fields = list(fields)
    check = {"name": filename, "bytes": len(value or ""), "refused": False} if trigger == "upload" else None
    inputs = [("vehicle-library", "value", value if trigger == "library" else None),
              ("vehicle-upload-check", "data", check),
              ("vehicle-apply", "n_clicks", 1 if trigger == "apply" else None),
              ("vehicle-confirm", "submit_n_clicks", None),
              [({"path": p, "type": "param"}, "value", v) for p, v in fields], []]
    changed = {"library": "vehicle-library.value", "upload": "vehicle-upload-check.data",
               "apply": "vehicle-apply.n_clicks"}[trigger]
    shown = dict.fromkeys([p for p, _ in fields] + ["general.mass", "tire.front.model", "tire.front.tir_file"])
    return client.call(
        "..vehicle-store.data", inputs=inputs,
        state=[("vehicle-upload", "contents", value if trigger == "upload" else None),
               ("vehicle-upload", "filename", filename), ("session-id", "data", sid), ("vehicle-store", "data", None)],
        outputs=[("vehicle-store", "data"), [({"path": p, "type": "param-error"}, "children") for p in shown],
                 [], ("vehicle-errors", "children"), ("vehicle-confirm", "displayed"),
                 ("vehicle-confirm", "message"), ("vehicle-upload", "contents"), ("vehicle-note", "children")],
        changed=[changed])


def vehicle_status(client, sid) -> str:
    status, body = client.call("..vehicle-form.children", inputs=[("vehicle-store", "data", {"revision": 1})],
                               state=[("session-id", "data", sid)],
                               outputs=[("vehicle-form", "children"), ("vehicle-status", "children"),
                                        ("vehicle-derived", "children")])
    assert status == 200, body
    return json.dumps(body["response"]["vehicle-status"])


def maneuver_update(client, sid, name, values=(), head=(), kinds=(), keys=()):
    """The input-signals callback: a catalogue maneuver's values, or custom heads, signal types and keys."""
    return client.call(
        "..maneuver-store.data",
        inputs=[("maneuver-name", "value", name),
                [({"key": k, "type": "man-value"}, "value", v) for k, v in values],
                [({"key": k, "type": "man-head"}, "value", v) for k, v in head],
                [({"channel": c, "type": "sig-type"}, "value", v) for c, v in kinds],
                [({"channel": c, "key": k, "type": "sig-key"}, "value", v) for c, k, v in keys]],
        state=[("session-id", "data", sid)],
        outputs=[("maneuver-store", "data"), ("maneuver-preview", "figure"), ("maneuver-errors", "children"),
                 [], ("maneuver-summary", "children")],
        changed=["maneuver-name.value"] if not values else [json.dumps(
            {"key": values[0][0], "type": "man-value"}, sort_keys=True, separators=(",", ":")) + ".value"])


def upload(text: str) -> str:
    return "data:text/plain;base64," + base64.b64encode(text.encode()).decode()


def assert_clean(body, sent: str = ""):
    """No file contents and no server path in what the server answered (``sent``: the path the request gave,
    which a message may quote back)."""
    text = json.dumps(body).replace(json.dumps(sent)[1:-1], "<sent>") if sent else json.dumps(body)
    assert PASSWD not in text and "/bin/bash" not in text
    for folder in (str(ROOT), "/etc/", "/dev/", "/home/", "/usr/"):
        assert folder not in text, f"{folder!r} in the answer: {text[:400]}"


# -- 1. no file outside the library is read, no path is shown -------------------------------

def test_the_probed_run_request_with_a_forged_vehicle_store_reads_no_file(client):
    sid = open_tab(client)
    from vdlab.params.toml_io import dumps_vehicle

    import vdlab

    raw = vdlab.load_vehicle("compact_hatchback").to_dict()
    raw["tire"]["front"].update(model="mf", tir_file="etc/passwd")
    forged_store = {"toml": dumps_vehicle(raw), "base_dir": "/", "source": "x", "name": "x"}
    small_store = {"toml": "[tire.front]\nmodel = 'mf'\ntir_file = 'etc/passwd'\n", "base_dir": "/"}
    for store, expected in ((forged_store, 413), (small_store, 400)):
        # the request of the probe: Run with the page's stores replaced (a vehicle naming /etc/passwd from "/")
        status, body = client.call(
            "..exec-message.children...", inputs=[("exec-run", "n_clicks", 1)],
            state=[[({"key": "dt", "type": "exec"}, "value", "0.001")], ("exec-label", "value", None),
                   ("vehicle-store", "data", store),
                   ("maneuver-store", "data", {"mode": "catalogue", "name": "sine_steer_80", "values": {}}),
                   ("session-id", "data", sid)],
            outputs=[("exec-message", "children"), [({"key": "dt", "type": "exec-error"}, "children")],
                     ("jobs-poll", "disabled")])
        # the whole vehicle is longer than any value the page sends: refused unread; a short one does not
        # fit the callback, which takes no store at all: nothing is queued either way
        assert status == expected and "queued" not in json.dumps(body)
        assert_clean(body)
    assert jobs_of(client, sid) == {}
    # the page's stores are ignored by Run: the tab's own vehicle (from the library) is simulated
    status, body = run(client, sid, duration="2")
    job = queued_id(body)
    assert job, body
    assert wait_for(client, sid, job)[0] == "done"
    assert all(PASSWD not in reason for _, reason in jobs_of(client, sid).values())


@pytest.mark.parametrize("name", ["/etc/passwd", "tires/../../../../../etc/passwd", "/dev/zero"])
def test_a_tire_file_outside_the_library_is_refused_at_its_field(client, tab, name):
    sid = tab
    import vdlab
    from vdlab.params.toml_io import dumps_vehicle

    raw = vdlab.load_vehicle("compact_hatchback").to_dict()
    raw["tire"]["front"].update(model="mf", tir_file=name)
    status, body = vehicle_action(client, sid, "upload", upload(dumps_vehicle(raw)), filename="mine.toml")
    assert status == 200 and "vehicle-store" not in body["response"]  # the tab's vehicle stays
    assert "tire.front.tir_file" in json.dumps(body) and "library" in json.dumps(body)
    assert_clean(body, name)
    status, body = vehicle_action(client, sid, "apply", None, fields=[("tire.front.model", "mf"),
                                                                      ("tire.front.tir_file", name)])
    assert status == 200 and "vehicle-store" not in body["response"]
    assert "expected a .tir file of the vdlab library" in json.dumps(body)
    assert_clean(body, name)
    assert "compact_hatchback" in vehicle_status(client, sid)


@pytest.mark.parametrize("pick", ["../../../../etc/passwd", str(ROOT / "pyproject.toml")])
def test_a_library_pick_names_a_library_vehicle(client, tab, pick):
    sid = tab
    status, body = vehicle_action(client, sid, "library", pick)
    assert status == 200 and "vehicle-store" not in body["response"]
    assert "expected a library vehicle" in json.dumps(body)
    assert_clean(body, pick)


def test_the_vehicle_screen_shows_no_server_path(client):
    sid, layout = client.session()
    shown = json.dumps(find(layout, "vehicle-status"))
    assert "library vehicle compact_hatchback" in shown
    assert_clean(shown)
    status, body = vehicle_action(client, sid, "library", "suv")
    assert status == 200 and body["response"]["vehicle-store"]["data"]["name"] == "suv"
    shown = vehicle_status(client, sid)
    assert "library vehicle suv" in shown
    assert_clean(shown)


@pytest.mark.parametrize("path", ["/etc/passwd", "/dev/zero"])
def test_a_table_signal_names_no_file(client, tab, path):
    sid = tab
    start = time.time()
    status, body = maneuver_update(client, sid, "custom open loop", head=[("duration", "5 s")],
                                   kinds=[("steering_wheel", "table")],
                                   keys=[("steering_wheel", "file", path)])
    assert status == 200 and time.time() - start < ANSWER_S
    assert "maneuver-store" not in body["response"]  # the file key is not a key of the form: no table at all
    assert "needs either times and values" in json.dumps(body)
    assert_clean(body, path)
    status, body = maneuver_update(client, sid, "sine_steer_80", values=[("steering_wheel.file", path)])
    assert status == 200 and "maneuver-store" in body["response"]  # dropped: the file's own sine is kept
    assert_clean(body, path)


# -- 2. bounded work ------------------------------------------------------------------------

TOWER = "9**9**9"  # pint would evaluate 9^(9^9), a number of 370 million digits


def test_a_power_tower_is_refused_at_once_in_every_kind_of_field(client, tab, server):
    sid = tab
    start = time.time()
    status, body = vehicle_action(client, sid, "apply", None, fields=[("general.mass", TOWER)])
    assert status == 200 and "expected a number with an optional unit" in json.dumps(body)
    status, body = run(client, sid, duration=TOWER)
    assert status == 200 and "expected a number with an optional unit" in json.dumps(body)
    status, body = maneuver_update(client, sid, "double_lane_change", values=[("speed", TOWER)])
    assert status == 200 and "expected a number with an optional unit" in json.dumps(body)
    status, body = maneuver_update(client, sid, "custom open loop", head=[("duration", TOWER)])
    assert status == 200 and "expected a number with an optional unit" in json.dumps(body)
    status, body = client.call(
        "..sens-job.data", inputs=[("sens-run", "n_clicks", 1)],
        state=[("sens-parameter", "value", "suspension.front.spring_rate"), ("sens-values", "value", TOWER),
               ("sens-channel", "value", "yaw_rate"), ("sens-stat", "value", "max"),
               ("vehicle-store", "data", None), ("maneuver-store", "data", None), [], ("session-id", "data", sid),
               ("sens-maneuver", "value", "")],
        outputs=[("sens-job", "data"), ("sens-message", "children"), ("sens-poll", "disabled")])
    assert status == 200 and "expected a number with an optional unit" in json.dumps(body)
    assert time.time() - start < 5 * ANSWER_S
    with urllib.request.urlopen(server + "/", timeout=ANSWER_S) as r:  # and the server still answers
        assert r.status == 200


def test_an_oversized_value_is_refused_before_it_is_read(client, tab):
    sid = tab
    status, body = vehicle_action(client, sid, "apply", None, fields=[("general.mass", "1" * 100_000)])
    assert status == 413 and "longer than the app accepts" in body
    status, body = vehicle_action(client, sid, "apply", None, fields=[("general.mass", "1" * 1_000)])
    assert status == 200 and f"at most {limits.MAX_QUANTITY_CHARS} characters" in json.dumps(body)
    deep: list = []
    for _ in range(50):
        deep = [deep]
    status, body = vehicle_action(client, sid, "apply", None, fields=[("general.mass", deep)])
    assert status == 413 and "nested" in body


def test_a_run_too_large_to_record_is_refused_at_its_fields(client, tab):
    sid = tab
    rows = limits.MAX_OUTPUT_ROWS
    status, body = run(client, sid, duration=str(2 * rows / 100))  # at 100 Hz: twice the rows the app records
    assert status == 200 and "queued" not in json.dumps(body) and f"at most {rows}" in json.dumps(body)
    status, body = run(client, sid, duration="100", dt="1e-7", output_rate="1")  # 1e9 steps
    # refused at its field: by vdlab's own bound (vdlab.limits, 1e7 steps) before the app's narrower one
    text = json.dumps(body)
    assert status == 200 and "queued" not in text and "1e9 steps; at most" in text


def test_a_burst_of_runs_is_bounded_and_a_stuck_run_is_cancelled_from_the_page(client):
    sid = open_tab(client)
    answers = [run(client, sid, duration=STUCK)[1] for _ in range(3 * limits.MAX_ACTIVE_PER_SESSION + 5)]
    accepted = [queued_id(a) for a in answers if queued_id(a)]
    assert len(accepted) == limits.MAX_ACTIVE_PER_SESSION  # the stuck runs never finish: no place frees up
    assert all("as many as the app takes from one tab" in json.dumps(a) for a in answers if not queued_id(a))
    wait_for(client, sid, accepted[0], statuses=("running",))
    for job in accepted:  # the cancel buttons of the jobs table, as the page sends them
        status, body = client.call("..exec-message.children@",
                                   inputs=[[({"job": job, "type": "job-cancel"}, "n_clicks", 1)]],
                                   state=[("session-id", "data", sid)],
                                   outputs=[("exec-message", "children"), ("jobs-poll", "disabled")],
                                   changed=[json.dumps({"job": job, "type": "job-cancel"}, sort_keys=True,
                                                       separators=(",", ":")) + ".n_clicks"])
        assert status == 200 and f"cancelled {job}" in json.dumps(body), body
    for job in accepted:
        assert wait_for(client, sid, job) == ("failed", "cancelled")
    status, body = run(client, sid, duration="2")  # a fresh worker runs the next job
    assert wait_for(client, sid, queued_id(body))[0] == "done"


def test_a_run_over_the_wall_clock_limit_is_stopped(client):
    sid = open_tab(client)
    status, body = run(client, sid, duration=STUCK)
    job = queued_id(body)
    wait_for(client, sid, job, statuses=("running",))
    seen_running = time.time()
    state, reason = wait_for(client, sid, job, timeout=TIME_LIMIT + 30)
    took = time.time() - seen_running
    assert state == "failed" and "wall-clock limit" in reason
    # stopped at the limit: not before (it was seen running within a poll of its start, 0.2 s, plus a request),
    # and not much after (the watchdog looks every 0.25 s; 10 s of slack for a loaded machine)
    assert TIME_LIMIT - 1.5 < took < TIME_LIMIT + 10


# -- 3. exposure ----------------------------------------------------------------------------

def test_a_foreign_host_or_origin_gets_403(client, server):
    for headers in ({"Host": "evil.example"}, {"Host": "evil.example:8050"}, {"Origin": "http://evil.example"}):
        status, text = client.request("GET", "/", headers=headers)
        assert status == 403, headers
        status, text = client.request("POST", "/_dash-update-component", body={"output": "x"}, headers=headers)
        assert status == 403, headers
    for host in ("localhost", "127.0.0.1"):
        status, _ = client.request("GET", "/", headers={"Host": f"{host}:8050"})
        assert status == 200
