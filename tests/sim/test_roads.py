import numpy as np
import pytest

from curveguard.sim.roads import Segment, random_road, road_from_segments


def test_arc_between_ramps_has_the_nominal_curvature():
    road = road_from_segments([Segment(100), Segment(100, 1 / 50), Segment(100)], ramp_m=20)
    k = road.curvature
    assert k[:90].max() == 0 and k[111:190] == pytest.approx(np.full(79, 0.02))
    assert k[100] == pytest.approx(0.01)  # half way up the ramp centred on the joint
    assert np.all(np.diff(k[90:111]) >= 0)
    assert road.length_m == 300


def test_random_roads_are_reproducible_and_valid():
    a, b = random_road(2000, seed=3), random_road(2000, seed=3)
    np.testing.assert_array_equal(a.curvature, b.curvature)
    assert a.length_m == 2000
    assert (np.abs(a.curvature) <= 1 / 40 + 1e-12).all()
    assert set(np.round(a.speed_limit_mps * 3.6)).issubset({50, 70, 80, 100})
    assert not np.array_equal(a.curvature, random_road(2000, seed=4).curvature)
