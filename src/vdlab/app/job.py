"""One job of the app's queue (:mod:`vdlab.app.jobs`): its state, and what the page shows of it.

While a fresh worker compiles or loads the run loop before its first job
(:mod:`vdlab.app.worker` reports which, from the kernel cache on disk), the
job's stage is :data:`COMPILING` or :data:`LOADING` and its line in the runs
table says so, with the seconds so far, until its first progress.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from vdlab.app import files
from vdlab.limits import COMPILE_ESTIMATE_S

QUEUED, RUNNING, DONE, FAILED = "queued", "running", "done", "failed"


@dataclass
class Job:
    """One queued computation and what became of it."""

    id: str
    label: str
    session: str
    kind: str = "run"
    status: str = QUEUED
    progress: float = 0.0
    message: str = ""
    result: Any = None
    submitted: float = field(default_factory=time.time)
    started: float | None = None
    finished: float | None = None
    worker: int | None = None  # pid of the worker process that ran it
    generation: int = 0  # the pool generation it was sent to
    breaks: int = 0  # pools it was running in when they broke
    record: dict | None = None  # plain data of what produced it (vehicle, maneuver spec, execution), for the store
    stage: str | None = None  # COMPILING or LOADING: what its worker does before the first progress

    def summary(self, waiting_on: "Job | None" = None) -> dict:
        """What the page shows about the job (plain JSON values); ``waiting_on``: a job whose worker compiles."""
        message = files.scrub(self.message)
        if self.status == RUNNING and self.stage is not None and self.progress == 0.0:
            message = stage_text(self.stage, time.time() - (self.started or time.time()))
        elif self.status == QUEUED and waiting_on is not None:
            message = "waiting: " + stage_text(waiting_on.stage, time.time() - (waiting_on.started or time.time()))
        return {"id": self.id, "label": self.label, "kind": self.kind, "status": self.status,
                "progress": round(self.progress, 4), "message": message,
                "elapsed": round((self.finished or time.time()) - (self.started or time.time()), 2)
                if self.started else None}


COMPILING, LOADING = "compiling", "loading"


def stage_text(stage: str, elapsed: float) -> str:
    """What a job says while its worker compiles or loads the run loop, ``elapsed`` seconds in."""
    if stage == COMPILING:
        return (f"compiling the model (first run only): {elapsed:.0f} s of about "
                f"{COMPILE_ESTIMATE_S:.0f} s on an idle 2-core laptop")
    return f"loading the compiled model into a fresh worker: {elapsed:.0f} s"
