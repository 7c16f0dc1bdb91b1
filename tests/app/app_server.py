"""Serve the vdlab app for the browser and security tests: ``python tests/app/app_server.py PORT [options]``.

Runs use ``vdlab.simulate`` when the run loop is built; otherwise a stand-in
that fills the channel registry with a smooth sine-steer response (the
screens are tested, not the physics). Runs of 60 s or more are paced to take
a few seconds of wall time, so that a test can watch the progress and use the
page while the run is going on. The server warms its worker up at start.

Options for the security tests: ``--stand-in`` (always the stand-in: no
compilation), ``--no-warm`` (no warm-up job), ``--time-limit S`` (the
wall-clock limit of a job); for the session tests ``--store DIR`` (the
session store; default: a new temporary folder) and ``--workers N`` (default
1). A run of exactly :data:`STUCK_RUN` seconds of simulated time never ends,
as a run stuck in compiled code would, until the server stops it.

The simulate function runs in the app's worker process, so it is a
module-level function of this file (pickled by reference; the worker imports
this file as its main module, and the server's imports stay under the
``__main__`` guard).
"""

from __future__ import annotations

import sys
import tempfile
import time

import numpy as np

LONG_RUN = 60.0  # s of simulated time from which a run is paced
PACE = 0.04  # s of wall time per progress report of a paced run
STUCK_RUN = 255.0  # s of simulated time of a run that hangs
STAND_IN_ONLY = "--stand-in" in sys.argv  # read again in the worker, which runs this file as its main module


def stand_in(vehicle, maneuver, initial_speed=None, initial_gear=None, duration=None, dt=1e-3, output_rate=100.0,
             progress=None, **_):
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    total = float(duration or maneuver.duration or 10.0)
    t = np.arange(0.0, total + 1e-9, 1.0 / float(output_rate))
    data = np.zeros((len(t), len(CHANNELS)))
    col = {c.name: i for i, c in enumerate(CHANNELS)}
    v = float(initial_speed if isinstance(initial_speed, (int, float)) else maneuver.initial_speed or 20.0)
    steer = maneuver.signal("steering_wheel").value(t) if hasattr(maneuver, "signal") else np.zeros_like(t)
    data[:, col["time"]] = t
    data[:, col["yaw_rate"]] = 0.02 * steer * v / 3.0
    data[:, col["ay"]] = data[:, col["yaw_rate"]] * v
    data[:, col["vx"]] = v
    data[:, col["x"]] = v * t
    data[:, col["y"]] = np.cumsum(np.sin(np.cumsum(data[:, col["yaw_rate"]]) / output_rate)) * v / output_rate
    data[:, col["steering_wheel_angle"]] = steer
    for w in ("fl", "fr", "rl", "rr"):
        data[:, col[f"fz_{w}"]] = 3500.0
        data[:, col[f"fy_{w}"]] = 3500.0 * data[:, col["ay"]] / 9.81
    for k in range(1, 11):
        if progress:
            progress(total * k / 10, total)
    return Result(data, stop_reason="end", vehicle=vehicle, maneuver=maneuver, settings={"dt": dt})


def _underlying():
    from vdlab.app import jobs

    if STAND_IN_ONLY:
        return stand_in
    return jobs.default_simulate() if jobs.simulation_available()[0] else stand_in


def paced_simulate(vehicle, maneuver, progress=None, **kw):
    """``vdlab.simulate`` (or the stand-in), paced to a few seconds of wall time for runs of 60 s or more."""
    total = float(kw.get("duration") or getattr(maneuver, "duration", 0) or 0)
    if total == STUCK_RUN:
        while True:  # a stuck run: only the server's cancel or its wall-clock limit ends it
            time.sleep(0.05)

    def slow(t, d=None, *_):
        if progress:
            progress(t, d or total)
        if total >= LONG_RUN:
            time.sleep(PACE)

    if total >= LONG_RUN and progress:
        for k in range(100):  # a long run: report progress over a few seconds first
            progress(total * k / 200, total)
            time.sleep(PACE)
    return _underlying()(vehicle, maneuver, progress=slow, **kw)


def main(argv: list[str]) -> None:
    import argparse
    import signal

    from vdlab.app import jobs
    from vdlab.app.main import create_app

    parser = argparse.ArgumentParser()
    parser.add_argument("port", type=int)
    parser.add_argument("--stand-in", action="store_true")
    parser.add_argument("--no-warm", action="store_true")
    parser.add_argument("--time-limit", type=float, default=None)
    parser.add_argument("--store", default=None)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--assignment", default=None)
    parser.add_argument("--student", default=None)
    args = parser.parse_args(argv)
    port = args.port
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # terminate: stop the worker processes too
    ok = jobs.simulation_available()[0] and not args.stand_in
    queue = jobs.JobQueue(workers=args.workers, **({} if args.time_limit is None else {"time_limit": args.time_limit}))
    store = args.store or tempfile.mkdtemp(prefix="vdlab-test-store-")
    mode = None
    if args.assignment:
        from vdlab.app.assignment_screen import load_mode

        mode = load_mode(args.assignment, args.student)
    app = create_app(simulate=paced_simulate, queue=queue, warm=not args.no_warm, port=port, store=store,
                     assignment=mode)
    print(f"serving on {port} ({'vdlab.simulate' if ok else 'stand-in simulation'})", flush=True)
    try:
        app.run(host="127.0.0.1", port=port, debug=False)
    finally:
        app.vdlab_queue.shutdown()


if __name__ == "__main__":
    main(sys.argv[1:])
