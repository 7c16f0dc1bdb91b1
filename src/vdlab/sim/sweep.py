"""Sensitivity sweeps: one maneuver, many variants of a vehicle, a table of metrics.

>>> df = sweep("compact_hatchback", "step_steer",
...            {"suspension.front.spring_rate": ["0.5x", "1x", "1.5x"]},
...            metrics=["max_roll"], progress=False)            # doctest: +SKIP
>>> df = sweep("compact_hatchback", "constant_radius",           # a standard test and its metric
...            {"suspension.rear.anti_roll_bar": ["0.5x", "1x", "2x"]},
...            metrics=["understeer_gradient"], progress=False)  # doctest: +SKIP
>>> vdlab.plots.plot_sweep(df, "suspension.front.spring_rate", "max_roll")  # doctest: +SKIP

Values are absolute (a number in SI or a unit string, ``"30 kN/m"``) or
relative to the vehicle's own value (``"1.25x"``). Several parameters are
combined case by case (``factorial=False``: the lists must have the same
length) or as a full factorial (every combination). An open- or closed-loop
maneuver of the full model runs its cases in batches, many per compiled call
on threads (:mod:`vdlab.sim.batch`, the single runs' results bit for bit;
``batch=False`` opts out). Other cases run in parallel
in worker processes (``concurrent.futures.ProcessPoolExecutor``; numba's
disk cache means each worker loads the compiled loop instead of compiling
it, and the parent compiles it once first), or on a Dask cluster with
``scheduler="tcp://host:port"``.

Any catalogue maneuver may be swept: a standard test (``constant_radius``,
``step_steer_response``...) runs its own series of runs for each case, and
its metrics (``understeer_gradient``...) are metrics of the sweep by name.

Errors: a bad parameter path or metric name is an :class:`InputError` before
any run (:func:`plan_sweep` checks everything); a value that makes the
vehicle invalid, or a run that raises, gives a row with status ``"failed"``
and the reason in one line while the other cases complete; a worker that
dies has its unfinished cases retried once, one at a time in fresh
single-worker pools, and a case that kills its worker again is reported
failed (rows already computed are kept).

Interrupts: with a ``journal`` file, each finished case is appended to it as
it finishes; an interrupt (KeyboardInterrupt or any exception in this
process) stops the worker processes at once, and a later sweep given the
same journal runs only the cases it lacks (:func:`finished_cases`).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from vdlab.errors import InputError, Problem, did_you_mean

__all__ = ["sweep", "plan_sweep", "run_sweep", "SweepPlan", "finished_cases", "METRICS", "resolve_values",
           "metric_value", "cases", "simulate_case", "failure_reason", "JOURNAL_NAME"]

STATUS_OK = "ok"
STATUS_FAILED = "failed"
_RELATIVE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*[x×]\s*$")


def _peak(name: str) -> Callable:
    return lambda res: float(np.max(np.abs(res[name].to_numpy()))) if len(res) else math.nan


# name -> (unit, description, function(Result) -> float)
METRICS: dict[str, tuple[str, str, Callable]] = {
    "max_yaw_rate": ("rad/s", "largest |yaw rate|", _peak("yaw_rate")),
    "max_ay": ("m/s^2", "largest |lateral acceleration|", _peak("ay")),
    "max_ax": ("m/s^2", "largest |longitudinal acceleration|", _peak("ax")),
    "max_roll": ("rad", "largest |roll angle|", _peak("roll")),
    "max_pitch": ("rad", "largest |pitch angle|", _peak("pitch")),
    "max_sideslip": ("rad", "largest |sideslip angle|", _peak("sideslip")),
    "final_speed": ("m/s", "speed at the end of the run", lambda r: float(r["speed"].iloc[-1])),
    "final_yaw_rate": ("rad/s", "yaw rate at the end of the run", lambda r: float(r["yaw_rate"].iloc[-1])),
    "final_ay": ("m/s^2", "lateral acceleration at the end of the run", lambda r: float(r["ay"].iloc[-1])),
    "final_roll": ("rad", "roll angle at the end of the run", lambda r: float(r["roll"].iloc[-1])),
    "distance": ("m", "distance travelled (x, y path length)",
                 lambda r: float(np.sum(np.hypot(np.diff(r["x"].to_numpy()), np.diff(r["y"].to_numpy()))))),
}


# -- checks and values ----------------------------------------------------------------------------------

def _parameter_paths() -> list[str]:
    from vdlab.params.schema import iter_parameters

    return [p.path for p in iter_parameters()]


def check_path(vehicle, path: str) -> str:
    """The SI unit of the parameter at ``path``; an InputError with suggestions when there is none."""
    from vdlab.params.schema import parameter

    try:
        info = parameter(path)
    except KeyError:
        hint = did_you_mean(path, _parameter_paths(), n=3) or " (see `vdlab show --json` for every path)"
        raise InputError([Problem(str(path), f"unknown parameter path {path!r}{hint}", path)],
                         source="sweep") from None
    return info.unit or "1"


def resolve_values(vehicle, path: str, values: Sequence) -> list[Any]:
    """SI values for ``path``: ``"1.25x"`` times the vehicle's value, unit strings converted, numbers as SI."""
    from vdlab.units import UnitError, to_si

    unit = check_path(vehicle, path)
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) == 0:
        raise InputError([Problem(path, f"got {values!r}, expected a non-empty list of values", values)],
                         source="sweep")
    out, problems = [], []
    for value in values:
        match = _RELATIVE.match(value) if isinstance(value, str) else None
        if match:
            base = vehicle.get(path)
            if isinstance(base, bool) or not isinstance(base, (int, float)):
                problems.append(Problem(path, f"{value!r} is relative, but the vehicle's value is {base!r} "
                                        "(expected a number); give an absolute value", value))
                continue
            out.append(float(match.group(1)) * float(base))  # relative: factor × the vehicle's value
        elif isinstance(value, bool):
            out.append(value)
        elif isinstance(value, (int, float)):
            out.append(float(value))
        elif isinstance(value, str):
            try:
                out.append(to_si(value, unit))
            except (UnitError, ValueError) as exc:
                problems.append(Problem(path, f"{value!r}: {exc} (expected a value in {unit} or a factor "
                                        "such as '1.25x')", value))
        else:
            out.append(value)
    if problems:
        raise InputError(problems, source="sweep")
    return out


