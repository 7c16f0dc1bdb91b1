"""The app's guards in process: value bounds, allowed files, messages, sessions, the job queue's bounds,
the token and the Host check (the forged requests against a running server are in test_app_security.py)."""

from __future__ import annotations

import concurrent.futures
import math
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dash", reason="dash is not installed")

from vdlab.app import access, files, jobs, limits, sessions as tab_sessions, specs  # noqa: E402
from vdlab.errors import InputError  # noqa: E402
from vdlab.sim.channels import N_CHANNELS  # noqa: E402


# -- values ---------------------------------------------------------------------------------

@pytest.mark.parametrize("text", ["30", "-5", "1.5e3", ".5", "30 kN/m", "9.81 m/s^2", "9.81 m/s**2", "5 1/s",
                                  "2.5 deg", "30 %", "1.2e3 N*m/rad", "6000 rpm", "0.8x", " 90 km/h "])
def test_a_number_with_a_unit_passes(text):
    assert limits.quantity_text("f", text) == text.strip()


@pytest.mark.parametrize("text", ["9**9**9", "9^9^9", "(9**9)**9", "1e99999", "inf", "nan", "", "km/h",
                                  "1 m^999", "2**64", "1_000", "30 kN/m; import os", "١٢"])
def test_anything_else_is_refused_before_pint_reads_it(text):
    with pytest.raises(InputError) as info:
        limits.quantity_text("general.mass", text)
    assert info.value.problems[0].path == "general.mass"


def test_a_long_or_odd_value_is_refused_with_its_size_not_its_text():
    with pytest.raises(InputError, match=f"at most {limits.MAX_QUANTITY_CHARS} characters"):
        limits.quantity_text("f", "1" * 10_000)
    for value in (None, True, [1], {"a": 1}, math.inf, 10 ** 400):
        with pytest.raises(InputError):
            limits.quantity_text("f", value)
    assert limits.quantity_text("f", 30) == 30.0


def test_a_plain_number_in_a_form_is_taken_in_the_display_unit():
    assert specs.to_change("30", "N/m", "spring_rate") == "30.0 kN/m"
    with pytest.raises(InputError):
        specs.to_change("9**9**9", "kg", "general.mass")


def test_run_size_bounds_rows_and_steps():
    rows, steps = limits.MAX_OUTPUT_ROWS, limits.MAX_STEPS
    # rows = duration x rate, steps = duration / dt: the bounds themselves pass, beyond them the field is named
    assert limits.run_size_problems(rows / 100.0, 1e-3, 100.0) == []
    assert [p.path for p in limits.run_size_problems(rows / 100.0 * 1.01, 1e-3, 100.0)] == ["duration"]
    assert limits.run_size_problems(steps * 1e-4, 1e-4, 1.0) == []
    assert [p.path for p in limits.run_size_problems(steps * 1e-4 * 1.01, 1e-4, 1.0)] == ["dt"]


def test_a_request_is_bounded_in_string_length_count_and_depth():
    item = {"id": "x", "property": "value", "value": "1" * limits.MAX_VALUE_CHARS}
    assert limits.check_request({"inputs": [item]}) is None
    assert "longer" in limits.check_request({"inputs": [{**item, "value": item["value"] + "1"}]})
    upload = {"id": "vehicle-upload", "property": "contents", "value": "1" * limits.MAX_UPLOAD_CHARS}
    assert limits.check_request({"inputs": [upload]}) is None
    assert "longer" in limits.check_request({"inputs": [{**upload, "value": upload["value"] + "1"}]})
    assert "more than" in limits.check_request({"inputs": [0] * limits.MAX_REQUEST_VALUES})
    deep: list = []
    for _ in range(limits.MAX_REQUEST_DEPTH + 1):
        deep = [deep]
    assert "nested" in limits.check_request(deep)
    assert limits.check_request({"inputs": [{"id": {"type": "x"}, "property": "value", "value": 1}]}) is None


# -- files ----------------------------------------------------------------------------------

def test_a_tire_file_is_one_of_the_library():
    assert files.tire_file_problem("t", "tires/MagicFormula61_Parameters.tir") is None
    assert files.tire_file_problem("t", None) is None
    for bad in ("/etc/passwd", "../pyproject.toml", "tires/../../../etc/passwd", "C:\\\\Windows\\\\win.ini",
                "tires/README.md", "tires/nope.tir", "x" * 500, 42, "tires/a\x00.tir"):
        problem = files.tire_file_problem("tire.front.tir_file", bad)
        assert problem is not None and problem.path == "tire.front.tir_file", bad
        assert "MagicFormula61_Parameters.tir" in problem.message  # it names what the library has


