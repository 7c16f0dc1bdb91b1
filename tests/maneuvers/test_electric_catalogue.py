"""The electric library car is a car like any other: ``vdlab check`` accepts it and every standard maneuver of
the catalogue runs on it with its default settings to the end, with finite metrics (those that open the
clutch run unchanged: the electric drive has none, and a released accelerator gives no torque). About 30 s."""

import math

from typer.testing import CliRunner

import vdlab
from vdlab import maneuvers
from vdlab.cli import app

CAR = "compact_electric"
# metrics that are undefined for this car by their definition: its lateral acceleration does not overshoot
# its steady state after a step steer (vdlab.analysis.metrics.step_response: nan without overshoot)
UNDEFINED = {("step_steer_response", "ay_peak_time")}
STANDARD = [entry for entry in maneuvers.describe() if entry.kind == "standard"]


def test_vdlab_check_accepts_the_electric_car():
    result = CliRunner().invoke(app, ["check", CAR])
    assert result.exit_code == 0, result.output


def test_every_standard_maneuver_runs_on_the_electric_car():
    car = vdlab.load_vehicle(CAR)
    failures = []
    for entry in STANDARD:
        try:
            result = maneuvers.get(entry.name).run(car)
        except Exception as exc:  # noqa: BLE001 - every maneuver is tried; the failures are listed together
            failures.append(f"{entry.name}: {type(exc).__name__}: {exc}")
            continue
        declared = {m.name: m for m in entry.metrics}
        missing = set(declared) - set(result.metrics)
        bad = {k: v for k, v in result.metrics.items() if isinstance(v, float) and not math.isfinite(v)
               and not (k in declared and "nan" in declared[k].description)  # declared as nan in some cases
               and (entry.name, k) not in UNDEFINED}
        if missing or bad:
            failures.append(f"{entry.name}: missing metrics {sorted(missing)}, non-finite metrics {bad}")
    assert not failures, "\n".join(failures)
    # the longitudinal tests read the motor: the theory's 0-100 km/h and top speed are the electric drive's
    result = maneuvers.get("acceleration_0_100").run(car)
    assert result.metrics["shifts"] == 0  # one gear
    assert math.isclose(result.metrics["acceleration_time"], result.metrics["theory_time"], rel_tol=0.03)
