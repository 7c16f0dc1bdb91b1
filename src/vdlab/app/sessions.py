"""What each student's browser holds, kept by the server: the vehicle, the maneuver and (in the job queue) the runs.

A session belongs to a browser, not to a page load: the first page load makes
a random secret (:func:`secrets.token_urlsafe`, 128 bits) and sets it as an
HttpOnly, SameSite=Strict cookie (:func:`install_cookie`); a reload, a second
tab or a restarted server finds the same session by that cookie. The server
keys the session by the SHA-256 of the secret (:func:`vdlab.app.store.session_key`);
that key is what the page's ``session-id`` store holds, so a script in the
page never sees the cookie. Every callback takes the vehicle and the maneuver
from the server's session, never from the client, and in a request the
session named by the page must be the one of the request's cookie: a forged
request can name neither a file nor another browser's data. An unknown session
gets a message asking to reload the page.

With a :class:`~vdlab.app.store.SessionStore` each change is written to disk,
and a session not in memory is read back from it, through the same checks as
an upload (:mod:`vdlab.app.session_file`); without one (tests, scripts) sessions
live in memory only.

At most :data:`~vdlab.app.limits.MAX_SESSIONS` sessions are held in memory; a
new one sets aside the one unseen for longest when that one has been idle for
:data:`~vdlab.app.limits.SESSION_IDLE_S` (its work stays in the store), and is
refused otherwise, so that a flood of page loads never sets aside a session in use.
"""

from __future__ import annotations

import dataclasses
import secrets
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from vdlab.app import files, limits
from vdlab.app.store import session_key
from vdlab.errors import InputError, Problem

UNKNOWN = ("this page's session is not known to the server (its cookie is missing or belongs to another "
           "session, or the session was deleted after weeks unseen): reload the page")
COOKIE = "vdlab-session"
KEPT_FORMS = 8  # vehicles of a session kept as forms may show them: tabs open on older ones are rare
STORE_TOUCH_S = 600.0  # a session in use renews its last-seen time in the store at most this often


def cookie_name(port: int) -> str:
    """The session cookie of the server on ``port`` (cookies are shared by every port of a host)."""
    return f"{COOKIE}-{int(port)}"


@dataclass
class Session:
    """One browser's work: its vehicle (files from the library only) and maneuver, as the server checked them."""

    id: str
    vehicle: Any = None
    origin: str = ""  # where the vehicle came from, as the page shows it ("library vehicle suv")
    vehicle_store: dict = field(default_factory=dict)  # the vehicle as plain data, for the run worker
    notes: dict = field(default_factory=dict)  # estimate notes of its values, by path (vdlab.app.estimated)
    maneuver: Any = None
    maneuver_spec: dict | None = None
    revision: int = 0
    vehicle_revision: int = 0  # how often the vehicle was set; a page's form shows the vehicle of one revision
    shown: dict = field(default_factory=dict)  # the last vehicles by revision (flat), as forms may still show them
    uploads: dict = field(default_factory=dict)  # checked data of the later screens (an uploaded tire, a road)
    seen: float = field(default_factory=time.monotonic)
    touched: float = field(default_factory=time.monotonic)  # when the store last had its last-seen time renewed
    notice: str | None = None  # a message for the next page load (an import, a state that could not be read)
    secret: str = field(default="", repr=False)  # the cookie's secret, set when this server made the session
    save: Callable[["Session"], Any] | None = field(default=None, repr=False, compare=False)

    def set_vehicle(self, vehicle, origin: str | None = None, edited: bool = False, notes=None) -> dict:
        """Make ``vehicle`` this session's vehicle; returns what the page's ``vehicle-store`` holds. ``notes``:
        the estimate notes of its file (none given: an edit keeps those of the values it left alone)."""
        from vdlab.app import estimated, specs

        if notes is None:
            notes = estimated.kept_notes(self.notes, self.vehicle, vehicle) if edited else {}
        self.notes = dict(notes)

        if origin is not None:
            self.origin = origin
        label = f"{self.origin}, edited" if edited else self.origin
        vehicle = files.check_vehicle(dataclasses.replace(vehicle, source=label), source=label)
        self.vehicle, self.vehicle_store = vehicle, specs.vehicle_store(vehicle)
        self.vehicle_revision += 1
        self.shown[self.vehicle_revision] = vehicle.flat()
        for old in [r for r in self.shown if r <= self.vehicle_revision - KEPT_FORMS]:
            del self.shown[old]
        if self.notes:
            self.vehicle_store["notes"] = estimated.to_store(self.notes)  # kept with the vehicle
        self.revision += 1
        self._saved()
        return self.page_store()

    def shown_at(self, page_store: Any) -> dict | None:
        """The vehicle (flat) that a page's form shows, by the revision in its ``vehicle-store``; None when the
        page names none or one no longer kept."""
        revision = page_store.get("vehicle") if isinstance(page_store, dict) else None
        if not isinstance(revision, int) or isinstance(revision, bool):
            return None
        return self.shown.get(revision)

    def set_maneuver(self, spec: dict, maneuver) -> dict:
        """Make the checked ``spec`` (and the maneuver built from it) this session's maneuver."""
        changed = spec != self.maneuver_spec
        self.maneuver_spec, self.maneuver = spec, maneuver
        self.revision += 1
        if changed:
            self._saved()
        return {"revision": self.revision}

    def page_store(self) -> dict:
        return {"revision": self.revision, "name": getattr(self.vehicle, "name", ""), "vehicle": self.vehicle_revision}

    def state(self) -> dict:
        """What the store keeps of this session: plain data the server checked."""
        return {"origin": self.origin, "vehicle": dict(self.vehicle_store), "maneuver_spec": self.maneuver_spec}

    def take_notice(self) -> str | None:
        notice, self.notice = self.notice, None
        return notice

    def _saved(self) -> None:
        if self.save is not None:
            self.save(self)


