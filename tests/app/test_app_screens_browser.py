"""Browser tests of the Closed loop, Tires, Saved results and Model comparison screens, the help of every screen
and parameter, and the manual's links: headless Chromium (Playwright) against one app server.

The server runs the stand-in simulator (``--stand-in``: the screens are tested, not the physics), so no run
loop is compiled. Each test saves a screenshot of what it checks in ``out/screenshots/``.
"""

from __future__ import annotations

import io
import json
import re
import shutil
import zipfile

import numpy as np
import pytest

from browser import ROOT, SHOTS, open_page, pid, set_field, sync_api, tab  # noqa: E402,F401

playwright_api = sync_api()

import app_process  # noqa: E402  (tests/app is on the path of its own tests)

TIR = ROOT / "src" / "vdlab" / "library" / "tires" / "MagicFormula61_Parameters.tir"
TABS = ("vehicle", "signals", "driver", "execution", "outputs", "results", "compare", "tires", "theory",
        "sensitivity", "help")


@pytest.fixture(scope="module")
def server():
    proc, url = app_process.start("--stand-in", "--no-warm", poll=0.3)
    yield url
    app_process.stop(proc)


@pytest.fixture(scope="module")
def page(server):
    with open_page(server + "/") as pg:
        yield pg








def shot(page, name, selector=None):
    target = page.locator(selector) if selector else page
    target.screenshot(path=str(SHOTS / f"{name}.png"))


def pick(page, dropdown, text):
    page.click(dropdown)
    page.locator("[role=option] .dash-options-list-option-text",
                 has_text=re.compile(f"^\\s*{re.escape(text)}\\s*$")).first.click()
    page.wait_for_selector(f"{dropdown}:has-text('{text}')")
    page.keyboard.press("Escape")


def test_help_opens_with_f1_and_a_field_shows_its_help_on_focus(page):
    tab(page, "vehicle")
    panel = page.locator("#screen-help-vehicle")
    assert panel.get_attribute("open") is None
    page.locator("body").press("F1")
    page.wait_for_selector("#screen-help-vehicle[open]")
    assert "Apply changes" in panel.inner_text()
    field = page.locator(pid(path="general.mass", type="param"))
    field.focus()
    tip = page.locator("#field-help-tip")
    tip.wait_for(state="visible")
    assert "vehicle mass" in tip.inner_text().lower()
    assert "field-help-tip" in (field.get_attribute("aria-describedby") or "")
    shot(page, "screens_help_on_focus")
    page.keyboard.press("Tab")  # from the field to its row's "?", a tab stop
    assert page.evaluate("document.activeElement.classList.contains('help-icon')")
    page.locator("body").click(position={"x": 5, "y": 5})
    page.locator("body").press("F1")
    page.wait_for_selector("#screen-help-vehicle:not([open])")
    tab(page, "driver")
    own = page.locator(pid(type="cl", key="driver.tau"))
    own.focus()
    text = page.locator("#help-tip-cl-driver-tau")
    text.wait_for(state="visible")
    assert "response delay" not in text.inner_text() and "τ" in text.inner_text()
    assert "help-tip-cl-driver-tau" in (own.get_attribute("aria-describedby") or "")
    page.keyboard.press("Tab")  # the row's help button, described by the same text, keeps it shown
    assert page.evaluate("document.activeElement.getAttribute('aria-describedby')") == "help-tip-cl-driver-tau"
    assert text.is_visible()
    shot(page, "screens_help_on_focus_closed_loop", "#screen-driver")


