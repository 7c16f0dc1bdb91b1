"""Screen: the car in 3-D, an animation of one or two finished runs in the browser.

The server sends each run once, resampled at :data:`FRAME_RATE` (:func:`run_frames`):
the body's pose (position, yaw, roll, pitch), the road under it (height, grade,
bank), per wheel the steer angle, the spin angle (the integral of the wheel
speed), the wheel-centre height and the tire forces; the vehicle's dimensions;
the road (:func:`road_surface`) and the cones of a lane-change test (the
trajectory plot's source, :func:`vdlab.app.specs.lane_change_track`). Every
value is SI (m, rad, N) in ISO 8855 earth axes (x forward, y left, z up), as
declared by the channel registry (:data:`vdlab.sim.channels.CHANNELS`), rounded
to what the eye can tell apart. The browser draws with three.js
(``assets/vendor/three``, served by the app: no network) in
``assets/vdlab_anim.mjs``; its render loop runs in the page
(``requestAnimationFrame``), never a server round trip per frame.

The time cursor is shared with the time plots: the store ``time-cursor``
(``{"t": s, "source": "plot" | "anim"}``) is written by hovering or clicking a
time plot (the Outputs screen's or this screen's) and by the animation while it
plays; the animation follows the plots, and both plots show the cursor as a
vertical line (an element over the plot, placed with the plot's own x axis).
"""

from __future__ import annotations

import math

import numpy as np
import pandas  # noqa: F401  (imported with the app: this screen's first two callbacks run at once, in two threads,
#                          and the one that found pandas half imported by the other would fail)
from dash import ClientsideFunction, Input, Output, State, dcc, html

from vdlab.app import common, jobs, limits, outputs, specs
from vdlab.params import Vehicle

TITLE = "3-D"
FRAME_RATE = 30.0  # Hz: frames sent per second of simulated time (the browser interpolates between them)
MAX_FRAMES = 3_000  # frames of one run (100 s at 30 Hz): a longer run is sent at a lower rate
MAX_RUNS = 2  # cars overlaid
ROAD_STEP = 1.0  # m between the stations of a road drawn along the driven path
MAX_ROAD_STATIONS = 1_500  # stations of one road sent to the page
ROAD_MARGIN = 30.0  # m of road drawn beyond the driven path, each way
PATH_ROAD_WIDTH = 10.0  # m: width of a road drawn along the path (no road map): a lane change's cones fit on it
FLAT = 1e-4  # m and 1: road height, grade and bank below this everywhere count as a flat level road
PLOT_ROW_HEIGHT = 120  # px per channel of this screen's time plot

BODY = ("x", "y", "z", "yaw", "roll", "pitch", "road_height", "road_grade", "road_bank")
PER_WHEEL = ("steer_angle", "unsprung_z", "fx", "fy", "fz")
SPIN = "spin_angle"  # per wheel: the integral of wheel_speed (not a channel of the model)
DECIMALS = {"m": 3, "rad": 4, "1": 4, "N": 0}  # by unit: 1 mm, 0.006°, a slope of 1e-4, 1 N
WHEELS = ("fl", "fr", "rl", "rr")


def _units() -> dict[str, str]:
    """The unit of every value a frame carries, from the channel registry (the spin angle in rad)."""
    from vdlab.sim.channels import CHANNELS

    declared = {c.name: c.unit for c in CHANNELS}
    names = list(BODY) + [f"{n}_{w}" for n in PER_WHEEL for w in WHEELS]
    units = {n: declared[n] for n in names}
    units.update({f"{SPIN}_{w}": "rad" for w in WHEELS})
    return units


def frame_rate(duration: float, rate: float = FRAME_RATE, max_frames: int = MAX_FRAMES) -> float:
    """The rate a run of ``duration`` s is sent at: ``rate``, lower where that would pass ``max_frames``."""
    if duration <= 0:
        return rate
    return min(rate, (max_frames - 1) / duration)


def _finite_rows(result, names) -> int:
    """Rows from the start where every channel of ``names`` is finite (a run that diverged keeps those)."""
    data = np.column_stack([result.df[n].to_numpy(dtype=float) for n in names])
    bad = ~np.isfinite(data).all(axis=1)
    return int(np.argmax(bad)) if bad.any() else len(data)


