"""GoPro GPMF telemetry: the KLV stream GoPro cameras write into a data track of their MP4 files.

Format (GoPro's gpmf-parser documentation, "GPMF Introduction", github.com/gopro/gpmf-parser): a
sequence of KLV items, each an 8-byte header — a FourCC key, a type character, a structure size
(bytes per sample) and a big-endian 16-bit repeat count — followed by the data, padded to 4 bytes.
Type 0 is a nested container (``DEVC`` device, ``STRM`` stream). A stream holds sticky metadata
(``SCAL`` divisors, ``TYPE`` of complex structures, ``GPSU`` UTC time, ``GPSF`` fix, ``GPSP``
precision ×100) and then its samples: ``GPS5`` (lat, lon, alt, 2D speed, 3D speed), ``GPS9`` (those,
days since 2000, seconds of day, DOP, fix), ``ACCL`` and ``GYRO`` (IMU, in camera axes).

Written here rather than taken from a library: no maintained Python package parses GPMF (the
reference parser is C, and the npm ``gopro-telemetry`` is JavaScript).
"""

from __future__ import annotations

import datetime as dt
import struct
from dataclasses import dataclass, field

import numpy as np

from curveguard.errors import GpmfError

_NUMERIC = {
    "b": ">i1", "B": ">u1", "s": ">i2", "S": ">u2", "l": ">i4", "L": ">u4", "f": ">f4", "d": ">f8",
    "j": ">i8", "J": ">u8",
}  # fmt: skip
_SIZES = {"b": 1, "B": 1, "s": 2, "S": 2, "l": 4, "L": 4, "f": 4, "d": 8, "j": 8, "J": 8, "q": 4, "Q": 8}


@dataclass
class Klv:
    key: str
    type: str
    size: int
    repeat: int
    data: bytes = b""
    children: list[Klv] = field(default_factory=list)


def parse_klv(buf: bytes) -> list[Klv]:
    """Parse a GPMF byte stream into a tree of KLV items."""
    items: list[Klv] = []
    pos, end = 0, len(buf)
    while pos + 8 <= end:
        key_b = buf[pos : pos + 4]
        if key_b == b"\x00\x00\x00\x00":  # padding between payloads
            pos += 4
            continue
        try:
            key = key_b.decode("ascii")
        except UnicodeDecodeError:
            raise GpmfError(f"not a GPMF stream: bad key bytes {key_b!r} at offset {pos}") from None
        type_c = chr(buf[pos + 4])
        size, repeat = buf[pos + 5], struct.unpack(">H", buf[pos + 6 : pos + 8])[0]
        length = size * repeat
        padded = (length + 3) & ~3
        if pos + 8 + length > end:
            raise GpmfError(f"GPMF item {key!r} at offset {pos} runs past the end of the data (truncated)")
        data = buf[pos + 8 : pos + 8 + length]
        item = Klv(key, type_c, size, repeat, data)
        if type_c == "\x00":
            item.children = parse_klv(data)
        items.append(item)
        pos += 8 + padded
    return items


