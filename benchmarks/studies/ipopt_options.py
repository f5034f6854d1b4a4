"""What IPOPT's options cost the planner's cold solve: each variant against the default, side by side.

The default full solve is IPOPT with MUMPS, ``tol`` 1e-8, the adaptive barrier
(``mu_strategy adaptive``) and IPOPT's gradient-based NLP scaling. Each variant changes one option
through ``PlannerOptions.extra`` (the full solves' own options) and solves the same cold problems:
the paper's case study at 80 and 100 km/h and procedural country roads (``random_road``, seeds
31–41, a start at a random point at its speed limit), 500 m ahead at ds 1 m. Per variant: the
iterations and solve times (median over problems, each the best of ``--repeats``), their ratio to
the default's, and how far its plans lie from the default's (largest |Δ j_x*(0)|, m/s³, and largest
|Δ speed|, m/s, over the problems).

    python benchmarks/studies/ipopt_options.py [--repeats 3] [--horizon 500] [--out study_ipopt_options]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules
from _common import machine, write_result
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.sim.roads import case_study, random_road

VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "tol 1e-6": {"ipopt.tol": 1e-6},
    "monotone barrier": {"ipopt.mu_strategy": "monotone"},
    "no NLP scaling": {"ipopt.nlp_scaling_method": "none"},
    "bound push 1e-6": {"ipopt.bound_push": 1e-6, "ipopt.bound_frac": 1e-6},
    "MUMPS pivtol 1e-8": {"ipopt.mumps_pivtol": 1e-8},
}


def problems(horizon_m: float) -> list[PlanProblem]:
    out = []
    for kmh in (80.0, 100.0):
        road, state = case_study(kmh)
        out.append(PlanProblem(road.ahead(0.0, horizon_m, 1.0, pad=True), state))
    for seed in range(31, 42):
        road = random_road(3000.0, seed=seed)
        s0 = float(np.random.default_rng(seed).uniform(0.0, 2000.0))
        speed = float(np.interp(s0, road.s_m, road.speed_limit_mps))
        out.append(PlanProblem(road.ahead(s0, horizon_m, 1.0, pad=True), RiderState(n=1.75, speed=speed)))
    return out


def run(extra: dict[str, Any], cases: list[PlanProblem], repeats: int) -> list[dict[str, Any]]:
    planner = Planner(PlannerOptions(extra=extra))
    rows = []
    for problem in cases:
        sols = [planner.solve(problem) for _ in range(repeats)]
        best = min(sols, key=lambda s: s.solve_time_s)
        rows.append({
            "ms": 1e3 * best.solve_time_s, "iterations": best.iterations, "status": str(best.status),
            "jerk": best.jerk_now_mps3, "speed": best.state("speed"),
        })  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--horizon", type=float, default=500.0)
    ap.add_argument("--out", default="study_ipopt_options")
    args = ap.parse_args()
    cases = problems(args.horizon)
    runs = {name: run(extra, cases, args.repeats) for name, extra in VARIANTS.items()}
    base = runs["default"]
    table = {}
    for name, rows in runs.items():
        ms = np.array([r["ms"] for r in rows])
        ratio = ms / np.array([r["ms"] for r in base])
        table[name] = {
            "options": VARIANTS[name],
            "iterations_median": float(np.median([r["iterations"] for r in rows])),
            "ms_median": float(np.median(ms)),
            "time_ratio_median": float(np.median(ratio)),
            "unsolved": sum(r["status"] not in ("optimal", "acceptable") for r in rows),
            "jerk_gap_max_mps3": max(abs(r["jerk"] - b["jerk"]) for r, b in zip(rows, base, strict=True)),
            "speed_gap_max_mps": max(float(np.abs(r["speed"] - b["speed"]).max()) for r, b in zip(rows, base, strict=True)),
        }  # fmt: skip
        t = table[name]
        print(f"{name}: {t['iterations_median']:.0f} it, {t['ms_median']:.0f} ms, ×{t['time_ratio_median']:.2f}, "
              f"unsolved {t['unsolved']}, |Δj| ≤ {t['jerk_gap_max_mps3']:.2g}, |Δu| ≤ {t['speed_gap_max_mps']:.2g}")  # fmt: skip
    result = {"machine": machine(), "horizon_m": args.horizon, "problems": len(cases), "repeats": args.repeats,
              "variants": table}  # fmt: skip
    print(write_result(args.out, result))


if __name__ == "__main__":
    main()
