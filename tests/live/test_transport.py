"""Live line sources over 127.0.0.1: TCP, UDP, gpsd and pyserial's socket:// port.

Nothing here depends on timing: every wait polls a condition with a generous timeout."""

from __future__ import annotations

import queue
import socket
import threading
import time
from collections.abc import Callable, Iterator

import pytest

from curveguard.errors import LiveError
from curveguard.live.nmea import WATCH_COMMAND, GpsdDecoder
from curveguard.live.transport import (
    GPSD_PORT,
    MAX_LINE_BYTES,
    NMEA_BAUD,
    LineSource,
    SourceSpec,
    _Lines,
    parse_source,
)

TIMEOUT_S = 15.0
Lines = queue.Queue[tuple[float, str]]
Starter = Callable[..., LineSource]


def wait_for(cond: Callable[[], bool], what: str) -> None:
    deadline = time.monotonic() + TIMEOUT_S
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(0.01)


def take(q: Lines, n: int) -> list[str]:
    """The next ``n`` lines off the queue (arrival times checked to be monotonic)."""
    deadline = time.monotonic() + TIMEOUT_S
    got: list[tuple[float, str]] = []
    while len(got) < n:
        try:
            got.append(q.get(timeout=max(0.01, deadline - time.monotonic())))
        except queue.Empty:
            raise AssertionError(f"got {len(got)} of {n} lines: {got}") from None
    arrivals = [a for a, _ in got]
    assert arrivals == sorted(arrivals)
    return [line for _, line in got]


@pytest.fixture
def sockets() -> Iterator[list[socket.socket]]:
    """Every socket a test opens, closed at the end whatever happens."""
    opened: list[socket.socket] = []
    yield opened
    for s in opened:
        s.close()


@pytest.fixture
def start() -> Iterator[Starter]:
    """Start a LineSource (quick to reconnect); every one is stopped at the end."""
    started: list[LineSource] = []

    def make(spec: str, q: Lines, **kw: float) -> LineSource:
        kw = {"reconnect_s": 0.05, "read_timeout_s": 0.2} | kw
        src = LineSource(spec, q, **kw)
        started.append(src)
        return src.start()

    yield make
    for src in started:
        src.stop()
    assert not [t for t in threading.enumerate() if t.name.startswith("curveguard-source")]


def listener(sockets: list[socket.socket], listen: bool = True) -> tuple[socket.socket, int]:
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sockets.append(srv)
    srv.bind(("127.0.0.1", 0))
    if listen:
        srv.listen()
    srv.settimeout(TIMEOUT_S)
    return srv, srv.getsockname()[1]


def accept(srv: socket.socket, sockets: list[socket.socket]) -> socket.socket:
    conn, _ = srv.accept()
    sockets.append(conn)
    conn.settimeout(TIMEOUT_S)
    return conn


def read_line(conn: socket.socket) -> bytes:
    data = b""
    while not data.endswith(b"\n"):
        chunk = conn.recv(1024)
        if not chunk:
            break
        data += chunk
    return data


# --- specs -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "want"),
    [
        ("tcp://192.168.1.20:10110", SourceSpec("tcp", "192.168.1.20", 10110)),
        ("tcp://[::1]:4000", SourceSpec("tcp", "::1", 4000)),
        (" udp://0.0.0.0:10110 ", SourceSpec("udp", "0.0.0.0", 10110)),
        ("udp://127.0.0.1:0", SourceSpec("udp", "127.0.0.1", 0)),
        ("gpsd://localhost", SourceSpec("gpsd", "localhost", GPSD_PORT)),
        ("gpsd://10.0.0.2:3000", SourceSpec("gpsd", "10.0.0.2", 3000)),
        ("serial:///dev/ttyUSB0?baud=9600", SourceSpec("serial", path="/dev/ttyUSB0", baud=9600)),
        ("serial:/dev/ttyACM0", SourceSpec("serial", path="/dev/ttyACM0", baud=NMEA_BAUD)),
        ("/dev/ttyUSB1", SourceSpec("serial", path="/dev/ttyUSB1", baud=4800)),
        ("/dev/ttyUSB1?baud=115200", SourceSpec("serial", path="/dev/ttyUSB1", baud=115200)),
        ("serial:socket://127.0.0.1:4000", SourceSpec("serial", path="socket://127.0.0.1:4000", baud=4800)),
        ("serial:loop://?baud=9600", SourceSpec("serial", path="loop://", baud=9600)),
    ],
)
def test_parse_source(spec: str, want: SourceSpec) -> None:
    got = parse_source(spec)
    assert got == want
    assert got.protocol == ("gpsd" if want.kind == "gpsd" else "nmea")
    assert parse_source(str(got)) == got


