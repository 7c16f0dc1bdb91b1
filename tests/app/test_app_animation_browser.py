"""The 3-D screen in headless Chromium: plays a 10-s run and measures the frame rate, scrubs the time plot and
sees the car move, overlays two runs as two cars, and shows the chase and the fixed camera.

One app server (``tests/app/app_server.py``, the real simulator: the screen shows the run's roll, steer and
spin) and one browser for the module. WebGL in headless Chromium is SwiftShader (software); the test checks
that the view really renders through WebGL and prints the renderer and the frame rate. Screenshots in
``out/screenshots/anim_*.png``.
"""

from __future__ import annotations

import re

import pytest

from browser import SHOTS, open_page, pick, pid, set_field, sync_api, tab, wait_done  # noqa: E402,F401

playwright_api = sync_api()

import app_process  # noqa: E402  (tests/app is on the path of its own tests)

# WebGL without a GPU: ANGLE on SwiftShader (Chromium no longer falls back to it unasked); the page itself is
# composited on the CPU, which leaves SwiftShader to the 3-D view
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu-compositing",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]
RUN_TIMEOUT = 90_000  # ms: the worker loads the run loop from the kernel cache (app_process compiles it)
MIN_FPS = 30.0
MEASURE_MS = 2_500  # ms of playback over which the frame rate is measured (after 1 s of playing)
ATTEMPTS = 3
# frames the view drew, from requestAnimationFrame timestamps, over ``ms`` of playback
MEASURE = """ms => new Promise(done => {
    const first = window.vdlabAnim.state();
    requestAnimationFrame(function start(t0) {
        requestAnimationFrame(function wait(now) {
            if (now - t0 < ms) { requestAnimationFrame(wait); return; }
            const last = window.vdlabAnim.state(), seconds = (now - t0) / 1000;
            done({fps: (last.frames - first.frames) / seconds, seconds: seconds, played: last.time - first.time,
                  renderer: last.gl.renderer, scale: last.scale});
        });
    });
})"""


@pytest.fixture(scope="module")
def server():
    proc, url = app_process.start(poll=0.3)
    yield url + "/"
    app_process.stop(proc)


@pytest.fixture(scope="module")
def page(server):
    errors: list[str] = []

    def listen(pg):
        pg.on("pageerror", lambda err: errors.append(str(err)))
        pg.page_errors = errors

    with open_page(server, width=1300, args=ARGS, timeout_ms=40_000, before=listen) as pg:
        yield pg










def run(page, label):
    tab(page, "execution")
    page.fill("#exec-label", label)
    page.click("#exec-run")
    wait_done(page.locator("#jobs-list tbody tr", has_text=label).first, RUN_TIMEOUT)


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
    windows = []
    for _ in range(ATTEMPTS):  # the best of a few windows: a burst of load on the shared machine spoils one
        page.evaluate("window.vdlabAnim.seek(0)")
        page.click("#anim-play")
        page.wait_for_function("s => window.vdlabAnim.state().time > s + 1.0", arg=s["start"])  # settled
        windows.append(page.evaluate(MEASURE, MEASURE_MS))
        page.click("#anim-play")  # pause
        if windows[-1]["fps"] >= MIN_FPS:
            break
    best = max(windows, key=lambda w: w["fps"])
    rates = ", ".join(f"{w['fps']:.1f}" for w in windows)
    print(f"\n3-D view: {best['fps']:.1f} frames/s over {best['seconds']:.2f} s of playback of a 10-s run at 1x "
          f"(WebGL 2, {best['renderer']}; drawn at {100 * best['scale']:.0f} % resolution while playing; "
          f"windows measured: {rates} frames/s)")
    assert best["fps"] >= MIN_FPS, windows
    assert best["played"] > 0.8 * best["seconds"], best  # played at 1x: the run's time went on with the clock
    cursor = page.locator("#anim-plot .vdlab-time-cursor")  # the time cursor moved with the car
    assert cursor.is_visible() and 0 < float(cursor.get_attribute("data-time")) <= 10.0
    assert not state(page)["playing"]
    page.screenshot(path=str(SHOTS / "anim_play.png"), full_page=True)


def hover_plot(page, fraction: float) -> float:
    """Move the mouse over this screen's time plot at ``fraction`` of its time axis; the time there [s]."""
    area = page.locator("#anim-plot .nsewdrag").first
    box = area.bounding_box()
    page.mouse.move(box["x"] + fraction * box["width"], box["y"] + 0.5 * box["height"])
    lo, hi = page.evaluate("document.querySelector('#anim-plot .js-plotly-plot')._fullLayout.xaxis.range")
    return lo + fraction * (hi - lo)


