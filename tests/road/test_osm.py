"""OSM maps of known geometry, written by the tests, read back through pyosmium."""

import bz2

import numpy as np
import pytest
from scipy.spatial import cKDTree

from curveguard.errors import MapError, NoRouteError
from curveguard.road.osm import read_osm
from curveguard.road.route import profile_along, route_via
from curveguard.sim.roads import Segment, centreline_xy, osm_like_nodes, road_from_segments
from tests.conftest import write_osm_xml, xy_to_lonlat


@pytest.fixture(scope="module")
def synthetic_map(tmp_path_factory):
    """An S-bend main road (70 km/h) with a side road at a junction, a private road, a footway and a
    one-way street; returns the file, the main road's true profile and its true line."""
    rng = np.random.default_rng(42)
    truth = road_from_segments(
        [Segment(150), Segment(90, 1 / 80), Segment(60), Segment(90, -1 / 60), Segment(150)], ds_m=0.5
    )
    xn, yn, _ = osm_like_nodes(truth, rng, jitter_m=0.5)
    lon, lat = xy_to_lonlat(xn, yn)
    nodes = {i + 1: (float(a), float(b)) for i, (a, b) in enumerate(zip(lon, lat, strict=True))}
    main = list(nodes)
    junction = main[len(main) // 2]
    jx, jy = xn[len(main) // 2], yn[len(main) // 2]
    for k, (dx, dy) in enumerate([(0, -40), (0, -80), (30, 0), (60, 0), (0, 40), (-30, 60)], start=1):
        elon, elat = xy_to_lonlat(np.array([jx + dx]), np.array([jy + dy]))
        nodes[1000 + k] = (float(elon[0]), float(elat[0]))
    ways = [
        ({"highway": "secondary", "maxspeed": "70", "name": "Main road"}, main),
        ({"highway": "residential", "name": "Side street"}, [junction, 1001, 1002]),
        ({"highway": "service", "access": "private"}, [junction, 1003, 1004]),
        ({"highway": "footway"}, [junction, 1005]),
        ({"highway": "tertiary", "oneway": "yes", "maxspeed:forward": "30"}, [1002, 1006, main[-1]]),
    ]
    path = write_osm_xml(tmp_path_factory.mktemp("osm") / "synthetic.osm", ways, nodes)
    x, y, _ = centreline_xy(truth.curvature, 0.5)
    return path, truth, (x, y), (lon, lat)


def test_network_keeps_only_drivable_ways(synthetic_map):
    path, *_ = synthetic_map
    net = read_osm(path, country="CH")
    names = {w.name or w.highway for w in net.ways}
    assert names == {"Main road", "Side street", "tertiary"}
    one = next(w for w in net.ways if w.highway == "tertiary")
    assert one.oneway == 1 and one.limit_forward_kmh == 30.0
    side = next(w for w in net.ways if w.name == "Side street")
    assert side.limit_forward_kmh == 50.0 and side.limit_source == "default"  # CH urban default
    # one segment per direction for two-way ways, one for the one-way street
    # the ways close one loop, so n nodes make n node pairs; each is a segment both ways but the
    # one-way street's two
    assert net.n_segments == 2 * net.n_nodes - 2


def test_profile_of_the_main_road_matches_its_geometry(synthetic_map):
    path, truth, (x, y), (lon, lat) = synthetic_map
    net = read_osm(path, country="CH")
    route = profile_along(net, route_via(net, [(lon[0], lat[0]), (lon[-1], lat[-1])]), ds_m=1.0)
    p = route.profile
    assert p.length_m == pytest.approx(truth.length_m, rel=0.01)
    fx, fy = net.to_xy(route.lon, route.lat)
    tx, ty = net.to_xy(*xy_to_lonlat(x, y))  # the true line in the network's frame
    _, j = cKDTree(np.c_[tx, ty]).query(np.c_[fx, fy])
    rmse = np.sqrt(np.mean((p.curvature - truth.curvature[j]) ** 2))
    assert rmse < 0.003
    right, left = truth.curvature[j] > 0.9 / 80, truth.curvature[j] < -0.9 / 60
    assert p.curvature[right].mean() == pytest.approx(1 / 80, rel=0.2)  # right-hand curve: positive
    assert p.curvature[left].mean() == pytest.approx(-1 / 60, rel=0.2)  # left-hand curve: negative
    np.testing.assert_allclose(p.speed_limit_mps, 70 / 3.6)
    np.testing.assert_allclose(p.width_m, 3.25)  # secondary default
    assert route.grade_source == "flat" and not route.mirrored
    assert set(route.way_id) == {1}


def test_one_way_streets_are_routed_one_way(synthetic_map):
    path, *_ = synthetic_map
    net = read_osm(path, country="CH")
    one = next(i for i, w in enumerate(net.ways) if w.highway == "tertiary")
    seg = np.nonzero(net.seg_way == one)[0]
    a, b = int(net.seg_from[seg[0]]), int(net.seg_to[seg[0]])
    assert net.shortest_path(a, b).tolist() == [a, b]
    # against the one-way the only way back is round by the main road and the side street
    back = net.shortest_path(b, a)
    assert len(back) > 2


def test_compressed_files_read_the_same(synthetic_map, tmp_path):
    path, *_ = synthetic_map
    packed = tmp_path / "synthetic.osm.bz2"
    packed.write_bytes(bz2.compress(path.read_bytes()))
    a, b = read_osm(path), read_osm(packed)
    np.testing.assert_array_equal(a.node_id, b.node_id)
    assert a.n_segments == b.n_segments


def test_bad_maps_are_one_clear_error(tmp_path):
    empty = write_osm_xml(
        tmp_path / "paths.osm", [({"highway": "footway"}, [1, 2])], {1: (7.0, 45.0), 2: (7.001, 45.0)}
    )
    with pytest.raises(MapError, match="no drivable roads"):
        read_osm(empty)
    broken = tmp_path / "broken.osm.pbf"
    broken.write_bytes(b"\x00\x00\x00\x0dnot a pbf file at all")
    with pytest.raises(MapError, match="cannot read"):
        read_osm(broken)
    with pytest.raises(MapError, match="not found"):
        read_osm(tmp_path / "nowhere.osm.pbf")


def test_no_route_is_a_clear_error(tmp_path):
    nodes = {1: (7.0, 45.0), 2: (7.001, 45.0), 3: (7.0, 45.01), 4: (7.001, 45.01)}
    ways = [({"highway": "primary"}, [1, 2]), ({"highway": "primary"}, [3, 4])]
    net = read_osm(write_osm_xml(tmp_path / "islands.osm", ways, nodes))
    with pytest.raises(NoRouteError, match="no drivable route"):
        route_via(net, [(7.0, 45.0), (7.001, 45.01)])


@pytest.mark.parametrize(
    ("name", "segments", "ramp"),
    [
        ("hairpin R 15 m", [Segment(100), Segment(np.pi * 15, 1 / 15), Segment(100)], 10.0),
        ("clothoid into R 80 m", [Segment(80), Segment(150, 1 / 80), Segment(80)], 80.0),
        ("arc R 200 m, left", [Segment(60), Segment(250, -1 / 200), Segment(60)], 30.0),
    ],
)
def test_known_curves_through_an_osm_file(tmp_path, name, segments, ramp):
    """Roads of known geometry, drawn as jittered irregular node chains into an OSM XML file, read
    back and profiled: the profile's curvature against the truth."""
    truth = road_from_segments(segments, ds_m=0.5, ramp_m=ramp)
    xn, yn, _ = osm_like_nodes(truth, np.random.default_rng(1), jitter_m=0.5)
    lon, lat = xy_to_lonlat(xn, yn)
    nodes = {i + 1: (float(a), float(b)) for i, (a, b) in enumerate(zip(lon, lat, strict=True))}
    net = read_osm(
        write_osm_xml(tmp_path / "road.osm", [({"highway": "secondary"}, list(nodes))], nodes), "FR"
    )
    route = profile_along(net, route_via(net, [(lon[0], lat[0]), (lon[-1], lat[-1])]))
    x, y, _ = centreline_xy(truth.curvature, 0.5)
    fx, fy = net.to_xy(route.lon, route.lat)
    tx, ty = net.to_xy(*xy_to_lonlat(x, y))  # the true line in the network's frame
    _, j = cKDTree(np.c_[tx, ty]).query(np.c_[fx, fy])
    err = route.profile.curvature - truth.curvature[j]
    kmax = np.abs(truth.curvature).max()
    core = np.abs(truth.curvature[j]) > 0.999 * kmax
    assert np.mean(np.abs(route.profile.curvature[core])) == pytest.approx(kmax, rel=0.15)
    # a hairpin of 15 m radius drawn with 0.5 m jitter at 2 m spacing: noise of several per cent
    assert np.sqrt(np.mean(err**2)) < (0.02 if "hairpin" in name else 0.002)
    assert route.profile.length_m == pytest.approx(truth.length_m, rel=0.01)


def test_a_route_too_short_to_tell_its_node_noise_takes_that_of_the_ways_around(synthetic_map, tmp_path):
    # the three-node side street takes the main road's noise as read from its nodes; alone on its map,
    # with nothing around it long enough to tell, it keeps the default
    from curveguard.road.geometry import DEFAULT_JITTER_M, node_jitter_m

    path, _, _, (lon, _) = synthetic_map
    net = read_osm(path, country="CH")
    junction = len(lon) // 2 + 1  # the main road's node ids run from 1
    side = np.searchsorted(net.node_id, [junction, 1001, 1002])
    main = next(i for i, w in enumerate(net.ways) if w.name == "Main road")
    segs = np.nonzero((net.seg_way == main) & net.seg_forward)[0]
    chain = np.r_[net.seg_from[segs], net.seg_to[segs[-1:]]]
    short = profile_along(net, side)
    assert short.node_jitter_source == "around"
    assert short.node_jitter_m == pytest.approx(node_jitter_m(net.x_m[chain], net.y_m[chain]))
    assert short.node_jitter_m != DEFAULT_JITTER_M  # 24 nodes tell σ to a factor of two: 0.25 m here
    assert "read from the ways around the route" in short.jitter_note
    own = profile_along(net, chain)
    assert own.node_jitter_source == "route" and own.node_jitter_m == pytest.approx(short.node_jitter_m)
    assert profile_along(net, chain, jitter_m=0.2).node_jitter_source == "given"
    nodes = {k: (7.0 + 0.0004 * k, 45.0 + 0.0001 * k * k) for k in range(1, 5)}
    alone = read_osm(write_osm_xml(tmp_path / "alone.osm", [({"highway": "secondary"}, [1, 2, 3, 4])], nodes))
    lonely = profile_along(alone, np.arange(4))
    assert (lonely.node_jitter_source, lonely.node_jitter_m) == ("default", DEFAULT_JITTER_M)
