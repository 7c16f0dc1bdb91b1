"""Screen: saved results loaded back — a ``channels.csv`` or a zipped run folder — to plot beside new runs.

``vdlab run`` writes a folder with ``channels.csv`` (one header row of
``name [unit]`` cells, then one row per output time:
:mod:`vdlab.io.channel_files`; the two-row files of earlier versions, names
then units, load too) and
``summary.json`` (:meth:`~vdlab.sim.result.Result.summary`); the Outputs
screen downloads the same CSV. A browser uploads files, not folders, so a
folder comes as a ``.zip`` (``channels.csv`` and, when there, ``summary.json``,
at any depth). Everything is read in memory and checked before it becomes a
:class:`~vdlab.sim.result.Result`: the sizes (upload, each member, rows and
columns within the app's limits), the names (unique, ``time`` first), the
units (a channel of the registry must carry the registry's unit), the numbers
(finite time, strictly increasing) and the summary's fields. The run then
joins this tab's finished runs (:meth:`vdlab.app.jobs.JobQueue.add_result`),
which the Outputs screen lists, plots and overlays.
"""

from __future__ import annotations

import io
import json
import math
import re
import zipfile

import numpy as np
from dash import Input, Output, State, html, no_update
from dash import dcc

from vdlab.app import common, jobs, limits, uploads
from vdlab.errors import InputError, Problem
from vdlab.io.channel_files import split_header

TITLE = "Saved results"
MAX_COLUMNS = 400  # the registry has ~170 channels; a file with many more is not a vdlab result
MAX_MEMBERS = 200  # files in an uploaded zip (a run folder holds a handful)
MAX_UNZIPPED_BYTES = 4 * limits.MAX_RESULTS_UPLOAD_BYTES  # one member, unpacked (a zip bomb stops here)
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")
SUMMARY_TEXT_KEYS = ("vehicle", "maneuver", "stop_reason")


def _problem(field: str, message: str, value=None) -> InputError:
    return InputError([Problem(field, message, value)], source="saved results")


def unzip(raw: bytes, name: str) -> tuple[bytes, bytes | None]:
    """``(channels.csv, summary.json or None)`` of a zipped run folder, each member read within its bound."""
    try:
        archive = zipfile.ZipFile(io.BytesIO(raw))
        members = archive.infolist()
    except (zipfile.BadZipFile, ValueError, OSError) as exc:
        raise _problem("upload", f"{name} is not a readable zip file ({exc})", name) from None
    if len(members) > MAX_MEMBERS:
        raise _problem("upload", f"{name} holds {len(members)} files, at most {MAX_MEMBERS} (a run folder holds a "
                       "few)", len(members))

    def member(base: str) -> bytes | None:
        found = [m for m in members if not m.is_dir() and m.filename.replace("\\", "/").rsplit("/", 1)[-1] == base]
        if not found:
            return None
        if len(found) > 1:
            raise _problem("upload", f"{name} holds {len(found)} files named {base}: zip one run folder", base)
        info = found[0]
        if info.file_size > MAX_UNZIPPED_BYTES:
            raise _problem("upload", f"{base} in {name} unpacks to {info.file_size} bytes, at most "
                           f"{MAX_UNZIPPED_BYTES}", info.file_size)
        try:
            with archive.open(info) as f:
                data = f.read(MAX_UNZIPPED_BYTES + 1)
        except (zipfile.BadZipFile, RuntimeError, NotImplementedError, OSError) as exc:
            raise _problem("upload", f"{base} in {name} could not be unpacked ({exc})", base) from None
        if len(data) > MAX_UNZIPPED_BYTES:
            raise _problem("upload", f"{base} in {name} unpacks to more than {MAX_UNZIPPED_BYTES} bytes", base)
        return data

    channels = member("channels.csv")
    if channels is None:
        raise _problem("upload", f"{name} holds no channels.csv (zip the folder that 'vdlab run' wrote)", name)
    return channels, member("summary.json")


def _number(text: str, row: int, column: str) -> float:
    if text == "":
        return math.nan  # pandas and Result.to_csv write NaN as an empty field
    try:
        return float(text)
    except ValueError:
        raise _problem(f"channels.csv line {row}", f"column {column}: got {text[:40]!r}, expected a number",
                       text[:40]) from None


