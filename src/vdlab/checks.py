"""Checks of function arguments: each returns the value in the form the caller needs, or raises an
:class:`~vdlab.errors.InputError` naming the argument, the value given and what was expected.

They sit below every other layer (the driver models, the theory, the maneuvers all check their arguments
with them), beside :mod:`vdlab.errors`.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.errors import InputError, Problem

__all__ = ["check_positive", "check_nonnegative", "check_array", "check_choice"]


def check_positive(name: str, value, allow_zero: bool = False) -> float:
    """``value`` as a float, or an InputError naming ``name`` if it is not finite and > 0 (>= 0)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError([Problem(name, f"expected a number, got {value!r}", value)]) from None
    if not math.isfinite(x) or x < 0.0 or (x == 0.0 and not allow_zero):
        want = "a finite number >= 0" if allow_zero else "a finite number > 0"
        raise InputError([Problem(name, f"got {value!r}, expected {want}", value)])
    return x


def check_nonnegative(name: str, value) -> float:
    """``value`` as a float >= 0, or an InputError naming ``name``."""
    return check_positive(name, value, allow_zero=True)


def check_array(name: str, value, minimum: float | None = None, strict: bool = False) -> np.ndarray:
    """``value`` as a float array of finite numbers (optionally all >= or > ``minimum``)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError([Problem(name, f"expected numbers, got {value!r}", value)]) from None
    bad = ~np.isfinite(arr)
    if minimum is not None:
        bad |= (arr <= minimum) if strict else (arr < minimum)
    if bad.any():
        first = arr[bad].flat[0]
        want = "finite values" if minimum is None else f"finite values {'>' if strict else '>='} {minimum:g}"
        raise InputError([Problem(name, f"got {first!r} ({int(bad.sum())} bad of {arr.size}), expected {want}",
                                  float(first))])
    return arr


def check_choice(name: str, value, options) -> str:
    """``value`` if it is one of ``options``, else an InputError listing them."""
    if value not in options:
        raise InputError([Problem(name, f"got {value!r}, expected one of {', '.join(map(repr, options))}",
                                  value)])
    return value
