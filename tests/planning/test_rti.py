"""Real-time iterations (the ``rti`` solver): the same plans as the converged solve, on the loop's
own warm starts, and a full solve wherever the iteration has not converged."""

import itertools

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState, SolveStatus
from curveguard.planning.ocp import Transcription
from curveguard.sim.roads import case_study, random_road
from curveguard.warning import WarningConfig, assess


def follow(sol, dt_s=0.1):
    """Distance and state after ``dt_s`` seconds along a plan (a rider who rides it)."""
    x, ds = sol.states, sol.problem.ds_m
    seg_t = ds * (1 - x[:-1, 0] * sol.problem.road.curvature[:-1]) / (x[:-1, 3] * np.cos(x[:-1, 1]))
    t = np.concatenate([[0.0], np.cumsum(seg_t)])
    d = float(np.interp(dt_s, t, sol.s_m))
    return d, RiderState(*[float(np.interp(d, sol.s_m, col)) for col in x.T])


@pytest.fixture(scope="module", params=["procedural road", "case study"])
def receding(request):
    """A 10 Hz receding-horizon loop over 150 m ahead (a procedural road; the paper's case study at
    100 km/h, braking for its curves), each plan made by real-time iterations and, independently, by
    a converged cold IPOPT solve."""
    if request.param == "case study":
        road, state = case_study(100.0)
    else:
        road = random_road(2500, seed=21)
        state = RiderState(n=1.75, speed=float(road.speed_limit_mps[0]))
    rti, ref = Planner(PlannerOptions(solver="rti")), Planner(PlannerOptions())
    s, shift, prev, pairs = 0.0, 0.0, None, []
    for _ in range(30):
        problem = PlanProblem(road.ahead(s, 150, 1.0, pad=True), state)
        sol = rti.solve(problem, warm_start=prev, shift_m=shift)
        pairs.append((sol, ref.solve(problem)))
        shift, state = follow(sol)
        s, prev = s + shift, sol
    return pairs


def test_the_first_plan_is_a_full_solve_and_the_rest_real_time_iterations(receding):
    first, _ = receding[0]
    assert first.status is SolveStatus.OPTIMAL and first.iterations > 5
    kinds = []
    for sol, _ in receding[1:]:
        if sol.status is SolveStatus.ACCEPTABLE:
            assert sol.iterations == 1  # one SQP step (rti_steps)
            kinds.append("step")
        else:  # not converged in one step: the full warm solve after it
            assert sol.status is SolveStatus.OPTIMAL and "then a full solve" in sol.solver_status
            kinds.append("full")
    assert kinds.count("step") >= len(kinds) / 2, kinds


def test_real_time_iterations_agree_with_the_converged_plans(receding):
    gaps = [abs(sol.jerk_now_mps3 - ref.jerk_now_mps3) for sol, ref in receding]
    assert max(gaps) < 0.02  # the bound on j_x*(0)
    levels = [(str(assess(sol, WarningConfig())), str(assess(ref, WarningConfig()))) for sol, ref in receding]
    assert all(a == b for a, b in levels), levels
    for sol, ref in receding:
        np.testing.assert_allclose(sol.state("speed"), ref.state("speed"), atol=0.05)


def test_an_unconverged_iteration_falls_back_to_the_full_solve(receding):
    """A jump of the state (the rider 6 m/s faster than planned and leaning): with a residual bound
    no single step can meet, the planner makes the full IPOPT solve (from the shifted plan's primal),
    and its plan is the converged one, a cold solve's."""
    sol, _ = receding[10]
    jumped = PlanProblem(sol.problem.road, RiderState(n=1.2, speed=sol.state("speed")[0] + 6.0, roll=0.2))
    strict = Planner(PlannerOptions(solver="rti", rti_tol=1e-12))
    out = strict.solve(jumped, warm_start=sol, shift_m=0.0)
    assert out.status is SolveStatus.OPTIMAL
    assert "then a full solve" in out.solver_status
    cold = Planner(PlannerOptions()).solve(jumped)
    assert out.jerk_now_mps3 == pytest.approx(cold.jerk_now_mps3, abs=1e-3)
    np.testing.assert_allclose(out.state("speed"), cold.state("speed"), atol=0.05)
    # the full solve is IPOPT's cold solve started from the shifted plan's primal
    ref = Planner(PlannerOptions())
    tr = ref.transcription(jumped.n_steps, jumped.ds_m)
    bounds = {"p": tr.parameters(jumped), "lbx": tr.lbw, "ubx": tr.ubw, "lbg": tr.lbg, "ubg": tr.ubg}
    x0 = ref._shifted(sol, tr, 0.0, jumped)["x0"]
    from_primal = ref._run(jumped, tr, {**bounds, "x0": x0}, "cold")
    assert out.jerk_now_mps3 == from_primal.jerk_now_mps3
    assert out.iterations == from_primal.iterations + 1  # the SQP step, then IPOPT's


def test_real_time_iterations_give_the_same_plans_every_time(receding):
    """Bounded by steps, not time: a fresh planner on the same warm starts gives the same numbers."""
    again = Planner(PlannerOptions(solver="rti"))
    for (prev, _), (sol, _) in itertools.pairwise(receding[3:9]):
        repeat = again.solve(sol.problem, warm_start=prev, shift_m=follow(prev)[0])
        assert repeat.jerk_now_mps3 == sol.jerk_now_mps3
        np.testing.assert_array_equal(repeat.w, sol.w)


def test_the_stage_structure_covers_every_variable_and_constraint():
    tr = Transcription(20, 2.0, PlannerOptions())
    st = tr.stages
    assert st["N"] == 20 and len(st["nx"]) == len(st["nu"]) == len(st["ng"]) == 21
    assert sum(st["nx"]) + sum(st["nu"]) == tr.n_w
    assert sum(st["nx"][1:]) + sum(st["ng"]) == tr.lbg.size
    assert st["nu"][-1] == 0  # the last stage holds the terminal set alone


def test_rti_options_are_checked():
    with pytest.raises(InputError, match="rti_steps"):
        PlannerOptions(solver="rti", rti_steps=0)