def test_a_link_in_the_library_that_leads_out_is_refused(tmp_path, monkeypatch):
    outside = tmp_path / "secret.tir"
    outside.write_text("[MODEL]\n")
    library = tmp_path / "library"
    (library / "tires").mkdir(parents=True)
    (library / "tires" / "ok.tir").write_text("[MODEL]\n")
    (library / "tires" / "leak.tir").symlink_to(outside)
    monkeypatch.setattr(files, "library", lambda: library.resolve())
    files.library_tires.cache_clear()
    try:
        assert files.tire_file_problem("t", "tires/ok.tir") is None
        assert files.tire_file_problem("t", "tires/leak.tir") is not None
    finally:
        files.library_tires.cache_clear()


def test_messages_carry_no_server_path():
    lib = str(files.library())
    assert files.scrub(f"the tire file does not exist (looked for {lib}/tires/x.tir)") == \
        "the tire file does not exist (looked for library/tires/x.tir)"
    assert "/etc" not in files.scrub("cannot read '/etc/shadow': denied")
    assert "home" not in files.scrub(f"in {Path.home()}/notes.txt")
    for unit_text in ("30 kN/m", "9.81 m/s^2", "N*m/rad", "5 1/s", "km/h"):
        assert files.scrub(unit_text) == unit_text


# -- sessions -------------------------------------------------------------------------------

def test_a_session_holds_a_library_vehicle_labelled_without_a_path():
    store = tab_sessions.Sessions(max_sessions=2)
    session = store.open()
    assert session.vehicle.source == "library vehicle compact_hatchback"
    assert session.vehicle.base_dir.resolve() == files.library()
    assert store.require(session.id) is session and store.get("forged") is None
    with pytest.raises(InputError, match="reload the page"):
        store.require({"not": "an id"})


def test_sessions_are_bounded_and_a_flood_closes_no_tab_in_use():
    closed = []
    store = tab_sessions.Sessions(max_sessions=2, idle_s=60.0, on_close=closed.append)
    first, second = store.open(), store.open()
    assert store.open() is None and closed == []  # both seen just now: the new tab is refused
    first.seen -= 61.0  # unseen for over a minute: it makes room
    third = store.open()
    assert third is not None and closed == [first.id] and store.get(first.id) is None
    assert store.get(second.id) is second


# -- the job queue --------------------------------------------------------------------------

class InlineQueue(jobs.JobQueue):
    """The job queue with each task run at once in this process (the bounds, without worker processes)."""

    def _send(self, job):
        self._sent[job.id] = job
        task = self._tasks[job.id]
        future = concurrent.futures.Future()
        future.set_result(jobs._call(job.id, task.fn, task.args))
        self._done(job, self._generation, future)


class HeldQueue(jobs.JobQueue):
    """The job queue whose jobs, once handed out, never come back (as if every worker were stuck)."""

    def _send(self, job):
        self._sent[job.id] = job


class _Rows:
    """A result of ``rows`` x the registry's float64 channels (what a run keeps in memory)."""

    def __init__(self, rows):
        self.data = np.zeros((rows, N_CHANNELS))


def _result(report, rows):
    return _Rows(rows)


def test_the_longest_run_the_app_records_fits_a_sessions_result_budget():
    # every channel of the registry, float64, at the most rows a run may record: kept whole, not evicted at once
    assert limits.MAX_OUTPUT_ROWS * N_CHANNELS * 8 <= limits.RESULT_BYTES_PER_SESSION


def test_one_sessions_jobs_never_push_out_anothers_results():
    queue = InlineQueue(workers=1)
    try:
        theirs = queue.submit(_result, 10, label="theirs", session="b")
        for _ in range(45):
            queue.submit(_result, 10, label="mine", session="a")
        assert queue.get(theirs.id, "b").status == jobs.DONE  # the probe: 45 jobs of one tab, the other's stays
        assert len(queue.of_session("a")) == limits.KEEP_PER_SESSION
        big = limits.RESULT_BYTES_PER_SESSION // (N_CHANNELS * 8) // 2 + 1  # rows of a result of half the budget
        queue.submit(_result, big, label="big", session="a")
        queue.submit(_result, big, label="big", session="a")
        kept = queue.of_session("a")
        assert len(kept) == 1 and sum(j.result.data.nbytes for j in kept) <= limits.RESULT_BYTES_PER_SESSION
    finally:
        queue.shutdown()


