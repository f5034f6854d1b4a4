"""A simulated rider: the line through the lane, the speed, the lean, and which curves were approached
too fast.

Speed: the rider wants the speed limit (times a personal factor) and, in a curve, the speed at which
the lateral acceleration is the rider's comfortable one; a forward pass with the rider's
acceleration and a backward pass with the comfortable braking make the profile reachable. Some
curves are approached too fast on purpose: the rider means to enter at 1.1–1.35 × the speed the
curve allows at the vehicle's lateral limit (√(a_y,max/κ_peak)) and then brakes hard inside it
(where the approach is too short to get above that speed by the entry, he rides the curve as any
other). On some of them (``late_brake_share``) the rider also brakes late: he keeps the speed of the
road before until braking hard brings him to that entry speed at the entry (the paper's rider
arriving too fast), so that his point of no return lies before the curve; on the others he slows
comfortably to it. The rider changes his acceleration over a few tenths of a second
(``accel_change_s``), not at once: a real rider's longitudinal jerk is finite.
The ground truth calls an approach *dangerous* where the curve, as ridden, needed more grip than the
vehicle has: a g-g usage (a_x/a_x,max)² + (u·ω/a_y,max)² above 1 somewhere in it
(:func:`grip_usage`, the planner's own limit, DESIGN §3); every other approach is *safe*.

Line: the lane centre plus a slow drift, moved towards the inside of each curve (cutting it), and
kept so that neither the tyre's contact point nor the rider's head (h_r·φ beside it) leaves the
lane — the roll-dependent lane limits of the planner (DESIGN §3).
Lean: the roll that the paper's model (DESIGN §3) gives for the speed and the yaw rate u·κ_path of the
line actually ridden (:func:`balanced_roll`): the roll equation is an inverted pendulum driven by the
yaw rate, and of its solutions only one stays upright — it leans into a curve a few tenths of a
second before the path turns (the rider's countersteer) and stands up before it straightens. A rider
at the steady-turn roll (:func:`steady_roll`) at every instant would snap from full lean to upright
at a hairpin's exit, which the model cannot do, and a planner started from such a state is asked for
the impossible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import gaussian_filter1d, maximum_filter1d, minimum_filter1d

from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2, Vehicle
from curveguard.pipeline.measure import gg_usage
from curveguard.road.curves import Curve, find_curves
from curveguard.road.profile import RoadProfile

FloatArray = NDArray[np.float64]

LANE_MARGIN_M = 0.15
"""How far inside the lane's roll-dependent limits the rider keeps his line, m."""


@dataclass(frozen=True)
class RiderStyle:
    """How a simulated rider rides."""

    lateral_mps2: float = 3.0
    """Comfortable lateral acceleration in curves, m/s² (1 … 6)."""
    brake_mps2: float = 2.0
    """Comfortable braking, m/s² (0.5 … 4)."""
    hard_brake_mps2: float = 6.0
    """Braking inside a curve entered too fast, m/s²."""
    accel_mps2: float = 1.5
    """Acceleration out of curves, m/s²."""
    limit_factor: float = 1.0
    """Speed on straights relative to the limit."""
    drift_m: float = 0.25
    """Amplitude of the slow drift inside the lane, m."""
    cut_m: float = 0.5
    """How far the rider moves towards the inside of a curve, m."""
    danger_share: float = 0.3
    """Share of the curves that slow a rider below the limit which are approached too fast (0 … 1)."""
    overspeed: tuple[float, float] = (1.1, 1.35)
    """Range of the intended entry speed of a too-fast approach, × the curve's allowed speed."""
    late_brake_share: float = 0.5
    """Share of the too-fast approaches braked late, at ``hard_brake_mps2`` from the speed of the
    road before down to the intended entry speed (0 … 1; the others slow comfortably to it)."""
    accel_change_s: float = 0.3
    """How gradually the rider changes his acceleration: the standard deviation, s, of a Gaussian
    smoothing his speed over time (0 … 2; 0: at once, as the rider of earlier versions). The
    smoothed acceleration stays within the unsmoothed one's bounds; its jerk peaks near
    Δa/(σ·√(2π)), 4.7 m/s³ for a switch from +1.5 to −2 m/s² at 0.3 s."""
    lean: str = "balanced"
    """``balanced``: the roll obeys the model's roll dynamics (:func:`balanced_roll`); ``steady``:
    the steady-turn roll at every instant (the kinematic rider of earlier versions, for
    comparison)."""

    def __post_init__(self) -> None:
        if self.lean not in ("balanced", "steady"):
            raise InputError(f"RiderStyle.lean is 'balanced' or 'steady', not {self.lean!r}")
        if not 0.0 <= self.late_brake_share <= 1.0:
            raise InputError(f"RiderStyle.late_brake_share is a share in [0, 1], not {self.late_brake_share}")
        if not 0.0 <= self.accel_change_s <= 2.0:
            raise InputError(f"RiderStyle.accel_change_s is in [0, 2] s, not {self.accel_change_s}")


