"""Accuracy and cost of the integration method and step on the benchmark maneuver (a report, not a test).

The benchmark maneuver is the library's ``sine_steer_80`` (10 s of sine
steering at 80 km/h) on the ``suv`` (Magic Formula 6.1 tires). Every run goes
through ``vdlab.simulate(..., method=..., dt=...)`` with a method of
``vdlab.simulate``'s ``METHODS`` (the Runge-Kutta tableaux and the default
Adams-Bashforth AB3) and is compared with an RK4 reference at
dt = 0.1 ms on the common 50 Hz output grid: for yaw rate, lateral
acceleration, roll and sideslip the error is the largest deviation over the
run divided by that channel's peak in the reference. A method passes when
every channel stays within 0.5 % (the rule for accepting another method than
RK4: faster at equal accuracy). The cost is the best wall time of
``vdlab.simulate`` end to end after compilation, measured in this one
process with the runs taken in turn (round after round), so the ratios
between rows are what matter; "rhs evals" counts the right-hand-side
evaluations of the 10 s (stages x steps; AB3: one a step, plus the few Heun
steps it takes where its history is not smooth).

It also reports the step-halving check at the default method and step
(AB3, 1 ms): the change of the same four channels between the default step
and half of it, against the 0.1 % limit.

Run: ``.venv/bin/python benchmarks/bench_integrators.py [--quick]``
"""

from __future__ import annotations

import sys
import time

import numpy as np

import vdlab
from vdlab.sim.integrators import MULTISTEP, TABLEAUS
from vdlab.sim.simulate import DEFAULT_METHOD

VEHICLE = "suv"
MANEUVER = "sine_steer_80"
DURATION = 10.0  # s, the maneuver's
RATE = 50.0  # Hz: divides every step rate below (1/0.004 s = 250 Hz included)
REFERENCE = ("rk4", 1e-4)
DEFAULT_DT = 1e-3
# (method, steps [s]): RK4 over the whole range, the others where they are near the rule
RUNS = (("ab3", (1e-3, 2e-3)), ("rk4", (1e-3, 2e-3, 2.5e-3, 4e-3, 5e-3, 1e-2)), ("rk38", (5e-3, 1e-2)), ("rk3", (2e-3, 5e-3, 1e-2)),
        ("ssprk3", (5e-3, 1e-2)), ("heun", (1e-3, 2e-3, 5e-3, 1e-2)), ("midpoint", (1e-3, 5e-3)))
CHANNELS = ("yaw_rate", "ay", "roll", "sideslip")
RULE = 0.5e-2  # within 0.5 % of the reference
HALVING_RULE = 0.1e-2  # halving the default step changes the result by < 0.1 %


def run(vehicle, method: str, dt: float):
    """The benchmark run with ``method`` at step ``dt`` [s]; returns the result (any stop reason)."""
    return vdlab.simulate(vehicle, MANEUVER, dt=dt, output_rate=RATE, method=method)


def run_or_refusal(vehicle, method: str, dt: float):
    """The run, or the text of the step check's refusal (``simulate`` refuses a step beyond the method's
    stability limit on the vehicle's fastest mode, :mod:`vdlab.sim.stability`)."""
    from vdlab.errors import InputError

    try:
        return run(vehicle, method, dt)
    except InputError as exc:
        return exc.problems[0].message


def errors(result, reference) -> dict[str, float]:
    """Largest deviation from ``reference`` of each channel, relative to the reference peak."""
    n = min(len(result), len(reference))
    found = {}
    for name in CHANNELS:
        a = np.asarray(result[name])[:n]
        b = np.asarray(reference[name])[:n]
        found[name] = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
    return found


def best_times(vehicle, cases, repeat: int) -> dict:
    """Smallest wall time [s] of ``repeat`` runs of each (method, dt) case (compiled beforehand), the
    cases taken in turn in each round, so that a busy spell of a shared machine hits them alike."""
    best = {case: np.inf for case in cases}
    for _ in range(repeat):
        for case in cases:
            t0 = time.perf_counter()
            run(vehicle, *case)
            best[case] = min(best[case], time.perf_counter() - t0)
    return best


def main(quick: bool = False) -> None:
    repeat = 3 if quick else 9
    vehicle = vdlab.load_vehicle(VEHICLE)
    for name, steps in RUNS:  # compile (or load the cache) outside the timings
        run(vehicle, name, min(steps))
    reference = run(vehicle, *REFERENCE)
    assert reference.stop_reason == "end", reference.stop_reason
    cases = [(name, dt) for name, steps in RUNS for dt in steps]
    found = {case: run_or_refusal(vehicle, *case) for case in cases}
    costs = best_times(vehicle, [case for case in cases if not isinstance(found[case], str)
                                 and found[case].stop_reason == "end"], repeat)
    base = costs[("rk4", DEFAULT_DT)]
    print(f"{VEHICLE}, {MANEUVER}: errors relative to each channel's peak against {REFERENCE[0].upper()} at "
          f"dt = {REFERENCE[1] * 1e3:g} ms; cost = best of {repeat} runs of vdlab.simulate() "
          f"(default: {DEFAULT_METHOD}, {DEFAULT_DT * 1e3:g} ms)")
    print("method    dt [ms]  " + "  ".join(f"{c:>9s}" for c in CHANNELS)
          + "    worst  rule   run [ms]  vs RK4 1 ms  rhs evals")
    for name, dt in cases:
        result = found[(name, dt)]
        label = f"{name:8s} {dt * 1e3:7.2f}" + ("*" if (name, dt) == (DEFAULT_METHOD, DEFAULT_DT) else " ")
        if isinstance(result, str):
            print(f"{label}  refused by the step check: {result.split(';')[0]}")
            continue
        if result.stop_reason != "end":
            print(f"{label}  unstable (stop: {result.stop_reason})")
            continue
        err = errors(result, reference)
        worst = max(err.values())
        cost = costs[(name, dt)]
        # AB3: one evaluation per step, plus one for each Heun step (the first two here)
        evals = (1 if name in MULTISTEP else TABLEAUS[name].stages) * int(round(DURATION / dt))
        print(f"{label} " + "  ".join(f"{100 * err[c]:8.5f}%" for c in CHANNELS)
              + f"  {100 * worst:8.5f}%  {'pass' if worst <= RULE else 'FAIL'}  {cost * 1e3:8.1f}"
              + f"  {cost / base:11.2f}  {evals:9d}")
    print("* the default method and step")
    half = run(vehicle, DEFAULT_METHOD, DEFAULT_DT / 2)
    change = errors(found[(DEFAULT_METHOD, DEFAULT_DT)], half)
    worst = max(change.values())
    print(f"step halving at the default {DEFAULT_METHOD}, dt = {DEFAULT_DT * 1e3:g} ms -> {DEFAULT_DT * 5e2:g} ms: "
          + ", ".join(f"{c} {100 * change[c]:.5f}%" for c in CHANNELS)
          + f"; worst {100 * worst:.5f}% ({'<' if worst < HALVING_RULE else '>='} 0.1 %)")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv[1:])
