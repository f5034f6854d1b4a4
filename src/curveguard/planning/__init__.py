"""The curve planner: motorcycle model, optimal control problem, solver and how a solve ended.
The warning levels a plan gives are :mod:`curveguard.warning`'s."""

from curveguard.planning.ocp import PlannerOptions, PlanProblem, RiderState
from curveguard.planning.solver import Planner, PlanSolution
from curveguard.planning.status import SolveStatus

__all__ = [
    "PlanProblem",
    "PlanSolution",
    "Planner",
    "PlannerOptions",
    "RiderState",
    "SolveStatus",
]
