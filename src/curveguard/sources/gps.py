"""GPS traces from files: GPX (GDAL, :mod:`.gpx`), FIT (fitparse), NMEA 0183 (pynmea2), CSV, GoPro GPMF.

Every reader returns one :class:`GpsTrace`: time in seconds from the first fix (float64) with the
UTC of that fix where the file gives it, position (WGS84 degrees), and — where present — elevation
(m), speed (m/s), course (degrees from north), horizontal dilution of precision and fix type. GoPro
files also keep their accelerometer and gyro samples. :func:`clean` then drops what cannot be used
and says what it dropped.
"""

from __future__ import annotations

import csv
import datetime as dt
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.errors import GpsError
from curveguard.sources.gpmf import GpmfStreams, parse_klv, read_gpmf

FloatArray = NDArray[np.float64]
KNOT_MPS = 1852.0 / 3600.0
SEMICIRCLE_DEG = 180.0 / 2**31


@dataclass(frozen=True)
class ImuSamples:
    """Accelerometer (m/s²) and gyro (rad/s) samples in the camera's axes, times in s like the trace
    (since its first fix)."""

    accel_time_s: FloatArray
    accel: FloatArray
    gyro_time_s: FloatArray
    gyro: FloatArray


@dataclass(frozen=True, eq=False)
class GpsTrace:
    """GPS fixes in time order (``clean`` guarantees it)."""

    time_s: FloatArray
    """Seconds since the first fix."""
    lat: FloatArray
    lon: FloatArray
    ele_m: FloatArray
    """Elevation, m (NaN where not given)."""
    speed_mps: FloatArray
    """Speed over ground, m/s (NaN where not given)."""
    course_deg: FloatArray
    """Course over ground, degrees clockwise from north (NaN where not given)."""
    hdop: FloatArray
    """Horizontal dilution of precision (NaN where not given)."""
    fix: NDArray[np.int8]
    """Fix type: 0 none, 2 2D, 3 3D, −1 not given."""
    utc0: dt.datetime | None = None
    """UTC of the first fix, where the file gives absolute times."""
    source: str = ""
    imu: ImuSamples | None = field(default=None, repr=False)
    clock_s: float | None = None
    """Time of the first fix on the recording's own clock, s: a GoPro MP4's container, which also
    times its video frames (None where the file has no such clock). The video–GPS offset follows
    from it (:func:`curveguard.sources.ride.time_offset_s`)."""

    def __len__(self) -> int:
        return int(self.time_s.size)

    def take(self, keep: NDArray[np.bool_] | NDArray[np.intp]) -> GpsTrace:
        """The fixes at ``keep`` (a mask or indices), times still from the original first fix."""
        return replace(
            self,
            time_s=self.time_s[keep],
            lat=self.lat[keep],
            lon=self.lon[keep],
            ele_m=self.ele_m[keep],
            speed_mps=self.speed_mps[keep],
            course_deg=self.course_deg[keep],
            hdop=self.hdop[keep],
            fix=self.fix[keep],
        )


def _trace(
    times: list[float] | FloatArray,
    lat: list[float] | FloatArray,
    lon: list[float] | FloatArray,
    *,
    source: str,
    ele: list[float] | FloatArray | None = None,
    speed: list[float] | FloatArray | None = None,
    course: list[float] | FloatArray | None = None,
    hdop: list[float] | FloatArray | None = None,
    fix: list[int] | NDArray[np.int8] | None = None,
    utc0: dt.datetime | None = None,
    imu: ImuSamples | None = None,
    on_clock: bool = False,
) -> GpsTrace:
    n = len(times)
    if n == 0:
        raise GpsError(f"{source}: no GPS fixes in the file")

    def col(v: object) -> FloatArray:
        return np.full(n, np.nan) if v is None else np.asarray(v, dtype=np.float64)

    t = np.asarray(times, dtype=np.float64)
    return GpsTrace(
        time_s=t - t[0],
        lat=col(lat),
        lon=col(lon),
        ele_m=col(ele),
        speed_mps=col(speed),
        course_deg=col(course),
        hdop=col(hdop),
        fix=np.full(n, -1, np.int8) if fix is None else np.asarray(fix, dtype=np.int8),
        utc0=(utc0 + dt.timedelta(seconds=float(t[0]))) if utc0 is not None else None,
        source=source,
        imu=_shifted(imu, float(t[0])),
        clock_s=float(t[0]) if on_clock else None,
    )


def _shifted(imu: ImuSamples | None, t0: float) -> ImuSamples | None:
    """The IMU samples on the trace's clock (seconds since its first fix)."""
    if imu is None or t0 == 0.0:
        return imu
    return ImuSamples(imu.accel_time_s - t0, imu.accel, imu.gyro_time_s - t0, imu.gyro)


