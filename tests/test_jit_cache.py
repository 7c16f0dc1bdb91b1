"""The compiled-kernel cache is keyed by the sources the kernels can reach, and only those."""

from __future__ import annotations

import ast

from vdlab import jit
from vdlab.cache import PACKAGE


def _uses_jit(path) -> bool:
    """Whether the module compiles kernels: it imports ``jit`` from :mod:`vdlab.jit` (not only its cache folder)."""
    tree = ast.parse(path.read_text())
    return any(isinstance(node, ast.ImportFrom) and node.module == "vdlab.jit" and
               any(alias.name == "jit" for alias in node.names) for node in ast.walk(tree))


def test_every_module_with_kernels_is_in_the_cache_key():
    covered = {path.resolve() for path in jit._kernel_sources()}
    with_kernels = [path for path in PACKAGE.rglob("*.py") if _uses_jit(path)]
    assert with_kernels, "no kernel module found: the scan is wrong"
    missing = [str(path.relative_to(PACKAGE)) for path in with_kernels if path.resolve() not in covered]
    assert not missing, f"modules with compiled kernels outside jit.KERNEL_SOURCES: {missing}"


def test_an_app_or_cli_edit_keeps_the_compiled_loop():
    covered = {path.resolve() for path in jit._kernel_sources()}
    assert not any(part in ("app", "cli", "plots") for path in covered for part in path.relative_to(PACKAGE).parts)
