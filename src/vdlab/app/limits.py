"""What one request can make the app's server do: every bound declared once, with its reason.

The app reads values that any client can forge, so nothing a request carries
is parsed, simulated, queued or kept without a bound:

* **size before parsing**: :func:`check_request` caps every string, the number
  of values and the nesting of a callback request before Dash hands it to a
  callback; :func:`quantity_text` accepts a form value only when it is short and
  reads as *a number with an optional unit* (no ``**`` towers such as
  ``9**9**9``, which pint would evaluate with unbounded integers), so its parse
  time is bounded by construction;
* **work of a run**: :func:`run_size_problems` caps the recorded rows
  (duration x output rate) and the integration steps (duration / dt) of every
  simulation, before it is queued and again in the worker for each simulation
  a standard test makes;
* **queue and memory**: jobs waiting or running per tab and in all, finished
  results kept per tab (count and bytes), open tabs, and a wall-clock limit
  per job (:mod:`vdlab.app.jobs`, :mod:`vdlab.app.sessions`).

This module imports neither Dash nor the model, so the run worker reads it too.
"""

from __future__ import annotations

import math
import re
from typing import Any

from vdlab.errors import InputError, Problem

# -- values of a request ------------------------------------------------------------
MAX_UPLOAD_BYTES = 256 * 1024  # a vehicle file is a few kB; anything this large is not one
MAX_VALUE_CHARS = 2_000  # one string of a request (a form field, a list of table points)
MAX_UPLOAD_CHARS = 4 * MAX_UPLOAD_BYTES // 3 + 1_000  # the upload, base64 (4/3) plus its data-URL header
MAX_REQUEST_VALUES = 20_000  # strings, numbers and keys of one request (the vehicle form sends ~400)
MAX_REQUEST_DEPTH = 12  # nesting of lists and dicts (a curve table is 6 deep)
# saved results (channels.csv, or a run folder zipped): 10 s of the ~190 channels at 100 Hz are about 3 MB of CSV
MAX_RESULTS_UPLOAD_BYTES = 4 * 2**20
MAX_RESULTS_UPLOAD_CHARS = 4 * MAX_RESULTS_UPLOAD_BYTES // 3 + 1_000
# the body of one request (an upload arrives base64-encoded, in JSON, with the page's other values)
MAX_REQUEST_BYTES = max(8 * MAX_UPLOAD_BYTES, MAX_RESULTS_UPLOAD_CHARS + 64 * 1024)
LONG_VALUES = {("vehicle-upload", "contents"): MAX_UPLOAD_CHARS,  # the only values allowed past MAX_VALUE_CHARS
               ("tire-upload", "contents"): MAX_UPLOAD_CHARS, ("road-upload", "contents"): MAX_UPLOAD_CHARS,
               ("results-upload", "contents"): MAX_RESULTS_UPLOAD_CHARS}
# a free-text field of the vehicle form (a vehicle's sources and estimate notes, one per line: the library's longest
# has about 2 000 characters); a vehicle with a longer text is refused when it is loaded (:func:`text_field_problems`),
# so that every form the app shows fits the requests its page sends
MAX_TEXT_FIELD_CHARS = 20_000
LONG_FIELD_VALUES = {("param", "value"): MAX_TEXT_FIELD_CHARS}  # values of the dict ids of these types
MAX_MESSAGE_CHARS = 600  # one message shown in the page (the longest the app writes, a list of valid keys, is ~300)
MAX_QUANTITY_CHARS = 64  # "-1.23456789e+03 N*m/rad" is 23 characters
MAX_TABLE_ROWS = 500  # rows of a curve table, points of a table signal
MAX_PLOTTED_CHANNELS = 12  # time plots drawn at once

# -- work of one run -----------------------------------------------------------------
# 30 000 rows of the ~190 channels (float64) are 46 MB: five minutes of simulated time at 100 Hz.
MAX_OUTPUT_ROWS = 30_000
# A step of the full model takes ~10 us compiled: a million steps (1000 s at 1 ms) is about 10 s.
MAX_STEPS = 1_000_000