def test_every_manual_link_of_every_screen_opens_a_rendered_page(page, server):
    hrefs = set()
    for key in TABS:
        tab(page, key)
        hrefs |= set(page.eval_on_selector_all("a[href^='/docs/']", "els => els.map(e => e.getAttribute('href'))"))
    assert len(hrefs) >= 8
    for href in sorted(hrefs):
        path, _, anchor = href.partition("#")
        response = page.request.get(server + path)
        assert response.status == 200, href
        assert response.headers["content-type"].startswith("text/html"), href
        body = response.text()
        assert "<!-- vdlab:" not in body, href
        source = (ROOT / "docs" / path.removeprefix("/docs/")).read_text(encoding="utf-8")
        if "<!-- vdlab:" in source:  # a page with generated tables has them filled in
            assert "<table" in body, href
        if anchor:
            assert f'id="{anchor}"' in body, href
    manual = page.context.browser.new_page(viewport={"width": 1200, "height": 900})
    manual.goto(server + "/docs/vehicle-data.md#suspension")
    manual.wait_for_selector("#suspension")
    assert manual.locator("table").count() > 5
    manual.screenshot(path=str(SHOTS / "screens_manual_page.png"))
    manual.close()


def test_closed_loop_screen_builds_the_maneuver_the_execution_screen_runs(page):
    tab(page, "driver")
    page.wait_for_selector("#cl-summary:has-text('ready')")
    points = pid(type="cl", key="path.points")
    before = page.input_value(points).count("\n")
    plan = page.locator("#cl-plan .nsewdrag").first
    box = plan.bounding_box()
    plan.click(position={"x": box["width"] * 0.9, "y": box["height"] * 0.5})
    page.wait_for_function("([sel, n]) => document.querySelector(sel).value.trim().split('\\n').length === n",
                           arg=[points, before + 2])
    set_field(page, pid(type="cl", key="speed"), "fast")
    page.wait_for_selector(f"{pid(type='cl-error', key='speed')} .field-error")
    assert "'fast'" in page.inner_text(pid(type="cl-error", key="speed"))
    set_field(page, pid(type="cl", key="speed"), "50")
    page.wait_for_selector(f"{pid(type='cl-error', key='speed')}:not(:has(.field-error))", state="attached")
    set_field(page, pid(type="cl", key="driver.preview_time"), "0")
    page.wait_for_selector(f"{pid(type='cl-error', key='driver.preview_time')} .field-error")
    set_field(page, pid(type="cl", key="driver.preview_time"), "1.4")
    pick(page, pid(type="cl", key="road.name"), "library: mu_split")
    page.click(f"{pid(type='cl', key='path.source')} input[value='road']")
    pick(page, pid(type="cl", key="road.roughness"), "C")
    page.wait_for_selector("#road-info:has-text('mu-split straight')")
    page.wait_for_selector("#cl-summary:has-text('road centreline')")
    page.click("#cl-apply")
    page.wait_for_selector("#cl-applied")
    shot(page, "screens_closed_loop", "#screen-driver")
    tab(page, "execution")
    page.click("#exec-run")
    page.wait_for_selector("#jobs-list .job-done", timeout=60_000)
    assert "closed loop (road centreline, mu-split straight)" in page.inner_text("#jobs-list")


def test_tire_screen_draws_the_vehicle_tire_and_an_uploaded_tir_file(page):
    tab(page, "tires")
    page.wait_for_selector("#tire-characteristics tbody tr")
    page.wait_for_selector("#aero-table tbody tr")
    set_field(page, "#tire-loads", "2 kN, 4")
    page.wait_for_selector("#tire-loads-error .field-error")
    assert "decimal comma" in page.inner_text("#tire-loads-error")
    set_field(page, "#tire-loads", "2 kN, 4 kN, 6 kN")
    page.wait_for_function("document.querySelectorAll('#tire-characteristics tbody tr').length === 3")
    page.set_input_files("#tire-upload input[type=file]", str(TIR))
    page.wait_for_selector("#tire-loaded")
    set_field(page, "#tire-camber", "3")
    page.wait_for_selector("#tire-fy .gtitle:has-text('γ = 3°')")
    assert page.locator("#tire-ellipse .scatterlayer .trace").count() >= 12
    shot(page, "screens_tires", "#screen-tires")
    page.set_input_files("#tire-upload input[type=file]", files=[
        {"name": "broken.tir", "mimeType": "text/plain", "buffer": b"[MODEL]\nPROPERTY_FILE_FORMAT='PAC2002'\n"}])
    page.wait_for_selector("#tire-upload-error")
    assert "not loaded" in page.inner_text("#tire-upload-error")


