"""The real IGN mountain road layer and its DEM (Écrins, French Alps; © IGN, Licence Ouverte 2.0)."""

from pathlib import Path

import numpy as np
import pytest

import curveguard
from curveguard.road.elevation import Dem
from curveguard.road.gis import read_gis
from curveguard.road.route import profile_along, route_via

ECRINS = Path(curveguard.__file__).parent / "data" / "ecrins"  # bundled with the package (the demo uses it)


@pytest.fixture(scope="module")
def ecrins():
    return read_gis(ECRINS / "roads.geojson", country="FR")


def test_the_layer_builds_without_its_tracks(ecrins):
    # 297 lines in the crop, of which the 103 tracks and paths without a traffic direction are dropped
    assert len(ecrins.ways) == 194
    assert {w.oneway for w in ecrins.ways} <= {0, 1}
    assert all(w.limit_forward_kmh == 80.0 for w in ecrins.ways)  # French rural default


def test_a_mountain_road_profile_over_the_dem(ecrins):
    route = profile_along(
        ecrins,
        route_via(ecrins, [(6.132631, 44.997659), (6.115353, 45.004745)]),
        dem=Dem.read(ECRINS / "dem_5m_lamb93.tif"),
    )
    p = route.profile
    assert route.grade_source == "dem"
    assert 2500 < p.length_m < 3500
    # a mountain road: it climbs or falls by a hundred metres and more, with grades of several per cent
    assert np.ptp(route.elevation_m) > 100
    assert 0.03 < np.percentile(np.abs(p.grade), 90) < 0.25
    # smoothed over 3 DEM cells: no step from one cell to the next turns into a fake grade
    assert np.abs(np.diff(p.grade)).max() < 0.01
    assert np.abs(p.curvature).max() > 1 / 60  # its bends
