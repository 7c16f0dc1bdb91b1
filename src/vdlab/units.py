"""Physical units at the boundary: strings with units in, SI floats out.

Files, options and forms accept a plain number (taken as SI) or a string with
a unit (``"90 km/h"``, ``"2.5 deg"``, ``"6000 rpm"``, ``"30 kN/m"``).
Conversion happens once, at load time; inside vdlab every value is a float in
SI (m, kg, s, N, rad, rad/s).

The text is *parsed*, never evaluated: a value is one number (decimal point,
optional sign and exponent: ``-1.5e3``) followed by an optional unit
expression in a small grammar::

    expression := term (("*" | "·" | "/" | " ") term)*
    term       := (name | "(" expression ")") [("^" | "**") integer | superscript]
    name       := letters (digits and "_" after the first), or "%", "‰", "°"

with integer exponents of one digit, parentheses at most
:data:`~vdlab.limits.MAX_UNIT_DEPTH` deep and at most
:data:`~vdlab.limits.MAX_UNIT_NAMES` names; a ``1`` may stand as a
numerator (``"1/s"``). Only the unit *names* are looked up in pint's
registry; the arithmetic on them is done here. Anything else ("2 3",
"1.2.3 m", "1/0 kg", "10**400 kg") is a :class:`UnitError` saying what was
expected; a decimal comma ("0,55 m") is answered with "use a decimal point:
0.55 m". Angles count as a dimension of their own (pint treats the radian
as 1): "30 deg" is not a fraction, "30 %" not an angle, "5 Hz" not an
angular speed.

Lists (``"1000, 2000, 3000 rpm"``) are read by :func:`to_si_list`: items
separated by commas, the unit once after the last number or after every
number; an empty item (a trailing or doubled comma) is an error.
"""

from __future__ import annotations

import math
import numbers
import re
import threading
from functools import lru_cache

from vdlab import limits

__all__ = ["to_si", "to_si_list", "UnitError", "describe_unit", "display_unit", "from_si", "to_quantity",
           "magnitude_in"]


class UnitError(ValueError):
    """A value that cannot be read as a quantity in the expected unit."""


_REGISTRY: list = []  # the one pint registry of the process, made on first use
_REGISTRY_LOCK = threading.Lock()


def registry():
    """pint's unit registry, one per process: units of two registries cannot be combined, so threads that
    convert their first values at the same moment (the app's requests) must not each build one."""
    if not _REGISTRY:
        with _REGISTRY_LOCK:
            if not _REGISTRY:
                import pint

                # cache_folder=":auto:" keeps the parsed definitions on disk: the registry then builds in
                # a tenth of the time in every later process
                _REGISTRY.append(pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:"))
    return _REGISTRY[0]


# Words for the units vdlab declares, used in messages ("expected a speed").
_KIND = {
    "m": "a length",
    "kg": "a mass",
    "s": "a time",
    "N": "a force",
    "N*m": "a torque",
    "rad": "an angle",
    "rad/s": "an angular speed",
    "m/s": "a speed",
    "m/s^2": "an acceleration",
    "N/m": "a stiffness",
    "N*s/m": "a damping coefficient",
    "N/rad": "a cornering stiffness",
    "kg*m^2": "a moment of inertia",
    "Pa": "a pressure",
    "kg/m^3": "a density",
    "m^2": "an area",
    "m^4": "a second moment of area",
    "s/m": "an inverse speed",
    "s^2/m^2": "an inverse squared speed",
    "N*m/rad": "a torsional stiffness",
    "rad/m": "an angle per length",
    "rad/m^2": "an angle per squared length",
    "rad/N": "an angle per force",
    "rad/(N*m)": "an angle per moment",
    "W": "a power",
    "1": "a dimensionless number",
}

# Units shown to people (plots, tables): degrees, km/h, rpm.
_DISPLAY = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("rad/s", 1.0), "m/s": ("km/h", 3.6)}


def describe_unit(unit: str) -> str:
    kind = _KIND.get(unit)
    return f"{kind} ({unit})" if kind and unit != "1" else (kind or unit)


def display_unit(unit: str) -> tuple[str, float]:
    """The unit people read for an SI unit, and the factor from SI to it."""
    return _DISPLAY.get(unit, (unit, 1.0))


