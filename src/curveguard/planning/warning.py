"""Warning level from the optimal longitudinal jerk now, j_x*(0) (paper §III-E, DESIGN §3).

A plan that asks for a sharp deceleration *now* means the rider arrives too fast at what lies ahead.
Levels: safe if j_x*(0) ≥ caution threshold (−0.1 m/s³), danger if j_x*(0) ≤ danger threshold
(−0.5 m/s³), caution between. A solve that did not reach an optimum, or an optimum that only exists
by breaking a limit (start over the speed limit, outside the lane, beyond the tyres' grip), is danger:
a failed or violated plan is never reported as safe.

The jerk rule alone cannot tell a rider who will brake late but within grip from one who will not
brake: a plan that prefers to start braking early asks for a negative jerk long before either has
to act. :func:`time_to_overspeed_s` measures how long the rider has: the time, at his present speed,
until keeping his present acceleration would carry him faster than a curve's grip speed
√(a_y,max/|κ|). The live path (``StreamOptions.act_within_s``) shows the jerk rule's danger only once
that time is short, and caution before. :func:`time_to_brake_s` is the time he may keep his
acceleration before he must brake at a given rate (his comfortable point of no return); the
benchmarks compare it as a gate (``benchmarks/study_warning_rules.py``), and on the simulated
country roads it warns fewer dangerous approaches in time than the time to overspeed does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.errors import InputError
from curveguard.params import WarningThresholds


class Level(StrEnum):
    SAFE = "safe"
    CAUTION = "caution"
    DANGER = "danger"


def level_codes(
    jerk_now_mps3: ArrayLike, thresholds: WarningThresholds = WarningThresholds()
) -> NDArray[np.int8]:
    """Vectorised levels as codes 0 (safe), 1 (caution), 2 (danger); NaN jerk (no plan) is danger.

    >>> level_codes([0.0, -0.1, -0.2, -0.5, float("nan")]).tolist()
    [0, 0, 1, 2, 2]
    """
    j = np.asarray(jerk_now_mps3, dtype=np.float64)
    codes = np.where(j >= thresholds.caution_mps3, 0, np.where(j > thresholds.danger_mps3, 1, 2))
    return np.where(np.isnan(j), 2, codes).astype(np.int8)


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


def classify(
    jerk_now_mps3: float,
    *,
    solved: bool = True,
    violated: bool = False,
    thresholds: WarningThresholds = WarningThresholds(),
) -> Level:
    """The level of one plan.

    >>> classify(-0.3), classify(0.2, solved=False), classify(0.0, violated=True)
    (<Level.CAUTION: 'caution'>, <Level.DANGER: 'danger'>, <Level.DANGER: 'danger'>)
    """
    if not solved or violated:
        return Level.DANGER
    return list(Level)[int(level_codes(jerk_now_mps3, thresholds))]


@dataclass(frozen=True)
class WarningPolicy:
    """How per-frame plan levels become the warning the rider sees."""

    confirm_s: float = 0.3
    """A higher level is shown once the plans have asked for it this long, s (>= 0): a single
    frame's plan does not raise an alarm."""
    clear_after_s: float = 0.5
    """A level drops only after the plans have stayed below it this long, s (>= 0); it rises at once.
    The warning thus clears as soon as the rider has slowed enough, with no flicker."""
    refractory_s: float = 0.0
    """Against alarm fatigue: after a danger warning clears, a new one within this many seconds is
    shown as caution (0: off, every danger is shown; e.g. 8 s warns only for the first of a tight
    series of curves)."""
    min_speed_mps: float = 20.0 / 3.6
    """Below this speed no warning is raised, m/s (>= 0; 20 km/h). That slowly a bike stops within
    a few metres, and in the tight junction turns taken at such speeds a 2–3 m GPS error spans the
    whole turn, so its place on the route, and the plan, are at their least sure. On the simulated
    Écrins rides it removes 12 of 44 false dangers (training) and 2 of 24 (check), with no warning
    lost, and changes nothing on the country roads (``benchmarks/study_warning_rules.py``, against
    "none below 10.8 km/h", the 3 m/s of earlier versions)."""

    def __post_init__(self) -> None:
        for name in ("confirm_s", "clear_after_s", "refractory_s", "min_speed_mps"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value >= 0):
                raise InputError(f"WarningPolicy.{name} must be a number >= 0, got {value!r}")


class WarningState:
    """The shown level over time, from the raw plan levels, by a :class:`WarningPolicy`.

    >>> w = WarningState(WarningPolicy(confirm_s=0.0, clear_after_s=0.5))
    >>> raws = [(0.0, Level.DANGER), (0.2, Level.SAFE), (0.8, Level.SAFE)]
    >>> [str(w.update(t, lvl, 20.0)) for t, lvl in raws]
    ['danger', 'danger', 'safe']
    """

    def __init__(self, policy: WarningPolicy = WarningPolicy()) -> None:
        self.policy = policy
        self.level = Level.SAFE
        self._below_since: float | None = None
        self._above_since: dict[Level, float] = {}
        self._danger_cleared_at = -np.inf

    def update(self, time_s: float, raw: Level, speed_mps: float) -> Level:
        order = list(Level)
        if speed_mps < self.policy.min_speed_mps:
            raw = Level.SAFE
        quick_repeat = time_s - self._danger_cleared_at < self.policy.refractory_s
        if raw == Level.DANGER and self.level != Level.DANGER and quick_repeat:
            raw = Level.CAUTION
        for lvl in order:  # since when the plans have asked for at least each level
            if order.index(raw) >= order.index(lvl):
                self._above_since.setdefault(lvl, time_s)
            else:
                self._above_since.pop(lvl, None)
        if order.index(raw) > order.index(self.level):
            held = [
                lvl
                for lvl in order[1:]
                if time_s - self._above_since.get(lvl, np.inf) >= self.policy.confirm_s
            ]
            confirmed = [Level.SAFE, *held]
            if order.index(confirmed[-1]) > order.index(self.level):
                self.level, self._below_since = confirmed[-1], None
            return self.level
        if raw == self.level:
            self._below_since = None
            return self.level
        if self._below_since is None:
            self._below_since = time_s
        if time_s - self._below_since >= self.policy.clear_after_s:
            if self.level == Level.DANGER:
                self._danger_cleared_at = time_s
            self.level, self._below_since = raw, None
        return self.level
