"""Open a road map by its file type: OSM files with pyosmium, other vector layers with pyogrio."""

from __future__ import annotations

from pathlib import Path

from curveguard.road.network import RoadNetwork
from curveguard.road.osm import is_osm_file, read_osm


def load_map(path: str | Path, country: str | None = None) -> RoadNetwork:
    """The drivable network of an OSM file (``.osm.pbf``, ``.osm``, ``.osm.bz2``) or a GIS line layer
    (GeoJSON, GeoPackage, Shapefile, …)."""
    if is_osm_file(path):
        return read_osm(path, country=country)
    from curveguard.road.gis import read_gis

    return read_gis(path, country=country)
