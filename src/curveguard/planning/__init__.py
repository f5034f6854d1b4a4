"""The curve planner: motorcycle model, optimal control problem, solver and how a solve ended.
The warning levels a plan gives are :mod:`curveguard.warning`'s. Imported on first use (CasADi is
loaded with the problem, not with the package, so that the solver registry is cheap to consult)."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "PlannerOptions": "ocp",
    "PlanProblem": "ocp",
    "RiderState": "ocp",
    "Planner": "solver",
    "PlanSolution": "solver",
    "SolveStatus": "status",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