def _rounded(values: np.ndarray, unit: str) -> list:
    return np.round(values, DECIMALS[unit]).tolist()


def run_frames(result, rate: float = FRAME_RATE, max_frames: int = MAX_FRAMES) -> dict:
    """The frames of one run: ``{"start", "step", "count", "values": {name: list}, "units": {name: unit}}``.

    Times are ``start + k * step`` (s); channels are linearly interpolated at those
    times from the run's output rows; the spin angle of each wheel is the
    trapezoidal integral of its wheel speed from 0 at the start. Rows after the
    first non-finite value of any of these channels are left out.
    """
    units = _units()
    sources = [n for n in units if not n.startswith(SPIN)] + [f"wheel_speed_{w}" for w in WHEELS]
    missing = [n for n in sources if n not in result.df.columns]
    if missing:
        raise ValueError(f"the run has no channel {', '.join(missing)}: the 3-D view needs them")
    rows = _finite_rows(result, sources)
    t = result.df.index.to_numpy(dtype=float)[:rows]
    if rows < 1:
        raise ValueError("the run has no finite values to show")
    duration = float(t[-1] - t[0])
    step = 1.0 / frame_rate(duration, rate, max_frames)
    count = int(math.floor(duration / step + 1e-9)) + 1
    times = t[0] + step * np.arange(count)
    values = {}
    for name, unit in units.items():
        if name.startswith(SPIN):
            speed = result.df[f"wheel_speed_{name[-2:]}"].to_numpy(dtype=float)[:rows]
            angle = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
            column = angle
        else:
            column = result.df[name].to_numpy(dtype=float)[:rows]
        values[name] = _rounded(np.interp(times, t, column) if rows > 1 else column[:1], unit)
    return {"start": round(float(t[0]), 6), "step": step, "count": count, "values": values, "units": units}


def dimensions(vehicle) -> dict:
    """The vehicle's dimensions that set the drawing [m]: wheelbase, CG position and height, tracks, body
    size and the effective rolling radius of each axle's tires."""
    g = vehicle.data.general
    d = vehicle.derived
    return {"wheelbase": g.wheelbase, "cg_to_front_axle": g.cg_to_front_axle, "cg_to_rear_axle": g.cg_to_rear_axle,
            "cg_height": g.cg_height, "track_front": g.track_front, "track_rear": g.track_rear, "width": g.width,
            "length": g.length, "height": g.height, "tire_radius_front": float(d.effective_radius_front),
            "tire_radius_rear": float(d.effective_radius_rear)}


def _road_map(result):
    """The road map a run drove on, where its maneuver holds one (a closed-loop maneuver), else None."""
    from vdlab.road import RoadMap

    road = getattr(result.maneuver, "road", None)
    return road if isinstance(road, RoadMap) else None


def _thinned(index: np.ndarray, most: int) -> np.ndarray:
    return index if len(index) <= most else index[np.unique(np.linspace(0, len(index) - 1, most).round().astype(int))]