def _utc_seconds(stamps: list[dt.datetime]) -> tuple[list[float], dt.datetime]:
    aware = [s if s.tzinfo else s.replace(tzinfo=dt.UTC) for s in stamps]
    t0 = aware[0]
    return [(s - t0).total_seconds() for s in aware], t0


def read_gpx(path: Path) -> GpsTrace:
    from curveguard.sources.gpx import read_gpx_points

    pts = read_gpx_points(path)
    times, utc0 = _utc_seconds(pts.utc)
    return _trace(
        times, pts.lat, pts.lon, source=path.name, utc0=utc0, ele=pts.ele_m, speed=pts.speed_mps,
        course=pts.course_deg, hdop=pts.hdop, fix=pts.fix,
    )  # fmt: skip


def read_fit(path: Path) -> GpsTrace:
    import fitparse

    try:
        fit = fitparse.FitFile(str(path))
        records = [{f.name: f.value for f in m} for m in fit.get_messages("record")]
    except (fitparse.FitParseError, OSError, ValueError, KeyError) as exc:
        raise GpsError(f"{path.name}: not a readable FIT file ({exc})") from None
    rows = [r for r in records if r.get("timestamp") is not None and r.get("position_lat") is not None]
    if not rows:
        raise GpsError(f"{path.name}: the FIT file has no positioned records")
    times, utc0 = _utc_seconds([r["timestamp"] for r in rows])

    def pick(r: dict[str, object], *keys: str) -> float:
        for k in keys:
            v = r.get(k)
            if isinstance(v, int | float):
                return float(v)
        return math.nan

    return _trace(
        times,
        [r["position_lat"] * SEMICIRCLE_DEG for r in rows],
        [r["position_long"] * SEMICIRCLE_DEG for r in rows],
        source=path.name,
        utc0=utc0,
        ele=[pick(r, "enhanced_altitude", "altitude") for r in rows],
        speed=[pick(r, "enhanced_speed", "speed") for r in rows],
        course=[pick(r, "heading") for r in rows],
    )


def read_nmea(path: Path) -> GpsTrace:
    """NMEA 0183: RMC gives date, time, position, speed and course; GGA adds fix quality, HDOP and
    altitude for the same second. Sentences with bad checksums are skipped."""
    import pynmea2

    rmc: dict[dt.time, pynmea2.RMC] = {}
    gga: dict[dt.time, pynmea2.GGA] = {}
    good = 0
    with open(path, encoding="ascii", errors="replace") as fh:
        for line in fh:
            line = line.strip()
            if not line.startswith("$"):
                continue
            try:
                msg = pynmea2.parse(line, check=True)
            except (pynmea2.ParseError, pynmea2.ChecksumError, ValueError):
                continue
            good += 1
            if isinstance(msg, pynmea2.RMC) and msg.timestamp is not None and msg.status == "A":
                rmc[msg.timestamp] = msg
            elif isinstance(msg, pynmea2.GGA) and msg.timestamp is not None:
                gga[msg.timestamp] = msg
    if not rmc:
        raise GpsError(f"{path.name}: no valid NMEA RMC sentence ({good} readable sentences)")
    stamps, lat, lon, speed, course, ele, hdop, fix = [], [], [], [], [], [], [], []
    for t, m in rmc.items():
        if m.datestamp is None or not m.lat:
            continue
        stamps.append(dt.datetime.combine(m.datestamp, t, tzinfo=dt.UTC))
        lat.append(m.latitude)
        lon.append(m.longitude)
        speed.append(float(m.spd_over_grnd) * KNOT_MPS if m.spd_over_grnd is not None else math.nan)
        course.append(float(m.true_course) if m.true_course is not None else math.nan)
        g = gga.get(t)
        ele.append(float(g.altitude) if g is not None and g.altitude is not None else math.nan)
        hdop.append(float(g.horizontal_dil) if g is not None and g.horizontal_dil else math.nan)
        fix.append((3 if int(g.gps_qual or 0) > 0 else 0) if g is not None else -1)
    if not stamps:
        raise GpsError(f"{path.name}: no NMEA fix with a date and a position")
    order = np.argsort(np.array([s.timestamp() for s in stamps]))
    stamps = [stamps[i] for i in order]
    times, utc0 = _utc_seconds(stamps)
    pick = lambda v: [v[i] for i in order]  # noqa: E731
    return _trace(
        times,
        pick(lat),
        pick(lon),
        source=path.name,
        utc0=utc0,
        ele=pick(ele),
        speed=pick(speed),
        course=pick(course),
        hdop=pick(hdop),
        fix=pick(fix),
    )