def cases(resolved: Mapping[str, list], factorial: bool) -> list[dict[str, Any]]:
    """The list of changes, one dict per case (zip of the lists, or their full factorial)."""
    paths = list(resolved)
    if factorial:
        return [dict(zip(paths, combo)) for combo in itertools.product(*(resolved[p] for p in paths))]
    lengths = {p: len(v) for p, v in resolved.items()}
    if len(set(lengths.values())) > 1:
        raise InputError([Problem("parameters", f"lists of different lengths {lengths}: give lists of equal "
                                  "length, or factorial=True for every combination", lengths)], source="sweep")
    n = next(iter(lengths.values()))
    return [{p: resolved[p][i] for p in paths} for i in range(n)]


def _metric_names(metrics) -> list[tuple[str, Any]]:
    if metrics is None or isinstance(metrics, (str, bytes)) or callable(metrics):
        metrics = [metrics] if metrics is not None else []
    out, problems = [], []
    for metric in metrics:
        if callable(metric):
            out.append((getattr(metric, "__name__", "metric"), metric))
        elif isinstance(metric, str):
            out.append((metric, metric))  # built-in, max_/final_<channel> or a metric of the standard test
        else:
            problems.append(Problem("metrics", f"got {metric!r}, expected a metric name or a function "
                                    "Result -> float", metric))
    if not out and not problems:  # bad entries are named above: "no metric" is said of an empty list only
        problems.append(Problem("metrics", "got no metric, expected at least one (e.g. 'max_yaw_rate')"))
    if problems:
        raise InputError(problems, source="sweep")
    return out


def check_metric_name(name: str, maneuver_metrics=()) -> None:
    """InputError (with suggestions and the valid names) unless ``name`` is a metric of the standard test
    (``maneuver_metrics``, its declared :class:`~vdlab.maneuvers.Metric` names), a built-in metric
    (:data:`METRICS`) or ``max_``/``min_``/``final_``/``mean_`` + a channel name."""
    from vdlab.sim.channels import CHANNEL_NAMES

    if name in maneuver_metrics or name in METRICS:
        return
    head, _, channel = name.partition("_")
    if head in STATISTICS and channel in CHANNEL_NAMES:
        return
    known = list(maneuver_metrics) + list(METRICS) + [f"max_{c}" for c in CHANNEL_NAMES]
    hint = did_you_mean(name, known, n=3)
    test = f"the metrics of the test: {', '.join(maneuver_metrics)}; " if maneuver_metrics else ""
    raise InputError([Problem("metrics", f"unknown metric {name!r}{hint}; valid: {test}built-in: "
                              f"{', '.join(METRICS)}; or max_/min_/final_/mean_ + a channel name (e.g. max_roll_rate)",
                              name)], source="sweep")


