"""GPX 1.0 and 1.1 files read by GDAL's GPX driver (through pyogrio): the points of every track
segment in file order, or, where a file has no track points, those of its routes.

GDAL reads a file's points into columns in C (an expat parse), so a trace of thousands of fixes
costs no Python per point; gpxpy, which builds an object per point, took about 70 µs a fix. The
driver's fields are GPX's own (``ele``, ``time``, ``hdop``, ``fix``; GPX 1.0's ``speed`` and
``course``, which 1.1 dropped). Times are read as text and parsed here, because GDAL's datetime
columns drop the zone offset. A file that is not UTF-8 and declares no encoding (older exporters write
accented track names in Windows-1252 so) is malformed XML to GDAL; it is read as that code page.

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


def _read_layer(path: Path, layer: str) -> Columns:
    import pyogrio.errors
    from pyogrio.raw import read

    try:
        meta, _, geometry, fields = read(path, layer=layer, datetime_as_string=True, return_fids=False)
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError) as exc:
        legacy = _legacy_text(path)
        if legacy is None:
            raise GpsError(f"{path.name}: not a readable GPX file ({str(exc).splitlines()[0]})") from None
        return _read_layer_bytes(path, legacy, layer)
    return meta, geometry, fields


def _legacy_text(path: Path) -> bytes | None:
    """The file as UTF-8 where it is not UTF-8 and declares no encoding, read as Windows-1252 (Latin-1
    for the bytes that code page leaves undefined): what older exporters write for names with
    accents, and what an XML parser rightly refuses, since undeclared XML is UTF-8. None otherwise.

    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = pathlib.Path(d) / "t.gpx"
    ...     _ = p.write_bytes(b"<gpx><name>Col de l" + bytes([0xE9]) + b"chelle</name></gpx>")
    ...     fixed = _legacy_text(p)
    ...     _ = p.write_bytes(b'<?xml version="1.0" encoding="ISO-8859-1"?><gpx>' + bytes([0xE9]) + b"</gpx>")
    ...     declared = _legacy_text(p)
    >>> fixed.decode("utf-8"), declared
    ('<gpx><name>Col de léchelle</name></gpx>', None)
    """
    try:
        data = path.read_bytes()
    except OSError:
        return None
    try:
        data.decode("utf-8")
        return None  # UTF-8 already: the parser's complaint is about something else
    except UnicodeDecodeError:
        pass
    head = data[:200].split(b"?>", 1)[0] if data.lstrip().startswith(b"<?xml") else b""
    if b"encoding" in head:
        return None
    try:
        text = data.decode("cp1252")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    return text.encode("utf-8")


def _read_layer_bytes(path: Path, data: bytes, layer: str) -> Columns:
    import io

    import pyogrio.errors
    from pyogrio.raw import read

    try:
        meta, _, geometry, fields = read(
            io.BytesIO(data), layer=layer, datetime_as_string=True, return_fids=False
        )
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError) as exc:
        raise GpsError(f"{path.name}: not a readable GPX file ({str(exc).splitlines()[0]})") from None
    return meta, geometry, fields


def read_gpx_points(path: Path) -> GpxPoints:
    """The track points of ``path`` (all tracks and segments, in file order), else its route
    points; a :class:`~curveguard.errors.GpsError` for a file GDAL cannot read as GPX, one
    without points, or points without a ``<time>``."""
    import shapely

    meta, geometry, fields = _read_layer(path, "track_points")
    if len(geometry) == 0:
        meta, geometry, fields = _read_layer(path, "route_points")
    n = len(geometry)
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
