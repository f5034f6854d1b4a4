"""Grades from elevation models of analytic surfaces, written by the tests."""

import numpy as np
import pyproj
import pytest
import rasterio
from affine import Affine

from curveguard.errors import DemError
from curveguard.road.elevation import Dem, grade_from_dem
from curveguard.road.osm import read_osm
from curveguard.road.route import profile_along, route_via
from curveguard.sim.roads import Segment, centreline_xy, road_from_segments
from tests.conftest import write_osm_xml, xy_to_lonlat

UTM32 = "EPSG:32632"  # the surfaces are analytic in UTM 32N metres


def surface(e, n, e0, n0):
    """A slope of 5 % rising to the east plus a 20 m high hill 400 m across."""
    return 800.0 + 0.05 * (e - e0) + 20.0 * np.exp(-(((e - e0 - 300) ** 2 + (n - n0) ** 2) / 200.0**2))


def surface_grad(e, n, e0, n0):
    bump = 20.0 * np.exp(-(((e - e0 - 300) ** 2 + (n - n0) ** 2) / 200.0**2))
    return 0.05 + bump * (-2 * (e - e0 - 300) / 200.0**2), bump * (-2 * (n - n0) / 200.0**2)


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("dem")
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", UTM32, always_xy=True)
    e0, n0 = to_utm.transform(7.0, 45.0)
    cell = 5.0
    west, north = e0 - 1500, n0 + 1500
    cols = rows = 600
    ee = west + cell * (np.arange(cols) + 0.5)
    nn = north - cell * (np.arange(rows) + 0.5)
    z = surface(ee[None, :], nn[:, None], e0, n0) + np.random.default_rng(1).normal(0, 0.3, (rows, cols))
    path = tmp / "surface.tif"
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        width=cols,
        height=rows,
        count=1,
        dtype="float32",
        crs=UTM32,
        transform=Affine(cell, 0.0, west, 0.0, -cell, north),
    ) as ds:
        ds.write(z.astype("float32"), 1)
    # a road of known geometry across the surface: straight east, a curve, straight on
    truth = road_from_segments([Segment(200), Segment(150, -1 / 150), Segment(300)], ds_m=0.5)
    x, y, _ = centreline_xy(truth.curvature, 0.5)
    x, y = x - 300, y - 100
    idx = np.arange(0, x.size, 20)
    lon, lat = xy_to_lonlat(x[idx], y[idx])
    nodes = {i + 1: (float(a), float(b)) for i, (a, b) in enumerate(zip(lon, lat, strict=True))}
    osm = write_osm_xml(tmp / "road.osm", [({"highway": "secondary"}, list(nodes))], nodes)
    return path, osm, (e0, n0), (lon, lat)


def test_grade_along_a_road_matches_the_surface(world):
    dem_path, osm, (e0, n0), (lon, lat) = world
    net = read_osm(osm)
    route = profile_along(net, route_via(net, [(lon[0], lat[0]), (lon[-1], lat[-1])]), dem=Dem.read(dem_path))
    assert route.grade_source == "dem"
    # the analytic grade: the surface's gradient along the road's direction
    e, n = pyproj.Transformer.from_crs("EPSG:4326", UTM32, always_xy=True).transform(route.lon, route.lat)
    de, dn = np.gradient(e), np.gradient(n)
    norm = np.hypot(de, dn)
    ge, gn = surface_grad(e, n, e0, n0)
    truth = (ge * de + gn * dn) / norm
    inner = slice(20, -20)  # away from the ends of the smoothing
    rmse = np.sqrt(np.mean((route.profile.grade[inner] - truth[inner]) ** 2))
    assert rmse < 0.005  # grade RMSE ≤ 0.5 %
    z_true = surface(e, n, e0, n0)
    assert np.abs(route.elevation_m[inner] - z_true[inner]).max() < 1.0


def test_dem_must_cover_the_road(world, tmp_path):
    dem_path, *_ = world
    dem = Dem.read(dem_path)
    far_lon, far_lat = np.linspace(8.0, 8.01, 50), np.full(50, 46.0)
    with pytest.raises(DemError, match="does not cover"):
        grade_from_dem(dem, far_lon, far_lat, np.arange(50.0))
    bad = tmp_path / "not_a_dem.tif"
    bad.write_bytes(b"II*\x00garbage")
    with pytest.raises(DemError, match="cannot read"):
        Dem.read(bad)


def test_esri_ascii_grid_reads_the_same(world, tmp_path):
    dem_path, *_ = world
    with rasterio.open(dem_path) as src:
        z, profile = src.read(1), src.profile
    asc = tmp_path / "surface.asc"
    with rasterio.open(
        asc,
        "w",
        driver="AAIGrid",
        width=profile["width"],
        height=profile["height"],
        count=1,
        dtype="float32",
        crs=profile["crs"],
        transform=profile["transform"],
    ) as dst:
        dst.write(z, 1)
    a, b = Dem.read(dem_path), Dem.read(asc)
    pts = (np.array([7.0, 7.005]), np.array([45.0, 45.002]))
    np.testing.assert_allclose(a.sample(*pts), b.sample(*pts), atol=1e-3)


def test_srtm_hgt_tiles_read(tmp_path):
    # an SRTM-3 tile (1201 × 1201 cells of 3", int16) of a plane rising 1 m per cell to the east
    from rasterio.io import MemoryFile

    n = 1201
    z = np.tile(np.arange(n, dtype=np.int16), (n, 1))
    transform = Affine(1 / 1200, 0.0, 7.0 - 0.5 / 1200, 0.0, -1 / 1200, 46.0 + 0.5 / 1200)
    with MemoryFile() as mem:
        with mem.open(
            driver="GTiff", width=n, height=n, count=1, dtype="int16", crs="EPSG:4326", transform=transform
        ) as ds:
            ds.write(z, 1)
        with mem.open() as src:
            hgt = tmp_path / "N45E007.hgt"
            with rasterio.open(
                hgt,
                "w",
                driver="SRTMHGT",
                **{k: src.profile[k] for k in ("width", "height", "count", "dtype", "crs", "transform")},
            ) as dst:
                dst.write(src.read(1), 1)
    dem = Dem.read(hgt)
    assert dem.cell_m == pytest.approx(111_320 / 1200, rel=1e-6)
    got = dem.sample(np.array([7.25, 7.5]), np.array([45.5, 45.5]))
    np.testing.assert_allclose(got, [300.0, 600.0], atol=1e-6)
