"""Browser tests of the web app: headless Chromium (Playwright) against one running app server.

The server (``tests/app/app_server.py``) runs in a subprocess on a free port
for the whole module; its worker process warms up (compiles the run loop)
while the first test uses the page. Each test saves a screenshot of the screen
it checks in ``out/screenshots/``.
"""

from __future__ import annotations


import pytest

from browser import SHOTS, open_page, pick, pid, set_field, sync_api, tab, wait_done  # noqa: E402,F401

playwright_api = sync_api()

import app_process  # noqa: E402  (tests/app is on the path of its own tests)

RUN_TIMEOUT = 90_000  # ms: the worker loads the run loop from the kernel cache (app_process compiles it)


@pytest.fixture(scope="module")
def server():
    proc, url = app_process.start(poll=0.3)
    yield url + "/"
    app_process.stop(proc)  # the server stops its worker processes


@pytest.fixture(scope="module")
def page(server):
    with open_page(server, timeout_ms=20_000) as pg:
        yield pg










def job_rows(page):
    return page.locator("#jobs-list tbody tr")


def test_load_change_spring_rate_run_and_see_outputs(page):
    tab(page, "vehicle")
    pick(page, "vehicle-library", "sports_car")
    page.wait_for_selector("#vehicle-status:has-text('sports_car')", timeout=40_000)
    spring = pid(path="suspension.front.spring_rate", type="param")
    set_field(page, spring, "31")
    page.click("#vehicle-apply")
    page.wait_for_function("([sel, v]) => document.querySelector(sel) && document.querySelector(sel).value === v "
                           "&& document.querySelector('#vehicle-errors').innerText === ''", arg=[spring, "31"])
    page.locator(spring).scroll_into_view_if_needed()
    page.screenshot(path=str(SHOTS / "vehicle_data.png"))

    tab(page, "signals")  # the ISO 3888-1 double lane change, one trial at a fixed speed (no speed search)
    pick(page, "maneuver-name", "double_lane_change")
    speed = pid(key="speed", type="man-value")
    page.wait_for_selector(speed)
    assert page.inner_text("#maneuver-values .standard-row:has(label:text-is('speed')) .param-unit") == "km/h"
    set_field(page, speed, "60")
    page.wait_for_selector("#maneuver-summary:has-text('double_lane_change (speed 60 km/h)')")
    page.wait_for_selector("#maneuver-preview .legendtext:has-text('cones')")
    assert "default pending the standard text" in page.inner_text("#maneuver-values")
    page.screenshot(path=str(SHOTS / "input_signals.png"), full_page=True)

    tab(page, "execution")
    page.wait_for_selector("#exec-standard-note")
    page.click("#exec-run")
    row = page.locator("#jobs-list tbody tr", has_text="double_lane_change (speed 60 km/h)").first
    wait_done(row, RUN_TIMEOUT)
    page.screenshot(path=str(SHOTS / "execution_done.png"))

    tab(page, "outputs")
    page.wait_for_selector("#output-time-plot .ytitle:has-text('yaw_rate')")
    page.wait_for_selector("#output-time-plot .scatterlayer .trace")
    page.wait_for_selector("#metrics-table td:has-text('max yaw_rate')")
    def metric_row(name):  # (unit, value) of a row of the metrics table
        cells = page.evaluate("name => [...document.querySelectorAll('#metrics-table tr')].map(r => [...r"
                              ".querySelectorAll('td')].map(c => c.innerText.trim())).find(c => c[0] === name)",
                              name)
        assert cells, f"no row {name!r} in the metrics table"
        return cells[1], cells[2]

    assert metric_row("passed")[1] in ("passed", "failed")
    unit, highest = metric_row("max_speed_passed")
    assert unit == "km/h" and (highest.startswith("—") if metric_row("passed")[1] == "failed" else
                               abs(float(highest) - 60) < 1)
    page.wait_for_selector("#output-trajectory .legendtext:has-text('cones')")
    page.screenshot(path=str(SHOTS / "outputs.png"), full_page=True)


