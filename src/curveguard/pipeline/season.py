"""A ride and a season as ridden, from analyses' timelines: each curve's pass against its grip
speed, a ride's summary row, and the g-g points of the rider's envelope.

A curve is :func:`curveguard.road.curves.find_curves`'s. Its grip speed at a sample is √(a_y,max/|κ|)
on the road's curvature there; a pass's **speed ratio** is the largest of u·√(|κ|/a_y,max) over the
curve's samples (1: at the vehicle's lateral limit), and its **peak usage** the largest g-g usage
(a_x/a_x,max)² + (u²κ/a_y,max)² (:func:`curveguard.pipeline.measure.gg_usage`), both from the
analysis's own speed and acceleration estimates (a real ride has no truth). A pass with peak usage
above 1 is an approach taken beyond the vehicle's grip as estimated: a **dangerous approach** of
the summary, as the warning measure (DESIGN §8) calls one from the truth.

>>> import numpy as np
>>> tl = {"s": np.array([0., 10., 20., 30.]), "speed": np.full(4, 10.), "accel": np.zeros(4),
...       "curvature": np.array([0., .05, .05, 0.]), "time": np.arange(4.), "lat": np.zeros(4),
...       "lon": np.zeros(4)}
>>> from curveguard.road.curves import Curve
>>> p = curve_passes(tl, [Curve(10., 20., .05, 11.83)], ax_max_mps2=4., ay_max_mps2=7.)[0]
>>> round(p.speed_ratio, 3), round(p.peak_usage, 3)   # 10 m/s where 7 m/s² allows 11.83
(0.845, 0.51)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from curveguard.pipeline.measure import gg_usage
from curveguard.road.curves import Curve

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CurvePass:
    """One curve as ridden."""

    start_m: float
    """The curve's entry along the ride's route, m."""
    radius_m: float
    """Its tightest radius, 1/|κ_peak|, m."""
    time_s: float
    """Ride time of the pass's fastest sample relative to grip, s."""
    lat: float
    """Where that sample lies, degrees."""
    lon: float
    speed_mps: float
    """The speed there, m/s."""
    grip_speed_mps: float
    """√(a_y,max/|κ|) there, m/s."""
    speed_ratio: float
    """max u·√(|κ|/a_y,max) over the curve (1: at the lateral limit)."""
    peak_usage: float
    """max g-g usage over the curve (> 1: beyond grip as estimated)."""


@dataclass(frozen=True)
class RideSummary:
    """One row of the season's table."""

    ride: str
    start_utc: str
    """ISO 8601 UTC of the first frame ("" where the GPS file has no date)."""
    km: float
    """Distance ridden along the matched route, km."""
    minutes: float
    curves: int
    """Curves passed."""
    dangerous: int
    """Curves passed beyond grip as estimated (peak usage > 1)."""
    caution: int
    """Caution warnings shown (onsets)."""
    danger: int
    """Danger warnings shown (onsets)."""
    judged_share: float
    """Share of the frames with a level other than unknown."""
    fastest_ratio: float
    """The largest speed ratio of the ride's passes (NaN: no curve)."""
    fastest_radius_m: float
    fastest_speed_kmh: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def curve_passes(
    timeline: Mapping[str, NDArray[Any]], curves: Sequence[Curve], *, ax_max_mps2: float, ay_max_mps2: float
) -> list[CurvePass]:
    """Each curve the timeline passes through (a sample inside it with a known speed), in order."""
    s = np.asarray(timeline["s"], float)
    u = np.asarray(timeline["speed"], float)
    known = np.isfinite(s) & np.isfinite(u)
    out = []
    for c in curves:
        idx = np.nonzero(known & (s >= c.start_m) & (s <= c.end_m))[0]
        if idx.size == 0:
            continue
        k = np.abs(np.nan_to_num(np.asarray(timeline["curvature"], float)[idx]))
        ratio = u[idx] * np.sqrt(k / ay_max_mps2)
        ax = np.nan_to_num(np.asarray(timeline["accel"], float)[idx])
        usage = gg_usage(ax, u[idx] ** 2 * k, ax_max_mps2, ay_max_mps2)
        i = int(np.argmax(ratio))
        j = int(idx[i])
        out.append(
            CurvePass(
                start_m=c.start_m, radius_m=1.0 / abs(c.peak_curvature), time_s=float(timeline["time"][j]),
                lat=float(timeline["lat"][j]), lon=float(timeline["lon"][j]), speed_mps=float(u[j]),
                grip_speed_mps=math.sqrt(ay_max_mps2 / k[i]) if k[i] > 0 else math.inf,
                speed_ratio=float(ratio[i]), peak_usage=float(np.max(usage)),
            )
        )  # fmt: skip
    return out


def onset_counts(levels: NDArray[Any]) -> dict[str, int]:
    """Onsets of caution and of danger: frames whose level rises to it (a danger straight after a
    caution is a danger onset; a caution after a danger is none)."""
    rank = {"unknown": 0, "safe": 0, "caution": 1, "danger": 2}
    r = np.array([rank.get(str(x), 0) for x in levels])
    prev = np.concatenate([[0], r[:-1]])
    rising = r > prev
    return {"caution": int(np.sum(rising & (r == 1))), "danger": int(np.sum(rising & (r == 2)))}


def summarise_ride(
    name: str, timeline: Mapping[str, NDArray[Any]], passes: Sequence[CurvePass]
) -> RideSummary:
    """The ride's row: when, how far and long, its curves, its warnings, its fastest pass."""
    t = np.asarray(timeline["time"], float)
    s = np.asarray(timeline["s"], float)
    s = s[np.isfinite(s)]
    utc = timeline.get("utc")
    start = ""
    if utc is not None and len(utc) and not np.isnat(utc[0]):
        start = str(np.datetime_as_string(utc[0], unit="s")) + "Z"
    counts = onset_counts(np.asarray(timeline["level"]))
    levels = np.asarray(timeline["level"]).astype(str)
    fastest = max(passes, key=lambda p: p.speed_ratio, default=None)
    nan = math.nan
    return RideSummary(
        ride=name, start_utc=start, km=float(np.ptp(s)) / 1000 if s.size else 0.0,
        minutes=float(t[-1] - t[0]) / 60 if t.size else 0.0, curves=len(passes),
        dangerous=sum(p.peak_usage > 1 for p in passes), caution=counts["caution"], danger=counts["danger"],
        judged_share=float(np.mean(levels != "unknown")) if levels.size else 0.0,
        fastest_ratio=fastest.speed_ratio if fastest else nan,
        fastest_radius_m=fastest.radius_m if fastest else nan,
        fastest_speed_kmh=3.6 * fastest.speed_mps if fastest else nan,
    )  # fmt: skip


def gg_points(timeline: Mapping[str, NDArray[Any]]) -> tuple[FloatArray, FloatArray]:
    """The rider's (lateral, longitudinal) accelerations as ridden, m/s²: u²κ (positive to the left,
    as κ) and the along-track acceleration, at the frames where both are known."""
    u = np.asarray(timeline["speed"], float)
    lat = u**2 * np.asarray(timeline["curvature"], float)
    lon = np.asarray(timeline["accel"], float)
    ok = np.isfinite(lat) & np.isfinite(lon)
    return lat[ok], lon[ok]
