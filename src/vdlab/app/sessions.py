"""What each browser tab holds, kept by the server: its vehicle and its maneuver.

A page load opens a session with a random id (:func:`secrets.token_urlsafe`,
128 bits) and the default vehicle. The page keeps only that id and, in its
stores, revision numbers that tell the screens to redraw; every callback
takes the vehicle and the maneuver from the server's session, never from the
client, so a forged request can neither name a file nor another tab's data.
An unknown id (forged, or closed) gets a message asking to reload the page.

At most :data:`~vdlab.app.limits.MAX_SESSIONS` tabs are open at once; a new
tab closes the one unseen for longest when that one has been idle for
:data:`~vdlab.app.limits.SESSION_IDLE_S`, and is refused otherwise, so that a
flood of page loads never closes a tab in use (its jobs and results go with
it).
"""

from __future__ import annotations

import dataclasses
import secrets
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from vdlab.app import files, limits
from vdlab.errors import InputError, Problem

UNKNOWN = ("this page's session is not known to the server (the server was restarted, or the tab was closed "
           "to make room after being unseen for a while): reload the page")


@dataclass
class Session:
    """One tab: its vehicle (files from the library only) and maneuver, as the server checked them."""

    id: str
    vehicle: Any = None
    origin: str = ""  # where the vehicle came from, as the page shows it ("library vehicle suv")
    vehicle_store: dict = field(default_factory=dict)  # the vehicle as plain data, for the run worker
    maneuver: Any = None
    maneuver_spec: dict | None = None
    revision: int = 0
    uploads: dict = field(default_factory=dict)  # checked data of the later screens (an uploaded tire, a road)
    seen: float = field(default_factory=time.monotonic)

    def set_vehicle(self, vehicle, origin: str | None = None, edited: bool = False) -> dict:
        """Make ``vehicle`` this tab's vehicle; returns what the page's ``vehicle-store`` holds."""
        from vdlab.app import specs

        if origin is not None:
            self.origin = origin
        label = f"{self.origin}, edited" if edited else self.origin
        vehicle = files.check_vehicle(dataclasses.replace(vehicle, source=label), source=label)
        self.vehicle, self.vehicle_store = vehicle, specs.vehicle_store(vehicle)
        self.revision += 1
        return self.page_store()

    def set_maneuver(self, spec: dict, maneuver) -> dict:
        """Make the checked ``spec`` (and the maneuver built from it) this tab's maneuver."""
        self.maneuver_spec, self.maneuver = spec, maneuver
        self.revision += 1
        return {"revision": self.revision}

    def page_store(self) -> dict:
        return {"revision": self.revision, "name": getattr(self.vehicle, "name", "")}


class Sessions:
    """The open tabs of one app. ``on_close(id)`` is called for each tab closed to make room."""

    def __init__(self, max_sessions: int = limits.MAX_SESSIONS, idle_s: float = limits.SESSION_IDLE_S,
                 on_close: Callable[[str], Any] | None = None):
        self.max_sessions, self.idle_s, self.on_close = int(max_sessions), float(idle_s), on_close
        self._open: dict[str, Session] = {}
        self._lock = threading.Lock()

    def open(self) -> Session | None:
        """A new tab with the default vehicle and maneuver, or None when every place is taken by a tab in use."""
        import vdlab
        from vdlab.app import specs

        closed = None
        with self._lock:
            if len(self._open) >= self.max_sessions:
                oldest = min(self._open.values(), key=lambda s: s.seen)
                if time.monotonic() - oldest.seen < self.idle_s:
                    return None
                closed = self._open.pop(oldest.id).id
            session = Session(id=secrets.token_urlsafe(16))
            self._open[session.id] = session
        if closed is not None and self.on_close is not None:
            self.on_close(closed)
        session.set_vehicle(vdlab.load_vehicle(vdlab.DEFAULT_VEHICLE), origin=f"library vehicle "
                            f"{vdlab.DEFAULT_VEHICLE}")
        spec = specs.default_spec()
        session.set_maneuver(spec, specs.build(spec))
        return session

    def get(self, session_id: Any) -> Session | None:
        """The open tab ``session_id`` (its last-seen time renewed), or None."""
        if not isinstance(session_id, str):
            return None
        with self._lock:
            session = self._open.get(session_id)
            if session is not None:
                session.seen = time.monotonic()
            return session

    def require(self, session_id: Any) -> Session:
        """The open tab ``session_id``, or :class:`InputError` asking to reload the page."""
        session = self.get(session_id)
        if session is None:
            raise InputError([Problem("session", UNKNOWN)])
        return session

    def __len__(self) -> int:
        return len(self._open)
