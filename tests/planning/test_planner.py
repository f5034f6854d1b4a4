"""The planner on cases with known answers (DESIGN §3, the issue's list)."""

import dataclasses
import math

import numpy as np
import pytest

from curveguard.errors import InputError, StartStateError
from curveguard.params import GRAVITY_MPS2
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState, SolveStatus
from curveguard.planning.ocp import SLACK_NAMES, limit_excess
from curveguard.road import RoadProfile
from curveguard.sim.roads import Segment, case_study, road_from_segments
from curveguard.warning import Level, WarningConfig, assess
from tests.conftest import uniform_road
from tests.planning.test_model import steady_roll


def test_straight_road_at_the_limit_is_calm_and_safe(planner):
    road = uniform_road(200, limit=20.0)
    sol = planner.solve(PlanProblem(road, RiderState(n=1.75, speed=20.0)))
    assert sol.status == "optimal"
    assert abs(sol.jerk_now_mps3) < 1e-3
    assert assess(sol, WarningConfig()) is Level.SAFE
    np.testing.assert_allclose(sol.state("speed"), 20.0, atol=1e-3)
    assert sol.travel_time_s == pytest.approx(200 / 20.0, rel=1e-4)


def test_long_arc_settles_at_the_steady_state_lean(planner):
    kappa, limit = 1 / 120, 18.0
    road = uniform_road(500, curvature=kappa, limit=limit)
    w0 = kappa * limit / (1 - kappa * 1.75)
    start = RiderState(n=1.75, speed=limit, yaw_rate=w0, roll=steady_roll(limit, kappa))
    sol = planner.solve(PlanProblem(road, start))
    assert sol.status == "optimal"
    k = 300  # far from the start and from the terminal set
    n, u, phi = sol.state("n")[k], sol.state("speed")[k], sol.state("roll")[k]
    # steady: no longitudinal or roll acceleration left mid-arc (the rider may stay a little under
    # the limit: g-g usage costs too)
    assert abs(sol.state("accel")[k]) < 1e-2 and abs(sol.state("roll_rate")[k]) < 2e-3
    assert 0.9 * limit < u <= limit + 1e-6
    # the independent steady state at the planner's own lateral position
    assert phi == pytest.approx(steady_roll(u, kappa, n=n), abs=2e-3)
    assert math.tan(phi) == pytest.approx(u**2 * kappa / (1 - n * kappa) / GRAVITY_MPS2, rel=0.15)
    assert sol.state("yaw_rate")[k] == pytest.approx(kappa * u / (1 - n * kappa), rel=1e-3)
    # on the inside of the curve, as far as the rider's head allows
    assert n + phi * sol.problem.vehicle.rider_height == pytest.approx(3.5, abs=5e-3)


def test_the_case_study_matches_the_independent_solve(case80):
    # figures of the independent implementation quoted with the scenario (DESIGN §4 examples)
    assert case80.status == "optimal"
    assert case80.jerk_now_mps3 == pytest.approx(-0.64, abs=0.01)
    assert case80.objective == pytest.approx(37.4, abs=0.1)
    assert case80.travel_time_s == pytest.approx(27.3, abs=0.1)
    assert assess(case80, WarningConfig()) is Level.DANGER
    # the soft speed limit binds exactly: no slack is used when the hard limit can be met
    assert max(case80.violations.values()) < 1e-6


def test_roll_dependent_lane_limit_is_active_at_the_apex(case80):
    sol = case80
    h_r = sol.problem.vehicle.rider_height
    n, phi, b = sol.state("n"), sol.state("roll"), sol.problem.road.width_m
    head = n + phi * h_r
    assert (head <= b + 1e-6).all() and (head >= -1e-6).all()  # the head stays in the lane
    assert (n <= b + 1e-6).all() and (n >= -1e-6).all()
    apex = int(np.argmax(phi))
    assert 120 <= sol.s_m[apex] <= 190  # inside the right-hand curve
    near = slice(apex - 10, apex + 11)
    assert (b - head)[near].min() < 1e-4  # the head touches the lane's edge at the apex
    assert phi[apex] * h_r == pytest.approx(0.85, abs=0.03)  # lane the roll takes at the apex
    left_apex = int(np.argmin(phi))
    assert 220 <= sol.s_m[left_apex] <= 300
    assert head[left_apex - 25 : left_apex + 26].min() < 1e-4  # and in the left-hand curve


def test_downhill_before_a_curve_asks_for_harder_braking(planner, planner_flat):
    road, state = case_study(80.0)
    downhill = planner.solve(PlanProblem(road, state)).jerk_now_mps3
    flat_road = planner.solve(PlanProblem(road.with_(grade=0.0), state)).jerk_now_mps3
    no_slope_model = planner_flat.solve(PlanProblem(road, state)).jerk_now_mps3
    assert downhill < flat_road - 0.05
    assert no_slope_model == pytest.approx(flat_road, abs=1e-6)
    assert no_slope_model == pytest.approx(-0.50, abs=0.01)  # independent figure without slope


