"""A failed test of a running app server shows the end of that server's output (its request log, a callback's
traceback) with the failure: a browser test that times out says little about what the server did meanwhile."""

from __future__ import annotations

import pytest

import app_process

LOG_TAIL = 4000  # characters of each server's output shown with a failure


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.failed and app_process.RUNNING:
        for proc in list(app_process.RUNNING):
            try:
                text = app_process.output(proc)
            except (OSError, ValueError):  # stopped and closed meanwhile
                continue
            report.sections.append((f"app server {proc.args[2]} (last {LOG_TAIL} characters)", text[-LOG_TAIL:]))
