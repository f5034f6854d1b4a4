"""Real-time iteration (RTI): a few SQP steps from the shifted previous plan, each QP solved by PIQP.

The scheme of Diehl, Bock and Schlöder ("A real-time iteration scheme for nonlinear optimization in
optimal feedback control", SIAM J. Control Optim. 43(5), 2005): in a receding-horizon loop the
previous solution, shifted along the road, is close to the new optimum, so one Newton-type (SQP) step
from it tracks the optimum, and the next period's step goes on from there. Here the step is CasADi's
``sqpmethod`` with the exact Hessian of the Lagrangian, not convexified (a step whose QP fails ends
unsolved, and the full solve follows); nothing here reimplements it.

A warm start takes at most ``PlannerOptions.rti_steps`` SQP steps (mode ``step``) and is a plan only
when the iteration's own residual — the largest constraint violation and the largest gradient of the
Lagrangian, CasADi's ``inf_pr`` and ``inf_du`` — is then below ``PlannerOptions.rti_tol``; otherwise
the planner makes a full solve: IPOPT from the shifted plan's primal alone, with a cold start's
options (barrier, bound push, tolerance): where the step's residual stays high the shifted plan is
far from the optimum, and IPOPT's warm start from it (duals, a small barrier) takes more iterations
than this (``benchmarks/studies/rti_fallback_start.py``). The first plan, and any without a solved
one before it on the same grid, is a full cold IPOPT solve. A jump of the state shows as such a residual.

The QP solver is PIQP (Schwan, Jiang, Kuhn and Jones, "PIQP: a proximal interior-point quadratic
programming solver", IEEE CDC 2023), sparse, in CasADi's wheel. HPIPM, which reads the stage
structure, is in the wheel too, but its BLASFEO there is the generic (non-AVX) build: on these QPs it
took 1.7× PIQP's time (``benchmarks/studies/rti_qp_solvers.py``, ``docs/notes/real-time-iterations.md``).

>>> RTI.status({"return_status": "Solve_Succeeded"}, "step")
<SolveStatus.ACCEPTABLE: 'acceptable'>
>>> RTI.status({"return_status": "Maximum_Iterations_Exceeded"}, "step")
<SolveStatus.ITERATION_LIMIT: 'iteration limit'>
>>> RTI.status({"return_status": "Solve_Succeeded"}, "warm")
<SolveStatus.OPTIMAL: 'optimal'>
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from curveguard.planning.backends.ipopt import IPOPT
from curveguard.planning.status import SolveStatus

if TYPE_CHECKING:
    from curveguard.planning.backends.base import Mode
    from curveguard.planning.ocp import PlannerOptions, Transcription

QP_SOLVER = "piqp"
"""The QP solver of each SQP step (a CasADi ``conic`` plugin)."""


@dataclass(frozen=True)
class Rti:
    name: str = "rti"
    warm_duals: bool = True
    native_stdout: bool = False
    steps: bool = True

    def check(self, options: PlannerOptions) -> None:
        """Every option is honoured: a deadline bounds the full solves (IPOPT); the steps are
        bounded by ``rti_steps``."""

    def plugin(self, mode: Mode) -> str:
        return "sqpmethod" if mode == "step" else IPOPT.plugin(mode)

    def nlp_options(self, tr: Transcription, mode: Mode) -> dict[str, Any]:
        if mode != "step":
            return IPOPT.nlp_options(tr, mode)
        o = tr.options
        return {
            "qpsol": QP_SOLVER,
            "qpsol_options": {"error_on_fail": False},
            "hessian_approximation": "exact",
            "convexify_strategy": "none",
            "max_iter": o.rti_steps,
            "tol_pr": o.rti_tol,
            "tol_du": o.rti_tol,
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "print_time": False,
            "error_on_fail": False,
        }

    def status(self, stats: dict[str, Any], mode: Mode) -> SolveStatus:
        if mode != "step":
            return IPOPT.status(stats, mode)
        if stats.get("return_status") == "Solve_Succeeded":
            return SolveStatus.ACCEPTABLE  # converged to rti_tol, looser than a full solve's tol
        if stats.get("return_status") == "Maximum_Iterations_Exceeded":
            return SolveStatus.ITERATION_LIMIT
        return SolveStatus.FAILED


RTI = Rti()
