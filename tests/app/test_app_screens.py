"""The Closed loop, Tires, Saved results and Model comparison screens, the help of every screen and parameter,
and the manual the app serves — without a browser: their builders and checks, and their callbacks through
Flask's test client (requests as the Dash renderer sends them)."""

from __future__ import annotations

import base64
import dataclasses
import io
import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import (closed_loop_spec as cls, compare_runs, compare_screen, driver_screen, help as help_screen,
                       jobs, manual, outputs, results_screen, specs, tasks, tire_screen)
from vdlab.errors import InputError

from dash_requests import DashClient, find  # noqa: E402  (tests/app is on the path of its own tests)

ROOT = Path(__file__).resolve().parents[2]
TIR = ROOT / "src" / "vdlab" / "library" / "tires" / "MagicFormula61_Parameters.tir"
ROAD = """[road]
name = "test S-bend"
friction = 0.7

[[segment]]
type = "straight"
length = "50 m"

[[segment]]
type = "arc"
radius = "60 m"
direction = "left"
angle = "40 deg"
bank = "-4 %"
"""


def data_url(raw: bytes, kind: str = "application/octet-stream") -> str:
    return f"data:{kind};base64," + base64.b64encode(raw).decode()


def spec(**parts) -> dict:
    base = {"mode": cls.MODE, "path": {"source": "points", "points": cls.DEFAULT_POINTS}, "road": {"name": cls.FLAT},
            "driver": {}, "speed": "60", "gear": "auto", "duration": "20"}
    for key, value in parts.items():
        base[key] = {**base[key], **value} if isinstance(base.get(key), dict) else value
    return base


def problems(fn, *args) -> dict[str, str]:
    with pytest.raises(InputError) as info:
        fn(*args)
    return {p.path: p.message for p in info.value.problems}


# -- the closed-loop maneuver ----------------------------------------------------------------

def test_the_driver_form_has_exactly_the_fields_of_driver_settings():
    from vdlab.maneuvers.closed_loop import DriverSettings

    assert list(cls.DRIVER_FIELDS) == [f.name for f in dataclasses.fields(DriverSettings)]
    assert cls.default_text("max_rate") == "1000"  # deg/s: the display unit of a rate
    assert cls.default_text("gain") == ""  # derived


def test_a_closed_loop_spec_builds_the_driver_road_and_speed_it_names():
    m = specs.build(spec(path={"source": "road"}, road={"name": "mu_split", "roughness": "B", "seed": "7",
                                                        "friction": "0.8"},
                         driver={"preview_time": "1.3", "tau": "0.2", "max_rate": "600", "heading": "yaw",
                                 "speed_integral_time": "off"}, speed="54", gear="3"))
    assert m.kind == "closed_loop" and m.road is not None and m.road.profile is not None
    assert m.road.name == "mu-split straight" and m.path.length == pytest.approx(m.road.length, rel=1e-3)
    assert m.driver.preview_time == 1.3 and m.driver.tau == 0.2 and m.driver.heading == "yaw"
    assert m.driver.max_rate == pytest.approx(np.radians(600)) and m.driver.speed_integral_time is None
    assert m.initial_speed == pytest.approx(15.0) and m.gear == 3 and m.duration == 20.0
    assert float(m.road_friction.value(np.array([0.0]))[0]) == pytest.approx(0.8)
    again = specs.build(spec(path={"source": "road"}, road={"name": "mu_split", "roughness": "B", "seed": "7"}))
    assert np.array_equal(again.road.profile.left, m.road.profile.left)  # same seed, same road


def test_every_bad_closed_loop_field_is_named_with_its_value():
    found = problems(specs.build, spec(path={"points": "0 0\n10 x\n5"}, speed="fast", gear="x", duration="-3",
                                       driver={"tau": "0", "heading": "up", "dead_band": "-5"},
                                       road={"friction": "9"}))
    assert "'fast'" in found["speed"] and "'x'" in found["gear"] and "greater than 0 s" in found["duration"]
    assert "'10 x'" in found["path.points[2]"] and "two numbers" in found["path.points[3]"]
    assert "greater than 0 s" in found["driver.tau"] and "course, yaw" in found["driver.heading"]
    assert "at least 0 N" in found["driver.dead_band"] and "0.05 to 2" in found["road.friction"]
    assert "pick a road" in problems(specs.build, spec(path={"source": "road"}))["path.source"]
    assert "needs a road map" in problems(specs.build, spec(road={"roughness": "C"}))["road.roughness"]
    assert "valid" not in problems(specs.build, spec(road={"name": "../../etc/passwd"}))["road.name"]
    assert "repeats" in problems(cls.parse_points, "0 0\n0 0.01\n5 5")["path.points[2]"]


