"""IMU samples as they arrive live: ``imu.csv`` lines (DESIGN §5), one sample a line, over UDP or a
serial port.

A line is ``time,ax,ay,az,gx,gy,gz,roll_deg`` in that order, or in the order of a header line
(one that starts with ``time``) sent before it; empty fields are readings the sensor did not give.
``time`` is ISO 8601 UTC (``2025-06-21T08:00:01.250Z``) or Unix time in seconds: live there is no
video clock to refer to. Units as ``imu.csv``'s: specific force m/s², rates rad/s, the logger's lean
in degrees, positive to the right.

Parsed here with the standard library rather than :func:`curveguard.sources.imu.read_imu_csv`: that
reads a whole file and reports a bad line by number; live, a bad line is counted and skipped.
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field

DEFAULT_COLUMNS = ("time", "ax", "ay", "az", "gx", "gy", "gz", "roll_deg")


@dataclass(frozen=True)
class ImuSample:
    utc: dt.datetime
    forward_mps2: float = math.nan
    """``ax``: the forward specific force, m/s²."""
    roll_rate_rps: float = math.nan
    """``gx``: the rate about the forward axis, rad/s."""
    roll_rad: float = math.nan
    """``roll_deg`` in radians, positive to the right."""


@dataclass
class ImuDecoder:
    """Turns lines into samples; counts what it could not read."""

    columns: tuple[str, ...] = DEFAULT_COLUMNS
    lines: int = 0
    malformed: int = 0
    samples: int = 0
    _index: dict[str, int] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self._set(self.columns)

    def _set(self, columns: tuple[str, ...]) -> None:
        self.columns = columns
        self._index = {name: k for k, name in enumerate(columns)}

    def feed(self, line: str) -> ImuSample | None:
        """One line: a sample, or None (a header, a blank or a malformed line).

        >>> d = ImuDecoder()
        >>> s = d.feed("2025-06-21T08:00:01.25Z,0.5,0,-9.81,0.01,0,0,12.0")
        >>> s.utc.isoformat(), s.forward_mps2, round(math.degrees(s.roll_rad), 6)
        ('2025-06-21T08:00:01.250000+00:00', 0.5, 12.0)
        >>> d.feed("time,roll_deg"), d.feed("1750492801.5,-3").roll_rad < 0, d.feed("x,y"), d.malformed
        (None, True, None, 1)
        """
        text = line.strip()
        if not text:
            return None
        self.lines += 1
        cells = [c.strip() for c in text.split(",")]
        if cells[0].lower() == "time":
            if "time" in cells and len(set(cells)) == len(cells):
                self._set(tuple(cells))
                return None
            self.malformed += 1
            return None
        try:
            utc = _utc(cells[self._index["time"]])
            values = {name: _number(cells, self._index.get(name)) for name in ("ax", "gx", "roll_deg")}
        except (ValueError, IndexError, OverflowError):
            self.malformed += 1
            return None
        self.samples += 1
        return ImuSample(utc, values["ax"], values["gx"], math.radians(values["roll_deg"]))


def _utc(cell: str) -> dt.datetime:
    try:
        seconds = float(cell)
    except ValueError:
        stamp = dt.datetime.fromisoformat(cell.replace("Z", "+00:00"))
        return stamp.replace(tzinfo=dt.UTC) if stamp.tzinfo is None else stamp.astimezone(dt.UTC)
    if not (math.isfinite(seconds) and seconds > 1e8):
        raise ValueError("a live IMU time is ISO 8601 UTC or Unix seconds")
    return dt.datetime.fromtimestamp(seconds, dt.UTC)


def _number(cells: list[str], k: int | None) -> float:
    if k is None or k >= len(cells) or cells[k] == "" or cells[k].lower() == "nan":
        return math.nan
    return float(cells[k])


def imu_line(sample: ImuSample) -> str:
    """The line of a sample, in :data:`DEFAULT_COLUMNS` order (what the replay sends).

    >>> imu_line(ImuSample(dt.datetime(2025, 6, 21, 8, 0, 1, 250000, dt.UTC), 0.5, 0.01, math.radians(12)))
    '2025-06-21T08:00:01.250000Z,0.5,,,0.01,,,12'
    """
    stamp = sample.utc.astimezone(dt.UTC).replace(tzinfo=None).isoformat(timespec="microseconds") + "Z"
    cells = [
        _cell(sample.forward_mps2), "", "", _cell(sample.roll_rate_rps), "", "",
        _cell(math.degrees(sample.roll_rad)),
    ]  # fmt: skip
    return ",".join([stamp, *cells])


def _cell(value: float) -> str:
    return "" if not math.isfinite(value) else f"{value:.10g}"