def test_invalid_values_show_at_their_field_and_do_not_run(page):
    tab(page, "vehicle")
    spring = pid(path="suspension.front.spring_rate", type="param")
    set_field(page, spring, "-5")
    page.click("#vehicle-apply")
    error = page.locator(pid(path="suspension.front.spring_rate", type="param-error"))
    error.locator(".field-error").wait_for()
    assert "greater than 0" in error.inner_text()
    assert "not changed" in page.inner_text("#vehicle-errors")
    error.scroll_into_view_if_needed()
    page.screenshot(path=str(SHOTS / "vehicle_invalid.png"))
    set_field(page, spring, "31")  # back to the valid vehicle for the next tests

    tab(page, "execution")
    before = job_rows(page).count()
    set_field(page, pid(key="dt", type="exec"), "0.5")
    page.click("#exec-run")
    dt_error = page.locator(pid(key="dt", type="exec-error"))
    dt_error.locator(".field-error").wait_for()
    assert "at most" in dt_error.inner_text()
    page.screenshot(path=str(SHOTS / "execution_invalid.png"))
    assert job_rows(page).count() == before
    set_field(page, pid(key="dt", type="exec"), "0.001")


def test_malformed_upload_shows_an_error(page):
    tab(page, "vehicle")
    name_before = page.inner_text("#vehicle-status")
    page.set_input_files("#vehicle-upload input[type=file]", files=[{
        "name": "broken.toml", "mimeType": "text/plain", "buffer": b"[general\nmass = = 1200\n"}])
    page.wait_for_selector("#vehicle-error-box:has-text('not valid TOML')")
    assert page.inner_text("#vehicle-status") == name_before
    page.screenshot(path=str(SHOTS / "upload_error.png"))


def test_long_run_shows_progress_and_page_stays_responsive(page):
    tab(page, "signals")  # an open-loop maneuver: its simulated time is set on the Execution screen
    pick(page, "maneuver-name", "sine_steer_80")
    page.wait_for_selector("#maneuver-summary:has-text('sine_steer_80')")
    tab(page, "execution")
    set_field(page, pid(key="duration", type="exec"), "80")
    page.fill("#exec-label", "long run")
    page.click("#exec-run")
    row = page.locator("#jobs-list tbody tr", has_text="long run").first
    row.locator(".job-running").wait_for(timeout=RUN_TIMEOUT)
    page.wait_for_function("[...document.querySelectorAll('#jobs-list tr')].some(r => r.innerText.includes("
                           "'long run') && r.querySelector('progress') && +r.querySelector('progress').value > 0)")
    page.screenshot(path=str(SHOTS / "execution_progress.png"))

    tab(page, "theory")  # another control answers while the run goes on
    set_field(page, "#theory-friction", "0.8")
    page.wait_for_selector("#theory-vehicle:has-text('μ = 0.8')", timeout=15_000)
    tab(page, "execution")
    assert "running" in row.inner_text()  # the theory screen answered before the run ended
    page.screenshot(path=str(SHOTS / "execution_responsive.png"))
    wait_done(row, RUN_TIMEOUT)


def test_a_running_job_is_cancelled_from_its_row(page):
    tab(page, "execution")  # the sine steer of the previous test, 80 s simulated: paced over a few seconds
    set_field(page, pid(key="duration", type="exec"), "80")
    page.fill("#exec-label", "to cancel")
    page.click("#exec-run")
    row = page.locator("#jobs-list tbody tr", has_text="to cancel").first
    row.locator(".job-running").wait_for(timeout=RUN_TIMEOUT)
    row.locator("button.job-cancel").click()
    row.locator(".job-failed").wait_for(timeout=30_000)
    assert "cancelled" in row.inner_text() and row.locator("button.job-cancel").count() == 0
    assert "cancelled run-" in page.inner_text("#exec-message")
    page.screenshot(path=str(SHOTS / "execution_cancelled.png"))