RIDER_PROFILES: dict[str, RiderStyle] = {
    "calm": RiderStyle(lateral_mps2=2.5, brake_mps2=1.5, accel_mps2=1.0, limit_factor=0.95),
    "sporty": RiderStyle(
        lateral_mps2=4.5, brake_mps2=3.0, hard_brake_mps2=7.0, accel_mps2=2.5, limit_factor=1.1
    ),
    "novice": RiderStyle(
        lateral_mps2=2.0, brake_mps2=1.2, hard_brake_mps2=5.0, accel_mps2=1.0, limit_factor=0.9, drift_m=0.4
    ),
}
"""Rider profiles of the warning benchmark: the comfortable lateral acceleration, braking and
acceleration differ (a calm rider, a sporty one who corners and brakes harder and rides over the
limit, a novice who does everything gently and keeps his line less well)."""


@dataclass(frozen=True, eq=False)
class RiderMotion:
    """The ride on the reference line's grid s (m): per sample the time, lateral offset of the contact
    point, local heading, speed, roll and yaw rate."""

    s_m: FloatArray
    time_s: FloatArray
    n_m: FloatArray
    heading_rad: FloatArray
    speed_mps: FloatArray
    roll_rad: FloatArray
    yaw_rate_rps: FloatArray
    accel_mps2: FloatArray
    curves: tuple[Curve, ...]

    def at_time(self, t: FloatArray) -> dict[str, FloatArray]:
        """Every quantity interpolated at times ``t``."""
        names = ("s_m", "n_m", "heading_rad", "speed_mps", "roll_rad", "yaw_rate_rps", "accel_mps2")
        return {k: np.interp(t, self.time_s, getattr(self, k)) for k in names}


def grip_usage(motion: RiderMotion, vehicle: Vehicle) -> FloatArray:
    """The g-g usage of the ride as ridden, per sample: (u̇/a_x,max)² + (u·ω/a_y,max)², with u̇ the
    speed's rate of change (a_x − g·grade in the model) and u·ω the lateral acceleration. Above 1 the
    ride needs more grip than the vehicle has (DESIGN §3's ellipse).

    >>> import numpy as np
    >>> m = RiderMotion(*(np.array([0.0]),) * 3, np.array([0.0]), np.array([20.0]), np.array([0.0]),
    ...                 np.array([0.35]), np.array([2.0]), ())
    >>> round(float(grip_usage(m, Vehicle(ax_max=4.0, ay_max=7.0))[0]), 3)
    1.25
    """
    lateral = motion.speed_mps * motion.yaw_rate_rps
    return np.asarray(gg_usage(motion.accel_mps2, lateral, vehicle.ax_max, vehicle.ay_max), np.float64)


def no_return_s(
    motion: RiderMotion,
    road: RoadProfile,
    curve: Curve,
    brake_mps2: float,
    ay_max_mps2: float,
    window_s: float = 15.0,
) -> float:
    """How long before the curve's entry the ride passed its point of no return for braking at
    ``brake_mps2``: the first moment t (from ``window_s`` before the entry to the exit) from which
    braking at that rate could no longer keep the speed at or below the grip speed
    v(s) = √(a_y,max/|κ(s)|) everywhere ahead in the curve, √(u(t)² − 2·b·(s − s(t))) > v(s) for
    some station s. Returns entry − t, s (negative: only inside the curve); NaN where there is no
    such moment (braking at that rate at any time up to the exit would have kept within grip: the
    danger, if any, lay in how the curve was ridden, not in the speed it was approached at). A
    warning a lead time ahead of the entry can only have been needed where this is at least that
    lead (sooner, braking at that rate could still mend the approach).
    """
    s, t, u = motion.s_m, motion.time_s, motion.speed_mps
    entry = float(np.interp(curve.start_m, s, t))
    in_curve = (road.s_m >= curve.start_m) & (road.s_m <= curve.end_m)
    ss = road.s_m[in_curve]
    grip = np.sqrt(ay_max_mps2 / np.maximum(np.abs(road.curvature[in_curve]), 1e-9))
    for i in np.nonzero((t >= entry - window_s) & (s <= curve.end_m))[0]:
        ahead = ss >= s[i]
        reach = np.sqrt(np.maximum(u[i] ** 2 - 2.0 * brake_mps2 * (ss[ahead] - s[i]), 0.0))
        if (reach > grip[ahead]).any():
            return float(entry - t[i])
    return math.nan


