"""Causal state estimation along a known route: where on the route the bike is, how fast, and its
attitude from the camera (DESIGN §2).

Position: each fix is projected onto the route near the predicted arc length: within a window, the
point that best explains both the fix (its distance, at the GPS error) and the prediction (its arc
length, at the prediction's error), so that a route passing close to itself — the legs of a stack of
hairpins — is not confused. A Kalman filter on (s, u, a), its acceleration Singer's (decaying
towards zero with a correlation time, driven by white jerk), fuses the projected arc lengths (gated
against the prediction, their error widened where the route bends within the GPS error's reach)
and, where the receiver gives it, its speed (Bar-Shalom et al., *Estimation with Applications to
Tracking and Navigation*, 2001, §6.3; Singer 1970, see :func:`transition`). Between fixes it
predicts, so every video frame gets s, u and a.
Where the ride has an accelerometer (``imu.csv``, DESIGN §5), its forward axis, less the road's
grade, measures the acceleration directly (:meth:`AlongTrackFilter.update_accel`): the filter then
carries a fourth state, the sensor's bias (its mounting pitch, a random walk), which the fixes make
observable, and its acceleration no longer jumps at each fix.
Attitude: LNet's offset and RNet's roll through first-order low-pass filters; roll rate and the
drift of the tyre contact point (n, the local heading: ṅ = u·sin α) from their filtered differences.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import InputError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class EstimatorOptions:
    gps_sigma_m: float = 4.0
    """Error of one fix along the road after projection, m."""
    speed_sigma_mps: float = 0.5
    """Error of the receiver's speed over ground, m/s."""
    jerk_psd: float = 10.0
    """Spectral density of the white jerk driving the filter, (m/s³)²/Hz. With ``accel_tau_s``
    chosen by ``benchmarks/bench_estimate.py`` (least speed error at the frames on simulated rides
    at 1 Hz; the earlier 0.3 with constant acceleration left a third more)."""
    accel_tau_s: float = 1.5
    """Correlation time of the acceleration, s (> 0; ∞: constant acceleration between fixes).
    Finite, the filter is Singer's: the acceleration decays towards zero between fixes, so that a
    prediction a second ahead does not carry a braking that has ended."""
    bend_inflation: float = 3.0
    """Where the route bends within reach of the GPS error, a fix says less about the arc length
    (near the centre of a hairpin, every point of the bend is about as near): the arc length's
    error is the GPS error times 1 + bend_inflation·σ_gps·|κ| (dimensionless, ≥ 0)."""
    gate_sigmas: float = 4.0
    """A projected arc length further than this many standard deviations from the prediction is
    not used (an outlier, or a fix projected onto the wrong part of a bend)."""
    search_back_m: float = 60.0
    search_ahead_m: float = 200.0
    max_offroute_m: float = 40.0
    """A fix farther than this from the route is ignored."""
    max_fix_age_s: float = 4.0
    """Without a fix for this long the position is no longer valid."""
    min_fixes: int = 3
    """Fixes the filter needs before its state is valid: an acceleration needs three positions (a
    ride's first seconds would otherwise start every plan from an acceleration of zero)."""
    roll_tau_s: float = 0.15
    offset_tau_s: float = 0.3
    imu_noise_mps2: float = 3.0
    """Error of one accelerometer sample's forward axis as the filter counts it, m/s² (a mean of n
    samples counts σ/√n): the vibration's, and what the measurement model leaves out — the map's
    grade error, the mounting bias's growth with the lean (1/cos φ), the suspension's pitch. 3
    was chosen by ``benchmarks/bench_estimate.py`` on the simulated sensor (1 m/s² of vibration):
    counting its noise alone (1) leaves 13–19 % more speed error."""
    imu_bias_sigma_mps2: float = 0.5
    """Prior error of the accelerometer's bias (its mounting pitch: 1.5° is 0.26 m/s²), m/s²."""
    imu_bias_psd: float = 1e-3
    """Spectral density of the bias's random walk, (m/s²)²/s: its error grows by 0.3 m/s² in
    100 s without fixes."""

    def __post_init__(self) -> None:
        for name in (
            "gps_sigma_m",
            "speed_sigma_mps",
            "jerk_psd",
            "max_fix_age_s",
            "gate_sigmas",
            "accel_tau_s",
            "imu_noise_mps2",
            "imu_bias_sigma_mps2",
            "imu_bias_psd",
        ):
            if not getattr(self, name) > 0:
                raise InputError(f"EstimatorOptions.{name} must be positive")
        if not (isinstance(self.min_fixes, int) and self.min_fixes >= 1):
            raise InputError("EstimatorOptions.min_fixes must be an integer >= 1")
        if not self.bend_inflation >= 0:
            raise InputError("EstimatorOptions.bend_inflation must be >= 0")


