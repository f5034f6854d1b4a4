"""A local web dashboard of the live warning, for a phone or small screen on the handlebar.

``GET /`` serves one self-contained page (``dashboard.html``: inline CSS and JS, nothing fetched from
anywhere else); ``/ws`` is a WebSocket that pushes each published state as one JSON text message, and
the latest state to each client as soon as it connects. The server (tornado) runs its own asyncio loop
on a daemon thread, so the live engine only calls :meth:`Dashboard.publish` from wherever it is.

The page shows the level's colour over the whole screen and turns grey ("unknown") whenever it is not
connected or has had no state for 3 s, so the engine should publish at least once a second.
"""

from __future__ import annotations

import asyncio
import errno
import json
import logging
import math
import socket
import threading
import time
from collections.abc import Mapping
from importlib.resources import files
from typing import Any

from tornado.httpserver import HTTPServer
from tornado.ioloop import IOLoop
from tornado.web import Application, RequestHandler
from tornado.websocket import WebSocketClosedError, WebSocketHandler

from curveguard.errors import LiveError

#: How long :meth:`Dashboard.stop` lets clients answer the close handshake before cutting them off (s).
CLOSE_GRACE_S = 1.0
#: How often the server pings each page, to let go of pages that are gone (s).
PING_S = 10.0
#: How long :meth:`Dashboard.start` waits for the server's thread to come up (s).
START_TIMEOUT_S = 20.0


_log = logging.getLogger(__name__)


def _log_request(handler: RequestHandler) -> None:
    """Each request, at debug level only: tornado's own access log would warn on stderr (e.g. a phone
    asking for an icon) and break the live status line."""
    request = handler.request
    _log.debug("%d %s %s (%s)", handler.get_status(), request.method, request.uri, request.remote_ip)


def page_html() -> str:
    """The dashboard page, as served at ``/`` (UTF-8 HTML, self-contained)."""
    return (files("curveguard.live") / "dashboard.html").read_text(encoding="utf-8")


def _plain(value: Any) -> Any:
    """``value`` as plain JSON data: mappings to dicts, sequences and arrays to lists, numpy scalars to
    Python numbers, and NaN or infinite floats to None."""
    if value is None or isinstance(value, (str, bool, int)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):  # a numpy array or scalar
        return _plain(value.tolist())
    if isinstance(value, (bytes, bytearray)):
        return value.decode("utf-8", "replace")
    return value  # anything else: json.dumps says what it cannot write


def state_json(state: Mapping[str, Any]) -> str:
    """One state as the JSON text the WebSocket sends: NaN and inf become null. A value JSON cannot hold
    (an arbitrary object) raises TypeError: that is a programming error, not a rider's."""
    return json.dumps(_plain(state), allow_nan=False, separators=(",", ":"))


class _PageHandler(RequestHandler):
    """``GET /``: the page, never cached (a new version of curveguard serves a new page)."""

    def initialize(self, page: str) -> None:
        self._page = page

    def get(self) -> None:
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-store")
        self.write(self._page)


class _StateSocket(WebSocketHandler):
    """``/ws``: one client. Writes are coalesced: while one message is still on its way (a slow phone),
    only the newest state waits behind it, so a lagging client gets fresh states rather than a backlog."""

    def initialize(self, dashboard: Dashboard) -> None:
        self._dashboard = dashboard
        self._sending = False
        self._queued: str | None = None

    def open(self, *args: str, **kwargs: str) -> None:
        self._dashboard._joined(self)
        latest = self._dashboard._latest
        if latest is not None:
            self.send(latest)

    def on_message(self, message: str | bytes) -> None:
        """The page sends nothing that matters; ignore whatever comes."""

    def on_close(self) -> None:
        self._dashboard._left(self)

    def send(self, text: str) -> None:
        """Send ``text`` now, or after the message in flight (replacing any state already waiting)."""
        if self._sending:
            self._queued = text
            return
        try:
            future = self.write_message(text)
        except WebSocketClosedError:
            return
        self._sending = True
        future.add_done_callback(self._sent)

    def _sent(self, future: asyncio.Future[None]) -> None:
        self._sending = False
        if future.cancelled() or future.exception() is not None:  # closed meanwhile: on_close follows
            return
        queued, self._queued = self._queued, None
        if queued is not None:
            self.send(queued)