def steady_roll(speed_mps: FloatArray, yaw_rate_rps: FloatArray, vehicle: Vehicle) -> FloatArray:
    """Roll φ (rad) at which the model's roll acceleration vanishes with w_φ = 0 (a steady turn)."""
    u, w = np.asarray(speed_mps, dtype=np.float64), np.asarray(yaw_rate_rps, dtype=np.float64)
    h, r, R = vehicle.cog_height, vehicle.tyre_radius, vehicle.wheel_radius
    iw_m = vehicle.wheel_inertia / vehicle.mass
    g = GRAVITY_MPS2
    phi = np.arctan(u * w / g)
    for _ in range(30):
        s, c = np.sin(phi), np.cos(phi)
        f = (
            h * (g * s - w * u * c + w * w * h * s * c)
            + iw_m * w * c * (w * s - u / R)
            + r * (h * w * w * s - w * u)
        )
        df = (
            h * (g * c + w * u * s + w * w * h * (c * c - s * s))
            + iw_m * w * (w * (c * c - s * s) + s * u / R)
            + r * h * w * w * c
        )
        step = f / df
        phi = phi - step
        if np.abs(step).max() < 1e-12:
            break
    return phi


def balanced_roll(
    time_s: FloatArray, speed_mps: FloatArray, yaw_rate_rps: FloatArray, vehicle: Vehicle, dt_s: float = 0.02
) -> FloatArray:
    """Roll φ (rad) at the times ``time_s`` that obeys the model's roll equation φ̈ = ẇ_φ(φ, u, w_ψ, φ̇)
    (DESIGN §3) along the given speed u (m/s) and yaw rate w_ψ (rad/s), and stays bounded.

    The roll equation is unstable (linearised, φ̈ = ω²(φ − φ_ss) with ω² = g h / (ρ_x² + h² + r h),
    about (0.3 s)⁻² for the default vehicle), so a forward integration falls over; the bounded solution
    is the two-point boundary-value problem with both ends at the steady-turn roll. Linearised, it is
    φ_ss smoothed by the two-sided kernel (ω/2)·e^(−ω|t|): half the lean is already there when the
    yaw rate steps up. Solved by central differences on a uniform grid of ``dt_s`` and Newton's method
    on the tridiagonal Jacobian (derivatives of ẇ_φ by central differences).

    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 11)
    >>> u, w = np.full(11, 15.0), np.full(11, 0.3)
    >>> bool(np.allclose(balanced_roll(t, u, w, Vehicle()), steady_roll(u, w, Vehicle())))
    True
    """
    from scipy.linalg import solve_banded

    from curveguard.planning.model import roll_acceleration, vehicle_vector

    t = np.asarray(time_s, dtype=np.float64)
    if t.size < 3 or t[-1] - t[0] < 4 * dt_s:
        return steady_roll(speed_mps, yaw_rate_rps, vehicle)
    grid = np.linspace(t[0], t[-1], max(math.ceil((t[-1] - t[0]) / dt_s) + 1, 5))
    h = float(grid[1] - grid[0])
    u, w = np.interp(grid, t, speed_mps), np.interp(grid, t, yaw_rate_rps)
    veh = vehicle_vector(vehicle)

    def accel(phi: FloatArray, w_phi: FloatArray) -> FloatArray:
        x = (None, None, phi, u[1:-1], w[1:-1], w_phi)
        return np.asarray(roll_acceleration(x, veh), dtype=np.float64).ravel()

    phi = steady_roll(u, w, vehicle)
    eps = 1e-6
    for _ in range(30):
        inner, rate = phi[1:-1], (phi[2:] - phi[:-2]) / (2 * h)
        resid = (phi[2:] - 2 * inner + phi[:-2]) / h**2 - accel(inner, rate)
        d_phi = (accel(inner + eps, rate) - accel(inner - eps, rate)) / (2 * eps)
        d_rate = (accel(inner, rate + eps) - accel(inner, rate - eps)) / (2 * eps)
        bands = np.zeros((3, inner.size))
        bands[0, 1:] = (1 / h**2 - d_rate / (2 * h))[:-1]  # ∂R_i/∂φ_(i+1)
        bands[1] = -2 / h**2 - d_phi
        bands[2, :-1] = (1 / h**2 + d_rate / (2 * h))[1:]  # ∂R_i/∂φ_(i−1)
        step = solve_banded((1, 1), bands, -resid)
        phi[1:-1] += step
        if np.abs(step).max() < 1e-10:
            break
    return np.interp(t, grid, phi)