def to_si(value, unit: str) -> float:
    """Convert a number (SI) or a string with a unit to a float in ``unit``.

    Raises :class:`UnitError` with a message that names the value and the
    expected unit.
    """
    if type(value) is float:  # the common case, an SI number: no abstract-class checks (every validation)
        number = value
    elif isinstance(value, bool) or (isinstance(value, numbers.Number) and not isinstance(value, numbers.Real)):
        raise UnitError(f"got {value!r}, expected a number or a string with a unit, {describe_unit(unit)}")
    elif isinstance(value, numbers.Real):
        try:
            number = float(value)
        except OverflowError:
            raise UnitError(f"got {value!r}, expected a finite number") from None
    elif isinstance(value, str):
        number = _parse(value, unit)
    else:
        raise UnitError(
            f"got {_short(value)} ({type(value).__name__}), expected a number or a string with a unit, "
            f"{describe_unit(unit)}"
        )
    if not math.isfinite(number):
        raise UnitError(f"got {_short(value)}, expected a finite number")
    return number


def to_si_list(value, unit: str) -> tuple[float, ...]:
    """A list of numbers or unit strings, or one string ``"1, 2, 3 unit"``, in SI.

    Raises :class:`UnitError` naming the item (``item 2: ...``, counted from 0).
    """
    if isinstance(value, str):
        value = _split_list(value, unit)
    if not isinstance(value, (list, tuple)):
        raise UnitError(f"got {_short(value)}, expected a list of numbers (or a string '1, 2, 3 {unit}')")
    out = []
    for i, item in enumerate(value):
        try:
            out.append(to_si(item, unit))
        except UnitError as exc:
            raise UnitError(f"item {i}: {exc}") from None
    return tuple(out)


def from_si(value: float, unit: str, target: str) -> float:
    """Convert an SI float in ``unit`` to ``target`` (declared unit names, for display)."""
    return float(registry().Quantity(value, _declared(unit)).to(_declared(target)).magnitude)


def to_quantity(text: str):
    """``text`` (a number and an optional unit expression, the grammar of :func:`to_si`) as a pint Quantity;
    a bare number is dimensionless."""
    if not isinstance(text, str):
        raise UnitError(f"got {_short(text)} ({type(text).__name__}), expected a string such as {_EXAMPLE}")
    number, rest = _split(text)
    unit = _expression(rest, text) if rest else registry().dimensionless
    if not math.isfinite(number):
        raise UnitError(f"got {_short(text)}, expected a finite number")
    return registry().Quantity(number, unit)


def magnitude_in(quantity, unit: str) -> float:
    """The magnitude of a pint ``quantity`` in ``unit`` (a declared or display unit name), or a UnitError when
    the dimensions differ (an angle and a plain number count as different, as everywhere in vdlab)."""
    import pint

    target = _declared(unit) if unit in ("1", "") else _registry_unit(unit) or _declared(unit)
    if not isinstance(quantity, pint.Quantity):
        quantity = registry().Quantity(float(quantity), registry().dimensionless)
    given = quantity.units
    if _angle_power(given) != _angle_power(target) or quantity.dimensionality != target.dimensionality:
        raise UnitError(f"a value in {given:~} ({_kind_of(given)}) cannot be given in {unit}")
    return float(quantity.to(target).magnitude)


# -- the parser -----------------------------------------------------------------------------------

_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_INTEGER = re.compile(r"[+-]?[0-9]+")
_DECIMAL_COMMA = re.compile(r"[+-]?[0-9]*,[0-9]+")
_MULTIPLY = "*·⋅×"
_FRACTIONS = ("percent", "permille", "ppm")  # the dimensionless units a value may carry
_SYMBOLS = "%‰°"  # one-character unit names
_SUPERSCRIPT = {"⁰": 0, "¹": 1, "²": 2, "³": 3, "⁴": 4, "⁵": 5, "⁶": 6, "⁷": 7, "⁸": 8, "⁹": 9}
_EXAMPLE = "a number and a unit such as '90 km/h' or '2.5e3 N*m'"


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


@lru_cache(maxsize=4096)
def _parse(text: str, unit: str) -> float:
    """``text`` in ``unit`` (cached: the same strings come back with every maneuver and vehicle read; a
    conversion made once is kept on disk for later processes, :func:`_kept`)."""
    number, rest = _split(text)
    if not rest:
        return number  # a bare number: SI
    kept = _kept()
    key = f"{unit}\n{text}"
    if key in kept:
        return kept[key]
    value = _convert(number, rest, text, unit)
    _keep(kept, key, value)
    return value