class RouteProjector:
    """Arc length along a route polyline (plane metres, 1 m apart or so) of points near it."""

    def __init__(self, s_m: FloatArray, x_m: FloatArray, y_m: FloatArray) -> None:
        self.s, self.x, self.y = s_m, x_m, y_m
        seg = np.hypot(np.diff(x_m), np.diff(y_m))
        self._dx, self._dy = np.diff(x_m), np.diff(y_m)
        self._len2 = np.maximum(seg * seg, 1e-12)

    def project(
        self,
        x: float,
        y: float,
        lo_m: float = -np.inf,
        hi_m: float = np.inf,
        prior: tuple[float, float, float] | None = None,
    ) -> tuple[float, float]:
        """(s, distance) of the nearest point of the route between arc lengths lo_m and hi_m; with
        ``prior = (s_predicted, sigma_s, sigma_gps)`` (m), of the legs of the route passing near the
        fix (each leg's nearest point), the one that minimises (d/σ_gps)² + ((s − s_predicted)/σ_s)²."""
        i0 = max(int(np.searchsorted(self.s, lo_m)) - 1, 0)
        i1 = min(int(np.searchsorted(self.s, hi_m)) + 1, self.s.size - 1)
        if i1 <= i0:
            i0, i1 = max(i1 - 1, 0), max(i1, 1)
        px, py = self.x[i0:i1], self.y[i0:i1]
        dx, dy = self._dx[i0:i1], self._dy[i0:i1]
        t = np.clip(((x - px) * dx + (y - py) * dy) / self._len2[i0:i1], 0.0, 1.0)
        qx, qy = px + t * dx, py + t * dy
        d = np.hypot(x - qx, y - qy)
        s_at = self.s[i0:i1] + t * (self.s[i0 + 1 : i1 + 1] - self.s[i0:i1])
        if prior is None:
            k = int(np.argmin(d))
        else:
            # candidates: the nearest point of each leg (local minima of the distance along the
            # route); the prior only chooses between legs, it never moves the point along one
            pad = np.r_[np.inf, d, np.inf]
            legs = np.nonzero((d <= pad[:-2]) & (d <= pad[2:]))[0]
            s_pred, sigma_s, sigma_gps = prior
            cost = (d[legs] / sigma_gps) ** 2 + ((s_at[legs] - s_pred) / sigma_s) ** 2
            k = int(legs[np.argmin(cost)])
        return float(s_at[k]), float(d[k])


def transition(dt_s: float, jerk_psd: float, accel_tau_s: float = math.inf) -> tuple[FloatArray, FloatArray]:
    """State transition F and process noise Q over ``dt_s`` of the (s, u, a) model ṡ = u, u̇ = a,
    ȧ = −a/τ + w with white w of spectral density ``jerk_psd``. For τ = ∞ the closed form of the
    white-jerk model (Bar-Shalom et al. 2001, §6.3.3); otherwise Singer's model (Singer, IEEE Trans.
    AES-6, 1970), discretised exactly by Van Loan's matrix exponential (IEEE Trans. AC-23, 1978).

    >>> F, Q = transition(1.0, 0.3, 1e9)
    >>> G, R = transition(1.0, 0.3)
    >>> bool(np.allclose(F, G, atol=1e-6) and np.allclose(Q, R, atol=1e-6))
    True
    """
    dt = dt_s
    if math.isinf(accel_tau_s):
        F = np.array([[1, dt, dt * dt / 2], [0, 1, dt], [0, 0, 1]])
        Q = jerk_psd * np.array(
            [
                [dt**5 / 20, dt**4 / 8, dt**3 / 6],
                [dt**4 / 8, dt**3 / 3, dt**2 / 2],
                [dt**3 / 6, dt**2 / 2, dt],
            ]
        )
        return F, Q
    return _singer(float(dt), float(jerk_psd), float(accel_tau_s))


@functools.lru_cache(maxsize=512)
def _singer(dt: float, jerk_psd: float, accel_tau_s: float) -> tuple[FloatArray, FloatArray]:
    """Van Loan's discretisation of Singer's model, remembered: most steps repeat one interval (the
    frames' 0.1 s), and the matrix exponential is most of a filter step's cost. Read-only arrays."""
    from scipy.linalg import expm

    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0 / accel_tau_s]])
    M = np.zeros((6, 6))
    M[:3, :3], M[3:, 3:], M[2, 5] = -A, A.T, jerk_psd
    E = expm(M * dt)
    F = E[3:, 3:].T
    Q = F @ E[:3, 3:]
    F.setflags(write=False)
    Q.setflags(write=False)
    return F, Q