def _speed_profile(
    road: RoadProfile, style: RiderStyle, curves: list[Curve], rng: np.random.Generator
) -> tuple[FloatArray, list[bool]]:
    """The speed profile, m/s, and per curve whether it was approached too fast. A too-fast intent
    whose approach is too short to reach the curve's allowed speed by the entry is dropped and the
    curve ridden as the others: braking hard inside a curve entered within grip would make a
    danger that no state before the entry shows (a rider in a hurry who cannot get up to speed)."""
    s = road.s_m
    ds = np.diff(s)
    # The tightest curvature near each station (a short corner must slow the rider too).
    kappa = np.maximum(maximum_filter1d(np.abs(road.curvature), 7), 1e-6)
    curve_cap = np.sqrt(style.lateral_mps2 / kappa)
    # Each too-fast approach's intended entry speed and whether it is braked late, drawn once.
    intents = {
        i: (float(rng.uniform(*style.overspeed)) * c.allowed_mps, bool(rng.random() < style.late_brake_share))
        for i, c in enumerate(curves)
        if c.too_fast
    }

    def ride(active: set[int]) -> FloatArray:
        limit_cap = style.limit_factor * road.speed_limit_mps.copy()
        brake = np.full(s.size, style.brake_mps2)
        overrides: list[tuple[NDArray[np.bool_], float]] = []
        for i in sorted(active):
            c, (entry, late) = curves[i], intents[i]
            mid = 0.5 * (c.start_m + c.end_m)
            # Means to enter fast (speeding on the approach where need be) and holds it to the middle ...
            approach = (s >= c.start_m - 250.0) & (s < c.start_m)
            limit_cap[approach] = np.maximum(limit_cap[approach], entry)
            if late:  # ... having kept the speed of the road before until he had to brake hard ...
                brake[approach] = style.hard_brake_mps2
            overrides.append(((s >= c.start_m) & (s < mid), entry))
            # ... then brakes hard, inside the curve, to what it allows.
            overrides.append(((s >= mid) & (s <= c.end_m), 0.95 * c.allowed_mps))
            brake[(s >= c.start_m) & (s <= c.end_m)] = style.hard_brake_mps2
        cap = np.minimum(limit_cap, curve_cap)
        for where, value in overrides:
            cap[where] = value
        u = cap.copy()
        for k in range(1, s.size):  # accelerate
            u[k] = min(u[k], math.sqrt(u[k - 1] ** 2 + 2 * style.accel_mps2 * ds[k - 1]))
        for k in range(s.size - 2, -1, -1):  # brake
            u[k] = min(u[k], math.sqrt(u[k + 1] ** 2 + 2 * brake[k] * ds[k]))
        return np.maximum(u, 3.0)

    active = set(intents)
    u = ride(active)
    for _ in range(3):
        reached = {i for i in active if np.interp(curves[i].start_m, s, u) > curves[i].allowed_mps}
        if reached == active:
            break
        active = reached
        u = ride(active)
    return smooth_in_time(s, u, style.accel_change_s), [i in active for i in range(len(curves))]


def smooth_in_time(s_m: FloatArray, speed_mps: FloatArray, sigma_s: float, dt_s: float = 0.02) -> FloatArray:
    """The speed profile ``speed_mps`` (m/s, at stations ``s_m``) smoothed over time by a Gaussian
    of standard deviation ``sigma_s`` (s): resampled on a uniform time grid of ``dt_s`` (the times
    of the unsmoothed profile), filtered (ends held), and read back at the stations. A kernel of
    positive weights keeps the acceleration on the grid within the unsmoothed one's bounds; read
    back on the unsmoothed times, it comes out scaled by the ratio of the two speeds (a few per cent
    at a curve's slowest point, where smoothing lifts the speed).

    >>> import numpy as np
    >>> s = np.linspace(0.0, 400.0, 801)
    >>> u = np.minimum(np.sqrt(100.0 + 2.0 * 1.5 * s), np.sqrt(100.0 + 2.0 * 2.0 * (400.0 - s)))
    >>> v = smooth_in_time(s, u, 0.3)
    >>> accel = v[1:-1] * np.gradient(v, s)[1:-1]  # u·du/ds = du/dt
    >>> bool(v.max() < u.max()), round(float(accel.max()), 2), round(float(accel.min()), 2)
    (True, 1.5, -2.0)
    >>> bool(np.allclose(v[200:300], u[200:300]))  # away from the switch (and the ends): unchanged
    True
    """
    u = np.asarray(speed_mps, dtype=np.float64)
    if sigma_s <= 0 or u.size < 3:
        return u.copy()
    ds = np.diff(s_m)
    t = np.concatenate([[0.0], np.cumsum(ds / (0.5 * (u[1:] + u[:-1])))])
    grid = np.arange(0.0, t[-1] + dt_s, dt_s)
    smooth = gaussian_filter1d(np.interp(grid, t, u), sigma_s / dt_s, mode="nearest")
    return np.interp(t, grid, smooth)


