"""The screen (``curveguard.warning.screen``): the facts are read right off the road (the steady
speed, the cost's own minimum, is tested in ``tests/planning/test_comfort.py``), and a problem it
calls clear is planned safe by the solver itself."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.params import CostWeights, Vehicle
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.road.profile import RoadProfile
from curveguard.warning import (
    Level,
    Screen,
    WarningConfig,
    assess,
    clear_ahead,
    screen_facts,
    steady_speed_mps,
)

HORIZON_M, DS_M = 300.0, 2.0


def road(
    curvature: np.ndarray | float = 0.0, limit: np.ndarray | float = 25.0, grade: float = 0.0
) -> RoadProfile:
    n = int(HORIZON_M / DS_M) + 1
    return RoadProfile.uniform(
        ds_m=DS_M, curvature=np.broadcast_to(curvature, n).copy(), grade=np.full(n, grade),
        width_m=np.full(n, 3.5), speed_limit_mps=np.broadcast_to(limit, n).copy(),
    )  # fmt: skip


def problem(r: RoadProfile, speed: float = 18.0, accel: float = 0.3, **state: float) -> PlanProblem:
    return PlanProblem(r, RiderState(n=1.75, speed=speed, accel=accel, **state), Vehicle(), CostWeights())


def test_the_braking_asked_for_after_the_window_is_read_off_the_road() -> None:
    s = np.arange(0.0, HORIZON_M + DS_M / 2, DS_M)
    u_c = float(steady_speed_mps(1 / 150, Vehicle(), CostWeights()))  # 150 m radius: 19.4 m/s
    straight = screen_facts(problem(road()), 3.0)
    assert straight.brake_demand_mps2 == 0.0 and clear_ahead(straight, Screen())
    # at 22 m/s, holding: the window is 66 m; the curve from 200 m asks (22² − u_c²)/(2·134 m)
    curve = screen_facts(problem(road(np.where(s >= 200, 1 / 150, 0.0)), speed=22.0, accel=0.0), 3.0)
    assert curve.brake_demand_mps2 == pytest.approx((22.0**2 - u_c**2) / (2 * (200 - 66)))
    assert not clear_ahead(curve, Screen())
    # accelerating at 0.5 m/s² over the window: 22² + 2·0.5·66 at its end, met at the curve
    faster = screen_facts(problem(road(np.where(s >= 200, 1 / 150, 0.0)), speed=22.0, accel=0.5), 3.0)
    assert faster.brake_demand_mps2 == pytest.approx((22.0**2 + 66 - u_c**2) / (2 * (200 - 66)))
    # the limit falls to 15 m/s at 250 m, and within the window to 20 m/s
    lower = screen_facts(problem(road(limit=np.where(s >= 250, 15.0, 25.0)), speed=22.0, accel=0.0), 3.0)
    assert lower.brake_demand_mps2 == pytest.approx((22.0**2 - 15.0**2) / (2 * (250 - 66)))
    within = screen_facts(problem(road(limit=np.where(s >= 40, 20.0, 25.0)), speed=22.0, accel=0.0), 3.0)
    assert within.brake_demand_mps2 == pytest.approx((22.0**2 - 20.0**2) / (2 * DS_M))


def test_a_start_that_brakes_leans_or_leaves_the_lane_is_not_clear() -> None:
    base = problem(road())
    for change in ({"accel": -1.0}, {"roll": 0.3, "yaw_rate": 0.5}, {"n": 0.2}, {"heading": 0.1}):
        p = replace(base, state=replace(base.state, **change))
        assert not clear_ahead(screen_facts(p, 3.0), Screen()), change
    assert not clear_ahead(screen_facts(problem(road(grade=-0.08)), 3.0), Screen())  # steeply downhill


@pytest.mark.parametrize(
    "speed, accel, limit, kappa, from_m",
    [(12.0, 0.3, 14.0, 0.0, 0.0), (18.0, 0.3, 25.0, 1 / 2000, 0.0), (22.0, 0.0, 24.0, 1 / 900, 0.0),
     (8.0, 0.3, 20.0, 1 / 400, 0.0), (20.0, 0.0, 24.0, 1 / 150, 250.0), (16.0, -0.4, 20.0, 1 / 100, 260.0)],
)  # fmt: skip
def test_what_the_screen_calls_clear_the_planner_plans_safe(
    speed: float, accel: float, limit: float, kappa: float, from_m: float
) -> None:
    """Each case clear by the screen, solved by IPOPT: a safe plan."""
    s = np.arange(0.0, HORIZON_M + DS_M / 2, DS_M)
    p = problem(road(np.where(s >= from_m, kappa, 0.0), limit), speed=speed, accel=accel)
    assert clear_ahead(screen_facts(p, 3.0), Screen())
    sol = Planner(PlannerOptions(max_iter=300)).solve(p)
    assert sol.solved
    assert assess(sol, WarningConfig()) == Level.SAFE


def test_a_curve_whose_steady_speed_is_below_the_riders_is_braked_for_by_the_plan() -> None:
    """The other side of the screen's reasoning: the plan slows for a curve towards its steady speed,
    far below grip (150 m: 19.4 m/s, grip 32.4 m/s), and gently, from far before it."""
    s = np.arange(0.0, HORIZON_M + DS_M / 2, DS_M)
    p = problem(road(np.where(s >= 150, 1 / 150, 0.0), 24.0), speed=22.0, accel=0.0)
    assert not clear_ahead(screen_facts(p, 3.0), Screen())
    sol = Planner(PlannerOptions(max_iter=300)).solve(p)
    assert sol.solved and -0.5 < float(np.min(sol.state("accel"))) < -0.1
    in_curve = sol.state("speed")[(sol.s_m >= 200) & (sol.s_m <= 280)]
    assert np.max(in_curve) < 21.2  # the curve is 150 m long: not quite down to its steady speed


def test_thresholds_out_of_range_are_refused() -> None:
    for bad in (
        {"brake_demand_max_mps2": -0.1},
        {"accel_min_mps2": 0.5},
        {"usage_max": 2.0},
        {"grade_min": 0.1},
        {"lane_margin_m": float("nan")},
    ):
        with pytest.raises(InputError, match="screen"):
            Screen(**bad)
