"""Planner modes side by side: real-time iterations (``rti``) against warm IPOPT re-solves (``ipopt``)
on the same problems of 10 Hz receding-horizon loops, every plan compared with the converged plan of
its problem (a cold IPOPT solve to 1e-8).

The rider follows the ``rti`` plans (the mode under test); IPOPT re-solves the same problems from its
own previous solutions. For each mode and grid: solve time (median, p99, max), iterations, the full
solves the real-time iteration fell back to, the share of plans whose j_x*(0) lies within 0.02 m/s³
of the converged value, and every plan whose warning level differs from the converged plan's.

    python benchmarks/bench_rti.py [--road-km 1] [--seeds 7,8] [--grids 200x1,500x1,300x2]

Writes benchmarks/results/planner_modes.json; ``python benchmarks/check_documents.py --print
planner_modes`` prints its table for BENCHMARKS.md.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from rich.progress import Progress

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, percentile_ms, write_result
from bench_planner import advance
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.planning.solver import PlanSolution
from curveguard.sim.roads import random_road
from curveguard.warning import WarningConfig, assess

JERK_AGREEMENT_MPS3 = 0.02
"""The issue's bound on |j_x*(0) − converged j_x*(0)|."""


def level(sol: PlanSolution) -> str:
    return str(assess(sol, WarningConfig()))


def loop(road_km: float, seed: int, horizon_m: float, ds_m: float, progress: Progress) -> dict:
    road = random_road(road_km * 1000 + horizon_m, seed=seed)
    planners = {"rti": Planner(PlannerOptions(solver="rti")), "ipopt": Planner(PlannerOptions())}
    reference = Planner(PlannerOptions())
    n = round(horizon_m / ds_m)
    for name, planner in planners.items():  # built before the clock runs
        for mode in ("cold", "warm", "step") if name == "rti" else ("cold", "warm"):
            planner.build(n, ds_m, mode)  # type: ignore[arg-type]
    state = RiderState(n=1.75, speed=float(road.speed_limit_mps[0]))
    prev: dict[str, PlanSolution | None] = dict.fromkeys(planners)
    s_now, shift = 0.0, 0.0
    rec: dict[str, dict[str, list]] = {m: {"ms": [], "it": [], "gap": [], "full": []} for m in planners}
    differ: list[dict] = []
    task = progress.add_task(f"seed {seed}, {horizon_m:g} m / {ds_m:g} m", total=road_km * 1000)
    while s_now < road_km * 1000:
        problem = PlanProblem(road.ahead(s_now, horizon_m, ds_m, pad=True), state)
        ref = reference.solve(problem)
        sols = {m: p.solve(problem, warm_start=prev[m], shift_m=shift) for m, p in planners.items()}
        for m, sol in sols.items():
            if prev[m] is not None:  # the first plan of a loop is a cold solve in every mode
                rec[m]["ms"].append(sol.solve_time_s)
                rec[m]["it"].append(sol.iterations)
                rec[m]["full"].append("then a full solve" in sol.solver_status)
            rec[m]["gap"].append(abs(sol.jerk_now_mps3 - ref.jerk_now_mps3))
            if level(sol) != level(ref):
                differ.append({
                    "mode": m, "s_m": s_now, "level": level(sol), "converged_level": level(ref),
                    "jerk_now": sol.jerk_now_mps3, "converged_jerk_now": ref.jerk_now_mps3,
                    "status": str(sol.status), "converged_status": str(ref.status),
                })  # fmt: skip
        prev = dict(sols)
        shift, state = advance(sols["rti"], 0.1)
        s_now += shift
        progress.update(task, completed=min(s_now, road_km * 1000))
    rows = []
    for m, r in rec.items():
        gap = np.asarray(r["gap"])
        rows.append({
            "mode": m, "seed": seed, "horizon_m": horizon_m, "ds_m": ds_m, "plans": len(r["gap"]),
            "median_ms": percentile_ms(r["ms"], 50), "p99_ms": percentile_ms(r["ms"], 99),
            "max_ms": percentile_ms(r["ms"], 100), "iterations_median": float(np.median(r["it"])),
            "full_solves": int(np.sum(r["full"])),
            "jerk_within_share": float(np.mean(gap <= JERK_AGREEMENT_MPS3)),
            "jerk_gap_max": float(gap.max()), "jerk_gap_p99": float(np.percentile(gap, 99)),
            "level_differences": sum(d["mode"] == m for d in differ),
        })  # fmt: skip
    return {"rows": rows, "level_differences": differ}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--road-km", type=float, default=1.0)
    ap.add_argument("--seeds", default="7,8", help="random_road seeds, comma-separated")
    ap.add_argument("--grids", default="200x1,500x1,300x2", help="horizon (m) x step (m), comma-separated")
    args = ap.parse_args()
    grids = [tuple(float(v) for v in g.split("x")) for g in args.grids.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    t0 = time.perf_counter()
    runs = []
    with Progress(transient=True) as progress:
        for horizon, ds in grids:
            for seed in seeds:
                runs.append(loop(args.road_km, seed, horizon, ds, progress))
    rows = [r for run in runs for r in run["rows"]]
    result = {
        "machine": machine(), "road_km": args.road_km, "seeds": seeds, "rows": rows,
        "level_differences": [d for run in runs for d in run["level_differences"]],
        "wall_s": time.perf_counter() - t0,
    }  # fmt: skip
    path = write_result("planner_modes", result)
    print(f"written to {path}")


if __name__ == "__main__":
    main()
