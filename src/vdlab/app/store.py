"""Where the app keeps each student's work between page loads and server restarts: one SQLite file.

A session (:mod:`vdlab.app.sessions`) is found by the secret of its cookie;
the store keys it by the SHA-256 of that secret (:func:`session_key`), so the
file itself holds no cookie a reader could replay. For each session it keeps
what the server checked, as plain data, never a path from the client:

* ``sessions``: the vehicle as TOML text with its origin label, the maneuver
  spec (the form's text per field), the last time it was seen;
* ``runs``: each run, from when it is queued (a run still waiting or running
  when the server stops reads back as failed, with that reason): its job fields (id, label, status, reason,
  times), what produced it (the vehicle and maneuver spec of the run, the
  execution data) and, for a run that finished, its channel array (``.npy``
  bytes, zlib-compressed, never pickled) with units, metrics and notes;
* ``counters``: the last job number of each kind, so that ids stay unique
  across restarts.

Bounds: each session keeps the runs the job queue keeps for it (the queue
tells the store which it forgot, :meth:`SessionStore.forget_runs`); the whole
store holds at most ``max_bytes`` of run data (the runs of the sessions
unseen longest go first, oldest first) and at most ``max_sessions`` sessions;
a session unseen for ``keep_days`` days is deleted. Every value read back goes
through the same checks as a fresh upload (:mod:`vdlab.app.session_file`).

The folder is ``vdlab app --store DIR``, else ``$VDLAB_STORE``, else
``$XDG_DATA_HOME/vdlab/app`` (``~/.local/share/vdlab/app``).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import sqlite3
import threading
import time
import zlib
from pathlib import Path
from typing import Any

from vdlab.app import limits

FILE_NAME = "sessions.sqlite3"
SCHEMA = 1
_TABLES = """
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS sessions (key TEXT PRIMARY KEY, seen REAL NOT NULL, state TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (job TEXT PRIMARY KEY, session TEXT NOT NULL, finished REAL NOT NULL,
                                 meta TEXT NOT NULL, data BLOB, bytes INTEGER NOT NULL);
CREATE INDEX IF NOT EXISTS runs_by_session ON runs (session, finished);
CREATE TABLE IF NOT EXISTS counters (kind TEXT PRIMARY KEY, last INTEGER NOT NULL);
"""


def default_folder() -> Path:
    """``$VDLAB_STORE``, else the user's data folder: ``$XDG_DATA_HOME/vdlab/app`` (``~/.local/share/...``)."""
    if os.environ.get("VDLAB_STORE"):
        return Path(os.environ["VDLAB_STORE"])
    base = os.environ.get("XDG_DATA_HOME") or os.path.expanduser("~/.local/share")
    return Path(base) / "vdlab" / "app"


def session_key(secret: Any) -> str | None:
    """The store's key of the session whose cookie holds ``secret`` (hex SHA-256), or None for no secret."""
    if not isinstance(secret, str) or not 16 <= len(secret) <= 64:
        return None
    return hashlib.sha256(secret.encode()).hexdigest()


def array_bytes(array) -> bytes:
    """A channel array as compressed ``.npy`` bytes (no pickle)."""
    import numpy as np

    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(array, dtype=np.float64), allow_pickle=False)
    return zlib.compress(buffer.getvalue(), 6)


def array_from_bytes(blob: bytes, max_bytes: int = limits.RESULT_BYTES_PER_SESSION):
    """The array of :func:`array_bytes`; refuses more than ``max_bytes`` once inflated, and any pickle."""
    import numpy as np

    inflater = zlib.decompressobj()
    raw = inflater.decompress(blob, max_bytes + 1024)
    if inflater.unconsumed_tail or len(raw) > max_bytes + 1024:
        raise ValueError(f"a channel array of more than {max_bytes} bytes")
    return np.load(io.BytesIO(raw), allow_pickle=False)