def test_an_uploaded_road_is_read_in_memory_and_its_problems_name_the_line_not_a_server_path():
    road = cls.road_of({"name": cls.UPLOADED, "file": "bend.toml", "toml": ROAD})
    assert road.name == "test S-bend" and road.column("bank").min() == pytest.approx(-0.04)
    with pytest.raises(InputError) as info:
        cls.road_of({"name": cls.UPLOADED, "file": "bad.toml", "toml": ROAD.replace('"60 m"', '"60 kg"')})
    text = str(info.value)
    assert "bad.toml" in text and "radius" in text and "/tmp" not in text and "vdlab-road-" not in text
    stations = "x,y,bank,friction\n" + "".join(f"{x},{0.002 * x * x:g},0.02,{0.9 if x < 60 else 0.3}\n"
                                                for x in range(0, 101, 5))
    road = cls.road_of({"name": cls.UPLOADED, "file": "survey.csv", "toml": stations})
    assert road.length > 100 and road.column("friction_left").min() == pytest.approx(0.3)
    assert road.column("bank").max() == pytest.approx(0.02)


def test_an_uploaded_opendrive_road_is_read_and_its_problems_name_the_element():
    """A line then a 100 m radius arc (a quarter circle) as OpenDRIVE: 50 m + 157.08 m of road, ending 100 m to
    the left of the line's end and heading 90 degrees."""
    xodr = ('<OpenDRIVE><header/><road id="1" length="207.08"><planView>'
            '<geometry s="0" x="0" y="0" hdg="0" length="50"><line/></geometry>'
            '<geometry s="50" x="50" y="0" hdg="0" length="157.0796327"><arc curvature="0.01"/></geometry>'
            '</planView><lanes><laneSection s="0"><right><lane id="-1"><width sOffset="0" a="3.5" b="0" c="0" '
            'd="0"/></lane></right></laneSection></lanes></road></OpenDRIVE>')
    road = cls.road_of({"name": cls.UPLOADED, "file": "bend.xodr", "toml": xodr})
    assert road.length == pytest.approx(207.08, abs=0.01)
    assert road.column("x")[-1] == pytest.approx(150.0, abs=1e-3)
    assert road.column("y")[-1] == pytest.approx(100.0, abs=1e-3)
    with pytest.raises(InputError) as info:
        no_heading = xodr.replace('hdg="0" length="50"', 'length="50"')
        cls.road_of({"name": cls.UPLOADED, "file": "bad.xodr", "toml": no_heading})
    text = str(info.value)
    assert "bad.xodr" in text and "missing attribute 'hdg'" in text and "vdlab-road-" not in text


def capture_simulate(vehicle, maneuver, **execution):
    """A stand-in run that keeps what it was given (in the worker it would be pickled by reference)."""
    from vdlab.sim.result import Result

    capture_simulate.seen = (vehicle, maneuver, execution)
    return Result(np.array([[0.0], [0.01]]), channels=[tasks._Channel("time", "s")], vehicle=vehicle,
                  maneuver=maneuver)


def test_the_closed_loop_screen_sets_the_maneuver_that_the_run_task_rebuilds_and_runs(car):
    session = vdlab.app.sessions.Session(id="t", vehicle=car)
    session.set_vehicle(car, origin="library vehicle compact_hatchback")
    session.uploads["road"] = ("bend.toml", ROAD)
    ids = [{"type": "cl", "key": k} for k in ("path.source", "road.name", "road.roughness", "speed",
                                              "driver.preview_time", "driver.min_preview")]
    form = driver_screen.spec_of(ids, ["road", cls.UPLOADED, "A", "45", "1.6", "8"], session)
    assert form["road"]["toml"] == ROAD and form["road"]["file"] == "bend.toml"
    session.set_maneuver(form, specs.build(form))
    tasks.run_task(lambda *a: None, capture_simulate, session.vehicle_store, session.maneuver_spec, {})
    _vehicle, maneuver, _ = capture_simulate.seen
    assert maneuver.kind == "closed_loop" and maneuver.road.name == "test S-bend"
    assert maneuver.driver.preview_time == 1.6 and maneuver.driver.min_preview == 8.0
    assert maneuver.road.profile is not None and maneuver.initial_speed == pytest.approx(12.5)


