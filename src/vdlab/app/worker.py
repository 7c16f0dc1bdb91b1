"""The worker side of the app's job queue: what runs in each worker process (:mod:`vdlab.app.jobs`).

A worker writes ``(job id, what, value)`` messages into the progress queue of
its pool generation: ``stage`` (before its first job: whether it compiles the
run loop or loads it from the disk cache), ``start`` (its pid and start
time), ``progress`` (the fraction done), ``note`` (a line of text).
"""

from __future__ import annotations

import os
import threading
import time
import traceback
from typing import Callable

from vdlab.app.job import COMPILING, LOADING

PROGRESS_INTERVAL = 0.05  # s: a worker sends at most this many progress messages per second (1 / interval)


_messages = None  # the progress queue of this worker's pool generation
_ready = False  # whether this worker has finished a job (the run loop is compiled or loaded in it)


def _watch_parent(parent: int) -> None:  # pragma: no cover - runs in the worker
    # a worker outlives no server: when the server is killed, the worker exits within a second
    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(3)


def init(messages, parent: int) -> None:  # pragma: no cover - runs in the worker
    global _messages
    _messages = messages
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="vdlab-watch-parent").start()


def call(job_id: str, fn: Callable, args: tuple):
    """Run ``fn(report, *args)`` in the worker; the outcome is ``("ok", value)`` or ``("failed", reason)``."""
    from vdlab.errors import InputError

    messages = _messages
    last = [0.0]

    def send(what, value):
        if messages is not None:
            try:
                messages.put((job_id, what, value))
            except Exception:  # a progress message must never fail the run
                pass

    def report(fraction: float, note: str | None = None) -> None:
        now = time.monotonic()
        if note is not None:
            send("note", str(note))
        if now - last[0] >= PROGRESS_INTERVAL or fraction >= 1.0:
            last[0] = now
            send("progress", min(max(float(fraction), 0.0), 1.0))

    global _ready
    if not _ready:  # looked up before the job's clock starts (it imports the compiler)
        from vdlab.jit import run_loop_cached

        send("stage", LOADING if run_loop_cached() else COMPILING)
    send("start", (os.getpid(), time.time()))
    try:
        value = fn(report, *args)
        _ready = True
        return "ok", value
    except InputError as exc:
        return "failed", str(exc)
    except Exception as exc:  # a failed run must not take the worker or other runs with it
        traceback.print_exc()
        return "failed", f"{type(exc).__name__}: {exc}"
