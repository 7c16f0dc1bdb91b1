"""Web app helpers and callbacks without a browser: forms from the declarations, edits, uploads,
maneuvers (standard maneuvers' forms from their declared values), the job queue and its worker
processes, theory and output figures."""

from __future__ import annotations

import base64
import math
import os
import pickle
import time

import numpy as np
import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import common, input_signals, jobs, outputs, theory, vehicle_data
from vdlab.errors import InputError


def _ids(component, found=None):
    found = [] if found is None else found
    cid = getattr(component, "id", None)
    if cid is not None:
        found.append(cid)
    children = getattr(component, "children", None)
    for child in children if isinstance(children, (list, tuple)) else [children]:
        if hasattr(child, "to_plotly_json"):
            _ids(child, found)
    return found


def test_display_rules():
    assert common.display("rad", "steering.max_steering_wheel_angle") == ("deg", pytest.approx(180 / math.pi))
    assert common.display("m/s", "initial_speed")[0] == "km/h"
    assert common.display("rad/s", "engine.idle_speed")[0] == "rpm"
    assert common.display("rad/s", "yaw_rate")[0] == "deg/s"
    assert common.display("N/m", "suspension.front.spring_rate") == ("kN/m", 1e-3)
    assert common.display("m/s", "suspension.front.damper_velocity")[0] == "m/s"
    assert common.to_change("30", "N/m", "spring_rate") == "30.0 kN/m"
    assert common.to_change("30 N/mm", "N/m", "spring_rate") == "30 N/mm"


def test_form_has_a_field_for_every_parameter(car):
    from dash import html

    ids = _ids(html.Div(vehicle_data.form(car)))
    fields = {i["path"] for i in ids if isinstance(i, dict) and i.get("type") == "param"}
    errors = {i["path"] for i in ids if isinstance(i, dict) and i.get("type") == "param-error"}
    tables = [i["key"] for i in ids if isinstance(i, dict) and i.get("type") == "curve-table"]
    for p in common.parameters():
        assert p.path in errors
        assert (p.path in fields) != p.is_curve
    assert "engine.torque_curve_speed" in tables and "suspension.front.damper_velocity" in tables


def test_spring_rate_edit_in_display_units(car):
    changes, problems = vehicle_data.changes_from_form(car, {"suspension.front.spring_rate": "30",
                                                             "general.mass": "1380"}, {})
    assert problems == [] and changes == {"suspension.front.spring_rate": "30.0 kN/m"}
    assert car.with_changes(changes).get("suspension.front.spring_rate") == pytest.approx(30e3)


def test_invalid_value_is_placed_at_its_field(car):
    changes, _ = vehicle_data.changes_from_form(car, {"suspension.front.spring_rate": "-5"}, {})
    with pytest.raises(InputError) as info:
        car.with_changes(changes)
    at_field, _, general = common.place_problems(info.value.problems)
    assert "greater than 0" in at_field["suspension.front.spring_rate"][0] and not general


def test_curve_table_edit(car):
    key = "engine.torque_curve_speed"
    decls = dict(vehicle_data.curve_tables())[key]
    rows = vehicle_data._table_rows(decls, car.flat())
    assert vehicle_data.changes_from_form(car, {}, {key: rows}) == ({}, [])
    rows[0]["engine.torque_curve_torque"] = 170
    changes, _ = vehicle_data.changes_from_form(car, {}, {key: rows})
    assert car.with_changes(changes).get("engine.torque_curve_torque")[0] == pytest.approx(170)


def _upload(text: bytes) -> str:
    return "data:text/plain;base64," + base64.b64encode(text).decode()


def test_uploads(car):
    from vdlab.params.toml_io import dumps_vehicle

    good = vehicle_data.vehicle_from_upload(_upload(dumps_vehicle(car.to_dict()).encode()), "mine.toml")
    assert good == car
    with pytest.raises(InputError, match="not valid TOML"):
        vehicle_data.vehicle_from_upload(_upload(b"[general\nmass = = 1"), "bad.toml")
    with pytest.raises(InputError, match="at most"):
        vehicle_data.vehicle_from_upload(_upload(b"#" * (common.MAX_UPLOAD_BYTES + 1)), "big.toml")
    with pytest.raises(InputError, match="UTF-8"):
        vehicle_data.vehicle_from_upload(_upload(b"\xff\xfe\x00"), "bin.toml")


def test_vehicle_store_round_trip(car):
    assert common.vehicle_from_store(common.vehicle_store(car)) == car


