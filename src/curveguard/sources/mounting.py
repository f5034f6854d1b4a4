"""The forward axis of an accelerometer whose axes are not the bike's: a GoPro's ``ACCL``, written
in the camera's own axes, in an order that differs between models, on a mount at any angle.

The axis is found from the ride itself. Over windows of ``window_s`` the mean specific force f
(sensor axes) and the change of the GPS speed u̇ are taken. Along the bike's forward axis d the
specific force is u̇ + g·grade (DESIGN §3); across it, on a balanced bike, little that goes with u̇.
So the regression of f on u̇, β = cov(f, u̇) / var(u̇), points along d; the road's grade adds to
its length, not its direction. The part of β along the mean specific force (gravity, the sensor's
up) is removed first: braking before curves and leaning in them make the load along up change
with u̇ too. Then d = β/|β|, and the fit is judged by the correlation of f·d with u̇ and by the
gain |β| (1 for a sensor in m/s², lowered by noise in u̇ and raised by the suspension's dive). The
axis found is the bike's forward axis as the ride holds it on average, at right angles to the mean
specific force: a sensor pitched on its mount by δ reads no g·sin δ through it.

The camera's gyroscope (``GYRO``, in the same axes) then gives the roll rate, its rate about that
axis (:func:`camera_roll_rate`), once the sign of the axes is checked against the GPS track.

Not a library routine: the few lines of least squares are numpy's; what is particular is which
parts of the signal carry the axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.errors import ImuError
from curveguard.sources.gps import GpsTrace
from curveguard.sources.imu import ImuTrack

FloatArray = NDArray[np.float64]

MIN_WINDOWS = 30
"""Windows with both sensors needed, at least (30 s of riding at the default window)."""
MIN_ACCEL_SD_MPS2 = 0.2
"""The GPS speed must change: the standard deviation of u̇ over the windows at least this, m/s²."""
MIN_CORRELATION = 0.6
"""Correlation of the calibrated forward specific force with u̇ at least this."""
GAIN_RANGE = (0.5, 2.0)
"""Accepted |β|: a sensor in m/s² on a bike gives about 1."""


@dataclass(frozen=True)
class Mounting:
    """An accelerometer's axes found against the GPS speed."""

    forward: FloatArray
    """Unit vector of the bike's forward axis, in the sensor's axes."""
    up: FloatArray
    """Unit vector of the mean specific force (up, as gravity holds the sensor), sensor axes."""
    gain: float
    """|β|: specific force along ``forward`` per m/s² of u̇."""
    correlation: float
    """Correlation of the forward specific force with u̇ over the windows."""
    windows: int

    def forward_mps2(self, accel: ArrayLike) -> FloatArray:
        """The specific force along the bike's forward axis, m/s², of (n, 3) samples in sensor axes."""
        return np.asarray(np.asarray(accel, dtype=np.float64) @ self.forward, dtype=np.float64)


