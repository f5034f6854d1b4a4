"""Read GIS line layers (GeoJSON, GeoPackage, Shapefile, any vector format GDAL reads) into a
:class:`RoadNetwork`, with pyogrio.

A line layer has no OSM tags, so its fields are mapped onto them by :data:`FIELD_MAP`: the first
field of each list that the layer has gives that attribute (names compared case-insensitively).

| attribute | fields looked for | values |
| --- | --- | --- |
| road class (``highway``) | highway, fclass, class, type, nature, classe | OSM class names; others → ``unclassified`` |
| speed limit | maxspeed, vitesse, vmax, speed_limit, speed | as OSM ``maxspeed`` (km/h, ``30 mph``, ``DE:urban``) |
| direction | oneway, direction, sens, dir | OSM ``oneway`` values; ``double``/``both``/``B`` both ways, ``direct``/``FT``/``forward`` along, ``inverse``/``TF``/``backward`` against, ``nc``/``sans objet`` no traffic (dropped) |
| lanes | lanes, nb_voies, nombre_de_voies | number |
| width | width, largeur, largeur_de_chaussee | metres |
| name | name, nom, ref, numero | text |

Lines that share an end point (to 1 cm) share a node: topology comes from coincident vertices, as
in every routable GIS layer. Node ids are synthetic (negative, stable for the file), way ids are the
feature ids. Any CRS is reprojected to WGS84 with pyproj.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyproj
import shapely

from curveguard.errors import MapError
from curveguard.road.network import RoadNetwork
from curveguard.road.osm import is_drivable, make_way

FIELD_MAP: dict[str, tuple[str, ...]] = {
    "highway": ("highway", "fclass", "class", "type", "nature", "classe"),
    "maxspeed": ("maxspeed", "vitesse", "vmax", "speed_limit", "speed"),
    "oneway": ("oneway", "direction", "sens", "dir"),
    "lanes": ("lanes", "nb_voies", "nombre_de_voies"),
    "width": ("width", "largeur", "largeur_de_chaussee"),
    "name": ("name", "nom", "ref", "numero"),
}
_DIRECTION = {
    "double": "no", "double sens": "no", "both": "no", "b": "no", "0": "no",
    "direct": "yes", "sens direct": "yes", "ft": "yes", "forward": "yes", "f": "yes",
    "inverse": "-1", "sens inverse": "-1", "tf": "-1", "backward": "-1", "t": "-1",
}  # fmt: skip
_NO_TRAFFIC = {"nc", "sans objet", "n", "none"}
_OSM_CLASSES = {
    "motorway", "trunk", "primary", "secondary", "tertiary", "unclassified", "residential", "living_street",
    "motorway_link", "trunk_link", "primary_link", "secondary_link", "tertiary_link",
}  # fmt: skip


def read_gis(path: str | Path, country: str | None = None, layer: str | int | None = None) -> RoadNetwork:
    """The drivable network of a GIS line layer (see the module docstring for the field mapping)."""
    import pyogrio

    p = Path(path)
    if not p.exists():
        raise MapError(f"map file not found: {p}")
    if p.is_file() and p.stat().st_size == 0:
        raise MapError(f"map file {p} is empty")
    try:
        meta, _, geometry, fields = pyogrio.raw.read(p, layer=layer)
    except Exception as exc:  # pyogrio raises its own DataSourceError/DataLayerError
        raise MapError(f"cannot read map layer {p}: {str(exc).splitlines()[0]}") from None
    names = [str(n) for n in meta["fields"]]
    lower = {n.lower(): i for i, n in enumerate(names)}
    column = {
        attr: next((lower[c] for c in candidates if c in lower), None)
        for attr, candidates in FIELD_MAP.items()
    }
    geoms = shapely.from_wkb(geometry)
    crs = meta.get("crs") or "EPSG:4326"
    to_wgs = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
    coords: dict[int, tuple[float, float]] = {}
    key_to_id: dict[tuple[int, int], int] = {}
    chains = []
    for fid, geom in enumerate(geoms):
        if geom is None or geom.is_empty:
            continue
        tags = _tags(fields, column, fid)
        if tags is None or not is_drivable(tags):
            continue
        for part in shapely.get_parts(geom):
            xy = shapely.get_coordinates(part)
            if len(xy) < 2:
                continue
            lon, lat = to_wgs.transform(xy[:, 0], xy[:, 1])
            ids = []
            for a, b in zip(lon, lat, strict=True):
                key = (round(a * 1e7), round(b * 1e7))
                if key not in key_to_id:
                    key_to_id[key] = -(len(key_to_id) + 1)
                    coords[key_to_id[key]] = (float(a), float(b))
                ids.append(key_to_id[key])
            chains.append((make_way(fid, tags, country), np.asarray(ids, dtype=np.int64)))
    if not chains:
        raise MapError(f"map layer {p} has no drivable road lines")
    node_ids = np.fromiter(coords.keys(), dtype=np.int64, count=len(coords))
    lonlat = np.array(list(coords.values()), dtype=np.float64).reshape(-1, 2)
    return RoadNetwork.from_ways(chains, node_ids, lonlat[:, 0], lonlat[:, 1], country=country)


def _tags(fields: list[np.ndarray], column: dict[str, int | None], fid: int) -> dict[str, str] | None:
    """OSM-style tags of feature ``fid``; ``None`` for a line closed to traffic."""

    def value(attr: str) -> str | None:
        i = column[attr]
        if i is None:
            return None
        v = fields[i][fid]
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return None
        text = str(v).strip()
        return text[:-2] if text.endswith(".0") else text

    tags: dict[str, str] = {}
    cls = (value("highway") or "").lower()
    tags["highway"] = cls if cls in _OSM_CLASSES else "unclassified"
    direction = value("oneway")
    if direction is not None:
        d = direction.lower()
        if d in _NO_TRAFFIC:
            return None
        tags["oneway"] = _DIRECTION.get(d, d)
    for attr in ("maxspeed", "lanes", "width", "name"):
        v = value(attr)
        if v:
            tags[attr] = v
    return tags
