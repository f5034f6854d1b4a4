"""IPOPT with MUMPS: the default backend, and the only one that honours a wall-clock deadline.

The statuses are those of IPOPT's ``ApplicationReturnStatus`` (Ipopt's ``IpReturnCodes_inc.h``,
as CasADi reports them in ``stats()["return_status"]``).

>>> IPOPT.status({"return_status": "Maximum_WallTime_Exceeded"}, "warm")
<SolveStatus.DEADLINE: 'deadline missed'>
>>> IPOPT.status({"return_status": "Restoration_Failed"})
<SolveStatus.FAILED: 'failed'>
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from curveguard.planning.status import SolveStatus

if TYPE_CHECKING:
    from curveguard.planning.backends.base import Mode
    from curveguard.planning.ocp import PlannerOptions, Transcription

_STATUS = {
    "Solve_Succeeded": SolveStatus.OPTIMAL,
    "Solved_To_Acceptable_Level": SolveStatus.ACCEPTABLE,
    "Maximum_Iterations_Exceeded": SolveStatus.ITERATION_LIMIT,
    "Maximum_CpuTime_Exceeded": SolveStatus.DEADLINE,
    "Maximum_WallTime_Exceeded": SolveStatus.DEADLINE,
    "Infeasible_Problem_Detected": SolveStatus.INFEASIBLE,
}


@dataclass(frozen=True)
class Ipopt:
    name: str = "ipopt"
    warm_duals: bool = True
    steps: bool = False
    native_stdout: bool = False

    def check(self, options: PlannerOptions) -> None:
        """Every option is honoured."""

    def nlp_options(self, tr: Transcription, mode: Mode) -> dict[str, Any]:
        o = tr.options
        opts: dict[str, Any] = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.linear_solver": "mumps",
            "ipopt.max_iter": o.max_iter,
            "ipopt.tol": o.tol,
            "ipopt.mu_strategy": "adaptive",
        }
        if math.isfinite(o.deadline_s):
            opts["ipopt.max_wall_time"] = o.deadline_s
        if mode == "warm":
            # start close to the central path of the shifted solution: a small barrier and hardly
            # any push away from the bounds (measured in benchmarks/bench_planner.py)
            opts.update({
                "ipopt.warm_start_init_point": "yes",
                "ipopt.warm_start_bound_push": 1e-9,
                "ipopt.warm_start_slack_bound_push": 1e-9,
                "ipopt.warm_start_mult_bound_push": 1e-9,
                "ipopt.mu_init": 1e-6,
                "ipopt.mu_strategy": "monotone",
                "ipopt.tol": o.warm_tol,
            })  # fmt: skip
        return opts

    def plugin(self, mode: Mode) -> str:
        return self.name

    def status(self, stats: dict[str, Any], mode: Mode = "cold") -> SolveStatus:
        return _STATUS.get(str(stats.get("return_status", "")), SolveStatus.FAILED)


IPOPT = Ipopt()