def calibrate_forward(
    accel_time_s: ArrayLike,
    accel: ArrayLike,
    speed_time_s: ArrayLike,
    speed_mps: ArrayLike,
    window_s: float = 1.0,
) -> Mounting:
    """Find the bike's forward axis in the sensor's axes (module docstring) from (n, 3) specific
    force samples ``accel`` (m/s²) and the GPS speed (m/s) at ``speed_time_s``, both on one clock
    (s). u̇ of window k is the difference of the mean speeds of windows k + 1 and k − 1 over
    2·``window_s``. Raises :class:`ImuError` where the ride cannot tell the axis (too short, the
    speed barely changing, a poor fit), saying which.

    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(0.0, 120.0, 0.01)
    >>> u = 20.0 + 5.0 * np.sin(t / 8.0)  # speeding up and slowing, ±0.6 m/s²
    >>> bike = np.c_[np.gradient(u, t), np.zeros_like(t), np.full_like(t, -9.81)]  # x fwd, z down
    >>> camera = bike[:, [1, 2, 0]] * [1.0, -1.0, 1.0] + rng.normal(0, 1.0, (t.size, 3))
    >>> m = calibrate_forward(t, camera, t[::10], u[::10])
    >>> bool(m.forward @ [0.0, 0.0, 1.0] > 0.999), round(m.gain, 1)  # the camera's third axis
    (True, 1.0)
    """
    ta = np.asarray(accel_time_s, dtype=np.float64)
    f = np.asarray(accel, dtype=np.float64)
    ts = np.asarray(speed_time_s, dtype=np.float64)
    u = np.asarray(speed_mps, dtype=np.float64)
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] != ta.size:
        raise ImuError("the accelerometer needs three axes and one time per sample")
    if window_s <= 0:
        raise ImuError(f"the calibration window must be positive, got {window_s} s")
    ok = np.isfinite(ts) & np.isfinite(u)
    ts, u = ts[ok], u[ok]
    good = np.isfinite(ta) & np.isfinite(f).all(axis=1)
    ta, f = ta[good], f[good]
    if ta.size < 2 or ts.size < 2:
        raise ImuError("too few accelerometer or GPS speed samples to find the forward axis")
    start, stop = max(ta[0], ts[0]), min(ta[-1], ts[-1])
    edges = np.arange(start, stop + 1e-9, window_s)
    n = edges.size - 1
    if n < MIN_WINDOWS + 2:
        raise ImuError(
            f"the accelerometer and the GPS overlap for {max(stop - start, 0):.0f} s: "
            f"{(MIN_WINDOWS + 2) * window_s:.0f} s needed to find its forward axis"
        )
    mean_f, count_a = _binned(edges, ta, f)
    mean_u, count_s = _binned(edges, ts, u)
    udot = (mean_u[2:] - mean_u[:-2]) / (2 * window_s)
    use = (count_a[1:-1] > 0) & (count_s[2:] > 0) & (count_s[:-2] > 0)
    fw, ud = mean_f[1:-1][use], udot[use]
    if ud.size < MIN_WINDOWS:
        raise ImuError(
            f"only {ud.size} windows hold both sensors: {MIN_WINDOWS} needed to find the forward axis"
        )
    sd = float(np.std(ud))
    if sd < MIN_ACCEL_SD_MPS2:
        raise ImuError(
            f"the GPS speed barely changes (u̇ varies by {sd:.2f} m/s²): too little to find the "
            "accelerometer's forward axis"
        )
    up = fw.mean(axis=0)
    up = up / max(float(np.linalg.norm(up)), 1e-9)
    dev = ud - ud.mean()
    beta = (fw - fw.mean(axis=0)).T @ dev / float(dev @ dev)
    beta = beta - (beta @ up) * up
    gain = float(np.linalg.norm(beta))
    if gain < 1e-9:
        raise ImuError("the accelerometer does not follow the GPS speed at all: no forward axis")
    forward = beta / gain
    along = fw @ forward
    correlation = float(np.corrcoef(along, ud)[0, 1])
    if correlation < MIN_CORRELATION or not GAIN_RANGE[0] <= gain <= GAIN_RANGE[1]:
        raise ImuError(
            f"the accelerometer follows the GPS speed poorly (correlation {correlation:.2f}, gain "
            f"{gain:.2f}): its forward axis is not trusted"
        )
    return Mounting(forward, up, gain, correlation, int(ud.size))


def camera_accelerometer(trace: GpsTrace) -> tuple[ImuTrack, Mounting]:
    """The forward specific force of the accelerometer a GPS trace carries in the camera's axes (a
    GoPro's ``ACCL``, :attr:`GpsTrace.imu`), its axis calibrated against the trace's own speed; times
    on the trace's clock. Raises :class:`ImuError` where there is none or the axis cannot be found."""
    imu = trace.imu
    if imu is None or imu.accel.shape[0] < 2:
        raise ImuError(f"{trace.source}: no accelerometer in the telemetry")
    if not np.isfinite(trace.speed_mps).any():
        raise ImuError(f"{trace.source}: no GPS speed to find the accelerometer's forward axis against")
    mounting = calibrate_forward(imu.accel_time_s, imu.accel, trace.time_s, trace.speed_mps)
    t = np.asarray(imu.accel_time_s, dtype=np.float64)
    return ImuTrack(t, mounting.forward_mps2(imu.accel), trace.source), mounting


