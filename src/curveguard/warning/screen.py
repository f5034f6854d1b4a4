"""Where no plan is needed: a road ahead that cannot ask the planner to brake soon is safe without a solve.

The warning rule (:mod:`curveguard.warning.rule`) calls a plan **safe** when it does not decelerate
within the brake window W (``brake_window_s`` at the present speed; ``brake_floor_mps2`` is 0 by
default) or its jerk now is above the caution threshold. A plan of the paper's cost (DESIGN §3: per
metre q_t/u + q_a·gg + jerk terms, gg the g-g usage) decelerates where something ahead asks for a
lower speed than it has: a speed limit, or a curve. The screen reads both off the road and the start
state alone:

- **the speed a curve lets the plan keep**: its steady curve speed u_c(κ), where the cost per metre
  on a steady curve is least (:func:`curveguard.planning.comfort.steady_speed_mps`), never above the
  grip speed: the plan slows towards this for a curve (well below grip: q_a prices lateral usage),
  and gently, from far before it;
- **the braking the road asks for after the window**: with the present acceleration u̇ kept over the
  window, the speed there is ``u_W = √(u² + 2·max(u̇, 0)·W)``; meeting each station s beyond W at
  ``A(s) = min(limit(s), u_c(κ(s)))`` from u_W asks for ``(u_W² − A(s)²)⁺ / (2·(s − W))`` (a station
  within the window, one ds); the largest of these, ``brake_demand_mps2``, is small where the plan
  can leave its braking until after the window;
- and the start is **calm**: well inside the g-g ellipse and the lane (with the lane's
  roll-dependent limits, :func:`curveguard.planning.ocp.limit_excess`), nearly upright and straight,
  neither braking hard nor accelerating harder than the plan would (the plan cuts such an
  acceleration at once, and the cut overshoots into braking), on a road that does not fall away
  steeply within the window, and not accelerating at all where it falls away (holding the speed
  downhill is a negative a_x, which the cut of an acceleration reaches).

Where both hold, the frame is **safe** without a plan. That is a bound on what the optimum does, not
a proof: the thresholds were chosen on tuning rides so that no frame the screen called clear was
anything but safe when solved, and checked on test rides (``benchmarks/studies/screen_margins.py``;
BENCHMARKS.md "Frames safe without a plan" says which rule came from which rides), and a ride
analysed with and without the screen gives the same levels (``tests/pipeline/test_screen_levels.py``).
They hold for the default warning rule and any that calls at least as much safe
(:func:`screens_under`); everywhere else, and under a stricter rule, the plan is solved as before.
On rides held out from both, 3 of 1,487 plans it called clear were caution when solved (town
streets; the cause is not known yet), so the screen is an option, off by default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2
from curveguard.planning.comfort import steady_speed_mps
from curveguard.planning.ocp import PlanProblem
from curveguard.warning.rule import WarningConfig


@dataclass(frozen=True)
class Screen:
    """The screen's thresholds (module docstring), chosen on tuning rides (BENCHMARKS.md)."""

    brake_demand_max_mps2: float = 0.1
    """The most braking after the window a clear road may ask for, m/s² (>= 0)."""
    accel_min_mps2: float = -0.5
    """The start's lowest a_x, m/s² (<= 0: a start braking harder is the plan's first stage)."""
    accel_max_mps2: float = 0.3
    """The start's highest a_x, m/s² (>= 0: the plan cuts a harder acceleration than its cost's
    own, and the cut overshoots into braking)."""
    usage_max: float = 0.25
    """The start's largest g-g usage, ((a_x − g·grade)/a_x,max)² + (u·w_ψ/a_y,max)² (0 … 1)."""
    lane_margin_m: float = 0.5
    """The contact point's and the head's least distance inside the lane's limits, m (>= 0)."""
    roll_max_rad: float = 0.1
    """The start's largest |roll| φ, rad (>= 0)."""
    heading_max_rad: float = 0.05
    """The start's largest |heading| α, rad (>= 0)."""
    grade_min: float = -0.06
    """The lowest grade within the window (rise over run; negative downhill) a clear road may have."""
    flat_grade: float = -0.01
    """Steeper downhill than this within the window, only a rider not accelerating (a_x ≤ 0) is
    screened: holding his speed there is braking, and the plan's cut of his acceleration reaches it
    (<= 0, >= ``grade_min``)."""

    def __post_init__(self) -> None:
        for name, ok, want in (
            ("brake_demand_max_mps2", self.brake_demand_max_mps2 >= 0.0, ">= 0 m/s²"),
            ("accel_min_mps2", self.accel_min_mps2 <= 0.0, "<= 0 m/s²"),
            ("accel_max_mps2", self.accel_max_mps2 >= 0.0, ">= 0 m/s²"),
            ("usage_max", 0.0 <= self.usage_max <= 1.0, "in 0 … 1"),
            ("lane_margin_m", self.lane_margin_m >= 0.0, ">= 0 m"),
            ("roll_max_rad", self.roll_max_rad >= 0.0, ">= 0 rad"),
            ("heading_max_rad", self.heading_max_rad >= 0.0, ">= 0 rad"),
            ("grade_min", self.grade_min <= 0.0, "<= 0"),
            ("flat_grade", self.grade_min <= self.flat_grade <= 0.0, "in grade_min … 0"),
        ):
            if not ok:  # also refuses NaN
                raise InputError(f"screen.{name} must be {want}, not {getattr(self, name)!r}")


