"""Planning scenarios: the JSON format of DESIGN §4, in and out.

A scenario holds ``ds``, ``road`` (``curvature``, ``grade``, ``width``, ``speed_limit``: N+1 samples
each at s = k·ds), ``state`` (all eight fields of :class:`~curveguard.planning.ocp.RiderState`), and
optionally partial ``vehicle``, ``weights`` and ``options`` (``slope``, ``roll_lane_limits``). Every
problem is reported as one :class:`~curveguard.errors.ScenarioError` line naming the field.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

from curveguard.errors import CurveguardError, ScenarioError
from curveguard.params import CostWeights, Vehicle
from curveguard.planning import model
from curveguard.planning.ocp import PlannerOptions, PlanProblem, RiderState
from curveguard.planning.solver import PlanSolution
from curveguard.road.profile import RoadProfile

_ROAD_KEYS = {
    "curvature": "curvature",
    "grade": "grade",
    "width": "width_m",
    "speed_limit": "speed_limit_mps",
}
_OPTION_KEYS = ("slope", "roll_lane_limits")
_TOP_KEYS = {"ds", "road", "state", "vehicle", "weights", "options", "description", "name"}


def load_scenario_file(path: str | Path) -> dict[str, Any]:
    """Read a scenario file as a JSON object (one clear error line if it is not one)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"scenario file not found: {p}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"cannot read scenario {p}: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScenarioError(f"scenario {p} is not valid JSON: {exc.msg} at line {exc.lineno}") from None
    if not isinstance(data, dict):
        raise ScenarioError(f"scenario {p} must be a JSON object, got {type(data).__name__}")
    return data


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ScenarioError(f"scenario {where} must be a finite number, got {value!r}")
    return float(value)


def parse_scenario(
    data: dict[str, Any], base: PlannerOptions = PlannerOptions()
) -> tuple[PlanProblem, PlannerOptions]:
    """The problem and planner options a scenario object describes."""
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise ScenarioError(f"scenario has unknown key(s) {', '.join(unknown)}")
    for key in ("ds", "road", "state"):
        if key not in data:
            raise ScenarioError(f"scenario is missing the required key {key!r}")
    ds = _number(data["ds"], "ds")
    if ds <= 0:
        raise ScenarioError(f"scenario ds must be positive, got {ds}")
    road = data["road"]
    if not isinstance(road, dict):
        raise ScenarioError("scenario road must be an object of arrays")
    missing = [k for k in _ROAD_KEYS if k not in road]
    if missing:
        raise ScenarioError(f"scenario road is missing {', '.join(missing)}")
    arrays: dict[str, list[float]] = {}
    for key, field_name in _ROAD_KEYS.items():
        values = road[key]
        if not isinstance(values, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in values
        ):
            raise ScenarioError(
                f"scenario road.{key} must be an array of numbers (null and NaN are not numbers)"
            )
        arrays[field_name] = values
    lengths = {k: len(road[k]) for k in _ROAD_KEYS}
    if len(set(lengths.values())) != 1:
        raise ScenarioError(
            "scenario road arrays differ in length: " + ", ".join(f"{k} {n}" for k, n in lengths.items())
        )
    state = data["state"]
    if not isinstance(state, dict):
        raise ScenarioError("scenario state must be an object")
    missing = [k for k in model.STATE_NAMES if k not in state]
    if missing:
        raise ScenarioError(f"scenario state is missing {', '.join(missing)}")
    extra = sorted(set(state) - set(model.STATE_NAMES))
    if extra:
        raise ScenarioError(f"scenario state has unknown field(s) {', '.join(extra)}")
    options = data.get("options") or {}
    if not isinstance(options, dict):
        raise ScenarioError("scenario options must be an object")
    bad = sorted(set(options) - set(_OPTION_KEYS))
    if bad:
        raise ScenarioError(
            f"scenario options has unknown key(s) {', '.join(bad)}; known: {', '.join(_OPTION_KEYS)}"
        )
    for key, value in options.items():
        if not isinstance(value, bool):
            raise ScenarioError(f"scenario options.{key} must be true or false, got {value!r}")
    try:
        profile = RoadProfile.uniform(
            ds, arrays["curvature"], arrays["grade"], arrays["width_m"], arrays["speed_limit_mps"]
        )
        rider = RiderState(**{k: _number(state[k], f"state.{k}") for k in model.STATE_NAMES})
        vehicle = Vehicle.from_dict(data.get("vehicle"))
        weights = CostWeights.from_dict(data.get("weights"))
    except ScenarioError:
        raise
    except CurveguardError as exc:
        raise ScenarioError(f"scenario: {exc}") from None
    if profile.n_samples < 11:
        raise ScenarioError(f"scenario road needs at least 11 samples (10 steps), got {profile.n_samples}")
    opts = dataclasses.replace(base, **options)  # named options override
    return PlanProblem(profile, rider, vehicle, weights), opts


def solution_to_json(sol: PlanSolution, level: str) -> dict[str, Any]:
    """The output object of DESIGN §4, with the plan's warning ``level`` (``curveguard.warning``'s
    decision: safe, caution, danger, or unknown for a solve cut short)."""
    return {
        "status": str(sol.status),
        "objective": sol.objective,
        "jerk_now": sol.jerk_now_mps3,
        "jerk_min": sol.jerk_min_mps3,
        "level": level,
        "travel_time": sol.travel_time_s,
        "solve_time": sol.solve_time_s,
        "iterations": sol.iterations,
        "violations": sol.violations,
        "trajectory": sol.trajectory(),
    }
