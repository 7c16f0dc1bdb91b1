"""Cost of one four-tire evaluation per model in compiled code [ns].

A compiled loop evaluates four tires per iteration with inputs that change
every iteration (so nothing is hoisted); the loop is compiled and warmed up
before timing. Two columns: the one-point kernel ``tire_forces`` (every
output) called tire by tire, and the vehicle loop's call
``tire_forces_lanes_xy`` (the forces it reads), which takes the four tires at
once from the lane block (for four Magic Formula tires one vector evaluation,
and for four Pacejka '89 tires too; a one-point Magic Formula call runs that
lane kernel too, for one point).
Best of five timings of each. Run:
``.venv/bin/python benchmarks/bench_tires.py``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from vdlab import tires
from vdlab.jit import jit
from vdlab.model.tires.common import LANE_SIZE, LANES, OUT_FX, OUT_FY, OUT_MZ, TIRE_NOUT, lane_output, set_lane_inputs
from vdlab.model.tires.kernel import load_tire_lanes, tire_forces, tire_forces_lanes_xy

TIR = Path(__file__).resolve().parents[1] / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"


@jit(nrt=True)
def four_tire_loop(model_id, p, n, pressure):
    """n iterations of four one-point evaluations with varying inputs."""
    out = np.zeros(TIRE_NOUT)
    acc = 0.0
    for i in range(n):
        s = (i % 1000) * 1e-3
        for w in range(4):
            fz = 3000.0 + 500.0 * w + 1000.0 * s
            kappa = 0.2 * s - 0.1
            alpha = 0.1 * s - 0.05 + 0.01 * w
            tire_forces(model_id, p, fz, kappa, alpha, 0.01, 20.0, 66.0, pressure, 1.0, out)
            acc += out[OUT_FX] + out[OUT_FY] + out[OUT_MZ]
    return acc


@jit(nrt=True)
def lane_loop(tire_model, tire_p, n, pressure):
    """The same n iterations through the vehicle's four-tire call (inputs written into the lane block)."""
    lanes = np.zeros(LANE_SIZE)
    load_tire_lanes(tire_p, lanes)
    out = np.zeros(TIRE_NOUT)
    acc = 0.0
    for i in range(n):
        s = (i % 1000) * 1e-3
        for w in range(LANES):
            set_lane_inputs(lanes, w, 3000.0 + 500.0 * w + 1000.0 * s, 0.2 * s - 0.1, 0.1 * s - 0.05 + 0.01 * w,
                            0.01, 20.0, 66.0, pressure, 1.0)
        tire_forces_lanes_xy(tire_model, tire_p, lanes, out)
        for w in range(LANES):
            acc += lane_output(lanes, w, OUT_FX) + lane_output(lanes, w, OUT_FY) + lane_output(lanes, w, OUT_MZ)
    return acc


def _best(fn, *args, n, repeat=5) -> float:
    """Smallest time of ``repeat`` calls ``fn(*args)`` with n iterations, per iteration [ns]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best / n * 1e9


def best_ns(model_id, p, n, pressure, repeat=5) -> float:
    """Smallest time of ``repeat`` runs of :func:`four_tire_loop` per iteration [ns]."""
    four_tire_loop(model_id, p, 10, pressure)  # compile / warm up
    return _best(four_tire_loop, model_id, p, n, pressure, n=n, repeat=repeat)


def best_lane_ns(model_id, p, n, pressure, repeat=5) -> float:
    """Smallest time of ``repeat`` runs of :func:`lane_loop` with this tire on all four wheels [ns]."""
    tire_model = np.full(LANES, model_id, dtype=np.int64)
    tire_p = np.tile(p, (LANES, 1))
    lane_loop(tire_model, tire_p, 10, pressure)  # compile / warm up
    return _best(lane_loop, tire_model, tire_p, n, pressure, n=n, repeat=repeat)


def main(n: int = 200_000) -> None:
    models = [tires.dugoff(60000.0, 80000.0, 0.9, friction_speed_decay=0.01, pneumatic_trail=0.03),
              tires.pacejka89(), tires.load_tir(TIR)]
    table = Table(title=f"one four-tire evaluation, compiled, mean of {n} iterations")
    table.add_column("model")
    table.add_column("ns / 4 tires", justify="right")
    table.add_column("ratio to dugoff", justify="right")
    table.add_column("vehicle's four-tire call", justify="right")
    table.add_column("call / one-point", justify="right")
    base = None
    for tm in models:
        p = np.array(tm.p)
        ns = best_ns(tm.model_id, p, n, tm.pressure)
        ns_lanes = best_lane_ns(tm.model_id, p, n, tm.pressure)
        base = base or ns
        table.add_row(tm.name, f"{ns:.0f}", f"{ns / base:.2f}", f"{ns_lanes:.0f}", f"{ns_lanes / ns:.2f}")
    Console().print(table)


if __name__ == "__main__":
    main()
