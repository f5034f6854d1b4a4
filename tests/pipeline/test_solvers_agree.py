"""A short ride (30 s on a procedural road, with cautions) analysed with IPOPT and with real-time
iterations (``rti``, the live default): the same warnings, frame for frame, and the same optimal
jerk where both planned and accepted a plan (BENCHMARKS.md "Real-time iterations offline" measures
the same on eighteen rides)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
from curveguard.pipeline.stream import StreamOptions

ACCEPTED = ("optimal", "acceptable")


@pytest.fixture(scope="module")
def analyses(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list]:
    from curveguard.sim.ride import RideOptions, write_ride

    ride: Path = tmp_path_factory.mktemp("solvers-ride")
    write_ride(ride, RideOptions(seconds=30.0, video=False, dropouts_per_min=0.0), 3, progress=False)
    stream = StreamOptions(plan_period_s=0.2)
    return {
        solver: analyze_ride(ride, ride / "map.osm", options=AnalyzeOptions(stream=stream, solver=solver),
                             progress=False).results
        for solver in ("ipopt", "rti")
    }  # fmt: skip


def test_the_levels_are_the_converged_plans(analyses: dict[str, list]) -> None:
    ipopt, rti = analyses["ipopt"], analyses["rti"]
    assert [f.time_s for f in ipopt] == [f.time_s for f in rti]
    assert [f.level for f in ipopt] == [f.level for f in rti]
    assert {f.level for f in ipopt} >= {"safe", "caution"}  # something to agree on
    assert sum(f.status == "acceptable" for f in rti) > 0.5 * sum(f.status in ACCEPTED for f in rti)


def test_the_jerk_is_the_converged_plans(analyses: dict[str, list]) -> None:
    pairs = [(a, b) for a, b in zip(analyses["ipopt"], analyses["rti"], strict=True)
             if a.status in ACCEPTED and b.status in ACCEPTED]  # fmt: skip
    assert len(pairs) > 50
    gap = np.array([abs(a.jerk_now_mps3 - b.jerk_now_mps3) for a, b in pairs])
    assert np.mean(gap <= 0.02) >= 0.99  # issue 22's agreement: 0.02 m/s³ on ≥ 99 % of plans