def test_maneuvers_from_forms():
    m = input_signals.build_catalogue("sine_steer_80", {"initial_speed": "100 km/h",
                                                         "steering_wheel.amplitude": "10 deg", "duration": ""})
    assert m.initial_speed == pytest.approx(100 / 3.6)
    assert np.max(m.signal("steering_wheel").value(np.linspace(0, 10, 2001))) == pytest.approx(
        math.radians(10), rel=1e-3)
    custom = input_signals.build_custom({"duration": "5 s", "initial_speed": "60 km/h"},
                                        {"steering_wheel": {"type": "step", "time": "1 s", "to": "15 deg"},
                                         "throttle": {"type": "none"}})
    assert custom.signal("steering_wheel").value(np.array([2.0]))[0] == pytest.approx(math.radians(15))
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS

    assert len(input_signals.preview_figure(custom).data) == len(INPUT_CHANNELS) == 9  # one row per input
    with pytest.raises(InputError):
        input_signals.build_custom({"duration": "5 s"}, {"steering_wheel": {"type": "step", "to": "15 deg"}})
    assert input_signals.declared_values(next(e for e in input_signals.catalogue() if e.name == "sine_steer_80"))


# -- tasks for the worker processes (module level: they are pickled by reference) -------------

def _slow_task(report, gate):
    report(0.5)
    end = time.time() + 20
    while not os.path.exists(gate) and time.time() < end:
        time.sleep(0.02)
    return "ok"


def _bad_task(report):
    raise RuntimeError("boom")


def _die_task(report):
    report(0.3)
    os._exit(7)  # the worker process dies, as in a crash of compiled code


def _double_task(report, x):
    return 2 * x


def _fake_simulate(vehicle, maneuver, progress=None, duration=None, **_):
    """A stand-in for vdlab.simulate (the worker must not compile the run loop in a unit test)."""
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    t = np.linspace(0.0, float(duration or 1.0), 51)
    data = np.zeros((len(t), len(CHANNELS)))
    col = {c.name: i for i, c in enumerate(CHANNELS)}
    data[:, col["time"]] = t
    data[:, col["yaw_rate"]] = 0.1 * np.sin(t)
    if progress:
        progress(t[-1], t[-1])
    return Result(data, vehicle=vehicle, maneuver=maneuver, metrics={"peak": np.float64(0.1)}, notes=["fake"])


def test_job_queue_failures_stay_apart(tmp_path):
    queue = jobs.JobQueue(workers=2)
    gate = str(tmp_path / "gate")
    try:
        a = queue.submit(_slow_task, gate, label="a", session="s1")
        b = queue.submit(_bad_task, label="b", session="s1")
        assert queue.wait(b.id, 60).status == jobs.FAILED and "boom" in b.message
        end = time.time() + 30
        while queue.get(a.id).progress < 0.5 and time.time() < end:
            time.sleep(0.02)
        assert queue.get(a.id).progress == 0.5 and queue.get(a.id).status == jobs.RUNNING
        assert a.worker is not None and a.worker != os.getpid()  # it runs in another process
        open(gate, "w").close()
        assert queue.wait(a.id, 30).status == jobs.DONE and a.result == "ok"
        assert queue.get(a.id, session="other") is None and queue.of_session("other") == []
    finally:
        queue.shutdown()


def test_a_dying_worker_fails_its_job_and_a_fresh_pool_runs_the_rest():
    queue = jobs.JobQueue(workers=1)
    try:
        first = queue.submit(_double_task, 4, label="first", session="s1")
        assert queue.wait(first.id, 60).result == 8
        dead = queue.submit(_die_task, label="dies", session="s1")
        after = queue.submit(_double_task, 21, label="after", session="s2")  # queued behind it
        assert queue.wait(dead.id, 60).status == jobs.FAILED
        assert "worker process stopped" in dead.message and "fresh worker" in dead.message
        assert queue.wait(after.id, 60).status == jobs.DONE and after.result == 42
        assert queue.restarts == 1
        assert first.status == jobs.DONE and first.result == 8  # results of earlier jobs stay
        again = queue.submit(_double_task, 1, label="again", session="s1")
        assert queue.wait(again.id, 60).result == 2
    finally:
        queue.shutdown()


