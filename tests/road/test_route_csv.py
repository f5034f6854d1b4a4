"""The ``curveguard profile`` CSV (DESIGN §5): the route's table, one row per station, read back."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from curveguard.road import RoadProfile, RouteProfile
from curveguard.road.route import write_profile_csv


def _route() -> RouteProfile:
    prof = RoadProfile.uniform(
        2.5,
        [0.0, 0.0123456789, -0.02],
        [0.0, 0.031234567, -0.06],
        [3.5, 3.25, 3.125],
        [13.8888889, 13.8888889, 22.2222222],
    )
    lat = np.array([43.73981234567, 43.7399, 43.74001])
    lon = np.array([7.42901234567, 7.4291, 7.42921])
    ways = np.array([4097, 4097, 123456789012], np.int64)
    return RouteProfile(prof, lat, lon, ways, None, "flat", False, np.zeros(0, np.int64))


def test_the_profile_csv_reads_back_as_the_route_to_its_precision(tmp_path: Path) -> None:
    route = _route()
    path = write_profile_csv(tmp_path / "profile.csv", route)
    assert path == tmp_path / "profile.csv" and not list(tmp_path.glob(".*.tmp*"))  # renamed in place
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["s", "lat", "lon", "curvature", "grade", "width", "speed_limit", "way_id"]
    assert len(rows) == route.profile.n_samples
    table = route.table()
    for name, digits in (("lat", 7), ("lon", 7), ("curvature", 6), ("grade", 5), ("speed_limit", 3)):
        back = np.array([float(r[name]) for r in rows])
        np.testing.assert_allclose(back, table[name], rtol=0, atol=0.5 * 10.0**-digits, err_msg=name)
    assert [float(r["s"]) for r in rows] == [0.0, 2.5, 5.0]
    assert [float(r["width"]) for r in rows] == pytest.approx([3.5, 3.25, 3.12], abs=0.006)
    assert [int(r["way_id"]) for r in rows] == [4097, 4097, 123456789012]
    # the format itself (a file format: fixed decimals per column, "\n" line ends)
    text = path.read_text()
    assert text.splitlines()[2] == "2.50,43.7399000,7.4291000,0.012346,0.03123,3.25,13.889,4097"
    assert "\r" not in text and text.endswith("\n")
