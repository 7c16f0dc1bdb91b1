"""Imports point down the layers: the packages a lower layer must not import, deferred imports included.

The rules are the ones the code keeps today; the remaining circles (the run loop and the model share their
channel and input layouts both ways; the simulation resolves maneuvers by name) are listed in
``KNOWN_CIRCLES`` so that a new one fails here instead of growing unnoticed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "vdlab"
TOP = {"app", "cli", "docs_gen", "docs_figures", "example_notebooks"}  # user interfaces and the manual's build

# package -> packages it must never import
FORBIDDEN = {
    "errors": {"*"},
    "checks": TOP | {"model", "sim", "analysis", "maneuvers", "plots", "driver", "road", "params", "io"},
    "units": TOP | {"model", "sim", "analysis", "maneuvers", "plots", "driver", "road", "params"},
    "road": TOP | {"model", "sim", "analysis", "maneuvers", "plots", "driver", "params", "io"},
    "driver": TOP | {"analysis", "maneuvers", "sim", "plots", "estimation", "fitting", "assignments"},
    "tires": TOP | {"analysis", "maneuvers", "sim", "plots", "driver"},
    "params": TOP | {"analysis", "maneuvers", "sim", "plots", "driver"},
    "model": TOP | {"maneuvers", "plots", "estimation", "fitting", "assignments"},
    "sim": TOP | {"plots", "estimation", "fitting", "assignments"},
    "analysis": TOP | {"plots", "maneuvers", "estimation", "fitting", "assignments"},
    "maneuvers": TOP | {"plots", "estimation", "fitting", "assignments"},
    "plots": TOP | {"maneuvers", "estimation", "assignments"},
    "io": TOP | {"plots", "analysis", "estimation", "fitting", "assignments"},
    "estimation": TOP | {"plots", "assignments"},
    "fitting": TOP | {"assignments"},
    "assignments": TOP,
    "fmi": TOP,
    "gym": TOP,
}

# the circles left, each a pair of packages that import each other:
# - model/sim: the run loop calls the model, the model fills the loop's channel and input layouts;
# - model/analysis, sim/analysis: the ESC's reference and the simple models take the single-track theory;
# - sim/maneuvers: a run resolves a maneuver given by name, the maneuvers run the simulation;
# - io/maneuvers, io/sim, io/model, io/params: the run records (io.manifest) rebuild runs, the lower
#   layers read their input files through io;
# - tires/model: the tire API and the compiled tire kernels;
# - fitting/plots: the fit-recovery report of the validation page draws its figure.
KNOWN_CIRCLES = {("model", "sim"), ("model", "analysis"), ("sim", "maneuvers"), ("sim", "analysis"),
                 ("io", "maneuvers"), ("io", "sim"), ("io", "model"), ("io", "params"), ("params", "model"),
                 ("tires", "model"), ("fitting", "plots")}


def _imports(path: Path) -> set[str]:
    """The vdlab packages a module imports anywhere in it (deferred imports in functions too)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names = []
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        for name in names:
            parts = name.split(".")
            if parts[0] == "vdlab" and len(parts) > 1:
                out.add(parts[1])
    return out


def _package(path: Path) -> str:
    rel = path.relative_to(SRC).parts
    return rel[0] if len(rel) > 1 else rel[0][:-3]


GRAPH: dict[str, dict[str, list[str]]] = {}
for _path in sorted(SRC.rglob("*.py")):
    if _path.name == "__main__.py":  # entry points (python -m vdlab.app) stand above every layer
        continue
    _pkg = _package(_path)
    for _dst in _imports(_path) - {_pkg}:
        GRAPH.setdefault(_pkg, {}).setdefault(_dst, []).append(str(_path.relative_to(SRC)))


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_a_package_imports_nothing_above_it(package):
    banned = FORBIDDEN[package]
    bad = {dst: files for dst, files in GRAPH.get(package, {}).items() if "*" in banned or dst in banned}
    assert not bad, f"{package} imports {sorted(bad)} from {bad}"


def test_no_new_import_circle():
    circles = {(a, b) for a, dsts in GRAPH.items() for b in dsts if a < b and a in GRAPH.get(b, {})}
    pairs = {tuple(sorted(p)) for p in KNOWN_CIRCLES}
    assert circles <= pairs, f"new circles: {sorted(circles - pairs)}"
