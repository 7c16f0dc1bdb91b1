"""Fuzzing of the maneuver reader: mutated maneuver files either give a maneuver whose execution data check
and whose input table samples, or raise InputError."""

import tomllib

import numpy as np
import pytest
from fuzzing import (
    damaged_bytes,
    dump_toml,
    mutate_tree,
    mutation_loop,
    record,
    report,
    time_bound,
)

import vdlab
import vdlab.maneuvers as m
from vdlab.errors import InputError
from vdlab.maneuvers import OpenLoop, loads_maneuver
from vdlab.maneuvers.open_loop import INPUT_CHANNELS, MANEUVER_KEYS
from vdlab.sim.simulate import check_execution

CAR = vdlab.load_vehicle("compact_hatchback")
BASES = [tomllib.loads(p.read_text()) for p in sorted(m.library_path().glob("*.toml"))]
BASES.append({"maneuver": {"duration": "5 s", "initial_speed": "60 km/h"},
              "steering_wheel": {"type": "sum", "terms": [{"type": "sine", "amplitude": "10 deg", "frequency": 1},
                                                          {"type": "table", "times": "0, 1, 2 s",
                                                           "values": "0, 5, 0 deg"}]},
              "throttle": {"type": "ramp", "start": 0, "rate": "10 %", "to": 0.5},
              "brake": {"type": "step", "time": "2 s", "to": 0.3},
              "gear": {"type": "constant", "value": 3}})
KEYS = [*MANEUVER_KEYS, *(c.name for c in INPUT_CHANNELS), "type", "amplitude", "frequency", "start", "end",
        "cycles", "to", "from", "rate", "time", "times", "values", "terms", "offset", "phase", "file", "value"]
SAMPLED_SECONDS = 20.0  # the input table is sampled over at most this long (at 10 ms): its size is checked apart

# absurd numbers give numpy warnings on their way to an InputError
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def usable(maneuver) -> None:
    assert isinstance(maneuver, OpenLoop)
    try:
        ex, _ = check_execution(CAR, maneuver, dt=0.01)
    except InputError:
        return  # e.g. a gear the car does not have: the run would be refused with a message
    table, _ = maneuver.inputs(min(ex["duration"], SAMPLED_SECONDS), 0.01)
    assert np.all(np.isfinite(table))


def test_mutated_maneuver_files_give_a_maneuver_or_input_error(tmp_path):
    (tmp_path / "steer.csv").write_text("time [s], steering [deg]\n0, 0\n1, 10\n2, 0\n")
    # the car's first set-up (its tire kernels may compile on a cold cache) outside any input's time bound
    usable(loads_maneuver(dump_toml(BASES[0]), base_dir=tmp_path))
    for k, rng in mutation_loop("maneuver_files"):
        tree, done = mutate_tree(rng, rng.choice(BASES), extra_keys=KEYS)
        if rng.random() < 0.1:
            tree["steering_wheel"] = {"type": "table", "file": rng.choice(["steer.csv", "/dev/zero", "missing.csv",
                                                                           ".", "steer.csv\0"])}
            done.append(f"table file {tree['steering_wheel']['file']!r}")
        text = dump_toml(tree)
        if text is None:
            continue
        data = damaged_bytes(rng, text, done, 0.15)
        try:
            with time_bound():
                usable(loads_maneuver(data.decode("utf-8", "replace"), base_dir=tmp_path))
        except InputError:
            record("maneuver_files", "InputError")
            continue
        except Exception as exc:  # noqa: BLE001 - the property: nothing but InputError
            pytest.fail(report(text, done, exc))
        record("maneuver_files", "read and sampled")
