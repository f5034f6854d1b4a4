"""Decoding live GPS streams into fixes, and writing them back out for the replay server.

Two line protocols, one :class:`Fix` per epoch from each:

* NMEA 0183 (:class:`NmeaDecoder`): the ``RMC`` sentence (recommended minimum: UTC time, status,
  position, speed over ground in knots, course over ground, date) carries the fix; ``GGA`` (UTC time,
  position, fix quality, satellites, HDOP, altitude above mean sea level) adds elevation and HDOP, or
  carries the fix itself for receivers that send no RMC; ``ZDA`` (UTC date and time) supplies the date.
  Sentences are parsed by pynmea2 with the checksum required (NMEA 0183 §5.3: ``*HH``, the XOR of
  every character between ``$`` and ``*``).
* gpsd's JSON protocol (:class:`GpsdDecoder`, https://gpsd.gitlab.io/gpsd/gpsd_json.html): one JSON
  object a line; the ``TPV`` (time-position-velocity) report carries the fix, ``SKY`` the HDOP.

Neither decoder raises on its input: every non-blank line is counted in :class:`DecoderCounts`, as a
usable sentence or as malformed, so a noisy link shows up in the counts and never stops the ride.

The writers (:func:`rmc_sentence`, :func:`gga_sentence`, :func:`tpv_json`) serve a recorded ride as a
receiver would, with positions to 1e-5 arc minute (under 0.02 m) and speeds to 0.001 knot.

>>> dec = NmeaDecoder()
>>> fix = dec.feed("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A")
>>> fix.utc.isoformat(), round(fix.lat, 6), round(fix.lon, 6), round(fix.speed_mps / KNOT_MPS, 3)
('1994-03-23T12:35:19+00:00', 48.1173, 11.516667, 22.4)
>>> back = NmeaDecoder().feed(rmc_sentence(fix.utc, fix.lat, fix.lon, fix.speed_mps, fix.course_deg))
>>> abs(back.lat - fix.lat) < 1e-7, abs(back.speed_mps - fix.speed_mps) < 1e-3
(True, True)
"""

from __future__ import annotations

import datetime as dt
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import pynmea2

KNOT_MPS = 1852.0 / 3600.0
"""One international knot (1852 m per hour) in m/s."""

WATCH_COMMAND = '?WATCH={"enable":true,"json":true}\n'
"""The command that asks gpsd to stream JSON reports (gpsd JSON protocol, ``?WATCH``)."""


@dataclass(frozen=True)
class Fix:
    """One GPS fix: UTC time (timezone-aware), WGS84 position in degrees, speed over ground (m/s),
    course over ground (degrees clockwise from true north), elevation above mean sea level (m) and
    HDOP; NaN where the source did not say. ``source`` is ``"nmea"`` or ``"gpsd"``."""

    utc: dt.datetime
    lat: float
    lon: float
    speed_mps: float = math.nan
    course_deg: float = math.nan
    ele_m: float = math.nan
    hdop: float = math.nan
    source: str = ""


@dataclass
class DecoderCounts:
    """What a decoder has seen. ``lines`` (non-blank lines fed) = ``sentences`` (usable sentences, or
    gpsd JSON reports) + ``malformed`` (bad checksum, truncated, garbage, unparsable or impossible
    fields, invalid JSON). Of the sentences: ``ignored`` (other types: GSA, GSV, VTG, VERSION…),
    ``no_fix`` (RMC status V, GGA quality 0, TPV mode < 2) and ``fixes`` (fixes emitted)."""

    lines: int = 0
    sentences: int = 0
    malformed: int = 0
    ignored: int = 0
    no_fix: int = 0
    fixes: int = 0

    def tally(self, outcome: str, fix: Fix | None) -> None:
        """Count one usable sentence: its outcome (``ignored``, ``no_fix`` or another) and its fix."""
        self.sentences += 1
        self.ignored += outcome == "ignored"
        self.no_fix += outcome == "no_fix"
        self.fixes += fix is not None


def _utc_now() -> dt.datetime:
    return dt.datetime.now(dt.UTC)


def _num(value: Any) -> float:
    """A numeric field: NaN when empty; ValueError when not a finite number."""
    if value is None or value == "":
        return math.nan
    if isinstance(value, bool):
        raise ValueError("a boolean is not a number")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{value!r} is not finite")
    return out


def _time_of_day(msg: Any) -> dt.time:
    ts = msg.timestamp
    if not isinstance(ts, dt.time):
        raise ValueError(f"no UTC time of day ({ts!r})")
    return ts.replace(tzinfo=None)


