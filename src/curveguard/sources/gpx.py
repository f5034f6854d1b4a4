"""GPX 1.0 and 1.1 files read by GDAL's GPX driver (through pyogrio): the points of every track
segment in file order, or, where a file has no track points, those of its routes.

GDAL reads a file's points into columns in C (an expat parse), so a trace of thousands of fixes
costs no Python per point; gpxpy, which builds an object per point, took about 70 µs a fix. The
driver's fields are GPX's own (``ele``, ``time``, ``hdop``, ``fix``; GPX 1.0's ``speed`` and
``course``, which 1.1 dropped). Times are read as text and parsed here, because GDAL's datetime
columns drop the zone offset. A file that is not UTF-8 and declares no encoding (older exporters write
accented track names in Windows-1252 so) is malformed XML to GDAL; it is read as that code page where
those bytes lie only in free text (:func:`_legacy_utf8`). GDAL checks the XML of a file's first
kilobytes when it opens it, and stops reading points, without an error, where it breaks further on:
a file with points of which none were read is refused.

>>> import tempfile, pathlib
>>> doc = ('<gpx version="1.1" creator="t"><trk><trkseg>'
...        '<trkpt lat="45.5" lon="7.25"><time>2020-12-18T08:15:50.25+02:00</time><fix>3d</fix></trkpt>'
...        '<trkpt lat="45.6" lon="7.25"><ele>210</ele><time>2020-12-18T06:15:51Z</time></trkpt>'
...        '</trkseg></trk></gpx>')
>>> with tempfile.TemporaryDirectory() as d:
...     path = pathlib.Path(d) / "t.gpx"
...     _ = path.write_text(doc)
...     pts = read_gpx_points(path)
>>> pts.lat.tolist(), pts.ele_m.tolist(), pts.fix.tolist()
([45.5, 45.6], [nan, 210.0], [3, -1])
>>> [t.isoformat() for t in pts.utc]
['2020-12-18T06:15:50.250000+00:00', '2020-12-18T06:15:51+00:00']
"""

from __future__ import annotations

import datetime as dt
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import GpsError

FloatArray = NDArray[np.float64]
FIX_TYPES = {"none": 0, "2d": 2, "3d": 3, "dgps": 3, "pps": 3}
"""GPX ``<fix>`` values → the trace's fix type (0 none, 2 2D, 3 3D; −1 not given)."""


@dataclass(frozen=True, eq=False)
class GpxPoints:
    """A GPX file's points as columns (NaN where a value is not given)."""

    utc: list[dt.datetime]
    """Time of each point, UTC (a time without a zone is taken as UTC)."""
    lat: FloatArray
    lon: FloatArray
    ele_m: FloatArray
    speed_mps: FloatArray
    course_deg: FloatArray
    hdop: FloatArray
    fix: NDArray[np.int8]


def _column(meta: dict[str, object], fields: list[NDArray[np.generic]], name: str, n: int) -> FloatArray:
    names = list(meta["fields"])  # type: ignore[call-overload]
    if name not in names:
        return np.full(n, np.nan)
    return np.asarray(fields[names.index(name)], dtype=np.float64)


def _utc(text: str) -> dt.datetime:
    # GDAL before 3.7 writes "YYYY/MM/DD HH:MM:SS"; later versions ISO 8601
    t = dt.datetime.fromisoformat(text.replace("/", "-", 2) if text[4:5] == "/" else text)
    return t.replace(tzinfo=dt.UTC) if t.tzinfo is None else t.astimezone(dt.UTC)


Columns = tuple[dict[str, object], NDArray[np.object_], list[NDArray[np.generic]]]
"""What pyogrio reads of a layer: its metadata, the geometries (WKB) and the field columns."""


_FREE_TEXT = re.compile(rb"<(name|desc|cmt|src|type|keywords|text|author|copyright)(\s[^>]*)?>[^<]*</\1>")
"""GPX's free-text elements, the only place a legacy byte is taken as text (:func:`_legacy_utf8`)."""


