"""The 3-D screen's data, without a browser: what the server sends for one run (frames, their rate, units and
rounding, its size), the road and cones drawn under it, the vehicle's dimensions, which runs are shown, and
that the page gets the screen and the vendored three.js from the app itself."""

from __future__ import annotations

import json
import math
import re
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import animation, jobs
from vdlab.sim.channels import CHANNELS
from vdlab.sim.result import Result

COL = {c.name: i for i, c in enumerate(CHANNELS)}
UNITS = {c.name: c.unit for c in CHANNELS}


def fake_run(vehicle, duration=10.0, rate=100.0, maneuver=None, road_height=None):
    """A Result with known channels: 20 m/s along x, a 0.5-Hz roll of 0.05 rad, wheels at 60 rad/s."""
    t = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    data = np.zeros((len(t), len(CHANNELS)))
    data[:, COL["time"]] = t
    data[:, COL["x"]] = 20.0 * t
    data[:, COL["z"]] = 0.55
    data[:, COL["roll"]] = 0.05 * np.sin(math.pi * t)
    data[:, COL["yaw"]] = 0.01 * t
    if road_height is not None:
        data[:, COL["road_height"]] = road_height(20.0 * t)
        data[:, COL["road_grade"]] = np.gradient(data[:, COL["road_height"]], 20.0 * t)
        data[:, COL["z"]] += data[:, COL["road_height"]]
    for w in animation.WHEELS:
        data[:, COL[f"wheel_speed_{w}"]] = 60.0
        data[:, COL[f"fz_{w}"]] = 3000.0 + 500.0 * np.sin(t)
        data[:, COL[f"fy_{w}"]] = 1234.5678
        data[:, COL[f"unsprung_z_{w}"]] = 0.3
    return Result(data, vehicle=vehicle, maneuver=maneuver)


def job_of(result, job_id="run-1", label="test"):
    return jobs.Job(id=job_id, label=label, session="s", status=jobs.DONE, result=result)


def test_frames_at_30_hz_in_the_registry_units(car):
    frames = animation.run_frames(fake_run(car))
    assert frames["step"] == pytest.approx(1 / 30) and frames["count"] == 301 and frames["start"] == 0.0
    v, units = frames["values"], frames["units"]
    assert all(len(column) == 301 for column in v.values())
    for name, unit in units.items():  # every value in the unit the channel registry declares
        assert unit == ("rad" if name.startswith(animation.SPIN) else UNITS[name])
    assert {"x", "y", "z", "yaw", "roll", "pitch", "steer_angle_fl", "fx_rr", "fy_fl", "fz_rl",
            "spin_angle_fr", "unsprung_z_rr", "road_bank"} <= set(v)
    t = np.arange(301) / 30
    assert v["x"] == pytest.approx(20 * t, abs=5e-4)  # m, to the mm
    assert v["roll"] == pytest.approx(0.05 * np.sin(math.pi * t), abs=1e-3)  # rad: interpolated from 100 Hz
    assert v["spin_angle_fl"] == pytest.approx(60 * t, abs=1e-3)  # rad: the integral of the wheel speed
    assert v["fy_fl"][0] == 1235.0 and v["roll"][7] == round(v["roll"][7], 4)  # 1 N, 1e-4 rad


def test_a_long_run_is_sent_at_a_lower_rate_and_bounded(car):
    frames = animation.run_frames(fake_run(car, duration=280.0, rate=20.0))
    assert frames["count"] <= animation.MAX_FRAMES
    assert frames["step"] * (frames["count"] - 1) == pytest.approx(280.0, abs=frames["step"])
    assert animation.frame_rate(10.0) == animation.FRAME_RATE


def test_rows_after_a_non_finite_value_are_left_out(car):
    result = fake_run(car)
    result.data[500:, COL["roll"]] = np.nan  # the run diverged at 5 s
    frames = animation.run_frames(result)
    end = frames["start"] + frames["step"] * (frames["count"] - 1)
    assert 4.9 < end < 5.0 and all(np.isfinite(frames["values"]["roll"]))
    json.dumps(frames, allow_nan=False)


def test_a_run_without_the_channels_it_needs_is_refused(car):
    from vdlab.app.tasks import _Channel

    channels = tuple(c if c.name != "roll" else _Channel("roll_other", "rad") for c in CHANNELS)
    result = Result(fake_run(car).data, channels=channels, vehicle=car)
    with pytest.raises(ValueError, match="no channel roll"):
        animation.run_frames(result)


def test_a_saved_result_read_back_is_refused_with_a_reason_not_a_traceback(car, tmp_path):
    """A result loaded on the Saved results screen holds its channels, not the vehicle model the drawing needs:
    the 3-D screen says so (the screen's data callback shows a ValueError as the run's message)."""
    import base64

    from vdlab.app import results_screen

    fake_run(car, duration=2.0).to_csv(tmp_path / "channels.csv")
    raw = (tmp_path / "channels.csv").read_bytes()
    _, loaded = results_screen.load("data:text/csv;base64," + base64.b64encode(raw).decode(), "channels.csv")
    assert loaded.vehicle is None
    with pytest.raises(ValueError, match="run it again"):
        animation.run_data(job_of(loaded, "loaded-1"), loaded)
    named = Result(fake_run(car).data, vehicle="compact")  # a vehicle's name only, as a run folder's summary has
    with pytest.raises(ValueError, match="vehicle's name only"):
        animation.run_data(job_of(named), named)


