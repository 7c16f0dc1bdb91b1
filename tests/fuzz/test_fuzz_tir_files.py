"""Fuzzing of the .tir reader: mutated tyre property files either read and pack (MF 6.1 / 6.2 / 5.2 coefficients,
nominal values) or raise InputError."""

import math
import warnings

import pytest
from fuzzing import (
    NUMBERS,
    STRINGS,
    damaged_bytes,
    mutation_loop,
    random_text,
    record,
    report,
    time_bound,
)

from vdlab.errors import InputError
from vdlab.io.tir import read_tir
from vdlab.model.tires.mf61 import mf_nominal, pack_mf
from vdlab.params.vehicle import library_path

BASE = (library_path() / "tires" / "MagicFormula61_Parameters.tir").read_text()
_MF62 = BASE.replace("FITTYP                   =    61", "FITTYP                   =    62").replace(
    "[VERTICAL]\n", "[VERTICAL]\nQ_FCY2 = 0.5\nQ_FYS1 = 0.01\nQ_CAM1 = 0.9\nQ_CAM3 = 0.6\n")  # MF 6.2 vertical keys
BASES = [BASE, BASE.replace("FITTYP                   =    61", "FITTYP                   =    52"), _MF62]  # 6.1 5.2 6.2
assert len(set(BASES)) == 3 and "Q_CAM1" in _MF62
_UNITS = ["'meter'", "'mm'", "'inch'", "'furlong'", "'newton'", "'kN'", "'kg'", "'second'", "'radian'", "'deg'",
          "'pascal'", "'bar'", "'psi'", "meter", "''", "'METER'"]


def _mutate_lines(rng, text: str) -> tuple[str, list[str]]:
    lines = text.split("\n")
    done = []
    for _ in range(rng.randint(1, 4)):
        k = rng.randrange(len(lines))
        line = lines[k]
        op = rng.random()
        if "=" in line and op < 0.55:
            key = line.split("=")[0]
            value = rng.choice([repr(rng.choice(NUMBERS)), rng.choice(STRINGS), random_text(rng),
                                rng.choice(_UNITS), f"{rng.uniform(-1e3, 1e3):.6g}", "1.0D+400", "'open", "1e-320"])
            lines[k] = f"{key}= {value}"
        elif op < 0.65:
            lines[k] = ""
        elif op < 0.72:
            lines.insert(k, line)
        elif op < 0.8:
            lines[k] = rng.choice(["[", "[]", "[UNITS", "{a b}", "1 2 3", "= 1", "KEY =", "[MODEL]", "$", "!x"])
        elif op < 0.9 and "=" in line:
            key, _, value = line.partition("=")
            lines[k] = f"{key.strip()[:-1] or 'X'}={value}"
        else:
            lines[k] = random_text(rng, 40)
        done.append(f"line {k + 1}: {lines[k][:60]!r}")
    return "\n".join(lines), done


def test_mutated_tir_files_pack_or_raise_input_error(tmp_path):
    for k, rng in mutation_loop("tir_files"):
        text, done = _mutate_lines(rng, rng.choice(BASES))
        data = damaged_bytes(rng, text, done, 0.2)
        path = tmp_path / f"tyre{k % 8}.tir"
        path.write_bytes(data)
        try:
            with time_bound(), warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                tir = read_tir(path)
                p = pack_mf(tir)
                nominal = mf_nominal(tir)
        except InputError:
            record("tir_files", "InputError")
            continue
        except Exception as exc:  # noqa: BLE001 - the property: nothing but InputError
            pytest.fail(report(text, done, exc))
        # the one warning packing gives is the MF 6.2 vertical-model one
        assert all("MF 6.2 vertical-model keys" in str(w.message) for w in caught), [str(w.message) for w in caught]
        # what the vehicle and the tire kernel read is finite in SI
        assert all(math.isfinite(v) for v in p) and all(math.isfinite(v) for v in nominal.values()), done
        record("tir_files", "read and packed")