# -- the queue, the results and the tabs ----------------------------------------------
MAX_ACTIVE_PER_SESSION = 3  # jobs waiting or running of one tab
MAX_ACTIVE = 96  # jobs waiting or running in all: a lab of 30-40 students with two or three runs each (a waiting
# job is a few kB of plain data; the round robin of the queue keeps a long one from holding back the others)
KEEP_PER_SESSION = 10  # finished jobs kept per tab, for plotting and download (newest first)
RESULT_BYTES_PER_SESSION = 56 * 2**20  # their channel arrays: one run of MAX_OUTPUT_ROWS fits (a test checks it
# against the channel registry; with 212 channels one such run is 48.5 MiB)
MAX_SESSIONS = 64  # open tabs; with the bytes above, at most 3.5 GiB of kept results in all
SESSION_IDLE_S = 900.0  # a tab unseen for 15 minutes may be closed to make room for a new one (a reload leaves one)
JOB_TIME_LIMIT_S = 600.0  # wall-clock limit of one job (a first run may compile the loop for a minute or two)

# a number, then an optional unit: names (letters, µ, °, Ω, %), each with an optional small integer power,
# joined by *, / or spaces ("30 kN/m", "9.81 m/s^2", "5 1/s", "2.5 deg", "30 %", "1.2e3 N*m/rad")
_NUMBER = r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]{1,3})?"
_NAME = r"(?:[A-Za-z_µμ°Ω]+|%|‰)"
_FACTOR = rf"{_NAME}(?:\s*(?:\^|\*\*)\s*[-+]?[0-9]{{1,2}})?"
_UNIT = rf"(?:1\s*/\s*)?{_FACTOR}(?:\s*[*/·]\s*{_FACTOR}|\s+{_FACTOR})*"
QUANTITY = re.compile(rf"\s*{_NUMBER}(?:\s*{_UNIT})?\s*")


def quantity_text(path: str, value: Any) -> float | str:
    """A form value that is to be read as a quantity, checked before anything parses it.

    Returns a number as a float and a string (stripped) when it is at most
    :data:`MAX_QUANTITY_CHARS` long and reads as a number with an optional
    unit; the unit itself is checked later by :func:`vdlab.units.to_si`.
    Raises :class:`InputError` at ``path`` otherwise.
    """
    if isinstance(value, bool) or value is None or not isinstance(value, (int, float, str)):
        raise InputError([Problem(path, f"got {_shown(value)}, expected a number or a number with a unit "
                                  "(e.g. '30 kN/m')", _shown(value))])
    if isinstance(value, (int, float)):
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise InputError([Problem(path, f"got {_shown(value)}, expected a finite number", _shown(value))])
        return number
    text = value.strip()
    if len(text) > MAX_QUANTITY_CHARS:
        raise InputError([Problem(path, f"got {len(text)} characters, expected a number with an optional unit of "
                                  f"at most {MAX_QUANTITY_CHARS} characters", _shown(value))])
    if not QUANTITY.fullmatch(text):
        raise InputError([Problem(path, f"got {text!r}, expected a number with an optional unit, such as '30', "
                                  "'30 kN/m' or '9.81 m/s^2'", text)])
    return text


def text_value(path: str, value: Any, limit: int = MAX_VALUE_CHARS) -> str:
    """A free-text form value (a name, a list of numbers) as a string of at most ``limit`` characters."""
    text = "" if value is None else value if isinstance(value, str) else str(value)
    if len(text) > limit:
        raise InputError([Problem(path, f"got {len(text)} characters, expected at most {limit}", _shown(value))])
    return text


def _shown(value: Any, width: int = 40) -> str:
    """A value as a message may quote it: its repr, cut to ``width`` characters."""
    try:
        text = repr(value)
    except Exception:  # pragma: no cover - a repr that fails
        text = f"<{type(value).__name__}>"
    return text if len(text) <= width else f"{text[:width]}... ({len(text)} characters)"


def run_size_problems(duration: float, dt: float, output_rate: float) -> list[Problem]:
    """The problems with the size of one simulation (SI values): recorded rows and integration steps."""
    problems = []
    rows = duration * output_rate
    if not rows <= MAX_OUTPUT_ROWS:
        problems.append(Problem("duration", f"{duration:g} s at {output_rate:g} Hz would record {rows:.3g} rows; "
                                f"the app records at most {MAX_OUTPUT_ROWS} (shorten the run or lower the output "
                                "rate)", duration))
    steps = duration / dt
    if not steps <= MAX_STEPS:
        problems.append(Problem("dt", f"{duration:g} s at dt = {dt:g} s is {steps:.3g} steps; the app runs at most "
                                f"{MAX_STEPS} steps (shorten the run or lengthen the step)", dt))
    return problems