STATISTICS = ("max", "min", "final", "mean")


def metric_value(result, metric) -> float:
    """The value of one metric on a Result (a name or a callable). A metric of a standard test
    (``result.metrics``) comes before a built-in of the same name: the test defines it (``max_ay`` of a
    steady-state circle is the largest *steady* lateral acceleration)."""
    if callable(metric):
        return float(metric(result))
    if metric in result.metrics:
        return float(result.metrics[metric])
    if metric in METRICS:
        return METRICS[metric][2](result)
    head, _, channel = metric.partition("_")
    column = result[channel].to_numpy()
    if head == "max":
        return float(np.max(np.abs(column)))  # peak magnitude
    if head == "min":
        return float(np.min(column))
    if head == "mean":
        return float(np.mean(column))
    return float(column[-1])


def failure_reason(exc: BaseException, limit: int = 500) -> str:
    """One line for a failed case: the problems of an InputError, else the exception's type and message;
    never longer than ``limit`` characters (a message quoting a large object is cut)."""
    if isinstance(exc, InputError):
        text = "; ".join(str(p) for p in exc.problems) or str(exc)
        text = f"{exc.source}: {text}" if exc.source else text
    else:
        text = f"{type(exc).__name__}: {exc}"
    text = " ".join(text.split())  # one line
    return text if len(text) <= limit else text[:limit] + "…"


# -- one case -------------------------------------------------------------------------------------------

def is_standard(maneuver) -> bool:
    """Whether ``maneuver`` is a standard test (it runs itself: ``maneuver.run(vehicle, dt, ...)``)."""
    from vdlab.maneuvers.standard.common import StandardManeuver

    return isinstance(maneuver, StandardManeuver)


@dataclass(frozen=True)
class StandardTest:
    """A standard test as it travels to a worker process: its name and characteristic values (SI). (The
    catalogue entry a StandardManeuver holds has functions made inside ``declare``, which do not pickle.)"""

    name: str
    values: dict

    def maneuver(self):
        from dataclasses import replace

        from vdlab.maneuvers import get

        return replace(get(self.name), values=dict(self.values))


def simulate_case(vehicle, maneuver, model: str, execution: dict):
    """One run of a sweep, a comparison or the app's sensitivity screen: a standard test runs itself
    (its series of runs and its metrics); any other maneuver is simulated with ``model``."""
    if isinstance(maneuver, StandardTest):
        maneuver = maneuver.maneuver()
    if is_standard(maneuver):
        return maneuver.run(vehicle, **execution)
    from vdlab.sim.ladder import simulate_model

    return simulate_model(model, vehicle, maneuver, **execution)


def run_case(vehicle, changes: dict, maneuver, metrics: list, model: str, execution: dict) -> dict:
    """Run one case; never raises for a bad case (status 'failed' and the reason, one line)."""
    row: dict[str, Any] = {"status": STATUS_OK, "reason": "", "stop_reason": ""}
    try:
        variant = vehicle.with_changes(changes)
        result = simulate_case(variant, maneuver, model, execution)
        row["stop_reason"] = result.stop_reason
        for name, metric in metrics:
            row[name] = metric_value(result, metric)
    except Exception as exc:  # noqa: BLE001 - a failed case is a row, never the end of the sweep
        row.update(status=STATUS_FAILED, reason=failure_reason(exc))
    return row


# -- the plan: every check before any run --------------------------------------------------------------

STANDARD_EXECUTION = ("dt", "output_rate", "method")  # what a standard test takes besides its own values


