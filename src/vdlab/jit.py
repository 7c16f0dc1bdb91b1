"""One place for the compiler options of every compiled kernel.

All kernels are plain functions on floats and float64 arrays compiled with
``@jit``. Options are fixed here so that every kernel caches its machine code
on disk (a second process starts without recompiling), keeps IEEE semantics
(no fastmath: results must not depend on the compiler's reordering) and uses
NumPy's error model (a division by zero gives inf/nan that the run loop
detects and reports, instead of raising inside compiled code).

Numba's cache checks only the source file of the function it compiles, not
the kernels it calls in other modules, so an edited tire kernel could leave
a stale vehicle loop in the cache. The cache therefore lives in a folder
named after a fingerprint of every source file the kernels can reach (the
compiled layers and the modules whose constants they read, ``KERNEL_SOURCES``):
any change there starts a fresh cache, while an edit of the app, the command
line, the plots or the calculators keeps the compiled loop. It is under ``$NUMBA_CACHE_DIR`` when that is
set, else under the user's cache folder (``~/.cache/vdlab``). The folders of earlier source trees are
removed once unused for two weeks (the three most recently used are kept: other installs may share the
cache), so upgrades and edits do not fill the disk.

Setting ``NUMBA_DISABLE_JIT=1`` runs the same functions as plain Python, for
debugging and coverage.
"""

from __future__ import annotations

import os
from pathlib import Path

import numba

from vdlab.cache import PACKAGE, prune_stale, source_stamp, user_cache_dir

__all__ = ["jit", "cache_dir", "run_loop_cached"]

# the folders and modules holding kernels, or the constants and layouts the kernels read when they compile
KERNEL_SOURCES = ("driver", "model", "road", "sim", "params", "jit.py", "cache.py", "tires.py", "units.py",
                  "limits.py", "errors.py")


def _kernel_sources():
    for name in KERNEL_SOURCES:
        path = PACKAGE / name
        yield from (path.rglob("*.py") if path.is_dir() else [path])


def cache_dir() -> Path:
    """The folder where compiled kernels of this exact source tree are cached."""
    base = Path(os.environ["NUMBA_CACHE_DIR"]) if os.environ.get("NUMBA_CACHE_DIR") else user_cache_dir()
    return base / f"numba-{source_stamp(_kernel_sources())}"


def run_loop_cached() -> bool:
    """Whether the compiled run loop of this source tree and the batch kernel that calls it are on disk: a
    fresh process loads them in seconds; without them, the first simulation compiles the model
    (:data:`vdlab.limits.COMPILE_ESTIMATE_S`)."""
    try:
        folder = cache_dir()
        return any(folder.glob("sim_*/loop.run_loop-*.nbc")) and any(folder.glob("sim_*/batch.run_batch-*.nbc"))
    except OSError:
        return False


CACHE_FOLDER_NAME = r"numba-[0-9a-f]{16}"  # the folders cache_dir() names (the ones pruning may remove)


def _use_cache_dir() -> None:
    try:
        folder = cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # read-only home: fall back to numba's default (__pycache__)
        return
    numba.config.CACHE_DIR = str(folder)
    prune_stale(folder, CACHE_FOLDER_NAME)  # the folders of earlier source trees, unused for two weeks


_use_cache_dir()

# The batch kernel runs cases on numba's threads. GNU OpenMP, numba's default layer where libgomp is present,
# is not fork-safe: a process forked after a parallel run (a sweep's worker pool, the app's job workers) hangs
# at its first parallel launch. 'forksafe' picks TBB or else the built-in workqueue; a user's
# NUMBA_THREADING_LAYER is kept.
if not os.environ.get("NUMBA_THREADING_LAYER"):
    numba.config.THREADING_LAYER = "forksafe"


def _has_runtime_option() -> bool:
    """Whether this numba takes the ``_nrt`` target option (every release since 0.4x; a private name, so a
    numba without it compiles every kernel with its runtime: slower, the same results)."""
    try:
        from numba.core.options import DefaultOptions
    except ImportError:
        return False
    return hasattr(DefaultOptions, "_nrt")


_RUNTIME_OPTION = _has_runtime_option()


def jit(func=None, *, nrt: bool = False, **overrides):
    """Compile ``func`` with vdlab's fixed options (``@jit`` or ``@jit()``).

    ``nrt``: numba's runtime (reference-counted arrays) for a kernel that allocates arrays (``np.zeros``) or
    calls one that does; every other kernel runs without it. The model's stages hand views of the run's work
    and parameter arrays down to their helpers hundreds of times an evaluation, and with the runtime each view
    is an atomic increment and decrement of its array's count: 17 % of a warm process's CPU samples ran those
    two (``perf``, NRT_incref and NRT_decref, a loop of 10-s runs), and in the batch kernel both threads
    counted on the same stacked arrays. A kernel without the runtime only borrows the arrays it is given, so
    none may return a new array; one that allocates without ``nrt=True`` fails to compile at its
    ``np.zeros``. (numba's ``_nrt`` target option.)
    """
    options = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}
    if _RUNTIME_OPTION:
        options["_nrt"] = nrt
    options.update(overrides)
    if func is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(func)