def test_scrubbing_the_time_plot_moves_the_car(page):
    tab(page, "anim")
    page.wait_for_selector("#anim-plot .nsewdrag")
    before = state(page)
    t = hover_plot(page, 0.25)
    page.wait_for_function("t => Math.abs(window.vdlabAnim.state().time - t) < 0.25", arg=t)
    early = state(page)
    t = hover_plot(page, 0.75)
    page.wait_for_function("t => Math.abs(window.vdlabAnim.state().time - t) < 0.25", arg=t)
    late = state(page)
    assert not late["playing"] and late["time"] > early["time"] + 3
    assert late["cars"][0]["x"] > early["cars"][0]["x"] + 50  # 80 km/h: 22 m/s for 5 s
    assert early["time"] != before["time"] or early["cars"][0]["x"] != before["cars"][0]["x"]
    page.wait_for_function("t => { const c = document.querySelector('#anim-plot .vdlab-time-cursor'); "
                           "return c && c.style.display === 'block' && Math.abs(+c.dataset.time - t) < 0.25; }", arg=t)
    page.screenshot(path=str(SHOTS / "anim_scrub.png"), full_page=True)

    page.focus("#anim-canvas")  # the keys of the view: one frame on, then the end
    page.keyboard.press("ArrowRight")
    assert state(page)["time"] > late["time"]
    page.keyboard.press("End")
    assert state(page)["time"] == state(page)["end"]


def test_two_runs_are_two_cars_in_the_chase_and_the_fixed_camera(page):
    tab(page, "signals")
    pick(page, "maneuver-name", "double_lane_change")
    speed = pid(key="speed", type="man-value")
    page.wait_for_selector(speed)
    set_field(page, speed, "60")
    page.wait_for_selector("#maneuver-summary:has-text('double_lane_change (speed 60 km/h)')")
    run(page, "lane change")
    tab(page, "anim")
    try:
        page.wait_for_function("document.querySelector('#anim-runs').innerText.includes('lane change')")
    except Exception:
        page.screenshot(path="/tmp/anim_fail.png", full_page=True)
        print(page.inner_text("#anim-runs"), page.inner_text("#jobs-list") if page.locator("#jobs-list").count() else "")
        raise
    lane = state(page)["cars"][0]["id"]
    page.click("#anim-runs")
    search = page.locator("input.dash-dropdown-search:visible")
    search.first.wait_for()
    search.first.fill("sine ten")
    page.locator("[role=option] .dash-options-list-option-text", has_text="sine ten").first.click()
    page.keyboard.press("Escape")
    page.wait_for_function("window.vdlabAnim.state().cars.length === 2")
    cars = state(page)["cars"]
    assert cars[0]["id"] == lane and cars[1]["id"] != lane
    assert page.locator("#anim-legend .anim-legend-item").count() == 2
    page.select_option("#anim-exaggeration", "5")
    # the moment of the largest body roll of the lane change (the track begins 60 m, 3.6 s, after the start)
    t_roll = page.evaluate("""() => { let best = [0, 0];
        for (let t = 3.6; t < 9; t += 0.1) { window.vdlabAnim.seek(t); const r = Math.abs(window.vdlabAnim.state()
            .cars[0].roll); if (r > best[1]) best = [t, r]; } window.vdlabAnim.seek(best[0]); return best[0]; }""")
    s = state(page)
    assert s["exaggeration"] == 5 and s["time"] == pytest.approx(t_roll)
    assert abs(s["cars"][0]["roll"]) > 5 * 0.01  # five times a roll of more than half a degree
    assert all(c["arrows"] == 8 for c in s["cars"])
    page.wait_for_selector("#anim-view canvas")
    page.locator("#anim-view").screenshot(path=str(SHOTS / "anim_chase.png"))
    page.select_option("#anim-camera", "fixed")
    page.wait_for_function("window.vdlabAnim.state().camera === 'fixed'")
    page.evaluate("t => window.vdlabAnim.seek(t)", t_roll + 1.5)  # the cars pass the camera
    page.locator("#anim-view").screenshot(path=str(SHOTS / "anim_fixed.png"))
    page.uncheck("#anim-forces")
    page.wait_for_function("window.vdlabAnim.state().cars.every(c => c.arrows === 0)")
    assert page.page_errors == []
