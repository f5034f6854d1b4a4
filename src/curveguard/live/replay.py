"""A recorded ride served as live streams, at its own pace (``curveguard live --replay``): its GPS
as NMEA 0183 (RMC and GGA each epoch) or as gpsd's JSON (TPV) over a TCP server, its ``imu.csv`` as
lines over UDP, so that everything live — sockets, parsers, clock, faults — can be run, tested and
shown without a bike.

The ride starts when the first GPS client connects (a receiver that is switched on before the
computer would have its first fixes lost, which a replay has no reason to copy); ``speed`` serves
it faster (2: twice its pace). Times are the ride's own UTC (its GPS file's; the host's now where it
has none), and the IMU's are put on it as ``analyze`` puts them.
"""

from __future__ import annotations

import datetime as dt
import math
import socket
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from curveguard.errors import LiveError
from curveguard.live.imu import ImuSample, imu_line
from curveguard.live.nmea import Fix, gga_sentence, rmc_sentence, tpv_json
from curveguard.sources.ride import find_ride

PROTOCOLS = ("nmea", "gpsd")


@dataclass(frozen=True)
class _Event:
    time_s: float
    kind: str
    """``gps`` or ``imu``."""
    payload: bytes


def ride_events(ride_dir: str | Path, protocol: str = "nmea") -> tuple[list[_Event], dt.datetime]:
    """The ride's GPS and IMU as timed lines (seconds from its first fix), and the UTC of that fix."""
    from curveguard.sources.gps import clean, read_gps
    from curveguard.sources.imu import read_imu_csv

    if protocol not in PROTOCOLS:
        raise LiveError(f"replay protocol {protocol!r}: use one of {', '.join(PROTOCOLS)}")
    ride = find_ride(ride_dir)
    trace, _ = clean(read_gps(ride.gps))
    utc0 = trace.utc0 or dt.datetime.now(dt.UTC).replace(microsecond=0)
    events: list[_Event] = []
    for k in range(len(trace)):
        t = float(trace.time_s[k])
        fix = Fix(
            utc0 + dt.timedelta(seconds=t), float(trace.lat[k]), float(trace.lon[k]),
            float(trace.speed_mps[k]), float(trace.course_deg[k]), float(trace.ele_m[k]),
            float(trace.hdop[k]), protocol,
        )  # fmt: skip
        if protocol == "nmea":
            # RMC first, as u-blox receivers send them: the fix is the RMC's, with its speed
            lines = [_rmc(fix), gga_sentence(fix.utc, fix.lat, fix.lon, fix.ele_m, fix.hdop)]
        else:
            lines = [tpv_json(fix)]
        events.append(_Event(t, "gps", ("\r\n".join(lines) + "\r\n").encode("ascii")))
    if ride.imu is not None:
        imu = read_imu_csv(ride.imu)
        if imu.utc0 is not None:  # UTC times: onto the GPS clock through the first fix's UTC
            imu = imu.on_video_clock(trace.utc0, 0.0)
        else:  # seconds on the video's clock (the GPS clock where the ride has no video)
            offset = ride.config.offset_s if ride.video is not None and ride.config.offset_s else 0.0
            imu = replace(imu, time_s=imu.time_s + offset)
        roll = imu.roll_rad if imu.roll_rad is not None else np.full(imu.time_s.size, math.nan)
        rate = imu.roll_rate_rps if imu.roll_rate_rps is not None else np.full(imu.time_s.size, math.nan)
        for t, a, g, r in zip(imu.time_s, imu.forward_mps2, rate, roll, strict=True):
            sample = ImuSample(utc0 + dt.timedelta(seconds=float(t)), float(a), float(g), float(r))
            events.append(_Event(float(t), "imu", (imu_line(sample) + "\n").encode("ascii")))
    events.sort(key=lambda e: (e.time_s, e.kind != "gps"))
    return events, utc0


def _rmc(fix: Fix) -> str:
    return rmc_sentence(fix.utc, fix.lat, fix.lon, fix.speed_mps, fix.course_deg)


