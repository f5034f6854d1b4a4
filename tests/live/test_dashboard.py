"""The live dashboard: its page, its WebSocket, and the page in a real (headless) browser."""

from __future__ import annotations

import asyncio
import json
import re
import threading
import urllib.request
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import pytest
from tornado.websocket import websocket_connect

from curveguard.errors import LiveError
from curveguard.live.dashboard import Dashboard, page_html, state_json
from tests.browser import local_page

TIMEOUT_S = 20.0


def _wait_for(condition: Any, what: str) -> None:
    """Poll ``condition()`` until true, failing after a generous :data:`TIMEOUT_S`."""
    done = threading.Event()
    for _ in range(int(TIMEOUT_S / 0.02)):
        if condition():
            return
        done.wait(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def test_the_page_is_self_contained() -> None:
    html = page_html()
    refs = re.findall(r"""\b(?:src|href)\s*=\s*["']?([^"'\s>]*)""", html, flags=re.IGNORECASE)
    assert all(r.startswith(("data:", "#")) for r in refs), refs
    assert "http://" not in html and "https://" not in html
    assert "@import" not in html and "url(" not in html
    for name in ("level", "speed", "lean", "next-curve", "target", "status", "plot"):
        assert f'id="{name}"' in html


def test_states_become_json_without_nan() -> None:
    np = pytest.importorskip("numpy")
    state = {"level": "safe", "speed_kmh": float("nan"), "lean_deg": np.float32(12.5)}
    state["plan"] = {"s_m": np.array([0.0, 10.0]), "speed_kmh": [50.0, float("inf")]}
    assert json.loads(state_json(state)) == {
        "level": "safe",
        "speed_kmh": None,
        "lean_deg": 12.5,
        "plan": {"s_m": [0.0, 10.0], "speed_kmh": [50.0, None]},
    }
    with pytest.raises(TypeError):
        state_json({"level": object()})


def test_the_dashboard_serves_its_page_and_pushes_each_state() -> None:
    board = Dashboard(port=0).start()
    try:
        assert board.port > 0 and board.url == f"http://127.0.0.1:{board.port}/"
        with urllib.request.urlopen(board.url, timeout=TIMEOUT_S) as res:
            assert res.status == 200 and res.headers.get_content_type() == "text/html"
            assert res.read().decode("utf-8") == page_html()
        board.publish({"level": "caution", "speed_kmh": float("nan")})  # before the client connects

        async def talk() -> tuple[Any, Any]:
            conn = await asyncio.wait_for(websocket_connect(f"ws://127.0.0.1:{board.port}/ws"), TIMEOUT_S)
            try:
                first = await asyncio.wait_for(conn.read_message(), TIMEOUT_S)
                board.publish({"level": "danger", "next_curve_m": 120.0})
                second = await asyncio.wait_for(conn.read_message(), TIMEOUT_S)
                assert board.clients == 1
            finally:
                conn.close()
                # the close handshake done, the socket closed, before this loop ends
                assert await asyncio.wait_for(conn.read_message(), TIMEOUT_S) is None
            return first, second

        first, second = asyncio.run(talk())
        assert json.loads(first) == {"level": "caution", "speed_kmh": None}
        assert json.loads(second) == {"level": "danger", "next_curve_m": 120.0}
        _wait_for(lambda: board.clients == 0, "the closed client to leave")
    finally:
        board.stop()
    board.stop()  # twice: nothing more happens
    assert not board.running
    board.publish({"level": "safe"})  # after stop: kept, not sent, no error


def test_stop_closes_a_client_that_is_still_connected() -> None:
    board = Dashboard(port=0).start()
    closed: list[Any] = []

    async def hold() -> None:
        conn = await asyncio.wait_for(websocket_connect(f"ws://127.0.0.1:{board.port}/ws"), TIMEOUT_S)
        try:
            _wait_for(lambda: board.clients == 1, "the client to count")
            await asyncio.get_running_loop().run_in_executor(None, board.stop)
            closed.append(await asyncio.wait_for(conn.read_message(), TIMEOUT_S))  # None: closed
        finally:
            conn.close()

    asyncio.run(hold())
    assert closed == [None] and board.clients == 0 and not board.running


def test_a_port_in_use_is_a_live_error() -> None:
    with Dashboard(port=0) as first:
        second = Dashboard(port=first.port)
        with pytest.raises(
            LiveError, match=rf"cannot serve the dashboard on 127\.0\.0\.1:{first.port}: address in use"
        ):
            second.start()
        second.stop()  # never started: fine
    with pytest.raises(LiveError, match="port"):
        Dashboard(port=70000)
    with pytest.raises(LiveError, match="unknown address"):
        Dashboard(port=0, host="no-such-host.invalid").start()


@contextmanager
def _repeating(board: Dashboard) -> Iterator[dict[str, Any]]:
    """Publish the state in the yielded dict ten times a second, as the live engine does, so the page
    never sees the dashboard go quiet (it turns grey after 3 s without a state) however slow the test."""
    current: dict[str, Any] = {"level": "unknown"}
    quit_ = threading.Event()

    def run() -> None:
        while not quit_.wait(0.1):
            board.publish(dict(current))

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    try:
        yield current
    finally:
        quit_.set()
        thread.join()


def _state(level: str) -> Mapping[str, Any]:
    return {
        "level": level,
        "time_utc": "2024-06-01T10:00:00Z",
        "speed_kmh": 72.4,
        "lean_deg": -18.0,
        "target_speed_kmh": 55.0,
        "next_curve_m": 140.0,
        "next_curve_radius_m": 60.0,
        "next_curve_direction": "left",
        "curves": [{"start_m": 140.0, "end_m": 210.0, "radius_m": 60.0, "direction": "left"}],
        "plan": {"s_m": [0.0, 100.0, 200.0, 300.0], "speed_kmh": [72.0, 58.0, float("nan"), 70.0]},
        "gps": "ok",
        "camera": "none",
        "status": f"all fine ({level})",
        "deadline_missed": 0,
        "frames": 100,
    }


def _wait_in(page: Any, condition: str) -> Any:
    """Wait until the JS expression ``condition`` is truthy in ``page`` (up to :data:`TIMEOUT_S`)."""
    return page.wait_for_function(condition, timeout=TIMEOUT_S * 1000).json_value()


def test_the_page_shows_each_level_and_greys_out_without_the_dashboard() -> None:
    board = Dashboard(port=0)
    board.publish({"level": "safe"})
    board.start()
    again: Dashboard | None = None
    try:
        with local_page() as (page, requests, errors):
            page.goto(board.url)
            _wait_in(page, "['unknown', 'safe'].includes(document.body.dataset.level)")
            colours = {}
            with _repeating(board) as current:
                for level in ("safe", "caution", "danger"):
                    current.clear()
                    current.update(_state(level))
                    # the level and its colour read at once: the page cannot change between the two
                    colours[level] = _wait_in(
                        page,
                        f"""document.body.dataset.level === '{level}'
                            && getComputedStyle(document.body).backgroundColor""",
                    )
                assert colours["safe"] != colours["danger"] != colours["caution"]
                assert page.text_content("#level") == "DANGER"
                assert page.text_content("#speed") == "72" and page.text_content("#lean") == "18° L"
                assert page.text_content("#target") == "55"
                assert page.text_content("#status") == "all fine (danger)"
                assert "140 m" in (page.text_content("#next-curve") or "")
                current.clear()
                current.update({"level": "safe", "speed_kmh": None})  # missing and null values: dashes
                _wait_in(page, "document.body.dataset.level === 'safe'")
                assert page.text_content("#speed") == "–" and page.text_content("#next-curve") == "–"
            # the dashboard goes quiet (the engine hangs): grey, never the last green
            _wait_in(
                page,
                """document.body.dataset.level === 'unknown'
                   && document.getElementById('status').textContent.startsWith('no data for')""",
            )
            board.stop()
            _wait_in(
                page,
                """document.body.dataset.level === 'unknown'
                   && document.getElementById('status').textContent === 'no connection'""",
            )
            assert colours["safe"] != page.evaluate("getComputedStyle(document.body).backgroundColor")
            # a dashboard back on the same port: the page reconnects by itself
            again = Dashboard(port=board.port).start()
            with _repeating(again) as current:
                current.update(_state("caution"))
                _wait_in(page, "document.body.dataset.level === 'caution'")
            assert requests == []
            # While no dashboard listens the page retries every second and Chromium logs each refused
            # attempt as a console error: those (and only those) are expected.
            refused = f"WebSocket connection to 'ws://127.0.0.1:{board.port}/ws' failed"
            assert [e for e in errors if not e.startswith(refused)] == []
    finally:
        board.stop()
        if again is not None:
            again.stop()
