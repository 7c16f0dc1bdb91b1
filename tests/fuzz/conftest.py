"""The fuzz campaign of the input readers (see ``fuzzing.py``): its outcome counts are printed at the end
(tests/conftest.py prints them, the counts of every worker when the suite runs on several)."""

import pytest
from fuzzing import OUTCOMES, total_seconds


def pytest_sessionfinish(session):
    if hasattr(session.config, "workeroutput"):  # a pytest-xdist worker: its counts go to the controller
        session.config.workeroutput["fuzz"] = {"seconds": total_seconds(),
                                               "outcomes": {c: dict(n) for c, n in OUTCOMES.items()}}


@pytest.fixture(autouse=True)
def _no_vehicle_cache(monkeypatch):
    # mutated files must not fill the user's cache of validated vehicles
    monkeypatch.setenv("VDLAB_VEHICLE_CACHE", "0")
