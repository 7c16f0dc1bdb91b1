"""What a run's set-up keeps between runs: each memo follows the data it is derived from.

A run packs its vehicle and checks it every time, so the set-up keeps a tire file's nominal values (per version
of the file) and a vehicle's typical-range warnings (per vehicle content). These tests change the data under
each memo and expect the new value, computed by hand from the changed data.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import vdlab
from vdlab.params.derived import tire_values
from vdlab.sim.stability import typical_range_warnings

LIBRARY = Path(vdlab.__file__).parent / "library"
G = 9.81  # the gravity of the vehicle data (vdlab.params.derived)


@pytest.fixture()
def suv_copy(tmp_path):
    """The SUV beside its own copy of the Magic Formula tire file (radius and stiffness from the file)."""
    (tmp_path / "tires").mkdir()
    shutil.copy(LIBRARY / "tires" / "MagicFormula61_Parameters.tir", tmp_path / "tires")
    shutil.copy(LIBRARY / "suv.toml", tmp_path / "suv.toml")
    return tmp_path


def _set_tir_value(path: Path, key: str, value: str) -> None:
    lines = path.read_text(encoding="latin-1").splitlines(keepends=True)
    for i, line in enumerate(lines):
        if line.split("=")[0].strip() == key:
            lines[i] = f"{key:<25}=    {value}    $edited\n"
    path.write_text("".join(lines), encoding="latin-1")
    stamp = path.stat().st_mtime + 10.0  # a later version of the file, whatever the clock's resolution
    os.utime(path, (stamp, stamp))


def test_tire_values_come_from_the_file_and_follow_its_edits(suv_copy):
    """Loaded radius r0 - (m g / 4) / kz with the file's UNLOADED_RADIUS and VERTICAL_STIFFNESS, before and
    after the file's stiffness is edited (the nominal values are read once per version of the file)."""
    tir = suv_copy / "tires" / "MagicFormula61_Parameters.tir"
    car = vdlab.load_vehicle(suv_copy / "suv.toml")
    quarter = car.data.general.mass * G / 4
    first = tire_values(car, "fl")
    assert first["unloaded_radius"] == pytest.approx(0.3943, rel=1e-12)
    assert first["vertical_stiffness"] == pytest.approx(314931.2969, rel=1e-12)
    assert first["loaded_radius"] == pytest.approx(0.3943 - quarter / 314931.2969, rel=1e-12)

    _set_tir_value(tir, "VERTICAL_STIFFNESS", "250000.0")
    edited = tire_values(vdlab.load_vehicle(suv_copy / "suv.toml"), "fl")
    assert edited["vertical_stiffness"] == pytest.approx(250000.0, rel=1e-12)
    assert edited["loaded_radius"] == pytest.approx(0.3943 - quarter / 250000.0, rel=1e-12)


def test_tire_values_of_a_missing_file_say_what_is_wrong(suv_copy):
    car = vdlab.load_vehicle(suv_copy / "suv.toml")
    (suv_copy / "tires" / "MagicFormula61_Parameters.tir").unlink()
    with pytest.raises(vdlab.InputError):
        tire_values(car, "fl")


def test_typical_range_warnings_belong_to_the_vehicle_content():
    car = vdlab.load_vehicle("compact_hatchback")
    odd = car.with_changes({"resistances.drag_coefficient": 5.0})
    assert typical_range_warnings(car) == []
    warned = typical_range_warnings(odd)
    assert len(warned) == 1 and "resistances.drag_coefficient = 5 " in warned[0]
    warned.append("a caller's own line")  # each call hands out its own list
    assert typical_range_warnings(odd) == warned[:1]
    back = odd.with_changes({"resistances.drag_coefficient": car.data.resistances.drag_coefficient})
    assert typical_range_warnings(back) == []


def test_a_run_to_its_end_keeps_every_row_and_an_early_stop_its_own():
    """A full run's channel rows are the run's own array (no copy), an early stop's are trimmed to its rows."""
    full = vdlab.simulate("compact_hatchback", "step_steer", duration=0.5)
    assert len(full) == 51 and full.data.flags.owndata and full.stop_reason == "end"
    stopped = vdlab.simulate("compact_hatchback", vdlab.maneuvers.OpenLoop(duration=20.0, brake=1.0),
                             initial_speed=5.0, stop_on_standstill=True)
    assert stopped.stop_reason != "end" and len(stopped) < 2001
    assert stopped.data.flags.owndata and np.isfinite(stopped.data).all()