def _legacy_utf8(data: bytes) -> bytes | None:
    """``data`` as UTF-8 where it is an undeclared Windows-1252 GPX file, else None (read as it is).

    Undeclared XML is UTF-8, and an XML parser rightly refuses other bytes; older exporters write
    accented names in Windows-1252 without saying so. Such a file is taken as Windows-1252 only when
    it is not UTF-8, has no byte-order mark, NUL byte or encoding declaration, and every byte above
    0x7F lies in the text of a free-text element (``name``, ``desc``, ``cmt``, …): a stray byte in a
    number or a tag stays an error. The code page's five undefined bytes are kept as their Latin-1
    characters.

    >>> name = b"<gpx><trk><name>Col de l" + bytes([0xE9]) + b"chelle</name></trk></gpx>"
    >>> _legacy_utf8(name).decode("utf-8")
    '<gpx><trk><name>Col de léchelle</name></trk></gpx>'
    >>> _legacy_utf8(b'<?xml version="1.0" encoding="ISO-8859-1"?>' + name[:-6] + b"</gpx>")
    >>> _legacy_utf8(b'<gpx><trkpt lat="4' + bytes([0xB5]) + b'.6" lon="7"/></gpx>')
    >>> _legacy_utf8("<gpx><name>café</name></gpx>".encode("utf-8"))
    """
    try:
        data.decode("utf-8")
        return None
    except UnicodeDecodeError:
        pass
    head = data[:256].split(b"?>", 1)[0] if data.lstrip().startswith(b"<?xml") else b""
    bom = data[:2] in (b"\xff\xfe", b"\xfe\xff") or data[:3] == b"\xef\xbb\xbf"
    if b"\x00" in data or bom or b"encoding" in head:
        return None
    if re.search(rb"[\x80-\xff]", _FREE_TEXT.sub(b"", data)):
        return None
    return _cp1252(data).encode("utf-8")


_UNDEFINED = frozenset(b"\x81\x8d\x8f\x90\x9d")
"""The bytes Windows-1252 leaves undefined."""


def _cp1252(data: bytes) -> str:
    """``data`` decoded as Windows-1252, its undefined bytes as their Latin-1 characters.

    >>> _cp1252(bytes([0x80, 0x81, 0xE9])) == "€" + chr(0x81) + "é"
    True
    """
    return "".join(
        chunk.decode("cp1252") if not chunk or chunk[0] not in _UNDEFINED else chunk.decode("latin-1")
        for chunk in re.split(rb"([\x81\x8d\x8f\x90\x9d])", data)
    )


def _read_layer(path: Path, source: Path | bytes, layer: str) -> Columns:
    """A layer of the GPX file at ``path``, read from ``source`` (the path, or its text as UTF-8)."""
    import io

    import pyogrio.errors
    from pyogrio.raw import read

    try:
        meta, _, geometry, fields = read(
            io.BytesIO(source) if isinstance(source, bytes) else source,
            layer=layer, datetime_as_string=True, return_fids=False,
        )  # fmt: skip
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError) as exc:
        why = re.sub(r"/vsimem/\S+", path.name, str(exc).splitlines()[0])
        raise GpsError(f"{path.name}: not a readable GPX file ({why})") from None
    return meta, geometry, fields


def read_gpx_points(path: Path) -> GpxPoints:
    """The track points of ``path`` (all tracks and segments, in file order), else its route
    points; a :class:`~curveguard.errors.GpsError` for a file GDAL cannot read as GPX, one
    without points, or points without a ``<time>``."""
    import shapely

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise GpsError(f"{path.name}: cannot be read ({exc.strerror})") from None
    legacy = _legacy_utf8(data)
    source: Path | bytes = path if legacy is None else legacy
    meta, geometry, fields = _read_layer(path, source, "track_points")
    if len(geometry) == 0:
        meta, geometry, fields = _read_layer(path, source, "route_points")
    n = len(geometry)
    if n == 0 and (b"<trkpt" in data or b"<rtept" in data):
        # GDAL checks the first kilobytes when it opens a file, and stops reading points without an
        # error where the XML breaks later on
        raise GpsError(
            f"{path.name}: not a readable GPX file (its points could not be read: cut short or malformed)"
        )
    if n == 0:
        raise GpsError(f"{path.name}: the GPX file has no track points")
    times = fields[list(meta["fields"]).index("time")]  # type: ignore[call-overload]
    missing = sum(t is None for t in times)
    if missing:
        raise GpsError(f"{path.name}: {missing} GPX point(s) have no <time>")
    try:
        utc = [_utc(t) for t in times]
    except ValueError as exc:
        raise GpsError(f"{path.name}: a GPX <time> is not an ISO 8601 time ({exc})") from None
    xy = shapely.get_coordinates(shapely.from_wkb(geometry))
    names = list(meta["fields"])  # type: ignore[call-overload]
    fix = fields[names.index("fix")] if "fix" in names else [None] * n
    return GpxPoints(
        utc=utc,
        lat=xy[:, 1].copy(),
        lon=xy[:, 0].copy(),
        ele_m=_column(meta, fields, "ele", n),
        speed_mps=_column(meta, fields, "speed", n),
        course_deg=_column(meta, fields, "course", n),
        hdop=_column(meta, fields, "hdop", n),
        fix=np.array([FIX_TYPES.get(f or "", -1) for f in fix], dtype=np.int8),
    )
