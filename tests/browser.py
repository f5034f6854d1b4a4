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


#: What a local page may ask for: its own server on this machine, and what needs no network.
LOCAL = ("http://127.0.0.1:", "ws://127.0.0.1:", "file:", "data:")


@contextmanager
def offline_page() -> Iterator[tuple[Any, list[str], list[str]]]:
    """A page in a headless Chromium with the network cut off, the URLs it asked for beyond
    ``file:`` and ``data:``, and the errors it logged: (page, requests, errors)."""
    with _page(offline=True, allowed=("file:", "data:")) as opened:
        yield opened


@contextmanager
def local_page() -> Iterator[tuple[Any, list[str], list[str]]]:
    """A page in a headless Chromium that may reach servers on 127.0.0.1 and nothing else: every other
    request (and WebSocket) is recorded and refused. (page, requests, errors), as :func:`offline_page`."""
    with _page(offline=False, allowed=LOCAL) as opened:
        page, requests, _ = opened
        page.route("**/*", lambda route: _local_only(route, LOCAL))
        page.on("websocket", lambda ws: None if ws.url.startswith(LOCAL) else requests.append(ws.url))
        yield opened


def _local_only(route: Any, allowed: tuple[str, ...]) -> None:
    """Let a request through to an allowed address, refuse any other (it is recorded by ``_page``)."""
    if route.request.url.startswith(allowed):
        route.continue_()
    else:
        route.abort()


@contextmanager
def _page(*, offline: bool, allowed: tuple[str, ...]) -> Iterator[tuple[Any, list[str], list[str]]]:
    """The shared part: launch Chromium (or skip), open a page that records each request whose URL
    does not start with one of ``allowed`` and each error it logs, and close the browser afterwards."""
    exe = chromium_path()
    if exe is None:
        pytest.skip("no Chromium installed (apt-get install chromium, or set CURVEGUARD_CHROMIUM)")
    sync_api = pytest.importorskip("playwright.sync_api")
    requests: list[str] = []
    errors: list[str] = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, headless=True, args=["--no-sandbox"])
        try:
            context = browser.new_context(offline=offline)
            page = context.new_page()
            page.on("request", lambda r: None if r.url.startswith(allowed) else requests.append(r.url))
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            yield page, requests, errors
        finally:
            browser.close()