def test_a_run_comes_back_as_data_and_is_rebuilt(car):
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    original = _fake_simulate(car, None, duration=2.0)
    data = pickle.loads(pickle.dumps(jobs.payload(original)))
    assert isinstance(data["data"], np.ndarray) and data["units"]["yaw_rate"] == "rad/s"
    back = jobs.result_from_payload(data, car, None)
    assert isinstance(back, Result) and back.channels == tuple(CHANNELS) and back.vehicle is car
    assert np.array_equal(back.data, original.data) and back.metrics == {"peak": 0.1}
    assert back.notes == ["fake"] and back.stop_reason == "end"

    queue = jobs.JobQueue(workers=1)  # the whole way: the run job in a worker process, rebuilt here
    try:
        store = common.vehicle_store(car)
        spec = {"mode": "catalogue", "name": "sine_steer_80", "values": {}}
        job = queue.submit(jobs.run_task, _fake_simulate, store, spec, {"duration": 2.0}, label="r", session="s",
                           finish=lambda d: jobs.result_from_payload(d, car, input_signals.build(spec)))
        assert queue.wait(job.id, 60).status == jobs.DONE, job.message
        assert isinstance(job.result, Result) and job.result.maneuver.name.startswith("sine_steer")
        assert job.message == "fake" and job.result.df["yaw_rate"].max() > 0
    finally:
        queue.shutdown()


def test_theory_parts_render_without_errors(car):
    for part in (theory.performance(car, 1.0), theory.braking(car, 1.0), theory.lateral(car, 1.0, 100.0, 0.0),
                 theory.ride(car, 80.0, "C")):
        text = str(part.to_plotly_json())
        assert "note-error" not in text and "note-warning" not in text


def test_output_figures_from_a_result(car):
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    t = np.linspace(0, 2, 201)
    data = np.zeros((len(t), len(CHANNELS)))
    col = {c.name: i for i, c in enumerate(CHANNELS)}
    data[:, col["time"]] = t
    data[:, col["yaw_rate"]] = 0.1 * np.sin(t)
    data[:, [col[f"fz_{w}"] for w in outputs.WHEELS]] = 3000.0
    result = Result(data, vehicle=car, metrics={"peak_yaw_rate": 0.1})
    job = jobs.Job(id="run-1", label="test", session="s", status=jobs.DONE, result=result)
    fig = outputs.time_figure([(job, result)], ["yaw_rate"])
    assert fig.data[0].y.max() == pytest.approx(math.degrees(0.1), rel=1e-4)
    assert "deg/s" in fig.layout.yaxis.title.text
    table = outputs.metrics_table([(job, result)])
    assert any(r["quantity"] == "peak_yaw_rate" for r in table.data)
    assert any(r["quantity"] == "max yaw_rate" for r in table.data)
    assert len(outputs.ellipse_figure([(job, result)]).data) >= 4


def test_app_builds_and_serves_its_page():
    from vdlab.app import create_app

    client = create_app().server.test_client()
    assert client.get("/").status_code == 200
    assert client.get("/_dash-layout").status_code == 200
    assert client.get("/docs/../pyproject.toml").status_code == 404


# -- standard maneuvers -----------------------------------------------------------------------

def _standard(name):
    return next(e for e in input_signals.catalogue() if e.name == name)


def test_standard_form_from_the_declared_values():
    from dash import html

    from vdlab.maneuvers import STATUS_TAGS

    entry = _standard("double_lane_change")
    assert entry.kind == "standard"
    rows = input_signals.value_fields("double_lane_change")
    ids = _ids(html.Div(rows))
    keys = [i["key"] for i in ids if isinstance(i, dict) and i.get("type") == "man-value"]
    assert keys == [v.name for v in entry.values]
    text = str(html.Div(rows).to_plotly_json())
    assert "km/h" in text and input_signals.PENDING in text and "[R]" in text and STATUS_TAGS["R"] in text
    speed = next(r for r in rows if "standard-row" in (getattr(r, "className", "") or "")
                 and r.children[0].children == "speed")
    assert speed.children[1].value == "80" and speed.children[2].children == "km/h"
    side = next(r for r in rows if "standard-row" in (getattr(r, "className", "") or "")
                and r.children[0].children == "side")
    assert side.children[1].options == ["left", "right"] and side.children[1].value == "left"
    assert "max_speed_passed" in text  # the metrics the test reports are listed


def test_every_standard_form_builds_its_maneuver_from_the_defaults():
    for entry in input_signals.catalogue():
        if entry.kind != "standard":
            continue
        rows = input_signals.value_fields(entry.name)
        values = {}
        for r in rows:
            if "standard-row" in (getattr(r, "className", "") or ""):
                values[r.children[1].id["key"]] = r.children[1].value
        maneuver = input_signals.build_catalogue(entry.name, values)
        assert maneuver.values == entry.parse({}), entry.name  # the form's defaults are the declared ones