@dataclass(frozen=True)
class SweepPlan:
    """A checked sweep: the base vehicle, the maneuver, the cases, the metrics and the run settings.

    ``key`` identifies the sweep (vehicle data, maneuver, cases, metrics, model, execution): a journal
    written by a sweep with the same key holds cases of this one.
    """

    base: Any
    maneuver: Any
    paths: list
    todo: list
    named: list
    model: str
    execution: dict
    units: dict
    key: str

    @property
    def args(self) -> tuple:
        """What each case runs with; a standard test by name and values, so that it pickles."""
        maneuver = StandardTest(self.maneuver.name, dict(self.maneuver.values)) if is_standard(self.maneuver) \
            else self.maneuver
        return self.base, maneuver, self.named, self.model, self.execution


def plan_sweep(vehicle, maneuver, parameters: Mapping[str, Sequence], metrics=("max_yaw_rate",),
               factorial: bool = False, model: str = "full", workers: int | None = None,
               scheduler: str | None = None, **execution) -> SweepPlan:
    """Check everything a sweep needs and list its cases; an InputError with every problem found.

    Arguments as :func:`sweep`. Nothing runs here.
    """
    from vdlab.maneuvers import resolve
    from vdlab.params.schema import parameter
    from vdlab.sim import simulate as sim
    from vdlab.sim.ladder import check_model

    check_model(model)
    base = sim._vehicle(vehicle)
    maneuver = maneuver if is_standard(maneuver) else resolve(maneuver)
    if not isinstance(parameters, Mapping) or not parameters:
        raise InputError([Problem("parameters", f"got {type(parameters).__name__}, expected a dict of path -> "
                                  "list of values", None)], source="sweep")
    problems, resolved = [], {}
    for path, values in parameters.items():
        try:
            resolved[path] = resolve_values(base, path, values)
        except InputError as exc:
            problems += exc.problems
    named = _metric_names(metrics)
    test_metrics = [mt.name for mt in maneuver.entry.metrics] if is_standard(maneuver) else []
    for _name, metric in named:
        if isinstance(metric, str):
            try:
                check_metric_name(metric, test_metrics)
            except InputError as exc:
                problems += exc.problems
    if is_standard(maneuver):
        if model != "full":
            problems.append(Problem("model", f"{maneuver.name} is a standard test: it runs the full model "
                                    f"(got {model!r})", model))
        problems += [Problem(key, f"{maneuver.name} is a standard test: it takes its speeds and durations from "
                             f"its characteristic values; of the execution data only "
                             f"{', '.join(STANDARD_EXECUTION)} apply", value)
                     for key, value in execution.items() if key not in STANDARD_EXECUTION]
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        problems.append(Problem("workers", f"got {workers!r}, expected a whole number of at least 1", workers))
    if scheduler is not None and not (isinstance(scheduler, str) and "://" in scheduler):
        problems.append(Problem("scheduler", f"got {scheduler!r}, expected an address such as 'tcp://host:8786'",
                                scheduler))
    if problems:
        raise InputError(problems, source="sweep")
    todo = cases(resolved, factorial)
    units = {p: parameter(p).unit or "1" for p in resolved}
    declared = {mt.name: mt.unit for mt in maneuver.entry.metrics} if is_standard(maneuver) else {}
    for name, _metric in named:
        unit = declared.get(name) or (METRICS[name][0] if name in METRICS else None)
        if unit is not None:
            units[name] = unit
    execution = dict(execution)
    key = _sweep_key(base, maneuver, todo, named, model, execution)
    return SweepPlan(base, maneuver, list(resolved), todo, named, model, execution, units, key)