# -- tires -----------------------------------------------------------------------------------

def test_an_uploaded_tir_file_is_parsed_packed_and_drawn_with_its_camber():
    tire = tire_screen.uploaded_tire(data_url(TIR.read_bytes()), "C:\\Users\\x\\MagicFormula61_Parameters.tir")
    assert tire.source == "upload: MagicFormula61_Parameters.tir" and tire.nominal_load > 1000
    fx, fy, mz, ellipse = tire_screen.curve_figures(tire, np.array([3000.0, 5000.0]), np.radians(4.0), "x")
    assert len(fx.data) == 2 and len(ellipse.data) == 2 * (len(tire_screen.ELLIPSE_ALPHAS_DEG) + 1)
    from vdlab import tires

    assert abs(tires.evaluate(tire, 4000.0, 0.0, 0.0, np.radians(4.0)).fy) > 50.0  # camber thrust
    table = tire_screen.characteristics_table(tire, np.array([3000.0, 5000.0]))
    assert len(table.children[1].children) == 2


@pytest.mark.parametrize("raw, name, expected", [
    (b"[MODEL]\nFITTYP = 61\n", "short.tir", "missing"),
    (TIR.read_bytes(), "tyre.txt", "expected a tire property file (.tir)"),
    (b"\x00" * (300 * 1024), "huge.tir", "larger than 256 kB"),
])
def test_a_bad_tir_upload_says_what_is_wrong(raw, name, expected):
    with pytest.raises(InputError) as info:
        tire_screen.uploaded_tire(data_url(raw), name)
    assert expected in str(info.value)


def test_tire_loads_and_camber_fields_read_units_strictly():
    assert list(tire_screen.parse_loads("2 kN, 4.5 kN")) == [2000.0, 4500.0]
    assert tire_screen.parse_loads(" ") is None
    assert "decimal comma" in problems(tire_screen.parse_loads, "4,5 kN")["loads"]
    assert "force" in problems(tire_screen.parse_loads, "2 m")["loads"]
    assert "9**9" in problems(tire_screen.parse_loads, "9**9**9")["loads[0]"]
    assert tire_screen.parse_camber("2") == pytest.approx(np.radians(2.0))
    assert "±15 deg" in problems(tire_screen.parse_camber, "40")["camber"]


def test_the_tire_and_aero_theory_panels_of_the_cli_are_shown(car):
    from plotly.utils import PlotlyJSONEncoder

    shown = json.dumps(tire_screen.theory_panels(car), cls=PlotlyJSONEncoder)
    for heading in ("Tires at the static loads", "Rolling resistance", "Aerodynamics"):
        assert heading in shown
    assert shown.count('"front"') >= 1 and "drag power" in shown
    fig = tire_screen.road_load_figure(car)
    drag, rolling, total = (fig.data[k].y for k in (0, 2, 4))  # force traces (each has its power trace after it)
    np.testing.assert_allclose(total, drag + rolling)
    assert drag[0] == 0 and drag[-1] > rolling[-1]  # drag grows with v², rolling resistance nearly constant


# -- saved results ---------------------------------------------------------------------------

def saved_run(tmp_path, stop_time=1.99) -> tuple[Path, "object"]:
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    t = np.arange(0.0, 2.0, 0.01)
    data = np.zeros((t.size, len(CHANNELS)))
    col = {c.name: i for i, c in enumerate(CHANNELS)}
    data[:, col["time"]], data[:, col["yaw_rate"]] = t, np.sin(t)
    data[5, col["ay"]] = np.nan
    result = Result(data)
    result.to_csv(tmp_path / "channels.csv")
    (tmp_path / "summary.json").write_text(json.dumps({"vehicle": "suv", "maneuver": "step_steer",
                                                       "stop_reason": "end", "stop_time": stop_time,
                                                       "metrics": {"peak": 1.5, "nested": {"x": 1}}}))
    return tmp_path, result


