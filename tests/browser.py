"""A real headless browser for the page tests: Chromium from the system's packages (Debian's
``chromium``; ``CURVEGUARD_CHROMIUM`` names another binary), driven by Playwright. Where none is
installed the page tests skip with one line saying how to get one (``.ci/run`` installs it)."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def chromium_path() -> str | None:
    """The Chromium binary to drive, or None."""
    named = os.environ.get("CURVEGUARD_CHROMIUM")
    if named:
        return named if Path(named).is_file() else None
    return next((p for p in map(shutil.which, NAMES) if p), None)


@contextmanager
def offline_page() -> Iterator[tuple[Any, list[str], list[str]]]:
    """A page in a headless Chromium with the network cut off, the URLs it asked for beyond
    ``file:`` and ``data:``, and the errors it logged: (page, requests, errors)."""
    exe = chromium_path()
    if exe is None:
        pytest.skip("no Chromium installed (apt-get install chromium, or set CURVEGUARD_CHROMIUM)")
    sync_api = pytest.importorskip("playwright.sync_api")
    requests: list[str] = []
    errors: list[str] = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, headless=True, args=["--no-sandbox"])
        try:
            context = browser.new_context(offline=True)
            page = context.new_page()
            page.on(
                "request", lambda r: None if r.url.startswith(("file:", "data:")) else requests.append(r.url)
            )
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            yield page, requests, errors
        finally:
            browser.close()