def _sweep_key(base, maneuver, todo, named, model, execution) -> str:
    """A digest of everything that makes the sweep's results what they are."""
    import hashlib
    import pickle

    if is_standard(maneuver):
        what = ["standard", maneuver.name, maneuver.values]
    else:  # the maneuver object itself: its signals, speeds and duration (pickled, as for the workers)
        what = ["maneuver", hashlib.sha256(pickle.dumps(maneuver)).hexdigest()]
    text = json.dumps([base.name, base.flat(), what, todo, [n for n, _m in named], model, execution],
                      sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


# -- the journal: finished cases, kept as they finish --------------------------------------------------

JOURNAL_NAME = "cases.jsonl"


def finished_cases(journal, plan: SweepPlan) -> dict[int, dict] | None:
    """The cases of ``plan`` a journal holds (case index -> row; failed cases left out, they run again),
    ``{}`` when there is no journal, None when the journal belongs to another sweep (or is not one)."""
    from pathlib import Path

    path = Path(journal)
    if not path.is_file():
        return {}
    rows: dict[int, dict] = {}
    try:
        with path.open(encoding="utf-8") as f:
            head = json.loads(f.readline() or "null")
            if not isinstance(head, dict) or head.get("sweep") != plan.key:
                return None
            for line in f:
                try:
                    entry = json.loads(line)
                    case, row = int(entry["case"]), dict(entry["row"])
                except (ValueError, KeyError, TypeError):
                    continue  # a line cut by a crash: that case runs again
                if 0 <= case < len(plan.todo) and row.get("status") == STATUS_OK:
                    rows[case] = row
                else:
                    rows.pop(case, None)
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return rows


class _Journal:
    """Appends each finished case to the journal file at once (one JSON line, flushed)."""

    def __init__(self, path, plan: SweepPlan):
        from pathlib import Path

        self.path = Path(path) if path is not None else None
        self._file = None
        if self.path is not None:
            fresh = not self.path.is_file()
            self._file = self.path.open("w" if fresh else "a", encoding="utf-8")
            if fresh:
                self._write({"sweep": plan.key, "cases": len(plan.todo), "parameters": plan.paths})

    def _write(self, entry: dict) -> None:
        self._file.write(json.dumps(entry, default=repr) + "\n")
        self._file.flush()

    def add(self, case: int, row: dict) -> None:
        if self._file is not None:
            self._write({"case": case, "row": row})

    def close(self) -> None:
        if self._file is not None:
            self._file.close()


# -- the sweep ------------------------------------------------------------------------------------------

def sweep(vehicle, maneuver, parameters: Mapping[str, Sequence], metrics=("max_yaw_rate",), factorial: bool = False,
          workers: int | None = None, scheduler: str | None = None, progress: bool = True, model: str = "full",
          journal=None, batch: bool = True, **execution) -> pd.DataFrame:
    """Run ``maneuver`` for each variant of ``vehicle`` and tabulate ``metrics``.

    Parameters
    ----------
    vehicle : Vehicle, str or path
        The base vehicle (library name, file or Vehicle).
    maneuver : maneuver, str or path
        As :func:`vdlab.sim.simulate.simulate`, or a standard test of the catalogue (its name, or
        ``vdlab.maneuvers.get(name, **values)`` for other characteristic values), which runs itself.
    parameters : dict path -> list
        Values per dotted parameter path: SI numbers, unit strings (``"30 kN/m"``) or
        factors of the vehicle's value (``"1.25x"``).
    metrics : list of str or callables
        Built-in names (:data:`METRICS`), ``max_/min_/final_/mean_<channel>`` (max = peak
        magnitude), the metrics of a standard test by name (``understeer_gradient``; see
        ``vdlab maneuvers show NAME``), or functions ``Result -> float`` (module-level, so that
        worker processes can import them).
    factorial : bool
        False: the i-th values of every list form case i; True: every combination.
    workers : int, optional
        Worker processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        ``"tcp://host:port"`` of a Dask scheduler (needs ``dask[distributed]``).
    progress : bool
        Show a progress bar.
    model : str
        ``"full"`` (default) or a simpler model of :func:`vdlab.sim.ladder.simulate_model`
        (a standard test runs the full model).
    journal : path, optional
        A file that receives each finished case as it finishes (JSON lines). Given the journal of an
        interrupted run of the same sweep, the cases it holds are not run again (failed ones are).
    batch : bool
        True (default): an open- or closed-loop maneuver of the full model runs its cases in batches,
        many cases in one compiled call on ``workers`` threads (:mod:`vdlab.sim.batch`; the results are
        those of single runs, bit for bit). False: every case is its own run in a worker process (the
        path of standard tests and simple models).
    **execution
        Execution data passed to the run (``duration``, ``dt``, ``initial_speed``...; a standard
        test takes ``dt``, ``output_rate`` and ``method`` only).

    Returns
    -------
    pandas.DataFrame
        One row per case: the parameter values (SI), each metric, ``stop_reason``,
        ``status`` ("ok"/"failed") and ``reason`` (one line); ``attrs`` holds ``parameters``,
        ``metrics`` and ``units``. Draw it with :func:`vdlab.plots.plot_sweep`.
    """
    plan = plan_sweep(vehicle, maneuver, parameters, metrics, factorial, model, workers, scheduler, **execution)
    return run_sweep(plan, workers=workers, scheduler=scheduler, progress=progress, journal=journal, batch=batch)


def run_sweep(plan: SweepPlan, workers: int | None = None, scheduler: str | None = None, progress: bool = True,
              journal=None, batch: bool = True) -> pd.DataFrame:
    """Run the cases of a checked plan (:func:`plan_sweep`) and tabulate them (see :func:`sweep`)."""
    from vdlab.sim import batch as batches

    if not isinstance(batch, bool):
        raise InputError([Problem("batch", f"got {batch!r}, expected True or False", batch)], source="sweep")
    batch = batch and batches.sweep_batchable(plan.maneuver, plan.model, plan.execution)
    done = {} if journal is None else finished_cases(journal, plan)
    if done is None:
        raise InputError([Problem("journal", f"{journal} is not the journal of this sweep (another vehicle, "
                                  "maneuver, cases or metrics): give another file, or remove it to start again",
                                  str(journal))], source="sweep")
    log = _Journal(journal, plan)
    try:
        rows: list[dict | None] = [done.get(i) for i in range(len(plan.todo))]
        if scheduler is not None:
            _run_dask(scheduler, plan, rows, log, progress, batch)
        else:
            _run_local(plan, rows, log, workers or os.cpu_count() or 1, progress, batch)
    finally:
        log.close()
    return _table(plan, rows)


def _table(plan: SweepPlan, rows) -> pd.DataFrame:
    metric_names = [n for n, _m in plan.named]
    records = []
    for changes, row in zip(plan.todo, rows):
        rec = dict(changes)
        for name in metric_names:
            rec[name] = row.get(name, math.nan)
        rec.update(stop_reason=row.get("stop_reason", ""), status=row["status"], reason=row["reason"])
        records.append(rec)
    frame = pd.DataFrame.from_records(records, columns=plan.paths + metric_names + ["stop_reason", "status", "reason"])
    frame.index.name = "case"
    frame.attrs.update(parameters=list(plan.paths), metrics=metric_names, units=dict(plan.units))
    return frame


# -- back ends ------------------------------------------------------------------------------------------

def _bar(total: int, enabled: bool, label: str):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                    disable=not enabled, transient=False)


