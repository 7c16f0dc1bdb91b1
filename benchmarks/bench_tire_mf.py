"""Cost of one four-tire combined-slip Magic Formula 6.1 evaluation in compiled code.

A compiled loop evaluates the four tires (FL, FR, RL, RR) per iteration with
inputs that change every iteration (load, slip, slip angle, camber, speed), and
sums the forces so the work cannot be optimised away: tire by tire through
``mf_forces``, and four at once through the lane kernels ``mf_forces_lanes``
(every output) and ``mf_forces_lanes_xy`` (the vehicle loop's forces and
moments). Compilation happens before timing. It also checks that LLVM's loop
vectorizer turned the four lanes into packed arithmetic (packed double
divisions, ``divpd``, appear only then; a branch, a library call or
``x ** 2`` brought back into the kernel falls back to scalar code four times
slower) and exits with status 1 when it did not. Run::

    .venv/bin/python benchmarks/bench_tire_mf.py [iterations]
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from vdlab.io.tir import read_tir
from vdlab.jit import jit
from vdlab.model.tires.common import (
    LANE_SIZE, LANES, OUT_FX, OUT_FY, OUT_MZ, TIRE_NOUT, lane_output, load_lane, set_lane_inputs,
)
from vdlab.model.tires.mf61 import mf_forces, mf_forces_lanes, mf_forces_lanes_xy, pack_mf

TIR = Path(__file__).resolve().parents[1] / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"
WHEELS = 4


@jit
def four_tire_loop(p, n, out):
    """n iterations of four combined-slip evaluations; returns a checksum."""
    total = 0.0
    for i in range(n):
        phase = 1e-4 * i
        for w in range(WHEELS):
            fz = 6752.0 * (1.0 + 0.3 * math.sin(phase + w))
            kappa = 0.1 * math.sin(3.0 * phase + 0.5 * w)
            alpha = 0.08 * math.cos(2.0 * phase + w)
            gamma = 0.02 * (w - 1.5)
            vx = 20.0 + 0.001 * (i % 1000)
            mf_forces(p, fz, kappa, alpha, gamma, vx, vx / 0.3855, 2.6e5, 1.0, out)
            total += out[OUT_FX] + out[OUT_FY] + out[OUT_MZ]
    return total


@jit(nrt=True)
def four_lane_loop(p, n, forces_only):
    """The same n iterations through the lane kernel, the four tires in one call."""
    lanes = np.zeros(LANE_SIZE)
    for w in range(LANES):
        load_lane(lanes, w, p)
    total = 0.0
    for i in range(n):
        phase = 1e-4 * i
        for w in range(WHEELS):
            vx = 20.0 + 0.001 * (i % 1000)
            set_lane_inputs(lanes, w, 6752.0 * (1.0 + 0.3 * math.sin(phase + w)), 0.1 * math.sin(3.0 * phase + 0.5 * w),
                            0.08 * math.cos(2.0 * phase + w), 0.02 * (w - 1.5), vx, vx / 0.3855, 2.6e5, 1.0)
        if forces_only:
            mf_forces_lanes_xy(lanes)
        else:
            mf_forces_lanes(lanes)
        for w in range(WHEELS):
            total += lane_output(lanes, w, OUT_FX) + lane_output(lanes, w, OUT_FY) + lane_output(lanes, w, OUT_MZ)
    return total


@jit
def inputs_only_loop(n):
    """The same input generation without the tire model (its cost is subtracted)."""
    total = 0.0
    for i in range(n):
        phase = 1e-4 * i
        for w in range(WHEELS):
            fz = 6752.0 * (1.0 + 0.3 * math.sin(phase + w))
            kappa = 0.1 * math.sin(3.0 * phase + 0.5 * w)
            alpha = 0.08 * math.cos(2.0 * phase + w)
            total += fz + kappa + alpha + 0.02 * (w - 1.5) + 20.0 + 0.001 * (i % 1000)
    return total


def best_of(fn, *args, repeat=5):
    """Smallest wall time of ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return min(times)


def lanes_are_vectorized() -> bool:
    """Whether the machine code of the forces-only lane kernel has packed double divisions."""
    fresh = jit(cache=False)(mf_forces_lanes_xy.py_func)  # compiled here: cached code keeps no assembly
    fresh(np.zeros(LANE_SIZE))
    return "divpd" in fresh.inspect_asm(fresh.signatures[0])


def main(n: int = 200_000) -> None:
    p = pack_mf(read_tir(TIR))
    out = np.zeros(TIRE_NOUT)
    four_tire_loop(p, 10, out)  # compile
    four_lane_loop(p, 10, False)
    four_lane_loop(p, 10, True)
    inputs_only_loop(10)
    t_inputs = best_of(inputs_only_loop, n)
    print(f"iterations: {n}, four tires each; inputs alone {t_inputs / n * 1e9:.1f} ns per iteration (subtracted)")
    for label, fn, args in (("tire by tire, mf_forces (one lane)", four_tire_loop, (p, n, out)),
                            ("four lanes, mf_forces_lanes      ", four_lane_loop, (p, n, False)),
                            ("four lanes, forces only (_xy)    ", four_lane_loop, (p, n, True))):
        per_eval = (best_of(fn, *args) - t_inputs) / n * 1e9
        print(f"MF 6.1, 4 tires, {label}: {per_eval:8.1f} ns ({per_eval / WHEELS:.1f} ns per tire)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
    vectorized = lanes_are_vectorized()
    print(f"lane kernel in packed vector instructions: {'yes' if vectorized else 'NO (scalar code)'}")
    sys.exit(0 if vectorized else 1)
