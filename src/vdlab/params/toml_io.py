"""Writing vehicles as TOML, with a comment line per parameter.

Values are written in SI, exactly as held in memory, so that a saved file
loads back into an equal vehicle. Each key gets the description and unit of
its declaration as a comment, which makes the file editable by hand.
"""

from __future__ import annotations

import tomli_w

from vdlab.params import schema

__all__ = ["dumps_vehicle"]


def _comment(path: str) -> str | None:
    try:
        p = schema.parameter(path)
    except KeyError:
        return None
    unit = f" [{p.unit}]" if p.unit and p.unit != "1" else ""
    typical = f" (typical {p.typical[0]:g} to {p.typical[1]:g})" if p.typical else ""
    return f"# {p.description}{unit}{typical}"


def dumps_vehicle(data: dict, comments: bool = True) -> str:
    """TOML text of a vehicle's plain SI dict (see ``Vehicle.to_dict``)."""
    lines = ["# vdlab vehicle file. Values are SI unless a string gives a unit (\"90 km/h\", \"2.5 deg\")."]
    for group in schema.GROUPS + schema.OPTIONAL_GROUPS:
        section = data.get(group, {})
        subsections = {k: v for k, v in section.items() if isinstance(v, dict)}
        scalars = {k: v for k, v in section.items() if not isinstance(v, dict)}
        if scalars:
            lines += ["", f"[{group}]"]
            lines += _keys(scalars, group, comments)
        for name, sub in subsections.items():
            lines += ["", f"[{group}.{name}]"]
            lines += _keys(sub, f"{group}.{name}", comments)
    return "\n".join(lines) + "\n"


def _keys(values: dict, prefix: str, comments: bool) -> list[str]:
    out = []
    for key, value in values.items():
        if comments:
            c = _comment(f"{prefix}.{key}")
            if c:
                out.append(c)
        out.append(tomli_w.dumps({key: value}).rstrip("\n"))
    return out