@pytest.mark.parametrize(
    "spec",
    [
        "",
        "localhost:10110",
        "http://localhost:80",
        "tcp://localhost",
        "tcp://:10110",
        "tcp://localhost:99999",
        "tcp://localhost:port",
        "tcp://localhost:10110/path",
        "gpsd://",
        "serial:",
        "serial:///dev/ttyUSB0?baud=fast",
        "serial:///dev/ttyUSB0?baud=0",
        "serial:nosuchhandler://x",
        "dev/ttyUSB0",
    ],
)
def test_bad_spec_is_a_live_error(spec: str) -> None:
    with pytest.raises(LiveError) as err:
        parse_source(spec)
    message = str(err.value)
    assert "\n" not in message and repr(spec) in message and "tcp://HOST:PORT" in message
    with pytest.raises(LiveError):
        LineSource(spec, queue.Queue())


def test_lines_are_split_joined_and_cleaned() -> None:
    lines = _Lines()
    assert lines.feed(b"$GPRMC,1") == []
    assert lines.feed(b"23\r\n\r\n$GPG") == ["$GPRMC,123"]
    assert lines.feed(b"GA\n\xff\xfe$X\n") == ["$GPGGA", "\ufffd\ufffd$X"]
    assert lines.feed(b"y" * (MAX_LINE_BYTES + 1)) == [] and lines.dropped == 1
    assert lines.feed(b"y" * 10) == [] and lines.feed(b"yy\n$OK\n") == ["$OK"] and lines.dropped == 1
    assert lines.feed(b"z" * (MAX_LINE_BYTES + 1) + b"\n$OK2\n$TAIL") == ["$OK2"] and lines.dropped == 2
    assert lines.flush() == ["$TAIL"] and lines.flush() == []


# --- TCP --------------------------------------------------------------------------------------


def test_tcp_lines_arrive_in_order_and_the_source_reconnects(
    sockets: list[socket.socket], start: Starter
) -> None:
    srv, port = listener(sockets)
    q: Lines = queue.Queue()
    src = start(f"tcp://127.0.0.1:{port}", q)
    conn = accept(srv, sockets)
    wait_for(lambda: src.connected, "connected")
    conn.sendall(b"$A1\r\n$A2\n$A")
    conn.sendall(b"3-joined\r\n" + b"x" * (MAX_LINE_BYTES + 10) + b"\n$A4\n")
    assert take(q, 4) == ["$A1", "$A2", "$A3-joined", "$A4"]
    assert src.reconnects == 0 and src.dropped == 1 and src.lines == 4
    conn.close()  # the server drops the connection; it still listens on the same port
    conn2 = accept(srv, sockets)
    wait_for(lambda: src.reconnects >= 1 and src.connected, "reconnected")
    assert "closed" in src.last_error and "\n" not in src.last_error
    conn2.sendall(b"$B1\n$B2\n")
    assert take(q, 2) == ["$B1", "$B2"]
    assert src.address == ("127.0.0.1", port)


def test_tcp_server_not_up_at_start_is_retried(sockets: list[socket.socket], start: Starter) -> None:
    srv, port = listener(sockets, listen=False)  # the port is held but refuses connections
    q: Lines = queue.Queue()
    src = start(f"tcp://127.0.0.1:{port}", q)
    wait_for(lambda: src.last_error != "", "a connection error")
    assert not src.connected and str(port) in src.last_error
    srv.listen()
    conn = accept(srv, sockets)
    wait_for(lambda: src.connected, "connected")
    conn.sendall(b"$LATE\n")
    assert take(q, 1) == ["$LATE"]
    assert src.reconnects == 0
    src.stop()
    src.stop()  # idempotent
    assert not src.connected


