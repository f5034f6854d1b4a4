"""The real Monaco extract (© OpenStreetMap contributors, ODbL): builds, keeps its tagged limits, and
its hairpin comes out as one."""

import numpy as np
import pytest

from curveguard.road.geometry import smooth_centreline
from curveguard.road.osm import read_osm
from curveguard.road.route import profile_along, route_via
from tests.conftest import DATA


@pytest.fixture(scope="module")
def monaco():
    return read_osm(DATA / "monaco.osm.pbf")


def test_network_builds(monaco):
    assert monaco.country == "MC"
    assert monaco.n_nodes > 4000 and monaco.n_segments > 6000
    classes = {w.highway for w in monaco.ways}
    assert {"primary", "secondary", "tertiary", "residential"} <= classes
    assert not classes & {"footway", "steps", "service", "pedestrian", "path"}


def test_streets_with_tagged_limits_come_out_right(monaco):
    explicit = [i for i, w in enumerate(monaco.ways) if w.limit_source == "explicit"]
    assert len(explicit) > 200
    rng = np.random.default_rng(0)
    checked = 0
    for wi in rng.choice(explicit, size=40, replace=False):
        way = monaco.ways[wi]
        segs = np.nonzero((monaco.seg_way == wi) & monaco.seg_forward)[0]
        if segs.size == 0:  # a way one-way against its node order
            segs = np.nonzero(monaco.seg_way == wi)[0][::-1]
        nodes = np.r_[monaco.seg_from[segs][0], monaco.seg_to[segs]]
        length = monaco.seg_length_m[segs].sum()
        if length < 10:
            continue
        route = profile_along(monaco, nodes)
        expected = way.limit_forward_kmh if monaco.seg_forward[segs[0]] else way.limit_backward_kmh
        np.testing.assert_allclose(route.profile.speed_limit_mps * 3.6, expected, rtol=1e-9)
        assert set(route.way_id) == {way.way_id}
        checked += 1
    assert checked > 20


def test_the_fairmont_hairpin_comes_out_as_a_hairpin(monaco):
    nodes = route_via(monaco, [(7.4290, 43.7398), (7.4288, 43.7411)])
    route = profile_along(monaco, nodes)
    line = smooth_centreline(monaco.x_m[nodes], monaco.y_m[nodes])
    heading = np.unwrap(line.heading_rad)
    window = 50  # m
    turn = np.abs(heading[window:] - heading[:-window])
    j = int(np.argmax(turn)) + window // 2
    assert np.degrees(turn.max()) > 160  # a U-turn within 50 m
    assert abs(route.lat[j] - 43.74023) < 4e-4 and abs(route.lon[j] - 7.42969) < 5e-4
    radius = 1 / np.abs(route.profile.curvature[j - 25 : j + 25]).max()
    assert 7 < radius < 20  # the Fairmont hairpin: the tightest corner of the Monaco circuit


def test_distances_within_reach_are_the_whole_graphs(monaco):
    """The reach-bounded search (subgraphs of the nodes within reach) against scipy's Dijkstra on
    the whole graph, for random node pairs of Monaco and limits from 20 m to 2 km."""
    from scipy.sparse.csgraph import dijkstra

    rng = np.random.default_rng(5)
    src = rng.integers(0, monaco.n_nodes, 400)
    near = monaco.segments_near(monaco.x_m[src], monaco.y_m[src], 300.0)  # targets near and far
    dst = np.where(rng.random(400) < 0.7, monaco.seg_to[near[1][np.searchsorted(near[0], np.arange(400))]],
                   rng.integers(0, monaco.n_nodes, 400))  # fmt: skip
    limit = rng.uniform(20.0, 2000.0, 400)
    got = monaco.distances_within(src, dst, limit, group=16)
    full = dijkstra(monaco.graph, directed=True, indices=src)[np.arange(400), dst]
    want = np.where(full <= limit, full, np.inf)
    assert np.isfinite(want).sum() > 150 and np.isinf(want).sum() > 50  # both kinds are tried
    np.testing.assert_allclose(got[np.isfinite(want)], want[np.isfinite(want)], rtol=1e-12)
    assert np.array_equal(np.isinf(got), np.isinf(want))