class Sessions:
    """The sessions of one app.

    ``store``: a :class:`~vdlab.app.store.SessionStore` (None: memory only).
    ``on_close(id)`` is called for each session set aside to make room;
    ``on_restore(session, rows)`` for a session read back from the store,
    with its kept runs (the job queue adopts them).
    """

    def __init__(self, max_sessions: int = limits.MAX_SESSIONS, idle_s: float = limits.SESSION_IDLE_S,
                 on_close: Callable[[str], Any] | None = None, store=None,
                 on_restore: Callable[[Session, list], Any] | None = None, cookie: str = COOKIE,
                 first_vehicle: Callable[[], tuple[Any, str]] | None = None):
        self.max_sessions, self.idle_s, self.on_close = int(max_sessions), float(idle_s), on_close
        self.first_vehicle = first_vehicle  # (vehicle, origin) of a new session; None: the default library car
        self.store, self.on_restore, self.cookie = store, on_restore, cookie
        self._open: dict[str, Session] = {}
        self._lock = threading.Lock()
        self._loading = threading.Lock()  # one session read back from the store at a time

    # -- making and finding sessions --------------------------------------------------
    def open(self) -> Session | None:
        """A new session with the default vehicle and maneuver (``secret``: its cookie's), or None when every
        place in memory is taken by a session in use."""
        import vdlab
        from vdlab.app import specs

        secret = secrets.token_urlsafe(16)
        session = Session(id=session_key(secret), secret=secret)
        if not self._hold(session):
            return None
        if self.first_vehicle is not None:
            vehicle, origin = self.first_vehicle()
            session.set_vehicle(vehicle, origin=origin)
        else:
            session.set_vehicle(vdlab.load_vehicle(vdlab.DEFAULT_VEHICLE), origin=f"library vehicle "
                                f"{vdlab.DEFAULT_VEHICLE}")
        spec = specs.default_spec()
        session.set_maneuver(spec, specs.build(spec))
        session.save = self._save
        self._save(session)
        return session

    def resume(self, secret: Any) -> Session | None:
        """The session of the cookie ``secret``: held in memory, or read back from the store; else None."""
        key = session_key(secret)
        if key is None:
            return None
        found = self._held(key)
        if found is not None or self.store is None:
            return found
        with self._loading:
            found = self._held(key)  # read back by a request that waited here
            if found is not None:
                return found
            state = self.store.state(key)
            if state is None:
                return None
            from vdlab.app import session_file

            session = Session(id=key)
            session.notice = session_file.restore_state(session, state)
            if not self._hold(session):
                return None
            session.save = self._save
            self.store.touch(key)
            if self.on_restore is not None:
                self.on_restore(session, self.store.runs(key))
            return session

    def for_page(self) -> Session | None:
        """The session of a page load: the request's cookie's, else a new one (its cookie set on the answer).

        None when memory is full of sessions in use."""
        from flask import g, has_request_context, request

        if has_request_context():
            session = self.resume(request.cookies.get(self.cookie))
            if session is not None:
                return session
        session = self.open()
        if session is not None and has_request_context():
            g.vdlab_session_secret = session.secret
        return session

    def get(self, session_id: Any) -> Session | None:
        """The session ``session_id`` (its last-seen time renewed), or None.

        In a request it must be the session of the request's cookie."""
        from flask import has_request_context, request

        if not isinstance(session_id, str):
            return None
        if has_request_context():
            secret = request.cookies.get(self.cookie)
            if session_key(secret) != session_id:
                return None
            return self.resume(secret)
        return self._held(session_id)

    def require(self, session_id: Any) -> Session:
        """The session ``session_id``, or :class:`InputError` asking to reload the page."""
        session = self.get(session_id)
        if session is None:
            raise InputError([Problem("session", UNKNOWN)])
        return session

    def __len__(self) -> int:
        return len(self._open)

    # -- memory and store ---------------------------------------------------------------
    def _held(self, key: str) -> Session | None:
        with self._lock:
            session = self._open.get(key)
            if session is None:
                return None
            now = time.monotonic()
            session.seen = now
            stale = now - session.touched > STORE_TOUCH_S
            if stale:
                session.touched = now
        if stale and self.store is not None:
            self.store.touch(key)  # the store's last-seen time orders its evictions and expiry
        return session

    def _hold(self, session: Session) -> bool:
        """Take ``session`` into memory, setting aside the one idle longest if memory is full."""
        closed = None
        with self._lock:
            if len(self._open) >= self.max_sessions:
                oldest = min(self._open.values(), key=lambda s: s.seen)
                if time.monotonic() - oldest.seen < self.idle_s:
                    return False
                closed = self._open.pop(oldest.id).id
            self._open[session.id] = session
        if closed is not None and self.on_close is not None:
            self.on_close(closed)
        return True

    def _save(self, session: Session) -> None:
        if self.store is not None and session.vehicle_store:
            self.store.save_state(session.id, session.state())


def install_cookie(server, sessions: Sessions) -> None:
    """Set the cookie of a session opened while answering a request (HttpOnly, SameSite=Strict)."""
    from flask import g

    max_age = int(sessions.store.keep_s) if sessions.store is not None else None

    @server.after_request
    def session_cookie(response):
        secret = g.pop("vdlab_session_secret", None)
        if secret is not None:
            response.set_cookie(sessions.cookie, secret, max_age=max_age, path="/", httponly=True,
                                samesite="Strict")
        return response
