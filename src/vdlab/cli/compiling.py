"""What a command says before a run that compiles the model.

The compiled run loop is cached on disk per version of the sources (:mod:`vdlab.jit`); a first run after an
install or an update compiles it, which takes about :data:`vdlab.limits.COMPILE_ESTIMATE_S`. Without a word,
that wait reads as a frozen command: the commands that simulate say so once, on stderr, and ``vdlab run`` shows
a spinner while it lasts (on a terminal; elsewhere the line alone).
"""

from __future__ import annotations

from vdlab.cli.errors import err_console
from vdlab.limits import COMPILE_ESTIMATE_S

__all__ = ["cached", "announce", "spinner"]


def cached() -> bool:
    """Whether the compiled model of this version is on disk (a run then starts in seconds)."""
    from vdlab.jit import run_loop_cached  # imports numba: only once a run is about to start

    return run_loop_cached()


def announce() -> None:
    """The one line that says the next run compiles the model, and for how long."""
    err_console.print(f"compiling the model: the first run after an install or an update waits about "
                      f"{COMPILE_ESTIMATE_S:.0f} s (2-core laptop); later runs start in seconds", highlight=False)


def spinner():
    """A spinner on stderr while the model compiles (a context)."""
    return err_console.status("compiling the model", spinner="dots")
