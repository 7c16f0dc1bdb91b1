"""``simulate_model(model, vehicle, maneuver, ...)``: one vehicle file at four levels of detail.

``"kinematic"``, ``"linear_single_track"`` and ``"single_track"`` run the
compiled planar loop of :mod:`vdlab.model.ladder`; ``"full"`` is the 14-DOF
model of :func:`vdlab.sim.simulate.simulate`. Every model takes the same
vehicle, maneuver and execution data, reads the same input table and fills
the same channel registry, so their Results overlay directly. The model that
produced a Result is ``result.settings["model"]`` (also :func:`model_of`);
channels a simple model does not compute are zero and listed in its notes.
The simple models integrate with the classical RK4 at the step ``dt``
(``settings["method"]`` is ``"rk4"``); the choice of ``method`` is the full
model's.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from vdlab.errors import InputError, Problem, did_you_mean
from vdlab.sim.result import Result

__all__ = ["simulate_model", "model_of", "MODELS", "MODEL_DESCRIPTIONS", "compare_models", "replayed_inputs", "peaks"]

MODELS = ("kinematic", "linear_single_track", "single_track", "full")
MODEL_DESCRIPTIONS = {
    "kinematic": "kinematic bicycle, no tire slip: r = v tan δ / L",
    "linear_single_track": "linear single-track (bicycle) model, axle cornering stiffnesses at the static loads",
    "single_track": "nonlinear single-track model: the vehicle's tires with load transfer",
    "full": "14-DOF vehicle model",
}
LADDER_METHOD = "rk4"  # the integration of the simple models (vdlab.model.ladder.ladder_loop)


def check_model(model: Any) -> str:
    """The model name, or an :class:`InputError` listing the valid names."""
    if isinstance(model, str) and model in MODELS:
        return model
    hint = did_you_mean(model, MODELS, cutoff=0.5)
    raise InputError([Problem("model", f"unknown model {model!r}{hint}; valid models: {', '.join(MODELS)}",
                              model)])


def model_of(result: Result) -> str:
    """The model that produced ``result`` (``"full"`` when the Result does not say)."""
    return result.settings.get("model", "full")


def simulate_model(model: str, vehicle, maneuver, initial_speed=None, initial_gear=None, duration=None, dt=1e-3,
                   output_rate=100.0, stop_on_standstill: bool = False,
                   progress: Callable[[float, float], Any] | None = None, hold_speed: bool = False,
                   method: str | None = None) -> Result:
    """Simulate ``vehicle`` through ``maneuver`` with the model ``model``.

    Parameters
    ----------
    model : str
        ``"kinematic"``, ``"linear_single_track"``, ``"single_track"`` or ``"full"``.
    vehicle, maneuver, initial_speed, initial_gear, duration, dt, output_rate, stop_on_standstill, progress
        As :func:`vdlab.sim.simulate.simulate` (units: m/s, s, Hz); the simple models call
        ``progress(duration, duration)`` once at the end.
    hold_speed : bool
        Simple models only: hold the longitudinal speed at its initial value (an ideal
        speed controller) instead of the point mass driven by the pedals.
    method : str, optional
        The full model's integration method (:func:`vdlab.sim.simulate.simulate`). The simple
        models integrate with RK4: for them only ``None`` or ``"rk4"`` is accepted.

    Returns
    -------
    Result
        ``settings["model"]`` names the model; ``notes`` say which channels are zero.
    """
    from vdlab.maneuvers import OpenLoop, resolve
    from vdlab.sim import simulate as sim

    model = check_model(model)
    problems = []
    for name, value in (("stop_on_standstill", stop_on_standstill), ("hold_speed", hold_speed)):
        if not isinstance(value, bool):
            problems.append(Problem(name, f"got {value!r}, expected True or False", value))
    if progress is not None and not callable(progress):
        problems.append(Problem("progress", f"got {progress!r}, expected a function progress(t, duration)", progress))
    if hold_speed and model == "full":
        problems.append(Problem("hold_speed", "the full model has no ideal speed controller; drive it with the "
                                "throttle (or use a closed-loop maneuver)", hold_speed))
    if method is not None and model != "full":
        problem = sim._method_problem(method)  # an unknown name
        if problem is None and method != LADDER_METHOD:
            problem = Problem("method", f"got {method!r}: the integration method applies to the full model; the "
                              f"{model} model integrates with {LADDER_METHOD!r} (leave method out)", method)
        if problem is not None:
            problems.append(problem)
    if problems:
        raise InputError(problems, source="simulate")
    if model == "full":
        result = sim.simulate(vehicle, maneuver, initial_speed=initial_speed, initial_gear=initial_gear,
                              duration=duration, dt=dt, output_rate=output_rate,
                              stop_on_standstill=stop_on_standstill, progress=progress, method=method)
        result.settings.setdefault("model", "full")
        return result
    vehicle = sim._vehicle(vehicle)
    maneuver = resolve(maneuver)
    ex, notes = sim.check_execution(vehicle, maneuver, initial_speed, initial_gear, duration, dt, output_rate,
                                    LADDER_METHOD)
    if isinstance(maneuver, OpenLoop) and maneuver.initial_gear != ex["initial_gear"]:
        maneuver = maneuver.with_changes(initial_gear=ex["initial_gear"])
    from vdlab.sim.integrators import input_step  # RK4: samples at the half steps, its stage times

    table, input_dt = maneuver.inputs(ex["duration"], input_step(LADDER_METHOD, ex["dt"]))
    sim._check_gears(vehicle, table)
    channels, stop_reason, stop_time = _run(model, vehicle, ex, table, input_dt, stop_on_standstill, hold_speed)
    if progress is not None:
        progress(stop_time, ex["duration"])
    notes = list(notes) + [f"model: {MODEL_DESCRIPTIONS[model]}", _zero_note(model)]
    if hold_speed:
        notes.append("speed held at the initial speed (ideal speed controller)")
    return Result(channels, stop_reason=stop_reason, stop_time=stop_time, vehicle=vehicle, maneuver=maneuver,
                  notes=notes, settings={**ex, "stop_on_standstill": stop_on_standstill, "model": model,
                                         "hold_speed": hold_speed})


def _run(model: str, vehicle, ex, table, input_dt, stop_on_standstill, hold_speed):
    from vdlab.model import ladder
    from vdlab.sim.channels import N_CHANNELS
    from vdlab.sim.loop import stop_reason_text

    packed = ladder.pack_ladder(vehicle, hold_speed=hold_speed)
    dt = ex["dt"]
    total = int(round(ex["duration"] / dt))
    every = max(1, int(round(1.0 / (ex["output_rate"] * dt))))
    out = np.zeros((total // every + 1, N_CHANNELS))
    x = np.zeros(ladder.N_LADDER_STATE)
    x[ladder.LX_VX] = ex["initial_speed"]
    rows, code, t_stop = ladder.ladder_loop(ladder.MODEL_CODES[model], x, packed.P, packed.tire_model,
                                            packed.tire_p, packed.gear_ratios, packed.efficiencies,
                                            np.ascontiguousarray(table, dtype=float), float(input_dt), float(dt),
                                            total, every, out, bool(stop_on_standstill))
    return out[:rows].copy(), stop_reason_text(int(code), float(t_stop)), float(t_stop)


def _zero_note(model: str) -> str:
    from vdlab.model.ladder import MODEL_CHANNELS
    from vdlab.sim.channels import CHANNEL_NAMES

    filled = set(MODEL_CHANNELS[model])
    zero = [n for n in CHANNEL_NAMES if n not in filled]
    return f"channels the {model} model does not compute are zero ({len(zero)}): {', '.join(zero)}"


DEG = 180.0 / math.pi


def compare_models(vehicle, maneuver, models, **execution) -> dict:
    """model name -> Result of the same vehicle and maneuver (a standard test: see :func:`replayed_inputs`)."""
    from vdlab.maneuvers import resolve
    from vdlab.sim import simulate as sim
    from vdlab.sim.sweep import is_standard

    vehicle = sim._vehicle(vehicle)
    maneuver = maneuver if is_standard(maneuver) else resolve(maneuver)
    if not is_standard(maneuver):
        return {name: simulate_model(name, vehicle, maneuver, **execution) for name in models}
    test = maneuver.run(vehicle, **execution)  # the full model runs the test: its series, its metrics
    replay = replayed_inputs(test)
    return {name: test if name == "full" else simulate_model(name, vehicle, replay) for name in models}


def replayed_inputs(result):
    """The driver inputs a run recorded, as an open-loop maneuver: steering-wheel angle, accelerator and
    brake pedals against time, the initial speed, and the gear held at its first value."""
    from vdlab.maneuvers import OpenLoop
    from vdlab.maneuvers.signals import Table as SignalTable

    t = tuple(float(x) for x in result.time)

    def recorded(channel):
        return SignalTable(t, tuple(float(x) for x in result[channel].to_numpy()))

    name = getattr(result.maneuver, "name", "run")
    return OpenLoop(steering_wheel=recorded("steering_wheel_angle"), throttle=recorded("throttle"),
                    brake=recorded("brake_pedal"), duration=float(result.stop_time),
                    initial_speed=float(result["speed"].iloc[0]), initial_gear=int(round(result["gear"].iloc[0])),
                    name=f"{name} (inputs of the full model's run)")


def peaks(results: dict) -> list[dict]:
    """Per model: peak |yaw rate| [deg/s], |a_y| [m/s²], |sideslip| [deg] and the final speed [km/h]."""
    rows = []
    for name, res in results.items():
        rows.append({"model": name,
                     "max_yaw_rate_deg_s": float(res["yaw_rate"].abs().max() * DEG),
                     "max_ay_m_s2": float(res["ay"].abs().max()),
                     "max_sideslip_deg": float(res["sideslip"].abs().max() * DEG),
                     "final_speed_km_h": float(res["speed"].iloc[-1] * 3.6),
                     "stop_reason": res.stop_reason})
    return rows
