"""An accelerometer recorded with the ride: ``imu.csv`` of a ride folder (DESIGN §5).

Format: a header row naming at least ``time`` and ``ax``, optionally ``ay`` and ``az``; one row per
sample. ``ax, ay, az`` are the specific force (acceleration less gravity, what an accelerometer
reads) in m/s² along the bike's axes: x forward, y right, z down (SAE J670; a bike standing level
reads ax = ay = 0, az = −9.81). ``time`` is seconds on the video's clock (the frames' time), or ISO
8601 UTC, which is put on the video's clock through the GPS file's UTC and the ride's time offset.
Empty or ``nan`` fields are samples the sensor did not give and are skipped. Of the accelerometer
only ``ax`` is used: the forward specific force is the planner's a_x = u̇ + g·grade (DESIGN §3).
Optional ``gx, gy, gz`` are a gyroscope's angular rate in rad/s about the same axes; ``gx``, the
roll rate, starts the plans in place of the rate of the camera's filtered roll. Optional
``roll_deg`` is the lean from a data logger, degrees, positive to the right (DESIGN §2); a ride
without a camera takes its lean from it (:mod:`curveguard.pipeline.lean`).

Read with the standard library's csv rather than pandas: the format is four columns of numbers,
and every bad line is reported with its number.
"""

from __future__ import annotations

import csv
import datetime as dt
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import ImuError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ImuTrack:
    """Forward specific force samples in time order."""

    time_s: FloatArray
    """Seconds on the video's clock, or (``utc0`` set) since ``utc0``."""
    forward_mps2: FloatArray
    """Specific force along the bike's forward axis, m/s²."""
    source: str
    utc0: dt.datetime | None = None
    """UTC of ``time_s = 0`` where the file gave UTC times (then not yet on the video's clock)."""
    roll_rate_rps: FloatArray | None = None
    """The gyroscope's rate about the forward axis, rad/s, per sample (NaN where not given); None
    without a gyroscope."""
    roll_rad: FloatArray | None = None
    """A logger's lean, rad, positive to the right, per sample (NaN where not given); None without
    a ``roll_deg`` column."""

    @property
    def rate_hz(self) -> float:
        """Median sample rate, Hz."""
        return float(1.0 / np.median(np.diff(self.time_s))) if self.time_s.size > 1 else math.nan

    def on_video_clock(self, gps_utc0: dt.datetime | None, offset_s: float) -> ImuTrack:
        """The track with its times on the video's clock: UTC times through the GPS trace's first
        fix (GPS time = video time + ``offset_s``); numeric times are already there."""
        if self.utc0 is None:
            return self
        if gps_utc0 is None:
            raise ImuError(f"{self.source}: times are UTC but the GPS file has none to align them with")
        shift = (self.utc0 - gps_utc0).total_seconds() - offset_s
        return ImuTrack(
            self.time_s + shift, self.forward_mps2, self.source,
            roll_rate_rps=self.roll_rate_rps, roll_rad=self.roll_rad,
        )  # fmt: skip


