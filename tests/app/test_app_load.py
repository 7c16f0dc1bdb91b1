"""A lab session's load: 30 students each run a lane change within the same minute; then a reload in Chromium.

One app server (``app_server.py``) with the real simulator, two workers (one per core of the lab machine)
and a store in a temporary folder. The load test talks HTTP on loopback, as the page does: each of 30
browsers (clients with their own cookie jar) loads the page, presses Run on the default maneuver (the ISO
3888-1 double lane change, about 0.1 s of compiled simulation) and polls its jobs table twice a second, all
started together. Every run must finish (none refused, none lost), each browser must see its own run and
no other, and the slowest wait (Run pressed -> seen done) is printed and bounded.

Before the clock starts, one probe run waits for the server's warm-up: on a fresh checkout that is the
one-time compile of the run loop (a minute or two), else the workers loading it from the disk cache.
"""

from __future__ import annotations

import concurrent.futures
import json
import shutil
import time
from pathlib import Path

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import app_process  # noqa: E402
from dash_requests import DashClient  # noqa: E402
from test_app_security import jobs_of, queued_id, run  # noqa: E402
from test_app_sessions import run_ids_in_outputs  # noqa: E402

from vdlab.app import tasks  # noqa: E402

if not tasks.simulation_available()[0]:
    pytest.skip("the run loop is not built: the load test needs the real simulator", allow_module_level=True)

SESSIONS = 30
WORKERS = 2
WARM_S = 400.0  # the probe's wait: a cold compile took 67-160 s on a loaded 2-core machine
SLOWEST_S = 90.0  # 30 lane changes of ~0.1 s on 2 workers, plus page loads and polling by 30 browsers
ROOT = Path(__file__).resolve().parents[2]
SHOTS = ROOT / "out" / "screenshots"
CHROMIUM = "/usr/bin/chromium"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    proc, url = app_process.start("--workers", str(WORKERS), "--store", str(tmp_path_factory.mktemp("store")))
    yield url
    app_process.stop(proc)


@pytest.fixture(scope="module")
def warm(server):
    """The server once its workers can run: a probe run has finished (it waited for the warm-up)."""
    probe = DashClient(server, timeout=60)
    sid, _ = probe.session()
    job = queued_id(run(probe, sid, label="probe")[1])
    assert job, "the probe run was not queued"
    end = time.time() + WARM_S
    while time.time() < end:
        state = jobs_of(probe, sid).get(job)
        if state and state[0] in ("done", "failed"):
            assert state[0] == "done", state
            return server
        time.sleep(1.0)
    pytest.fail(f"the probe run did not finish within {WARM_S:g} s: {jobs_of(probe, sid)}")


def _student(url: str, start: float) -> dict:
    """One browser: load the page, press Run, poll the jobs table (as the page does, every 0.5 s) until done."""
    client = DashClient(url, timeout=60)
    while time.time() < start:  # all together
        time.sleep(0.005)
    sid, _ = client.session()
    status, body = run(client, sid, label="lane change")
    job = queued_id(body)
    pressed = time.time()
    if not job:
        return {"sid": sid, "job": None, "refused": json.dumps(body)[:300]}
    seen = {}
    while time.time() < pressed + 2 * SLOWEST_S:
        seen = jobs_of(client, sid)
        if seen.get(job, ("",))[0] in ("done", "failed"):
            break
        time.sleep(0.5)
    return {"sid": sid, "job": job, "wait": time.time() - pressed, "seen": seen,
            "outputs": run_ids_in_outputs(client, sid), "client": client}