class Dashboard:
    """A local web dashboard of the live warning: GET / serves the page, /ws a WebSocket that pushes each
    state as JSON.

    ``port`` 0 takes any free port (:attr:`port` then says which); ``host`` is the address to listen on
    ("127.0.0.1": this machine only; "0.0.0.0": a phone on the same network too). Use as
    ``Dashboard(8080).start()`` … ``stop()``, or as a context manager.
    """

    def __init__(self, port: int = 8080, host: str = "127.0.0.1") -> None:
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise LiveError(f"the dashboard's port must be a whole number from 0 to 65535, not {port!r}")
        if not host:
            raise LiveError("the dashboard needs an address to listen on, e.g. 127.0.0.1")
        self._host = host
        self._port = port
        self._lock = threading.Lock()
        self._latest: str | None = None
        self._clients: set[_StateSocket] = set()
        self._thread: threading.Thread | None = None
        self._ioloop: IOLoop | None = None
        self._stopping: asyncio.Event | None = None
        self._ready = threading.Event()
        self._failure: BaseException | None = None

    # -- the public face -------------------------------------------------------------------------------

    @property
    def port(self) -> int:
        """The port served (the one the system chose where 0 was asked for, once started)."""
        return self._port

    @property
    def url(self) -> str:
        """The page's address, e.g. ``http://127.0.0.1:54321/``."""
        host = f"[{self._host}]" if ":" in self._host else self._host
        return f"http://{host}:{self._port}/"

    @property
    def clients(self) -> int:
        """How many pages are connected now."""
        with self._lock:
            return len(self._clients)

    @property
    def running(self) -> bool:
        """Whether the server is up (started and not stopped)."""
        return self._thread is not None

    def start(self) -> Dashboard:
        """Listen and serve on a daemon thread; returns self. Already running: nothing more happens.
        Raises LiveError where the address cannot be served (a port in use, an unknown address)."""
        if self._thread is not None:
            return self
        sockets = self._bind()
        self._port = sockets[0].getsockname()[1]
        self._ready.clear()
        self._failure = None
        thread = threading.Thread(target=self._run, args=(sockets,), name="curveguard-dashboard", daemon=True)
        thread.start()
        if not self._ready.wait(START_TIMEOUT_S) or self._failure is not None:
            self._thread = thread
            self.stop()
            why = f": {self._failure}" if self._failure is not None else f" within {START_TIMEOUT_S:g} s"
            raise LiveError(f"the dashboard on {self._where()} did not start{why}")
        self._thread = thread
        return self

    def publish(self, state: Mapping[str, Any]) -> None:
        """Send ``state`` (see the module's keys; ``level`` is the one that matters) to every connected
        page, and keep it for pages that connect later. Thread-safe and non-blocking: the JSON is made
        here, the sending happens on the server's loop. NaN and inf become null. Before :meth:`start` or
        after :meth:`stop` the state is only kept."""
        text = state_json(state)
        with self._lock:
            self._latest = text
            ioloop = self._ioloop
        if ioloop is not None:
            ioloop.add_callback(self._broadcast, text)

    def stop(self) -> None:
        """Close every client, the server and its loop, and join the thread. Idempotent."""
        thread = self._thread
        if thread is None:
            return
        with self._lock:
            ioloop, stopping = self._ioloop, self._stopping
        if ioloop is not None and stopping is not None:
            ioloop.add_callback(stopping.set)
        if thread is not threading.current_thread():
            thread.join()
        self._thread = None

    def __enter__(self) -> Dashboard:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- inside ----------------------------------------------------------------------------------------

    def _where(self) -> str:
        return f"{self._host}:{self._port}"

    def _bind(self) -> list[socket.socket]:
        try:
            return _listen(self._host, self._port)
        except socket.gaierror:
            raise LiveError(f"cannot serve the dashboard on {self._where()}: unknown address") from None
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                why = "address in use"
            elif exc.errno == errno.EACCES:
                why = "permission denied (ports below 1024 need root)"
            elif exc.errno == errno.EADDRNOTAVAIL:
                why = "not an address of this machine"
            else:
                why = exc.strerror or str(exc)
            raise LiveError(f"cannot serve the dashboard on {self._where()}: {why}") from None

    def _run(self, sockets: list[socket.socket]) -> None:
        """The thread: a fresh asyncio loop that serves until :meth:`stop`, then closes everything."""
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            loop.run_until_complete(self._serve(sockets))
        except BaseException as exc:  # reported by start(); a thread must not die with it
            self._failure = exc
            for sock in sockets:
                sock.close()
        finally:
            with self._lock:
                ioloop, self._ioloop, self._stopping = self._ioloop, None, None
            self._ready.set()
            _cancel_leftovers(loop)
            if ioloop is not None:
                ioloop.close(all_fds=True)  # closes the asyncio loop as well
            else:
                loop.close()
            asyncio.set_event_loop(None)

    async def _serve(self, sockets: list[socket.socket]) -> None:
        with self._lock:
            self._ioloop = IOLoop.current()
            self._stopping = stopping = asyncio.Event()
        routes: list[Any] = [
            (r"/", _PageHandler, {"page": page_html()}),
            (r"/ws", _StateSocket, {"dashboard": self}),
        ]
        app = Application(
            routes,
            log_function=_log_request,
            websocket_ping_interval=PING_S,  # a phone gone from the network is noticed and let go
            websocket_ping_timeout=3 * PING_S,
            websocket_max_message_size=65536,  # the page sends nothing that matters
        )
        server = HTTPServer(app)
        server.add_sockets(sockets)
        self._ready.set()
        try:
            await stopping.wait()
        finally:
            server.stop()
            await self._close_clients()
            await server.close_all_connections()

    async def _close_clients(self) -> None:
        """Close each WebSocket, give the pages :data:`CLOSE_GRACE_S` to answer, then cut off the rest."""
        with self._lock:
            clients = list(self._clients)
        protocols = [c.ws_connection for c in clients]
        for client in clients:
            client.close(1001, "dashboard stopped")
        deadline = time.monotonic() + CLOSE_GRACE_S
        while self.clients and time.monotonic() < deadline:
            await asyncio.sleep(0.02)
        for protocol in protocols:
            stream = getattr(protocol, "stream", None)
            if stream is not None and not stream.closed():
                stream.close()
        await asyncio.sleep(0)  # let the closed streams call on_close

    def _broadcast(self, text: str) -> None:
        with self._lock:
            clients = list(self._clients)
        for client in clients:
            client.send(text)

    def _joined(self, client: _StateSocket) -> None:
        with self._lock:
            self._clients.add(client)

    def _left(self, client: _StateSocket) -> None:
        with self._lock:
            self._clients.discard(client)