def _failed(reason: str) -> dict:
    return {"status": STATUS_FAILED, "reason": reason, "stop_reason": ""}


def _warm_up(plan: SweepPlan) -> None:
    """Compile (or load) the run loop once in this process before the workers start; bad execution
    data shows here as an InputError, before any case runs."""
    from vdlab.sim.ladder import simulate_model

    try:
        if is_standard(plan.maneuver):  # a standard test's runs are open- or closed-loop runs of the full model
            simulate_model("full", plan.base, "step_steer", duration=0.01)
        else:
            simulate_model(plan.model, plan.base, plan.maneuver, **{**plan.execution, "duration": 0.01})
    except InputError:
        raise
    except Exception:  # noqa: BLE001 - a case will report it
        pass


def _worker_signals() -> None:
    """In a worker process: Ctrl-C is the parent's to handle (it stops the workers), SIGTERM ends at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End a pool's worker processes now (an interrupt): queued cases are dropped, running ones killed."""
    pool.shutdown(wait=False, cancel_futures=True)
    # ProcessPoolExecutor has no public way to end running workers before Python 3.14's terminate_workers
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        process.terminate()
    for process in list(processes.values()):
        process.join(timeout=2.0)


def _run_local(plan: SweepPlan, rows: list, log: _Journal, workers: int, progress: bool, batch: bool = False) -> None:
    base, maneuver, named, model, execution = plan.args
    todo = [i for i, row in enumerate(rows) if row is None]
    n = len(rows)

    def finish(i: int, row: dict, bar, task) -> None:
        rows[i] = row
        log.add(i, row)
        bar.advance(task)

    if batch:  # many cases per compiled call, on threads (vdlab.sim.batch)
        from vdlab.sim.batch import run_sweep_cases

        with _bar(n, progress, "sweep") as bar:
            task = bar.add_task("sweep", total=n, completed=n - len(todo))
            run_sweep_cases(plan, todo, workers, lambda i, row: finish(i, row, bar, task))
        return

    if workers == 1 or len(todo) <= 1:
        with _bar(n, progress, "sweep") as bar:
            task = bar.add_task("sweep", total=n, completed=n - len(todo))
            for i in todo:
                finish(i, run_case(base, plan.todo[i], maneuver, named, model, execution), bar, task)
        return
    _warm_up(plan)
    with _bar(n, progress, "sweep") as bar:
        task = bar.add_task("sweep", total=n, completed=n - len(todo))
        pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), initializer=_worker_signals)
        try:
            futures = {pool.submit(run_case, base, plan.todo[i], maneuver, named, model, execution): i
                       for i in todo}
            try:
                for future in as_completed(futures):
                    i = futures[future]
                    try:
                        row = future.result()
                    except BrokenProcessPool:
                        continue  # retried below
                    except Exception as exc:  # noqa: BLE001 - e.g. a metric function that cannot be pickled
                        row = _failed(failure_reason(exc))
                    finish(i, row, bar, task)
            except BrokenProcessPool:
                pass
        except BaseException:  # an interrupt: the finished cases are in the journal; stop the rest now
            _stop_workers(pool)
            raise
        pool.shutdown(wait=True)
        # cases lost with a dead worker: once more, one at a time, so a case that kills its worker
        # again is the one reported and the others complete
        pool = None
        try:
            for i in [k for k in todo if rows[k] is None]:
                if pool is None:
                    pool = ProcessPoolExecutor(max_workers=1, initializer=_worker_signals)
                try:
                    row = pool.submit(run_case, base, plan.todo[i], maneuver, named, model, execution).result()
                except BrokenProcessPool:
                    row = _failed("the worker process died running this case, twice (killed, out of memory "
                                  "or crashed)")
                    pool.shutdown(wait=True)
                    pool = None
                except Exception as exc:  # noqa: BLE001
                    row = _failed(failure_reason(exc))
                finish(i, row, bar, task)
        except BaseException:
            if pool is not None:
                _stop_workers(pool)
                pool = None
            raise
        finally:
            if pool is not None:
                pool.shutdown(wait=True)


