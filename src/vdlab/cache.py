"""Where vdlab keeps its caches, and the stamp that invalidates them.

Compiled kernels (:mod:`vdlab.jit`) and validated vehicles
(:mod:`vdlab.params.vehicle`) are cached on disk under the user's cache
folder; each entry is keyed by a stamp of the source files it depends on, so
that an edited or upgraded vdlab never serves a stale entry.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Iterable

__all__ = ["user_cache_dir", "source_stamp", "remembered", "PACKAGE"]

PACKAGE = Path(__file__).resolve().parent


def remembered(store: dict, key, compute, limit: int):
    """``store[key]``, found by ``compute()`` on its first use: an in-memory memo of data derived from a vehicle
    or a tire and kept across vehicles (a sweep's cases share them), emptied once it holds ``limit`` entries."""
    if key not in store:
        if len(store) >= limit:
            store.clear()
        store[key] = compute()
    return store[key]


def user_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/vdlab``, else ``~/.cache/vdlab``."""
    return Path(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")) / "vdlab"


def source_stamp(sources: Iterable[Path]) -> str:
    """A short hash of the name, size and modification time of each source file of the package."""
    digest = hashlib.sha1()
    for path in sorted(sources):
        stat = path.stat()
        digest.update(f"{path.relative_to(PACKAGE)}:{stat.st_size}:{stat.st_mtime_ns};".encode())
    return digest.hexdigest()[:16]
