"""The most probable path on small junction maps with a known answer."""

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.road.horizon import horizon, most_probable_path
from curveguard.road.osm import read_osm
from tests.conftest import write_osm_xml, xy_to_lonlat


def junction_map(tmp_path, name_a, class_a, name_b, class_b, angle_a=25.0, angle_b=-5.0):
    """A road from the south-west to a junction at the origin, then two branches: A turning by
    ``angle_a`` degrees (left positive) and B by ``angle_b``; each 400 m long."""
    pts = {1: (-300.0, 0.0), 2: (-150.0, 0.0), 3: (0.0, 0.0)}
    for base, ang in ((10, angle_a), (20, angle_b)):
        a = np.radians(ang)
        for k, d in enumerate((100.0, 200.0, 400.0), start=1):
            pts[base + k] = (d * np.cos(a), d * np.sin(a))
    ids = list(pts)
    lon, lat = xy_to_lonlat(np.array([pts[i][0] for i in ids]), np.array([pts[i][1] for i in ids]))
    nodes = {i: (float(lo), float(la)) for i, lo, la in zip(ids, lon, lat, strict=True)}
    ways = [
        ({"highway": class_a, "name": name_a}, [1, 2, 3]),
        ({"highway": class_a, "name": name_a}, [3, 11, 12, 13]),
        ({"highway": class_b, "name": name_b}, [3, 21, 22, 23]),
    ]
    net = read_osm(write_osm_xml(tmp_path / "junction.osm", ways, nodes))
    return net, nodes


def branch_of(net, nodes_path):
    last = int(net.node_id[nodes_path[-1]])
    return "A" if last in (11, 12, 13) else "B" if last in (21, 22, 23) else "?"


def test_the_same_name_wins_over_a_straighter_road(tmp_path):
    net, nodes = junction_map(tmp_path, "Main", "secondary", "Other", "secondary")
    path, start = most_probable_path(net, *nodes[1], heading_deg=90.0, length_m=600)
    assert branch_of(net, path) == "A"
    assert start == pytest.approx(0.0, abs=1.0)


def test_then_the_higher_class_then_the_smallest_turn(tmp_path):
    # unnamed roads: no way continues by name, so the class decides, however sharp the turn
    net, nodes = junction_map(tmp_path, "", "tertiary", "", "primary", angle_a=-5.0, angle_b=30.0)
    path, _ = most_probable_path(net, *nodes[2], heading_deg=90.0, length_m=600)
    assert branch_of(net, path) == "B"
    # all alike: the smallest turn
    net2, nodes2 = junction_map(tmp_path, "", "tertiary", "", "tertiary", angle_a=40.0, angle_b=-10.0)
    path2, _ = most_probable_path(net2, *nodes2[2], heading_deg=90.0, length_m=600)
    assert branch_of(net2, path2) == "B"


def test_the_smallest_turn_among_equals(tmp_path):
    net, nodes = junction_map(tmp_path, "Main", "secondary", "Other", "secondary")
    # start on neither branch's way: enter the junction from branch B and look which way it goes on
    lon, lat = nodes[22]
    path, _ = most_probable_path(net, lon, lat, heading_deg=270.0 + 5.0, length_m=800)
    # from B back into the junction: the only ways on are Main (both parts): the straighter, west
    assert int(net.node_id[path[-1]]) == 1


def test_the_horizon_profile_starts_at_the_rider(tmp_path):
    net, _ = junction_map(tmp_path, "Main", "secondary", "Other", "secondary")
    lon, lat = xy_to_lonlat(np.array([-100.0]), np.array([2.0]))
    h = horizon(net, float(lon[0]), float(lat[0]), heading_deg=90.0, length_m=300)
    assert h.start_s_m == pytest.approx(50.0, abs=3.0)  # 50 m into the segment from x = −150 m
    ahead = h.road_ahead(300.0)
    assert ahead.s_m[-1] == pytest.approx(300.0) and ahead.s_m[0] == 0.0
    # 100 m to the junction, then A turns left by 25°: a left-hand bend appears ahead
    assert ahead.curvature.min() < -0.002 and ahead.curvature[:60].max() < 1e-3
    with pytest.raises(InputError, match="no drivable road"):
        horizon(net, 8.0, 46.0, 90.0)