def test_start_above_the_limit_and_accelerating_is_danger(planner):
    road = uniform_road(200, limit=20.0)
    sol = planner.solve(PlanProblem(road, RiderState(n=1.75, speed=25.0, accel=1.5)))
    assert sol.status == "optimal"  # a solution exists: the limit is soft
    assert sol.violations["speed"] > 4.9
    # over the speed limit alone is no curve warning by default; counted, it is danger
    assert assess(sol, WarningConfig()) is Level.CAUTION  # the jerk rule's danger, no curve ahead
    assert assess(sol, WarningConfig(limits=("speed", "gg"))) is Level.DANGER
    assert sol.jerk_now_mps3 < -0.5
    # the exact penalty: each slack is exactly the excess the trajectory has over its limit
    excess = limit_excess(sol.problem, sol.states, PlannerOptions())
    for i, name in enumerate(SLACK_NAMES):
        np.testing.assert_allclose(sol.slacks[1:, i], excess[name][1:], atol=1e-6)


def test_start_outside_the_lane_is_solved_and_danger(planner):
    road = uniform_road(200, limit=20.0)
    sol = planner.solve(PlanProblem(road, RiderState(n=-0.4, speed=20.0)))
    assert sol.status == "optimal"
    assert sol.violations["lane_left"] > 0.3
    assert assess(sol, WarningConfig()) is Level.DANGER


def test_mirrored_road_gives_the_mirrored_solution(planner):
    # The model is exactly mirror-symmetric about the reference line (n → −n, α, φ, w → −α, −φ, −w),
    # but the lane lies to the right of that line, so a right and a left curve on the same
    # reference line differ by O(b·κ): the right curve's inner edge is b tighter. Mirroring at the
    # map level takes the curvature of the divider, which is exact; here the two agree to O(b·κ).
    segs = [Segment(80.0), Segment(120.0, 1 / 100), Segment(100.0)]
    road = road_from_segments(segs, width_m=3.5, speed_limit_mps=25.0)
    start = RiderState(n=1.75, speed=25.0)
    right = planner.solve(PlanProblem(road, start))
    left = planner.solve(PlanProblem(road.mirrored(), start))
    assert left.status == right.status == "optimal"
    peak = np.abs(right.state("roll")).max()
    b_kappa = 3.5 / 100
    np.testing.assert_allclose(left.state("roll"), -right.state("roll"), atol=b_kappa * peak)
    assert left.jerk_now_mps3 == pytest.approx(right.jerk_now_mps3, rel=3 * b_kappa)
    assert left.jerk_now_mps3 < -0.3 and assess(left, WarningConfig()) == assess(right, WarningConfig())


def test_halving_ds_changes_jerk_now_by_under_two_percent(planner):
    coarse_road, state = case_study(80.0, ds_m=1.0)
    fine_road, _ = case_study(80.0, ds_m=0.5)
    coarse = planner.solve(PlanProblem(coarse_road.ahead(0, 300, 1.0), state))
    fine = planner.solve(PlanProblem(fine_road.ahead(0, 300, 0.5), state))
    assert coarse.status == fine.status == "optimal"
    assert fine.jerk_now_mps3 == pytest.approx(coarse.jerk_now_mps3, rel=0.02)
    assert fine.objective == pytest.approx(coarse.objective, rel=0.01)


def test_warm_start_reaches_the_cold_optimum_faster(planner):
    road, state = case_study(80.0)
    first = planner.solve(PlanProblem(road.ahead(0, 200, 1.0), state))
    # the rider moved 2.2 m along the plan; re-plan from there, cold and warm
    k = 2.2
    s_idx = np.interp(k, first.s_m, np.arange(first.s_m.size))
    moved = RiderState(*np.array([np.interp(s_idx, np.arange(first.s_m.size), c) for c in first.states.T]))
    problem = PlanProblem(road.ahead(k, 200, 1.0), moved)
    cold = planner.solve(problem)
    warm = planner.solve(problem, warm_start=first, shift_m=k)
    assert cold.status == warm.status == "optimal"
    # warm re-solves stop at the looser warm_tol (1e-6): the same optimum to a few 1e-5
    assert warm.objective == pytest.approx(cold.objective, rel=1e-4)
    assert warm.jerk_now_mps3 == pytest.approx(cold.jerk_now_mps3, abs=5e-4)
    tight = Planner(PlannerOptions(warm_tol=1e-8)).solve(problem, warm_start=first, shift_m=k)
    assert tight.objective == pytest.approx(cold.objective, rel=1e-6)
    assert tight.jerk_now_mps3 == pytest.approx(cold.jerk_now_mps3, abs=1e-4)
    assert warm.iterations < cold.iterations


