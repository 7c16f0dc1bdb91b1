"""Control systems switched on and off: the same standard test run twice, its metrics side by side.

The control systems are the vehicle parameters of the brakes section named
``*_enabled`` (``brakes.abs_enabled``, ``brakes.esc_enabled``, and any such
flag the schema gains later, e.g. a traction control's): :func:`switches`
reads them from :mod:`vdlab.params.schema`, so no list of systems is kept
here. A standard maneuver that offers the comparison declares
:func:`compare_value` among its characteristic values and
:func:`off_metrics` among its metrics, and wraps its runner with
:func:`compared`. With ``compare_controls = "esc"`` the test runs with the
switch on (the decisive Result, its metrics under their own names) and off
(each metric again as ``NAME_off``); ``result.runs`` holds the runs of both,
the "on" runs first, and ``result.compared`` the decisive Result of the "off"
test. :func:`table` lays the two columns side by side.

>>> from vdlab.maneuvers.standard import run
>>> r = run("split_mu_braking", "compact_hatchback", compare_controls="abs")  # doctest: +SKIP
>>> table(r)  # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from vdlab.maneuvers import Metric, Value

__all__ = ["Switch", "switches", "compare_value", "off_metrics", "compared", "table", "NONE", "OFF_SUFFIX"]

SECTION = "brakes"
FLAG_SUFFIX = "_enabled"
NONE = "none"  # no comparison: the vehicle runs with its own switches
OFF_SUFFIX = "_off"


@dataclass(frozen=True)
class Switch:
    """One control system's switch: its short name (``esc``), parameter path and description."""

    name: str
    path: str
    description: str

    @property
    def label(self) -> str:
        """The system's name as a legend shows it (``ESC``)."""
        return self.name.upper()


def switches() -> tuple[Switch, ...]:
    """The control switches the schema declares: the ``brakes.*_enabled`` flags, in their declared order."""
    from vdlab.params.schema import iter_parameters

    out = []
    for p in iter_parameters():
        section, _, key = p.path.partition(".")
        if section == SECTION and key.endswith(FLAG_SUFFIX) and "." not in key:
            out.append(Switch(key[:-len(FLAG_SUFFIX)], p.path, p.description))
    return tuple(out)


def switch(name: str) -> Switch:
    """The switch called ``name`` (one of :func:`switches`)."""
    return next(s for s in switches() if s.name == name)


def states(vehicle) -> dict[str, bool]:
    """switch name -> whether the vehicle has that control on."""
    section = getattr(vehicle.data, SECTION)
    return {s.name: bool(getattr(section, s.path.partition(".")[2])) for s in switches()}


def state_text(switched: dict[str, bool]) -> str:
    """Control switches (name -> on, as :func:`states` gives them) in words: ``ABS on, ESC off``."""
    return ", ".join(f"{switch(n).label} {'on' if on else 'off'}" for n, on in switched.items())


def compare_value() -> Value:
    """The characteristic value that asks for the comparison (its choices: ``none`` and the switches)."""
    names = tuple(s.name for s in switches())
    return Value("compare_controls", "text", NONE,
                 "run the test with this control on and again with it off, and report both ("
                 + ", ".join(f"{s.name}: {s.path}" for s in switches())
                 + f"; {NONE}: once, with the vehicle's own switches)", "V", (NONE, *names))


def off_metrics(metrics) -> list[Metric]:
    """The declarations of the metrics of the "off" run: each metric as ``NAME_off``, same unit."""
    return [Metric(m.name + OFF_SUFFIX, m.unit, f"{m.description} — with the compared control off "
                   "(compare_controls; nan without a comparison)") for m in metrics]


def compared(runner: Callable, metrics) -> Callable:
    """The runner of a test that offers the comparison (``values["compare_controls"]``)."""
    names = [m.name for m in metrics]

    def run(vehicle, values, ex):
        import math

        from vdlab.maneuvers.standard.common import finish

        chosen = values["compare_controls"]
        if chosen == NONE:
            result = runner(vehicle, values, ex)
            return finish(result, {n + OFF_SUFFIX: math.nan for n in names}, runs=result.runs)
        path = switch(chosen).path
        on = runner(vehicle.with_changes({path: True}), values, ex)
        off = runner(vehicle.with_changes({path: False}), values, ex)
        extra = {n + OFF_SUFFIX: off.metrics.get(n, math.nan) for n in names}
        runs = list(on.runs) + list(off.runs)
        on.compared = off
        return finish(on, extra, runs=runs)

    return run


def table(result):
    """The metrics of a compared test as a DataFrame: one row per metric, its unit, the "on" and the
    "off" value (the switch's name and the two states in the column names)."""
    import pandas as pd

    from vdlab.errors import InputError, Problem

    entry = result.maneuver.entry
    chosen = result.maneuver.values.get("compare_controls", NONE)
    if chosen == NONE:
        raise InputError([Problem("compare_controls", f"the test {entry.name} ran once ({NONE}); run it with "
                                  "compare_controls = one of " + ", ".join(s.name for s in switches())
                                  + " to table a control on and off", chosen)])
    label = switch(chosen).label
    off_names = {m.name for m in off_metrics(entry.metrics)}
    rows = [{"metric": m.name, "unit": m.unit, f"{label} on": result.metrics.get(m.name),
             f"{label} off": result.metrics.get(m.name + OFF_SUFFIX)}
            for m in entry.metrics if m.name not in off_names]
    return pd.DataFrame(rows).set_index("metric")
