"""Where vdlab keeps its caches, and the stamp that invalidates them.

Compiled kernels (:mod:`vdlab.jit`) and validated vehicles
(:mod:`vdlab.params.vehicle`) are cached on disk under the user's cache
folder; each entry is keyed by a stamp of the source files it depends on, so
that an edited or upgraded vdlab never serves a stale entry.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import time
from pathlib import Path
from typing import Iterable

__all__ = ["user_cache_dir", "source_stamp", "remembered", "prune_stale", "PACKAGE"]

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


STALE_AFTER_S = 14 * 86400.0  # a cache folder of another source tree unused this long is removed
KEEP_NEWEST = 3  # the most recently used folders kept whatever their age (other installs may still use them)


def prune_stale(current: Path, pattern: str, stale_after_s: float = STALE_AFTER_S, keep: int = KEEP_NEWEST) -> list:
    """Mark ``current`` as used now and remove its stale siblings; returns the folders removed.

    Every edit or upgrade of the kernel sources starts a new cache folder beside the old ones (11-20 MB of
    machine code each), so without pruning the user's cache grows with every version ever run. A sibling is
    stale when its name matches ``pattern`` (a regular expression: only folders vdlab names), it is not one of
    the ``keep`` most recently used and it has not been used for ``stale_after_s``. "Used" is the folder's
    modification time, which each process sets on the folder it uses. Errors (a folder another process is
    removing, no permission) skip that folder: pruning never stops a run."""
    try:
        os.utime(current)
        siblings = [p for p in current.parent.iterdir()
                    if p != current and p.is_dir() and re.fullmatch(pattern, p.name)]
        siblings.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    except OSError:
        return []
    now, removed = time.time(), []
    for folder in siblings[max(keep - 1, 0):]:  # the current folder is one of the kept
        try:
            if now - folder.stat().st_mtime > stale_after_s:
                shutil.rmtree(folder)
                removed.append(folder)
        except OSError:
            continue
    return removed