def _ride_line(
    road: RoadProfile, n: FloatArray, u: FloatArray, vehicle: Vehicle, style: RiderStyle
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Heading, yaw rate, time and roll of the line ``n`` ridden at speeds ``u``."""
    s = road.s_m
    ds = float(s[1] - s[0])
    dn = np.gradient(n, ds)
    alpha = np.arctan(dn / np.maximum(1 - n * road.curvature, 0.2))
    # Path curvature of the ridden line: road curvature (relative to the offset line) plus the line's
    # own bending, κ_p ≈ κ/(1 − nκ) + n''.
    kappa_path = road.curvature / np.maximum(1 - n * road.curvature, 0.2) + np.gradient(dn, ds)
    kappa_path = gaussian_filter1d(kappa_path, 2.0)
    yaw_rate = u * kappa_path
    step = np.hypot((1 - n[:-1] * road.curvature[:-1]) * ds, np.diff(n))
    time = np.concatenate([[0.0], np.cumsum(step / (0.5 * (u[1:] + u[:-1])))])
    if style.lean == "balanced":
        roll = balanced_roll(time, u, yaw_rate, vehicle)
    else:
        roll = steady_roll(u, yaw_rate, vehicle)
    return alpha, yaw_rate, time, roll


def ride_motion(
    road: RoadProfile, vehicle: Vehicle, style: RiderStyle, rng: np.random.Generator
) -> RiderMotion:
    """Ride the whole road: speed, line and lean (see the module docstring)."""
    s = road.s_m
    plain = find_curves(road, vehicle)
    # Only a curve that makes a rider slow down below the limit can be taken too fast.
    limit = np.array([np.interp(c.start_m, s, road.speed_limit_mps) for c in plain])
    allowed = np.array([c.allowed_mps for c in plain])
    too_fast = (rng.random(len(plain)) < style.danger_share) & (allowed < 1.2 * limit * style.limit_factor)
    curves = find_curves(road, vehicle, too_fast)
    u, reached = _speed_profile(road, style, curves, rng)
    curves = [replace(c, too_fast=flag) for c, flag in zip(curves, reached, strict=True)]
    b = road.width_m
    bump = np.zeros_like(s)
    for c in curves:
        weight = np.clip(np.minimum(s - c.start_m + 20, c.end_m + 20 - s) / 20.0, 0, 1)
        bump += np.sign(c.peak_curvature) * weight
    drift = np.zeros_like(s)
    for _ in range(3):
        wavelength = rng.uniform(80.0, 400.0)
        drift += np.sin(2 * np.pi * s / wavelength + rng.uniform(0, 2 * np.pi))
    n = b / 2 + style.drift_m * drift / 1.7 + style.cut_m * gaussian_filter1d(bump, 10.0)
    n = np.clip(n, 0.45, b - 0.45)
    ds = float(s[1] - s[0])
    alpha, yaw_rate, time, roll = _ride_line(road, n, u, vehicle, style)
    # A rider keeps his head inside the lane too: where the lean carries it over an edge
    # (DESIGN §3's roll-dependent limits), the line moves in, by a margin, and is ridden again.
    for _ in range(3):
        head = roll * vehicle.rider_height
        lo = np.maximum(0.0, -head) + LANE_MARGIN_M
        hi = b - np.maximum(0.0, head) - LANE_MARGIN_M
        window = max(round(10.0 / ds), 1)
        lo, hi = maximum_filter1d(lo, 2 * window + 1), minimum_filter1d(hi, 2 * window + 1)
        lo, hi = np.minimum(lo, b / 2), np.maximum(hi, b / 2)
        if bool(((n >= lo) & (n <= hi)).all()):
            break
        n = gaussian_filter1d(np.clip(n, lo, hi), window)
        alpha, yaw_rate, time, roll = _ride_line(road, n, u, vehicle, style)
    accel = np.gradient(u, time)
    return RiderMotion(s.copy(), time, n, alpha, u, roll, yaw_rate, accel, tuple(curves))