def _convert(number: float, rest: str, text: str, unit: str) -> float:
    """The number times its unit expression ``rest``, in ``unit``, by pint (the dimensions checked)."""
    given = _expression(rest, text)
    target = _declared(unit)
    angles_differ = _angle_power(given) != _angle_power(target)
    if angles_differ or given.dimensionality != target.dimensionality:
        kind = f" ({_kind_of(given)})" if angles_differ else ""
        raise UnitError(f"{text!r} has the unit {given:~}{kind}, expected {describe_unit(unit)}")
    import pint

    try:
        return float(registry().Quantity(number, given).to(target).magnitude)
    except (pint.errors.PintError, ArithmeticError) as exc:  # e.g. an offset unit in a product (degC*m)
        raise UnitError(f"cannot convert {text!r} to {describe_unit(unit)} ({exc})") from None


# -- conversions kept across processes ----------------------------------------------------------------------
# pint's import and registry cost a process about 0.2 s and 13 MB, for the few unit strings a run reads (the
# library maneuvers' "80 km/h", an option's "50 km/h"). Each conversion that succeeded is kept as its SI float
# (pint's own result, so a value is the same float with or without the file) in one small JSON file under the
# user's cache folder, named after this module's and pint's versions; later processes read those strings
# without pint. Failures are never kept: a wrong unit is explained by pint's parse each time.
# VDLAB_UNIT_CACHE=0 turns it off.
KEPT_LIMIT = 2048  # conversions kept at most (a sweep over thousands of strings stops adding at this size)
_KEEP_LOCK = threading.Lock()


@lru_cache(maxsize=1)
def _kept_path():
    import importlib.util
    import os
    from pathlib import Path

    from vdlab import __version__
    from vdlab.cache import source_stamp, user_cache_dir

    if os.environ.get("VDLAB_UNIT_CACHE", "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    spec = importlib.util.find_spec("pint")  # finds the package without importing it
    pint_file = Path(spec.origin) if spec is not None and spec.origin else None
    try:
        pint_stamp = f"{pint_file.stat().st_size}-{pint_file.stat().st_mtime_ns}" if pint_file else "none"
        stamp = source_stamp([Path(__file__).resolve(), Path(limits.__file__).resolve()])
    except (OSError, ValueError):
        return None
    base = Path(os.environ["VDLAB_CACHE_DIR"]) if os.environ.get("VDLAB_CACHE_DIR") else user_cache_dir()
    return base / f"units-{__version__}-{stamp}-{pint_stamp}.json"


@lru_cache(maxsize=1)
def _kept() -> dict:
    """The conversions kept on disk, ``"unit\\ntext"`` -> SI float (empty when the file is missing or unreadable)."""
    path = _kept_path()
    return {} if path is None else _read_kept(path)


def _read_kept(path) -> dict:
    """The entries of the file that can be served: a text key, a finite float (a missing, damaged or foreign
    file gives none)."""
    import json

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {k: v for k, v in data.items() if isinstance(k, str) and type(v) is float and math.isfinite(v)}


def _keep(kept: dict, key: str, value: float) -> None:
    """Add a conversion and write the file atomically (merged with what other processes wrote meanwhile); a
    cache that cannot be written is skipped."""
    path = _kept_path()
    if path is None or len(kept) >= KEPT_LIMIT or not math.isfinite(value):
        return
    with _KEEP_LOCK:  # the app converts on several threads: one writer at a time, the dict never resized mid-dump
        kept[key] = value
        _write_kept(path, kept)


def _write_kept(path, kept: dict) -> None:
    import json
    import os
    import tempfile

    tmp = None
    try:
        for k, v in _read_kept(path).items():  # what other processes kept meanwhile
            if len(kept) >= KEPT_LIMIT:
                break
            kept.setdefault(k, v)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".units-", suffix=".json")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(kept, f)
        os.replace(tmp, path)
    except OSError:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _split(text: str) -> tuple[float, str]:
    """The number at the start of ``text`` and the rest, stripped."""
    if len(text) > limits.MAX_QUANTITY_CHARS:
        raise UnitError(f"got a text of {len(text)} characters, expected {_EXAMPLE} "
                        f"(at most {limits.MAX_QUANTITY_CHARS} characters)")
    stripped = text.strip()
    if not stripped:
        raise UnitError(f"got an empty string, expected {_EXAMPLE}")
    comma = _DECIMAL_COMMA.match(stripped)
    if comma:
        fixed = stripped[:comma.end()].replace(",", ".") + stripped[comma.end():]
        raise UnitError(f"cannot read {text!r}: use a decimal point: {fixed}")
    match = _NUMBER.match(stripped)
    if not match:
        if re.match(r"[+-]?(nan|inf)", stripped, re.IGNORECASE):
            raise UnitError(f"got {text!r}, expected a finite number")
        raise UnitError(f"cannot read {text!r}: expected {_EXAMPLE}")
    return float(match.group()), stripped[match.end():].strip()