def channels_from_csv(text: str):
    """The channels of a ``Result.to_csv`` file: (channel records, data array [rows, columns])."""
    from vdlab.app.tasks import _Channel
    from vdlab.sim.channels import CHANNELS

    lines = text.splitlines()
    names, units, header_rows = split_header([line.split(",") for line in lines[:2]])
    if len(lines) <= header_rows:
        raise _problem("channels.csv", "expected a header row of names with units (time [s], ...) and at least "
                       f"one row of values (got {len(lines)} lines)")
    if len(names) > MAX_COLUMNS:
        raise _problem("channels.csv line 1", f"{len(names)} columns, at most {MAX_COLUMNS}", len(names))
    bad = [n for n in names if not _NAME.match(n)]
    if bad:
        raise _problem("channels.csv line 1", f"{bad[0][:40]!r} is not a channel name (letters, digits and _, "
                       "at most 64)", bad[0][:40])
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise _problem("channels.csv line 1", f"the channel {twice} appears twice", twice)
    if names[0] != "time":
        raise _problem("channels.csv line 1", f"the first column is {names[0]!r}, expected time", names[0])
    if header_rows == 2 and len(lines[1].split(",")) != len(names):
        raise _problem("channels.csv line 2", f"{len(lines[1].split(','))} units for {len(names)} channels (the "
                       "second row of the two-row format holds each channel's SI unit)", len(lines[1].split(",")))
    unit_line = f"line {header_rows}"
    rows = [line for line in lines[header_rows:] if line.strip()]
    if len(rows) > limits.MAX_OUTPUT_ROWS:
        raise _problem("channels.csv", f"{len(rows)} rows of values, at most {limits.MAX_OUTPUT_ROWS} (the app's "
                       "limit of one run)", len(rows))
    known = {c.name: c for c in CHANNELS}
    records = []
    for name, unit in zip(names, units):
        declared = known.get(name)
        if declared is not None and unit != declared.unit:
            raise _problem(f"channels.csv {unit_line}", f"channel {name}: got the unit {unit[:20]!r}, the registry "
                           f"declares {declared.unit!r} (values are SI)", unit[:20])
        if declared is None and len(unit) > 20:
            raise _problem(f"channels.csv {unit_line}", f"channel {name}: got a unit of {len(unit)} characters",
                           unit[:20])
        records.append(declared or _Channel(name, unit, "loaded", "a channel of the loaded file"))
    data = np.empty((len(rows), len(names)))
    for i, line in enumerate(rows):
        cells = line.split(",")
        if len(cells) != len(names):
            raise _problem(f"channels.csv line {i + header_rows + 1}",
                           f"{len(cells)} values for {len(names)} channels", len(cells))
        try:  # the fast path; a bad cell is found and named by the slow one
            data[i] = np.array([c.strip() or "nan" for c in cells], dtype=float)
        except ValueError:
            data[i] = [_number(c.strip(), i + header_rows + 1, n) for c, n in zip(cells, names)]
    t = data[:, 0]
    if not np.all(np.isfinite(t)):
        k = int(np.argmin(np.isfinite(t)))
        raise _problem(f"channels.csv line {k + header_rows + 1}", "the time is missing or not finite", None)
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmin(np.diff(t) > 0)) + 1
        raise _problem(f"channels.csv line {k + header_rows + 1}", f"time {t[k]:g} s does not increase (the row "
                       f"before has {t[k - 1]:g} s)", float(t[k]))
    return records, data


