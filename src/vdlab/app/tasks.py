"""What the run worker computes: the tasks of the job queue, and a run as plain data.

A task is a module-level function ``fn(report, *args)`` with picklable
arguments (:class:`vdlab.app.jobs.JobQueue` sends it to a worker process):
:func:`run_task` (one run of a tab's vehicle and maneuver), :func:`sweep_task`
(a parameter sweep) and :func:`warm_task` (the warm-up that compiles the run
loop). A run comes back as arrays + units + metrics (:func:`payload`) and is
rebuilt as a :class:`~vdlab.sim.result.Result` in the server
(:func:`result_from_payload`).

Every simulation a task makes is checked against
:func:`vdlab.app.limits.check_run_size` before it runs (:func:`check_size`),
the runs of a standard test each in turn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from vdlab.app import limits

# -- the simulation entry point -----------------------------------------------------

def default_simulate() -> Callable:
    """``vdlab.simulate`` (or ``vdlab.sim.simulate.simulate`` before it is exported)."""
    import vdlab

    fn = getattr(vdlab, "simulate", None)
    if fn is None:
        from vdlab.sim.simulate import simulate as fn
    return fn


def simulation_available() -> tuple[bool, str]:
    """Whether a run can be made, and why not (the run loop may not be built yet)."""
    import importlib.util

    try:
        default_simulate()
    except ImportError as exc:
        return False, f"the simulation is not available yet ({exc})"
    for module in ("vdlab.sim.loop", "vdlab.model.equilibrium"):
        try:
            found = importlib.util.find_spec(module)
        except ImportError:
            found = None
        if found is None:
            return False, f"the simulation is not available yet ({module} is missing)"
    return True, ""


# -- a run as plain data --------------------------------------------------------------

def _plain(value):
    """A metrics value as plain Python/NumPy data (what pickles between processes and reads in a table)."""
    import numpy as np

    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return str(value)


def payload(result) -> dict:
    """A Result as arrays + units + metrics: what a worker sends back."""
    return {"data": result.data, "channels": [c.name for c in result.channels],
            "units": dict(result.units), "stop_reason": str(result.stop_reason),
            "stop_time": float(result.stop_time), "metrics": _plain(dict(result.metrics or {})),
            "notes": [str(n) for n in result.notes], "settings": _plain(dict(result.settings or {})),
            "runs": len(getattr(result, "runs", None) or [result])}


@dataclass(frozen=True)
class _Channel:
    name: str
    unit: str
    group: str = "other"
    description: str = ""


def result_from_payload(data: dict, vehicle=None, maneuver=None):
    """The Result of a payload, with the vehicle and maneuver the server already holds."""
    from vdlab.sim.channels import CHANNELS
    from vdlab.sim.result import Result

    names = list(data["channels"])
    if [c.name for c in CHANNELS] == names:
        channels = CHANNELS
    else:
        known = {c.name: c for c in CHANNELS}
        channels = tuple(known.get(n) or _Channel(n, data["units"].get(n, "")) for n in names)
    result = Result(data["data"], channels=channels, stop_reason=data["stop_reason"],
                    stop_time=data["stop_time"], vehicle=vehicle, maneuver=maneuver,
                    metrics=data.get("metrics"), notes=data.get("notes", ()), settings=data.get("settings"))
    result.run_count = int(data.get("runs", 1))
    return result


# -- the tasks a worker runs ----------------------------------------------------------

# The run loop reports progress between chunks of 0.5 s simulated; a run shorter than this many steps
# takes a fraction of a second, so it reports none.
PROGRESS_FROM_STEPS = 2_000


_EXECUTION_KEYS = ("initial_speed", "initial_gear", "duration", "dt", "output_rate", "method")


def check_size(vehicle, maneuver, kwargs: dict) -> None:
    """Refuse a simulation larger than the app runs (:func:`vdlab.app.limits.check_run_size`), from the
    arguments it is about to be given."""
    from vdlab.sim.simulate import check_execution

    execution, _ = check_execution(vehicle, maneuver, **{k: kwargs[k] for k in _EXECUTION_KEYS if k in kwargs})
    limits.check_run_size(execution)


class _InnerProgress:
    """Progress and size of a standard maneuver's runs: counted in the job's note, each checked.

    A standard maneuver runs one or more simulations of its own; for the time of
    the job (in the worker process, one job at a time) ``vdlab.sim.simulate.simulate``
    is wrapped to count them and to refuse one larger than the app runs
    (:func:`check_size`: a test's own values, such as a long duration, set it).
    """

    def __init__(self, report):
        self.report, self.count = report, 0

    def __enter__(self):
        import vdlab.sim.simulate as module

        self.module, self.original = module, module.simulate
        original, outer = self.original, self

        def simulate(vehicle, maneuver, **kwargs):
            outer.count += 1
            check_size(vehicle, maneuver, kwargs)
            outer.report(0.0, f"simulation {outer.count}")
            return original(vehicle, maneuver, **kwargs)

        module.simulate = simulate
        return self

    def __exit__(self, *exc):
        self.module.simulate = self.original
        return False


def _steps(maneuver, execution: dict) -> float:
    duration = execution.get("duration") or getattr(maneuver, "duration", None)
    try:
        return float(duration) / float(execution.get("dt") or 1e-3)
    except (TypeError, ValueError):
        return math.inf


def simulate_one(report, simulate, vehicle, maneuver, execution: dict):
    """One run of a maneuver object: a standard test by its runner, any other by ``simulate``."""
    from vdlab.app import specs

    if specs.is_standard(maneuver):
        ex = {k: execution[k] for k in ("dt", "output_rate") if k in execution}
        with _InnerProgress(report) as inner:
            result = maneuver.run(vehicle, **ex)
        if inner.count > 1:
            result.notes = list(result.notes) + [f"{inner.count} simulations"]
        return result
    fn = simulate if simulate is not None else default_simulate()
    check_size(vehicle, maneuver, execution)
    if _steps(maneuver, execution) < PROGRESS_FROM_STEPS:
        return fn(vehicle, maneuver, **execution)
    duration = execution.get("duration") or getattr(maneuver, "duration", None) or 1.0

    def progress(t, total=None, *_):
        report(float(t) / float(total or duration or 1.0))

    return fn(vehicle, maneuver, progress=progress, **execution)


def run_task(report, simulate, vehicle_store: dict, maneuver_spec: dict | None, execution: dict) -> dict:
    """The job of one run, in a worker: rebuild the tab's vehicle and maneuver, simulate, send back data."""
    from vdlab.app import specs

    vehicle = specs.vehicle_from_store(vehicle_store)
    maneuver = specs.build(maneuver_spec)
    return payload(simulate_one(report, simulate, vehicle, maneuver, execution))


def metric(result, channel: str, statistic: str) -> float:
    """A maneuver metric of that name, else a statistic of a channel of the run."""
    import numpy as np

    if channel in (result.metrics or {}):
        value = result.metrics[channel]
        value = value.get("value") if isinstance(value, dict) else value
        try:
            return float(value)
        except (TypeError, ValueError):
            return math.nan
    x = result.df[channel].values
    x = x[np.isfinite(x)]
    if not len(x):
        return float("nan")
    return float({"max": np.max, "min": np.min, "max |x|": lambda a: np.max(np.abs(a)),
                  "final": lambda a: a[-1], "mean": np.mean}[statistic](x))


def sweep_task(report, simulate, vehicle_store: dict, maneuver_spec: dict | None, execution: dict, path: str,
               values: list, channel: str, statistic: str) -> list:
    """A parameter sweep, in a worker: ``(value in SI, metric, stop reason)`` per value."""
    from vdlab.app import specs

    vehicle = specs.vehicle_from_store(vehicle_store)
    maneuver = specs.build(maneuver_spec)
    points = []
    for i, value in enumerate(values):
        changed = vehicle.with_changes({path: value})

        def part(fraction, note=None, i=i):
            report((i + min(max(float(fraction), 0.0), 1.0)) / len(values), note)

        result = simulate_one(part, simulate, changed, maneuver, execution)
        points.append((changed.get(path), metric(result, channel, statistic), result.stop_reason))
        report((i + 1) / len(values), f"{i + 1} of {len(values)} values")
    return points


def warm_task(report) -> float:
    """Compile (or load) the run loop in this worker (:func:`vdlab.maneuvers.warm_up.warm_up`)."""
    from vdlab.maneuvers.warm_up import warm_up

    return warm_up(report)