"""The curve planner: motorcycle model, optimal control problem, solver and warning levels."""

from curveguard.planning.ocp import PlannerOptions, PlanProblem, RiderState
from curveguard.planning.solver import Planner, PlanSolution
from curveguard.planning.warning import Level, classify

__all__ = [
    "Level",
    "PlanProblem",
    "PlanSolution",
    "Planner",
    "PlannerOptions",
    "RiderState",
    "classify",
]
