"""Read OpenStreetMap files (``.osm.pbf``, ``.osm``, ``.osm.bz2``) into a :class:`RoadNetwork`.

pyosmium reads every format; ways are kept when they are drivable for a motorcycle: ``highway`` of
the classes in :data:`DRIVABLE` (motorway … residential, unclassified, living_street and the
``_link`` types), not an area, and not closed to motor vehicles by ``access``, ``vehicle``,
``motor_vehicle`` or ``motorcycle`` (a more specific tag wins: ``access=no`` with
``motorcycle=yes`` is open). Direction from ``oneway`` (``yes``/``true``/``1``, ``-1``/``reverse``,
``no``), implied for roundabouts and motorways.

The country of each way comes from the admin-level-2 boundaries in the file (a point-in-polygon
lookup of the way's middle node), else from ``addr:country`` tags, else from ``country`` given by
the caller; it decides default speed limits and the traffic side.
"""

from __future__ import annotations

import collections
from array import array
from pathlib import Path

import numpy as np
import osmium
import shapely

from curveguard.errors import MapError
from curveguard.road import lanes, speed
from curveguard.road.network import RoadNetwork, Way

DRIVABLE = frozenset(
    "motorway trunk primary secondary tertiary unclassified residential living_street "
    "motorway_link trunk_link primary_link secondary_link tertiary_link".split()
)
_CLOSED = {"no", "private", "agricultural", "forestry", "delivery", "emergency", "military"}
_OPEN = {"yes", "permissive", "designated", "destination", "customers"}
_KEPT = frozenset("highway name ref oneway junction lanes width est_width incline".split())
_KEPT_PREFIXES = ("maxspeed", "width:lanes")
"""The tags a way's attributes come from; the rest is dropped while reading (memory on big maps)."""
OSM_SUFFIXES = (".osm.pbf", ".pbf", ".osm", ".osm.bz2", ".osm.gz", ".osm.xml")


def is_osm_file(path: str | Path) -> bool:
    name = str(path).lower()
    return any(name.endswith(suffix) for suffix in OSM_SUFFIXES)


def motorcycle_allowed(tags: dict[str, str]) -> bool:
    """Whether a motorcycle may use the way, the most specific access tag deciding.

    >>> motorcycle_allowed({"access": "no", "motorcycle": "yes"})
    True
    >>> motorcycle_allowed({"motor_vehicle": "private"})
    False
    """
    for key in ("motorcycle", "motor_vehicle", "vehicle", "access"):
        value = tags.get(key)
        if value in _OPEN:
            return True
        if value in _CLOSED:
            return False
    return True


def oneway_of(tags: dict[str, str]) -> int:
    """+1, −1 or 0 from ``oneway``, with roundabouts and motorways one-way unless tagged otherwise.

    >>> oneway_of({"oneway": "-1"}), oneway_of({"junction": "roundabout"}), oneway_of({"highway": "primary"})
    (-1, 1, 0)
    """
    value = tags.get("oneway", "").lower()
    if value in ("yes", "true", "1"):
        return 1
    if value in ("-1", "reverse"):
        return -1
    if value in ("no", "false", "0", "alternating", "reversible"):
        return 0
    if tags.get("junction") in ("roundabout", "circular") or tags.get("highway") in (
        "motorway",
        "motorway_link",
    ):
        return 1
    return 0


def is_drivable(tags: dict[str, str]) -> bool:
    return (
        tags.get("highway") in DRIVABLE
        and tags.get("area") != "yes"
        and motorcycle_allowed(tags)
        and tags.get("construction") is None
    )


def make_way(way_id: int, tags: dict[str, str], country: str | None) -> Way:
    """A :class:`Way` with its speed limits, lane width and incline resolved from the tags."""
    oneway = oneway_of(tags)
    fwd, source = speed.effective_limit_kmh(tags, country, forward=True)
    bwd, _ = speed.effective_limit_kmh(tags, country, forward=False)
    width, width_source = lanes.lane_width_m(tags, oneway != 0)
    return Way(
        way_id=way_id,
        highway=tags.get("highway", "road"),
        name=tags.get("name", ""),
        ref=tags.get("ref", ""),
        oneway=oneway,
        limit_forward_kmh=fwd,
        limit_backward_kmh=bwd,
        limit_source=source,
        advisory_kmh=speed.advisory_kmh(tags),
        lane_width_m=width,
        lane_width_source=width_source,
        incline=lanes.incline_grade(tags.get("incline")),
        country=country,
    )


