"""The model comparison as a job of the run worker (no Dash here: the worker imports this module).

:func:`compare_task` rebuilds the tab's vehicle and maneuver and runs them
through the models picked, as ``vdlab compare`` does
(:func:`vdlab.sim.ladder.compare_models`): a standard test is run by the full
model (by its runner) and its recorded inputs drive the simpler models
(:func:`vdlab.sim.ladder.replayed_inputs`). Each simulation is checked
against the app's size limits first. The results come back as payloads
(:func:`vdlab.app.tasks.payload`), one per model; a model that cannot run the
maneuver gives its reason instead of a payload, and the others still run.
"""

from __future__ import annotations

from vdlab.app import specs, tasks
from vdlab.errors import InputError


def compare_task(report, simulate, vehicle_store: dict, maneuver_spec: dict | None, models: list,
                 execution: dict) -> dict:
    """model -> ``{"payload": ...}`` or ``{"error": reason}``, in the order of ``models``."""
    from vdlab.sim.ladder import replayed_inputs
    from vdlab.sim.ladder import check_model, simulate_model

    vehicle = specs.vehicle_from_store(vehicle_store)
    maneuver = specs.build(maneuver_spec)
    models = [check_model(m) for m in models]
    out: dict = {}
    if specs.is_standard(maneuver):
        test = tasks.simulate_one(lambda f, note=None: report(0.5 * f, note), simulate, vehicle, maneuver,
                                  execution)
        maneuver = replayed_inputs(test)
        execution = {}
    else:
        test = None
    for i, model in enumerate(models):
        report(i / len(models), f"{model} ({i + 1} of {len(models)})")
        try:
            if model == "full" and test is not None:
                result = test
            elif model == "full" and simulate is not None:
                tasks.check_size(vehicle, maneuver, execution)
                result = simulate(vehicle, maneuver, **execution)
            else:
                tasks.check_size(vehicle, maneuver, execution)
                result = simulate_model(model, vehicle, maneuver, **execution)
        except InputError as exc:
            out[model] = {"error": "; ".join(str(p) for p in exc.problems)}
            continue
        out[model] = {"payload": tasks.payload(result)}
    report(1.0, f"{len(models)} models")
    return out
