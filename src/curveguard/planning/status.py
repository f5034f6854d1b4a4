"""How a solve ended, in one vocabulary whatever the solver: :class:`SolveStatus`.

The warning rule (:mod:`curveguard.warning.rule`) reads only this enum, never a solver's own words,
so a new solver needs only its mapping here. IPOPT's return statuses are those of its
``ApplicationReturnStatus`` (Ipopt's ``IpReturnCodes_inc.h``, as CasADi reports them in
``stats()["return_status"]``); FATROP reports ``success`` and a return status of its own.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any


class SolveStatus(StrEnum):
    OPTIMAL = "optimal"
    """Converged to the requested tolerance."""
    ACCEPTABLE = "acceptable"
    """Converged to IPOPT's looser "acceptable" tolerances: a plan, judged as an optimal one."""
    ITERATION_LIMIT = "iteration limit"
    """Stopped by the iteration bound (offline analyses are bounded this way only)."""
    DEADLINE = "deadline missed"
    """Stopped by the wall-clock deadline of a live solve (never offline)."""
    INFEASIBLE = "infeasible"
    """The solver found the problem locally infeasible (with soft limits: a start it cannot leave)."""
    FAILED = "failed"
    """Any other stop: restoration failed, a NaN, a step too small, an exception."""

    @property
    def solved(self) -> bool:
        """A plan to judge: optimal or acceptable.

        >>> SolveStatus.ACCEPTABLE.solved, SolveStatus.ITERATION_LIMIT.solved
        (True, False)
        """
        return self in (SolveStatus.OPTIMAL, SolveStatus.ACCEPTABLE)

    @property
    def cut_short(self) -> bool:
        """Stopped by a bound on the work, not by the problem: the plan could not be judged.

        >>> SolveStatus.DEADLINE.cut_short, SolveStatus.INFEASIBLE.cut_short
        (True, False)
        """
        return self in (SolveStatus.ITERATION_LIMIT, SolveStatus.DEADLINE)


_IPOPT = {
    "Solve_Succeeded": SolveStatus.OPTIMAL,
    "Solved_To_Acceptable_Level": SolveStatus.ACCEPTABLE,
    "Maximum_Iterations_Exceeded": SolveStatus.ITERATION_LIMIT,
    "Maximum_CpuTime_Exceeded": SolveStatus.DEADLINE,
    "Maximum_WallTime_Exceeded": SolveStatus.DEADLINE,
    "Infeasible_Problem_Detected": SolveStatus.INFEASIBLE,
}


def solve_status(solver: str, stats: dict[str, Any]) -> SolveStatus:
    """The normalised status of a CasADi ``nlpsol`` run from its ``stats()``.

    >>> solve_status("ipopt", {"return_status": "Maximum_WallTime_Exceeded"})
    <SolveStatus.DEADLINE: 'deadline missed'>
    >>> solve_status("fatrop", {"success": True, "return_status": "Success"})
    <SolveStatus.OPTIMAL: 'optimal'>
    >>> solve_status("ipopt", {"return_status": "Restoration_Failed"})
    <SolveStatus.FAILED: 'failed'>
    """
    raw = str(stats.get("return_status", ""))
    if solver == "ipopt":
        return _IPOPT.get(raw, SolveStatus.FAILED)
    if stats.get("success"):
        return SolveStatus.OPTIMAL
    if "iter" in raw.lower():
        return SolveStatus.ITERATION_LIMIT
    return SolveStatus.FAILED
