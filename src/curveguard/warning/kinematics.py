"""How long a rider has before a curve ahead is taken too fast, from the road and his present speed
and acceleration alone (no optimisation): the time-to-act gate of the warning rule
(:mod:`curveguard.warning.rule`) and features of the warning benchmarks.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def time_to_overspeed_s(
    s_m: ArrayLike,
    curvature: ArrayLike,
    speed_mps: float,
    accel_mps2: float,
    ay_max_mps2: float,
    accel_for_s: float = math.inf,
) -> float:
    """Seconds, at the present speed, until the rider would be faster than the grip speed
    v(s) = √(a_y,max/|κ(s)|) if he kept his present acceleration: u(s)² = u0² + 2·a0·s (s from the
    rider, m; the speed never below 0). A positive acceleration is kept for ``accel_for_s`` seconds
    at most, the distance u0·T + a0·T²/2, and the speed then held (0: the rider holds his speed
    from now; a deceleration is always kept). The first station where u(s) > v(s) is at distance
    s*, and the time is s*/u0; inf if there is none ahead. A NaN acceleration counts as 0.

    A rider at 20 m/s, 100 m before an arc of radius 40 m (v = √(7·40) ≈ 16.7 m/s): 5 s at a
    steady speed, none if he brakes at 1.5 m/s² (√(400 − 300) = 10 m/s there):

    >>> s = np.arange(0.0, 200.0, 2.0)
    >>> kappa = np.where(s >= 100.0, 1 / 40.0, 0.0)
    >>> time_to_overspeed_s(s, kappa, 20.0, 0.0, 7.0), time_to_overspeed_s(s, kappa, 20.0, -1.5, 7.0)
    (5.0, inf)

    At 15 m/s and 1 m/s², 60 m before that arc: kept on, the acceleration meets it too fast (at
    60 m, √(225 + 120) ≈ 18.6 m/s), kept for one second it does not (√(225 + 2·15.5) = 16 m/s):

    >>> kappa = np.where(s >= 60.0, 1 / 40.0, 0.0)
    >>> time_to_overspeed_s(s, kappa, 15.0, 1.0, 7.0), time_to_overspeed_s(s, kappa, 15.0, 1.0, 7.0, 1.0)
    (4.0, inf)
    """
    s = np.asarray(s_m, dtype=np.float64)
    kappa = np.abs(np.asarray(curvature, dtype=np.float64))
    a0 = accel_mps2 if np.isfinite(accel_mps2) else 0.0
    grip = np.sqrt(ay_max_mps2 / np.maximum(kappa, 1e-9))
    along = s - s[0]
    if a0 > 0 and accel_for_s < math.inf:
        t_a = max(accel_for_s, 0.0)
        along = np.minimum(along, speed_mps * t_a + 0.5 * a0 * t_a**2)
    keep = np.sqrt(np.maximum(speed_mps**2 + 2.0 * a0 * along, 0.0))
    over = np.nonzero(keep > grip)[0]
    if not over.size or speed_mps <= 0:
        return float("inf")
    return float((s[over[0]] - s[0]) / speed_mps)


def time_to_brake_s(
    s_m: ArrayLike,
    curvature: ArrayLike,
    speed_mps: float,
    accel_mps2: float,
    ay_max_mps2: float,
    brake_mps2: float,
) -> float:
    """Seconds the rider may keep his present acceleration a0 before he must brake at ``brake_mps2``
    (b, m/s², or his present deceleration where that is harder) to stay at or below every grip speed
    v(s) = √(a_y,max/|κ(s)|) ahead: 0 when that point is already behind him (his point of no return
    for braking at b), inf when there is none ahead. Held for a distance x, then braked,
    u(s)² = u0² + 2·a0·x − 2·b·(s − x); a station s that the held speed √(u0² + 2·a0·s) would pass
    too fast is met at v(s) if x ≤ x*(s) = (v(s)² − u0² + 2·b·s) / (2·(a0 + b)); the time is that
    of holding a0 over the least x*. With b → ∞ the point is where the held speed first exceeds a
    grip speed (:func:`time_to_overspeed_s`, there timed at the present speed). A NaN acceleration
    counts as 0.

    At 20 m/s, 100 m before an arc of radius 40 m (v² = 7·40 = 280 m²/s²): braking at 2 m/s² he must
    begin 30 m before it, after 3.5 s; at 4 m/s², 15 m before, after 4.25 s; braking at 1.5 m/s²
    already, he need not brake harder:

    >>> s = np.arange(0.0, 200.0, 2.0)
    >>> kappa = np.where(s >= 100.0, 1 / 40.0, 0.0)
    >>> [time_to_brake_s(s, kappa, 20.0, 0.0, 7.0, b) for b in (2.0, 4.0)]
    [3.5, 4.25]
    >>> time_to_brake_s(s, kappa, 20.0, -1.5, 7.0, 2.0)
    inf
    >>> time_to_brake_s(s[60:], kappa[60:], 20.0, 0.0, 7.0, 2.0)  # 20 m before the arc: too late
    0.0
    """
    s = np.asarray(s_m, dtype=np.float64)
    s = s - s[0]
    kappa = np.abs(np.asarray(curvature, dtype=np.float64))
    a0 = accel_mps2 if np.isfinite(accel_mps2) else 0.0
    b = max(brake_mps2, -a0)
    if speed_mps <= 0 or b <= 0:
        return float("inf")
    grip_sq = ay_max_mps2 / np.maximum(kappa, 1e-9)
    held_sq = speed_mps**2 + 2.0 * a0 * s
    over = held_sq > grip_sq
    if not over.any():
        return float("inf")
    if a0 + b <= 1e-9:  # holding is braking at b: through, or not
        return 0.0
    x = float(np.min((grip_sq[over] - speed_mps**2 + 2.0 * b * s[over]) / (2.0 * (a0 + b))))
    if x <= 0.0:
        return 0.0
    if abs(a0) < 1e-9:
        return x / speed_mps
    return float((-speed_mps + np.sqrt(max(speed_mps**2 + 2.0 * a0 * x, 0.0))) / a0)
