"""Shared fixtures: planners (built once per session), small synthetic roads, the case study, a
short simulated ride with video."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from curveguard.params import Camera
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


DATA = ROOT / "tests" / "data"


def write_osm_xml(
    path: Path, ways: list[tuple[dict[str, str], list[int]]], nodes: dict[int, tuple[float, float]]
) -> Path:
    """Write an OSM XML file: ``nodes`` maps id → (lon, lat); each way is (tags, node ids)."""
    from curveguard.sim.mapfile import write_osm_xml as write

    return write(path, ways, nodes, generator="curveguard-tests")


LON0, LAT0 = 7.0, 45.0  # where the synthetic maps lie


def xy_to_lonlat(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local metres (east, north) around (LON0, LAT0) to WGS84, exactly (pyproj, azimuthal equidistant)."""
    from curveguard.road.network import local_projection

    lon, lat = local_projection(LON0, LAT0).transform(x, y, direction="INVERSE")
    return np.asarray(lon), np.asarray(lat)


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A rendered 7-camera learning dataset: 4 sequences of 2 frames at 160×90 (56 images)."""
    from curveguard.sim.dataset import DatasetOptions, write_sim_dataset

    out = tmp_path_factory.mktemp("tiny_dataset")
    opts = DatasetOptions(
        sequences=4, frames_per_sequence=2, width_px=160, height_px=90, split=(0.5, 0.25, 0.25)
    )
    write_sim_dataset(out, opts, seed=3, progress=False)
    return out


def video_camera() -> Camera:
    """The simulator's ride camera at 320×180."""
    from dataclasses import replace

    from curveguard.sim.ride import default_ride_camera

    return replace(default_ride_camera(), width_px=320, height_px=180)


@pytest.fixture(scope="session")
def video_ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """40 simulated seconds on a country road with a small video (320×180, 4 frames a second), GPS
    and ``imu.csv``: for the video–GPS alignment and the GoPro clip built from it."""
    from curveguard.sim.ride import RideOptions, write_ride

    ride = tmp_path_factory.mktemp("video_ride")
    write_ride(ride, RideOptions(seconds=40.0, fps=4.0, camera=video_camera()), 3, progress=False)
    return ride
