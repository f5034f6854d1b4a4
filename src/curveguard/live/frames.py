"""What the live loop gives and is given: its options, its frames, its counts, the statuses of
frames without a plan, and the running IMU means (:mod:`curveguard.live.engine` computes them)."""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Callable
from dataclasses import dataclass

from curveguard.errors import InputError
from curveguard.pipeline.stream import FrameResult

GPS_LOST, OFF_MAP, WAITING = "GPS lost", "off the map", "waiting for a heading"
"""Statuses of live frames without a plan, besides the stream's own."""
CAMERA_NONE, CAMERA_OK, CAMERA_LOST = "none", "ok", "lost"

Vision = Callable[[], "tuple[float, float, float] | None"]
"""The camera's newest reading: (host arrival s, lane offset m, roll rad) of its newest frame
through LNet and RNet, or None before the first."""


@dataclass(frozen=True)
class LiveOptions:
    rate_hz: float = 10.0
    """Frames per second of the GPS clock (> 0)."""
    gps_lost_s: float = 2.0
    """Without a usable fix for this long the GPS is lost: level unknown, s."""
    wait_s: float = 0.3
    """The longest a frame waits for its sources' data past its own time, s."""
    ahead_m: float = 3000.0
    """Length of the most probable path built ahead, m."""
    behind_m: float = 300.0
    """Nodes of the old road kept behind the rider when the road is rebuilt, m."""
    renew_before_end_m: float = 800.0
    """The road is rebuilt when the rider is this close to its end, m (more than the horizon)."""
    off_route_fixes: int = 2
    """Fixes in a row off the road that rebuild it."""
    history_s: float = 10.0
    """Seconds of fixes and IMU means replayed into a rebuilt road's stream."""
    max_hdop: float = 20.0
    """Fixes with a larger HDOP are not used (as :func:`curveguard.sources.gps.clean`)."""
    imu_quiet_s: float = 1.0
    """An IMU silent this long (GPS clock) is no longer waited for, s."""
    catch_up: bool = True
    """When several frames are due at once (the loop fell behind), plan only the newest; the
    others keep the last plan's level (status ``behind``). False: plan each as ``analyze`` would,
    however late (the levels then match ``analyze``'s on any machine; only the latency moves)."""
    camera_lost_s: float = 1.0
    """A camera whose newest frame is older than this is lost: the frame goes on without it (the
    lane centre, the lean from the IMU or the GPS track), s."""

    def __post_init__(self) -> None:
        if not self.rate_hz > 0 or not self.gps_lost_s > 0 or not self.wait_s >= 0:
            raise InputError("live options: the frame rate and the GPS-lost time must be positive")


@dataclass(frozen=True, eq=False)
class LiveFrame:
    """One live frame: the level, why, and what the rider's screen shows."""

    time_s: float
    utc: dt.datetime
    level: str
    status: str
    latency_ms: float
    result: FrameResult | None = None
    """The stream's frame (None where none was planned: GPS lost, off the map, no road yet)."""
    next_curve: tuple[float, float, str] | None = None
    """The next curve ahead: (distance to its entry m, radius m, ``left``/``right``)."""
    curves_ahead: tuple[tuple[float, float, float, str], ...] = ()
    """Curves within the plan's horizon: (start m, end m, radius m, direction), from the rider."""
    plan_speed: tuple[tuple[float, ...], tuple[float, ...]] = ((), ())
    """The plan's speed over the road ahead: (distance from the rider m, speed m/s)."""
    target_speed_mps: float = math.nan
    """The plan's speed 3 s of riding ahead, m/s."""
    camera: str = CAMERA_NONE
    """The camera's state at this frame: ``none`` (no camera), ``ok`` or ``lost``."""

    @property
    def speed_mps(self) -> float:
        return self.result.speed_mps if self.result is not None else math.nan

    @property
    def roll_rad(self) -> float:
        return self.result.roll_rad if self.result is not None else math.nan

    @property
    def missed_deadline(self) -> bool:
        return self.result is not None and self.result.status == "deadline missed"


@dataclass
class LiveCounts:
    fixes: int = 0
    unusable_fixes: int = 0
    imu_samples: int = 0
    late: int = 0
    """Data that arrived for a frame already computed (dropped)."""
    frames: int = 0
    deadline_missed: int = 0
    roads_built: int = 0
    behind: int = 0
    """Frames whose level came more than one frame period after their data."""
    skipped: int = 0
    """Frames not planned because a newer one was due (``catch_up``)."""
    waited_out: int = 0
    """Frames computed when their wait ran out, not when their data had come."""


@dataclass(eq=False)
class _Window:
    """The running mean of one IMU channel over windows [k·T, (k+1)·T) (as ``window_means``)."""

    period_s: float
    k: int | None = None
    total: float = 0.0
    count: int = 0

    def add(self, t: float, value: float) -> tuple[float, float, int] | None:
        """Add a sample; the window it closed, as (end s, mean, count), if any."""
        if not math.isfinite(value):
            return None
        k = math.floor(t / self.period_s + 1e-9)
        done = None
        if self.k is not None and k != self.k and self.count:
            done = ((self.k + 1) * self.period_s, self.total / self.count, self.count)
            self.total, self.count = 0.0, 0
        self.k = k
        self.total += value
        self.count += 1
        return done