def test_a_saved_channels_csv_loads_back_as_the_same_channels(tmp_path):
    folder, original = saved_run(tmp_path)
    label, loaded = results_screen.load(data_url((folder / "channels.csv").read_bytes()), "channels.csv")
    assert label == "channels.csv" and loaded.names == original.names
    np.testing.assert_array_equal(loaded.data, original.data)  # NaN where it was NaN
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.write(folder / "channels.csv", "run/channels.csv")
        z.write(folder / "summary.json", "run/summary.json")
    label, loaded = results_screen.load(data_url(buffer.getvalue()), "run.zip")
    assert label == "run.zip (suv / step_steer)" and loaded.stop_reason == "end"
    assert loaded.metrics == {"peak": 1.5} and loaded.stop_time == pytest.approx(1.99)


@pytest.mark.parametrize("text, where, expected", [
    ("time,yaw_rate\ns,rad/s\n0,1\n0,2\n", "line 4", "does not increase"),
    ("time,yaw_rate\ns,deg/s\n0,1\n", "line 2", "registry declares 'rad/s'"),
    ("yaw_rate,time\nrad/s,s\n0,1\n", "line 1", "expected time"),
    ("time,yaw_rate\ns,rad/s\n0,abc\n", "line 3", "'abc'"),
    ("time,yaw_rate,yaw_rate\ns,rad/s,rad/s\n0,1,1\n", "line 1", "appears twice"),
    ("time,x;rm -rf\ns,m\n0,1\n", "line 1", "not a channel name"),
    ("time\ns\n", "channels.csv", "at least one row"),
])
def test_a_bad_channels_csv_names_its_line(text, where, expected):
    with pytest.raises(InputError) as info:
        results_screen.load(data_url(text.encode()), "channels.csv")
    problem = info.value.problems[0]
    assert where in problem.path and expected in problem.message


def test_a_zip_without_channels_or_unpacking_too_large_is_refused():
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.writestr("run/summary.json", "{}")
    assert "no channels.csv" in str(problems(results_screen.load, data_url(buffer.getvalue()), "run.zip"))
    bomb = io.BytesIO()
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("channels.csv", b"0" * (results_screen.MAX_UNZIPPED_BYTES + 10))
    assert len(bomb.getvalue()) < 100_000
    assert "unpacks to" in str(problems(results_screen.load, data_url(bomb.getvalue()), "bomb.zip"))


def test_a_loaded_run_joins_the_runs_that_the_outputs_screen_overlays(tmp_path):
    folder, _ = saved_run(tmp_path)
    label, result = results_screen.load(data_url((folder / "channels.csv").read_bytes()), "channels.csv")
    queue = jobs.JobQueue(workers=1)
    try:
        job = queue.add_result(result, label, "tab-1")
        assert job.status == jobs.DONE and job.id.startswith("loaded-")
        assert outputs._results(queue, [job.id], "tab-1") == [(job, result)]
        assert outputs._results(queue, [job.id], "tab-2") == []  # another tab sees nothing of it
        fig = outputs.time_figure(outputs._results(queue, [job.id], "tab-1"), ["yaw_rate"])
        assert len(fig.data) == 1
    finally:
        queue.shutdown()


# -- model comparison ------------------------------------------------------------------------

def test_the_comparison_task_runs_each_model_and_reports_the_one_that_cannot(car, monkeypatch):
    from vdlab.sim import ladder

    calls = []

    def fake_model(model, vehicle, maneuver, **execution):
        calls.append(model)
        if model == "kinematic":
            raise InputError("the kinematic model cannot run this maneuver")
        return capture_simulate(vehicle, maneuver, **execution)

    monkeypatch.setattr(ladder, "simulate_model", fake_model)
    store = specs.vehicle_store(car)
    out = compare_runs.compare_task(lambda *a: None, None, store, specs.default_spec(),
                                    ["kinematic", "single_track"], {"duration": 2.0}) \
        if not specs.is_standard(specs.build(specs.default_spec())) else None
    if out is None:  # the default maneuver is a standard test: compare a catalogue open-loop maneuver
        out = compare_runs.compare_task(lambda *a: None, None, store,
                                        {"mode": "catalogue", "name": "sine_steer_80", "values": {}},
                                        ["kinematic", "single_track"], {"duration": 2.0})
    assert calls == ["kinematic", "single_track"]
    assert "cannot run" in out["kinematic"]["error"] and "payload" in out["single_track"]
    with pytest.raises(InputError):
        compare_runs.compare_task(lambda *a: None, None, store, specs.default_spec(), ["bicycle"], {})
    assert "pick at least one" in problems(compare_screen.picked, [])["models"]
    assert compare_screen.execution_of("3") == {"duration": 3.0}
    assert "greater than 0 s" in problems(compare_screen.execution_of, "-1")["duration"]