def _binned(edges: FloatArray, t: FloatArray, values: FloatArray) -> tuple[FloatArray, NDArray[np.int64]]:
    """Means of ``values`` (one row per time ``t``) over the windows between consecutive ``edges``
    (0 where a window holds none), and the count in each."""
    n = edges.size - 1
    k = np.searchsorted(edges, t, side="right") - 1
    inside = (k >= 0) & (k < n)
    counts = np.bincount(k[inside], minlength=n)
    v = np.asarray(values, dtype=np.float64)
    rows = v.reshape(v.shape[0], -1)[inside]
    sums = np.stack([np.bincount(k[inside], rows[:, j], minlength=n) for j in range(rows.shape[1])], axis=1)
    means = sums / np.maximum(counts, 1)[:, None]
    return (means[:, 0] if v.ndim == 1 else means), counts


MIN_YAW_CORRELATION = 0.5
"""|correlation| of the gyroscope's yaw with the GPS track's turning needed to tell its sign."""


def camera_roll_rate(
    trace: GpsTrace, mounting: Mounting, window_s: float = 1.0
) -> tuple[FloatArray, FloatArray]:
    """The roll rate from the gyroscope a GPS trace carries in the camera's axes (``GYRO``, in the
    accelerometer's axes): its rate about the found forward axis, rad/s, per sample (times on the
    trace's clock). A camera's axes may be a mirror image of a right-handed frame, which turns the
    sign of every rate, so the sign is checked against the GPS: the rate about the down axis (less
    the mean specific force) is the yaw rate as the leaning bike sees it, ψ̇·cos φ (SAE: > 0 turning
    right), and must follow the track's turning, −dθ/dt of its course θ (counter-clockwise from
    east). Raises :class:`ImuError` where there is no gyroscope or the ride does not turn enough to
    tell."""
    imu = trace.imu
    if imu is None or imu.gyro.shape[0] < 2:
        raise ImuError(f"{trace.source}: no gyroscope in the telemetry")
    tg, w = np.asarray(imu.gyro_time_s, dtype=np.float64), np.asarray(imu.gyro, dtype=np.float64)
    lat0 = float(np.nanmedian(trace.lat))
    metres_per_deg = 6_371_000.0 * np.pi / 180.0
    x = (trace.lon - float(np.nanmedian(trace.lon))) * metres_per_deg * np.cos(np.radians(lat0))
    y = (trace.lat - lat0) * metres_per_deg
    edges = np.arange(max(tg[0], trace.time_s[0]), min(tg[-1], trace.time_s[-1]) + 1e-9, window_s)
    n = edges.size - 1
    if n < MIN_WINDOWS:
        raise ImuError(
            f"the gyroscope and the GPS overlap for {max(n, 0) * window_s:.0f} s: too short to check it"
        )
    yaw, count_g = _binned(edges, tg, w @ -mounting.up)
    fixed = np.isfinite(x) & np.isfinite(y)
    xy, count_s = _binned(edges, trace.time_s[fixed], np.c_[x[fixed], y[fixed]])
    mx, my = xy[:, 0], xy[:, 1]
    course = np.unwrap(np.arctan2(my[2:] - my[:-2], mx[2:] - mx[:-2]))
    moved = np.hypot(my[2:] - my[:-2], mx[2:] - mx[:-2]) > 5.0  # a course needs motion
    turning = -np.gradient(course) / window_s
    use = moved & (count_g[1:-1] > 0) & (count_s[2:] > 0) & (count_s[:-2] > 0)
    if use.sum() < MIN_WINDOWS or np.std(turning[use]) < 1e-3:
        raise ImuError("the ride does not turn enough to check the gyroscope's sign")
    if np.std(yaw[1:-1][use]) < 1e-6:
        raise ImuError("the gyroscope reads no turning at all: not used")
    correlation = float(np.corrcoef(yaw[1:-1][use], turning[use])[0, 1])
    if not abs(correlation) >= MIN_YAW_CORRELATION:
        raise ImuError(
            f"the gyroscope's yaw follows the GPS track's turning poorly (correlation {correlation:.2f})"
        )
    return tg, float(np.sign(correlation)) * (w @ mounting.forward)
