"""The curve planner: motorcycle model, optimal control problem, solver and how a solve ended.
The warning levels a plan gives are :mod:`curveguard.warning`'s. Imported on first use (CasADi is
loaded with the problem, not with the package, so that the solver registry is cheap to consult)."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.planning.ocp import PlannerOptions as PlannerOptions
    from curveguard.planning.ocp import PlanProblem as PlanProblem
    from curveguard.planning.ocp import RiderState as RiderState
    from curveguard.planning.solver import Planner as Planner
    from curveguard.planning.solver import PlanSolution as PlanSolution
    from curveguard.planning.status import SolveStatus as SolveStatus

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