def road_surface(result, frames: dict) -> dict:
    """The road to draw under the run, in earth axes [m] and cross slope [1].

    * ``"map"``: the stretch of the maneuver's road map near the path (centreline x, y, z,
      heading, bank, lane width);
    * ``"path"``: no road map, but a road that is not flat and level: stations every
      :data:`ROAD_STEP` m along the CG's path, at the road height under the CG, across it
      the bank the run recorded (``road_bank``, across the vehicle's heading), heading along
      the path;
    * ``"flat"``: a level plane at height ``z`` covering the path and :data:`ROAD_MARGIN`.
    """
    v = frames["values"]
    x, y = np.asarray(v["x"]), np.asarray(v["y"])
    box = [float(x.min() - ROAD_MARGIN), float(x.max() + ROAD_MARGIN), float(y.min() - ROAD_MARGIN),
           float(y.max() + ROAD_MARGIN)]
    road = _road_map(result)
    if road is not None:
        sx, sy = road.column("x"), road.column("y")
        near = np.flatnonzero((sx >= box[0]) & (sx <= box[1]) & (sy >= box[2]) & (sy <= box[3]))
        if len(near) >= 2:
            keep = _thinned(np.arange(near[0], near[-1] + 1), MAX_ROAD_STATIONS)
            out = {"kind": "map", "name": road.name}
            for key, column in (("x", "x"), ("y", "y"), ("z", "z"), ("heading", "heading"), ("bank", "bank"),
                                ("width", "lane_width")):
                out[key] = _rounded(road.column(column)[keep], "rad" if key == "heading" else
                                    "1" if key == "bank" else "m")
            return out
    height, grade, bank = (np.asarray(v[n]) for n in ("road_height", "road_grade", "road_bank"))
    travelled = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    flat = max(float(np.ptp(height)), float(np.abs(grade).max()), float(np.abs(bank).max())) < FLAT
    if flat or travelled[-1] < 2 * ROAD_STEP:
        return {"kind": "flat", "z": round(float(height.mean()), 3), "x0": box[0], "x1": box[1], "y0": box[2],
                "y1": box[3]}
    s = np.arange(0.0, travelled[-1] + 1e-9, ROAD_STEP)
    s = s[_thinned(np.arange(len(s)), MAX_ROAD_STATIONS)]
    moving = np.concatenate([[True], np.diff(travelled) > 0])  # np.interp needs increasing distance
    at = {n: np.interp(s, travelled[moving], col[moving]) for n, col in
          (("x", x), ("y", y), ("z", height), ("bank", bank))}
    heading = np.unwrap(np.arctan2(np.gradient(at["y"]), np.gradient(at["x"])))
    return {"kind": "path", "x": _rounded(at["x"], "m"), "y": _rounded(at["y"], "m"), "z": _rounded(at["z"], "m"),
            "heading": _rounded(heading, "rad"), "bank": _rounded(at["bank"], "1"),
            "width": [PATH_ROAD_WIDTH] * len(s)}


def cones(result, frames: dict) -> dict | None:
    """The cones of a lane-change test in earth axes [m] (the trajectory plot's cones), or None."""
    found = specs.lane_change_track(result.maneuver, result.vehicle) if result.vehicle is not None else None
    if found is None:
        return None
    track, offset = found
    cx = np.asarray(track.cones_x, dtype=float) + offset
    v = frames["values"]
    order = np.argsort(v["x"])
    cz = np.interp(cx, np.asarray(v["x"])[order], np.asarray(v["road_height"])[order])
    return {"name": track.name, "x": _rounded(cx, "m"), "y": _rounded(np.asarray(track.cones_y, float), "m"),
            "z": _rounded(cz, "m")}


def run_data(job, result, rate: float = FRAME_RATE, max_frames: int = MAX_FRAMES) -> dict:
    """Everything the page needs to animate one run (plain JSON values, SI); a ValueError for a run without
    its vehicle model (a saved result read back holds the vehicle's name only, not the dimensions to draw)."""
    if not isinstance(result.vehicle, Vehicle):
        raise ValueError("a saved result holds its vehicle's name only, not the dimensions to draw it: "
                         "run it again on the Execution screen to animate it")
    frames = run_frames(result, rate, max_frames)
    return {"id": job.id, "label": f"{job.id} {job.label}", "frames": frames, "vehicle": dimensions(result.vehicle),
            "road": road_surface(result, frames), "cones": cones(result, frames),
            "stop_reason": str(result.stop_reason)}


# -- the screen ------------------------------------------------------------------------

def layout() -> html.Div:
    return html.Div([
        html.Div([
            html.Label("Runs shown", htmlFor="anim-runs"),
            dcc.Dropdown(id="anim-runs", multi=True, placeholder=f"up to {MAX_RUNS} finished runs of this tab",
                         style={"minWidth": "360px"}),
            html.Span("one or two runs of the Outputs screen; two are drawn as two cars", className="muted"),
        ], className="toolbar"),
        html.Div(id="anim-message"),
        html.Div(id="anim-controls", className="anim-controls"),
        html.Div(id="anim-view", className="anim-view"),
        html.Div(id="anim-legend", className="anim-legend"),
        dcc.Graph(id="anim-plot", config={"displaylogo": False}, className="anim-plot"),
        dcc.Store(id="anim-data"),
        dcc.Store(id="time-cursor"),
        dcc.Store(id="anim-ack"),
    ], className="anim-screen")


def _finished(queue, session_id: str) -> list:
    return [j for j in queue.of_session(session_id, "run") if j.status == jobs.DONE]


