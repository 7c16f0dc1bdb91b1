"""Helpers shared by the screens: display units, the per-session vehicle, problem placement.

Everything the screens show about parameters comes from the declarations
(:func:`vdlab.params.iter_parameters`); this module only decides how a value
is shown to people (one rule table of display units) and how the vehicle of
a browser tab travels to the run worker (as TOML text, rebuilt with
:func:`vdlab.loads_vehicle`). Every message it puts in the page passes
:func:`vdlab.app.files.scrub` (no server path is shown).
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Iterable

from dash import html

import vdlab
from vdlab.app import files, limits, specs
from vdlab.errors import InputError, Problem

MAX_UPLOAD_BYTES = limits.MAX_UPLOAD_BYTES
DOCS_PREFIX = "docs/"  # the manual's pages, served by the app from the repository's docs/ folder

# display units and the vehicle store live in the Dash-free module specs (the run worker reads them too)
DISPLAY_RULES = specs.DISPLAY_RULES
display = specs.display
to_change = specs.to_change
vehicle_store = specs.vehicle_store
vehicle_from_store = specs.vehicle_from_store


def fmt(value: float, digits: int = 6) -> str:
    """A number as people read it (no trailing zeros, no exponent for ordinary sizes)."""
    if value is None:
        return ""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    text = f"{value:.{digits}g}"
    return text


def shown(value, unit: str | None, name: str = "") -> str:
    """A value in its display unit, as text (``"30 kN/m"`` style without the unit)."""
    if value is None:
        return ""
    _, factor = display(unit, name)
    return fmt(value * factor)


# -- where a problem is shown ---------------------------------------------------

@lru_cache(maxsize=1)
def parameters() -> tuple:
    from vdlab.params import iter_parameters

    return tuple(iter_parameters())


@lru_cache(maxsize=1)
def sections() -> tuple[str, ...]:
    """Every section path (``general``, ``suspension``, ``suspension.front`` ...), parents first."""
    out: list[str] = []
    for p in parameters():
        parts = p.path.split(".")[:-1]
        for i in range(1, len(parts) + 1):
            s = ".".join(parts[:i])
            if s not in out:
                out.append(s)
    return tuple(out)


def place_problems(problems: Iterable[Problem]) -> tuple[dict[str, list[str]], dict[str, list[str]], list[str]]:
    """Sort problems by where they are shown: at a field, at a section, or at the top of the form.

    A per-wheel path (``suspension.fl.spring_rate``) is shown at the section, naming the wheel.
    """
    params = {p.path for p in parameters()}
    secs = set(sections())
    at_field: dict[str, list[str]] = {}
    at_section: dict[str, list[str]] = {}
    general: list[str] = []
    for problem in problems:
        path = problem.path or ""
        if path in params:
            at_field.setdefault(path, []).append(problem.message)
            continue
        parts = path.split(".")
        for i in range(len(parts), 0, -1):
            prefix = ".".join(parts[:i])
            if prefix in secs:
                rest = ".".join(parts[i:])
                at_section.setdefault(prefix, []).append(f"{rest}: {problem.message}" if rest else problem.message)
                break
        else:
            general.append(str(problem))
    return at_field, at_section, general


def problems_of(exc: Exception) -> list[Problem]:
    if isinstance(exc, InputError):
        return exc.problems
    return [Problem("", f"{type(exc).__name__}: {exc}")]


def error_list(messages: Iterable[str], id_=None) -> html.Div:
    items = [html.Div(_cut(files.scrub(m)), className="field-error") for m in messages]
    return html.Div(items, id=id_) if id_ is not None else html.Div(items)


def _cut(text: str) -> str:
    """A message as the page shows it: at most :data:`~vdlab.app.limits.MAX_MESSAGE_CHARS` characters (a reader may
    quote a whole line of a hostile file)."""
    limit = limits.MAX_MESSAGE_CHARS
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def note(text: str, kind: str = "info", **kw) -> html.Div:
    return html.Div(files.scrub(text), className=f"note note-{kind}", **kw)


def dom_id(id_) -> str:
    """The id a component's element has in the page: a dict id as Dash writes it (keys sorted, compact JSON).

    What a ``<label htmlFor=...>`` names, so that the field of a pattern-matching id has its label."""
    if isinstance(id_, dict):
        return json.dumps(id_, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return str(id_)


def help_icon(text: str) -> html.Span:
    """The "?" beside a field: its text as a tooltip for the mouse, a tab stop that shows the text at the foot of
    the window for the keyboard (``data-help``), and the text as its name for a screen reader."""
    return html.Span("?", className="help-icon", title=text, tabIndex="0", role="img",
                     **{"aria-label": f"help: {text}", "data-help": text})


def docs_link(page: str, text: str | None = None, anchor: str = "") -> html.A:
    href = f"/{DOCS_PREFIX}{page}" + (f"#{anchor}" if anchor else "")
    return html.A(text or f"{DOCS_PREFIX}{page}" + (f"#{anchor}" if anchor else ""), href=href, target="_blank")


def repo_docs_dir() -> Path:
    """The manual's folder: ``docs/`` at the root of the source tree."""
    return Path(vdlab.__file__).resolve().parents[2] / "docs"