def read_csv(path: Path) -> GpsTrace:
    """CSV with a header ``time,lat,lon[,ele,speed]``: time in seconds, or ISO 8601 UTC."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise GpsError(f"{path.name}: not a readable CSV file ({exc})") from None
    if not rows:
        raise GpsError(f"{path.name}: the CSV file has no rows")
    missing = {"time", "lat", "lon"} - set(rows[0])
    if missing:
        raise GpsError(
            f"{path.name}: the CSV needs columns time,lat,lon; missing {', '.join(sorted(missing))}"
        )

    def num(r: dict[str, str], k: str, line: int) -> float:
        v = (r.get(k) or "").strip()
        if not v:
            return math.nan
        try:
            return float(v)
        except ValueError:
            raise GpsError(f"{path.name}: line {line}: {k} {v!r} is not a number") from None

    utc0 = None
    first = rows[0]["time"].strip()
    try:
        times = [float(r["time"]) for r in rows]
    except ValueError:
        try:
            stamps = [dt.datetime.fromisoformat(r["time"].strip().replace("Z", "+00:00")) for r in rows]
        except ValueError:
            raise GpsError(f"{path.name}: time {first!r} is neither seconds nor ISO 8601") from None
        times, utc0 = _utc_seconds(stamps)
    return _trace(
        times,
        [num(r, "lat", i + 2) for i, r in enumerate(rows)],
        [num(r, "lon", i + 2) for i, r in enumerate(rows)],
        source=path.name,
        utc0=utc0,
        ele=[num(r, "ele", i + 2) for i, r in enumerate(rows)],
        speed=[num(r, "speed", i + 2) for i, r in enumerate(rows)],
    )


def _from_gpmf(streams: GpmfStreams, source: str, on_clock: bool = False) -> GpsTrace:
    if streams.gps.shape[0] == 0:
        raise GpsError(f"{source}: the GoPro telemetry holds no GPS samples")
    imu = ImuSamples(streams.accl_time_s, streams.accl, streams.gyro_time_s, streams.gyro)
    g = streams.gps
    return _trace(
        streams.gps_time_s,
        g[:, 0],
        g[:, 1],
        source=source,
        ele=g[:, 2],
        speed=g[:, 3],
        hdop=streams.gps_dop,
        fix=streams.gps_fix.astype(np.int8),
        # _trace counts utc0 at the times' 0; the streams give it at the first sample
        utc0=streams.utc0 - dt.timedelta(seconds=float(streams.gps_time_s[0])) if streams.utc0 else None,
        imu=imu,
        on_clock=on_clock,
    )


def read_gpmf_raw(path: Path) -> GpsTrace:
    """A raw GPMF stream (``.raw``/``.bin``, as extracted from an MP4)."""
    return _from_gpmf(read_gpmf(path.read_bytes()), path.name)


def read_gopro_mp4(path: Path) -> GpsTrace:
    """The GPS of a GoPro MP4 from its GPMF data track (PyAV), timed by the container."""
    import av

    try:
        with av.open(str(path)) as container:
            stream = next((s for s in container.streams if s.type == "data" and is_gpmf_stream(s)), None)
            if stream is None:
                raise GpsError(f"{path.name}: no GoPro telemetry (GPMF) track in the video")
            chunks, times = [], []
            for packet in container.demux(stream):
                if packet.size == 0 or packet.pts is None:
                    continue
                chunks.append(bytes(packet))
                tb = float(packet.time_base)
                times.append((packet.pts * tb, (packet.duration or 0) * tb or 1.0))
    except av.error.FFmpegError as exc:
        raise GpsError(f"{path.name}: not a readable video ({exc})") from None
    if not chunks:
        raise GpsError(f"{path.name}: the telemetry track is empty")
    # GoPro writes one DEVC payload per packet; where a packet holds several, share its time span out
    payload_times: list[tuple[float, float]] = []
    for chunk, (start, duration) in zip(chunks, times, strict=True):
        m = max(sum(1 for item in parse_klv(chunk) if item.key == "DEVC"), 1)
        payload_times += [(start + k * duration / m, duration / m) for k in range(m)]
    return _from_gpmf(read_gpmf(b"".join(chunks), payload_times_s=payload_times), path.name, on_clock=True)


def is_gpmf_stream(stream: object) -> bool:
    """Whether a container's (PyAV) stream is GoPro telemetry: GoPro names its telemetry track
    "GoPro MET" and tags it ``gpmd``."""
    handler = str(getattr(stream, "metadata", {}).get("handler_name", "")).lower()
    return "gopro met" in handler or str(getattr(stream, "codec_tag", "")) == "gpmd"


READERS = {
    ".gpx": read_gpx,
    ".fit": read_fit,
    ".nmea": read_nmea,
    ".nma": read_nmea,
    ".txt": read_nmea,
    ".csv": read_csv,
    ".raw": read_gpmf_raw,
    ".bin": read_gpmf_raw,
    ".mp4": read_gopro_mp4,
    ".mov": read_gopro_mp4,
}


def read_gps(path: str | Path) -> GpsTrace:
    """Read any supported GPS file, by its suffix."""
    p = Path(path)
    if not p.is_file():
        raise GpsError(f"GPS file not found: {p}")
    reader = READERS.get(p.suffix.lower())
    if reader is None:
        raise GpsError(
            f"{p.name}: unknown GPS format; use GPX, FIT, NMEA, CSV, a GoPro MP4 or a raw GPMF stream"
        )
    if p.stat().st_size == 0:
        raise GpsError(f"{p.name}: the file is empty")
    return reader(p)


@dataclass(frozen=True)
class CleanReport:
    """What :func:`clean` dropped and found."""

    n_in: int
    invalid: int
    """Fixes without a valid position (NaN, out of range, 0/0)."""
    bad_quality: int
    """Fixes marked no-fix, or with HDOP over the limit."""
    duplicates: int
    """Fixes at the time of the previous one."""
    backwards: int
    """Fixes earlier than the previous kept one."""
    gaps: list[tuple[float, float]]
    """(start, end) times, s, of gaps longer than the limit between kept fixes."""
    kept: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    """Indices of the kept fixes among the file's, in order."""

    @property
    def n_out(self) -> int:
        return self.n_in - self.invalid - self.bad_quality - self.duplicates - self.backwards

    def summary(self) -> str:
        parts = [f"{self.n_out} of {self.n_in} fixes kept"]
        for name in ("invalid", "bad_quality", "duplicates", "backwards"):
            v = getattr(self, name)
            if v:
                parts.append(f"{v} {name.replace('_', ' ')}")
        if self.gaps:
            parts.append(
                f"{len(self.gaps)} gap(s) over the limit, longest {max(b - a for a, b in self.gaps):.0f} s"
            )
        return "; ".join(parts)


