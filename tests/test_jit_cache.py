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


def test_kernels_count_references_only_where_they_allocate():
    import numpy as np
    import pytest
    from numba.core.errors import TypingError

    from vdlab.model.derivatives import new_work, rhs
    from vdlab.sim.loop import run_loop

    # the model's stages borrow the run's arrays (no atomic counts on their views); the loop that allocates
    # the run's buffers keeps numba's runtime, and so does the function that makes a work array
    assert rhs.targetoptions["_nrt"] is False
    assert run_loop.targetoptions["_nrt"] is True and new_work.targetoptions["_nrt"] is True

    @jit.jit(cache=False)
    def allocates(n):
        return np.zeros(n).sum()

    with pytest.raises(TypingError, match="zeros"):  # loud at compile time, never a dangling array at run time
        allocates(3)

    @jit.jit(cache=False, nrt=True)
    def allowed(n):
        return np.zeros(n).sum() + n

    assert allowed(3) == 3.0
