"""A ride analysed with the screen (``warning.screen``: frames clear ahead are safe without a plan)
and without it: the same levels, shown and raw, frame for frame, with a share of the plans saved
(``benchmarks/studies/screen_margins.py`` measures the same over the road families)."""

from __future__ import annotations

from pathlib import Path

import pytest

from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
from curveguard.pipeline.stream import SCREENED
from curveguard.planning.status import SolveStatus
from curveguard.warning import Screen


@pytest.fixture(scope="module")
def analyses(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list]:
    from curveguard.sim.ride import RideOptions, write_ride

    ride: Path = tmp_path_factory.mktemp("screen-ride")
    write_ride(ride, RideOptions(seconds=30.0, video=False, dropouts_per_min=0.0), 3, progress=False)
    return {
        key: analyze_ride(
            ride, ride / "map.osm", options=AnalyzeOptions(screen=screen), progress=False
        ).results
        for key, screen in (("off", None), ("on", Screen()))
    }


def test_the_screen_changes_no_level(analyses: dict[str, list]) -> None:
    off, on = analyses["off"], analyses["on"]
    assert [f.time_s for f in off] == [f.time_s for f in on]
    assert [f.level for f in off] == [f.level for f in on]
    assert [f.raw_level for f in off] == [f.raw_level for f in on]
    assert {f.level for f in off} >= {"safe", "caution"}  # something to keep


def test_the_screen_saves_plans_and_only_safe_ones(analyses: dict[str, list]) -> None:
    off, on = analyses["off"], analyses["on"]
    screened = [i for i, f in enumerate(on) if f.status == SCREENED]
    assert len(screened) >= 10
    solved = {str(s) for s in SolveStatus}
    assert all(off[i].raw_level == "safe" and off[i].status in solved for i in screened)
    planned = {key: sum(f.status in solved for f in run) for key, run in analyses.items()}
    assert planned["on"] == planned["off"] - len(screened)
