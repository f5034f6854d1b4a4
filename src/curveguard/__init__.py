"""curveguard: a curve warning system for motorcycles.

Public surface: the road profile, the parameters, the planner, the warning and the errors. Everything
else lives in sub-packages (``curveguard.road``, ``curveguard.planning``, …) and the ``curveguard``
command line. Each name is imported on first use, so that a command which needs no planner (``match``,
``profile``) does not load CasADi.
"""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.errors import CurveguardError as CurveguardError
    from curveguard.params import CostWeights as CostWeights
    from curveguard.params import Vehicle as Vehicle
    from curveguard.params import WarningThresholds as WarningThresholds
    from curveguard.planning import Planner as Planner
    from curveguard.planning import PlannerOptions as PlannerOptions
    from curveguard.planning import PlanProblem as PlanProblem
    from curveguard.planning import PlanSolution as PlanSolution
    from curveguard.planning import RiderState as RiderState
    from curveguard.road import RoadProfile as RoadProfile
    from curveguard.warning import Level as Level
    from curveguard.warning import WarningConfig as WarningConfig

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