class SessionStore:
    """The sessions and runs of one app, in ``folder/sessions.sqlite3`` (created if missing)."""

    def __init__(self, folder: str | os.PathLike | None = None, max_bytes: int = limits.STORE_MAX_BYTES,
                 max_sessions: int = limits.STORE_MAX_SESSIONS, keep_days: float = limits.STORE_KEEP_DAYS):
        self.folder = Path(folder) if folder is not None else default_folder()
        self.max_bytes, self.max_sessions, self.keep_s = int(max_bytes), int(max_sessions), float(keep_days) * 86400
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OSError(f"the session store folder {self.folder} cannot be made: {exc.strerror}") from exc
        self.path = self.folder / FILE_NAME
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.path, check_same_thread=False, timeout=30.0, isolation_level=None)
        with self._lock:
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(_TABLES)
            found = self._db.execute("SELECT value FROM meta WHERE name = 'schema'").fetchone()
            if found is None:
                self._db.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA),))
            elif found[0] != str(SCHEMA):
                raise OSError(f"the session store {self.path} has schema {found[0]}, this vdlab reads {SCHEMA}: "
                              "give another folder with --store")
        self.expire()

    # -- sessions ---------------------------------------------------------------------
    def save_state(self, key: str, state: dict) -> None:
        """Write a session's vehicle, origin and maneuver spec (plain data)."""
        text = json.dumps(state, separators=(",", ":"))
        with self._lock:
            self._db.execute("INSERT INTO sessions VALUES (?, ?, ?) ON CONFLICT(key) DO UPDATE SET "
                             "seen = excluded.seen, state = excluded.state", (key, time.time(), text))
            count = self._db.execute("SELECT COUNT(*) FROM sessions").fetchone()[0]
            if count > self.max_sessions:  # the sessions unseen longest go, with their runs
                old = [r[0] for r in self._db.execute("SELECT key FROM sessions WHERE key != ? ORDER BY seen "
                                                      "LIMIT ?", (key, count - self.max_sessions))]
                self._delete_sessions(old)

    def state(self, key: str | None) -> dict | None:
        """The saved state of session ``key``, or None."""
        if not key:
            return None
        with self._lock:
            row = self._db.execute("SELECT state FROM sessions WHERE key = ?", (key,)).fetchone()
        if row is None:
            return None
        try:
            state = json.loads(row[0])
        except ValueError:
            return None
        return state if isinstance(state, dict) else None

    def touch(self, key: str) -> None:
        with self._lock:
            self._db.execute("UPDATE sessions SET seen = ? WHERE key = ?", (time.time(), key))

    def sessions(self) -> int:
        with self._lock:
            return self._db.execute("SELECT COUNT(*) FROM sessions").fetchone()[0]

    def delete_session(self, key: str) -> None:
        with self._lock:
            self._delete_sessions([key])

    def _delete_sessions(self, keys: list[str]) -> None:
        for key in keys:
            self._db.execute("DELETE FROM runs WHERE session = ?", (key,))
            self._db.execute("DELETE FROM sessions WHERE key = ?", (key,))

    def expire(self) -> int:
        """Delete the sessions unseen for longer than ``keep_days``; returns how many."""
        with self._lock:
            old = [r[0] for r in self._db.execute("SELECT key FROM sessions WHERE seen < ?",
                                                  (time.time() - self.keep_s,))]
            self._delete_sessions(old)
        return len(old)

    # -- runs -------------------------------------------------------------------------
    def add_run(self, key: str, meta: dict, array=None) -> None:
        """Keep one run of session ``key``: finished (``array``: its channels, None for a failed run), or just
        queued (its job fields, replaced when it finishes)."""
        blob = None if array is None else array_bytes(array)
        size = 0 if array is None else int(array.nbytes)
        with self._lock:
            self._db.execute("INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?, ?, ?)",
                             (meta["id"], key, float(time.time() if meta.get("finished") is None else meta["finished"]),
                              json.dumps(meta, separators=(",", ":"), default=plain_json), blob, size))
            self._db.execute("UPDATE sessions SET seen = ? WHERE key = ?", (time.time(), key))
            self._bound_bytes(keep=key)

    def _bound_bytes(self, keep: str) -> None:
        """Drop runs until the store is within ``max_bytes``: sessions unseen longest first, oldest runs first
        (the session ``keep``, just written, last)."""
        total = self._db.execute("SELECT COALESCE(SUM(bytes), 0) FROM runs").fetchone()[0]
        if total <= self.max_bytes:
            return
        rows = self._db.execute("SELECT runs.job, runs.bytes FROM runs JOIN sessions ON runs.session = sessions.key "
                                "ORDER BY runs.session = ?, sessions.seen, runs.finished", (keep,)).fetchall()
        for job, size in rows:
            if total <= self.max_bytes:
                break
            if size:
                self._db.execute("DELETE FROM runs WHERE job = ?", (job,))
                total -= size

    def forget_runs(self, job_ids) -> None:
        with self._lock:
            self._db.executemany("DELETE FROM runs WHERE job = ?", [(j,) for j in job_ids])

    def runs(self, key: str) -> list[tuple[dict, bytes | None]]:
        """The kept runs of session ``key``, oldest first: (meta, compressed array or None)."""
        with self._lock:
            rows = self._db.execute("SELECT meta, data FROM runs WHERE session = ? ORDER BY finished, rowid",
                                    (key,)).fetchall()
        out = []
        for meta, data in rows:
            try:
                out.append((json.loads(meta), data))
            except ValueError:
                continue
        return out

    def total_bytes(self) -> int:
        with self._lock:
            return self._db.execute("SELECT COALESCE(SUM(bytes), 0) FROM runs").fetchone()[0]

    # -- job numbers ------------------------------------------------------------------
    def last_numbers(self) -> dict[str, int]:
        """The last job number of each kind ever given (the job queue goes on from there)."""
        with self._lock:
            numbers = dict(self._db.execute("SELECT kind, last FROM counters").fetchall())
            for job, in self._db.execute("SELECT job FROM runs"):  # a store written before its counters
                kind, _, number = job.rpartition("-")
                if number.isdigit():
                    numbers[kind] = max(numbers.get(kind, 0), int(number))
        return numbers

    def note_number(self, kind: str, number: int) -> None:
        with self._lock:
            self._db.execute("INSERT INTO counters VALUES (?, ?) ON CONFLICT(kind) DO UPDATE SET "
                             "last = MAX(last, excluded.last)", (kind, int(number)))

    def close(self) -> None:
        with self._lock:
            self._db.close()


def plain_json(value):
    """JSON for the few NumPy values a run's metrics may hold."""
    tolist = getattr(value, "tolist", None)
    if tolist is not None:
        return tolist()
    return str(value)
