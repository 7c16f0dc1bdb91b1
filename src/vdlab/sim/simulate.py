"""``simulate(vehicle, maneuver, ...) -> Result``: the one entry point of a run.

Python does the bookkeeping once: resolve the vehicle and the maneuver,
check the execution data, sample the driver inputs on the integration grid,
pack the vehicle into its compiled model and find the initial static
equilibrium. The compiled loop (:mod:`vdlab.sim.loop`) then runs the whole
time history and fills the channel array that :class:`~vdlab.sim.result.Result`
wraps. Python is not called per step (only, optionally, a progress callback
between chunks of the run).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from vdlab import limits
from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.sim import inputs as layout
from vdlab.units import UnitError, to_si

__all__ = ["simulate", "prepare_run", "RunSetup", "ExecutionData", "check_execution", "choose_gear", "MAX_DT",
           "AUTO_GEAR_ENGINE_SPEED", "DEFAULT_METHOD", "METHODS"]

# The integration methods of the full model: the names of vdlab.sim.integrators.TABLEAUS (kept here, without
# importing the compiled modules, so that checking execution data stays light; a test checks they agree).
METHODS = ("ab3", "heun", "rk4", "rk38", "rk3", "ssprk3", "midpoint")
# Adams-Bashforth 3 (with Heun steps around discrete changes): at dt = 1 ms within 0.0001 % of RK4 at 0.1 ms,
# one rhs evaluation a step
DEFAULT_METHOD = "ab3"
LONG_STEP_METHOD = "rk4"  # the default above AB3_AUTO_DT: RK4 stays stable to z = -2.79
AB3_AUTO_DT = 1e-3  # s: the longest step for which no method given means AB3
AB3_MAX_DT = 0.002  # s: z = λ dt of the fastest modes (|λ| ≈ 250 1/s) stays inside AB3's stability region
MAX_DT = 0.01  # s: the largest integration step (tire relaxation and wheel-spin modes need ~1 ms)
# Automatic initial gear: the highest gear giving at least 2000 min^-1
# (the ISO 3888-2 Annex A gear rule, standards.md §3, recalled [R]).
AUTO_GEAR_ENGINE_SPEED = 2000.0 * math.pi / 30.0  # rad/s


class ExecutionData(dict):
    """The checked execution data of a run (SI): dt, method, output_rate, duration, initial_speed,
    initial_gear."""


def _method_problem(method) -> Problem | None:
    """The problem with an integration method name, or None when it names one of ``METHODS``."""
    if isinstance(method, str) and method in METHODS:
        return None
    if not isinstance(method, str):
        return Problem("method", f"got {method!r} ({type(method).__name__}), expected the name of an integration "
                       f"method: {', '.join(METHODS)}", method)
    return Problem("method", f"unknown integration method {method!r}{did_you_mean(method, METHODS, cutoff=0.5)}; "
                   f"expected one of {', '.join(METHODS)}", method)


def _number(name: str, value, unit: str, problems: list[Problem]) -> float | None:
    if isinstance(value, bool):
        problems.append(Problem(name, f"got {value!r}, expected a number", value))
        return None
    try:
        return to_si(value, unit)
    except UnitError as exc:
        problems.append(Problem(name, str(exc), value))
        return None


def _vehicle(vehicle):
    from vdlab.params import Vehicle, load_vehicle

    if isinstance(vehicle, Vehicle):
        return vehicle
    if isinstance(vehicle, (str, os.PathLike)):
        return load_vehicle(vehicle)
    raise InputError([Problem("vehicle", f"got {vehicle!r} ({type(vehicle).__name__}), expected a Vehicle, a "
                              "library name or the path of a vehicle file", vehicle)])


def gear_range(vehicle) -> tuple[int, int]:
    """Lowest and highest gear of a vehicle: -1 (reverse) .. number of forward gears."""
    from vdlab.params.drivetrain import gear_ratios

    return -1, len(gear_ratios(vehicle))


def choose_gear(vehicle, speed: float) -> int:
    """The highest forward gear whose engine speed at ``speed`` reaches 2000 min^-1 (first gear when none
    does), within the rev limit. Engine speed ω_e = v / R_e · i_g · i_0 (no slip, the driven wheels' effective
    rolling radius R_e, as the model rolls)."""
    from vdlab.analysis.performance import wheel_radius

    from vdlab.params.drivetrain import final_drive_ratio, gear_ratios, max_shaft_speed

    radius = wheel_radius(vehicle)
    best = 1
    for gear, ratio in enumerate(gear_ratios(vehicle), start=1):
        omega = speed / radius * ratio * final_drive_ratio(vehicle)
        if AUTO_GEAR_ENGINE_SPEED <= omega <= max_shaft_speed(vehicle):
            best = gear
    return best


def check_execution(vehicle, maneuver, initial_speed=None, initial_gear=None, duration=None, dt=1e-3,
                    output_rate=100.0, method=None) -> tuple[ExecutionData, list[str]]:
    """Check the execution data against the vehicle; returns the SI values (and the method name) and notes.

    ``method`` is a name of ``METHODS``; None: ``DEFAULT_METHOD`` (AB3) for steps up to
    ``AB3_AUTO_DT``, ``LONG_STEP_METHOD`` (RK4) for longer ones. Raises :class:`InputError`
    naming every bad argument at once.
    """
    problems: list[Problem] = []
    notes: list[str] = []
    problem = None if method is None else _method_problem(method)
    if problem is not None:
        problems.append(problem)
    dt_si = _number("dt", dt, "s", problems)
    if dt_si is not None and not 0 < dt_si <= MAX_DT:
        problems.append(Problem("dt", f"got {dt_si:g} s, expected an integration step greater than 0 and at most "
                                f"{MAX_DT:g} s", dt))
        dt_si = None
    if method is None:
        method = DEFAULT_METHOD if dt_si is None or dt_si <= AB3_AUTO_DT * (1 + 1e-9) else LONG_STEP_METHOD
    elif method == "ab3" and dt_si is not None and dt_si > AB3_MAX_DT * (1 + 1e-9):
        problems.append(Problem("method", f"'ab3' is stable up to dt = {AB3_MAX_DT * 1e3:g} ms (the wheel and tire "
                                f"modes leave its stability region beyond), got dt = {dt_si * 1e3:g} ms; use "
                                f"'rk4' for a longer step", method))
    rate = _number("output_rate", output_rate, "Hz", problems)
    if rate is not None and not rate > 0:
        problems.append(Problem("output_rate", f"got {rate:g} Hz, expected an output rate greater than 0", rate))
        rate = None
    if rate is not None and dt_si is not None:
        step_rate = 1.0 / dt_si
        if rate > step_rate * (1 + 1e-9):
            problems.append(Problem("output_rate", f"got {rate:g} Hz, expected at most the step rate 1/dt = "
                                    f"{step_rate:g} Hz", rate))
        else:
            every = step_rate / rate
            n = max(1, round(every))
            if abs(every - n) > 1e-6 * every:
                new = step_rate / n
                notes.append(f"output rate {rate:g} Hz is not an integer divisor of the step rate {step_rate:g} Hz; "
                             f"recording every {n} steps ({new:.6g} Hz)")
                rate = new
            else:
                rate = step_rate / n
    given = duration if duration is not None else getattr(maneuver, "duration", None)
    given_duration = given
    dur = None
    if given is None:
        problems.append(Problem("duration", "the maneuver gives no duration: pass duration (e.g. '10 s')"))
    else:
        dur = _number("duration", given, "s", problems)
        if dur is not None and not dur > 0:
            problems.append(Problem("duration", f"got {dur:g} s, expected a duration greater than 0", given))
    given = initial_speed if initial_speed is not None else getattr(maneuver, "initial_speed", 0.0)
    speed = _number("initial_speed", given, "m/s", problems)
    if speed is not None and speed < 0:
        problems.append(Problem("initial_speed", f"got {speed:g} m/s, expected a speed of at least 0 "
                                "(drive backwards with gear -1 and throttle)", given))
    gear = initial_gear if initial_gear is not None else getattr(maneuver, "initial_gear", None)
    low, high = gear_range(vehicle)
    if gear is not None:
        if isinstance(gear, bool) or not isinstance(gear, (int, float, np.integer)) or gear != int(gear):
            problems.append(Problem("initial_gear", f"got {gear!r}, expected an integer gear", gear))
        elif not low <= int(gear) <= high:
            problems.append(Problem("initial_gear", f"got {int(gear)}, expected a gear from {low} (reverse) to "
                                    f"{high} for {vehicle.name} (0 = neutral)", gear))
        else:
            gear = int(gear)
    elif speed is not None and speed >= 0:
        gear = choose_gear(vehicle, speed)
        notes.append(f"initial gear {gear} chosen for {speed * 3.6:.4g} km/h (highest gear at 2000 rpm or more)")
    if dur is not None and dur > 0 and dt_si is not None:
        problems += _size_problems(dur, dt_si, rate, given_duration)
    if problems:
        raise InputError(problems, source="simulate")
    return ExecutionData(dt=dt_si, method=method, output_rate=rate, duration=dur, initial_speed=speed,
                         initial_gear=gear), notes


def _size_problems(duration: float, dt: float, rate: float | None, given) -> list[Problem]:
    """The run's tables against vdlab.limits, before anything is allocated: the input table has a
    column per step, the channel table a row per output sample."""
    steps = duration / dt
    problems = []
    if steps > limits.MAX_STEPS:
        problems.append(Problem("duration", f"duration {duration:g} s at dt {dt * 1e3:g} ms is "
                                f"{limits.count(steps)} steps; at most {limits.count(limits.MAX_STEPS)} steps "
                                "(vdlab.limits.MAX_STEPS: the input table holds 6 numbers a step): shorten the "
                                "duration or lengthen dt", given))
    elif rate is not None and duration * rate + 1 > limits.MAX_OUTPUT_ROWS:
        problems.append(Problem("output_rate", f"duration {duration:g} s at {rate:g} Hz is "
                                f"{limits.count(duration * rate + 1)} output rows; at most "
                                f"{limits.count(limits.MAX_OUTPUT_ROWS)} (vdlab.limits.MAX_OUTPUT_ROWS: 120 channels "
                                "a row): lower the output rate or shorten the duration", rate))
    return problems


def _backend():
    """The compiled pieces: pack, initial equilibrium, run loop (imported late: they compile on import)."""
    from vdlab.model import equilibrium, pack
    from vdlab.sim import loop

    return pack.pack_vehicle, equilibrium.initial_state, loop.simulate_arrays


def simulate(vehicle, maneuver, initial_speed=None, initial_gear=None, duration=None, dt=1e-3,
             output_rate=100.0, stop_on_standstill: bool = False,
             progress: Callable[[float, float], Any] | None = None, road=None,
             model: str = "full", method: str | None = None) -> "Result":
    """Simulate a vehicle through a maneuver.

    Parameters
    ----------
    vehicle : Vehicle, str or path
        A vehicle, a library name (``"compact_hatchback"``) or a vehicle TOML file.
    maneuver : maneuver, str or path
        A maneuver object (:class:`vdlab.maneuvers.OpenLoop`, or
        :class:`vdlab.maneuvers.ClosedLoop`: a path and a speed target followed by
        the driver model inside the compiled loop), a catalogue name
        (``"sine_steer_80"``) or a maneuver TOML file.
    initial_speed : float or str, optional
        Speed at t = 0 [m/s] (``"80 km/h"`` accepted); default: the maneuver's.
    initial_gear : int, optional
        Gear at t = 0 (-1 reverse, 0 neutral); default: the maneuver's, else the
        highest gear giving at least 2000 rpm at the initial speed.
    duration : float or str, optional
        Simulated time [s]; default: the maneuver's.
    dt : float
        Integration step [s], 0 < dt <= 0.01 (default 1 ms). The driver
        inputs are sampled at this step, so steps stay sharp.
    method : str, optional
        The integration method of the full model (:mod:`vdlab.sim.integrators`):
        ``"ab3"`` (the default for steps up to 1 ms: third-order Adams-Bashforth,
        one rhs evaluation per step, with Heun steps where its history is not
        smooth; at dt = 1 ms within 0.0001 % of an RK4 run at 0.1 ms on the
        benchmark maneuver; dt at most 2 ms), ``"heun"`` (Heun's second-order
        method, 2 evaluations), ``"rk4"`` (the classical fourth-order method, 4
        evaluations; the default for steps longer than 1 ms), ``"rk38"``,
        ``"rk3"``, ``"ssprk3"``, ``"midpoint"``. The simple models
        (``model`` other than ``"full"``) integrate with RK4: they accept
        only ``"rk4"`` (or none).
    output_rate : float
        Rows per second of the channel table [Hz], at most 1/dt; a rate that
        does not divide the step rate is rounded (see ``Result.notes``).
    stop_on_standstill : bool
        End the run when the vehicle has come to rest (stop reason ``"standstill"``).
    progress : callable(t, duration), optional
        Called between chunks of a long run with the simulated time reached.
    road : RoadMap, optional
        The contact surface (slope, bank, friction per side). Default: the
        closed-loop maneuver's road, else a flat level road. An open-loop run
        on a road map starts at its beginning, on the centreline heading
        along it, and stops when the CG leaves the road ("left the road at
        s = ... m").
    model : str
        ``"full"`` (the 14-DOF model, default), ``"single_track"`` (nonlinear
        single-track with load transfer and the vehicle's tires),
        ``"linear_single_track"`` (the linear bicycle model) or ``"kinematic"``
        (see :mod:`vdlab.sim.ladder`).

    Returns
    -------
    Result
        The channels, the stop reason (``"end"`` when the duration was
        reached; closed loop also ``"end of path at t = ..."`` and ``"left the
        road at s = ... m (...)"``) and the execution data in ``settings``
        (``dt``, ``method``, ``output_rate``, ...).
    """
    if model != "full":
        from vdlab.sim.ladder import simulate_model

        return simulate_model(model, vehicle, maneuver, initial_speed=initial_speed, initial_gear=initial_gear,
                              duration=duration, dt=dt, output_rate=output_rate,
                              stop_on_standstill=stop_on_standstill, progress=progress, method=method)
    from vdlab.sim.result import Result

    problems = []
    if not isinstance(stop_on_standstill, bool):
        problems.append(Problem("stop_on_standstill", f"got {stop_on_standstill!r}, expected True or False",
                                stop_on_standstill))
    if progress is not None and not callable(progress):
        problems.append(Problem("progress", f"got {progress!r}, expected a function progress(t, duration)",
                                progress))
    if problems:
        raise InputError(problems, source="simulate")
    setup = prepare_run(vehicle, maneuver, initial_speed, initial_gear, duration, dt, output_rate, road, method)
    vehicle, maneuver, ex, notes = setup.vehicle, setup.maneuver, setup.ex, setup.notes
    channels, stop_reason, stop_time = setup.runner(setup.model, setup.x0, setup.table, setup.input_dt, ex["dt"],
                                                    ex["duration"], ex["output_rate"],
                                                    stop_on_standstill=stop_on_standstill, progress=progress,
                                                    method=ex["method"], **setup.extra)
    from vdlab.sim.stability import range_warnings

    result = Result(channels, stop_reason=stop_reason, stop_time=stop_time, vehicle=vehicle, maneuver=maneuver,
                    notes=notes, settings={**ex, "stop_on_standstill": stop_on_standstill, "model": "full"})
    result.warnings = range_warnings(result, vehicle)
    return result


@dataclass
class RunSetup:
    """Everything of one full-model run before its compiled loop: what :func:`simulate` checks and builds in
    Python (:func:`prepare_run`), so that a batch of runs (:mod:`vdlab.sim.batch`) starts each case from the
    very same arrays as a single run."""

    vehicle: Any
    maneuver: Any
    ex: ExecutionData
    notes: list
    model: Any  # the packed VehicleModel
    x0: np.ndarray
    table: np.ndarray  # the driver-input table float64[N_INPUTS, n]
    input_dt: float
    road: Any  # the packed road tuple, or None for the model's own (flat) road
    driver: Any  # the closed-loop DriverArrays, or None (open loop without a road map)
    runner: Callable  # vdlab.sim.loop.simulate_arrays

    @property
    def extra(self) -> dict:
        """The road and driver arguments of the run loop's wrapper, only where there are some."""
        return {k: v for k, v in (("road", self.road), ("driver", self.driver)) if v is not None}


def prepare_run(vehicle, maneuver, initial_speed=None, initial_gear=None, duration=None, dt=1e-3,
                output_rate=100.0, road=None, method=None, input_tables: dict | None = None) -> RunSetup:
    """The Python set-up of one full-model run (arguments as :func:`simulate`): the vehicle and maneuver
    resolved, the execution data checked, the vehicle packed, the input table sampled and the initial
    equilibrium found. ``input_tables``: a dict that keeps the open-loop input tables by initial gear for
    later calls with the same maneuver and execution data (a batch of vehicle variants samples them once).
    Raises :class:`InputError` as :func:`simulate` does."""
    from vdlab.maneuvers import OpenLoop, resolve

    vehicle = _vehicle(vehicle)
    maneuver = resolve(maneuver)
    auto_gear = False
    if initial_gear is None and hasattr(maneuver, "auto_initial_gear"):
        # closed loop, automatic gearbox: a start gear inside the gearbox's own shift band
        initial_gear = maneuver.auto_initial_gear(vehicle, initial_speed)
        auto_gear = initial_gear is not None
    ex, notes = check_execution(vehicle, maneuver, initial_speed, initial_gear, duration, dt, output_rate, method)
    if isinstance(maneuver, OpenLoop) and maneuver.initial_gear != ex["initial_gear"]:
        maneuver = maneuver.with_changes(initial_gear=ex["initial_gear"])  # the held gear of the input table
    pack, initial_state, run = _backend()
    model = pack(vehicle)
    closed_loop = getattr(maneuver, "kind", None) == "closed_loop"
    if closed_loop:
        # closed loop: the driver's arrays, the contact road, the start pose on the path, and the start in
        # the steady state of the driver's own inputs (vdlab.sim.start)
        from vdlab.sim.start import closed_loop_start

        setup, packed_road, x0, ex = closed_loop_start(vehicle, model, maneuver, ex, initial_state, road=road,
                                                       choose_gear=auto_gear)
        table, input_dt, driver = setup.table, setup.input_dt, setup.driver
        _check_gears(vehicle, table)
    else:
        key = ex["initial_gear"]
        if input_tables is not None and key in input_tables:
            table, input_dt = input_tables[key]
        else:
            from vdlab.sim.integrators import input_step  # a sample at every stage time of the method

            table, input_dt = maneuver.inputs(ex["duration"], input_step(ex["method"], ex["dt"]))
            if input_tables is not None:
                input_tables[key] = (table, input_dt)
        u0, position, driver, packed_road = table[:layout.N_INPUTS, 0], (0.0, 0.0, 0.0), None, None
        if road is not None:
            from vdlab.model.contact import pack_road
            from vdlab.sim.loop import open_loop_driver

            packed_road = pack_road(road)
            driver = open_loop_driver(road_check=True)
            position = _start_on_road(road)
        _check_gears(vehicle, table)
        placement = {} if packed_road is None else {"road": packed_road, "position": position}
        x0 = initial_state(model, ex["initial_speed"], ex["initial_gear"], inputs=u0, **placement)
    return RunSetup(vehicle, maneuver, ex, notes, model, x0, table, input_dt, packed_road, driver, run)


def _start_on_road(road) -> tuple[float, float, float]:
    """(x, y, heading) of a road map's centreline at s = 0."""
    from vdlab.road import RoadMap

    if not isinstance(road, RoadMap):
        raise InputError([Problem("road", f"got {type(road).__name__}, expected a RoadMap", None)],
                         source="simulate")
    return float(road.column("x")[0]), float(road.column("y")[0]), float(road.column("heading")[0])


def _check_gears(vehicle, table: np.ndarray) -> None:
    low, high = gear_range(vehicle)
    gears = table[layout.IN_GEAR]
    bad = np.flatnonzero((gears < low) | (gears > high))
    if bad.size:
        raise InputError([Problem("gear", f"the gear signal selects gear {int(gears[bad[0]])}, expected a gear from "
                                  f"{low} to {high} for {vehicle.name}", int(gears[bad[0]]))], source="simulate")