def _cancel_leftovers(loop: asyncio.AbstractEventLoop) -> None:
    """Cancel the tasks still pending on ``loop`` and let them finish, as ``asyncio.run`` does."""
    pending = [t for t in asyncio.all_tasks(loop) if not t.done()]
    for task in pending:
        task.cancel()
    if pending:
        loop.run_until_complete(asyncio.gather(*pending, return_exceptions=True))
    loop.run_until_complete(loop.shutdown_asyncgens())


def _listen(host: str, port: int) -> list[socket.socket]:
    """Listening sockets on each address ``host`` names (both of "localhost"), all on one port (the
    system's choice where ``port`` is 0). Like tornado's ``bind_sockets``, but a socket that fails to
    bind is closed, not left to the garbage collector."""
    infos = socket.getaddrinfo(host, port, socket.AF_UNSPEC, socket.SOCK_STREAM, 0, socket.AI_PASSIVE)
    sockets: list[socket.socket] = []
    seen: set[tuple[int, str]] = set()
    try:
        for family, kind, proto, _, sockaddr in infos:
            key = (int(family), str(sockaddr[0]))
            if key in seen or family not in (socket.AF_INET, socket.AF_INET6):
                continue
            seen.add(key)
            address: tuple[Any, ...] = tuple(sockaddr)
            sock = socket.socket(family, kind, proto)
            sockets.append(sock)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if family == socket.AF_INET6:
                sock.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            if sockets[1:]:  # the next address of the same name: the port the first one got
                address = (address[0], sockets[0].getsockname()[1], *address[2:])
            sock.setblocking(False)
            sock.bind(address)
            sock.listen(128)
    except BaseException:
        for sock in sockets:
            sock.close()
        raise
    if not sockets:
        raise OSError(errno.EADDRNOTAVAIL, "no IPv4 or IPv6 address")
    return sockets
