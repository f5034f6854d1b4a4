"""The declared public surface (as httpx locks its own): each package's ``__all__``, every name in
it importable and documented. A change here is a change of the API, made on purpose."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

PUBLIC = {
    "curveguard": [
        "CostWeights", "CurveguardError", "Level", "PlanProblem", "PlanSolution", "Planner",
        "PlannerOptions", "RiderState", "RoadProfile", "Vehicle", "WarningConfig", "WarningThresholds",
        "__version__",
    ],
    "curveguard.datasets": [
        "Manifest", "PAPER_SPLIT", "RigOptions", "RigSummary", "SPLITS", "Sync", "assign_splits",
        "check_split", "find_manifest", "read_manifest", "synchronise", "write_manifest", "write_rig_dataset",
    ],
    "curveguard.live": [
        "Dashboard", "Fix", "LineSource", "LiveConfig", "LiveEngine", "LiveFrame", "LiveOptions",
        "LiveSummary", "ReplayServer", "parse_source", "run_live",
    ],
    "curveguard.matching": [
        "MatchParams", "MatchResult", "MatchedFix", "OnlineMatcher", "emission_log", "match",
        "profile_along_trace", "transition_log",
    ],
    "curveguard.perception": [
        "FramePerception", "LoadedModel", "ModelSpec", "Perception", "TrainConfig", "evaluate_dataset",
        "export_onnx", "get_spec", "load_checkpoint", "shipped_model_path",
    ],
    "curveguard.pipeline": [
        "Analysis", "AnalyzeOptions", "Coverage", "CurvePass", "FrameResult", "QueuedFeed", "RideStream",
        "RideSummary", "SensorFeed", "StreamOptions", "analyze_ride", "curve_passes", "live_planner",
        "offline_planner", "ride_coverage", "run_demo", "summarise_ride",
    ],
    "curveguard.planning": [
        "PlanProblem", "PlanSolution", "Planner", "PlannerOptions", "RiderState", "SolveStatus",
    ],
    "curveguard.planning.backends": ["SolverBackend", "backend", "names"],
    "curveguard.report": [
        "ANALYSIS_OUTPUTS", "OverlayWriter", "analysis_folder", "analyze_season", "overlay_to",
        "plan_figure", "profile_figure", "ride_figure", "route_map_figure", "save_analysis",
        "save_figure", "write_outputs", "write_report", "write_season_page",
    ],
    "curveguard.road": [
        "Dem", "RoadNetwork", "RoadProfile", "RouteProfile", "find_curves", "load_map", "profile_along",
        "route_via",
    ],
    "curveguard.sim": [
        "DatasetOptions", "RIDER_PROFILES", "ReactingRider", "RideOptions", "RiderStyle", "SimRideSummary",
        "ride_closed_loop", "write_ride", "write_sim_dataset",
    ],
    "curveguard.sources": [
        "CleanReport", "GpsTrace", "RideConfig", "RideFolder", "clean", "find_ride", "find_rides",
        "read_gps",
    ],
    "curveguard.warning": [
        "Level", "PlanFacts", "Screen", "ScreenFacts", "UNKNOWN", "WarningConfig", "WarningPolicy",
        "WarningState", "assess", "clear_ahead", "holds_danger", "level_codes", "plan_facts", "plan_level",
        "screen_facts", "screens_under", "steady_speed_mps", "time_to_act_s", "time_to_brake_s",
        "time_to_overspeed_s",
    ],
}  # fmt: skip


@pytest.mark.parametrize("package", sorted(PUBLIC))
def test_the_declared_surface_is_locked_and_every_name_resolves(package: str) -> None:
    module = importlib.import_module(package)
    assert sorted(module.__all__) == sorted(PUBLIC[package])
    for name in module.__all__:
        value = getattr(module, name)
        if callable(value) and not isinstance(value, type(len)):
            assert (value.__doc__ or "").strip(), f"{package}.{name} has no docstring"


def test_every_package_declares_its_surface() -> None:
    import curveguard

    root = curveguard.__path__[0]
    from pathlib import Path

    packages = sorted(
        "curveguard." + ".".join(p.parent.relative_to(root).parts)
        for p in Path(root).rglob("__init__.py")
        if p.parent != Path(root) and p.parent.name != "cli"
    )
    assert sorted(set(packages) - set(PUBLIC)) == []


@pytest.mark.parametrize("package", sorted(PUBLIC))
def test_what_mypy_sees_is_what_is_imported_on_first_use(package: str) -> None:
    """A lazy package's ``if TYPE_CHECKING:`` imports name each exported name from the module its
    ``_WHERE`` imports it from at run time, no more and no fewer."""
    import ast
    from pathlib import Path

    module = importlib.import_module(package)
    where = getattr(module, "_WHERE", None)
    if where is None:  # not lazy: mypy reads its imports themselves
        return
    tree = ast.parse(Path(module.__file__ or "").read_text(encoding="utf-8"))
    seen: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for imp in node.body:
                assert isinstance(imp, ast.ImportFrom) and imp.module, ast.dump(imp)
                for alias in imp.names:
                    assert alias.asname == alias.name, f"{alias.name}: an explicit re-export"
                    seen[alias.name] = imp.module.removeprefix(f"{package}.")
    assert seen == where


def test_the_camera_geometry_and_the_road_load_without_torch_or_matplotlib() -> None:
    code = (
        "import sys, curveguard.perception.camera, curveguard.road, curveguard.pipeline, curveguard.sim;"
        "print(sorted(m for m in ('torch', 'matplotlib') if m in sys.modules))"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"