def _position(msg: Any) -> tuple[float, float] | None:
    """Latitude and longitude in degrees, None when the fields are empty; ValueError when invalid."""
    if not msg.lat or not msg.lon:
        return None
    if msg.lat_dir not in ("N", "S") or msg.lon_dir not in ("E", "W"):
        raise ValueError("hemisphere is not N/S, E/W")
    lat, lon = float(msg.latitude), float(msg.longitude)
    if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
        raise ValueError(f"position {lat}, {lon} out of range")
    return lat, lon


def _combine(day: dt.date, tod: dt.time) -> dt.datetime:
    return dt.datetime.combine(day, tod, tzinfo=dt.UTC)


def _nearest(tod: dt.time, ref: dt.datetime) -> dt.datetime:
    """The UTC date-time with time of day ``tod`` nearest to ``ref`` (so midnight rolls over)."""
    days = (ref.date() + dt.timedelta(days=d) for d in (-1, 0, 1))
    return min((_combine(d, tod) for d in days), key=lambda t: abs(t - ref))


class NmeaDecoder:
    """NMEA 0183 lines in, at most one :class:`Fix` per epoch out (see the module doc).

    A fix is emitted on an RMC with status ``A``; its elevation and HDOP come from a GGA of the same
    UTC time of day if that GGA came just before (a receiver that sends its RMC before its GGA in
    each epoch gives NaN elevation: the fix is not held back for it). Until an RMC has been seen in
    the stream, a GGA with quality > 0 emits the fix (speed and course NaN: GGA carries neither);
    once an RMC has been seen, GGA never emits, and an RMC of the same time as the fix just emitted
    (from a GGA, or a second talker's RMC) emits nothing. A GGA carries no date: it takes the date of
    the last RMC or ZDA seen, else the host's current UTC date (``clock``), in either case the date
    that puts the fix nearest to that reference, so a stream across midnight rolls over to the next
    day. Any talker (GP, GN, GL, GA, BD…) is read.
    """

    def __init__(self, clock: Callable[[], dt.datetime] = _utc_now) -> None:
        self.counts = DecoderCounts()
        self._clock = clock
        self._ref: dt.datetime | None = None  # the latest UTC date-time known (RMC, ZDA, a fix)
        self._seen_rmc = False
        self._gga: tuple[dt.time, float, float] | None = None  # time of day, ele, hdop of the last GGA
        self._emitted: dt.time | None = None  # time of day of the last fix emitted

    def feed(self, line: str) -> Fix | None:
        """Decode one line (with or without its line ending); the new fix, or None."""
        text = line.strip()
        if not text:
            return None
        c = self.counts
        c.lines += 1
        try:
            if not text.startswith("$"):
                raise ValueError("an NMEA sentence starts with $")
            msg = pynmea2.parse(text, check=True)
        except pynmea2.SentenceTypeError:  # checksum right, a type pynmea2 does not know
            c.sentences += 1
            c.ignored += 1
            return None
        except Exception:  # never raise on input: garbage, bad checksum, truncation
            c.malformed += 1
            return None
        try:
            fix, outcome = self._interpret(msg)
        except (ValueError, TypeError, AttributeError, IndexError, OverflowError):
            c.malformed += 1
            return None
        c.tally(outcome, fix)
        if fix is not None:
            self._emitted = fix.utc.time().replace(tzinfo=None)
            self._ref = fix.utc
        return fix

    def _date_for(self, tod: dt.time) -> dt.datetime:
        return _nearest(tod, self._ref if self._ref is not None else self._clock())

    def _interpret(self, msg: Any) -> tuple[Fix | None, str]:
        if isinstance(msg, pynmea2.RMC):
            return self._rmc(msg)
        if isinstance(msg, pynmea2.GGA):
            return self._gga_sentence(msg)
        if isinstance(msg, pynmea2.ZDA):
            tod = _time_of_day(msg)
            self._ref = _combine(dt.date(int(msg.year), int(msg.month), int(msg.day)), tod)
            return None, "used"
        return None, "ignored"

    def _rmc(self, msg: Any) -> tuple[Fix | None, str]:
        day = msg.datestamp if isinstance(msg.datestamp, dt.date) else None
        if msg.status != "A":  # V: void, often with no time yet
            if day is not None and isinstance(msg.timestamp, dt.time):
                self._ref = _combine(day, _time_of_day(msg))
            return None, "no_fix"
        tod = _time_of_day(msg)
        pos = _position(msg)
        if pos is None:
            return None, "no_fix"
        speed = _num(msg.spd_over_grnd) * KNOT_MPS
        course = _num(msg.true_course)
        if speed < 0.0:
            raise ValueError("negative speed")
        utc = _combine(day, tod) if day is not None else self._date_for(tod)
        self._ref = utc
        self._seen_rmc = True
        if tod == self._emitted:
            return None, "used"
        ele, hdop = math.nan, math.nan
        if self._gga is not None and self._gga[0] == tod:
            ele, hdop = self._gga[1], self._gga[2]
        return Fix(utc, pos[0], pos[1], speed, course, ele, hdop, "nmea"), "used"

    def _gga_sentence(self, msg: Any) -> tuple[Fix | None, str]:
        qual = msg.gps_qual
        if qual is None or qual == "" or qual == 0:
            self._gga = None
            return None, "no_fix"
        if not isinstance(qual, int) or qual < 0:
            raise ValueError(f"GGA quality {qual!r}")
        tod = _time_of_day(msg)
        pos = _position(msg)
        if pos is None:
            return None, "no_fix"
        ele, hdop = _num(msg.altitude), _num(msg.horizontal_dil)
        self._gga = (tod, ele, hdop)
        if self._seen_rmc or tod == self._emitted:
            return None, "used"
        return Fix(self._date_for(tod), pos[0], pos[1], ele_m=ele, hdop=hdop, source="nmea"), "used"