def read_imu_csv(path: str | Path) -> ImuTrack:
    """Read ``imu.csv`` (module docstring). Raises :class:`ImuError` with the file and line."""
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            fields = [f.strip() for f in (reader.fieldnames or [])]
            if "time" not in fields or "ax" not in fields:
                raise ImuError(
                    f"{path.name}: needs a header with columns time and ax (got {','.join(fields) or 'none'})"
                )
            reader.fieldnames = fields
            rows = list(reader)
    except UnicodeDecodeError:
        raise ImuError(f"{path.name}: not a text CSV file") from None
    except csv.Error as exc:
        raise ImuError(f"{path.name}: not valid CSV ({exc})") from None
    times: list[float] = []
    stamps: list[dt.datetime] = []
    ax: list[float] = []
    gx: list[float] = []
    roll: list[float] = []
    has_gyro, has_roll = "gx" in fields, "roll_deg" in fields
    for line, row in enumerate(rows, start=2):
        t_text, a_text = (row.get("time") or "").strip(), (row.get("ax") or "").strip()
        if not t_text:
            raise ImuError(f"{path.name}: line {line}: no time")
        a = _field(a_text, path.name, line, "ax", 200.0, "m/s² is not a specific force")
        if math.isnan(a):
            continue
        try:
            times.append(float(t_text))
        except ValueError:
            try:
                stamps.append(dt.datetime.fromisoformat(t_text.replace("Z", "+00:00")))
            except ValueError:
                raise ImuError(
                    f"{path.name}: line {line}: time {t_text!r} is neither seconds nor ISO 8601"
                ) from None
        ax.append(a)
        if has_gyro:
            gx.append(_field(row.get("gx"), path.name, line, "gx", 50.0, "rad/s is not an angular rate"))
        if has_roll:
            roll.append(_field(row.get("roll_deg"), path.name, line, "roll_deg", 80.0, "° is not a lean"))
    if times and stamps:
        raise ImuError(f"{path.name}: times mix seconds and ISO 8601")
    utc0 = None
    if stamps:
        if any(s.tzinfo is None for s in stamps):
            raise ImuError(f"{path.name}: ISO 8601 times need a time zone (e.g. Z)")
        utc0 = stamps[0]
        times = [(s - utc0).total_seconds() for s in stamps]
    t = np.asarray(times, dtype=np.float64)
    if t.size < 2:
        raise ImuError(f"{path.name}: fewer than two accelerometer samples")
    if not np.all(np.isfinite(t)):
        raise ImuError(f"{path.name}: a time is not finite")
    back = np.nonzero(np.diff(t) <= 0)[0]
    if back.size:
        raise ImuError(f"{path.name}: times do not increase at line {int(back[0]) + 3}")
    gyro = np.asarray(gx, dtype=np.float64) if has_gyro else None
    lean = np.radians(np.asarray(roll, dtype=np.float64)) if has_roll else None
    return ImuTrack(t, np.asarray(ax, dtype=np.float64), path.name, utc0, gyro, lean)


def _field(text: str | None, name: str, line: int, column: str, bound: float, meaning: str) -> float:
    """One numeric field of ``column``; NaN where empty or ``nan``. Beyond ±``bound`` it is refused
    as ``meaning`` says (unit first)."""
    text = (text or "").strip()
    if not text or text.lower() == "nan":
        return math.nan
    try:
        value = float(text)
    except ValueError:
        raise ImuError(f"{name}: line {line}: {column} {text!r} is not a number") from None
    if not math.isfinite(value) or abs(value) > bound:
        raise ImuError(f"{name}: line {line}: {column} {text} {meaning}")
    return value


def window_means(
    time_s: FloatArray, values: FloatArray, period_s: float
) -> tuple[FloatArray, FloatArray, NDArray[np.int64]]:
    """Means of ``values`` over consecutive windows [k·T, (k+1)·T) of ``period_s`` T: each window's
    end time (when its mean is known, so that a causal filter may use it), mean and sample count;
    windows without samples (NaN values count as none) are left out.

    >>> t_end, mean, n = window_means(np.array([0.0, 0.05, 0.1, 0.31]), np.array([1.0, 3.0, 5.0, 7.0]), 0.1)
    >>> t_end.round(2).tolist(), mean.tolist(), n.tolist()
    ([0.1, 0.2, 0.4], [2.0, 5.0, 7.0], [2, 1, 1])
    """
    if not period_s > 0:
        raise ImuError(f"the averaging period must be positive, not {period_s} s")
    keep = np.isfinite(values)
    time_s, values = time_s[keep], values[keep]
    k = np.floor(time_s / period_s + 1e-9).astype(np.int64)
    uniq, inverse, counts = np.unique(k, return_inverse=True, return_counts=True)
    sums = np.bincount(inverse, weights=values)
    ends = np.asarray((uniq + 1) * period_s, dtype=np.float64)
    return ends, np.asarray(sums / counts, dtype=np.float64), counts.astype(np.int64)