def fix_faults(
    lat: ArrayLike, lon: ArrayLike, fix: ArrayLike, hdop: ArrayLike, max_hdop: float = 20.0
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Which fixes are unusable, the rule :func:`clean` and the live path share: (invalid position —
    not finite, out of range or (0, 0); no fix (type 0) or HDOP over ``max_hdop``).

    >>> [m.tolist() for m in fix_faults([47.0, 0.0, 47.0], [8.0, 0.0, 8.0], [3, 3, 3], [1.0, 1.0, 25.0])]
    [[False, True, False], [False, False, True]]
    """
    lat, lon = np.asarray(lat, dtype=np.float64), np.asarray(lon, dtype=np.float64)
    invalid = ~(np.isfinite(lat) & np.isfinite(lon) & (np.abs(lat) <= 90) & (np.abs(lon) <= 180)) | (
        (lat == 0) & (lon == 0)
    )
    hdop = np.nan_to_num(np.asarray(hdop, dtype=np.float64), nan=0.0)
    bad = ~invalid & ((np.asarray(fix) == 0) | (hdop > max_hdop))
    return invalid, bad


def clean(trace: GpsTrace, max_hdop: float = 20.0, gap_s: float = 5.0) -> tuple[GpsTrace, CleanReport]:
    """Drop unusable fixes (invalid position, no fix or HDOP over ``max_hdop``, duplicate time, time
    going backwards) and list the gaps longer than ``gap_s`` seconds. Raises :class:`GpsError` if
    nothing usable is left."""
    invalid, bad = fix_faults(trace.lat, trace.lon, trace.fix, trace.hdop, max_hdop)
    keep = ~(invalid | bad) & np.isfinite(trace.time_s)
    dup = back = 0
    idx = np.nonzero(keep)[0]
    last = -np.inf
    for i in idx:
        t = trace.time_s[i]
        if t == last:
            keep[i] = False
            dup += 1
        elif t < last:
            keep[i] = False
            back += 1
        else:
            last = t
    if not keep.any():
        raise GpsError(
            f"{trace.source}: no usable GPS fix "
            f"({int(invalid.sum())} invalid, {int(bad.sum())} without a fix)"
        )
    if back > int(keep.sum()):
        raise GpsError(
            f"{trace.source}: the fixes' times run backwards ({back} of {len(trace)} earlier than the "
            "one before): the file is reversed or its clock is broken"
        )
    out = trace.take(keep)
    dt_s = np.diff(out.time_s)
    gaps = [(float(out.time_s[i]), float(out.time_s[i + 1])) for i in np.nonzero(dt_s > gap_s)[0]]
    report = CleanReport(len(trace), int(invalid.sum()), int(bad.sum()), dup, back, gaps, np.nonzero(keep)[0])
    return out, report
