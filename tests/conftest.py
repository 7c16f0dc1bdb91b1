"""Test order: the manual's build (tests/docs/test_docs.py) runs last.

The Validation page of the manual renders the validation log that the tests
in ``tests/validation/`` write (``vdlab.docs_gen.record_validation``); pytest
collects files in path order (``tests/docs`` before ``tests/validation``), so
the docs tests are moved to the end of the session, after every case has
been recorded.

Run in parallel (``make test TEST_WORKERS=2``: pytest-xdist, ``--dist
loadgroup``), each worker runs whole groups, in this order: a module is a group (its module
fixtures, a server or a browser, start once); every module that records
validation cases, the worked examples (they fill the build's cache of example
runs) and the build are one group, ``manual``, so that the build comes after
every record and every example run; and the browser tests are one group,
``browser``, one Chromium at a time (their timings, such as the 3-D view's
frame rate, were set for one).
"""

import collections
import sys
from functools import lru_cache
from pathlib import Path

import pytest

import vdlab

TESTS = Path(__file__).resolve().parent
_DOCS_BUILD = TESTS / "docs" / "test_docs.py"
_EXAMPLES = TESTS / "docs" / "test_examples.py"
_BROWSER = ("sync_playwright", "open_page(")  # a module that drives Chromium calls one of these


@lru_cache(maxsize=None)
def xdist_group(path: Path) -> str:
    """The group of a test module's tests when the suite runs on several workers."""
    text = path.read_text(encoding="utf-8")
    if path in (_DOCS_BUILD, _EXAMPLES) or "record_validation(" in text:
        return "manual"
    if any(call in text for call in _BROWSER):
        return "browser"
    return path.relative_to(TESTS).as_posix()


def pytest_collection_modifyitems(session, config, items):
    items.sort(key=lambda item: Path(str(item.fspath)).resolve() == _DOCS_BUILD)  # stable: only moves those
    if getattr(config.option, "loadgroup", False):  # an xdist worker of --dist loadgroup (its own dist is "no")
        for item in items:
            item.add_marker(pytest.mark.xdist_group(xdist_group(Path(str(item.fspath)).resolve())))
        # the two long groups first, one to each worker (make test keeps this order: --no-loadscope-reorder)
        items.sort(key=lambda item: {"browser": 0, "manual": 1}.get(xdist_group(Path(str(item.fspath)).resolve()), 2))


# ------------------------------------------------------------------ the fuzz campaign's counts

_worker_fuzz: dict = {"seconds": None, "outcomes": collections.defaultdict(collections.Counter)}


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """A pytest-xdist worker has finished: add its fuzz counts (tests/fuzz/conftest.py) to the others'."""
    sent = getattr(node, "workeroutput", {}).get("fuzz")
    if sent and sent["outcomes"]:
        _worker_fuzz["seconds"] = sent["seconds"]
        for campaign, counts in sent["outcomes"].items():
            _worker_fuzz["outcomes"][campaign].update(counts)


def pytest_terminal_summary(terminalreporter):
    """The fuzz campaign's outcome counts (``tests/fuzz/fuzzing.py``), of this process or of every worker."""
    fuzzing = sys.modules.get("fuzzing")
    if _worker_fuzz["outcomes"]:
        seconds, outcomes = _worker_fuzz["seconds"], _worker_fuzz["outcomes"]
    elif fuzzing is not None and fuzzing.OUTCOMES:
        seconds, outcomes = fuzzing.total_seconds(), fuzzing.OUTCOMES
    else:
        return
    terminalreporter.section(f"fuzz campaign ({seconds:g} s budget; VDLAB_FUZZ_SECONDS)")
    for campaign, counts in sorted(outcomes.items()):
        total = sum(counts.values())
        parts = ", ".join(f"{n} {what}" for what, n in counts.most_common())
        terminalreporter.write_line(f"{campaign}: {total} inputs: {parts}")


@pytest.fixture(scope="session")
def car():
    """The default library vehicle, the compact hatchback (a frozen Vehicle: one for every test that asks)."""
    return vdlab.load_vehicle("compact_hatchback")


@pytest.fixture(scope="module")
def model(car):
    """Its packed model arrays (one set per test module, so that no module sees another's changes)."""
    from vdlab.model.pack import pack_vehicle

    return pack_vehicle(car)


# A run stored before a change that leaves its model alone must come back the same. The same IEEE operations in the
# same order give the same floats (vdlab.jit: no fastmath), so the comparison is exact (0 ulp), except through
# the Pacejka '89 tire: its kernel computes with its own atan, sin, exp and tan since the stored runs were made
# (vdlab.model.tires.elementary, within 2 ulp of the C library's, so that the four tires run in one vector), and
# round-off then grows to at most 3e-13 of a channel's peak over them. 1e-11 of the peak still sees any change of
# the model: a feature that should be off and acts moves its channels by orders of magnitude more.
P89_ROUND_OFF = 1e-11


@pytest.fixture
def assert_reproduces(monkeypatch):
    """``check(vehicle, actual, reference, names)``: the rows ``actual`` equal the stored ``reference`` (both
    [rows, channels], ``names`` the channels), exactly, or to round-off for a vehicle on Pacejka '89 tires.

    The stored runs also predate the Adams-Bashforth restarts at the corners of the input signals (the input
    table's row IN_NEW_PIECE, vdlab.sim.inputs), a change of the integration, not of the model: while the
    fixture is in use the maneuvers' input tables carry no such marks, so the runs integrate as they did."""
    import numpy as np

    from vdlab.maneuvers import open_loop
    from vdlab.sim.inputs import IN_NEW_PIECE

    sample = open_loop.to_inputs

    def unmarked(*args, **kwargs):
        table, input_dt = sample(*args, **kwargs)
        table[IN_NEW_PIECE] = 0.0
        return table, input_dt

    monkeypatch.setattr(open_loop, "to_inputs", unmarked)

    def check(vehicle, actual, reference, names):
        tire = vehicle.data.tire
        if all(tire.corner(w).model != "pacejka89" for w in ("fl", "fr", "rl", "rr")):
            np.testing.assert_array_max_ulp(actual, reference, maxulp=0)
            return
        peak = np.abs(reference).max(axis=0)
        excess = np.abs(actual - reference).max(axis=0) - P89_ROUND_OFF * peak
        worst = int(np.argmax(excess))
        assert excess[worst] <= 0.0, (f"{names[worst]} differs from the stored run by "
                                      f"{np.abs(actual - reference).max(axis=0)[worst]:.3g}, more than "
                                      f"{P89_ROUND_OFF:g} of its peak {peak[worst]:.3g}")

    return check