def _run_folder_zip() -> bytes:
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    t = np.arange(0.0, 3.0, 0.01)
    data = np.zeros((t.size, len(CHANNELS)))
    col = {c.name: i for i, c in enumerate(CHANNELS)}
    data[:, col["time"]] = t
    data[:, col["yaw_rate"]] = 0.3 * np.sin(2 * np.pi * 0.5 * t)
    data[:, col["x"]] = 20.0 * t
    result = Result(data, stop_reason="end")
    folder = ROOT / "out" / "tmp-screens-run"
    folder.mkdir(parents=True, exist_ok=True)
    result.to_csv(folder / "channels.csv")
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(folder / "channels.csv", "sine_steer_80/channels.csv")
        z.writestr("sine_steer_80/summary.json", json.dumps({"vehicle": "saved car", "maneuver": "sine_steer_80",
                                                             "stop_reason": "end", "stop_time": 2.99,
                                                             "metrics": {}}))
    shutil.rmtree(folder)
    return buffer.getvalue()


def test_saved_results_load_back_and_join_the_outputs_overlay(page):
    tab(page, "results")
    page.set_input_files("#results-upload input[type=file]", files=[
        {"name": "bad.csv", "mimeType": "text/csv", "buffer": b"time,yaw_rate\ns,deg/s\n0,1\n"}])
    page.wait_for_selector("#results-error")
    assert "registry declares 'rad/s'" in page.inner_text("#results-error")
    page.set_input_files("#results-upload input[type=file]", files=[
        {"name": "run.zip", "mimeType": "application/zip", "buffer": _run_folder_zip()}])
    page.wait_for_selector("#results-loaded")
    assert "saved car / sine_steer_80" in page.inner_text("#results-list")
    shot(page, "screens_saved_results", "#screen-results")
    tab(page, "outputs")
    page.wait_for_selector("#output-runs:has-text('loaded-1')")
    page.wait_for_selector("#output-time-plot .scatterlayer .trace")
    shot(page, "screens_outputs_with_loaded_run", "#screen-outputs")
    # the 3-D screen shows the Outputs screen's runs: a saved result has no vehicle model to draw, and says so
    tab(page, "anim")
    page.wait_for_selector("#anim-message:has-text('run it again')")


def test_model_comparison_screen_runs_the_picked_models(page, server):
    own = page.context.browser.new_page(viewport={"width": 1400, "height": 1000})  # a tab, and session, of its
    try:  # own: the maneuver compared is this test's, whatever the tests before left
        own.goto(server + "/")
        compare_the_picked_models(own)
    finally:
        own.close()


def compare_the_picked_models(page):
    tab(page, "driver")  # the closed-loop screen's default maneuver: one whose duration the comparison may set
    page.wait_for_selector("#cl-summary:has-text('ready')")
    page.click("#cl-apply")
    page.wait_for_selector("#cl-applied")
    tab(page, "compare")
    for box in page.locator("#compare-models input[type=checkbox]").all():
        if box.is_checked():
            box.uncheck()
    page.click("#compare-run")
    page.wait_for_selector("#compare-error")
    assert "pick at least one model" in page.inner_text("#compare-error")
    page.locator("#compare-models input[value='full']").check()
    set_field(page, "#compare-duration", "-2")
    page.click("#compare-run")
    page.wait_for_selector("#compare-duration-error .field-error")
    set_field(page, "#compare-duration", "4")
    page.click("#compare-run")
    try:  # queued (the refusals above left an error note there: that one is replaced now)
        page.wait_for_selector("#compare-queued, #compare-progress, #compare-done, #compare-failed")
        page.wait_for_selector("#compare-done, #compare-failed", timeout=60_000)
    except playwright_api.TimeoutError:
        pytest.fail(f"no comparison: {page.inner_text('#compare-message')}")
    assert page.locator("#compare-done").count(), page.inner_text("#compare-message")
    page.wait_for_selector("#compare-peaks tbody tr")
    assert "full" in page.inner_text("#compare-peaks")
    shot(page, "screens_model_comparison", "#screen-compare")