# --- UDP --------------------------------------------------------------------------------------


def test_udp_datagrams_with_several_lines(sockets: list[socket.socket], start: Starter) -> None:
    q: Lines = queue.Queue()
    src = start("udp://127.0.0.1:0", q)
    assert src.connected and src.address is not None and src.address[1] != 0
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sockets.append(out)
    out.sendto(b"$U1\r\n$U2\n\n$U3", src.address)  # the last line ends with the datagram
    out.sendto(b"$U4\r\n", src.address)
    assert take(q, 4) == ["$U1", "$U2", "$U3", "$U4"]
    with pytest.raises(LiveError, match="cannot listen"):  # the port is taken: by src
        LineSource(f"udp://127.0.0.1:{src.address[1]}", q).start()


def test_udp_full_queue_drops_lines(sockets: list[socket.socket], start: Starter) -> None:
    q: Lines = queue.Queue(maxsize=2)
    src = start("udp://127.0.0.1:0", q)
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sockets.append(out)
    out.sendto(b"$1\n$2\n$3\n$4\n$5\n", src.address)
    wait_for(lambda: src.lines + src.overflowed == 5, "all five lines handled")
    assert (src.lines, src.overflowed) == (2, 3)
    assert take(q, 2) == ["$1", "$2"]


# --- gpsd -------------------------------------------------------------------------------------


TPV = (
    '{"class":"TPV","device":"/dev/ttyUSB0","mode":3,"time":"2024-05-01T08:00:01.000Z",'
    '"lat":47.376887,"lon":8.541694,"altMSL":412.4,"speed":13.9,"track":271.3}\n'
)
VERSION = '{"class":"VERSION","release":"3.25","proto_major":3,"proto_minor":15}\n'


def test_gpsd_sends_watch_on_every_connect(sockets: list[socket.socket], start: Starter) -> None:
    srv, port = listener(sockets)
    q: Lines = queue.Queue()
    src = start(f"gpsd://127.0.0.1:{port}", q)
    assert src.spec.protocol == "gpsd"
    decoder = GpsdDecoder()
    for _ in range(2):  # the first connection, then the reconnection after the server drops it
        conn = accept(srv, sockets)
        conn.sendall(VERSION.encode())
        assert read_line(conn) == WATCH_COMMAND.encode()
        conn.sendall(TPV.encode())
        lines = take(q, 2)
        assert [decoder.feed(line) is not None for line in lines] == [False, True]
        conn.close()
    assert src.reconnects >= 1
    assert decoder.counts.fixes == 2 and decoder.counts.malformed == 0


# --- serial -----------------------------------------------------------------------------------


def test_serial_through_pyserial_socket_url(sockets: list[socket.socket], start: Starter) -> None:
    srv, port = listener(sockets)
    q: Lines = queue.Queue()
    src = start(f"serial:socket://127.0.0.1:{port}?baud=9600", q)
    conn = accept(srv, sockets)
    wait_for(lambda: src.connected, "connected")
    conn.sendall(b"$S1\r\n$S2\r\n$S")
    conn.sendall(b"3\r\n")
    assert take(q, 3) == ["$S1", "$S2", "$S3"]
    conn.close()  # the device "vanishes" and comes back
    conn2 = accept(srv, sockets)
    wait_for(lambda: src.reconnects >= 1 and src.connected, "reconnected")
    conn2.sendall(b"$S4\r\n")
    assert take(q, 1) == ["$S4"]
    assert src.address is None


def test_missing_serial_device_is_retried_not_an_error(start: Starter) -> None:
    src = start("/dev/curveguard-no-such-tty", queue.Queue())
    wait_for(lambda: src.last_error != "", "an open error")
    assert not src.connected and "curveguard-no-such-tty" in src.last_error
    assert "\n" not in src.last_error
