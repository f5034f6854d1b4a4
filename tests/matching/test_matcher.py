"""The matcher on a small grid with a known answer and on simulated drives through Monaco."""

import numpy as np
import pytest

from curveguard.errors import MatchError
from curveguard.matching.hmm import MatchParams, emission_log, transition_log
from curveguard.matching.matcher import OnlineMatcher, match
from curveguard.road.osm import read_osm
from curveguard.sim.traces import drive, random_route
from curveguard.sources.gps import GpsTrace
from tests.conftest import DATA, write_osm_xml, xy_to_lonlat


@pytest.fixture(scope="module")
def monaco():
    return read_osm(DATA / "monaco.osm.pbf")


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    """Six nodes: two parallel east-west streets 40 m apart (A: 1-2-3 south, B: 4-5-6 north), joined
    by a north-south street 2-5."""
    xy = {1: (0, 0), 2: (100, 0), 3: (200, 0), 4: (0, 40), 5: (100, 40), 6: (200, 40)}
    lon, lat = xy_to_lonlat(
        np.array([v[0] for v in xy.values()], float), np.array([v[1] for v in xy.values()], float)
    )
    nodes = {k: (float(a), float(b)) for k, a, b in zip(xy, lon, lat, strict=True)}
    ways = [
        ({"highway": "residential", "name": "A"}, [1, 2, 3]),
        ({"highway": "residential", "name": "B"}, [4, 5, 6]),
        ({"highway": "residential", "name": "C"}, [2, 5]),
    ]
    return read_osm(write_osm_xml(tmp_path_factory.mktemp("grid") / "grid.osm", ways, nodes))


def trace_of(xs, ys, times=None):
    lon, lat = xy_to_lonlat(np.asarray(xs, float), np.asarray(ys, float))
    n = len(xs)
    nan = np.full(n, np.nan)
    t = np.arange(n, dtype=float) if times is None else np.asarray(times, float)
    return GpsTrace(
        t, lat, lon, nan, nan.copy(), nan.copy(), nan.copy(), np.full(n, -1, np.int8), source="test"
    )


def test_model_terms():
    # emission falls with distance as a Gaussian; transition peaks where route and gc agree
    e = emission_log(np.array([0.0, 5.0, 10.0]), 5.0)
    assert e[0] > e[1] > e[2] and e[0] - e[1] == pytest.approx(0.5)
    t = transition_log(np.array([100.0, 110.0, 90.0]), 100.0, 5.0)
    assert t[0] > t[1] == t[2]


def test_the_six_node_grid_has_the_known_match(grid):
    # east along A, up C, east along B: fixes 8 m off the streets (noise toward the wrong street)
    xs = [10, 40, 70, 95, 104, 104, 130, 160, 190]
    ys = [8, 8, 8, 8, 15, 25, 32, 32, 32]
    result = match(grid, trace_of(xs, ys), MatchParams(sigma_m=5.0))
    names = [grid.ways[grid.seg_way[s]].name for s in result.seg]
    assert names == ["A", "A", "A", "A", "C", "C", "B", "B", "B"]
    # travel direction: every matched segment points east or north
    dx = grid.x_m[grid.seg_to[result.seg]] - grid.x_m[grid.seg_from[result.seg]]
    dy = grid.y_m[grid.seg_to[result.seg]] - grid.y_m[grid.seg_from[result.seg]]
    assert np.all((dx > 0) | (dy > 0))
    route_names = [grid.ways[grid.seg_way[s]].name for s in result.route]
    assert route_names == ["A", "C", "B"]  # segments 1→2, 2→5, 5→6
    assert np.all(np.diff(result.s_along_m) > 0)
    assert result.s_along_m[-1] == pytest.approx(100 + 40 + 90, abs=3)


def test_simulated_drives_through_monaco(monaco):
    rng = np.random.default_rng(3)
    way_acc, dir_acc = [], []
    for _ in range(4):
        sim = drive(monaco, random_route(monaco, rng, 1500, 3000), rng, speed_mps=12, sigma_m=5)
        result = match(monaco, sim.trace)
        way_acc.append(np.mean(monaco.seg_way[result.seg] == monaco.seg_way[sim.true_seg]))
        b = monaco.seg_heading_rad
        dir_acc.append(np.mean(np.cos(b(result.seg) - b(sim.true_seg)) > 0))
        assert result.sigma_m == pytest.approx(5 * 1.4826 * 0.67, rel=0.5)  # N&K's MAD estimate of σ
    assert np.mean(way_acc) > 0.9 and np.mean(dir_acc) > 0.85


def test_gaps_and_fixes_off_the_map_break_the_chain(monaco):
    rng = np.random.default_rng(5)
    sim = drive(monaco, random_route(monaco, rng, 1500, 2500), rng, sigma_m=3)
    tr = sim.trace
    times = tr.time_s.copy()
    times[60:] += 120.0  # a two-minute gap
    lat, lon = tr.lat.copy(), tr.lon.copy()
    lat[30], lon[30] = 43.60, 7.30  # one fix far out at sea
    t2 = GpsTrace(times, lat, lon, tr.ele_m, tr.speed_mps, tr.course_deg, tr.hdop, tr.fix, source="gappy")
    result = match(monaco, t2)
    assert result.seg[30] == -1
    assert [c[0] for c in result.chains] == [0, 31, 60]
    assert (
        np.mean(monaco.seg_way[result.seg[result.matched]] == monaco.seg_way[sim.true_seg[result.matched]])
        > 0.9
    )


def test_a_trace_off_the_map_is_one_clear_error(monaco):
    with pytest.raises(MatchError, match="no fix lies within"):
        match(monaco, trace_of([0, 10], [0, 0]))  # the test grid's place, far from Monaco
    with pytest.raises(MatchError, match="at least two"):
        match(monaco, trace_of([0], [0]))


def test_online_fixed_lag_agrees_with_batch(monaco):
    rng = np.random.default_rng(8)
    sim = drive(monaco, random_route(monaco, rng, 1500, 2500), rng, sigma_m=5)
    tr = sim.trace
    batch = match(monaco, tr, MatchParams(sigma_m=5.0, min_spacing_sigmas=0.0))
    online = OnlineMatcher(monaco, MatchParams(sigma_m=5.0), lag=4)
    decided = []
    for k in range(len(tr)):
        decided += online.push(float(tr.time_s[k]), float(tr.lat[k]), float(tr.lon[k]))
        # a bounded delay: every fix is decided at the latest 4 fixes after it
        assert {d.index for d in decided} >= set(range(k - 3))
    decided += online.flush()
    assert [d.index for d in decided] == list(range(len(tr)))
    seg = np.array([d.seg for d in decided])
    assert np.mean(seg == batch.seg) > 0.95