def test_standard_values_in_display_units_and_errors_at_their_field():
    m = input_signals.build_catalogue("double_lane_change", {"speed": "60", "search": "false", "side": "right"})
    assert m.values["speed"] == pytest.approx(60 / 3.6) and m.values["side"] == "right"
    assert input_signals.build_catalogue("double_lane_change", {"speed": "17 m/s"}).values["speed"] == 17
    with pytest.raises(InputError) as info:
        input_signals.build_catalogue("double_lane_change", {"speed": "fast", "max_failures": "2.5"})
    assert {p.path for p in info.value.problems} == {"speed", "max_failures"}


def test_execution_of_a_standard_maneuver_takes_only_step_and_rate(car):
    from vdlab.app import execution

    m = input_signals.build_catalogue("double_lane_change", {})
    execution.check(car, m, {"dt": 1e-3, "output_rate": 100.0})
    with pytest.raises(InputError) as info:
        execution.check(car, m, {"duration": 3.0})
    assert info.value.problems[0].path == "duration" and "standard maneuver" in info.value.problems[0].message
    with pytest.raises(InputError):
        execution.check(car, m, {"dt": 0.5})
    assert execution.maneuver_note(m) is not None
    assert execution.maneuver_note(input_signals.build_catalogue("sine_steer_80", {})) is None


def _lane_change_result(car, passed=1.0):
    from vdlab.maneuvers.iso3888 import iso3888_1
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    maneuver = input_signals.build_catalogue("double_lane_change", {"speed": "60"})
    t = np.linspace(0, 10, 201)
    data = np.zeros((len(t), len(CHANNELS)))
    col = {c.name: i for i, c in enumerate(CHANNELS)}
    data[:, col["time"]] = t
    data[:, col["x"]] = 16.7 * t
    data[:, col["y"]] = np.interp(data[:, col["x"]], [60, 90, 120], [0, 3.5, 0])
    metrics = {"passed": passed, "max_speed_passed": 60 / 3.6 if passed else math.nan, "peak_yaw_rate": 0.25,
               "peak_steering": math.radians(30), "trials": [{"speed": 60 / 3.6, "passed": passed}]}
    return Result(data, vehicle=car, maneuver=maneuver, metrics=metrics), iso3888_1(car.data.general.width)


def test_lane_change_outputs_show_metrics_and_cones(car):
    from vdlab.maneuvers.standard import lane_change

    result, track = _lane_change_result(car)
    job = jobs.Job(id="run-1", label="dlc", session="s", status=jobs.DONE, result=result)
    rows = {r["quantity"]: r for r in outputs.metrics_table([(job, result)]).data}
    assert rows["passed"]["run-1 dlc"] == "passed"
    assert rows["max_speed_passed"]["unit"] == "km/h" and rows["max_speed_passed"]["run-1 dlc"] == "60"
    assert rows["peak_yaw_rate"]["unit"] == "deg/s" and rows["peak_steering"]["run-1 dlc"] == "30"
    assert rows["trials"]["run-1 dlc"] == "1" and "max yaw_rate" in rows
    order = list(rows)
    assert order.index("passed") < order.index("stop reason")  # the test's metrics come first
    failed, _ = _lane_change_result(car, passed=0.0)
    job2 = jobs.Job(id="run-2", label="fail", session="s", status=jobs.DONE, result=failed)
    rows = {r["quantity"]: r for r in outputs.metrics_table([(job2, failed)]).data}
    assert rows["passed"]["run-2 fail"] == "failed" and rows["max_speed_passed"]["run-2 fail"].startswith("—")

    fig = outputs.trajectory_figure([(job, result), (job2, failed)])
    cones = [d for d in fig.data if d.name == "cones"]
    assert len(cones) == 1  # one track drawn for two runs on it
    assert np.min(cones[0].x) == pytest.approx(np.min(track.cones_x) + lane_change.LEAD_IN)
    preview = input_signals.preview_figure(result.maneuver, car)
    assert any(d.name == "cones" for d in preview.data)
    other = input_signals.preview_figure(input_signals.build_catalogue("step_steer_response", {}), car)
    assert other.layout.annotations and "ISO" in other.layout.annotations[0].text


def test_execution_form_takes_the_integration_method():
    from vdlab.app import execution

    args, problems = execution.execution_from_form({"dt": "0.5 ms", "method": "rk4"})
    assert not problems and args["method"] == "rk4" and args["dt"] == "0.5 ms"  # unit strings go to simulate()
    assert "method" in execution.STANDARD_KEYS  # a standard test takes it too
    car = vdlab.load_vehicle("compact_hatchback")
    with pytest.raises(InputError) as info:
        execution.check(car, vdlab.maneuvers.get("sine_steer_80"), {"method": "rk5"})
    assert [p.path for p in info.value.problems] == ["method"]
