"""curveguard: a curve warning system for motorcycles.

Public surface: the road profile, the parameters, the planner, the warning and the errors. Everything
else lives in sub-packages (``curveguard.road``, ``curveguard.planning``, …) and the ``curveguard``
command line.
"""

from curveguard.errors import CurveguardError
from curveguard.params import CostWeights, Vehicle, WarningThresholds
from curveguard.planning import (
    Planner,
    PlannerOptions,
    PlanProblem,
    PlanSolution,
    RiderState,
)
from curveguard.road import RoadProfile
from curveguard.warning import Level, WarningConfig

__version__ = "0.1.0"

__all__ = [
    "CostWeights",
    "CurveguardError",
    "Level",
    "PlanProblem",
    "PlanSolution",
    "Planner",
    "PlannerOptions",
    "RiderState",
    "RoadProfile",
    "Vehicle",
    "WarningConfig",
    "WarningThresholds",
    "__version__",
]