class GpsdDecoder:
    """gpsd JSON reports in (https://gpsd.gitlab.io/gpsd/gpsd_json.html), a :class:`Fix` per TPV out.

    A ``TPV`` with ``mode`` >= 2 (2D or 3D fix) and ``lat``/``lon`` gives a fix: ``time`` (ISO 8601
    UTC), ``speed`` (m/s), ``track`` (degrees from true north), ``altMSL`` (or the older ``alt``), and
    the HDOP of the latest ``SKY`` report. TPV mode 0 or 1 counts as no fix; other classes (VERSION,
    DEVICES, WATCH, SKY…) are ignored; a line that is not a JSON object, or a TPV with a fix but
    without a valid time or position, is malformed.
    """

    def __init__(self) -> None:
        self.counts = DecoderCounts()
        self._hdop = math.nan

    def feed(self, line: str) -> Fix | None:
        """Decode one JSON line; the new fix, or None."""
        text = line.strip()
        if not text:
            return None
        c = self.counts
        c.lines += 1
        try:
            obj = json.loads(text)
            if not isinstance(obj, dict) or not isinstance(obj.get("class"), str):
                raise ValueError("not a gpsd report")
            fix, outcome = self._interpret(obj)
        except (ValueError, TypeError, OverflowError, RecursionError):
            c.malformed += 1
            return None
        c.tally(outcome, fix)
        return fix

    def _interpret(self, obj: dict[str, Any]) -> tuple[Fix | None, str]:
        if obj["class"] == "SKY":
            hdop = _num(obj.get("hdop"))
            if math.isfinite(hdop):
                self._hdop = hdop
            return None, "ignored"
        if obj["class"] != "TPV":
            return None, "ignored"
        mode = obj.get("mode", 0)
        if isinstance(mode, bool) or not isinstance(mode, int):
            raise ValueError(f"TPV mode {mode!r}")
        if mode < 2:
            return None, "no_fix"
        lat, lon = _num(obj.get("lat")), _num(obj.get("lon"))
        if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
            raise ValueError("TPV without a valid position")
        stamp = obj.get("time")
        if not isinstance(stamp, str):
            raise ValueError("TPV without a time")
        utc = dt.datetime.fromisoformat(stamp)
        utc = utc.replace(tzinfo=dt.UTC) if utc.tzinfo is None else utc.astimezone(dt.UTC)
        ele = _num(obj.get("altMSL", obj.get("alt")))
        speed, track = _num(obj.get("speed")), _num(obj.get("track"))
        return Fix(utc, lat, lon, speed, track, ele, self._hdop, "gpsd"), "used"


def make_decoder(protocol: str) -> NmeaDecoder | GpsdDecoder:
    """The decoder for a line protocol: ``"nmea"`` or ``"gpsd"`` (ValueError otherwise)."""
    if protocol == "nmea":
        return NmeaDecoder()
    if protocol == "gpsd":
        return GpsdDecoder()
    raise ValueError(f"unknown GPS protocol {protocol!r}: expected 'nmea' or 'gpsd'")


# --- writers -------------------------------------------------------------------------------------


def _check_utc(utc: dt.datetime) -> dt.datetime:
    if utc.tzinfo is None:
        raise ValueError("utc must be a timezone-aware datetime")
    return utc.astimezone(dt.UTC)


def _nmea_time(utc: dt.datetime) -> tuple[str, dt.date]:
    """``hhmmss.ss`` (rounded to 0.01 s) and the date it falls on."""
    utc = _check_utc(utc)
    us = ((utc.hour * 60 + utc.minute) * 60 + utc.second) * 1_000_000 + utc.microsecond
    cs = (us + 5_000) // 10_000
    day = utc.date()
    if cs >= 8_640_000:
        cs -= 8_640_000
        day += dt.timedelta(days=1)
    s, frac = divmod(cs, 100)
    return f"{s // 3600:02d}{s // 60 % 60:02d}{s % 60:02d}.{frac:02d}", day