def test_the_data_of_a_10_s_run_is_small_json(car):
    data = animation.run_data(job_of(fake_run(car)), fake_run(car))
    text = json.dumps(data, allow_nan=False)
    kb = len(text.encode()) / 1024
    print(f"\n3-D data of a 10-s run: {kb:.0f} kB of JSON ({data['frames']['count']} frames, "
          f"{len(data['frames']['values'])} values each)")
    assert kb < 200
    assert data["label"] == "run-1 test" and data["stop_reason"] == "end"


def test_dimensions_are_the_vehicles(car):
    dims = animation.dimensions(car)
    g = car.data.general
    assert (dims["wheelbase"], dims["track_front"], dims["track_rear"], dims["cg_height"]) == \
        (g.wheelbase, g.track_front, g.track_rear, g.cg_height)
    assert dims["cg_to_front_axle"] + dims["cg_to_rear_axle"] == pytest.approx(dims["wheelbase"], abs=1e-3)
    assert dims["tire_radius_front"] == pytest.approx(car.derived.effective_radius_front)
    assert 0.2 < dims["tire_radius_rear"] < 0.5


def test_a_flat_road_is_a_plane_under_the_path(car):
    result = fake_run(car)
    road = animation.road_surface(result, animation.run_frames(result))
    assert road["kind"] == "flat" and road["z"] == 0.0
    assert road["x0"] == -animation.ROAD_MARGIN and road["x1"] == 200.0 + animation.ROAD_MARGIN


def test_a_graded_road_follows_the_road_height_along_the_path(car):
    result = fake_run(car, road_height=lambda x: 0.08 * x)  # an 8 % climb along x
    road = animation.road_surface(result, animation.run_frames(result))
    assert road["kind"] == "path"
    x, z = np.asarray(road["x"]), np.asarray(road["z"])
    assert np.diff(x) == pytest.approx(animation.ROAD_STEP, abs=0.01)
    assert z == pytest.approx(0.08 * x, abs=2e-3) and np.abs(road["heading"]).max() < 0.05
    assert set(road["width"]) == {animation.PATH_ROAD_WIDTH}


def test_a_road_map_is_drawn_from_its_stations(car):
    from vdlab.road import Arc, RoadMap, Straight

    roadmap = RoadMap.from_primitives([Straight(150.0, grade=0.05), Arc(100.0, radius=80.0, bank=0.06),
                                       Straight(1000.0)], ds=0.5, name="test road")
    result = fake_run(car, maneuver=SimpleNamespace(road=roadmap))
    road = animation.road_surface(result, animation.run_frames(result))
    assert road["kind"] == "map" and road["name"] == "test road"
    assert len(road["x"]) <= animation.MAX_ROAD_STATIONS
    assert max(road["x"]) <= 200.0 + animation.ROAD_MARGIN + 1  # only the stretch near the path
    assert max(road["bank"]) == pytest.approx(0.06) and max(road["z"]) > 7.0  # 5 % over 150 m


def test_the_cones_of_a_lane_change_are_the_trajectory_plots(car):
    from vdlab.app import specs

    maneuver = vdlab.maneuvers.get("double_lane_change", speed="60 km/h")
    result = fake_run(car, maneuver=maneuver)
    cones = animation.cones(result, animation.run_frames(result))
    track, offset = specs.lane_change_track(maneuver, car)
    assert cones["x"] == pytest.approx(np.asarray(track.cones_x) + offset, abs=1e-3)
    assert cones["y"] == pytest.approx(track.cones_y, abs=1e-3) and set(cones["z"]) == {0.0}
    assert animation.cones(fake_run(car), animation.run_frames(fake_run(car))) is None


def test_at_most_two_finished_runs_of_the_tab_are_shown():
    assert animation.pick(["run-1"], {"run-1", "run-2"}) == (["run-1"], None)
    shown, note = animation.pick(["run-3", "run-1", "run-2", "run-1"], {"run-1", "run-2", "run-3"})
    assert shown == ["run-3", "run-1"] and "at most 2" in note
    shown, note = animation.pick(["run-9", 4, None], {"run-1"})
    assert shown == [] and "run-9" in note
    assert animation.pick("run-1", {"run-1"}) == ([], None)


def test_the_page_has_the_screen_and_three_js_from_the_app():
    from vdlab.app import create_app
    from vdlab.app.main import SCREENS

    assert ("anim", animation.TITLE) in SCREENS
    app = create_app()
    try:
        client = app.server.test_client()
        page = client.get("/").get_data(as_text=True)
        scripts = re.findall(r'<script[^>]*src="([^"]+)"', page)
        assert any("/assets/vdlab_anim.js" in s for s in scripts)
        assert not any("vendor" in s for s in scripts)  # loaded by vdlab_anim.js, as an ES module
        assert any("/assets/vdlab_anim.css" in s for s in re.findall(r'<link[^>]*href="([^"]+)"', page))
        for name in ("three.module.min.js", "three.core.min.js"):
            got = client.get(f"/assets/vendor/three/{name}")
            assert got.status_code == 200 and "javascript" in got.content_type
            assert b"Three.js Authors" in got.data[:400] and b"https://" not in got.data[:2000]
        layout = json.dumps(client.get("/_dash-layout").get_json())
        for cid in ("anim-runs", "anim-view", "anim-controls", "anim-plot", "anim-data", "time-cursor"):
            assert f'"{cid}"' in layout
    finally:
        app.vdlab_queue.shutdown()