class AlongTrackFilter:
    """Kalman filter of (s, u, a, b) along the route, fed by fixes (and an accelerometer where there
    is one), queried at any later time. b, the accelerometer's bias, is a random walk that only
    the accelerometer sees; without one it stays apart from (s, u, a), which are then the filter of
    fixes alone."""

    def __init__(self, opts: EstimatorOptions) -> None:
        self.opts = opts
        self.x: FloatArray | None = None
        self.P = np.diag([opts.gps_sigma_m**2, 25.0, 4.0, opts.imu_bias_sigma_mps2**2])
        self.t = -np.inf
        self.last_fix_t = -np.inf
        self.fix_interval_s = math.inf
        """Time between the last two fixes used, s."""
        self.n_fixes = 0
        self._bias = (0.0, opts.imu_bias_sigma_mps2**2)
        """The bias and its variance at the last update: a property of the mounting, it survives
        the restart after a long gap."""

    def _predicted(self, dt: float) -> tuple[FloatArray, FloatArray]:
        assert self.x is not None
        F3, Q3 = transition(dt, self.opts.jerk_psd, self.opts.accel_tau_s)
        F, Q = np.eye(4), np.zeros((4, 4))
        F[:3, :3], Q[:3, :3], Q[3, 3] = F3, Q3, self.opts.imu_bias_psd * dt
        return F @ self.x, F @ self.P @ F.T + Q

    def _fuse(
        self, x: FloatArray, P: FloatArray, rows: list[list[float]], z: list[float], r: list[float]
    ) -> None:
        H = np.array(rows)
        S = H @ P @ H.T + np.diag(r)
        K = P @ H.T @ np.linalg.inv(S)
        self.x = x + K @ (np.asarray(z) - H @ x)
        self.P = (np.eye(4) - K @ H) @ P

    def predict_s(self, t: float) -> tuple[float, float] | None:
        """The predicted arc length at time t and its standard deviation, m (None before a fix)."""
        if self.x is None:
            return None
        x, P = self._predicted(max(t - self.t, 0.0))
        return float(x[0]), float(math.sqrt(P[0, 0]))

    def update(
        self, t: float, s_m: float, speed_mps: float = math.nan, s_sigma_m: float | None = None
    ) -> None:
        """Fuse one fix: its arc length on the route (error ``s_sigma_m``, default the GPS error) and
        the receiver's speed where it gives one. An arc length more than ``gate_sigmas`` standard
        deviations from the prediction is left out (the speed still counts)."""
        sigma_s = self.opts.gps_sigma_m if s_sigma_m is None else s_sigma_m
        self.n_fixes += 1
        if self.x is not None and t - self.last_fix_t > self.opts.max_fix_age_s:
            self.x, self.n_fixes = None, 1  # too long without a usable fix: start again from this one
        if self.x is None:
            u0 = speed_mps if math.isfinite(speed_mps) else 10.0
            b0, pb = self._bias
            self.x = np.array([s_m, u0, 0.0, b0])
            self.P = np.diag([self.opts.gps_sigma_m**2, 4.0 if math.isfinite(speed_mps) else 100.0, 4.0, pb])
            self.t = self.last_fix_t = t
            return
        x, P = self._predicted(max(t - self.t, 0.0))
        rows, z, r = [], [], []
        if abs(s_m - x[0]) <= self.opts.gate_sigmas * math.sqrt(P[0, 0] + sigma_s**2):
            rows, z, r = [[1.0, 0.0, 0.0, 0.0]], [s_m], [sigma_s**2]
        if math.isfinite(speed_mps):
            rows.append([0.0, 1.0, 0.0, 0.0])
            z.append(speed_mps)
            r.append(self.opts.speed_sigma_mps**2)
        if rows:
            self._fuse(x, P, rows, z, r)
            self.fix_interval_s = t - self.last_fix_t
            self.last_fix_t = t
        else:  # an outlier without a speed: not a fix
            self.x, self.P = x, P
        self.t = t
        self._bias = (float(self.x[3]), float(self.P[3, 3]))

    def update_accel(self, t: float, accel_mps2: float, sigma_mps2: float) -> None:
        """Fuse one accelerometer reading of the acceleration (the forward axis less g·grade, on the
        filter's line, m/s², error ``sigma_mps2``): it measures a + b. Ignored before the first fix
        or out of time order."""
        if self.x is None or not math.isfinite(accel_mps2) or t < self.t:
            return
        x, P = self._predicted(t - self.t)
        self._fuse(x, P, [[0.0, 0.0, 1.0, 1.0]], [accel_mps2], [sigma_mps2**2])
        self.t = t
        self._bias = (float(self.x[3]), float(self.P[3, 3]))

    def state(self, t: float) -> tuple[float, float, float, bool]:
        """(s, u, a, valid) at time t (prediction from the last fix; invalid before ``min_fixes``
        fixes, after a long gap, or while the speed is not yet observed)."""
        if self.x is None:
            return math.nan, math.nan, math.nan, False
        x, P = self._predicted(max(t - self.t, 0.0))
        # a speed less certain than 4 m/s (1σ) is not planned on (with a receiver's speed the
        # filter's own error between 1 Hz fixes stays near 1–2 m/s)
        valid = (
            (t - self.last_fix_t) <= self.opts.max_fix_age_s
            and P[1, 1] < 16.0
            and self.n_fixes >= self.opts.min_fixes
        )
        return float(x[0]), max(float(x[1]), 0.0), float(x[2]), bool(valid)

    @property
    def bias_mps2(self) -> float:
        """The accelerometer's estimated bias, m/s² (NaN before the first fix)."""
        return float(self.x[3]) if self.x is not None else math.nan
