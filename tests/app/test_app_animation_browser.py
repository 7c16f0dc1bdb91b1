"""The 3-D screen in headless Chromium: plays a 10-s run and measures the frame rate, scrubs the time plot and
sees the car move, overlays two runs as two cars, and shows the chase and the fixed camera.

One app server (``tests/app/app_server.py``, the real simulator: the screen shows the run's roll, steer and
spin) and one browser for the module. WebGL in headless Chromium is SwiftShader (software); the test checks
that the view really renders through WebGL and prints the renderer and the frame rate. Screenshots in
``out/screenshots/anim_*.png``.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
playwright_api = pytest.importorskip("playwright.sync_api", reason="Playwright for Python is not installed")
if shutil.which(CHROMIUM) is None:
    pytest.skip(f"Chromium is not installed at {CHROMIUM}", allow_module_level=True)
pytest.importorskip("dash", reason="dash is not installed")

import app_process  # noqa: E402  (tests/app is on the path of its own tests)

ROOT = Path(__file__).resolve().parents[2]
SHOTS = ROOT / "out" / "screenshots"
# WebGL without a GPU: ANGLE on SwiftShader (Chromium no longer falls back to it unasked); the page itself is
# composited on the CPU, which leaves SwiftShader to the 3-D view
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu-compositing",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]
RUN_TIMEOUT = 150_000  # ms: the first run may wait for the worker's warm-up, which compiles the run loop
MIN_FPS = 30.0
MEASURE_MS = 3_000  # ms of playback over which the frame rate is measured


@pytest.fixture(scope="module")
def server():
    proc, url = app_process.start(poll=0.3)
    yield url + "/"
    app_process.stop(proc)


@pytest.fixture(scope="module")
def page(server):
    SHOTS.mkdir(parents=True, exist_ok=True)
    with playwright_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        pg = browser.new_page(viewport={"width": 1300, "height": 1000})
        pg.set_default_timeout(20_000)
        errors: list[str] = []
        pg.on("pageerror", lambda err: errors.append(str(err)))
        pg.goto(server)
        pg.wait_for_selector("#group-general .param-row", timeout=60_000)
        pg.page_errors = errors
        yield pg
        browser.close()


def pid(**parts) -> str:
    import json

    return "[id='" + json.dumps(parts, sort_keys=True, separators=(",", ":")) + "']"


def tab(page, key):
    page.click(f"#tab-{key}")
    page.wait_for_selector(f"#screen-{key}", state="visible")


def pick(page, dropdown_id, text):
    """Choose the option ``text`` of a dropdown (as tests/app/test_app_browser.py does)."""
    page.click(f"#{dropdown_id}")
    search = page.locator("input.dash-dropdown-search:visible")
    search.first.wait_for()
    search.first.fill(text)
    option = page.locator("[role=option] .dash-options-list-option-text",
                          has_text=re.compile(f"^\\s*{re.escape(text)}\\s*$"))
    option.first.click()
    page.keyboard.press("Escape")


def set_field(page, selector, value):
    page.fill(selector, value)
    page.press(selector, "Enter")


def run(page, label):
    tab(page, "execution")
    page.fill("#exec-label", label)
    page.click("#exec-run")
    page.locator("#jobs-list tbody tr", has_text=label).first.locator(".job-done").wait_for(timeout=RUN_TIMEOUT)


def state(page) -> dict:
    return page.evaluate("window.vdlabAnim.state()")


def cars_loaded(page, ids):
    page.wait_for_function("ids => { const s = window.vdlabAnim && window.vdlabAnim.state(); return s && "
                           "s.cars.length === ids.length && ids.every((id, i) => s.cars[i].id === id); }",
                           arg=ids)


def test_plays_a_10_s_run_at_30_fps_or_more(page):
    tab(page, "signals")
    pick(page, "maneuver-name", "sine_steer_80")
    page.wait_for_selector("#maneuver-summary:has-text('sine_steer_80')")
    tab(page, "execution")
    set_field(page, pid(key="duration", type="exec"), "10")
    run(page, "sine ten")
    tab(page, "anim")
    page.wait_for_selector("#anim-canvas")
    assert page.page_errors == []
    first = page.evaluate("[...document.querySelectorAll('#anim-runs .dash-dropdown-value-item, #anim-runs')]"
                          ".map(e => e.innerText).join(' ')")
    assert "sine ten" in first
    job = re.search(r"run-\d+", first).group(0)
    cars_loaded(page, [job])
    s = state(page)
    assert s["gl"] and s["gl"]["webgl2"], s["gl"]
    assert abs(s["end"] - s["start"] - 10.0) < 0.05, s
    page.select_option("#anim-speed", "1")
    page.click("#anim-play")
    page.wait_for_function("s => window.vdlabAnim.state().time > s + 1.0", arg=s["start"])  # the view has settled
    result = page.evaluate("""ms => new Promise(done => {
        const first = window.vdlabAnim.state();
        const t0 = performance.now();
        requestAnimationFrame(function wait(now) {
            if (now - t0 < ms) { requestAnimationFrame(wait); return; }
            const last = window.vdlabAnim.state();
            done({frames: last.frames - first.frames, seconds: (performance.now() - t0) / 1000,
                  played: last.time - first.time, renderer: last.gl.renderer, scale: last.scale});
        });
    })""", MEASURE_MS)
    fps = result["frames"] / result["seconds"]
    print(f"\n3-D view: {fps:.1f} frames/s over {result['seconds']:.2f} s of playback of a 10-s run "
          f"(WebGL 2, {result['renderer']}; drawn at {100 * result['scale']:.0f} % resolution)")
    assert fps >= MIN_FPS, result
    assert result["played"] > 0.8 * result["seconds"], result  # played at 1x: the run's time went on
    cursor = page.evaluate("() => { const gd = document.querySelector('#anim-plot .js-plotly-plot'); return "
                           "(gd.layout.shapes || []).filter(s => s.name === 'vdlab-time-cursor').map(s => s.x0); }")
    assert len(cursor) == 1 and 0 < cursor[0] <= 10.0, page.evaluate(
        "() => { const gd = document.querySelector('#anim-plot .js-plotly-plot'); return [typeof window.Plotly, "
        "!!gd, gd && gd.data && gd.data.length, gd && JSON.stringify(gd.layout.shapes), window.vdlabAnim.state()]; }")
    page.click("#anim-play")  # pause
    page.screenshot(path=str(SHOTS / "anim_play.png"), full_page=True)