class ReplayServer:
    """Serves a ride (module docstring): GPS clients connect to :attr:`gps_url`; IMU lines go by UDP
    to ``imu_to`` (host, port) where given."""

    def __init__(
        self,
        ride_dir: str | Path,
        *,
        speed: float = 1.0,
        protocol: str = "nmea",
        host: str = "127.0.0.1",
        gps_port: int = 0,
        imu_to: tuple[str, int] | None = None,
    ) -> None:
        if not (math.isfinite(speed) and speed > 0):
            raise LiveError(f"the replay speed must be positive, not {speed}")
        self.events, self.utc0 = ride_events(ride_dir, protocol)
        self.speed, self.protocol, self.imu_to = speed, protocol, imu_to
        try:
            self._server = socket.create_server((host, gps_port))
        except OSError as exc:
            why = exc.strerror or exc
            raise LiveError(f"cannot serve the replay's GPS on {host}:{gps_port}: {why}") from exc
        self._server.settimeout(0.2)
        self._clients: list[socket.socket] = []
        self._udp: socket.socket | None = None
        if imu_to is not None:
            self.send_imu_to(imu_to)
        self._stop = threading.Event()
        self.finished = threading.Event()
        """Set once the whole ride has been served (or the server stopped)."""
        self.sent = 0
        self.started_at: float | None = None
        """Host monotonic time the ride's first fix was due (None before the first client)."""
        ride = find_ride(ride_dir)
        self.video = ride.video
        """The ride's video, to serve as its camera (:class:`~curveguard.live.camera.CameraSource`)."""
        self.video_offset_s = float(ride.config.offset_s or 0.0)
        """GPS time = video time + this, s (the ride's ``ride.toml``; 0 where it says none)."""
        self._thread = threading.Thread(target=self._run, name="curveguard-replay", daemon=True)

    @property
    def gps_url(self) -> str:
        host, port = self._server.getsockname()[:2]
        return f"{'gpsd' if self.protocol == 'gpsd' else 'tcp'}://{host}:{port}"

    def video_begin(self) -> float | None:
        """When the video's time 0 is due on the host's clock (None until the ride has begun)."""
        if self.started_at is None:
            return None
        return self.started_at + self.video_offset_s / self.speed

    @property
    def duration_s(self) -> float:
        return self.events[-1].time_s if self.events else 0.0

    def send_imu_to(self, address: tuple[str, int]) -> None:
        """Send the IMU lines by UDP to ``address`` (host, port); before :meth:`start`."""
        self.imu_to = address
        if self._udp is None:
            self._udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def start(self) -> ReplayServer:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        for c in self._clients:
            c.close()
        self._clients.clear()
        self._server.close()
        if self._udp is not None:
            self._udp.close()
        self.finished.set()

    def _accept(self) -> None:
        try:
            conn, _ = self._server.accept()
        except (TimeoutError, OSError):
            return
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        if self.protocol == "gpsd":  # gpsd greets each client with its version
            conn.sendall(
                b'{"class":"VERSION","release":"curveguard-replay","proto_major":3,"proto_minor":14}\n'
            )
        self._clients.append(conn)

    def _run(self) -> None:
        try:
            while not self._clients and not self._stop.is_set():
                self._accept()
            start = time.monotonic()
            self.started_at = start
            for event in self.events:
                due = start + event.time_s / self.speed
                while not self._stop.is_set():
                    left = due - time.monotonic()
                    if left <= 0:
                        break
                    self._stop.wait(min(left, 0.05))
                if self._stop.is_set():
                    return
                self._send(event)
        finally:
            self.finished.set()

    def _send(self, event: _Event) -> None:
        if event.kind == "imu":
            if self._udp is not None and self.imu_to is not None:
                self._udp.sendto(event.payload, self.imu_to)
                self.sent += 1
            return
        self._server.settimeout(0.0)
        self._accept()  # a client may join (or come back) at any time
        self._server.settimeout(0.2)
        for c in list(self._clients):
            try:
                c.sendall(event.payload)
            except OSError:
                self._clients.remove(c)
                c.close()
        self.sent += 1
