"""Shared fixtures: planners (built once per session), small synthetic roads, the case study."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from curveguard.planning import Planner, PlannerOptions, PlanProblem, RiderState
from curveguard.road import RoadProfile
from curveguard.sim.roads import case_study

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def uniform_road(
    n_steps: int,
    ds: float = 1.0,
    curvature: float | np.ndarray = 0.0,
    grade: float | np.ndarray = 0.0,
    width: float = 3.5,
    limit: float = 20.0,
) -> RoadProfile:
    """A road of ``n_steps`` steps with constant (or given) attributes."""
    full = np.ones(n_steps + 1)
    return RoadProfile.uniform(ds, curvature * full, grade * full, width * full, limit * full)


@pytest.fixture(scope="session")
def planner() -> Planner:
    """The default planner (IPOPT); its NLPs are built once per grid for the whole session."""
    return Planner()


@pytest.fixture(scope="session")
def planner_flat() -> Planner:
    """The planner without slope (the paper's ablation)."""
    return Planner(PlannerOptions(slope=False))


@pytest.fixture(scope="session")
def case80(planner: Planner):
    """The case study at 80 km/h, solved once."""
    road, state = case_study(80.0)
    return planner.solve(PlanProblem(road, state))


@pytest.fixture()
def scenario_80() -> dict:
    return json.loads((EXAMPLES / "case_study_80kmh.json").read_text())


__all__ = ["EXAMPLES", "ROOT", "RiderState", "uniform_road"]