def test_thirty_sessions_each_run_a_lane_change_and_see_only_their_own(warm):
    start = time.time() + 1.0
    with concurrent.futures.ThreadPoolExecutor(SESSIONS) as pool:
        students = list(pool.map(lambda _: _student(warm, start), range(SESSIONS)))
    refused = [s["refused"] for s in students if s["job"] is None]
    assert refused == [], refused
    ids = [s["job"] for s in students]
    assert len(set(ids)) == SESSIONS and len({s["sid"] for s in students}) == SESSIONS
    for s in students:
        assert s["seen"].keys() == {s["job"]}, s["seen"]  # its own run, and no other
        assert s["seen"][s["job"]][0] == "done", s["seen"]  # none lost, none failed
        assert s["outputs"] == [s["job"]]
    waits = sorted(s["wait"] for s in students)
    print(f"\n{SESSIONS} sessions, {WORKERS} workers: slowest wait {waits[-1]:.1f} s, median "
          f"{waits[len(waits) // 2]:.1f} s, fastest {waits[0]:.1f} s (Run pressed -> seen done)")
    assert waits[-1] < SLOWEST_S
    # and after the rush, each student's run is still there on a reload
    for s in students[:3]:
        again, _ = s["client"].session()
        assert again == s["sid"] and jobs_of(s["client"], again).keys() == {s["job"]}


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason=f"Chromium is not installed at {CHROMIUM}")
def test_a_reload_in_chromium_keeps_the_vehicle_the_maneuver_values_and_the_runs(warm):
    playwright_api = pytest.importorskip("playwright.sync_api", reason="Playwright for Python is not installed")
    from browser import ARGS, pick, pid, set_field, tab

    SHOTS.mkdir(parents=True, exist_ok=True)
    with playwright_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.set_default_timeout(30_000)
            page.goto(warm + "/", timeout=90_000)  # a loaded machine: the page and its scripts take a while
            page.wait_for_selector("#group-general .param-row", timeout=60_000)
            pick(page, "vehicle-library", "suv")
            page.wait_for_selector("#vehicle-status:has-text('suv')")
            tab(page, "signals")
            speed = pid(key="speed", type="man-value")
            page.wait_for_selector(speed)
            set_field(page, speed, "60")
            page.wait_for_selector("#maneuver-summary:has-text('(speed 60 km/h)')")
            tab(page, "execution")
            page.click("#exec-run")
            row = page.locator("#jobs-list tbody tr", has_text="(speed 60 km/h)").first
            row.locator(".job-done").wait_for(timeout=60_000)
            run_id = row.locator("td").first.inner_text()

            page.reload()
            try:
                page.wait_for_selector("#vehicle-status:has-text('library vehicle suv')", timeout=60_000)
            finally:
                page.screenshot(path=str(SHOTS / "session_reload.png"))
            tab(page, "signals")
            page.wait_for_selector("#maneuver-summary:has-text('(speed 60 km/h)')")
            assert page.input_value(speed) == "60"
            tab(page, "execution")
            again = page.locator(f"#job-row-{run_id}")
            again.locator(".job-done").wait_for()
            assert page.locator("#jobs-list tbody tr").count() == 1
            page.screenshot(path=str(SHOTS / "session_reload.png"))

            # Export session, then Import session in another browser: the vehicle, the values and the run come too
            with page.expect_download() as download:
                page.click("#session-export")
            exported = SHOTS.parent / "session-export.zip"
            download.value.save_as(exported)
            assert download.value.suggested_filename.startswith("vdlab-session-suv-")
            other = browser.new_context(viewport={"width": 1400, "height": 900}).new_page()
            other.set_default_timeout(30_000)
            other.goto(warm + "/", timeout=90_000)
            other.wait_for_selector("#group-general .param-row", timeout=60_000)
            other.set_input_files("#session-import input[type=file]", str(exported))
            other.wait_for_selector("#session-notice:has-text('1 run')")  # the page reloads with what came in
            assert "imported from session-export.zip" in other.inner_text("#vehicle-status")
            tab(other, "execution")
            try:
                other.locator("#jobs-list tbody tr .job-done").wait_for(timeout=60_000)
            finally:
                other.screenshot(path=str(SHOTS / "session_imported.png"))
            assert "(speed 60 km/h)" in other.inner_text("#jobs-list")
            other.screenshot(path=str(SHOTS / "session_imported.png"))
        finally:
            browser.close()
