"""Which QP solver for a real-time iteration, and where a warm IPOPT re-solve spends its time.

Along a 10 Hz receding-horizon loop (a procedural road, 200 m ahead, ds 1 m, the rider following
converged IPOPT plans), the QP of the first SQP step from each shifted plan — the exact Hessian of the
Lagrangian, the constraint Jacobian and the objective gradient at the warm start — is solved by
HPIPM (which reads the stage structure; CasADi's wheel builds it on BLASFEO's generic target, no AVX
kernels) and by PIQP (sparse); the same problems' warm IPOPT solves are split into function
evaluations and IPOPT's own work (the linear algebra).

    python benchmarks/studies/rti_qp_solvers.py [--plans 20] [--seed 9] [--out study_rti_qp]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules
from _common import machine, write_result
from bench_planner import advance
from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.sim.roads import random_road

QP_OPTIONS = {
    "hpipm": lambda tr: {**tr.stages, "hpipm": {"mode": "robust", "iter_max": 200}},
    "piqp": lambda tr: {},
}


def qp_functions(tr):
    """The QP data of an SQP step at (w, p, λ_g): Hessian of the Lagrangian, Jacobian, g, ∇f."""
    w, p = tr.nlp["x"], tr.nlp["p"]
    lam = ca.SX.sym("lam", tr.nlp["g"].numel())
    hess = ca.hessian(tr.nlp["f"] + ca.dot(lam, tr.nlp["g"]), w)[0]
    return ca.Function(
        "qp", [w, p, lam], [hess, ca.jacobian(tr.nlp["g"], w), tr.nlp["g"], ca.gradient(tr.nlp["f"], w)]
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", type=int, default=20)
    ap.add_argument("--seed", type=int, default=9)
    ap.add_argument("--out", default="study_rti_qp")
    args = ap.parse_args()
    road = random_road(3000, seed=args.seed)
    planner = Planner(PlannerOptions())
    tr = planner.transcription(200, 1.0)
    f_qp = qp_functions(tr)
    solvers: dict[str, ca.Function] = {}
    rec: dict[str, list] = {name: [] for name in QP_OPTIONS} | {"hpipm_iterations": [], "gap": []}
    ipopt: dict[str, list] = {"total": [], "functions": [], "iterations": []}
    state, s, shift, prev = RiderState(n=1.75, speed=float(road.speed_limit_mps[0])), 0.0, 0.0, None
    for k in range(args.plans + 1):
        problem = PlanProblem(road.ahead(s, 200, 1.0, pad=True), state)
        if prev is not None:
            warm = planner._shifted(prev, tr, shift, problem)
            p = tr.parameters(problem)
            hess, jac, g, grad = f_qp(warm["x0"], p, warm["lam_g0"])
            bounds = {
                "lbx": tr.lbw - warm["x0"], "ubx": tr.ubw - warm["x0"],
                "lba": tr.lbg - np.asarray(g).ravel(), "uba": tr.ubg - np.asarray(g).ravel(),
            }  # fmt: skip
            steps = {}
            for name, opts in QP_OPTIONS.items():
                if name not in solvers:
                    sp = {"h": hess.sparsity(), "a": jac.sparsity()}
                    solvers[name] = ca.conic(name, name, sp, {**opts(tr), "error_on_fail": False})
                t0 = time.perf_counter()
                out = solvers[name](h=hess, g=grad, a=jac, **bounds)
                rec[name].append(time.perf_counter() - t0)
                steps[name] = np.asarray(out["x"]).ravel()
            rec["hpipm_iterations"].append(int(solvers["hpipm"].stats().get("iter_count", -1)))
            rec["gap"].append(float(np.max(np.abs(steps["hpipm"] - steps["piqp"]))))
        sol = planner.solve(problem, warm_start=prev, shift_m=shift)
        if prev is not None:
            stats = tr.solver("warm").stats()
            ipopt["total"].append(sol.solve_time_s)
            ipopt["functions"].append(sum(v for key, v in stats.items() if key.startswith("t_wall_nlp")))
            ipopt["iterations"].append(sol.iterations)
        shift, state = advance(sol, 0.1)
        s, prev = s + shift, sol
        print(f"plan {k}/{args.plans}", end="\r", flush=True)

    def ms(values: list[float]) -> float:
        return 1000 * float(np.median(values))

    result = {
        "machine": machine(), "plans": args.plans, "seed": args.seed, "horizon_m": 200, "ds_m": 1.0,
        "hpipm_median_ms": ms(rec["hpipm"]), "piqp_median_ms": ms(rec["piqp"]),
        "hpipm_iterations_median": float(np.median(rec["hpipm_iterations"])),
        "step_difference_max": max(rec["gap"]),
        "ipopt_warm_median_ms": ms(ipopt["total"]), "ipopt_functions_median_ms": ms(ipopt["functions"]),
        "ipopt_iterations_median": float(np.median(ipopt["iterations"])),
    }  # fmt: skip
    path = write_result(args.out, result)
    print(f"\nmachine: {result['machine']}\n")
    print("| QP solver | median (ms) | iterations |\n| --- | ---: | ---: |")
    print(
        f"| HPIPM (generic BLASFEO) | {result['hpipm_median_ms']:.1f} | {result['hpipm_iterations_median']:.0f} |"
    )
    print(f"| PIQP | {result['piqp_median_ms']:.1f} | – |")
    print(f"\nlargest difference between the two steps: {result['step_difference_max']:.1e}")
    own = result["ipopt_warm_median_ms"] - result["ipopt_functions_median_ms"]
    print(
        f"warm IPOPT: {result['ipopt_warm_median_ms']:.1f} ms median, {result['ipopt_iterations_median']:.0f} "
        f"iterations; function evaluations {result['ipopt_functions_median_ms']:.1f} ms, IPOPT's own {own:.1f} ms"
    )
    print(f"written to {path}")


if __name__ == "__main__":
    main()
