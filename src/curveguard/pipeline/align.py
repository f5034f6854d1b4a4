"""The video–GPS time offset read from the ride itself: the camera's roll against the lean the GPS
track asks for.

Where neither ``ride.toml`` nor a GoPro container says how the video's clock and the GPS's relate,
the files' creation times are all there is, and a camera's clock is often seconds off (minutes, or
hours where a time zone was taken for UTC); at 25 m/s each second puts the rider 25 m from where the
plans think he is. But the ride carries its own clock mark: a bike leans into each turn, by about
φ = atan(v·ψ̇/g) at speed v and yaw rate ψ̇ (the balance of a steady turn on thin tyres; the model's
round tyres lean a little more, :func:`curveguard.sim.rider.steady_roll`, and only the timing
matters here), which the GPS track gives, and RNet reads the same lean from the frames. The offset
at which the two series correlate best is the offset of the clocks.

:func:`track_lean_rad` is the GPS side: the fixes, in local metres, fitted by smoothing splines in
time (Reinsch's, as :mod:`curveguard.road.geometry` fits node chains), so that the lateral
acceleration (ẋÿ − ẏẍ)/v of the fit gives the lean. :func:`best_offset` searches every offset with
enough overlap for the highest Pearson correlation of the overlapping parts, coarse then fine
(written here, not taken from scipy's ``correlate``: a correlation per offset over only the samples
both series have, gaps left out, is not what an unnormalised cross-correlation gives). The answer
is trusted only where the peak is high and stands clear of every other offset more than
:data:`PEAK_APART_S` away (a road of evenly spaced curves correlates at several offsets), and the
ride turns enough to tell.

The lean leads the turning a little (the rider leans before the bike's heading follows), and the
offset found carries that lead: on simulated rides (``benchmarks/bench_alignment.py``, the rider's
roll with 2.5° of noise, 90 s clips of 180 s of 1 Hz GPS) the median error is under 0.1 s and 90 %
lie within 0.3 s; none trusted was more than 1 s off; the shipped RNet on rendered frames, 8 of
10 rides trusted, median error +0.08 s, all within 0.9 s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import make_smoothing_spline

from curveguard.errors import InputError, VideoError
from curveguard.params import GRAVITY_MPS2

if TYPE_CHECKING:
    from pathlib import Path

    from curveguard.perception.protocol import FramePerception
    from curveguard.sources.gps import GpsTrace

FloatArray = NDArray[np.float64]

STEP_S = 0.1
"""The common grid both series are compared on, s."""
MIN_CORRELATION = 0.6
"""Peak correlation needed to trust an offset."""
PEAK_MARGIN = 0.15
"""How much the peak must exceed every correlation more than :data:`PEAK_APART_S` from it."""
PEAK_APART_S = 5.0
MAX_VIDEO_S = 600.0
"""The video's first ten minutes are read for its roll: enough curves to place it, and every frame
of the video must be decoded to read them."""
MIN_LEAN_STD_RAD = 0.04
"""The GPS lean must vary this much (about 2.3°) over the overlap: a ride that turns."""


@dataclass(frozen=True)
class OffsetEstimate:
    """The best offset (GPS time = video time + offset) and how far to trust it."""

    offset_s: float
    correlation: float
    """Pearson correlation of the two series at the offset."""
    runner_up: float
    """The highest correlation more than :data:`PEAK_APART_S` from it (−1 where there is none)."""
    overlap_s: float
    """How long the two series overlap at the offset, s."""
    lean_std_rad: float
    """Spread of the GPS lean over that overlap, rad."""

    @property
    def trusted(self) -> bool:
        return bool(
            self.correlation >= MIN_CORRELATION
            and self.correlation - self.runner_up >= PEAK_MARGIN
            and self.lean_std_rad >= MIN_LEAN_STD_RAD
        )

    @property
    def why_not(self) -> str:
        """Why the offset is not trusted, in words ("" where it is)."""
        if self.lean_std_rad < MIN_LEAN_STD_RAD:
            return f"the ride turns too little (lean spread {np.degrees(self.lean_std_rad):.1f}°)"
        if self.correlation < MIN_CORRELATION:
            return f"the roll follows the track's lean poorly (correlation {self.correlation:.2f})"
        if self.correlation - self.runner_up < PEAK_MARGIN:
            return (
                f"two offsets fit about as well (correlation {self.correlation:.2f} "
                f"against {self.runner_up:.2f} elsewhere)"
            )
        return ""


def track_lean_rad(
    time_s: ArrayLike,
    x_m: ArrayLike,
    y_m: ArrayLike,
    step_s: float = STEP_S,
    smoothing_s: float = 1.5,
    max_gap_s: float = 3.0,
    min_speed_mps: float = 3.0,
) -> tuple[FloatArray, FloatArray]:
    """The steady-state lean φ = atan(a_y/g), rad (> 0 leaning right, DESIGN §2), that a track of
    fixes asks for, on a grid every ``step_s`` from its first fix: a_y = (ẋÿ − ẏẍ)/v of smoothing
    splines x(t), y(t) (x east, y north, m; penalty λ = ``smoothing_s``⁴), turned to right-positive.
    NaN inside gaps longer than ``max_gap_s`` and below ``min_speed_mps``.

    Round a circle of radius 50 m at 15 m/s, anticlockwise (a left turn), five fixes a second:
    φ = −atan(15²/(50·9.81)) = −24.6°, read as −24.5° through the smoothing (fixes a second apart,
    17° of the circle, read −23.6°):

    >>> t = np.arange(0.0, 40.0, 0.2)
    >>> g, lean = track_lean_rad(t, 50 * np.cos(0.3 * t), 50 * np.sin(0.3 * t))
    >>> round(float(np.degrees(np.median(lean))), 1)
    -24.5
    """
    t = np.asarray(time_s, dtype=np.float64)
    x, y = np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
    ok = np.isfinite(t) & np.isfinite(x) & np.isfinite(y)
    t, x, y = t[ok], x[ok], y[ok]
    if t.size < 5 or np.any(np.diff(t) <= 0):
        raise InputError("the GPS track needs at least 5 fixes in time order to give a lean")
    grid = np.arange(0.0, t[-1] - t[0] + 1e-9, step_s) + t[0]
    lam = smoothing_s**4
    fx, fy = make_smoothing_spline(t, x, lam=lam), make_smoothing_spline(t, y, lam=lam)
    vx, vy, ax, ay = fx(grid, 1), fy(grid, 1), fx(grid, 2), fy(grid, 2)
    v = np.hypot(vx, vy)
    lateral_ccw = (vx * ay - vy * ax) / np.maximum(v, 1e-9)
    lean = np.arctan(-lateral_ccw / GRAVITY_MPS2)
    after = np.clip(np.searchsorted(t, grid, side="right"), 1, t.size - 1)
    gap = (t[after] - t[after - 1]) > max_gap_s
    lean[gap | (v < min_speed_mps)] = np.nan
    return grid, lean


def on_grid(
    time_s: ArrayLike, values: ArrayLike, step_s: float = STEP_S, max_gap_s: float = 1.0
) -> FloatArray:
    """``values`` at times ``time_s`` (s, increasing) interpolated onto a grid every ``step_s`` from
    0; NaN before the first sample, after the last and in gaps longer than ``max_gap_s``.

    >>> on_grid([0.0, 0.2, 3.0], [0.0, 2.0, 5.0]).round(2).tolist()[:4]
    [0.0, 1.0, 2.0, nan]
    """
    t, v = np.asarray(time_s, dtype=np.float64), np.asarray(values, dtype=np.float64)
    ok = np.isfinite(t) & np.isfinite(v)
    t, v = t[ok], v[ok]
    if t.size == 0:
        return np.zeros(0)
    grid = np.arange(0.0, t[-1] + 1e-9, step_s)
    out = np.interp(grid, t, v)
    after = np.clip(np.searchsorted(t, grid, side="left"), 0, t.size - 1)
    before = np.clip(after - 1, 0, t.size - 1)
    exact = np.abs(t[after] - grid) < 1e-9
    gap = ~exact & ((t[after] - t[before]) > max_gap_s)
    out[(grid < t[0] - 1e-9) | gap] = np.nan
    return out


def correlation_by_lag(a: FloatArray, b: FloatArray, lags: NDArray[np.int64], min_n: int) -> FloatArray:
    """Pearson correlation of a[i] with b[i + k] over the samples both have, per lag k (NaN where
    fewer than ``min_n`` pairs)."""
    out = np.full(lags.size, np.nan)
    for j, k in enumerate(lags):
        i0, i1 = max(0, -k), min(a.size, b.size - k)
        if i1 - i0 < min_n:
            continue
        x, y = a[i0:i1], b[i0 + k : i1 + k]
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < min_n:
            continue
        x, y = x[ok] - x[ok].mean(), y[ok] - y[ok].mean()
        denom = np.sqrt(np.dot(x, x) * np.dot(y, y))
        out[j] = np.dot(x, y) / denom if denom > 0 else np.nan
    return out


def best_offset(
    video_roll: ArrayLike,
    gps_lean: ArrayLike,
    step_s: float = STEP_S,
    min_overlap_s: float = 30.0,
    around_s: float | None = None,
    within_s: float = 120.0,
) -> OffsetEstimate:
    """The offset (GPS time = video time + offset, s) at which the video's roll and the GPS's lean,
    both on grids every ``step_s`` from their own clock's 0, correlate best, over at least
    ``min_overlap_s`` of overlap; searched within ``within_s`` of ``around_s`` where one is given
    (the creation times' offset), else over every offset. Coarse (every 0.5 s) then fine, the peak
    placed by a parabola through its neighbours.

    A lean of curves a few seconds long over 300 s of GPS, the video's noisy roll starting 12.3 s
    after the first fix:

    >>> rng = np.random.default_rng(0)
    >>> lean = np.convolve(rng.normal(0, 1.0, 3000), np.hanning(40), "same") / 20
    >>> roll = lean[123:1923] + rng.normal(0, 0.05, 1800)
    >>> est = best_offset(roll, lean)
    >>> round(float(est.offset_s), 1), est.trusted
    (12.3, True)
    """
    a = np.asarray(video_roll, dtype=np.float64)
    b = np.asarray(gps_lean, dtype=np.float64)
    min_n = max(int(min_overlap_s / step_s), 10)
    lo, hi = -(a.size - min_n), b.size - min_n
    if around_s is not None:
        lo = max(lo, int(np.floor((around_s - within_s) / step_s)))
        hi = min(hi, int(np.ceil((around_s + within_s) / step_s)))
    if hi < lo:
        raise InputError(
            f"the video and the GPS cannot overlap by {min_overlap_s:.0f} s to compare their clocks"
        )
    coarse = max(round(0.5 / step_s), 1)
    lags = np.arange(lo, hi + 1, coarse, dtype=np.int64)
    c = correlation_by_lag(a, b, lags, min_n)
    if not np.isfinite(c).any():
        raise InputError(
            f"the video's roll and the GPS's lean share no {min_overlap_s:.0f} s at any offset "
            "(GPS gaps of more than 3 s, or the bike nearly stopped, where the video runs)"
        )
    k0 = int(lags[np.nanargmax(c)])
    fine = np.arange(max(lo, k0 - 2 * coarse), min(hi, k0 + 2 * coarse) + 1, dtype=np.int64)
    cf = correlation_by_lag(a, b, fine, min_n)
    j = int(np.nanargmax(cf))
    k, peak = float(fine[j]), float(cf[j])
    if 0 < j < fine.size - 1 and np.isfinite(cf[j - 1]) and np.isfinite(cf[j + 1]):
        curve = cf[j - 1] - 2 * cf[j] + cf[j + 1]
        if curve < 0:
            k += 0.5 * (cf[j - 1] - cf[j + 1]) / curve
    far = np.abs(lags - k) * step_s > PEAK_APART_S
    runner_up = float(np.nanmax(c[far])) if np.isfinite(c[far]).any() else -1.0
    ki = round(k)
    i0, i1 = max(0, -ki), min(a.size, b.size - ki)
    both = np.isfinite(a[i0:i1]) & np.isfinite(b[i0 + ki : i1 + ki])
    spread = float(np.std(b[i0 + ki : i1 + ki][both])) if both.any() else 0.0
    return OffsetEstimate(float(k * step_s), peak, runner_up, float(both.sum()) * step_s, spread)


def trace_lean_rad(trace: GpsTrace, step_s: float = STEP_S) -> FloatArray:
    """:func:`track_lean_rad` of a GPS trace, on a grid every ``step_s`` from its first fix."""
    from curveguard.road.network import local_projection

    proj = local_projection(float(np.nanmedian(trace.lon)), float(np.nanmedian(trace.lat)))
    x, y = proj.transform(trace.lon, trace.lat)
    grid, lean = track_lean_rad(trace.time_s, x, y, step_s)
    return on_grid(grid, lean, step_s, max_gap_s=2 * step_s)


def video_roll_rad(
    video: str | Path,
    perception: FramePerception,
    rate_hz: float = 2.0,
    step_s: float = STEP_S,
    max_s: float = MAX_VIDEO_S,
) -> FloatArray:
    """RNet's roll of the video's frames at ``rate_hz`` over its first ``max_s`` seconds, on a grid
    every ``step_s`` from the first frame (an undecodable tail ends it where it breaks)."""
    from curveguard.sources.video import iter_frames

    times, rolls, batch = [], [], []
    try:
        for t, frame in iter_frames(video, rate_hz):
            if t > max_s:
                break
            times.append(t)
            batch.append(frame)
            if len(batch) == 32:
                rolls.append(perception.predict_roll(batch))
                batch = []
    except VideoError:
        if not times:
            raise
    if batch:
        rolls.append(perception.predict_roll(batch))
    roll = np.concatenate(rolls) if rolls else np.zeros(0)
    return on_grid(times[: roll.size], roll, step_s, max_gap_s=2.0 / rate_hz)


def offset_from_roll(
    video: str | Path, perception: FramePerception, trace: GpsTrace, around_s: float | None = None
) -> OffsetEstimate:
    """The video–GPS offset (GPS time = video time + offset, s) at which RNet's roll of the video
    follows the GPS track's lean best (:func:`best_offset`; within 2 minutes of ``around_s`` where
    given). Raises :class:`~curveguard.errors.InputError` where the two cannot overlap enough."""
    return best_offset(video_roll_rad(video, perception), trace_lean_rad(trace), around_s=around_s)
