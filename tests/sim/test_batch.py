"""The batch path: many cases in one compiled call give the single runs' channels bit for bit, and a sweep
on it gives the per-process sweep's table, locally and on a Dask cluster of two workers."""

import numpy as np
import pytest

import vdlab.maneuvers as m
from vdlab.errors import InputError
from vdlab.maneuvers import ClosedLoop
from vdlab.sim import batch
from vdlab.sim.simulate import simulate
from vdlab.sim.sweep import sweep

SPRING = "suspension.front.spring_rate"
STEER = m.get("step_steer", steering_wheel={"to": "30 deg", "start": "0.1 s"}, duration="0.6 s",
              initial_speed="60 km/h")
# a closed-loop run that ends at its path's end, between two output rows (20 m/s over 25 m of path: ~1.25 s)
PATH_END = ClosedLoop(path=np.array([[0.0, 0.0], [25.0, 0.0]]), speed=20.0, initial_speed=20.0, duration=3.0)
CHANGES = [{}, {SPRING: 15000.0}, {"general.mass": 1500.0}, {SPRING: -1.0}]


def _batch_and_single(car, maneuver, execution):
    setups = batch.prepare_cases(car, CHANGES, maneuver, execution)
    ready = [s for s in setups if not isinstance(s, str)]
    out = batch.run_cases(ready)
    singles = [simulate(car.with_changes(c), maneuver, **execution) for c, s in zip(CHANGES, setups)
               if not isinstance(s, str)]
    return setups, out, singles


@pytest.mark.parametrize("maneuver, execution", [(STEER, {}), (PATH_END, {"output_rate": 30.0})],
                         ids=["open_loop", "closed_loop_path_end"])
def test_batch_cases_equal_single_runs_bit_for_bit(car, maneuver, execution):
    setups, out, singles = _batch_and_single(car, maneuver, execution)
    # the negative spring rate fails in its set-up, as simulate() would: a reason, not a run
    assert isinstance(setups[3], str) and "spring_rate" in setups[3]
    assert len(singles) == 3
    for k, single in enumerate(singles):
        mine = out.channels[k, :out.rows[k]]
        # the same kernels on the same arrays in the same order: equal to the last bit, every channel and row
        assert mine.shape == single.data.shape
        assert np.array_equal(mine, single.data)
        assert out.reasons[k] == single.stop_reason
        assert out.stop_times[k] == single.stop_time
    if maneuver is PATH_END:  # the early stop's state is the last row, as in the single run
        assert all(s.stop_reason.startswith("end of path") for s in singles)


def test_kept_channels_are_the_full_runs_columns(car):
    setups = [s for s in batch.prepare_cases(car, CHANGES[:2], STEER, {}) if not isinstance(s, str)]
    full = batch.run_cases(setups)
    keep = [3, 17]
    part = batch.run_cases(setups, keep)
    for k in range(2):
        assert np.array_equal(part.channels[k, :part.rows[k]], full.channels[k, :full.rows[k]][:, keep])


def _forked_batch(setups):
    return batch.run_cases(setups).channels, [str(s) for s in batch.run_batch.signatures]


def test_a_process_forked_after_a_batch_runs_batches_too(car):
    """GNU OpenMP is not fork-safe: with it, a child forked after the parent's parallel run hangs at its first
    parallel launch (a sweep's worker pool, the app's job workers). vdlab.jit picks a fork-safe layer.
    The set-ups reach the child through pickle, which makes their read-only arrays writeable: the child must
    still run the kernel's one compiled signature, not compile a second one (a minute or two)."""
    import multiprocessing

    import numba

    setups = [s for s in batch.prepare_cases(car, CHANGES[:2], STEER, {"duration": 0.05}) if not isinstance(s, str)]
    here = batch.run_cases(setups).channels
    assert numba.threading_layer() in ("tbb", "workqueue")
    with multiprocessing.get_context("fork").Pool(1) as pool:
        there, signatures = pool.apply_async(_forked_batch, (setups,)).get(timeout=60)  # a hang fails here
    assert np.array_equal(here, there)
    assert signatures == [str(s) for s in batch.run_batch.signatures]


def _module_metric(result):
    """A metric function (it needs the whole Result): the largest |roll rate| [rad/s]."""
    return float(result["roll_rate"].abs().max())


METRICS = ["max_yaw_rate", "final_speed", "mean_ay", "min_roll", "distance", _module_metric]


def test_sweep_on_the_batch_path_equals_the_per_process_path(car):
    params = {SPRING: ["0.6x", "1x", "-1x", "1.6x"]}
    threads = sweep(car, STEER, params, metrics=METRICS, workers=2, progress=False)
    processes = sweep(car, STEER, params, metrics=METRICS, workers=1, progress=False, batch=False)
    assert list(threads["status"]) == list(processes["status"]) == ["ok", "ok", "failed", "ok"]
    # the same runs: every metric equal exactly (NaN where the case failed), and the same reasons
    assert threads.drop(columns=["reason"]).equals(processes.drop(columns=["reason"]))
    assert threads["reason"][2] == processes["reason"][2] and "spring_rate" in threads["reason"][2]


def test_sweep_rejects_a_batch_option_that_is_not_a_bool(car):
    with pytest.raises(InputError, match="batch.*expected True or False"):
        sweep(car, STEER, {SPRING: ["1x"]}, workers=1, progress=False, batch="yes")


def test_dask_cluster_of_two_workers_gives_the_local_batch_table(car):
    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] is not installed "
                                      "(optional 'cluster' dependency)")
    params = {SPRING: ["0.8x", "1.2x", "-1x"]}
    local = sweep(car, STEER, params, metrics=["max_ay", "final_speed"], workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) \
            as cluster:
        remote = sweep(car, STEER, params, metrics=["max_ay", "final_speed"], scheduler=cluster.scheduler_address,
                       progress=False)
    # the same cases on other processes: the same numbers to the last bit
    assert remote.equals(local)


class _InterruptAfter:
    """A metric that reads like a user's Ctrl-C once ``calls`` cases have been measured."""

    def __init__(self, calls):
        self.calls, self.__name__ = calls, "final_speed_until_interrupt"

    def __call__(self, result):
        self.calls -= 1
        if self.calls < 0:
            raise KeyboardInterrupt
        return float(result["speed"].iloc[-1])


def test_an_interrupted_batch_sweep_keeps_whole_batches_and_resumes(car, tmp_path, monkeypatch):
    monkeypatch.setattr(batch, "CASES_PER_THREAD", 2)  # batches of two cases on one thread
    params = {SPRING: ["0.8x", "0.9x", "1.1x", "1.2x", "1.3x"]}
    journal = tmp_path / "cases.jsonl"
    with pytest.raises(KeyboardInterrupt):
        sweep(car, STEER, params, metrics=[_InterruptAfter(3)], workers=1, progress=False, journal=journal)
    # the first batch (cases 0, 1) finished and is kept; the second stopped in its third measurement
    assert len(journal.read_text().splitlines()) == 1 + 2
    metric = _InterruptAfter(10)
    table = sweep(car, STEER, params, metrics=[metric], workers=1, progress=False, journal=journal)
    assert metric.calls == 10 - 3 and (table["status"] == "ok").all()  # only the three missing cases ran
