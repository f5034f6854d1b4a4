"""Line sources for live GPS streams: TCP, UDP, gpsd and serial ports, each read on its own thread.

A source spec names where the lines come from (:func:`parse_source`):

* ``tcp://HOST:PORT``: connect as a client to a receiver or phone app serving NMEA 0183 over TCP;
* ``udp://HOST:PORT``: bind and listen for NMEA datagrams (``udp://0.0.0.0:10110``; 10110 is the
  port IANA assigns to NMEA 0183 over IP); a datagram may hold several lines;
* ``gpsd://HOST[:PORT]``: connect to gpsd (default port 2947) and send
  :data:`~curveguard.live.nmea.WATCH_COMMAND` on every (re)connect, to receive its JSON reports
  (https://gpsd.gitlab.io/gpsd/gpsd_json.html);
* ``serial:///dev/ttyUSB0?baud=9600``, ``serial:/dev/ttyUSB0`` or a bare ``/dev/…`` path (NMEA 0183's
  standard rate, 4800 baud, unless ``baud`` says otherwise), opened with pyserial's
  ``serial_for_url``, so that its own URLs work after ``serial:`` too (``serial:socket://HOST:PORT``,
  ``serial:loop://``).

:class:`LineSource` reads one of them on a daemon thread and puts ``(arrival_s, line)`` on a queue.

>>> parse_source("gpsd://localhost")
SourceSpec(kind='gpsd', host='localhost', port=2947, path='', baud=0)
>>> parse_source("/dev/ttyUSB0?baud=9600").baud
9600
"""

from __future__ import annotations

import contextlib
import importlib.util
import queue
import socket
import threading
import time
import urllib.parse
from dataclasses import dataclass
from typing import Any

from curveguard.errors import LiveError
from curveguard.live.nmea import WATCH_COMMAND

GPSD_PORT = 2947
"""gpsd's TCP port (IANA)."""
NMEA_BAUD = 4800
"""NMEA 0183's standard serial rate (baud)."""
MAX_LINE_BYTES = 4096
"""A line longer than this without a newline is dropped (counted in :attr:`LineSource.dropped`)."""

_FORMS = "tcp://HOST:PORT, udp://HOST:PORT, gpsd://HOST[:PORT], serial:///dev/ttyUSB0?baud=9600, /dev/…"


@dataclass(frozen=True)
class SourceSpec:
    """Where live lines come from. ``kind`` is ``tcp``, ``udp``, ``gpsd`` or ``serial``; ``host`` and
    ``port`` for the network kinds (``port`` 0 for UDP binds an ephemeral port); ``path`` (a device
    path or a pyserial URL) and ``baud`` for serial."""

    kind: str
    host: str = ""
    port: int = 0
    path: str = ""
    baud: int = 0

    @property
    def protocol(self) -> str:
        """The line protocol: ``"gpsd"`` (JSON reports) for gpsd, else ``"nmea"`` (NMEA 0183)."""
        return "gpsd" if self.kind == "gpsd" else "nmea"

    def __str__(self) -> str:
        if self.kind == "serial":
            return f"serial:{self.path}?baud={self.baud}"
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"{self.kind}://{host}:{self.port}"


def _bad(spec: str, why: str) -> LiveError:
    return LiveError(f"live source {spec!r}: {why}; expected one of {_FORMS}")


def _serial(spec: str, rest: str) -> SourceSpec:
    if rest.startswith("//"):  # serial:///dev/ttyUSB0 → /dev/ttyUSB0
        rest = rest[2:]
    path, _, query = rest.partition("?")
    baud = NMEA_BAUD
    others = []
    for key, value in urllib.parse.parse_qsl(query, keep_blank_values=True):
        if key == "baud":
            if not value.isdigit() or int(value) <= 0:
                raise _bad(spec, f"baud {value!r} is not a positive whole number")
            baud = int(value)
        else:  # a pyserial URL's own options (socket://host:port?logging=debug)
            others.append((key, value))
    if not path:
        raise _bad(spec, "no serial device")
    scheme, sep, _ = path.partition("://")
    if sep and importlib.util.find_spec(f"serial.urlhandler.protocol_{scheme}") is None:
        raise _bad(spec, f"pyserial has no {scheme}:// handler")
    if others:
        path += "?" + urllib.parse.urlencode(others)
    return SourceSpec("serial", path=path, baud=baud)


