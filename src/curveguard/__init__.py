"""curveguard: a curve warning system for motorcycles.

Public surface: the road profile, the parameters, the planner, the warning and the errors. Everything
else lives in sub-packages (``curveguard.road``, ``curveguard.planning``, …) and the ``curveguard``
command line. Each name is imported on first use, so that a command which needs no planner (``match``,
``profile``) does not load CasADi.
"""

from curveguard._lazy import lazy_exports

__version__ = "0.1.0"

_WHERE = {
    "CostWeights": "params",
    "CurveguardError": "errors",
    "Level": "warning",
    "PlanProblem": "planning",
    "PlanSolution": "planning",
    "Planner": "planning",
    "PlannerOptions": "planning",
    "RiderState": "planning",
    "RoadProfile": "road",
    "Vehicle": "params",
    "WarningConfig": "warning",
    "WarningThresholds": "params",
}
__all__ = [*sorted(_WHERE), "__version__"]
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