def pick(ids, finished_ids) -> tuple[list[str], str | None]:
    """The runs to draw of those picked (finished ones of this tab, each once, at most MAX_RUNS), and a note on
    what was left out."""
    picked = list(dict.fromkeys(i for i in (ids if isinstance(ids, list) else []) if isinstance(i, str)))
    known = [i for i in picked if i in finished_ids]
    note = None
    if len(picked) > len(known):
        note = f"not a finished run of this tab: {', '.join(i for i in picked if i not in finished_ids)}"
    if len(known) > MAX_RUNS:
        note = (f"{len(known)} runs picked; the 3-D view overlays at most {MAX_RUNS}: showing "
                f"{', '.join(known[:MAX_RUNS])}")
    return known[:MAX_RUNS], note


def plot_channels(names) -> list[str]:
    """The channels of the Outputs screen's picker that the registry declares, each once, as many as it plots."""
    known = {c.name for c in outputs.registry()}
    picked = dict.fromkeys(n for n in (names if isinstance(names, list) else []) if isinstance(n, str) and n in known)
    return list(picked)[:limits.MAX_PLOTTED_CHANNELS]


def register(app, queue: jobs.JobQueue, sessions) -> None:
    @app.callback(
        Output("anim-runs", "options"),
        Output("anim-runs", "value"),
        Input("runs-store", "data"),
        Input("output-runs", "value"),
        State("anim-runs", "value"),
        State("session-id", "data"),
    )
    def runs(_runs, outputs_picked, picked, session_id):
        from dash import ctx

        finished = _finished(queue, sessions.require(session_id).id)
        options = [{"label": f"{j.id} {j.label}", "value": j.id} for j in finished]
        ids = {j.id for j in finished}
        if "output-runs.value" in ctx.triggered_prop_ids or not picked:  # follow the Outputs screen's choice
            picked = outputs_picked
        return options, [i for i in (picked if isinstance(picked, list) else []) if i in ids][:MAX_RUNS]

    @app.callback(
        Output("anim-data", "data"),
        Output("anim-message", "children"),
        Input("anim-runs", "value"),
        State("session-id", "data"),
    )
    def data(ids, session_id):
        session = sessions.require(session_id)
        finished = {j.id: j for j in _finished(queue, session.id)}
        shown, note = pick(ids, set(finished))
        runs, problems = [], []
        for job_id in shown:
            job = finished[job_id]
            try:
                runs.append(run_data(job, job.result))
            except ValueError as exc:
                problems.append(f"{job.id}: {exc}")
        messages = [common.note(note, "warning")] if note else []
        messages += [common.note(p, "error") for p in problems]
        if not shown:
            messages.append(common.note("pick a finished run (run one on the Execution screen)", "info",
                                        id="anim-empty"))
        return runs, html.Div(messages)

    @app.callback(
        Output("anim-plot", "figure"),
        Input("anim-runs", "value"),
        Input("output-channels", "value"),
        State("session-id", "data"),
    )
    def plot(ids, channels, session_id):
        session = sessions.require(session_id)
        finished = {j.id: j for j in _finished(queue, session.id)}
        shown, _ = pick(ids, set(finished))
        channels = plot_channels(channels)
        fig = outputs.time_figure([(finished[i], finished[i].result) for i in shown], channels)
        rows = max(1, len(channels))
        fig.update_layout(height=max(220, PLOT_ROW_HEIGHT * rows + 60), hovermode="x", margin=dict(t=10))
        return fig

    app.clientside_callback(ClientsideFunction("vdlab_anim", "load"), Output("anim-ack", "data"),
                            Input("anim-data", "data"))
    app.clientside_callback(ClientsideFunction("vdlab_anim", "cursor_from_plot"), Output("time-cursor", "data"),
                            Input("output-time-plot", "hoverData"), Input("output-time-plot", "clickData"),
                            Input("anim-plot", "hoverData"), Input("anim-plot", "clickData"),
                            prevent_initial_call=True)
    app.clientside_callback(ClientsideFunction("vdlab_anim", "follow_cursor"), Output("anim-ack", "data",
                                                                                      allow_duplicate=True),
                            Input("time-cursor", "data"), prevent_initial_call=True)