def parse_source(spec: str) -> SourceSpec:
    """Parse a live source spec (the forms in the module doc); :class:`LiveError` when it is none.

    >>> parse_source("udp://0.0.0.0:10110")
    SourceSpec(kind='udp', host='0.0.0.0', port=10110, path='', baud=0)
    >>> parse_source("serial:socket://127.0.0.1:4000")
    SourceSpec(kind='serial', host='', port=0, path='socket://127.0.0.1:4000', baud=4800)
    """
    text = spec.strip()
    if text.startswith("/dev/"):
        return _serial(spec, text)
    if text.startswith("serial:"):
        return _serial(spec, text[len("serial:") :])
    scheme, sep, _ = text.partition("://")
    if not sep or scheme not in ("tcp", "udp", "gpsd"):
        raise _bad(spec, "unknown kind of source")
    url = urllib.parse.urlsplit(text)
    if url.path not in ("", "/") or url.query or url.fragment or url.username:
        raise _bad(spec, "a network source is HOST:PORT and nothing more")
    try:
        port = url.port
    except ValueError:
        raise _bad(spec, "the port is not a number in 0…65535") from None
    host = url.hostname or ""
    if scheme == "udp":
        return SourceSpec("udp", host or "0.0.0.0", port if port is not None else 10110)
    if not host:
        raise _bad(spec, "no host")
    if scheme == "gpsd":
        port = GPSD_PORT if port is None else port
    if not port:
        raise _bad(spec, "no port")
    return SourceSpec(scheme, host, port)


def _one_line(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())


class _Lines:
    """Bytes in, complete lines out: split on ``\\n``, ``\\r`` stripped, decoded as UTF-8 (ASCII for
    NMEA) with undecodable bytes replaced; a partial line waits for the rest; a line longer than
    :data:`MAX_LINE_BYTES` is dropped up to its newline; blank lines are left out."""

    def __init__(self) -> None:
        self._buf = b""
        self._skipping = False
        self.dropped = 0

    def feed(self, data: bytes) -> list[str]:
        parts = (self._buf + data).split(b"\n")
        self._buf = parts.pop()
        out = []
        for raw in parts:
            if self._skipping:  # the end of an over-long line
                self._skipping = False
                continue
            if len(raw) > MAX_LINE_BYTES:
                self.dropped += 1
                continue
            line = raw.decode("utf-8", errors="replace").strip("\r")
            if line.strip():
                out.append(line)
        if len(self._buf) > MAX_LINE_BYTES:
            if not self._skipping:
                self.dropped += 1
            self._buf = b""
            self._skipping = True
        return out

    def flush(self) -> list[str]:
        """The partial line left (a datagram's last line, or a stream's tail); the buffer emptied."""
        rest = b"" if self._skipping else self._buf
        self._buf, self._skipping = b"", False
        return self.feed(rest + b"\n") if rest else []


