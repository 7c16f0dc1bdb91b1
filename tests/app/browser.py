"""What the browser tests share: Debian's Chromium driven by Playwright, where the screenshots go, one page
per module on a server of ``app_process``, and the helpers that reach the app's fields (Dash's dict ids, the
screen tabs, dropdowns).

A module calls :func:`sync_api` at import: it skips the module when Playwright or Chromium is missing.
"""

from __future__ import annotations

import json
import re
import shutil
from contextlib import contextmanager
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
ROOT = Path(__file__).resolve().parents[2]
SHOTS = ROOT / "out" / "screenshots"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
FIRST_PAGE = "#group-general .param-row"  # the vehicle form: the page has loaded


def sync_api():
    """Playwright's sync API; skips the calling module when Playwright, Chromium or Dash is missing."""
    api = pytest.importorskip("playwright.sync_api", reason="Playwright for Python is not installed")
    if shutil.which(CHROMIUM) is None:
        pytest.skip(f"Chromium is not installed at {CHROMIUM}", allow_module_level=True)
    pytest.importorskip("dash", reason="dash is not installed")
    return api


@contextmanager
def open_page(url: str, width: int = 1400, height: int = 1000, args=ARGS, timeout_ms: int = 30_000,
              ready: str | None = FIRST_PAGE, ready_ms: int = 60_000, before=None, **page_options):
    """A headless Chromium page on ``url``, once ``ready`` (a selector) is there; closed on exit.
    ``before(page)`` runs before the page loads (e.g. to listen for its errors)."""
    SHOTS.mkdir(parents=True, exist_ok=True)
    with sync_api().sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=list(args), headless=True)
        page = browser.new_page(viewport={"width": width, "height": height}, **page_options)
        page.set_default_timeout(timeout_ms)
        if before is not None:
            before(page)
        page.goto(url)
        if ready:
            page.wait_for_selector(ready, timeout=ready_ms)
        try:
            yield page
        finally:
            browser.close()


def pid(**parts) -> str:
    """The DOM id Dash gives a dict id (keys sorted, compact JSON), as a CSS selector."""
    return "[id='" + json.dumps(parts, sort_keys=True, separators=(",", ":")) + "']"


def tab(page, key):
    page.click(f"#tab-{key}")
    page.wait_for_selector(f"#screen-{key}", state="visible")


def pick(page, dropdown_id, text):
    """Choose the option ``text`` of a dropdown: open it, filter by typing, click the option itself."""
    page.click(f"#{dropdown_id}")
    search = page.locator("input.dash-dropdown-search:visible")
    search.first.wait_for()
    search.first.fill(text)  # the focus may be on the selected option, not in the search field
    option = page.locator("[role=option] .dash-options-list-option-text",
                          has_text=re.compile(f"^\\s*{re.escape(text)}\\s*$"))
    option.first.click()
    page.wait_for_selector(f"#{dropdown_id}:has-text('{text}')")
    page.keyboard.press("Escape")


def set_field(page, selector, value):
    page.fill(selector, value)
    page.press(selector, "Enter")


def wait_done(row, timeout_ms: int = 60_000) -> None:
    """Wait until the job row ``row`` (a locator) has ended; a failed job fails the test with the row's text."""
    row.locator(".job-done, .job-failed").first.wait_for(timeout=timeout_ms)
    if row.locator(".job-failed").count():
        pytest.fail(f"the job failed: {row.inner_text()}")
