"""Browser checks of the screens' answers users asked for: every tire channel plotted, one colour per run,
a streamed CSV download, every upload answered, theory fields refused with the reason, the custom signals'
units and limits, sweeps overlaid, edits applied as entered, a library pick over edits confirmed (and every
upload answered after it) and a request the server refuses answered in the page.

One app server (the stand-in simulation: the screens are checked, not the physics) and one Chromium for
the module; each test saves a screenshot of what it checks in ``out/screenshots/``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from browser import ROOT, SHOTS, open_page, pick, pid, set_field, sync_api, tab, wait_done  # noqa: E402,F401

playwright_api = sync_api()

import app_process  # noqa: E402  (tests/app is on the path of its own tests)

RUN_TIMEOUT = 60_000  # ms: a stand-in run takes a second or two, the first one starts the worker process
TIRE_FILE = next((Path(__file__).resolve().parents[2] / "src" / "vdlab" / "library").rglob("*.tir"))


@pytest.fixture(scope="module")
def server():
    proc, url = app_process.start("--stand-in", "--no-warm", poll=0.3)
    yield url + "/"
    app_process.stop(proc)


@pytest.fixture(scope="module")
def page(server):
    with open_page(server, accept_downloads=True) as pg:
        yield pg










def shot(page, name, full=False):
    page.screenshot(path=str(SHOTS / f"{name}.png"), full_page=full)


def run_sine_steer(page, label):
    tab(page, "execution")
    page.fill("#exec-label", label)
    set_field(page, pid(key="duration", type="exec"), "3")
    page.click("#exec-run")
    wait_done(page.locator("#jobs-list tbody tr", has_text=label).first, RUN_TIMEOUT)


def figure_data(page, graph_id):
    return page.evaluate(f"() => document.querySelector('#{graph_id} .js-plotly-plot').data"
                         ".map(t => ({name: t.name, color: t.line && t.line.color, legend: t.showlegend}))")


def test_an_edit_applies_as_entered_and_a_pick_over_it_asks_first(page):
    tab(page, "vehicle")
    mass = pid(path="general.mass", type="param")
    set_field(page, mass, "1450")
    page.wait_for_selector("#vehicle-source:has-text(', edited')")
    page.wait_for_selector("#vehicle-applied:has-text('applied: general.mass')")
    assert page.inner_text("#vehicle-source").count("edited") == 1 and "/" not in page.inner_text("#vehicle-source")
    set_field(page, mass, "1460")
    page.wait_for_selector("#vehicle-applied:has-text('applied: general.mass')")
    assert page.inner_text("#vehicle-source").count("edited") == 1
    tab(page, "theory")  # Theory computes with the mass as entered, without Apply
    page.wait_for_selector("#theory-vehicle:has-text('edited')")
    tab(page, "vehicle")
    asked = []
    page.once("dialog", lambda d: (asked.append(d.message), d.dismiss()))
    pick(page, "vehicle-library", "suv")
    page.wait_for_function("() => document.querySelector('#vehicle-library').innerText.indexOf('suv') < 0")
    assert asked and "discards the edits" in asked[0]
    assert page.input_value(mass) == "1460"  # cancelled: the edited vehicle stays
    page.once("dialog", lambda d: (asked.append(d.message), d.accept()))
    pick(page, "vehicle-library", "suv")
    page.wait_for_selector("#vehicle-source:text-is('(library vehicle suv)')")
    assert len(asked) == 2
    shot(page, "defects_vehicle_confirmed")


def test_every_upload_answers(page):
    tab(page, "vehicle")
    upload = "#vehicle-upload input[type=file]"
    page.set_input_files(upload, files=[{"name": TIRE_FILE.name, "mimeType": "application/octet-stream",
                                         "buffer": TIRE_FILE.read_bytes()}])
    page.wait_for_selector("#vehicle-error-box:has-text('tire property file')")
    shot(page, "defects_upload_tir")
    page.set_input_files(upload, files=[{"name": "big.toml", "mimeType": "text/plain", "buffer": b"#" * 3_000_000}])
    page.wait_for_selector("#vehicle-error-box:has-text('3,000,000 bytes')")
    assert "tire property file" not in page.inner_text("#vehicle-errors")  # the old message is replaced
    good = (ROOT / "src" / "vdlab" / "library" / "vehicles" / "compact_hatchback.toml")
    good = good if good.is_file() else next((ROOT / "src" / "vdlab" / "library").rglob("compact_hatchback.toml"))
    for n in range(2):  # the same file twice: read twice (an edit in between shows that it was)
        page.set_input_files(upload, files=[{"name": "mine.toml", "mimeType": "text/plain",
                                             "buffer": good.read_bytes()}])
        page.wait_for_selector("#vehicle-source:text-is('(upload: mine.toml)')")
        assert page.inner_text("#vehicle-errors") == ""
        if n == 0:
            set_field(page, pid(path="general.mass", type="param"), "1500")
            page.wait_for_selector("#vehicle-source:text-is('(upload: mine.toml, edited)')")
    shot(page, "defects_upload_again")


def test_a_request_the_server_refuses_is_answered_in_the_page(page):
    tab(page, "vehicle")
    description = pid(path="info.description", type="param")
    before = page.input_value(description)
    page.fill(description, "x" * 25_000)  # past the longest text a form field may send (20 000): refused unread
    page.press(description, "Enter")
    alert = page.locator("#request-refused[role=alert]")
    alert.wait_for()
    assert "info.description.value" in alert.inner_text() and "25000 characters" in alert.inner_text()
    shot(page, "defects_request_refused")
    set_field(page, description, before + " (kept)")  # the next answer of the same callback clears the alert
    page.wait_for_selector("#vehicle-applied:has-text('applied: info.description')")
    alert.wait_for(state="hidden")


def test_theory_refuses_a_field_and_names_each_limit(page):
    tab(page, "theory")
    set_field(page, "#theory-friction", "abc")
    page.wait_for_selector("#theory-error-box:has-text('friction μ')")
    assert "'abc'" in page.inner_text("#theory-error-box")
    shot(page, "defects_theory_refused")
    set_field(page, "#theory-friction", "0.9")
    page.wait_for_selector("#theory-vehicle:has-text('μ = 0.9')")
    page.wait_for_selector("#theory-errors:empty", state="attached")
    text = page.inner_text("#theory-performance") + page.inner_text("#theory-braking")
    assert "grade the engine holds" in text and "adhesion holds" in text and "limited by" in text
    assert "no ABS" in text and "reaction" in text and "ideal ABS" in text
    page.locator("#theory-braking table").scroll_into_view_if_needed()
    shot(page, "defects_theory_labels")


def test_custom_signals_in_degrees_with_the_steering_limit(page):
    tab(page, "signals")
    pick(page, "maneuver-name", "custom open loop")
    kind = "steering_wheel"
    page.click(f"{pid(channel=kind, type='sig-type')}")
    page.locator("[role=option] .dash-options-list-option-text", has_text=re.compile(r"^\s*sine\s*$")).first.click()
    amplitude = pid(channel=kind, key="amplitude", type="sig-key")
    page.wait_for_selector(amplitude)
    set_field(page, pid(channel=kind, key="frequency", type="sig-key"), "0.5")
    set_field(page, amplitude, "30")
    page.wait_for_selector("#maneuver-summary:has-text('custom')")
    peak_js = ("() => { const p = document.querySelector('#maneuver-preview .js-plotly-plot');"
               " return p && p._fullData && p._fullData.length ? Math.max(...Array.from(p._fullData[0].y)) : null; }")
    try:  # the preview redraws after each field's callback: wait for the one with both fields
        page.wait_for_function(f"() => Math.abs(({peak_js})() - 30) < 0.1", timeout=15_000)
    except playwright_api.TimeoutError:
        pass  # the assertion below says what the preview shows
    peak = page.evaluate(peak_js)
    assert peak is not None and abs(peak - 30) < 0.1, peak  # 30 is 30 deg at the wheel, not 30 rad
    row = page.locator(f".param-row:has({amplitude})")
    assert row.locator(".param-unit").inner_text() == "deg"
    doc = row.locator(".param-typical").bounding_box()
    assert doc["height"] < 40  # the description on one line, not one word per line
    set_field(page, amplitude, "30 rad")
    error = page.locator(pid(form="custom", key=f"{kind}.amplitude", type="man-error"))
    error.locator(".field-error").wait_for()
    assert "1719 deg" in error.inner_text() and "max_steering_wheel_angle" in error.inner_text()
    row.scroll_into_view_if_needed()
    shot(page, "defects_custom_limit")
    set_field(page, amplitude, "30")
    page.wait_for_selector(f"{pid(form='custom', key=f'{kind}.amplitude', type='man-error')}:empty",
                           state="attached")


def test_every_tire_channel_plots_in_one_colour_per_run_and_downloads(page):
    tab(page, "signals")
    pick(page, "maneuver-name", "sine_steer_80")
    page.wait_for_selector("#maneuver-summary:has-text('sine_steer_80')")
    run_sine_steer(page, "first")
    run_sine_steer(page, "second")
    tab(page, "outputs")
    page.wait_for_function("() => document.querySelector('#output-runs').innerText.includes('second')")
    page.click("#output-runs")
    page.locator("[role=option]", has_text="first").first.click()
    page.keyboard.press("Escape")
    pick(page, "output-group", "tires")
    page.click("#output-channels")
    page.get_by_role("button", name="Select All", exact=True).click()
    page.keyboard.press("Escape")
    page.wait_for_selector("#output-page-note:has-text('page 1 of 4')")
    plots = ("() => Object.keys(document.querySelector('#output-time-plot .js-plotly-plot')._fullLayout)"
             ".filter(k => /^yaxis[0-9]*$/.test(k)).length")
    page.wait_for_function(f"{plots} === 12", timeout=90_000)
    pick(page, "output-page", "4")
    page.wait_for_selector("#output-page-note:has-text('page 4 of 4')")
    last = int(page.inner_text("#output-page-note").split(" of ")[0].split("–")[1])
    total = int(page.inner_text("#output-page-note").split(" of ")[1].split(",")[0])
    assert last == total > 34
    page.wait_for_function(f"{plots} === {total - 36}", timeout=90_000)
    page.wait_for_selector("#app-error:empty", state="attached")
    shot(page, "defects_tire_channels", full=True)
    colours: dict[str, set] = {}
    for graph in ("output-time-plot", "output-trajectory", "output-gg", "output-ellipses"):
        for trace in figure_data(page, graph):
            if trace["name"] and trace["name"].startswith("run-"):
                colours.setdefault(trace["name"], set()).add(trace["color"])
    assert len(colours) == 2 and all(len(c) == 1 for c in colours.values())
    assert len(set.union(*colours.values())) == 2
    with page.expect_download() as info:
        page.click("#output-csv")
    download = info.value
    path = download.path()
    head = Path(path).read_text(encoding="utf-8").splitlines()[:3]
    assert head[0].startswith("time [s],") and download.suggested_filename.endswith(".csv")  # units in the names
    page.wait_for_selector("#output-download-note:has-text('downloading')")
    shot(page, "defects_download")


def test_two_sweeps_overlaid_and_cleared(page):
    tab(page, "sensitivity")
    pick(page, "sens-maneuver", "sine_steer_80")
    assert "suspension.rear.spring_rate" in page.inner_text("#sens-parameter")  # front and rear together
    set_field(page, "#sens-values", "0.5x, 1x, 1.5x")
    pick(page, "sens-channel", "maneuver metric · max_yaw_rate [deg/s]")
    for n in (1, 2):
        page.click("#sens-run")
        page.wait_for_function(f"() => (document.querySelector('#sens-plot .js-plotly-plot')._fullData || [])"
                               f".filter(t => t.x && t.x.length === 3).length === {n}", timeout=RUN_TIMEOUT)
        set_field(page, "#sens-values", "0.7x, 1x, 1.4x")
    names = [t["name"] for t in figure_data(page, "sens-plot")]
    assert len(names) == 2 and all("max_yaw_rate" in n for n in names)
    page.wait_for_selector("#sens-plot .legendtext")
    shot(page, "defects_sweeps")
    page.click("#sens-clear")
    page.wait_for_function("() => (document.querySelector('#sens-plot .js-plotly-plot').data || []).length === 0")
