"""The same answer on any machine: an offline analysis bounds its solves by iterations, never by
time, so the same ride analysed on an idle machine and beside processes that keep every core busy
gives the same timeline (all but the measured solve times)."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
from tests.conftest import video_camera


@pytest.fixture(scope="module")
def ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from curveguard.sim.ride import RideOptions, write_ride

    out = tmp_path_factory.mktemp("ride_under_load")
    write_ride(out, RideOptions(seconds=10.0, fps=10.0, camera=video_camera()), 3, progress=False)
    return out


@contextmanager
def cores_busy() -> Iterator[None]:
    """One busy process per core (and one more) for as long as the block runs."""
    burn = [sys.executable, "-c", "while True: pass"]
    procs = [subprocess.Popen(burn) for _ in range((os.cpu_count() or 1) + 1)]
    try:
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_an_analysis_beside_busy_cores_gives_the_same_timeline(ride: Path) -> None:
    opts = AnalyzeOptions(overlay=False)

    def timeline() -> dict[str, np.ndarray]:
        tl = analyze_ride(ride, ride / "map.osm", options=opts, progress=False).timeline()
        del tl["solve_ms"]
        return tl

    idle = timeline()
    with cores_busy():
        loaded = timeline()
    planned = ~np.isin(idle["status"], ["between plans", "no position", "too slow to plan", "clear ahead"])
    assert planned.sum() >= 20  # there was planning to disturb
    for name, column in idle.items():
        np.testing.assert_array_equal(loaded[name], column, err_msg=name)
