"""The run worker: a queue of independent simulation jobs served by a process pool.

Runs go to worker *processes* (``concurrent.futures.ProcessPoolExecutor``,
``spawn`` context, one per core by default), so that compiling and running the
vehicle loop never holds the web server's GIL. What crosses the process
boundary is plain data: a task is a module-level function with picklable
arguments (the tab's vehicle as TOML text, its maneuver spec, the execution
data); the tasks and the plain-data form of a run are in :mod:`vdlab.app.tasks`
(their names are importable from here too).

Progress: each worker (:mod:`vdlab.app.worker`) writes ``(job id, what,
value)`` messages into one queue of its pool generation (``stage``, ``start``
with its pid and start time, ``progress`` with the fraction done, ``note``
with a line of text); a listener thread of the server applies them to the
jobs (:mod:`vdlab.app.job`), which the page polls.

Failures stay apart: an exception in a task marks its job failed with the
reason. A worker that dies (``BrokenProcessPool``: a crash in compiled code,
killed for memory...) marks the job it was running failed with a reason;
a fresh pool is started and the jobs that had not started are run there.
(With two workers and two jobs running, neither can be blamed for sure:
each is rerun once, and fails when it breaks a pool again.) Finished jobs
and their results live in the server and are not touched.

The queue is shared by every session of the app; each job belongs to the
session that submitted it, and a free worker takes the next job of the session
served least recently (round robin), so that one student's long run or many
runs never hold back another's first. Finished jobs are kept in memory, per session (the
newest :data:`~vdlab.app.limits.KEEP_PER_SESSION` of each, within
:data:`~vdlab.app.limits.RESULT_BYTES_PER_SESSION`), so that their channels can
be plotted, compared and downloaded. Jobs waiting or running are bounded per
session and in all; a job can be cancelled, and one over the wall-clock limit
is stopped (:meth:`JobQueue.cancel`). :meth:`JobQueue.warm` submits a tiny run
at server start, so the worker compiles (or loads) the run loop before the
first run of a user. A worker's first job says what it waits for: the worker
reports whether the compiled run loop was on disk (:func:`vdlab.jit.run_loop_cached`),
and until its first progress the job reads "compiling the model (first run
only)" or "loading the compiled model"; jobs waiting behind a compiling worker say so.

Hooks for the session store: ``on_submit(job)`` is called for each job
queued, ``on_finish(job, value)`` for each finished job with what its worker sent, ``on_forget(ids)`` with the finished
jobs a session no longer keeps; :meth:`JobQueue.adopt` takes finished jobs read
back from the store, and job numbers go on from ``numbers``.
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import os
import threading
import time
import traceback
from collections import OrderedDict, deque
from concurrent.futures import CancelledError, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Callable

from vdlab.app import limits
from vdlab.app.job import COMPILING, DONE, FAILED, LOADING, QUEUED, RUNNING, Job, stage_text  # noqa: F401
from vdlab.app.worker import PROGRESS_INTERVAL, call as _call, init as _init_worker  # noqa: F401
from vdlab.app.tasks import (check_size, default_simulate, metric, payload, result_from_payload,  # noqa: F401
                             run_task, simulation_available, simulate_one, sweep_task, warm_task)

CONTEXT = "spawn"  # a fresh interpreter per worker: no inherited locks or threads of the web server
SERVER_SESSION = "<server>"  # the session of the server's own jobs (warm-up), shown in no tab
WATCH_INTERVAL = 0.25  # s: how often the server looks for jobs over the wall-clock limit
DIED = ("the worker process stopped while running this job (a crash in compiled code, or killed, e.g. for "
        "memory); a fresh worker was started")


@dataclass
class _Task:
    fn: Callable
    args: tuple
    finish: Callable | None


# -- the server side ----------------------------------------------------------------

class JobQueue:
    """Jobs run in submission order by ``workers`` processes; each job has its own inputs and result.

    ``submit(fn, *args)`` runs ``fn(report, *args)`` in a worker: ``fn`` is a
    module-level function, the arguments and its return value are picklable;
    ``report(fraction, note=None)`` updates the job's progress (0..1) and
    message. ``finish(value)``, called in the server, turns the returned value
    into the job's result.

    Bounds (defaults from :mod:`vdlab.app.limits`): a session may have
    ``max_active_per_session`` jobs waiting or running and the queue
    ``max_active`` in all (``submit`` raises :class:`~vdlab.errors.InputError`
    beyond); each session keeps its newest ``keep_per_session`` finished jobs
    within ``bytes_per_session`` of result arrays, so that one session's jobs
    never push out another's results; a job running longer than
    ``time_limit`` seconds of wall-clock time is stopped, and :meth:`cancel`
    stops one at once. The server hands the pool no more jobs than it has
    workers, so a waiting job is cancelled without touching a worker; a
    running one is stopped by ending its worker process (the pool is then
    replaced, and the other running job, if any, starts again).
    """

    def __init__(self, workers: int | None = None, context: str = CONTEXT,
                 time_limit: float = limits.JOB_TIME_LIMIT_S,
                 max_active: int = limits.MAX_ACTIVE, max_active_per_session: int = limits.MAX_ACTIVE_PER_SESSION,
                 keep_per_session: int = limits.KEEP_PER_SESSION,
                 bytes_per_session: int = limits.RESULT_BYTES_PER_SESSION, numbers: dict[str, int] | None = None,
                 on_finish: Callable[[Job, Any], Any] | None = None,
                 on_forget: Callable[[list[str]], Any] | None = None,
                 on_submit: Callable[[Job], Any] | None = None):
        workers = limits.default_workers() if workers is None else workers
        if not 1 <= int(workers) <= limits.MAX_WORKERS:
            raise ValueError(f"got {workers!r} workers, expected 1 to {limits.MAX_WORKERS}")
        self.workers = int(workers)
        self.on_finish, self.on_forget, self.on_submit = on_finish, on_forget, on_submit
        self.time_limit = float(time_limit)
        self.max_active, self.max_active_per_session = int(max_active), int(max_active_per_session)
        self.keep_per_session, self.bytes_per_session = int(keep_per_session), int(bytes_per_session)
        self._ctx = mp.get_context(context)
        self._pool: ProcessPoolExecutor | None = None
        self._messages = None
        self._stop: threading.Event | None = None
        self._generation = 0
        self._jobs: "OrderedDict[str, Job]" = OrderedDict()
        self._tasks: dict[str, _Task] = {}
        self._waiting: deque[Job] = deque()  # submitted, not yet handed to the pool
        self._sent: dict[str, Job] = {}  # handed to the pool of the current generation (at most `workers`)
        self._ended: set[int] = set()  # generations whose pool broke because the server ended a worker
        self._lock = threading.RLock()
        self._ids: dict[str, itertools.count] = {  # one numbering per kind (run-1, sweep-1, warmup-1)
            kind: itertools.count(int(last) + 1) for kind, last in (numbers or {}).items()}
        self._served: dict[str, int] = {}  # the turn at which each session last had a job handed out
        self._turns = itertools.count()
        self._closed = False
        self._syncs: dict[int, threading.Event] = {}
        self._sync_ids = itertools.count(1)
        self.restarts = 0  # pools replaced after a worker died or was ended
        self._watch_stop = threading.Event()
        threading.Thread(target=self._watch, daemon=True, name="vdlab-job-watchdog").start()

    # -- submitting -------------------------------------------------------------------
    def submit(self, fn: Callable, *args, label: str, session: str, kind: str = "run",
               finish: Callable[[Any], Any] | None = None, record: dict | None = None) -> Job:
        """Queue ``fn(report, *args)`` in a worker process; returns the job at once.

        Raises :class:`~vdlab.errors.InputError` when the session or the queue has
        as many jobs waiting or running as it takes.
        """
        with self._lock:
            if self._closed:
                raise RuntimeError("the job queue is shut down")
            self._admit(session)
            job = Job(id=self.new_id(kind), label=label, session=session, kind=kind, record=record)
            self._jobs[job.id] = job
            self._tasks[job.id] = _Task(fn, tuple(args), finish)
            if self.on_submit is not None:
                self.on_submit(job)
            self._waiting.append(job)
            self._pump()
        return job

    def add_result(self, result, label: str, session: str, kind: str = "run", message: str = "") -> Job:
        """A finished job holding ``result`` (a run loaded from files, not computed here): listed, plotted and
        trimmed with the session's other finished jobs."""
        now = time.time()
        with self._lock:
            job = Job(id=f"loaded-{next(self._ids.setdefault('loaded', itertools.count(1)))}", label=label,
                      session=session, kind=kind, status=DONE, progress=1.0, message=message, result=result,
                      submitted=now, started=now, finished=now)
            self._jobs[job.id] = job
            self._trim(session)
        return job

    def number_from(self, numbers: dict[str, int]) -> None:
        """Go on numbering each kind of job after ``numbers[kind]`` (the store's last), never going back."""
        with self._lock:
            for kind, last in numbers.items():
                ahead = next(self._ids.setdefault(kind, itertools.count(1)))
                self._ids[kind] = itertools.count(max(ahead, int(last) + 1))

    def new_id(self, kind: str) -> str:
        """The next id of a job of ``kind`` (``run-12``): unique in this queue and, with ``numbers``, the store."""
        with self._lock:
            return f"{kind}-{next(self._ids.setdefault(kind, itertools.count(1)))}"

    def adopt(self, session: str, finished: list[Job]) -> None:
        """Take finished jobs of ``session`` read back from the store or a file (oldest first)."""
        with self._lock:
            for job in finished:
                if job.status not in (DONE, FAILED) or job.id in self._jobs:
                    continue
                job.session = session
                self._jobs[job.id] = job
            self._trim(session)

    def _admit(self, session: str) -> None:
        from vdlab.errors import InputError, Problem

        active = [j for j in self._jobs.values() if j.status in (QUEUED, RUNNING)]
        mine = sum(j.session == session for j in active)
        if mine >= self.max_active_per_session:
            raise InputError([Problem("run", f"this tab has {mine} jobs waiting or running, as many as the app "
                                      "takes from one tab: wait for one to finish, or cancel one")])
        if len(active) >= self.max_active:
            raise InputError([Problem("run", f"the server has {len(active)} jobs waiting or running, as many as "
                                      "it takes: try again when one has finished")])

    def warm(self) -> Job | None:
        """Queue a tiny run, so that the worker compiles the run loop before the first user run."""
        if not simulation_available()[0]:
            return None
        return self.submit(warm_task, label="warm-up", session=SERVER_SESSION, kind="warmup")

    def _start_pool(self) -> None:
        messages = self._ctx.SimpleQueue()  # put() writes at once: no message is lost when a worker dies
        self._generation += 1
        self._messages, self._stop = messages, threading.Event()
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=self._ctx,
                                         initializer=_init_worker, initargs=(messages, os.getpid()))
        threading.Thread(target=self._listen, args=(messages, self._generation, self._stop), daemon=True,
                         name=f"vdlab-progress-{self._generation}").start()

    def _pump(self) -> None:
        """Hand waiting jobs to the pool while a worker is free (called with the lock held)."""
        while self._waiting and len(self._sent) < self.workers and not self._closed:
            job = self._next_waiting()
            if job.status == QUEUED:
                self._send(job)

    def _next_waiting(self) -> Job:
        """Take the first waiting job of the session served least recently (round robin between sessions;
        a session's own jobs keep their order)."""
        best, best_turn = None, None
        for job in self._waiting:
            turn = self._served.get(job.session, -1)
            if best is None or turn < best_turn:
                best, best_turn = job, turn
        self._waiting.remove(best)
        self._served[best.session] = next(self._turns)
        return best

    def _send(self, job: Job) -> None:
        fresh = self._pool is None
        if fresh:
            self._start_pool()
        generation, task = self._generation, self._tasks[job.id]
        job.generation = generation
        try:
            future = self._pool.submit(_call, job.id, task.fn, task.args)
        except BrokenProcessPool:
            if fresh:
                self._fail(job, "the worker processes could not be started")
                return
            self._waiting.appendleft(job)
            self._replace(generation)
            return
        self._sent[job.id] = job
        future.add_done_callback(lambda f, job=job, gen=generation: self._done(job, gen, f))

    # -- stopping -----------------------------------------------------------------------
    def cancel(self, job_id: str, session: str | None = None) -> Job | None:
        """Stop a job of ``session`` that is waiting or running (it fails as cancelled); None if there is none."""
        job = self.get(job_id, session)
        if job is None or job.status not in (QUEUED, RUNNING):
            return None
        self._end(job, "cancelled")
        return job

    def _end(self, job: Job, reason: str) -> None:
        """Fail ``job`` with ``reason`` now; a job in a worker has its worker process ended."""
        with self._lock:
            if job.status not in (QUEUED, RUNNING):
                return
            sent = self._sent.get(job.id) is job
            if not sent and job in self._waiting:
                self._waiting.remove(job)
            self._fail(job, reason)
            if sent:
                self._ended.add(job.generation)
                if job.worker is not None:
                    self._kill(job.worker)  # else its start message names the worker (see _apply)

    def _kill(self, pid: int) -> None:
        """End a worker process of the current pool (the pool then breaks and is replaced)."""
        process = (getattr(self._pool, "_processes", None) or {}).get(pid)
        if process is not None and process.is_alive():
            process.kill()

    def _watch(self) -> None:
        """Stop the jobs that have run longer than the wall-clock limit (the server's own are exempt)."""
        while not self._watch_stop.wait(WATCH_INTERVAL):
            now = time.time()
            with self._lock:
                over = [j for j in self._sent.values() if j.status == RUNNING and j.session != SERVER_SESSION
                        and j.started is not None and now - j.started > self.time_limit]
            for job in over:
                self._end(job, f"stopped after {self.time_limit:g} s: the wall-clock limit of a job in this app")

    def drop_session(self, session: str) -> None:
        """Stop the jobs of a session and forget its results in memory (a session set aside: the store keeps
        its finished runs)."""
        for job in self.of_session(session):
            self._end(job, "the session was set aside to make room in the server's memory")
        with self._lock:
            for job in [j for j in self._jobs.values() if j.session == session]:
                self._jobs.pop(job.id, None)
                self._tasks.pop(job.id, None)
            self._served.pop(session, None)

    # -- what comes back ----------------------------------------------------------------
    def _listen(self, messages, generation: int, stop: threading.Event) -> None:
        while not stop.is_set():
            try:
                item = messages.get()
            except (EOFError, OSError, ValueError):
                return
            except Exception:  # a message cut short by a dying worker: this generation is over
                return
            if item is None:
                return
            if isinstance(item, tuple) and item and item[0] == "<sync>":
                event = self._syncs.pop(item[1], None)
                if event is not None:
                    event.set()
                continue
            self._apply(item, generation)

    def _apply(self, item, generation: int) -> None:
        job_id, what, value = item
        with self._lock:
            job = self._jobs.get(job_id)
            if job is None or job.generation != generation:
                return
            if what == "start" and self._sent.get(job_id) is job and job.status not in (QUEUED, RUNNING):
                self._kill(value[0])  # ended while on its way to the worker: end the worker now
                return
            if job.status not in (QUEUED, RUNNING):
                return
            if what == "start":
                job.status, (job.worker, job.started) = RUNNING, value
            elif what == "stage":
                job.stage = value
            elif what == "progress":
                job.status, job.progress = RUNNING, value
                if value > 0.0:
                    job.stage = None
            elif what == "note":
                job.message = value

    def _done(self, job: Job, generation: int, future) -> None:
        try:
            outcome = future.result()
        except CancelledError:
            return
        except BrokenProcessPool:
            self._replace(generation)
            return
        except Exception as exc:  # e.g. a result that cannot be pickled
            outcome = ("failed", f"{type(exc).__name__}: {exc}")
        with self._lock:
            if generation == self._generation and self._sent.get(job.id) is job:
                del self._sent[job.id]  # its worker is free
            self._pump()
            if job.generation != generation or job.status in (DONE, FAILED):
                return
            if job.started is None:
                job.started = job.submitted
        status, value = outcome
        if status != "ok":
            self._fail(job, value)
            return
        task = self._tasks.get(job.id)
        try:
            result = task.finish(value) if task is not None and task.finish is not None else value
        except Exception as exc:
            traceback.print_exc()
            self._fail(job, f"{type(exc).__name__}: {exc}")
            return
        notes = getattr(result, "notes", None)
        reason = getattr(result, "stop_reason", None)
        parts = [] if reason in (None, "end") else [f"stopped: {reason}"]
        with self._lock:
            if job.status in (DONE, FAILED):
                return  # ended while its result was being rebuilt
            job.result, job.status, job.progress, job.stage = result, DONE, 1.0, None
            job.message = "; ".join(parts + list(notes or []))
            job.finished = time.time()
            self._tasks.pop(job.id, None)
        self._finished(job, value)

    def _finished(self, job: Job, value) -> None:
        """Tell the store of a finished job, then trim its session (outside the lock: the store writes a file)."""
        if self.on_finish is not None:
            try:
                self.on_finish(job, value)
            except Exception:  # a store that fails must not take the result with it
                traceback.print_exc()
        with self._lock:
            self._trim(job.session)

    def _fail(self, job: Job, reason: str) -> None:
        with self._lock:
            job.status, job.message, job.result, job.stage = FAILED, str(reason), None, None
            job.finished = time.time()
            self._tasks.pop(job.id, None)
        self._finished(job, None)

    def _replace(self, generation: int) -> None:
        """The pool ``generation`` broke: fail the job that broke it, start a fresh pool, resend the others.

        A pool the server broke itself (ending a cancelled or overdue job) blames no
        other job: the jobs that were running in it start again.
        """
        if generation == self._generation:
            self._sync(self._messages)  # apply every message the workers wrote before they died
        with self._lock:
            if generation != self._generation or self._pool is None or self._closed:
                return  # already replaced (every pending future of a broken pool reports it)
            self._stop.set()
            try:
                self._messages.put(None)
            except Exception:
                pass
            self._pool, self._messages = None, None
            self.restarts += 1
            ended = generation in self._ended
            self._ended.discard(generation)
            hit = [j for j in self._sent.values() if j.status in (QUEUED, RUNNING)]
            self._sent.clear()
            running = [j for j in hit if j.status == RUNNING]
            for job in hit:
                if job.status == RUNNING and not ended:
                    job.breaks += 1
                    if len(running) == 1 or job.breaks > 1:
                        self._fail(job, DIED + (f" (pid {job.worker})" if job.worker else ""))
                        continue
                job.status, job.progress, job.started, job.worker = QUEUED, 0.0, None, None
            for job in reversed(hit):
                if job.status == QUEUED:
                    self._waiting.appendleft(job)  # first again: they were handed out first
            self._pump()

    def _sync(self, messages, timeout: float = 2.0) -> None:
        """Wait until the listener has applied every message written so far (they arrive in order)."""
        if messages is None:
            return
        token, done = next(self._sync_ids), threading.Event()
        self._syncs[token] = done
        try:
            messages.put(("<sync>", token))
        except Exception:
            return
        done.wait(timeout)
        self._syncs.pop(token, None)

    # -- reading ------------------------------------------------------------------------
    def _trim(self, session: str) -> None:
        """Keep the newest finished jobs of ``session`` within its count and bytes (other sessions untouched)."""
        finished = [j for j in self._jobs.values() if j.session == session and j.status in (DONE, FAILED)]
        count = size = 0
        dropped = []
        for job in reversed(finished):  # newest first; the newest is always kept
            size += _result_bytes(job.result)
            count += 1
            if count > 1 and (count > self.keep_per_session or size > self.bytes_per_session):
                self._jobs.pop(job.id, None)
                dropped.append(job.id)
        if dropped and self.on_forget is not None:
            self.on_forget(dropped)

    def compiling(self) -> Job | None:
        """A job whose worker is compiling the run loop now (what the jobs waiting behind it wait for)."""
        with self._lock:
            return next((j for j in self._sent.values() if j.status == RUNNING and j.stage == COMPILING), None)

    def summaries(self, session: str, kind: str | None = None) -> list[dict]:
        """What the page shows of the jobs of ``session``: the jobs waiting behind a compile say so."""
        busy = self.compiling()
        blocked = busy is not None and len(self._sent) >= self.workers
        return [j.summary(waiting_on=busy if blocked else None) for j in self.of_session(session, kind)]

    def get(self, job_id: str, session: str | None = None) -> Job | None:
        job = self._jobs.get(job_id) if isinstance(job_id, str) else None
        if job is None or (session is not None and job.session != session):
            return None
        return job

    def of_session(self, session: str, kind: str | None = None) -> list[Job]:
        with self._lock:
            return [j for j in self._jobs.values() if j.session == session and (kind is None or j.kind == kind)]

    def wait(self, job_id: str, timeout: float = 60.0) -> Job | None:
        """Block until a job has finished (for scripts and tests)."""
        end = time.time() + timeout
        while time.time() < end:
            job = self._jobs.get(job_id)
            if job is None or job.status in (DONE, FAILED):
                return job
            time.sleep(0.02)
        return self._jobs.get(job_id)

    def shutdown(self) -> None:
        """Stop the workers (a running job is abandoned), the progress listener and the watchdog."""
        self._watch_stop.set()
        with self._lock:
            self._closed = True
            pool, self._pool = self._pool, None
            if self._stop is not None:
                self._stop.set()
                try:
                    self._messages.put(None)
                except Exception:
                    pass
        if pool is not None:
            processes = list(getattr(pool, "_processes", {}).values())  # the pool offers no terminate
            pool.shutdown(wait=False, cancel_futures=True)
            for p in processes:
                if p.is_alive():
                    p.terminate()


def _result_bytes(result) -> int:
    """The memory of a kept result: its channel array (a sweep's few numbers count as nothing)."""
    if isinstance(result, dict):  # a model comparison: one Result per model
        return sum(_result_bytes(r) for r in result.values())
    data = getattr(result, "data", None)
    return int(getattr(data, "nbytes", 0) or 0)
