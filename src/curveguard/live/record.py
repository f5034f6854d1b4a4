"""``--record DIR``: a live ride kept as a ride folder that ``analyze`` and ``--replay`` read back.

- ``gps.nmea``: the NMEA sentences as received (from gpsd, each fix written as RMC and GGA);
- ``imu.csv``: the IMU samples as received, times in ISO 8601 UTC (DESIGN §5);
- ``levels.csv``: each live frame's UTC, GPS-clock time, level, status, latency, speed, lean and
  jerk — what the rider was told.

Each file is written as ``NAME.part`` and renamed when the ride ends (Ctrl-C and SIGTERM included):
a run killed outright leaves ``.part`` files, never a file that looks whole but is not. The folder
must not hold a record already.
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import TextIO

from curveguard.errors import OutputError
from curveguard.live.engine import LiveFrame
from curveguard.live.imu import DEFAULT_COLUMNS, ImuSample, imu_line
from curveguard.live.nmea import Fix, gga_sentence, rmc_sentence

FILES = ("gps.nmea", "imu.csv", "levels.csv")
LEVEL_COLUMNS = (
    "utc", "time", "level", "status", "latency_ms", "speed", "roll", "s", "jerk_now", "solve_ms",
)  # fmt: skip


class Recorder:
    """Writes a live ride into ``root`` (module docstring)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        taken = [n for n in FILES if (self.root / n).exists() or (self.root / f"{n}.part").exists()]
        if taken:
            raise OutputError(
                f"{self.root}: holds a record already ({', '.join(taken)}); choose another --record"
            )
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            self._fh: dict[str, TextIO] = {
                n: (self.root / f"{n}.part").open("w", encoding="utf-8", newline="") for n in FILES
            }
        except OSError as exc:
            raise OutputError(f"cannot record into {self.root}: {exc.strerror or exc}") from exc
        self._fh["imu.csv"].write(",".join(DEFAULT_COLUMNS) + "\n")
        self._levels = csv.writer(self._fh["levels.csv"])
        self._levels.writerow(LEVEL_COLUMNS)
        self.closed = False

    def nmea(self, line: str) -> None:
        """One NMEA sentence as received."""
        self._fh["gps.nmea"].write(line.rstrip("\r\n") + "\r\n")

    def fix(self, fix: Fix) -> None:
        """A fix from a source that is not NMEA (gpsd), written as RMC and GGA."""
        self.nmea(rmc_sentence(fix.utc, fix.lat, fix.lon, fix.speed_mps, fix.course_deg))
        self.nmea(gga_sentence(fix.utc, fix.lat, fix.lon, fix.ele_m, fix.hdop))

    def imu(self, sample: ImuSample) -> None:
        self._fh["imu.csv"].write(imu_line(sample) + "\n")

    def frame(self, frame: LiveFrame) -> None:
        r = frame.result
        stamp = frame.utc.isoformat(timespec="milliseconds").replace("+00:00", "Z")
        cells = [stamp, _num(frame.time_s, 3), frame.level, frame.status, _num(frame.latency_ms, 1)]
        if r is None:
            cells += [""] * 5
        else:
            cells += [_num(v, 4) for v in (r.speed_mps, r.roll_rad, r.s_m, r.jerk_now_mps3)]
            cells.append(_num(r.solve_ms, 1))
        self._levels.writerow(cells)

    def flush(self) -> None:
        for fh in self._fh.values():
            fh.flush()

    def close(self) -> list[Path]:
        """Finish the record: each file closed, synced and renamed to its name; the paths."""
        if self.closed:
            return [self.root / n for n in FILES]
        self.closed = True
        for name, fh in self._fh.items():
            fh.flush()
            os.fsync(fh.fileno())
            fh.close()
            os.replace(self.root / f"{name}.part", self.root / name)
        return [self.root / n for n in FILES]


def _num(value: float, digits: int) -> str:
    """A number for a CSV cell, empty where it is not finite."""
    return f"{value:.{digits}f}" if math.isfinite(value) else ""