def _run_dask(scheduler: str, plan: SweepPlan, rows: list, log: _Journal, progress: bool, batch: bool = False) -> None:
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:
        raise InputError([Problem("scheduler", "running on a cluster needs dask.distributed: "
                                  "pip install 'vdlab[cluster]'", scheduler)], source="sweep") from None
    base, maneuver, named, model, execution = plan.args
    todo = [i for i, row in enumerate(rows) if row is None]
    n = len(rows)
    try:
        client = Client(scheduler, timeout=10)
    except (OSError, TimeoutError) as exc:
        raise InputError([Problem("scheduler", f"cannot reach the Dask scheduler at {scheduler!r}: {exc}",
                                  scheduler)], source="sweep") from None
    try:
        k = len(todo)
        if batch:  # a task per chunk of cases, each run as one batch on its worker's one thread
            from vdlab.sim.batch import CASES_PER_THREAD, sweep_chunk

            threads = max(1, sum(client.nthreads().values()))  # spread the cases over every worker thread
            size = max(1, min(CASES_PER_THREAD, math.ceil(k / threads)))
            parts = [todo[j:j + size] for j in range(0, k, size)]
            futures = client.map(sweep_chunk, [base] * len(parts), [[plan.todo[i] for i in p] for p in parts],
                                 [maneuver] * len(parts), [named] * len(parts), [execution] * len(parts),
                                 [1] * len(parts), pure=False)
        else:
            parts = [[i] for i in todo]
            futures = client.map(run_case, [base] * k, [plan.todo[i] for i in todo], [maneuver] * k, [named] * k,
                                 [model] * k, [execution] * k, pure=False)
        index = {f.key: p for p, f in zip(parts, futures)}
        with _bar(n, progress, "sweep (dask)") as bar:
            task = bar.add_task("sweep", total=n, completed=n - k)
            for future in dask_completed(futures):
                part = index[future.key]
                try:
                    result = future.result()
                    got = result if batch else [result]
                except Exception as exc:  # noqa: BLE001 - a lost worker (KilledWorker) or a pickling error
                    got = [_failed(failure_reason(exc))] * len(part)
                for i, row in zip(part, got):
                    rows[i] = row
                    log.add(i, row)
                    bar.advance(task)
    finally:
        client.close()