def test_fatrop_reaches_the_ipopt_optimum(planner):
    road, state = case_study(80.0)
    problem = PlanProblem(road.ahead(0, 200, 1.0), state)
    ip = planner.solve(problem)
    fa = Planner(PlannerOptions(solver="fatrop")).solve(problem)
    assert fa.status == ip.status == "optimal"
    assert fa.jerk_now_mps3 == pytest.approx(ip.jerk_now_mps3, abs=1e-4)
    assert fa.objective == pytest.approx(ip.objective, rel=1e-6)


def test_a_solve_cut_short_is_not_judged_and_a_failed_one_is_danger():
    road = uniform_road(100, limit=20.0)
    sol = Planner(PlannerOptions(max_iter=1)).solve(PlanProblem(road, RiderState(n=1.75, speed=20.0)))
    assert sol.status is SolveStatus.ITERATION_LIMIT and sol.solver_status == "Maximum_Iterations_Exceeded"
    assert assess(sol, WarningConfig()) is None
    failed = dataclasses.replace(sol, status=SolveStatus.FAILED)
    assert assess(failed, WarningConfig()) is Level.DANGER


@pytest.mark.parametrize(
    ("state", "needle"),
    [
        (RiderState(n=1.75, speed=0.5), "start speed"),
        (RiderState(n=1.75, speed=20.0, heading=1.0), "heading"),
        (RiderState(n=1.75, speed=20.0, roll=1.4), "roll"),
        (RiderState(n=1.75, speed=2.5, accel=-6.0), "stops the bike"),
        (RiderState(n=1.75, speed=5.0, roll=1.1, roll_rate=2.0), "leaves the model"),
        (RiderState(n=float("nan"), speed=20.0), "non-finite n"),
    ],
)
def test_start_states_outside_the_model_are_refused(planner, state, needle):
    with pytest.raises(StartStateError, match=needle):
        planner.solve(PlanProblem(uniform_road(50), state))


def test_terminal_set_holds(case80):
    sol = case80
    x = sol.states[-1]
    b = sol.problem.road.width_m[-1]
    kap = sol.problem.road.curvature[-1]
    assert x[0] == pytest.approx(b / 2, abs=1e-6)
    np.testing.assert_allclose(x[[1, 5, 6, 7]], 0.0, atol=1e-6)
    assert x[4] == pytest.approx(kap * x[3] / (1 - kap * b / 2), abs=1e-6)


def test_planner_reuses_its_build(planner):
    tr1 = planner.transcription(200, 1.0)
    planner.solve(PlanProblem(uniform_road(200), RiderState(n=1.75, speed=20.0)))
    assert planner.transcription(200, 1.0) is tr1


def test_road_profile_must_be_uniform_for_the_planner():
    road = RoadProfile(
        np.array([0.0, 1, 3, 4, 5, 6, 7, 8, 9, 10, 11]),
        *(np.zeros(11),) * 2,
        np.full(11, 3.5),
        np.full(11, 20.0),
    )
    with pytest.raises(Exception, match="uniform"):
        Planner().solve(PlanProblem(road, RiderState(n=1.75)))


@pytest.mark.parametrize(
    "state",
    [
        RiderState(n=1.75, speed=30.0, accel=2.0),  # far over the limit, still accelerating
        RiderState(n=-0.5, speed=20.0, heading=-0.3),  # off the lane to the left, heading out
        RiderState(n=3.9, speed=20.0, roll=-0.6, roll_rate=-0.5),  # off to the right, leaning left
        RiderState(n=1.75, speed=20.0, yaw_rate=0.6, yaw_accel=1.0),  # turning hard on a straight
        RiderState(n=1.75, speed=20.0, accel=-8.0),  # braking beyond the g-g ellipse
    ],
)
def test_no_start_state_in_the_model_domain_is_infeasible(planner, state):
    # on a short horizon (30 m) the limits cannot all be met again in time: still a plan, danger
    # where every limit counts
    sol = planner.solve(PlanProblem(uniform_road(30, limit=20.0), state))
    assert sol.status == "optimal"
    assert assess(sol, WarningConfig(limits=SLACK_NAMES)) is Level.DANGER
    assert max(sol.violations.values()) > 0


def test_a_live_deadline_cuts_a_solve_short_and_it_is_not_judged():
    road, state = case_study(80.0)
    sol = Planner(PlannerOptions(deadline_s=1e-4)).solve(PlanProblem(road, state))
    assert sol.status is SolveStatus.DEADLINE and sol.solver_status == "Maximum_WallTime_Exceeded"
    assert assess(sol, WarningConfig()) is None
    with pytest.raises(InputError, match="FATROP takes no deadline"):
        PlannerOptions(solver="fatrop", deadline_s=0.3)