class _Tokens:
    """The tokens of a unit expression: ("name", text), ("int", n), ("op", char), ("(", ""), (")", "")."""

    def __init__(self, text: str, whole: str):
        self.whole = whole
        self.items: list[tuple[str, object]] = []
        i, n = 0, len(text)
        while i < n:
            c = text[i]
            if c.isspace():
                i += 1
                if self.items and self.items[-1][0] != "space":
                    self.items.append(("space", " "))
                continue
            if c.isalpha() or c in _SYMBOLS:
                j = i + 1
                if c not in _SYMBOLS:
                    while j < n and (text[j].isalpha() or text[j] in "0123456789_"):
                        j += 1
                self.items.append(("name", text[i:j]))
                i = j
            elif text.startswith("**", i) or c == "^":
                self.items.append(("op", "^"))
                i += 2 if c == "*" else 1
            elif c in _MULTIPLY:
                self.items.append(("op", "*"))
                i += 1
            elif c in "/()":
                self.items.append(("op", c))
                i += 1
            elif c in "0123456789+-":
                m = _INTEGER.match(text, i)
                if not m:
                    self.fail(f"unexpected {c!r}")
                self.items.append(("int", m.group()))
                i = m.end()
            elif c in _SUPERSCRIPT or c == "⁻":
                j = i + 1 if c == "⁻" else i
                while j < n and text[j] in _SUPERSCRIPT:
                    j += 1
                if j == i + (c == "⁻"):
                    self.fail("a superscript minus without a digit")
                digits = "".join(str(_SUPERSCRIPT[d]) for d in text[i + (c == "⁻"):j])
                self.items.append(("sup", ("-" if c == "⁻" else "") + digits))
                i = j
            else:
                self.fail(f"unexpected character {c!r}")
        if self.items and self.items[-1][0] == "space":
            self.items.pop()
        # a space is a multiplication only between two factors ("N m"), elsewhere it is nothing
        kept = []
        for k, item in enumerate(self.items):
            if item[0] == "space":
                before, after = kept[-1], self.items[k + 1]
                if (before[0] in ("name", "int", "sup") or before == ("op", ")")) and \
                        (after[0] == "name" or after == ("op", "(")):
                    kept.append(("op", "*"))
                continue
            kept.append(item)
        self.items = kept
        self.pos = 0

    def fail(self, why: str):
        raise UnitError(f"cannot read {self.whole!r}: {why}; expected {_EXAMPLE}")

    def peek(self):
        return self.items[self.pos] if self.pos < len(self.items) else ("end", "")

    def take(self):
        item = self.peek()
        self.pos += 1
        return item


@lru_cache(maxsize=1024)
def _expression(text: str, whole: str):
    """The pint unit of a unit expression (the grammar of the module docstring)."""
    tokens = _Tokens(text, whole)
    names = sum(1 for kind, _ in tokens.items if kind == "name")
    if names > limits.MAX_UNIT_NAMES:
        tokens.fail(f"{names} unit names, at most {limits.MAX_UNIT_NAMES}")
    unit = _product(tokens, 0)
    if tokens.peek()[0] != "end":
        tokens.fail(f"unexpected {tokens.peek()[1]!r}")
    return unit


def _product(tokens: _Tokens, depth: int):
    unit = _power(tokens, depth, numerator=True)
    while tokens.peek() in (("op", "*"), ("op", "/")):
        op = tokens.take()[1]
        factor = _power(tokens, depth, numerator=False)
        unit = unit * factor if op == "*" else unit / factor
    return unit


