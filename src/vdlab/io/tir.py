"""Reader for tyre property files (``.tir``, the MDI / ADAMS / TNO format).

A ``.tir`` file is plain text made of sections::

    [SECTION]
    KEY = value $ trailing comment

- section headers are ``[NAME]``; lines that start with ``$`` or ``!`` are
  comments, and a ``$`` or ``!`` outside a quoted string starts a trailing
  comment;
- a value is a number (``1``, ``-0.11154``, ``4e-05``, Fortran ``1.0D-3``)
  or a string, usually single-quoted (``'RIGHT'``);
- the same key may appear in different sections (``MASS`` is a unit name in
  ``[UNITS]`` and the tyre mass in ``[INERTIA]``), but not twice in one;
- a few sections (``[SHAPE]``) hold a table: a ``{column names}`` line and
  rows of numbers; those rows are kept in :attr:`TirFile.tables`;
- LF and CRLF line endings are both accepted.

Every problem is reported as :class:`vdlab.errors.InputError` naming the file,
the line number and what is wrong. Values are returned as written (no unit
conversion here: :func:`vdlab.model.tires.mf61.pack_mf` converts to SI). The reader
knows no Magic Formula version: MF 5.2, 6.1 and 6.2 files read alike, and
``pack_mf`` decides from ``[MODEL] FITTYP`` which keys it uses.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from vdlab.errors import InputError, Problem
from vdlab.io.input_files import path_problem, read_bytes

__all__ = ["TirFile", "read_tir", "parse_tir"]

_SECTION = re.compile(r"^\[\s*([A-Za-z0-9_ ]+?)\s*\]$")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# a number as vdlab reads numbers (decimal point, sign, exponent), also with a Fortran D exponent (1.0D-3)
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eEdD][+-]?[0-9]+)?")

Value = float | str
# No tyre property is larger than 1e15 or, unless 0, smaller than 1e-30 in magnitude (in any unit of [UNITS]):
# beyond them a number is a typo, and in SI it would overflow or vanish (log10(0)) when the file is packed.
HUGE = 1e15
TINY = 1e-30


@dataclass(frozen=True)
class TirFile:
    """The content of a ``.tir`` file: ``sections[SECTION][KEY] -> float | str``.

    Section and key names are upper case. ``lines[(SECTION, KEY)]`` is the
    1-based line number of each entry (for messages); ``tables[SECTION]`` holds
    the numeric rows of table sections.
    """

    path: str
    sections: dict[str, dict[str, Value]]
    lines: dict[tuple[str, str], int] = field(default_factory=dict)
    tables: dict[str, list[tuple[float, ...]]] = field(default_factory=dict)

    def has(self, section: str, key: str) -> bool:
        """True when ``[section] key`` is present."""
        return key.upper() in self.sections.get(section.upper(), {})

    def get(self, section: str, key: str, default: Value | None = None) -> Value | None:
        """``[section] key`` or ``default`` when absent."""
        return self.sections.get(section.upper(), {}).get(key.upper(), default)

    def require(self, section: str, key: str) -> Value:
        """``[section] key``; a missing entry raises :class:`InputError`."""
        value = self.get(section, key)
        if value is None:
            raise InputError([Problem(f"[{section.upper()}] {key.upper()}", "is missing")], source=self.path)
        return value

    def number(self, section: str, key: str, default: float | None = None) -> float:
        """``[section] key`` as a float; absent gives ``default`` (``None``: required).

        A string where a number is expected raises :class:`InputError`.
        """
        value = self.get(section, key)
        if value is None:
            if default is None:
                self.require(section, key)
            return float(default)
        if isinstance(value, str):
            line = self.lines.get((section.upper(), key.upper()))
            where = f"line {line}: " if line else ""
            raise InputError(
                [Problem(f"{where}[{section.upper()}] {key.upper()}", f"is {value!r}, expected a number", value)],
                source=self.path,
            )
        return value


def _strip_comment(text: str) -> str:
    """Text before the first ``$`` or ``!`` that is outside quotes."""
    quote = None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "$!":
            return text[:i]
    return text


def _parse_value(raw: str) -> Value | None:
    """A number, a string, or ``None`` when ``raw`` is not a valid value."""
    raw = raw.strip()
    if len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "'\"":
        return raw[1:-1]
    if raw[:1] in "'\"":
        return None  # unterminated quote
    if _NUMBER.fullmatch(raw):
        return float(raw.replace("d", "e").replace("D", "e"))
    if re.fullmatch(r"[+-]?(nan|inf|infinity)", raw, re.IGNORECASE):
        return math.nan  # reported by the caller as not finite
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.\-/]*", raw):
        return raw  # unquoted word, e.g. TYRESIDE = RIGHT
    return None


def parse_tir(text: str, path: str = "<string>") -> TirFile:
    """Parse the text of a ``.tir`` file (see the module docstring)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    sections: dict[str, dict[str, Value]] = {}
    lines: dict[tuple[str, str], int] = {}
    tables: dict[str, list[tuple[float, ...]]] = {}
    problems: list[Problem] = []
    section: str | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped[0] in "$!":
            continue
        body = _strip_comment(stripped).strip()
        if not body:
            continue
        where = f"line {number}"
        header = _SECTION.match(body)
        if header:
            section = header.group(1).strip().upper().replace(" ", "_")
            sections.setdefault(section, {})
            continue
        if body.startswith("{"):
            if section is None:
                problems.append(Problem(where, f"table header {body!r} outside a [SECTION]", body))
            else:
                tables.setdefault(section, [])
            continue
        if "=" not in body:
            row = body.split()
            cells = tuple(float(c.replace("d", "e").replace("D", "e")) for c in row) \
                if all(_NUMBER.fullmatch(c) for c in row) else None
            if cells is not None and not all(math.isfinite(c) for c in cells):
                cells = None
            if cells is not None and section in tables:
                tables[section].append(cells)
            else:
                problems.append(Problem(where, f"cannot read {body!r}: expected 'KEY = value' or '[SECTION]'", body))
            continue
        key, _, raw = body.partition("=")
        key = key.strip().upper()
        if not _KEY.match(key):
            problems.append(Problem(where, f"{key!r} is not a valid key name (letters, digits, _)", key))
            continue
        if not raw.strip():
            problems.append(Problem(f"{where}: {key}", "has no value"))
            continue
        value = _parse_value(raw)
        if value is None:
            problems.append(Problem(f"{where}: {key}", f"value {raw.strip()!r} is not a number or a quoted string", raw.strip()))
            continue
        if isinstance(value, float) and not math.isfinite(value):
            problems.append(Problem(f"{where}: {key}", f"value {raw.strip()!r} is not a finite number", raw.strip()))
            continue
        if isinstance(value, float) and not (value == 0 or TINY <= abs(value) <= HUGE):
            problems.append(Problem(f"{where}: {key}", f"value {raw.strip()!r} is outside the range of tyre data "
                                    f"(0, or {TINY:g} to {HUGE:g} in magnitude)", raw.strip()))
            continue
        if section is None:
            problems.append(Problem(f"{where}: {key}", "appears before any [SECTION] header"))
            continue
        if key in sections[section]:
            first = lines[(section, key)]
            problems.append(Problem(f"{where}: [{section}] {key}", f"is given twice (first on line {first})"))
            continue
        sections[section][key] = value
        lines[(section, key)] = number
    if problems:
        raise InputError(problems, source=path)
    if not sections:
        raise InputError([Problem("", "no [SECTION] found: not a tyre property file")], source=path)
    return TirFile(path=path, sections=sections, lines=lines, tables=tables)


def read_tir(path: str | Path) -> TirFile:
    """Read a ``.tir`` tyre property file.

    Parameters
    ----------
    path : str or Path
        The file. LF or CRLF line endings; UTF-8 or Latin-1 text.

    Returns
    -------
    TirFile
        ``sections[SECTION][KEY]`` with floats and strings as written.

    Raises
    ------
    InputError
        The file does not exist or cannot be read, or a line is malformed
        (the message names the file and the line number).
    """
    name = str(path)[:200]
    if path_problem(path) is None and not Path(path).exists():
        raise InputError([Problem("path", f"no such tyre property file: {name}", name)])
    data = read_bytes(path, f"tyre property file {name}", where="path")
    return _parse_bytes(data, name)


@lru_cache(maxsize=32)
def _parse_bytes(data: bytes, name: str) -> TirFile:
    # a vehicle refers to the same file from each of its wheels: parse it once (TirFile is frozen)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    return parse_tir(text, path=name)
