"""The .tir reader: line endings, comments, strings, repeated keys, errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from vdlab.errors import InputError
from vdlab.io.tir import parse_tir, read_tir

ROOT = Path(__file__).resolve().parents[2]
TIR = ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir"

SMALL = """$ a comment line
! another comment line
[UNITS]
LENGTH = 'meter'
MASS   = 'kg'          $ the unit of mass
[MODEL]
FITTYP = 61            $Magic Formula version
TYRESIDE = 'RIGHT SIDE $ not a comment'
PROPERTY_FILE_FORMAT = USER
[INERTIA]
MASS = 17.451 ! tyre mass
SMALL = 4e-05
FORTRAN = 1.5D-3
[SHAPE]
{radial width}
 1.0    0.0
 1.0    0.4
"""


def test_sample_file_lf_and_crlf_agree(tmp_path):
    raw = TIR.read_bytes()
    assert b"\r\n" in raw  # the shipped file is CRLF
    lf = tmp_path / "lf.tir"
    lf.write_bytes(raw.replace(b"\r\n", b"\n"))
    crlf, unix = read_tir(TIR), read_tir(lf)
    assert crlf.sections == unix.sections and crlf.lines == unix.lines
    assert len(crlf.sections) == 21  # the sections listed in the data README
    assert crlf.get("UNITS", "MASS") == "kg" and crlf.get("INERTIA", "MASS") == 17.451
    assert crlf.get("MODEL", "TYRESIDE") == "RIGHT" and crlf.get("MODEL", "FITTYP") == 61.0
    assert crlf.get("ROLLING_COEFFICIENTS", "QSY4") == 4e-05
    assert crlf.lines[("LATERAL_COEFFICIENTS", "PCY1")] == 197  # 1-based line of 'PCY1 = 1.4759' (grep -n)


def test_comments_strings_and_tables():
    tir = parse_tir(SMALL, "small.tir")
    assert tir.get("UNITS", "MASS") == "kg" and tir.get("INERTIA", "MASS") == 17.451
    assert tir.get("MODEL", "TYRESIDE") == "RIGHT SIDE $ not a comment"  # '$' inside quotes is kept
    assert tir.get("MODEL", "PROPERTY_FILE_FORMAT") == "USER"
    assert tir.get("INERTIA", "SMALL") == 4e-05 and tir.get("INERTIA", "FORTRAN") == 1.5e-3
    assert tir.tables["SHAPE"] == [(1.0, 0.0), (1.0, 0.4)]
    assert parse_tir(SMALL.replace("\n", "\r\n")).sections == tir.sections
    assert tir.number("INERTIA", "MASS") == 17.451 and tir.number("INERTIA", "IXX", 0.5) == 0.5


def test_missing_key_names_section_and_key():
    tir = parse_tir(SMALL, "small.tir")
    with pytest.raises(InputError, match=r"small\.tir: \[LATERAL_COEFFICIENTS\] PCY1: is missing"):
        tir.require("LATERAL_COEFFICIENTS", "PCY1")
    with pytest.raises(InputError, match=r"line 5: \[UNITS\] MASS: is 'kg', expected a number"):
        tir.number("UNITS", "MASS")


@pytest.mark.parametrize(
    "line, message",
    [
        ("PCY1 1.4759", r"line 3: cannot read 'PCY1 1.4759'"),
        ("PCY1 = ", r"line 3: PCY1: has no value"),
        ("PCY1 = 1.2.3", r"line 3: PCY1: value '1.2.3' is not a number"),
        ("PCY1 = 'open", r"line 3: PCY1: value \"'open\" is not a number"),
        ("PCY1 = nan", r"line 3: PCY1: value 'nan' is not a finite number"),
        ("1PCY = 2", r"line 3: '1PCY' is not a valid key name"),
        ("PDY1 = 2", r"line 3: \[LATERAL_COEFFICIENTS\] PDY1: is given twice \(first on line 2\)"),
    ],
)
def test_malformed_line_names_its_number(line, message):
    text = f"[LATERAL_COEFFICIENTS]\nPDY1 = 1.0\n{line}\n"
    with pytest.raises(InputError, match=message) as err:
        parse_tir(text, "bad.tir")
    assert str(err.value).startswith("bad.tir: ")


def test_key_before_section_and_empty_file():
    with pytest.raises(InputError, match=r"line 1: FITTYP: appears before any \[SECTION\]"):
        parse_tir("FITTYP = 61\n[MODEL]\n")
    with pytest.raises(InputError, match=r"no \[SECTION\] found"):
        parse_tir("$ only a comment\n")


def test_nonexistent_path(tmp_path):
    missing = tmp_path / "nope.tir"
    with pytest.raises(InputError, match=r"no such tyre property file: .*nope\.tir"):
        read_tir(missing)
    with pytest.raises(InputError, match=r"cannot read the tyre property file"):
        read_tir(tmp_path)  # a directory


@pytest.mark.parametrize("value", ["1_0", "1.2.3", "١٢"])  # float() read 1_0 as 10 and the Arabic digits as 12
def test_numbers_follow_the_vdlab_grammar(value):
    with pytest.raises(InputError, match=f"line 2: PCY1: value '{value}' is not a number"):
        parse_tir(f"[LATERAL_COEFFICIENTS]\nPCY1 = {value}\n")


@pytest.mark.parametrize("path, fragment", [
    ("/dev/zero", "not a regular file"),  # read_bytes never returned before
    ("tyre\0.tir", "NUL character"),
])
def test_paths_that_are_not_files(path, fragment):
    with pytest.raises(InputError, match=fragment):
        read_tir(path)


def test_a_vehicle_with_a_broken_tir_file_is_refused_at_load(tmp_path):
    # a file `vdlab check` accepted and `vdlab run` refused: the .tir is now read when the vehicle is
    import vdlab
    from vdlab.params.toml_io import dumps_vehicle

    bad = tmp_path / "bad.tir"
    bad.write_text(TIR.read_text().replace("FNOMIN", "FNOMIN_X", 1))
    data = vdlab.load_vehicle("compact_hatchback").to_dict()
    data["tire"]["front"] = {**data["tire"]["front"], "model": "mf", "tir_file": "bad.tir"}
    from vdlab.params import loads_vehicle

    with pytest.raises(InputError) as info:
        loads_vehicle(dumps_vehicle(data), base_dir=tmp_path)
    assert any(p.path == "tire.front.tir_file" and "FNOMIN" in p.message for p in info.value.problems)


@pytest.mark.parametrize("value", ["1e300", "-2e16", "1e-320"])
def test_numbers_beyond_tyre_data_are_refused(value):
    # 1e300 kN overflows in SI; 1e-320 m x 1e-320 N/m vanishes in the MF 5.2 contact-length log10
    with pytest.raises(InputError, match=f"line 2: PCY1: value '{value}' is outside the range of tyre data"):
        parse_tir(f"[LATERAL_COEFFICIENTS]\nPCY1 = {value}\n")


def test_mf62_keys_read_like_any_other():
    # an MF 6.2 file is the MF 6.1 layout with FITTYP 62 and a few more keys; the reader knows no version
    text = TIR.read_text().replace("FITTYP                   =    61", "FITTYP                   =    62")
    text = text.replace("[VERTICAL]\n", "[VERTICAL]\nQ_CAM1 = 0.9 $camber deflection\nQ_FCY2 = -0.5\n")
    tir = parse_tir(text, "mf62.tir")
    assert tir.get("MODEL", "FITTYP") == 62.0
    assert tir.get("VERTICAL", "Q_CAM1") == 0.9 and tir.get("VERTICAL", "Q_FCY2") == -0.5
    assert tir.lines[("VERTICAL", "Q_CAM1")] == tir.lines[("VERTICAL", "Q_FCY2")] - 1
    assert tir.sections.keys() == read_tir(TIR).sections.keys()
