"""The paper's studies on the case-study road (§IV-C), each a command and a figure.

    python benchmarks/studies.py ablation   # 500 m, with/without slope, with/without roll lane limits
    python benchmarks/studies.py horizon    # horizons 50, 100, 200, 500 m
    python benchmarks/studies.py            # both

Figures and tables go to benchmarks/results/ (study_ablation.png/.json, study_horizon.png/.json).
"""

from __future__ import annotations

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from _common import RESULTS, machine, write_result
from curveguard.planning import Planner, PlannerOptions, PlanProblem
from curveguard.report.plots import plan_figure, save_figure
from curveguard.sim.roads import case_study
from curveguard.warning import WarningConfig, assess


def lane_taken_at_apex(sol) -> tuple[float, float]:
    """Roll at the first apex (rad) and the lane width the rider's head takes there (m)."""
    phi = sol.state("roll")
    k = int(np.argmax(phi))
    return float(phi[k]), float(phi[k] * sol.problem.vehicle.rider_height)


def ablation(speed_kmh: float = 80.0) -> dict:
    road, state = case_study(speed_kmh)
    problem = PlanProblem(road, state)
    variants = {
        "full model": PlannerOptions(),
        "no slope": PlannerOptions(slope=False),
        "no roll lane limits": PlannerOptions(roll_lane_limits=False),
        "neither": PlannerOptions(slope=False, roll_lane_limits=False),
    }
    sols = {name: Planner(opts).solve(problem) for name, opts in variants.items()}
    rows = []
    for name, sol in sols.items():
        phi, taken = lane_taken_at_apex(sol)
        rows.append({
            "variant": name, "status": sol.status, "jerk_now": sol.jerk_now_mps3, "level": str(assess(sol, WarningConfig())),
            "objective": sol.objective, "travel_time_s": sol.travel_time_s,
            "apex_roll_deg": math.degrees(phi), "lane_taken_at_apex_m": taken,
            "apex_n_m": float(sol.state("n")[int(np.argmax(sol.state("roll")))]),
        })  # fmt: skip
    full = sols.pop("full model")
    fig = plan_figure(full, title=f"case study {speed_kmh:.0f} km/h, ablations", others=sols)
    save_figure(fig, RESULTS / "study_ablation.png")
    print(
        "| variant | status | j_x*(0) (m/s³) | level | objective | apex roll (°) | lane taken by roll at apex (m) | n at apex (m) |"
    )
    print("| --- | --- | ---: | --- | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(
            f"| {r['variant']} | {r['status']} | {r['jerk_now']:+.3f} | {r['level']} | {r['objective']:.2f} | "
            f"{r['apex_roll_deg']:.1f} | {r['lane_taken_at_apex_m']:.2f} | {r['apex_n_m']:.2f} |"
        )
    return {"speed_kmh": speed_kmh, "rows": rows}


def horizon(speed_kmh: float = 80.0, horizons: tuple[int, ...] = (50, 100, 200, 500)) -> dict:
    road, state = case_study(speed_kmh)
    planner = Planner()
    sols = {h: planner.solve(PlanProblem(road.ahead(0, h, 1.0), state)) for h in horizons}
    fig, (ax_u, ax_j) = plt.subplots(2, 1, figsize=(9, 7), constrained_layout=True)
    for h, sol in sols.items():
        ax_u.plot(
            sol.s_m,
            sol.state("speed") * 3.6,
            label=f"{h} m: j_x*(0) = {sol.jerk_now_mps3:+.2f} ({assess(sol, WarningConfig())})",
        )
        ax_j.plot(sol.s_m[:-1], sol.inputs[:, 0], label=f"{h} m")
    ax_u.plot(road.s_m, road.speed_limit_mps * 3.6, "k--", lw=1, label="limit")
    ax_u.set_ylabel("speed (km/h)")
    ax_j.axhline(-0.1, color="#f9a825", ls="--")
    ax_j.axhline(-0.5, color="#c62828", ls="--")
    ax_j.set_ylabel("jerk j_x (m/s³)")
    ax_j.set_xlabel("s (m)")
    for ax in (ax_u, ax_j):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"case study {speed_kmh:.0f} km/h: horizon study")
    save_figure(fig, RESULTS / "study_horizon.png")
    rows = [
        {
            "horizon_m": h,
            "status": s.status,
            "jerk_now": s.jerk_now_mps3,
            "level": str(assess(s, WarningConfig())),
            "solve_s": s.solve_time_s,
        }
        for h, s in sols.items()
    ]
    print("| horizon (m) | status | j_x*(0) (m/s³) | level | cold solve (s) |")
    print("| ---: | --- | ---: | --- | ---: |")
    for r in rows:
        print(
            f"| {r['horizon_m']} | {r['status']} | {r['jerk_now']:+.3f} | {r['level']} | {r['solve_s']:.3f} |"
        )
    return {"speed_kmh": speed_kmh, "rows": rows}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", choices=("ablation", "horizon", "all"), default="all")
    args = ap.parse_args()
    print(f"machine: {machine()}\n")
    if args.study in ("ablation", "all"):
        write_result("study_ablation", {"machine": machine(), **ablation()})
        print()
    if args.study in ("horizon", "all"):
        write_result("study_horizon", {"machine": machine(), **horizon()})
    print(f"\nfigures and tables in {RESULTS}")


if __name__ == "__main__":
    main()
