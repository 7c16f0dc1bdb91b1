"""Start the test app server (``app_server.py``) in a subprocess on a free loopback port, and stop it."""

from __future__ import annotations

import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RUNNING: set = set()  # the servers started and not yet stopped (tests/app/conftest.py shows their logs on a failure)
_compiled = False


def compile_run_loop() -> None:
    """Compile the run loop in the test process once (``make test`` has done it already), so that a server's
    worker loads it from the kernel cache in seconds: cold, the compilation takes a minute or two, longer than a
    browser test waits for a run, and a server started cold would spend it inside the first test's wait."""
    global _compiled
    if not _compiled:
        from vdlab.maneuvers.warm_up import warm_up

        warm_up()
        _compiled = True


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(*args: str, poll: float = 0.2, within: float = 60.0, port: int | None = None
          ) -> tuple[subprocess.Popen, str]:
    """The server process and its URL (``http://127.0.0.1:port``) once it answers ``/`` with 200
    (``port``: a given one, e.g. to restart a server where its cookies point; default a free one). A server
    that runs the real simulator starts once the run loop is in the kernel cache (:func:`compile_run_loop`)."""
    if "--stand-in" not in args:
        compile_run_loop()
    port = port or free_port()
    # the server's output (werkzeug logs every request) goes to a file: a pipe that nobody reads while the server
    # runs fills at 64 kB, after a few hundred requests, and the server then blocks inside its next request
    log = tempfile.TemporaryFile(mode="w+", encoding="utf-8", prefix="vdlab-app-server-")
    proc = subprocess.Popen([sys.executable, str(Path(__file__).with_name("app_server.py")), str(port), *args],
                            cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, text=True)
    proc.log = log
    RUNNING.add(proc)
    url = f"http://127.0.0.1:{port}"
    deadline = time.time() + within
    while True:
        try:
            with urllib.request.urlopen(url + "/", timeout=2) as r:
                if r.status == 200:
                    return proc, url
        except OSError:
            pass
        if proc.poll() is not None or time.time() > deadline:
            proc.kill()
            proc.wait(timeout=10)
            RUNNING.discard(proc)
            out = output(proc)
            log.close()
            pytest.fail(f"the app server did not start: {out[-2000:]}")
        time.sleep(poll)


def output(proc: subprocess.Popen) -> str:
    """What the server has printed so far (its start line, the request log, a traceback)."""
    proc.log.flush()
    proc.log.seek(0)
    return proc.log.read()


def stop(proc: subprocess.Popen, within: float = 10.0) -> bool:
    """SIGTERM, then kill if it has not stopped ``within`` seconds; True when SIGTERM stopped it."""
    proc.terminate()
    try:
        proc.wait(timeout=within)
        return True
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)
        return False
    finally:
        RUNNING.discard(proc)
        proc.log.close()