def read_osm(path: str | Path, country: str | None = None) -> RoadNetwork:
    """The drivable network of an OSM file. ``country`` (ISO alpha-2) overrides the country found
    in the data."""
    p = Path(path)
    if not p.is_file():
        raise MapError(f"map file not found: {p}")
    if p.stat().st_size == 0:
        raise MapError(f"map file {p} is empty")
    chains: list[tuple[int, dict[str, str], list[int]]] = []
    refs, lons, lats = array("q"), array("d"), array("d")
    boundaries: list[tuple[str, shapely.Geometry]] = []
    addr: collections.Counter[str] = collections.Counter()
    try:
        fp = (
            osmium.FileProcessor(str(p))
            .with_locations()
            .with_areas(osmium.filter.TagFilter(("boundary", "administrative")))
            .with_filter(osmium.filter.KeyFilter("highway", "boundary", "addr:country"))
        )
        for obj in fp:
            if isinstance(obj, osmium.osm.Way):
                tags = dict(obj.tags)
                if "addr:country" in tags:
                    addr[tags["addr:country"].upper()] += 1
                if not is_drivable(tags):
                    continue
                tags = {k: v for k, v in tags.items() if k in _KEPT or k.startswith(_KEPT_PREFIXES)}
                ids = []
                for n in obj.nodes:
                    loc = n.location
                    if loc.valid():
                        refs.append(n.ref)
                        lons.append(loc.lon)
                        lats.append(loc.lat)
                        ids.append(n.ref)
                chains.append((obj.id, tags, ids))
            elif (
                isinstance(obj, osmium.osm.Area)
                and obj.tags.get("admin_level") == "2"
                and obj.tags.get("boundary") == "administrative"
            ):
                iso = obj.tags.get("ISO3166-1:alpha2") or obj.tags.get("ISO3166-1")
                if iso:
                    geom = _area_geometry(obj)
                    if geom is not None:
                        boundaries.append((iso.upper()[:2], geom))
            elif isinstance(obj, osmium.osm.Node) and "addr:country" in obj.tags:
                addr[obj.tags["addr:country"].upper()] += 1
    except RuntimeError as exc:
        raise MapError(f"cannot read OSM file {p}: {exc}") from None
    if not chains:
        raise MapError(f"map {p} has no drivable roads (motorway … residential)")
    main = country.upper() if country else (addr.most_common(1)[0][0] if addr else None)
    ref_arr = np.frombuffer(refs, dtype=np.int64)
    lon_arr, lat_arr = np.frombuffer(lons, dtype=np.float64), np.frombuffer(lats, dtype=np.float64)
    countries = _way_countries(chains, ref_arr, lon_arr, lat_arr, boundaries) if country is None else {}
    if country is None and countries:
        main = collections.Counter(countries.values()).most_common(1)[0][0]
    ways = [
        (make_way(way_id, tags, countries.get(way_id, main)), np.asarray(ids, dtype=np.int64))
        for way_id, tags, ids in chains
    ]
    return RoadNetwork.from_ways(ways, ref_arr, lon_arr, lat_arr, country=main)


def _area_geometry(area: osmium.osm.Area) -> shapely.Geometry | None:
    polys = []
    for outer in area.outer_rings():
        shell = [(n.lon, n.lat) for n in outer]
        holes = [[(n.lon, n.lat) for n in inner] for inner in area.inner_rings(outer)]
        if len(shell) >= 4:
            polys.append(shapely.Polygon(shell, holes))
    if not polys:
        return None
    return shapely.make_valid(shapely.MultiPolygon(polys))


def _way_countries(
    chains: list[tuple[int, dict[str, str], list[int]]],
    refs: np.ndarray,
    lon: np.ndarray,
    lat: np.ndarray,
    boundaries: list[tuple[str, shapely.Geometry]],
) -> dict[int, str]:
    """Country of each way's middle node, smaller countries first (an enclave such as Monaco lies
    inside its neighbour's outer ring)."""
    if not boundaries:
        return {}
    known, first = np.unique(refs, return_index=True)
    mids = np.array([ids[len(ids) // 2] for _, _, ids in chains if ids], dtype=np.int64)
    way_ids = [way_id for way_id, _, ids in chains if ids]
    at = first[np.searchsorted(known, mids)]
    x, y = lon[at], lat[at]
    out: dict[int, str] = {}
    for iso, geom in sorted(boundaries, key=lambda b: b[1].area):
        for i in np.nonzero(shapely.contains_xy(geom, x, y))[0]:
            out.setdefault(way_ids[i], iso)
    return out
