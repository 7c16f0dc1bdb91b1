"""Each library car estimated from its brochure subset is a car like any other: ``vdlab check`` accepts the
written file, and every standard maneuver of the catalogue runs on it with its default settings to the end,
with finite metrics.

This is the second half of the estimation's promise (the first, that its key outputs are close to the full
car's, is tests/estimation/test_leave_one_out.py): a file that validates but that a standard test cannot run,
or runs into a non-finite state, would leave a student with nothing. About 9 s per car.

``make test`` runs the catalogue on one estimated car, the library's default; the five others run in
``make test-long`` (marker ``long``). One car is enough for the default run: every car goes through the same
estimation and the same maneuvers, and ``vdlab check`` still reads each car's estimated file here; what the
other five add is their brochure numbers, which a change of the estimation or a maneuver can still trip.
"""

import math

import pytest
from typer.testing import CliRunner

import vdlab
from vdlab import maneuvers
from vdlab.cli import app
from vdlab.estimation import estimate
from vdlab.estimation.leave_one_out import brochure

STANDARD = [entry for entry in maneuvers.describe() if entry.kind == "standard"]


def _may_be_nan(entry, name: str) -> bool:
    """A metric the catalogue declares as undefined in some cases (its description says when it is nan)."""
    declared = {m.name: m for m in entry.metrics}
    return name not in declared or "nan" in declared[name].description


# the estimation from a brochure knows engine cars (an electric car's brochure has no engine points)
ENGINE_CARS = [n for n in vdlab.list_vehicles() if vdlab.load_vehicle(n).data.electric_drive is None]


REPRESENTATIVE = "compact_hatchback"  # the library's default car, the one make test takes through the catalogue
_written: dict = {}


def _estimated_file(name: str, tmp_path_factory):
    """The car estimated from its brochure and written to a file (once per session and car)."""
    if name not in _written:
        path = tmp_path_factory.mktemp("estimated") / f"{name}.toml"
        estimate(brochure(vdlab.load_vehicle(name))).save(path)
        _written[name] = path
    return _written[name]


@pytest.fixture(scope="module", params=ENGINE_CARS)
def estimated_file(request, tmp_path_factory):
    return _estimated_file(request.param, tmp_path_factory)


def test_the_catalogue_has_the_standard_tests():
    names = {entry.name for entry in STANDARD}
    assert len(names) >= 15 and {"constant_radius", "sine_with_dwell", "double_lane_change"} <= names


def test_the_default_run_takes_an_estimated_car_through_the_catalogue():
    assert REPRESENTATIVE in ENGINE_CARS  # else every car of the catalogue test would be left to make test-long


def test_vdlab_check_accepts_the_estimated_file(estimated_file):
    result = CliRunner().invoke(app, ["check", str(estimated_file)])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("name", [name if name == REPRESENTATIVE else pytest.param(name, marks=pytest.mark.long)
                                  for name in ENGINE_CARS])
def test_every_standard_maneuver_runs_on_the_estimated_car(name, tmp_path_factory):
    estimated_file = _estimated_file(name, tmp_path_factory)
    car = vdlab.load_vehicle(estimated_file)
    failures = []
    for entry in STANDARD:
        name = entry.name
        try:
            result = maneuvers.get(name).run(car)
        except Exception as exc:  # noqa: BLE001 - every maneuver is tried; the failures are listed together
            failures.append(f"{name}: {type(exc).__name__}: {exc}")
            continue
        missing = {m.name for m in entry.metrics} - set(result.metrics)
        bad = {k: v for k, v in result.metrics.items() if isinstance(v, float) and not math.isfinite(v)
               and not _may_be_nan(entry, k)}
        if missing or bad:
            failures.append(f"{name}: missing metrics {sorted(missing)}, non-finite metrics {bad}")
    assert not failures, f"{estimated_file.stem} (estimated):\n" + "\n".join(failures)