def _nmea_angle(value: float, deg_digits: int, hemis: str) -> tuple[str, str]:
    """Degrees to ``d…dmm.mmmmm`` and the hemisphere letter (``hemis``: positive, negative)."""
    if not math.isfinite(value):
        raise ValueError(f"a position must be finite, not {value}")
    units = round(abs(value) * 60 * 100_000)  # 1e-5 arc minute
    deg, rest = divmod(units, 60 * 100_000)
    minutes, frac = divmod(rest, 100_000)
    return f"{deg:0{deg_digits}d}{minutes:02d}.{frac:05d}", hemis[0] if value >= 0 else hemis[1]


def _field(value: float, fmt: str) -> str:
    return format(value, fmt) if math.isfinite(value) else ""


def _sentence(body: str) -> str:
    return f"${body}*{pynmea2.NMEASentence.checksum(body):02X}"


def rmc_sentence(utc: dt.datetime, lat: float, lon: float, speed_mps: float, course_deg: float) -> str:
    """A ``$GPRMC`` sentence (NMEA 0183 v2.3, status A, mode A) with its checksum, no line ending.

    ``utc`` timezone-aware; ``lat``/``lon`` degrees WGS84; ``speed_mps`` m/s (written in knots);
    ``course_deg`` degrees from true north. A NaN speed or course writes an empty field.

    >>> import datetime as dt
    >>> rmc_sentence(dt.datetime(1994, 3, 23, 12, 35, 19, tzinfo=dt.UTC), 48.1173, 11.5166667, 11.52, 84.4)
    '$GPRMC,123519.00,A,4807.03800,N,01131.00000,E,22.393,84.40,230394,,,A*6F'
    """
    time, day = _nmea_time(utc)
    la, ns = _nmea_angle(lat, 2, "NS")
    lo, ew = _nmea_angle(lon, 3, "EW")
    speed = _field(speed_mps / KNOT_MPS, ".3f")
    course = _field(course_deg % 360.0 if math.isfinite(course_deg) else course_deg, ".2f")
    return _sentence(f"GPRMC,{time},A,{la},{ns},{lo},{ew},{speed},{course},{day:%d%m%y},,,A")


def gga_sentence(
    utc: dt.datetime,
    lat: float,
    lon: float,
    ele_m: float = math.nan,
    hdop: float = math.nan,
    satellites: int = 8,
) -> str:
    """A ``$GPGGA`` sentence (GPS fix, quality 1) with its checksum, no line ending.

    ``ele_m`` altitude above mean sea level (m), ``hdop`` horizontal dilution of precision; NaN
    writes an empty field. The geoid separation is left empty.

    >>> import datetime as dt
    >>> gga_sentence(dt.datetime(1994, 3, 23, 12, 35, 19, tzinfo=dt.UTC), 48.1173, 11.5166667, 545.4, 0.9)
    '$GPGGA,123519.00,4807.03800,N,01131.00000,E,1,08,0.90,545.40,M,,M,,*7C'
    """
    time, _ = _nmea_time(utc)
    la, ns = _nmea_angle(lat, 2, "NS")
    lo, ew = _nmea_angle(lon, 3, "EW")
    alt = _field(ele_m, ".2f")
    unit = "M" if alt else ""
    return _sentence(
        f"GPGGA,{time},{la},{ns},{lo},{ew},1,{satellites:02d},{_field(hdop, '.2f')},{alt},{unit},,M,,"
    )


def tpv_json(fix: Fix) -> str:
    """One gpsd ``TPV`` report for ``fix`` (mode 3 with an elevation, else 2), compact JSON, no line
    ending; NaN fields are left out.

    >>> import datetime as dt
    >>> tpv_json(Fix(dt.datetime(2024, 5, 1, 8, 0, 0, 250000, tzinfo=dt.UTC), 47.5, 8.25, 12.5))
    '{"class":"TPV","device":"curveguard","mode":2,"time":"2024-05-01T08:00:00.250Z","lat":47.5,"lon":8.25,"speed":12.5}'
    """
    utc = _check_utc(fix.utc)
    report: dict[str, Any] = {
        "class": "TPV",
        "device": "curveguard",
        "mode": 3 if math.isfinite(fix.ele_m) else 2,
        "time": utc.strftime("%Y-%m-%dT%H:%M:%S.") + f"{utc.microsecond // 1000:03d}Z",
        "lat": fix.lat,
        "lon": fix.lon,
    }
    for key, value in (("altMSL", fix.ele_m), ("speed", fix.speed_mps), ("track", fix.course_deg)):
        if math.isfinite(value):
            report[key] = value
    return json.dumps(report, separators=(",", ":"))