def test_jobs_waiting_are_bounded_per_session_and_in_all():
    queue = HeldQueue(workers=1, max_active=5, max_active_per_session=2)
    try:
        for _ in range(2):
            queue.submit(_result, 1, label="a", session="a")
        with pytest.raises(InputError, match="from one tab"):
            queue.submit(_result, 1, label="a", session="a")
        for session in ("b", "b", "c"):
            queue.submit(_result, 1, label=session, session=session)
        with pytest.raises(InputError, match="try again when one has finished"):
            queue.submit(_result, 1, label="d", session="d")
        waiting = [j for j in queue.of_session("b") if j.id not in queue._sent]
        assert queue.cancel(waiting[0].id, "a") is None  # another tab's job: not found
        assert queue.cancel(waiting[0].id, "b") is waiting[0] and waiting[0].message == "cancelled"
        queue.submit(_result, 1, label="d", session="d")  # a place is free again
    finally:
        queue.shutdown()


def test_a_job_over_the_wall_clock_limit_is_ended():
    queue = HeldQueue(workers=1, time_limit=0.3)
    try:
        job = queue.submit(_result, 1, label="stuck", session="a")
        job.status, job.started = jobs.RUNNING, time.time()  # as its worker's start message would set them
        end = time.time() + 5
        while job.status == jobs.RUNNING and time.time() < end:
            time.sleep(0.05)
        assert job.status == jobs.FAILED and "wall-clock limit" in job.message
    finally:
        queue.shutdown()


# -- exposure -------------------------------------------------------------------------------

def test_a_token_is_required_beyond_loopback_only():
    assert access.token_for("127.0.0.1", None) is None and access.token_for("localhost", None) is None
    assert access.token_for("::1", None) is None
    made = access.token_for("0.0.0.0", None)
    assert made and len(made) >= 32 and made != access.token_for("0.0.0.0", None)
    assert access.token_for("192.168.1.5", "my-own-token") == "my-own-token"
    with pytest.raises(ValueError):
        access.token_for("0.0.0.0", "short")
    from vdlab.app.main import start_message

    assert start_message("0.0.0.0", 8050, made).startswith("vdlab app on http://")
    assert f":8050/?token={made}" in start_message("0.0.0.0", 8050, made)
    assert "token" not in start_message("127.0.0.1", 8050, None)


@pytest.fixture(scope="module")
def token_app():
    from vdlab.app import create_app

    app = create_app(host="192.168.1.5", port=8123, token="the-token-of-this-test")
    yield app
    app.vdlab_queue.shutdown()


def test_the_token_opens_the_app_once_then_a_cookie_does(token_app):
    client = token_app.server.test_client()
    host = {"Host": "192.168.1.5:8123"}
    assert client.get("/", headers=host).status_code == 403
    assert client.get("/?token=wrong-token-value", headers=host).status_code == 403
    first = client.get("/?token=the-token-of-this-test", headers=host)
    assert first.status_code == 302 and first.headers["Location"] == "/"
    cookie = first.headers["Set-Cookie"]
    assert "vdlab-token-8123=the-token-of-this-test" in cookie and "HttpOnly" in cookie and "SameSite=Strict" in cookie
    assert client.get("/", headers=host).status_code == 200  # the cookie now
    assert client.post("/_dash-update-component", json={}, headers=host).status_code != 403
    other = token_app.server.test_client()  # no cookie
    assert other.post("/_dash-update-component", json={}, headers=host).status_code == 403
    assert other.get("/", headers={**host, "Authorization": "token the-token-of-this-test"}).status_code == 200


def test_the_host_header_names_the_bound_address(token_app):
    client = token_app.server.test_client()
    token = {"Authorization": "token the-token-of-this-test"}  # a cookie belongs to one host name
    for host in ("evil.example", "evil.example:8123", "192.168.1.6:8123"):
        assert client.get("/", headers={"Host": host, **token}).status_code == 403
    for host in ("192.168.1.5", "localhost:8123", "127.0.0.1:8123", "[::1]:8123"):
        assert client.get("/", headers={"Host": host, **token}).status_code == 200
    evil = {"Host": "localhost", "Origin": "http://evil.example", **token}
    assert client.get("/", headers=evil).status_code == 403
    assert access.host_names("0.0.0.0") >= {"localhost", "127.0.0.1"}