def check_run_size(execution) -> None:
    """Raise :class:`InputError` for a simulation too large for the app (``execution``: checked SI data)."""
    problems = run_size_problems(float(execution["duration"]), float(execution["dt"]),
                                 float(execution["output_rate"]))
    if problems:
        raise InputError(problems, source="execution data")


def check_request(body: Any) -> str | None:
    """Why a callback request is refused (too long a string, too many values, too deep), or None.

    Walks the whole decoded body without recursion; a string may be longer than
    :data:`MAX_VALUE_CHARS` only as the value of a property in :data:`LONG_VALUES`
    or of a dict id whose type is in :data:`LONG_FIELD_VALUES`. The reason names
    the property whose value is too long (``general.mass.value``).
    """
    count = 0
    stack: list[tuple[Any, int, int, str]] = [(body, 0, MAX_VALUE_CHARS, "")]
    while stack:
        item, depth, limit, where = stack.pop()
        count += 1
        if count > MAX_REQUEST_VALUES:
            return f"the request has more than {MAX_REQUEST_VALUES} values"
        if depth > MAX_REQUEST_DEPTH:
            return f"the request is nested more than {MAX_REQUEST_DEPTH} levels deep"
        if isinstance(item, str):
            if len(item) > limit:
                return (f"{where + ': ' if where else ''}a value of {len(item)} characters is longer than the app "
                        f"accepts ({limit})")
        elif isinstance(item, dict):
            cid, prop = item.get("id"), item.get("property")
            long, named = _long_limit(cid, prop), _property_name(cid, prop)
            for key, value in item.items():
                stack.append((key, depth + 1, MAX_VALUE_CHARS, where))
                stack.append((value, depth + 1, long if long and key == "value" else MAX_VALUE_CHARS,
                              named if named and key == "value" else where))
        elif isinstance(item, list):
            stack.extend((value, depth + 1, MAX_VALUE_CHARS, where) for value in item)
    return None


def _long_limit(cid: Any, prop: Any) -> int | None:
    """How long the value of property ``prop`` of component ``cid`` may be, when longer than the default."""
    if not isinstance(prop, str):
        return None
    if isinstance(cid, str):
        return LONG_VALUES.get((cid, prop))
    if isinstance(cid, dict) and isinstance(cid.get("type"), str):
        return LONG_FIELD_VALUES.get((cid["type"], prop))
    return None


def _property_name(cid: Any, prop: Any) -> str:
    """How a refusal names a property: ``vehicle-upload.contents``, a form field by its path or key."""
    if not isinstance(prop, str):
        return ""
    if isinstance(cid, dict):  # {"type": "param", "path": "general.mass"}: the path (the keys other than the type)
        parts = [str(v) for k, v in sorted(cid.items()) if k != "type" and isinstance(v, (str, int))]
        cid = ".".join(parts) or cid.get("type")
    return f"{cid[:80]}.{prop[:40]}" if isinstance(cid, str) else ""


def text_field_problems(flat: dict[str, Any]) -> list[Problem]:
    """The free-text values of a vehicle (``flat``: path -> value) too long for the app's form: a text, or lines
    of texts, of more than :data:`MAX_TEXT_FIELD_CHARS` characters."""
    problems = []
    for path, value in flat.items():
        if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
            size = sum(len(v) for v in value) + len(value) - 1  # one per line, as the form shows them
        elif isinstance(value, str):
            size = len(value)
        else:
            continue
        if size > MAX_TEXT_FIELD_CHARS:
            problems.append(Problem(path, f"got a text of {size} characters, expected at most {MAX_TEXT_FIELD_CHARS} "
                                    "(the app's form holds no longer one)", _shown(value)))
    return problems

# -- the workers, the session store and its files --------------------------------------
MAX_WORKERS = 16  # simulation worker processes (each holds the compiled model: ~0.4 GB)
STORE_MAX_BYTES = 2 * 2**30  # channel arrays kept on disk by all sessions (uncompressed size; the file is smaller)
STORE_MAX_SESSIONS = 5_000  # sessions kept on disk; the one unseen longest goes first (with its runs)
STORE_KEEP_DAYS = 60.0  # a session unseen this long is deleted (a term and a half of a weekly lab)
MAX_SESSION_FILE_BYTES = 48 * 2**20  # an exported session: its runs' arrays (at most 32 MB) compress well
MAX_SESSION_JSON_BYTES = 4 * 2**20  # its session.json: vehicles as TOML, maneuver specs, metrics


def default_workers() -> int:
    """One simulation worker per core this process may use (at most :data:`MAX_WORKERS`)."""
    import os

    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_WORKERS))
