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


def _folder(base, name, age_days, now):
    import os

    folder = base / name
    folder.mkdir()
    (folder / "kernel.nbc").write_bytes(b"x" * 10)
    os.utime(folder, (now - age_days * 86400, now - age_days * 86400))
    return folder


def test_stale_cache_folders_of_other_source_trees_are_removed(tmp_path):
    import time

    from vdlab.cache import prune_stale

    now = time.time()
    current = _folder(tmp_path, "numba-" + "a" * 16, 40, now)  # in use now, whatever its age
    recent = _folder(tmp_path, "numba-" + "b" * 16, 1, now)  # another install used it yesterday
    second = _folder(tmp_path, "numba-" + "c" * 16, 30, now)  # old, but one of the three most recently used
    stale = [_folder(tmp_path, "numba-" + ch * 16, 31 + i, now) for i, ch in enumerate("def")]
    foreign = _folder(tmp_path, "numba-not-ours", 90, now)  # a name vdlab does not make: never touched
    removed = prune_stale(current, jit.CACHE_FOLDER_NAME)
    assert sorted(removed) == sorted(stale)
    assert all(not f.exists() for f in stale)
    assert current.exists() and recent.exists() and second.exists() and foreign.exists()
    assert time.time() - current.stat().st_mtime < 60  # marked as used
    assert prune_stale(current, jit.CACHE_FOLDER_NAME) == []  # nothing more to remove


def test_pruning_skips_what_it_cannot_read(tmp_path):
    from vdlab.cache import prune_stale

    assert prune_stale(tmp_path / "missing", jit.CACHE_FOLDER_NAME) == []  # no folder: nothing, no error


def test_the_kernel_cache_folder_is_named_as_pruning_expects():
    import re

    assert re.fullmatch(jit.CACHE_FOLDER_NAME, jit.cache_dir().name)
