"""How a solve ended, in one vocabulary whatever the solver: :class:`SolveStatus`.

The warning rule (:mod:`curveguard.warning.rule`) reads only this enum, never a solver's own words;
each solver backend (:mod:`curveguard.planning.backends`) maps its own return status onto it.
"""

from __future__ import annotations

from enum import StrEnum


class SolveStatus(StrEnum):
    """How a solve ended, in one vocabulary whatever the solver."""

    OPTIMAL = "optimal"
    """Converged to the requested tolerance."""
    ACCEPTABLE = "acceptable"
    """Converged to a looser tolerance — IPOPT's "acceptable" level, or a real-time iteration's
    residual bound (``PlannerOptions.rti_tol``): a plan, judged as an optimal one."""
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