class LineSource:
    """Reads lines from one source on a daemon thread and puts ``(arrival_s, line)`` on a queue;
    ``arrival_s`` is ``time.monotonic()``.

    A TCP, gpsd or serial source that is not there at start, or that drops (the server closes, the
    device vanishes), is opened again every ``reconnect_s`` seconds until :meth:`stop`;
    :attr:`last_error` says the latest reason in one line. Reads and connection attempts wait at most
    ``read_timeout_s``, so :meth:`stop` returns within about that. A UDP source binds once, in
    :meth:`start` (:class:`LiveError` if it cannot: a port in use, an address not of this host); each
    datagram's lines end with it. Lines longer than :data:`MAX_LINE_BYTES` are dropped and counted in
    :attr:`dropped`; when a bounded queue is full, the line is dropped and counted in
    :attr:`overflowed` (a stale fix is worth less than the next one). Blank lines are not queued.
    """

    def __init__(
        self,
        spec: str | SourceSpec,
        out: queue.Queue[tuple[float, str]],
        name: str = "",
        reconnect_s: float = 1.0,
        read_timeout_s: float = 1.0,
    ) -> None:
        self.spec = spec if isinstance(spec, SourceSpec) else parse_source(spec)
        self.name = name or str(self.spec)
        self.out = out
        self.reconnect_s = reconnect_s
        self.read_timeout_s = read_timeout_s
        self.reconnects = 0
        self.lines = 0
        self.dropped = 0
        self.overflowed = 0
        self.last_error = ""
        self._opens = 0
        self._connected = False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._udp: socket.socket | None = None
        self._address: tuple[str, int] | None = None
        if self.spec.kind != "serial":
            self._address = (self.spec.host, self.spec.port)

    @property
    def connected(self) -> bool:
        """Whether the source is open now (for UDP: bound)."""
        return self._connected

    @property
    def address(self) -> tuple[str, int] | None:
        """For UDP the address actually bound (the real port when the spec said 0); for TCP and gpsd
        the server's; None for serial."""
        return self._address

    def start(self) -> LineSource:
        """Start reading (bind first, for UDP); returns self."""
        if self._thread is not None:
            raise RuntimeError(f"live source {self.name} was already started")
        if self.spec.kind == "udp":
            self._bind_udp()
        self._thread = threading.Thread(target=self._run, name=f"curveguard-source-{self.name}", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop reading: join the thread and close what it had open. Safe to call twice."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=self.read_timeout_s + 10.0)
        if self._udp is not None and (self._thread is None or not self._thread.is_alive()):
            self._udp.close()
            self._udp = None
        self._connected = False

    def __enter__(self) -> LineSource:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- the reading thread ------------------------------------------------------------------

    def _bind_udp(self) -> None:
        host, port = self.spec.host, self.spec.port
        try:
            family, kind, proto, _, addr = socket.getaddrinfo(
                host, port, type=socket.SOCK_DGRAM, flags=socket.AI_PASSIVE
            )[0]
            sock = socket.socket(family, kind, proto)
        except OSError as exc:
            raise LiveError(f"live source {self.spec}: cannot listen: {_one_line(exc)}") from None
        try:
            sock.bind(addr)
            sock.settimeout(self.read_timeout_s)
        except OSError as exc:
            sock.close()
            raise LiveError(f"live source {self.spec}: cannot listen: {_one_line(exc)}") from None
        self._udp = sock
        bound = sock.getsockname()
        self._address = (str(bound[0]), int(bound[1]))
        self._connected = True

    def _take(self, lines: _Lines, data: bytes | None) -> None:
        """Queue the complete lines in ``data`` (None: the partial line left, at the end)."""
        out = lines.feed(data) if data is not None else lines.flush()
        self.dropped += lines.dropped
        lines.dropped = 0
        now = time.monotonic()
        for line in out:
            try:
                self.out.put_nowait((now, line))
            except queue.Full:
                self.overflowed += 1
            else:
                self.lines += 1

    def _run(self) -> None:
        if self.spec.kind == "udp":
            self._run_udp()
            return
        while not self._stop.is_set():
            try:
                self._session()
            except Exception as exc:  # the reader thread never dies of a bad source: say why, retry
                self.last_error = f"{self.spec}: {_one_line(exc)}"
            finally:
                self._connected = False
            self._stop.wait(self.reconnect_s)

    def _opened(self) -> None:
        self._opens += 1
        self.reconnects = max(0, self._opens - 1)
        self._connected = True

    def _session(self) -> None:
        """One connection: open, read until it drops or the source is stopped, close."""
        lines = _Lines()
        try:
            if self.spec.kind == "serial":
                self._read_serial(lines)
            else:
                self._read_socket(lines)
        finally:
            self._take(lines, None)

    def _read_socket(self, lines: _Lines) -> None:
        with socket.create_connection((self.spec.host, self.spec.port), timeout=self.read_timeout_s) as sock:
            if self.spec.kind == "gpsd":
                sock.sendall(WATCH_COMMAND.encode("ascii"))
            self._opened()
            while not self._stop.is_set():
                try:
                    data = sock.recv(65536)
                except TimeoutError:
                    continue
                if not data:
                    self.last_error = f"{self.spec}: the server closed the connection"
                    return
                self._take(lines, data)

    def _read_serial(self, lines: _Lines) -> None:
        import serial

        port: Any = serial.serial_for_url(
            self.spec.path, baudrate=self.spec.baud, timeout=self.read_timeout_s
        )
        with contextlib.closing(port):
            self._opened()
            while not self._stop.is_set():
                data = port.read(1)  # waits up to read_timeout_s for the first byte, then takes the rest
                if data:
                    waiting = port.in_waiting
                    if waiting:
                        data += port.read(waiting)
                    self._take(lines, data)

    def _run_udp(self) -> None:
        sock = self._udp
        if sock is None:
            return
        try:
            while not self._stop.is_set():
                try:
                    data, _ = sock.recvfrom(65536)
                except TimeoutError:
                    continue
                except OSError as exc:
                    self.last_error = f"{self.spec}: {_one_line(exc)}"
                    self._stop.wait(self.reconnect_s)
                    continue
                lines = _Lines()
                self._take(lines, data)
                self._take(lines, None)  # a datagram's last line ends with it
        finally:
            self._connected = False
            sock.close()
            self._udp = None