def _power(tokens: _Tokens, depth: int, numerator: bool):
    kind, value = tokens.take()
    if kind == "name":
        unit = _lookup(value, tokens.whole)
    elif (kind, value) == ("op", "("):
        if depth >= limits.MAX_UNIT_DEPTH:
            tokens.fail(f"parentheses nested more than {limits.MAX_UNIT_DEPTH} deep")
        unit = _product(tokens, depth + 1)
        if tokens.take() != ("op", ")"):
            tokens.fail("a '(' without its ')'")
    elif kind == "int" and value == "1" and numerator and tokens.peek() == ("op", "/"):
        unit = registry().dimensionless  # "1/s"
    else:
        tokens.fail(f"{value!r} where a unit name should be" if kind != "end" else "the unit ends where a unit "
                    "name should follow")
    kind, value = tokens.peek()
    if (kind, value) == ("op", "^"):
        tokens.take()
        kind, value = tokens.take()
        if kind != "int":
            tokens.fail("'^' must be followed by an integer exponent")
        unit = unit ** _exponent(value, tokens)
    elif kind == "sup":
        tokens.take()
        unit = unit ** _exponent(value, tokens)
    return unit


def _exponent(text: str, tokens: _Tokens) -> int:
    n = int(text)
    if abs(n) > limits.MAX_UNIT_EXPONENT:
        tokens.fail(f"exponent {n}, expected an integer from -{limits.MAX_UNIT_EXPONENT} to "
                    f"{limits.MAX_UNIT_EXPONENT}")
    return n


def _lookup(name: str, whole: str):
    unit = _registry_unit(name)
    if unit is None:
        raise UnitError(f"cannot read {whole!r}: unknown unit {name!r}; expected {_EXAMPLE}")
    return unit


@lru_cache(maxsize=512)
def _registry_unit(name: str):
    """One unit name in pint's registry, or None (a name alone: no arithmetic is left for pint to evaluate)."""
    import pint

    try:
        unit = registry().parse_units(name)
    except (pint.errors.PintError, AttributeError, ValueError, TypeError):
        return None
    if unit.dimensionless and _angle_power(unit) == 0 and str(unit) not in _FRACTIONS:
        return None  # a number in disguise (pi, dozen): not a unit
    return unit


@lru_cache(maxsize=64)
def _declared(unit: str):
    """The pint unit of a unit vdlab declares ("N*m/rad", "1")."""
    ureg = registry()
    return ureg.dimensionless if unit in ("1", "") else ureg.parse_units(unit)


def _angle_power(unit) -> int:
    """The power of the radian in ``unit`` (pint counts the radian as 1; vdlab keeps it apart)."""
    root = registry().get_root_units(unit)[1]
    return int(round(dict(root._units).get("radian", 0)))


def _kind_of(unit) -> str:
    power = _angle_power(unit)
    if unit.dimensionless:
        return {0: "a dimensionless number", 1: "an angle"}.get(power, f"radian^{power}")
    angle = "" if power == 0 else f", with radian^{power}"
    return f"dimension {unit.dimensionality}{angle}"


def _split_list(text: str, unit: str) -> list[str]:
    """``"1, 2, 3 rpm"`` -> ``["1 rpm", "2 rpm", "3 rpm"]``; every item checked, none empty."""
    if len(text) > limits.MAX_LIST_CHARS:
        raise UnitError(f"got a list of {len(text)} characters, at most {limits.MAX_LIST_CHARS}")
    if not text.strip():
        raise UnitError(f"got an empty string, expected a list of numbers such as '1, 2, 3 {unit}'")
    glued = re.search(r"[0-9],[0-9]", text)
    if glued:
        raise UnitError(f"cannot read {_short(text)}: a comma between digits ({glued.group()!r}); write a "
                        f"decimal point ({glued.group().replace(',', '.')!r}) and separate the numbers with "
                        f"', ' ('1, 2, 3 {unit}')")
    items = [item.strip() for item in text.split(",")]
    for i, item in enumerate(items):
        if not item:
            where = "a trailing comma" if i == len(items) - 1 and i > 0 else "a doubled or leading comma"
            raise UnitError(f"item {i} of {_short(text)} is empty ({where}); expected '1, 2, 3 {unit}'")
    plain = [bool(_NUMBER.fullmatch(item)) for item in items]
    if all(plain):
        return items
    if not any(plain):
        return items  # a unit after every number
    for i, item in enumerate(items):
        if not plain[i] and not _NUMBER.match(item):
            raise UnitError(f"item {i} of {_short(text)} is {item!r}, not a number (a comma before the unit?); "
                            f"expected '1, 2, 3 {unit}'")
    if not plain[-1] and all(plain[:-1]):
        _, suffix = _split(items[-1])
        return [f"{item} {suffix}" for item in items[:-1]] + [items[-1]]
    k = plain.index(True) if not plain[0] else plain.index(False)
    raise UnitError(f"item {k} of {_short(text)}: give the unit once, after the last number ('1, 2, 3 {unit}'), "
                    "or after every number")