# -- help and the manual ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def app():
    from vdlab.app.main import create_app

    built = create_app(queue=jobs.JobQueue(workers=1))
    yield built
    built.vdlab_queue.shutdown()


@pytest.fixture(scope="module")
def layout(app):
    return DashClient(flask_client=app.server.test_client()).layout()


def _walk(node):
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            yield item
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)


def test_every_screen_has_a_help_panel_and_every_help_button_describes_an_existing_text(app, layout):
    from vdlab.app.main import SCREENS

    assert [k for k, _ in SCREENS] == [k for k in help_screen.SCREENS if k in dict(SCREENS)]
    assert set(help_screen.SCREENS) == {k for k, _ in SCREENS}
    for key, _ in SCREENS:
        assert find(layout, f"screen-help-{key}") is not None, key
    props = [n["props"] for n in _walk(layout) if isinstance(n.get("props"), dict)]
    ids = {p["id"] for p in props if isinstance(p.get("id"), str)}
    buttons = [p for p in props if "help-button" in str(p.get("className", ""))]
    described = [p["aria-describedby"] for p in buttons]
    assert len(buttons) >= len(cls.DRIVER_FIELDS) + len(driver_screen.RUN_FIELDS) + len(tire_screen.FIELDS)
    assert all(d in ids for d in described), [d for d in described if d not in ids][:5]
    assert len(set(described)) == len(described)  # one text per button: no id given twice


def test_every_manual_link_the_app_shows_opens_a_page_with_its_anchor(app, layout, tmp_path, monkeypatch):
    monkeypatch.setattr(manual, "site_dir", lambda: tmp_path)  # no built site: the app renders each page itself
    client = app.server.test_client()
    hrefs = {p["href"] for p in (n.get("props") for n in _walk(layout)) if isinstance(p, dict)
             and isinstance(p.get("href"), str) and p["href"].startswith("/docs/")}
    hrefs |= {f"/docs/{page}" for _t, _x, page in help_screen.SCREENS.values() if page}
    assert "/docs/vehicle-data.md#general" in hrefs
    for href in sorted(hrefs):
        path, _, anchor = href.partition("#")
        response = client.get(path)
        assert response.status_code == 200 and response.mimetype == "text/html", href
        body = response.get_data(as_text=True)
        assert "<!-- vdlab:" not in body and "<h1" in body, href
        if anchor:
            assert f'id="{anchor}"' in body, href
    assert client.get("/docs/no-such-page.md").status_code == 404
    for forged in ("/docs/../pyproject.toml", "/docs/%2e%2e/pyproject.toml", "/manual/../pyproject.toml",
                   "/docs/hooks.py"):
        assert client.get(forged).status_code == 404, forged


def test_the_generated_tables_are_in_the_rendered_page():
    page = manual.render("vehicle-data.md")
    assert re.search(r"<td><code>spring_rate</code></td>", page) and page.count("<table") > 10
    assert "yaw_rate" in manual.render("channels.md")


def test_the_api_pages_the_app_renders_itself_leave_no_build_syntax(monkeypatch, tmp_path):
    """Without a built site the app renders a manual page itself: an API reference page shows no mkdocstrings
    block (``::: module``) or directive as text, but says what ``make docs`` adds instead."""
    monkeypatch.setattr(manual, "site_dir", lambda: tmp_path)
    pages = sorted(p.relative_to(manual.docs_dir()).as_posix() for p in (manual.docs_dir() / "api").rglob("*.md"))
    assert "api/tires.md" in pages
    for page in pages:
        html = manual.render(page)
        assert ":::" not in html and "<!-- vdlab:" not in html, page
    assert "API reference of <code>vdlab.tires</code>" in manual.render("api/tires.md")


