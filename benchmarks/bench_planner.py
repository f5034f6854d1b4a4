"""Planner speed: build time, cold solve against horizon, IPOPT against FATROP, and a receding-horizon
run at 10 Hz along a 5 km road with warm starts (median and 99th percentile solve times).

    python benchmarks/bench_planner.py [--quick] [--road-km 5] [--horizon 200]

Writes benchmarks/results/planner.json and prints Markdown tables (copied into BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from rich.progress import track

from _common import machine, percentile_ms, write_result
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.planning.solver import PlanSolution
from curveguard.sim.roads import case_study, random_road
from curveguard.warning import WarningConfig, assess


def horizon_table(horizons: list[int], repeats: int) -> list[dict]:
    road, state = case_study(80.0)
    long_road = road.ahead(0, 500, 1.0)
    rows = []
    for solver in ("ipopt", "fatrop"):
        for h in horizons:
            planner = Planner(PlannerOptions(solver=solver))  # fresh: build time measured alone
            build = planner.build(h, 1.0)
            problem = PlanProblem(long_road.ahead(0, h, 1.0), state)
            times, sol = [], None
            for _ in range(repeats):
                sol = planner.solve(problem)
                times.append(sol.solve_time_s)
            assert sol is not None
            rows.append({
                "solver": solver, "horizon_m": h, "build_s": build,
                "cold_median_s": statistics.median(times), "iterations": sol.iterations,
                "status": sol.status, "jerk_now": sol.jerk_now_mps3,
            })  # fmt: skip
    return rows


def advance(sol: PlanSolution, dt_s: float) -> tuple[float, RiderState]:
    """Where the rider is after ``dt_s`` seconds if they follow the plan: distance and state."""
    x = sol.states
    seg_t = (
        sol.problem.ds_m * (1 - x[:-1, 0] * sol.problem.road.curvature[:-1]) / (x[:-1, 3] * np.cos(x[:-1, 1]))
    )
    t = np.concatenate([[0.0], np.cumsum(seg_t)])
    d = float(np.interp(dt_s, t, sol.s_m))
    state = RiderState(*[float(np.interp(d, sol.s_m, col)) for col in x.T])
    return d, state


def receding(road_km: float, horizon_m: int, solver: str, cold_every: int, seed: int = 7) -> dict:
    road = random_road(road_km * 1000, seed=seed)
    planner = Planner(PlannerOptions(solver=solver))
    build = planner.build(horizon_m, 1.0) + (
        planner.build(horizon_m, 1.0, "warm") if solver == "ipopt" else 0.0
    )
    s_now, state = 0.0, RiderState(n=1.75, speed=float(road.speed_limit_mps[0]))
    prev: PlanSolution | None = None
    shift = 0.0
    warm_t, warm_it, cold_t, cold_it, statuses, levels = [], [], [], [], [], []
    n_steps = 0
    end = road.s_m[-1] - 1.0
    with_progress = track(range(10**9), description=f"receding {solver}", total=None, transient=True)
    for _ in with_progress:
        if s_now >= end:
            break
        problem = PlanProblem(road.ahead(s_now, horizon_m, 1.0, pad=True), state)
        sol = planner.solve(problem, warm_start=prev, shift_m=shift)
        warm_t.append(sol.solve_time_s)
        warm_it.append(sol.iterations)
        statuses.append(sol.status)
        levels.append(str(assess(sol, WarningConfig())))
        if cold_every and n_steps % cold_every == 0:
            cold = planner.solve(problem)
            cold_t.append(cold.solve_time_s)
            cold_it.append(cold.iterations)
        n_steps += 1
        shift, state = advance(sol, 0.1)
        s_now += shift
        prev = sol
    return {
        "solver": solver, "road_km": road_km, "horizon_m": horizon_m, "steps": n_steps, "build_s": build,
        "warm_median_ms": percentile_ms(warm_t, 50), "warm_p99_ms": percentile_ms(warm_t, 99),
        "warm_max_ms": percentile_ms(warm_t, 100), "warm_iterations_median": float(np.median(warm_it)),
        "cold_median_ms": percentile_ms(cold_t, 50) if cold_t else None,
        "cold_iterations_median": float(np.median(cold_it)) if cold_it else None,
        "optimal_fraction": statuses.count("optimal") / len(statuses),
        "levels": {lv: levels.count(lv) for lv in ("safe", "caution", "danger")},
        "real_time_factor_p99": 100.0 / percentile_ms(warm_t, 99),
    }  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a 1 km road")
    ap.add_argument("--road-km", type=float, default=5.0)
    ap.add_argument("--horizon", type=int, default=200)
    args = ap.parse_args()
    repeats = 2 if args.quick else 5
    road_km = 1.0 if args.quick else args.road_km
    t0 = time.perf_counter()
    rows = horizon_table([50, 100, 200, 500], repeats)
    loops = [receding(road_km, args.horizon, s, cold_every=25) for s in ("ipopt", "fatrop")]
    result = {"machine": machine(), "horizons": rows, "receding": loops, "wall_s": time.perf_counter() - t0}
    path = write_result("planner", result)

    print(f"\nmachine: {result['machine']}\n")
    print(
        "| solver | horizon (m) | build (s) | cold solve, median (s) | iterations | status | j_x*(0) (m/s³) |"
    )
    print("| --- | ---: | ---: | ---: | ---: | --- | ---: |")
    for r in rows:
        print(
            f"| {r['solver']} | {r['horizon_m']} | {r['build_s']:.2f} | {r['cold_median_s']:.3f} | "
            f"{r['iterations']} | {r['status']} | {r['jerk_now']:+.3f} |"
        )
    print(
        "\n| solver | road | horizon | steps | warm median (ms) | warm p99 (ms) | warm max (ms) | warm iters | cold median (ms) | cold iters | optimal | levels s/c/d |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for r in loops:
        lv = r["levels"]
        print(
            f"| {r['solver']} | {r['road_km']:g} km | {r['horizon_m']} m | {r['steps']} | {r['warm_median_ms']:.1f} | "
            f"{r['warm_p99_ms']:.1f} | {r['warm_max_ms']:.1f} | {r['warm_iterations_median']:.0f} | "
            f"{r['cold_median_ms']:.1f} | {r['cold_iterations_median']:.0f} | "
            f"{r['optimal_fraction']:.1%} | "
            f"{lv['safe']}/{lv['caution']}/{lv['danger']} |"
        )
    print(f"\nwritten to {path}")


if __name__ == "__main__":
    main()