@dataclass(frozen=True)
class ScreenFacts:
    """What the screen reads of a problem: plain numbers, so that a study can log them and try other
    thresholds without planning again."""

    accel_mps2: float
    """The start's a_x, m/s²."""
    usage: float
    """The start's g-g usage (dimensionless)."""
    lane_margin_m: float
    """The start's least distance inside the lane's limits, m (negative: outside)."""
    roll_rad: float
    """|φ| at the start, rad."""
    heading_rad: float
    """|α| at the start, rad."""
    grade_min: float
    """The lowest grade within the window."""
    brake_demand_mps2: float
    """The most braking the road asks for after the window (module docstring), m/s² (0: none)."""


def screens_under(config: WarningConfig) -> bool:
    """Whether the screen may stand in for the plans under ``config``. Its thresholds were chosen
    under the default rule (:class:`~curveguard.warning.WarningConfig`: caution below −0.1 m/s³, a
    brake floor of 0, a window of 3 s, a danger held while the plan brakes harder than 0.5 m/s²); it
    applies under that rule and any that calls at least as much safe and holds a danger no more
    often: a caution threshold at or below the default's, a floor at or above, the same window, a
    hold at or above. Under a stricter rule every plan is solved.

    >>> screens_under(WarningConfig()), screens_under(WarningConfig(brake_floor_mps2=1.0))
    (True, True)
    >>> from curveguard.params import WarningThresholds
    >>> screens_under(WarningConfig(thresholds=WarningThresholds(caution_mps3=-0.05)))
    False
    """
    rule = WarningConfig()
    return (
        config.thresholds.caution_mps3 <= rule.thresholds.caution_mps3
        and config.brake_floor_mps2 >= rule.brake_floor_mps2
        and math.isclose(config.brake_window_s, rule.brake_window_s)
        and config.hold_brake_mps2 >= rule.hold_brake_mps2
    )


def screen_facts(problem: PlanProblem, window_s: float, rider_height_m: float | None = None) -> ScreenFacts:
    """The :class:`ScreenFacts` of a plan's problem (its road ahead, start state, vehicle and
    weights) for a brake window of ``window_s`` at the present speed. ``rider_height_m`` (default the
    vehicle's) places the head for the roll-dependent lane limits; 0 where the planner does not
    impose them."""
    road, st, veh = problem.road, problem.state, problem.vehicle
    s = np.asarray(road.s_m, dtype=np.float64) - float(road.s_m[0])
    window_m = max(st.speed, 1.0) * window_s
    grade0 = float(road.grade[0])
    u_dot = st.accel - GRAVITY_MPS2 * grade0
    u_w_sq = st.speed**2 + 2.0 * max(u_dot, 0.0) * window_m
    allowed = np.minimum(np.asarray(road.speed_limit_mps, dtype=np.float64),
                         steady_speed_mps(road.curvature, veh, problem.weights))  # fmt: skip
    ds = float(s[1] - s[0])
    demand = np.maximum(u_w_sq - allowed**2, 0.0) / (2.0 * np.maximum(s - window_m, ds))
    width = float(road.width_m[0])
    head = st.roll * (veh.rider_height if rider_height_m is None else rider_height_m)
    lo, hi = max(0.0, -head), min(width, width - head)
    usage = (u_dot / veh.ax_max) ** 2 + (st.speed * st.yaw_rate / veh.ay_max) ** 2
    return ScreenFacts(
        accel_mps2=float(st.accel),
        usage=float(usage),
        lane_margin_m=float(min(st.n - lo, hi - st.n)),
        roll_rad=abs(float(st.roll)),
        heading_rad=abs(float(st.heading)),
        grade_min=float(np.min(road.grade[s <= window_m])),
        brake_demand_mps2=float(np.max(demand)),
    )


def clear_ahead(facts: ScreenFacts, screen: Screen) -> bool:
    """Whether the frame is safe without a plan: a calm start on a clear road (module docstring).

    >>> calm = ScreenFacts(0.2, 0.01, 1.2, 0.02, 0.0, 0.0, 0.05)  # a_x, usage, lane, φ, α, grade, braking
    >>> clear_ahead(calm, Screen())
    True
    >>> from dataclasses import replace
    >>> [clear_ahead(replace(calm, **change), Screen()) for change in (
    ...     {"brake_demand_mps2": 0.2}, {"accel_mps2": -0.8}, {"accel_mps2": 0.6}, {"grade_min": -0.08},
    ...     {"grade_min": -0.04})]  # accelerating downhill
    [False, False, False, False, False]
    >>> clear_ahead(replace(calm, grade_min=-0.04, accel_mps2=-0.3), Screen())  # coasting down
    True
    """
    return (
        screen.accel_min_mps2 <= facts.accel_mps2 <= screen.accel_max_mps2
        and facts.usage <= screen.usage_max
        and facts.lane_margin_m >= screen.lane_margin_m
        and facts.roll_rad <= screen.roll_max_rad
        and facts.heading_rad <= screen.heading_max_rad
        and facts.grade_min >= screen.grade_min
        and (facts.grade_min >= screen.flat_grade or facts.accel_mps2 <= 0.0)
        and facts.brake_demand_mps2 <= screen.brake_demand_max_mps2
    )
