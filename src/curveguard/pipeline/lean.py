"""The lean and the lane position of a ride without a camera: what stands in for LNet and RNet when
a ride folder has GPS (and perhaps ``imu.csv``) but no video. The rest of the analysis is the video
ride's.

- Lane position: the lane centre, as SAFERIDER assumes where nothing measures it.
- Lean, by what the ride has: a logger's ``roll_deg`` in ``imu.csv`` (interpolated at each frame);
  else the gyroscope's roll rate ``gx`` integrated, pulled towards the GPS track's lean with time
  constant τ (a complementary filter: φ_k = φ_{k−1} + ω_x·Δt + (φ_gps − φ_{k−1})·Δt/τ, so the
  gyroscope gives the quick changes and the track the level, without the drift of an integral);
  else the GPS track's lean alone, the steady-turn lean φ = atan(u²κ/g) at the filtered speed u and
  the road's curvature κ where the rider is (positive to the right, DESIGN §2).

Written here rather than with a filtering library: the filter is one line per frame, and it runs
causally inside the live path's loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from curveguard.params import GRAVITY_MPS2

FloatArray = NDArray[np.float64]

LANE_CENTRE = "lane centre (no camera)"
LEAN_LOGGER = "imu.csv roll_deg"
LEAN_GYRO = "gyroscope roll rate over the GPS track's lean"
LEAN_GPS = "GPS track's lean atan(u²κ/g)"


def gps_lean_rad(speed_mps: float, curvature_1pm: float, g: float = GRAVITY_MPS2) -> float:
    """The steady-turn lean atan(u²κ/g), rad, positive to the right; 0 where either is unknown.

    >>> round(math.degrees(gps_lean_rad(20.0, 1 / 40.0)), 1)
    45.5
    >>> gps_lean_rad(float("nan"), 0.01)
    0.0
    """
    value = speed_mps**2 * curvature_1pm / g
    return math.atan(value) if math.isfinite(value) else 0.0


@dataclass(eq=False)
class TrackLean:
    """The lean of a ride without a camera, frame by frame (module docstring). ``logger`` is
    (time s, lean rad) of ``roll_deg``; ``gyro`` (window end time s, mean roll rate rad/s) of
    ``gx``; both on the GPS clock, either empty where the ride has none."""

    logger: tuple[FloatArray, FloatArray] = (np.zeros(0), np.zeros(0))
    gyro: tuple[FloatArray, FloatArray] = (np.zeros(0), np.zeros(0))
    tau_s: float = 2.0
    """The complementary filter's time constant, s (> 0)."""
    _phi: float = field(default=math.nan, init=False)
    _t: float = field(default=math.nan, init=False)

    def __post_init__(self) -> None:
        t, v = self.logger
        keep = np.isfinite(v)
        self.logger = (np.asarray(t, float)[keep], np.asarray(v, float)[keep])

    def extend(
        self,
        logger: tuple[FloatArray, FloatArray] | None = None,
        gyro: tuple[FloatArray, FloatArray] | None = None,
        keep_s: float = 10.0,
    ) -> None:
        """Append samples as they arrive (the live path): ``logger`` (time s, lean rad), ``gyro``
        (window end s, mean roll rate rad/s), each later than those held; only the last ``keep_s``
        seconds of each are kept (a frame reads the samples around its own time)."""
        for name, new in (("logger", logger), ("gyro", gyro)):
            if new is None or not np.asarray(new[0]).size:
                continue
            t_new, v_new = (np.asarray(a, dtype=np.float64) for a in new)
            if name == "logger":
                keep = np.isfinite(v_new)
                t_new, v_new = t_new[keep], v_new[keep]
            t_old, v_old = getattr(self, name)
            t, v = np.concatenate([t_old, t_new]), np.concatenate([v_old, v_new])
            recent = t >= t[-1] - keep_s if t.size else np.zeros(0, bool)
            setattr(self, name, (t[recent], v[recent]))

    @property
    def source(self) -> str:
        """Where the lean comes from (one of this module's ``LEAN_*``)."""
        if self.logger[0].size >= 2:
            return LEAN_LOGGER
        return LEAN_GYRO if self.gyro[0].size else LEAN_GPS

    def at(self, time_s: float, speed_mps: float, curvature_1pm: float) -> float:
        """The lean at ``time_s`` (rad, positive to the right), the rider at ``speed_mps`` on a road
        of ``curvature_1pm``; called in time order."""
        track = gps_lean_rad(speed_mps, curvature_1pm)
        source = self.source
        if source == LEAN_LOGGER:
            t, v = self.logger
            return float(np.interp(time_s, t, v)) if t[0] <= time_s <= t[-1] else track
        if source == LEAN_GPS:
            return track
        if not math.isfinite(self._phi):
            self._phi, self._t = track, time_s
            return track
        dt = max(time_s - self._t, 0.0)
        t_end, rate = self.gyro
        k = int(np.searchsorted(t_end, time_s, side="right")) - 1  # the latest window ended by now
        omega = float(rate[k]) if k >= 0 and time_s - t_end[k] <= max(2 * dt, 0.25) else 0.0
        self._phi += omega * dt + (track - self._phi) * min(dt / self.tau_s, 1.0)
        self._t = time_s
        return self._phi
