"""Many runs of one maneuver in one compiled call: the batch path of sweeps, screens and assignments.

A sweep of vehicle variants through one open- or closed-loop maneuver spends
most of a run in Python when each case is its own :func:`vdlab.simulate`
call in its own process. Here Python does each case's set-up as
:func:`vdlab.sim.simulate.prepare_run` does it for a single run (the very same
function: vehicle variant, checks, packing, input table, equilibrium; the
input tables shared between cases are sampled once), packs the cases into
stacked arrays (``P`` ``[cases, N_PARAMS]``, ``tire_p`` ``[cases, 4,
TIRE_NPAR]``, the tables zero-padded to the longest: each case's offsets in
its own ``P`` point into its own row) and calls one compiled kernel,
:func:`run_batch`, whose parallel range (numba ``prange``, ``parallel=True``)
spreads the cases over threads. Each case calls the run loop itself
(:func:`vdlab.sim.loop.run_loop`) with its own buffers, in chunks of
``CHUNK_ROWS`` output rows (a chunked run records exactly as an unchunked
one), and keeps only the channels asked for: the metrics' channels, or all.
Every channel of a case equals the single run's bit for bit (a test compares
them with ``np.array_equal``).

Cases whose arrays differ in shape (closed-loop paths of other lengths,
another road) go to separate calls of the kernel, one per group. Standard
tests run their own series of runs and keep the per-case path
(:func:`batchable` says which maneuvers the batch takes).

Threads: :func:`set_threads` (``workers`` of a sweep) sets numba's thread
count, at most ``numba.config.NUMBA_NUM_THREADS`` (the cores).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
from numba import prange

from vdlab.jit import jit
from vdlab.model.state import N_STATE
from vdlab.sim.channels import N_CHANNELS
from vdlab.sim.loop import N_STOP_FLAGS, SF_STANDSTILL, SF_TOTAL_STEPS, STOP_RUNNING, run_loop

__all__ = ["run_batch", "batchable", "prepare_cases", "prepare_vehicles", "run_cases", "results", "BatchOutput",
           "CaseSetup", "set_threads", "channels_of_metrics", "metric_values", "sweep_rows", "sweep_chunk",
           "run_sweep_cases", "sweep_batchable", "CHUNK_ROWS"]

CHUNK_ROWS = 32  # output rows per call of the run loop inside a case (its scratch rows, one case's working set)


@jit(parallel=True, nrt=True)
def run_batch(x, P, tire_model, tire_p, tables, road, inputs, input_index, input_dt, dt, total_steps,
              record_every, standstill, keep, out, rows, codes, run_data, drv, paths, profiles, path_index,
              control, A, w, d, c, multistep):
    """Run every case of a batch to its end, the cases spread over numba's threads.

    Per case i: x[i] float64[N_STATE] start state (updated in place); P[i], tire_model[i], tire_p[i],
    tables[i]: its VehicleModel arrays (tables zero-padded); road: the packed road tuple of every case;
    inputs[input_index[i]] its input table float64[N_INPUTS, n] sampled every ``input_dt`` [s]; dt [s];
    total_steps: steps of the whole run; record_every: steps per output row; standstill: 1.0 to stop at
    standstill; keep int64[k]: the channels kept, out float64[cases, rows, k] (rows[i] written);
    codes[i]: the stop code; run_data[i] float64[N_RUN_DATA] (start values in, final out); drv[i],
    paths[path_index[i]], profiles[path_index[i]], control[i]: the driver arrays
    (:mod:`vdlab.sim.loop`); A, w, d, c, multistep: the method as for ``run_loop``.
    """
    n = x.shape[0]
    for i in prange(n):
        scratch = np.zeros((CHUNK_ROWS + 1, N_CHANNELS))  # a chunk's rows and an early stop's last row
        flags = np.zeros(N_STOP_FLAGS)
        flags[SF_STANDSTILL] = standstill
        flags[SF_TOTAL_STEPS] = total_steps
        history = np.zeros((2, N_STATE))
        xi = x[i]
        rd = run_data[i]
        table = inputs[input_index[i]]
        path = paths[path_index[i]]
        prof = profiles[path_index[i]]
        row = 0
        code = STOP_RUNNING
        while code == STOP_RUNNING:
            written, code, _steps = run_loop(xi, P[i], tire_model[i], tire_p[i], tables[i], road, table, input_dt,
                                             dt, CHUNK_ROWS * record_every, record_every, scratch, 0, flags, rd,
                                             drv[i], path, prof, control[i], A, w, d, c, multistep, history)
            for r in range(written):
                if row < out.shape[1]:
                    for j in range(keep.shape[0]):
                        out[i, row, j] = scratch[r, keep[j]]
                    row += 1
        rows[i] = row
        codes[i] = code


def set_threads(workers: int | None) -> int:
    """Numba's thread count for the batch kernel: ``workers`` (None: every core), at most the cores numba
    started with. Returns the count set."""
    import numba

    most = numba.config.NUMBA_NUM_THREADS
    count = most if workers is None else max(1, min(int(workers), most))
    numba.set_num_threads(count)
    return count


def batchable(maneuver, model: str = "full") -> bool:
    """Whether the batch path runs ``maneuver``: an open- or closed-loop maneuver of the full model (a
    standard test runs its own series of runs; the simple models are not the compiled loop)."""
    from vdlab.maneuvers import ClosedLoop, OpenLoop

    return model == "full" and isinstance(maneuver, (OpenLoop, ClosedLoop))


@dataclass
class CaseSetup:
    """One prepared case: the single run's set-up (:class:`vdlab.sim.simulate.RunSetup`) and the arrays its
    loop starts from."""

    run: Any  # RunSetup
    road: tuple  # the packed road the loop uses
    driver: Any  # DriverArrays (the open-loop set when the run has none)
    run_data: np.ndarray  # at t = 0 (the kernel runs on a copy)


def prepare_cases(base, changes: Sequence[dict], maneuver, execution: dict) -> list:
    """Each case's set-up, or the one-line reason it failed (a str): the variant ``base.with_changes``, the
    single run's set-up with the input tables shared, and the step's stability check of
    :func:`vdlab.sim.loop.simulate_arrays`."""
    return _prepare_all([lambda change=change: base.with_changes(change) for change in changes], maneuver,
                        execution)


def prepare_vehicles(vehicles: Sequence, maneuver, execution: dict) -> list:
    """:func:`prepare_cases` for a list of vehicles (e.g. every student's variant of an assignment)."""
    return _prepare_all([lambda vehicle=vehicle: vehicle for vehicle in vehicles], maneuver, execution)


def _prepare_all(makers: list, maneuver, execution: dict) -> list:
    from vdlab.sim import stability
    from vdlab.sim.loop import open_loop_driver, start_run_data
    from vdlab.sim.simulate import prepare_run
    from vdlab.sim.sweep import failure_reason

    tables: dict = {}
    out: list = []
    for make in makers:
        try:
            vehicle = make()
            setup = prepare_run(vehicle, maneuver, input_tables=tables, **execution)
            road = setup.model.road if setup.road is None else setup.road
            driver = open_loop_driver() if setup.driver is None else setup.driver
            inputs = np.ascontiguousarray(setup.table, dtype=float)
            problem = stability.check_step(setup.model, setup.x0, inputs[:, 0], setup.ex["dt"], setup.ex["method"],
                                           road=road)
            if problem is not None:
                from vdlab.errors import InputError

                raise InputError([problem], source="simulate")
            out.append(CaseSetup(setup, road, driver, start_run_data(driver)))
        except Exception as exc:  # noqa: BLE001 - a failed case is a row, never the end of the batch
            out.append(failure_reason(exc))
    return out


@dataclass
class BatchOutput:
    """What the kernel gives back for the cases of one call: per case the rows written, the kept channels
    ``channels[i, :rows[i]]``, the stop reason and time."""

    keep: np.ndarray  # channel indices kept
    channels: np.ndarray  # float64[cases, rows, len(keep)]
    rows: np.ndarray
    reasons: list
    stop_times: list


def _same(a, b) -> bool:
    """Whether two arrays or tuples of arrays are equal in shape and value (a group shares them)."""
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a.shape == b.shape and np.array_equal(a, b)


def _unique(arrays: list) -> tuple[np.ndarray, np.ndarray]:
    """The distinct arrays of a list (equal shapes) stacked, and each entry's index into the stack."""
    stack, index = [], np.zeros(len(arrays), dtype=np.int64)
    for i, a in enumerate(arrays):
        for j, s in enumerate(stack):
            if s is a or _same(s, a):
                index[i] = j
                break
        else:
            index[i] = len(stack)
            stack.append(a)
    return np.ascontiguousarray(np.stack(stack)), index


def _unique_pairs(pairs: list) -> tuple[list, np.ndarray]:
    """The distinct (path, profile) pairs of a list, and each entry's index into them."""
    distinct, index = [], np.zeros(len(pairs), dtype=np.int64)
    for i, pair in enumerate(pairs):
        for j, known in enumerate(distinct):
            if _same(known, pair):
                index[i] = j
                break
        else:
            index[i] = len(distinct)
            distinct.append(pair)
    return distinct, index


def _groups(setups: list[CaseSetup]) -> list[list[int]]:
    """Case indices in groups that share one kernel call: the same road and execution data (step, method,
    duration, output rate), and equal shapes of the input table, the path and the speed profile."""
    def shape(s: CaseSetup) -> tuple:
        ex = s.run.ex
        return (s.run.table.shape, s.run.input_dt, s.driver.path.shape, s.driver.profile.shape, ex["dt"],
                ex["method"], ex["duration"], ex["output_rate"])

    groups: list[tuple[CaseSetup, list[int]]] = []
    for i, s in enumerate(setups):
        for first, members in groups:
            if shape(first) == shape(s) and _same(first.road, s.road):
                members.append(i)
                break
        else:
            groups.append((s, [i]))
    return [members for _s, members in groups]


def run_cases(setups: list[CaseSetup], keep: Sequence[int] | None = None, stop_on_standstill: bool = False) \
        -> BatchOutput:
    """Run prepared cases (:func:`prepare_cases`) in the batch kernel, a call per group of cases that share
    their arrays' shapes and execution data, and keep the channels ``keep`` (indices of the registry; None:
    every channel) at each run's output rate."""
    from vdlab.sim.loop import run_stop

    keep = np.arange(N_CHANNELS, dtype=np.int64) if keep is None else np.asarray(keep, dtype=np.int64)
    n = len(setups)
    most = max(_sizes(s.run.ex)[2] for s in setups)
    channels = np.zeros((n, most, keep.size))
    rows = np.zeros(n, dtype=np.int64)
    codes = np.zeros(n, dtype=np.int64)
    final: list = [None] * n  # each case's run data at its end
    for group in _groups(setups):
        _run_group([setups[i] for i in group], group, keep, stop_on_standstill, channels, rows, codes, final)
    reasons, stop_times = [], []
    for i, s in enumerate(setups):
        reason, t_stop = run_stop(int(codes[i]), final[i], s.driver, s.run.model, s.run.x0,
                                  np.ascontiguousarray(s.run.table, dtype=float), s.run.ex["dt"], s.road)
        reasons.append(reason)
        stop_times.append(t_stop)
    return BatchOutput(keep, channels, rows, reasons, stop_times)


def _sizes(ex) -> tuple[int, int, int]:
    """Steps of the run, steps per output row and output rows, as :func:`vdlab.sim.loop.simulate_arrays`
    counts them."""
    total = int(round(ex["duration"] / ex["dt"]))
    record_every = max(1, int(round(1.0 / (ex["output_rate"] * ex["dt"]))))
    return total, record_every, total // record_every + 1


def _run_group(cases: list[CaseSetup], group: list[int], keep, stop_on_standstill, channels, rows, codes, final):
    """One kernel call for a group of cases (:func:`_groups`, case indices ``group``): their rows, row counts,
    stop codes and final run data go to ``channels``, ``rows``, ``codes`` and ``final`` at those indices."""
    from vdlab.model.contact import pack_road
    from vdlab.sim.integrators import MULTISTEP, TABLEAUS

    ex = cases[0].run.ex
    dt, method = ex["dt"], ex["method"]
    total, record_every, n_rows = _sizes(ex)
    multistep = 3 if method in MULTISTEP else 0
    A, w, d, c = TABLEAUS[MULTISTEP.get(method, method)].arrays()
    models = [s.run.model for s in cases]
    longest = max(m.tables.size for m in models)
    tables = np.zeros((len(cases), longest))  # zero-padded: each case's offsets point into its own row
    for k, m in enumerate(models):
        tables[k, :m.tables.size] = m.tables
    inputs, input_index = _unique([np.ascontiguousarray(s.run.table, dtype=float) for s in cases])
    pairs, path_index = _unique_pairs([(s.driver.path, s.driver.profile) for s in cases])
    paths = np.ascontiguousarray(np.stack([p for p, _q in pairs]))
    profiles = np.ascontiguousarray(np.stack([q for _p, q in pairs]))
    # copies: the kernel updates the state and run data in place, the set-ups stay as prepared
    xg = np.ascontiguousarray(np.stack([s.run.x0 for s in cases]), dtype=float)
    run_data = np.ascontiguousarray(np.stack([s.run_data for s in cases]))
    out = np.zeros((len(cases), n_rows, keep.size))
    rows_g = np.zeros(len(cases), dtype=np.int64)
    codes_g = np.zeros(len(cases), dtype=np.int64)
    # read-only, the one signature warm_up compiles: a set-up sent to a worker process comes back from pickle
    # with writeable arrays, and the kernel would compile a second signature there (a minute or two)
    road = pack_road(cases[0].road)
    run_batch(xg, np.ascontiguousarray(np.stack([m.P for m in models])),
              np.ascontiguousarray(np.stack([m.tire_model for m in models])),
              np.ascontiguousarray(np.stack([m.tire_p for m in models])), tables, road, inputs,
              input_index, float(cases[0].run.input_dt), float(dt), float(total), record_every,
              1.0 if stop_on_standstill else 0.0, keep, out, rows_g, codes_g, run_data,
              np.ascontiguousarray(np.stack([s.driver.record for s in cases])), paths, profiles, path_index,
              np.ascontiguousarray(np.stack([s.driver.control for s in cases])), A, w, d, c, multistep)
    for k, i in enumerate(group):
        channels[i, :n_rows], rows[i], codes[i], final[i] = out[k], rows_g[k], codes_g[k], run_data[k]


# -- metrics from the channel arrays --------------------------------------------------------------------

def _vector_metric(name) -> tuple[str, int] | None:
    """(statistic, channel index) of a metric name that is a statistic of one channel (``max_roll``,
    ``final_speed``: the built-ins of that form compute exactly this), else None."""
    from vdlab.sim.channels import CHANNEL_NAMES
    from vdlab.sim.sweep import STATISTICS

    if not isinstance(name, str):
        return None
    head, _, channel = name.partition("_")
    if head in STATISTICS and channel in CHANNEL_NAMES:
        return head, list(CHANNEL_NAMES).index(channel)
    return None


def channels_of_metrics(metrics: list) -> list[int] | None:
    """The channel indices the metrics read, when every one is a statistic of a channel; None when one
    needs the whole Result (a function, or a built-in such as ``distance``)."""
    needed = []
    for _name, metric in metrics:
        found = _vector_metric(metric)
        if found is None:
            return None
        if found[1] not in needed:
            needed.append(found[1])
    return needed


def metric_values(out: BatchOutput, i: int, metrics: list, result_of: Callable[[], Any]) -> dict:
    """The metrics of case i as :func:`vdlab.sim.sweep.metric_value` gives them on its Result
    (``result_of()`` builds that Result, for a metric that needs it)."""
    from vdlab.sim.sweep import metric_value

    values = {}
    n = int(out.rows[i])
    keep = list(out.keep)
    result = None
    for name, metric in metrics:
        found = _vector_metric(metric)
        if found is not None and found[1] in keep and n > 0:
            column = np.ascontiguousarray(out.channels[i, :n, keep.index(found[1])])
            head = found[0]
            if head == "max":
                value = float(np.max(np.abs(column)))  # peak magnitude
            elif head == "min":
                value = float(np.min(column))
            elif head == "mean":
                value = float(np.mean(column))
            else:
                value = float(column[-1])
        else:
            result = result_of() if result is None else result
            value = metric_value(result, metric)
        values[name] = value
    return values


def result_of(setup: CaseSetup, channels: np.ndarray, reason: str, stop_time: float, stop_on_standstill=False):
    """The :class:`~vdlab.sim.result.Result` of a case from its full channel rows, as :func:`vdlab.simulate`
    builds it."""
    from vdlab.sim.result import Result
    from vdlab.sim.stability import range_warnings

    run = setup.run
    result = Result(channels, stop_reason=reason, stop_time=stop_time, vehicle=run.vehicle, maneuver=run.maneuver,
                    notes=run.notes, settings={**run.ex, "stop_on_standstill": stop_on_standstill, "model": "full"})
    result.warnings = range_warnings(result, run.vehicle)
    return result


def results(setups: list, stop_on_standstill: bool = False) -> list:
    """Full :class:`~vdlab.sim.result.Result` objects of prepared cases (a failed set-up stays its reason)."""
    ready = [k for k, s in enumerate(setups) if not isinstance(s, str)]
    out = list(setups)
    if ready:
        run = run_cases([setups[k] for k in ready], stop_on_standstill=stop_on_standstill)
        for j, k in enumerate(ready):
            out[k] = result_of(setups[k], run.channels[j, :run.rows[j]].copy(), run.reasons[j], run.stop_times[j],
                               stop_on_standstill)
    return out


# -- the sweep's cases ------------------------------------------------------------------------------------

# the execution data the batch takes (those of prepare_run, and the standstill stop); other keys: per case
BATCH_EXECUTION = ("initial_speed", "initial_gear", "duration", "dt", "output_rate", "method", "road",
                   "stop_on_standstill")
CASES_PER_THREAD = 16  # cases per kernel call and thread: progress, journal and interrupts come between calls


def sweep_batchable(maneuver, model: str, execution: dict) -> bool:
    """Whether a sweep of ``maneuver`` with these execution data can take the batch path."""
    return batchable(maneuver, model) and set(execution) <= set(BATCH_EXECUTION) \
        and isinstance(execution.get("stop_on_standstill", False), bool)


@dataclass
class _Prepared:
    """A batch of sweep cases before its kernel call: set-ups, the cases that run, their rows so far."""

    setups: list
    ready: list
    rows: list
    keep: list | None
    standstill: bool


def _prepare(base, changes: Sequence[dict], maneuver, metrics: list, execution: dict) -> _Prepared:
    from vdlab.sim.sweep import STATUS_FAILED

    execution = dict(execution)
    standstill = execution.pop("stop_on_standstill", False)
    setups = prepare_cases(base, changes, maneuver, execution)
    ready = [k for k, s in enumerate(setups) if not isinstance(s, str)]
    rows: list[dict] = [{"status": STATUS_FAILED, "reason": s, "stop_reason": ""} if isinstance(s, str) else {}
                        for s in setups]
    return _Prepared(setups, ready, rows, channels_of_metrics(metrics), standstill)


def _run(prep: _Prepared, threads: int | None = None) -> BatchOutput | None:
    if threads is not None:  # numba's thread count is per calling thread
        set_threads(threads)
    if not prep.ready:
        return None
    return run_cases([prep.setups[k] for k in prep.ready], prep.keep, stop_on_standstill=prep.standstill)


def _finish(prep: _Prepared, out: BatchOutput | None, metrics: list) -> list[dict]:
    from vdlab.sim.sweep import STATUS_FAILED, STATUS_OK, failure_reason

    rows = prep.rows
    for j, k in enumerate(prep.ready):
        row: dict[str, Any] = {"status": STATUS_OK, "reason": "", "stop_reason": out.reasons[j]}
        try:
            def full(j=j, k=k):
                return result_of(prep.setups[k], out.channels[j, :out.rows[j]].copy(), out.reasons[j],
                                 out.stop_times[j], prep.standstill)

            row.update(metric_values(out, j, metrics, full))
        except Exception as exc:  # noqa: BLE001 - as run_case: a metric that fails is a failed row
            row = {"status": STATUS_FAILED, "reason": failure_reason(exc), "stop_reason": ""}
        rows[k] = row
    return rows


def sweep_rows(base, changes: Sequence[dict], maneuver, metrics: list, execution: dict) -> list[dict]:
    """The sweep rows (as :func:`vdlab.sim.sweep.run_case` gives them) of cases run in one batch: status,
    reason, stop reason and each metric; a case that fails is a row with status ``"failed"``."""
    prep = _prepare(base, changes, maneuver, metrics, execution)
    return _finish(prep, _run(prep), metrics)


def sweep_chunk(base, changes: Sequence[dict], maneuver, metrics: list, execution: dict,
                threads: int | None = None) -> list[dict]:
    """:func:`sweep_rows` with numba's thread count set first (a Dask task: one chunk of a sweep)."""
    set_threads(threads)
    return sweep_rows(base, changes, maneuver, metrics, execution)


def run_sweep_cases(plan, todo: list[int], workers: int, finish: Callable[[int, dict], None]) -> None:
    """Run the cases ``todo`` of a sweep plan in batches of ``CASES_PER_THREAD`` per thread on ``workers``
    threads, handing each row to ``finish(case, row)`` as its batch ends (the journal and the progress bar;
    an interrupt stops the sweep between two batches). The Python set-up of a batch overlaps the kernel
    call of the one before, in a second thread."""
    from concurrent.futures import ThreadPoolExecutor

    from vdlab.errors import InputError
    from vdlab.sim.simulate import prepare_run

    base, maneuver, named, _model, execution = plan.args
    try:  # bad execution data is the sweep's error before any case runs, as on the per-case path
        prepare_run(base, maneuver, **{k: v for k, v in execution.items() if k != "stop_on_standstill"})
    except InputError:
        raise
    except Exception:  # noqa: BLE001 - the cases will report it
        pass
    threads = set_threads(workers)
    size = CASES_PER_THREAD * threads
    parts = [todo[start:start + size] for start in range(0, len(todo), size)]
    # the Python set-up of the next batch runs while the kernel (which releases the GIL) runs this one
    with ThreadPoolExecutor(max_workers=1) as pool:
        pending = None
        for part in parts + [None]:
            prep = None if part is None else _prepare(base, [plan.todo[i] for i in part], maneuver, named, execution)
            if pending is not None:
                done_part, done_prep, future = pending
                for i, row in zip(done_part, _finish(done_prep, future.result(), named)):
                    finish(i, row)
            pending = None if part is None else (part, prep, pool.submit(_run, prep, threads))