def summary_from_json(raw: bytes | None) -> dict:
    """The fields of a ``summary.json`` the app shows: names, stop reason and time, plain metrics."""
    if raw is None:
        return {}
    text = uploads.text(raw, "summary.json", "summary.json", field="summary.json")
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise _problem("summary.json", f"not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise _problem("summary.json", "expected a JSON object (the summary 'vdlab run' writes)")
    out: dict = {}
    for key in SUMMARY_TEXT_KEYS:
        value = data.get(key)
        if value is not None:
            if not isinstance(value, str):
                raise _problem(f"summary.json {key}", f"got {limits._shown(value)}, expected text", None)
            out[key] = value[:200]
    stop = data.get("stop_time")
    if stop is not None and (isinstance(stop, bool) or not isinstance(stop, (int, float))):
        raise _problem("summary.json stop_time", f"got {limits._shown(stop)}, expected a time in s", None)
    out["stop_time"] = stop
    metrics = data.get("metrics") or {}
    if not isinstance(metrics, dict):
        raise _problem("summary.json metrics", "expected an object of metric values")
    out["metrics"] = {str(k)[:64]: v for k, v in list(metrics.items())[:200]
                      if isinstance(v, (int, float, str, bool)) or v is None}
    return out


def load(contents, filename):
    """``(label, Result)`` of an uploaded ``channels.csv`` or zipped run folder."""
    from vdlab.sim.result import Result

    name, raw = uploads.decoded(contents, filename, "saved result (channels.csv, or a run folder zipped)",
                                (".csv", ".zip"), max_bytes=limits.MAX_RESULTS_UPLOAD_BYTES)
    csv_raw, summary_raw = unzip(raw, name) if name.lower().endswith(".zip") else (raw, None)
    records, data = channels_from_csv(uploads.text(csv_raw, "channels.csv", name, field="channels.csv"))
    summary = summary_from_json(summary_raw)
    stop_time = summary.get("stop_time")
    result = Result(data, channels=records, stop_reason=summary.get("stop_reason", "loaded from a file"),
                    stop_time=float(stop_time) if stop_time is not None else None,
                    metrics=summary.get("metrics", {}), notes=[f"loaded from {name}"])
    about = " / ".join(summary[k] for k in ("vehicle", "maneuver") if summary.get(k))
    label = f"{name}" + (f" ({about})" if about else "")
    return label, result


def loaded_table(queue, session) -> html.Div | html.Table:
    mine = [j for j in queue.of_session(session.id, "run") if j.id.startswith("loaded-")]
    if not mine:
        return html.Div("no results loaded in this tab yet", className="muted")
    rows = [html.Tr([html.Td(j.id), html.Td(j.label), html.Td(f"{len(j.result.df)}"),
                     html.Td(f"{len(j.result.names)}"), html.Td(common.fmt(j.result.stop_time, 5)),
                     html.Td(j.result.stop_reason)]) for j in mine]
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in ("run", "file", "rows", "channels", "stop time [s]",
                                                                 "stop reason")])), html.Tbody(rows)],
                      className="jobs", id="results-list")


def layout() -> html.Div:
    return html.Div([
        html.P(["Load the channels.csv of an earlier run (written by 'vdlab run' or downloaded on the Outputs "
                "screen), or a .zip of its run folder (channels.csv with summary.json), at most "
                f"{limits.MAX_RESULTS_UPLOAD_BYTES // 2**20} MB (a channels.csv of about 15 s at 100 Hz; zipped, "
                "several times longer). It joins this tab's runs on the Outputs screen."]),
        html.Div([
            dcc.Upload(id="results-upload", children=html.Button("Load results (channels.csv or .zip)...",
                                                                 type="button"),
                       accept=".csv,.zip", max_size=limits.MAX_RESULTS_UPLOAD_BYTES),
            common.docs_link("cli.md", "vdlab run in the manual"),
        ], className="toolbar"),
        html.Div(id="results-message"),
        html.H4("Loaded in this tab"),
        html.Div(id="results-table"),
    ])


def register(app, queue: jobs.JobQueue, sessions) -> None:
    @app.callback(
        Output("results-message", "children"),
        Output("results-table", "children"),
        Output("jobs-poll", "disabled", allow_duplicate=True),
        Input("results-upload", "contents"),
        State("results-upload", "filename"),
        State("session-id", "data"),
        prevent_initial_call="initial_duplicate",
    )
    def upload(contents, filename, session_id):
        session = sessions.require(session_id)
        if not contents:
            return no_update, loaded_table(queue, session), no_update
        try:
            label, result = load(contents, filename)
        except InputError as exc:
            return (html.Div([html.B("not loaded: "), common.error_list([str(p) for p in exc.problems])],
                             className="error-box", id="results-error"), no_update, no_update)
        job = queue.add_result(result, label, session.id, message=f"loaded, {len(result.df)} rows")
        # the poll (Execution screen) refreshes the page's list of finished runs: the Outputs screen shows it
        return (common.note(f"loaded {job.id}: {label}, {len(result.df)} rows of {len(result.names)} channels, "
                            f"0 to {result.stop_time:g} s; it is on the Outputs screen now", "ok",
                            id="results-loaded"), loaded_table(queue, session), False)