def test_the_built_manual_is_served_instead_once_make_docs_has_built_it(app, tmp_path, monkeypatch):
    (tmp_path / "vehicle-data.html").write_text("<html>built</html>")
    monkeypatch.setattr(manual, "site_dir", lambda: tmp_path)
    client = app.server.test_client()
    response = client.get("/docs/vehicle-data.md")
    assert response.status_code == 302 and response.headers["Location"].endswith("/manual/vehicle-data.html")
    assert client.get("/manual/vehicle-data.html").get_data(as_text=True) == "<html>built</html>"
    assert client.get("/docs/channels.md").status_code == 200  # not built: rendered


# -- the callbacks, as the renderer calls them ------------------------------------------------

def simple_call(client, first_output, inputs, state, changed):
    """A callback whose outputs have plain string ids: the outputs listed from its dependency."""
    dep = client.dependency(first_output)
    outs = [o.split(".", 1) for o in dep["output"].strip(".").split("...")]
    return client.call(first_output, inputs=inputs, state=state, outputs=[(i, p) for i, p in outs], changed=changed)


def test_the_upload_callbacks_keep_the_checked_data_in_the_tab_and_answer_every_failure(app, tmp_path):
    client = DashClient(flask_client=app.server.test_client())
    sid = find(client.layout(), "session-id")["data"]
    status, body = simple_call(client, "..tire-source.options", [("tire-upload", "contents", data_url(
        TIR.read_bytes()))], [("tire-upload", "filename", "/home/x/MagicFormula61_Parameters.tir"),
                              ("session-id", "data", sid)], ["tire-upload.contents"])
    assert status == 200 and body["response"]["tire-source"]["value"] == tire_screen.UPLOADED
    assert app.vdlab_sessions.get(sid).uploads["tire"].source == "upload: MagicFormula61_Parameters.tir"
    status, body = simple_call(client, "..tire-source.options", [("tire-upload", "contents", data_url(b"x"))],
                               [("tire-upload", "filename", "x.tir"), ("session-id", "data", sid)],
                               ["tire-upload.contents"])
    assert status == 200 and "not loaded" in json.dumps(body["response"]["tire-message"])
    folder, _ = saved_run(tmp_path)
    status, body = simple_call(client, "..results-message.children", [("results-upload", "contents", data_url(
        (folder / "channels.csv").read_bytes()))], [("results-upload", "filename", "channels.csv"),
                                                   ("session-id", "data", sid)], ["results-upload.contents"])
    assert status == 200 and "loaded loaded-" in json.dumps(body["response"]["results-message"])
    loaded = [j for j in app.vdlab_queue.of_session(sid, "run") if j.id.startswith("loaded-")]
    assert len(loaded) == 1 and loaded[0].status == jobs.DONE
    status, body = simple_call(client, "..results-message.children", [("results-upload", "contents", data_url(
        b"nope"))], [("results-upload", "filename", "notes.txt"), ("session-id", "data", sid)],
        ["results-upload.contents"])
    assert status == 200 and "channels.csv, or a run folder zipped" in json.dumps(body["response"])


def test_a_speed_profile_along_the_path_is_built_and_checked_against_the_vehicle(car):
    m = cls.build_for(spec(speed_profile="0, 40\n100, 70\n250, 30"), car)
    assert list(np.round(m.speed.speed * 3.6, 6)) == [40.0, 70.0, 30.0] and m.initial_speed == pytest.approx(40 / 3.6)
    found = problems(cls.build_for, spec(speed_profile="0, 40\n20, 200"), car)
    assert "engine and the driven wheels' adhesion" in found["speed_profile[1]"]
    assert "top speed" in problems(cls.build_for, spec(speed="400"), car)["speed[0]"]
    assert "does not increase" in problems(specs.build, spec(speed_profile="0 40\n0 50"))["speed_profile[2]"]
    assert "first point at s = 0 m" in problems(specs.build, spec(speed_profile="5 40\n9 50"))["speed_profile"]