def values(item: Klv, type_hint: str | None = None) -> np.ndarray:
    """The samples of a numeric item as a (repeat, columns) float array (complex types via
    ``type_hint``, the stream's ``TYPE``)."""
    t = item.type
    if t == "?":
        if not type_hint:
            raise GpmfError(f"GPMF item {item.key} has a complex type but no TYPE")
        fmt = ">" + "".join(_struct_char(c) for c in type_hint)
        rec = struct.calcsize(fmt)
        n = len(item.data) // rec
        rows = [struct.unpack_from(fmt, item.data, i * rec) for i in range(n)]
        return np.asarray(rows, dtype=np.float64).reshape(n, len(type_hint))
    if t in _NUMERIC:
        width = _SIZES[t]
        cols = max(item.size // width, 1)
        arr = np.frombuffer(item.data, dtype=_NUMERIC[t]).astype(np.float64)
        return arr.reshape(-1, cols)
    if t in ("q", "Q"):
        raw = np.frombuffer(item.data, dtype=">u4" if t == "q" else ">u8").astype(np.float64)
        return (raw / (65536.0 if t == "q" else 4294967296.0)).reshape(-1, max(item.size // _SIZES[t], 1))
    raise GpmfError(f"GPMF item {item.key} has a non-numeric type {t!r}")


def _struct_char(c: str) -> str:
    mapping = {
        "b": "b",
        "B": "B",
        "s": "h",
        "S": "H",
        "l": "i",
        "L": "I",
        "f": "f",
        "d": "d",
        "j": "q",
        "J": "Q",
    }
    if c not in mapping:
        raise GpmfError(f"unsupported GPMF complex field type {c!r}")
    return mapping[c]


def text(item: Klv) -> str:
    return item.data.decode("latin-1").rstrip("\x00 ")


def gpsu_time(item: Klv) -> dt.datetime:
    """The UTC time of a ``GPSU`` item (``yymmddhhmmss.sss``)."""
    s = text(item)[:16]
    try:
        return dt.datetime.strptime(s, "%y%m%d%H%M%S.%f").replace(tzinfo=dt.UTC)
    except ValueError:
        raise GpmfError(f"GPMF GPSU time {s!r} is not yymmddhhmmss.sss") from None


@dataclass(frozen=True)
class GpmfStreams:
    """GPS and IMU samples of a GPMF stream, one row per sample, times in s on the payloads' clock:
    the MP4 container's (where the video's frames are timed) when the payloads' times are given,
    else from the first payload."""

    gps_time_s: np.ndarray
    gps: np.ndarray
    """(n, 5): lat °, lon °, altitude m, 2D speed m/s, 3D speed m/s."""
    gps_fix: np.ndarray
    """Fix per sample (0 none, 2 2D, 3 3D)."""
    gps_dop: np.ndarray
    """Dilution of precision per sample (GPSP/100 or GPS9's DOP)."""
    utc0: dt.datetime | None
    """UTC of the first GPS sample, where the stream gives it (for GPS9, from the first fix's own
    stamp: a sample before the first fix may carry none)."""
    accl_time_s: np.ndarray
    accl: np.ndarray
    """(n, 3) accelerometer, m/s², camera axes as GoPro writes them."""
    gyro_time_s: np.ndarray
    gyro: np.ndarray
    """(n, 3) gyroscope, rad/s."""


def read_gpmf(buf: bytes, payload_times_s: list[tuple[float, float]] | None = None) -> GpmfStreams:
    """GPS and IMU samples of a GPMF byte stream (a raw ``.raw``/``.bin`` dump, or the payloads of an
    MP4's GPMF track concatenated). ``payload_times_s`` gives each top-level ``DEVC`` payload's (start,
    duration) from the MP4 sample table; without it, payloads are timed by GPS time where present,
    else taken as one second each (GoPro's payload rate)."""
    tree = parse_klv(buf)
    payloads = [d for d in tree if d.key == "DEVC"]
    if not payloads:
        raise GpmfError("no GPMF device payload (DEVC) in the data")
    # per GPS stream kind: rows, times, fixes, DOPs (HERO11 and later write both GPS5 and GPS9 of the
    # same fixes: GPS9, which times every sample, is used where present)
    kinds: dict[str, tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray], list[np.ndarray]]] = {
        "GPS5": ([], [], [], []),
        "GPS9": ([], [], [], []),
    }
    imu: dict[str, tuple[list[np.ndarray], list[np.ndarray]]] = {"ACCL": ([], []), "GYRO": ([], [])}
    utc0: dt.datetime | None = None
    utc9: dt.datetime | None = None
    anchors: list[tuple[float, float]] = []
    spans9: list[tuple[float, float, np.ndarray]] = []
    gpsu_first: list[dt.datetime | None] = []
    for p_index, devc in enumerate(payloads):
        start, duration = payload_times_s[p_index] if payload_times_s else (float(p_index), 1.0)
        gpsu_here = None
        for strm in (c for c in devc.children if c.key == "STRM"):
            sticky: dict[str, Klv] = {}
            for item in strm.children:
                if item.key in ("SCAL", "TYPE", "GPSF", "GPSU", "GPSP", "TSMP"):
                    sticky[item.key] = item
                    continue
                if item.key in ("GPS5", "GPS9"):
                    gps_rows, gps_t, fixes, dops = kinds[item.key]
                    rows = values(item, text(sticky["TYPE"]) if "TYPE" in sticky else None)
                    rows = rows / _scales(sticky, rows.shape[1])
                    n = rows.shape[0]
                    if item.key == "GPS9":
                        days, secs = rows[:, 5], rows[:, 6]
                        stamps = [
                            dt.datetime(2000, 1, 1, tzinfo=dt.UTC)
                            + dt.timedelta(days=float(d), seconds=float(s))
                            for d, s in zip(days, secs, strict=True)
                        ]
                        utc9 = utc9 or stamps[0]
                        since = np.array([(x - utc9).total_seconds() for x in stamps])
                        gps_t.append(since)
                        spans9.append((start, duration, rows[:, 8] >= 2))
                        if np.any(rows[:, 8] >= 2):  # a payload's start against its first fix's stamp
                            anchors.append((start, float(since[np.argmax(rows[:, 8] >= 2)])))
                        dops.append(rows[:, 7])
                        fixes.append(rows[:, 8])
                    else:
                        if "GPSU" in sticky:
                            gpsu_here = gpsu_time(sticky["GPSU"])
                        gps_t.append(start + duration * np.arange(n) / n)
                        fix = values(sticky["GPSF"])[0, 0] if "GPSF" in sticky else 3.0
                        dop = values(sticky["GPSP"])[0, 0] / 100.0 if "GPSP" in sticky else np.nan
                        fixes.append(np.full(n, fix))
                        dops.append(np.full(n, dop))
                    gps_rows.append(rows[:, :5])
                elif item.key in imu:
                    rows = values(item) / _scales(sticky, 3)
                    n = rows.shape[0]
                    imu[item.key][0].append(start + duration * np.arange(n) / n)
                    imu[item.key][1].append(rows[:, :3])
        gpsu_first.append(gpsu_here)
    kind = "GPS9" if kinds["GPS9"][0] else "GPS5"
    gps_rows, gps_t, fixes, dops = kinds[kind]
    if kind == "GPS9":
        a, b = _stamps_to_payloads(anchors)
        since_all = np.concatenate(gps_t)
        # a sample without a fix may carry no time (the receiver's clock not set): its payload's
        gps_t = [
            np.where(fixed, a + b * since, start + duration * np.arange(since.size) / since.size)
            for since, (start, duration, fixed) in zip(gps_t, spans9, strict=True)
        ]
        fixed_all = np.concatenate([f for _, _, f in spans9])
        if utc9 is not None and fixed_all.any():  # the first sample's UTC, from the first fix's
            f, t_all = int(np.argmax(fixed_all)), np.concatenate(gps_t)
            utc0 = utc9 + dt.timedelta(seconds=float(since_all[f] - (t_all[f] - t_all[0])))
        else:
            utc0 = utc9
    gps = np.vstack(gps_rows) if gps_rows else np.zeros((0, 5))
    t_gps = np.concatenate(gps_t) if gps_t else np.zeros(0)
    if gps_rows and payload_times_s is None and utc0 is None:
        # GPS5 without container timing: time each payload by its GPSU (the UTC of its first fix)
        stamps = [g for g in gpsu_first if g is not None]
        if len(stamps) == len(payloads):
            utc0 = stamps[0]
            starts = np.array([(g - utc0).total_seconds() for g in stamps])
            dur = np.diff(starts, append=starts[-1] + (starts[-1] - starts[-2] if len(starts) > 1 else 1.0))
            t_list = []
            for k, rows in enumerate(gps_rows):
                n = rows.shape[0]
                t_list.append(starts[k] + dur[k] * np.arange(n) / n)
            t_gps = np.concatenate(t_list)
    elif utc0 is None:
        stamps = [g for g in gpsu_first if g is not None]
        utc0 = stamps[0] if stamps else None
    return GpmfStreams(
        gps_time_s=t_gps,
        gps=gps,
        gps_fix=np.concatenate(fixes) if fixes else np.zeros(0),
        gps_dop=np.concatenate(dops) if dops else np.zeros(0),
        utc0=utc0,
        accl_time_s=np.concatenate(imu["ACCL"][0]) if imu["ACCL"][0] else np.zeros(0),
        accl=np.vstack(imu["ACCL"][1]) if imu["ACCL"][1] else np.zeros((0, 3)),
        gyro_time_s=np.concatenate(imu["GYRO"][0]) if imu["GYRO"][0] else np.zeros(0),
        gyro=np.vstack(imu["GYRO"][1]) if imu["GYRO"][1] else np.zeros((0, 3)),
    )


def _stamps_to_payloads(anchors: list[tuple[float, float]]) -> tuple[float, float]:
    """The map t = a + b·u from GPS9's own stamps u (s since its first sample) to the payloads'
    clock (the container's, which also times the ACCL, the GYRO and the video), from each payload's
    start against its first fix's stamp: a straight-line fit over a long recording (the camera's
    clock and the satellites' drifting apart by up to 0.1 %), else their median difference. A
    camera that finds the satellites late so starts its GPS late on that clock too, and the samples
    keep the spacing of their stamps (each payload's fixes are not those of exactly its second: on
    the bundled HERO11 clip the stamps run up to 0.4 s from its payloads' starts over 11 s, so the
    GPS is placed on the container's clock to about 0.2 s)."""
    if not anchors:
        return 0.0, 1.0
    start, stamp = np.array(anchors).T
    if np.ptp(stamp) >= 30.0:
        b, a = np.polyfit(stamp, start, 1)
        if abs(b - 1.0) <= 1e-3:
            return float(a), float(b)
    return float(np.median(start - stamp)), 1.0


def _scales(sticky: dict[str, Klv], columns: int) -> np.ndarray:
    if "SCAL" not in sticky:
        return np.ones(columns)
    s = values(sticky["SCAL"]).ravel()
    s = np.where(s == 0, 1.0, s)
    return np.resize(s, columns) if s.size != 1 else np.full(columns, s[0])
