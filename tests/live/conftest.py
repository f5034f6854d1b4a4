"""A short simulated ride without a camera (procedural road, GPS at 1 Hz, imu.csv with a logger's
lean) and its offline analysis: what the live path must reproduce."""

from __future__ import annotations

from pathlib import Path

import pytest

from curveguard.pipeline.analyze import Analysis
from curveguard.pipeline.stream import StreamOptions

LIVE_STREAM = StreamOptions(plan_period_s=0.5)
"""Two plans a second in these tests, live and offline alike: the same decisions, fewer solves."""


@pytest.fixture(scope="session")
def live_ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from curveguard.sim.ride import RideOptions, write_ride

    out = tmp_path_factory.mktemp("live-ride")
    write_ride(out, RideOptions(seconds=20.0, video=False, dropouts_per_min=0.0), 3, progress=False)
    return out


@pytest.fixture(scope="session")
def live_analysis(live_ride: Path) -> Analysis:
    from curveguard.live.run import LiveConfig
    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride

    # the live path's own planner (real-time iterations by default): the same plans, the same levels
    options = AnalyzeOptions(stream=LIVE_STREAM, solver=LiveConfig.solver)
    return analyze_ride(live_ride, live_ride / "map.osm", options=options, progress=False)
