"""GIS line layers (GeoJSON, GeoPackage in another CRS) into the same network."""

import json

import numpy as np
import pyogrio
import pytest
import shapely

from curveguard.errors import MapError
from curveguard.road.gis import read_gis
from curveguard.road.maps import load_map
from curveguard.road.route import profile_along, route_via


def layer(tmp_path, features):
    path = tmp_path / "roads.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


def line(coords, **props):
    return {"type": "Feature", "properties": props, "geometry": {"type": "LineString", "coordinates": coords}}


def test_fields_map_onto_the_network(tmp_path):
    a, b, c, d = [7.0, 45.0], [7.002, 45.0], [7.004, 45.0005], [7.002, 45.002]
    path = layer(
        tmp_path,
        [
            line([a, b], direction="double", vitesse="70", nature="primary", largeur="7", nb_voies="2"),
            line([b, c], direction="direct"),
            line([b, d], direction="nc"),  # a track: no traffic direction, dropped
        ],
    )
    net = load_map(path, country="FR")
    assert len(net.ways) == 2 and net.n_nodes == 3  # lines meet at the shared vertex b
    first, second = net.ways
    assert (first.highway, first.oneway, first.limit_forward_kmh, first.lane_width_m) == (
        "primary",
        0,
        70.0,
        3.5,
    )
    assert (second.highway, second.oneway, second.limit_forward_kmh, second.limit_source) == (
        "unclassified",
        1,
        80.0,
        "default",
    )
    route = profile_along(net, route_via(net, [tuple(a), tuple(c)]))
    assert route.profile.length_m == pytest.approx(160 + 164, rel=0.05)


def test_any_crs_is_reprojected(tmp_path):
    import pyproj

    to_l93 = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:2154", always_xy=True)
    lon = np.linspace(6.05, 6.06, 30)
    lat = 44.95 + 0.002 * np.sin(np.linspace(0, 3, 30))
    x, y = to_l93.transform(lon, lat)
    gpkg = tmp_path / "roads.gpkg"
    pyogrio.raw.write(
        gpkg,
        geometry=shapely.to_wkb(np.array([shapely.linestrings(np.c_[x, y])])),
        field_data=[np.array(["double"])],
        fields=["direction"],
        geometry_type="LineString",
        crs="EPSG:2154",
        driver="GPKG",
    )
    net = read_gis(gpkg, country="FR")
    np.testing.assert_allclose(np.sort(net.lon), np.sort(lon), atol=1e-7)
    np.testing.assert_allclose(np.sort(net.lat), np.sort(lat), atol=1e-7)


def test_a_layer_without_roads_is_refused(tmp_path):
    path = layer(tmp_path, [line([[7.0, 45.0], [7.001, 45.0]], direction="nc")])
    with pytest.raises(MapError, match="no drivable"):
        read_gis(path)
    broken = tmp_path / "broken.geojson"
    broken.write_text('{"type": "FeatureCollection", "features": [')
    with pytest.raises(MapError, match="cannot read"):
        read_gis(broken)
