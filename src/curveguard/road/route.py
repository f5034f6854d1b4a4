"""The road profile along a route: curvature, grade, lane width and speed limit against s.

A route is a node path through a :class:`RoadNetwork` (from via points by shortest paths, or later
from a matched GPS trace). Its node chain is smoothed as one line (:mod:`curveguard.road.geometry`),
so junctions along the way invent no curves; each station s takes the attributes of the way it lies
on, in the direction of travel. Grade comes from a DEM when one is given, else from the altitude of
a matched GPS track, else from the ways' OSM ``incline``, else the road is taken as flat — and the
result says which (``grade_source``).
Left-hand-traffic countries are mirrored (κ → −κ, DESIGN §2).
"""

from __future__ import annotations

import collections
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard._io import atomic_open
from curveguard.errors import InputError, NoRouteError
from curveguard.road.elevation import Dem, grade_from_dem, smoothed_grade
from curveguard.road.geometry import DEFAULT_JITTER_M, jitter_to_smooth_for, node_jitter_m, smooth_centreline
from curveguard.road.lanes import LEFT_HAND_TRAFFIC
from curveguard.road.network import RoadNetwork
from curveguard.road.profile import RoadProfile

FloatArray = NDArray[np.float64]

MAX_CURVATURE = 0.5
"""Largest |κ| kept, 1/m (radius 2 m): a corner tighter than that is a junction turn taken at walking
pace, and a larger value would put the lane's far edge past the centre of curvature."""
MAX_SNAP_M = 200.0
GPS_ELEVATION_SMOOTHING_M = 60.0
"""Smoothing length for grades from GPS altitude, m: GPS heights scatter by several metres."""
"""A via point further than this from any drivable road is refused."""


@dataclass(frozen=True, eq=False)
class RouteProfile:
    """A road profile with where each station lies (lat, lon, way)."""

    profile: RoadProfile
    lat: FloatArray
    lon: FloatArray
    way_id: NDArray[np.int64]
    elevation_m: FloatArray | None
    grade_source: str
    """``dem``, ``gps`` (the altitude of a matched GPS track), ``incline`` (OSM tags) or ``flat`` (no
    elevation data: grade 0)."""
    mirrored: bool
    """Whether the route lies in a left-hand-traffic country and κ was mirrored."""
    nodes: NDArray[np.int64]
    """The route's node indices in the network."""
    node_jitter_m: float = DEFAULT_JITTER_M
    """The map nodes' position noise the curvature was smoothed for, m (read from the route's own
    nodes unless given: :func:`curveguard.road.geometry.node_jitter_m`)."""
    node_jitter_source: str = "route"
    """Where :attr:`node_jitter_m` came from: ``given``, ``route`` (its own nodes), ``around`` (the
    ways around a route too short to tell, :func:`surrounding_jitter_m`) or ``default``."""

    @property
    def jitter_note(self) -> str:
        """The node noise smoothed for, and where it came from, in words."""
        why = {
            "given": " (given)",
            "route": "",
            "around": " (read from the ways around the route, too short to tell its own)",
            "default": " (assumed: the route and the ways around it are too short to tell)",
        }[self.node_jitter_source]
        return f"{self.node_jitter_m:.2f} m of node noise{why}"

    def table(self) -> dict[str, np.ndarray]:
        """Columns of the ``curveguard profile`` CSV (DESIGN §5), SI units."""
        p = self.profile
        return {
            "s": p.s_m, "lat": self.lat, "lon": self.lon, "curvature": p.curvature, "grade": p.grade,
            "width": p.width_m, "speed_limit": p.speed_limit_mps, "way_id": self.way_id,
        }  # fmt: skip


def write_profile_csv(path: str | Path, route: RouteProfile) -> Path:
    """Write the ``curveguard profile`` CSV of a route (DESIGN §5; :meth:`RouteProfile.table`'s
    columns) atomically, one row per station: ``s`` (m, to 0.01), ``lat`` and ``lon`` (degrees, to
    1e-7), ``curvature`` (1/m, to 1e-6), ``grade`` (rise over run, to 1e-5), ``width`` (lane width,
    m, to 0.01), ``speed_limit`` (m/s, to 0.001) and ``way_id``. Returns ``path``."""
    table = route.table()
    with atomic_open(path) as fh:
        fh.write(",".join(table) + "\n")
        s, lat, lon, curvature, grade, width, limit, way = table.values()
        for i in range(len(s)):
            fh.write(
                f"{s[i]:.2f},{lat[i]:.7f},{lon[i]:.7f},{curvature[i]:.6f},{grade[i]:.5f},"
                f"{width[i]:.2f},{limit[i]:.3f},{int(way[i])}\n"
            )
    return Path(path)


def route_via(net: RoadNetwork, lonlat: list[tuple[float, float]]) -> NDArray[np.int64]:
    """Node path through the via points (lon, lat) in order, by shortest drivable paths."""
    if len(lonlat) < 2:
        raise InputError("a route needs at least two via points")
    lon, lat = np.array([p[0] for p in lonlat]), np.array([p[1] for p in lonlat])
    x, y = net.to_xy(lon, lat)
    seg, dist = net.nearest_segments(x, y)
    far = np.nonzero(dist > MAX_SNAP_M)[0]
    if far.size:
        i = int(far[0])
        raise InputError(
            f"via point {i + 1} ({lat[i]:.6f}, {lon[i]:.6f}) is {dist[i]:.0f} m "
            "from the nearest drivable road"
        )
    stops = []
    for i, s in enumerate(seg):
        a, b = int(net.seg_from[s]), int(net.seg_to[s])
        if i == 0:
            stops.append(a)
        elif i == len(seg) - 1:
            stops.append(b)
        else:
            da = np.hypot(net.x_m[a] - x[i], net.y_m[a] - y[i])
            db = np.hypot(net.x_m[b] - x[i], net.y_m[b] - y[i])
            stops.append(a if da <= db else b)
    path = [stops[0]]
    for a, b in itertools.pairwise(stops):
        leg = net.shortest_path(a, b)
        path.extend(int(n) for n in leg[1:])
    if len(path) < 2:
        raise NoRouteError("the via points snap to the same place: no route between them")
    return np.asarray(path, dtype=np.int64)


def profile_along(
    net: RoadNetwork,
    nodes: NDArray[np.int64],
    ds_m: float = 1.0,
    dem: Dem | None = None,
    jitter_m: float | None = None,
    use_advisory: bool = False,
    gps_elevation: tuple[FloatArray, FloatArray] | None = None,
) -> RouteProfile:
    """The profile along a node path, every ``ds_m`` metres.

    ``jitter_m`` is the map nodes' position noise, m, which sets how much the line is smoothed
    (None: read from the route's nodes, see :func:`~curveguard.road.geometry.smooth_centreline`).
    ``use_advisory`` takes the lower of the legal limit and a tagged advisory speed
    (``maxspeed:advisory``/``:practical``), as curve warning signs give it. ``gps_elevation`` gives
    elevations (m) measured along the path, at distances (m) along its node chain: the grade comes
    from them, smoothed over :data:`GPS_ELEVATION_SMOOTHING_M`, where there is no DEM.
    """
    segs = net.path_segments(nodes)
    source_jitter = "given"
    if jitter_m is None:
        estimate, source_jitter = node_jitter_m(net.x_m[nodes], net.y_m[nodes]), "route"
        if estimate is None:
            estimate = surrounding_jitter_m(net, nodes)
            source_jitter = "default" if estimate is None else "around"
        jitter_m = jitter_to_smooth_for(estimate)
    line = smooth_centreline(net.x_m[nodes], net.y_m[nodes], ds_m=ds_m, jitter_m=jitter_m)
    s = line.s_m
    # the segment each station lies on: between the stations of its end nodes
    node_s = line.node_s_m
    seg_at = np.clip(np.searchsorted(node_s, s, side="right") - 1, 0, segs.size - 1)
    station_seg = segs[seg_at]
    way_idx = net.seg_way[station_seg]
    forward = net.seg_forward[station_seg]
    ways = net.ways
    limit_kmh = np.array(
        [
            ways[w].limit_forward_kmh if f else ways[w].limit_backward_kmh
            for w, f in zip(way_idx, forward, strict=True)
        ]
    )
    if use_advisory:
        adv = np.array([ways[w].advisory_kmh or np.inf for w in way_idx])
        limit_kmh = np.minimum(limit_kmh, adv)
    width = np.array([ways[w].lane_width_m for w in way_idx])
    lon, lat = net.to_lonlat(line.x_m, line.y_m)
    elevation = None
    gps_ok = gps_elevation is not None and np.isfinite(gps_elevation[1]).sum() >= 5
    if dem is not None:
        elevation, grade = grade_from_dem(dem, lon, lat, s)
        source = "dem"
    elif gps_ok:
        assert gps_elevation is not None
        along, ele = (np.asarray(a, dtype=np.float64) for a in gps_elevation)
        good = np.isfinite(along) & np.isfinite(ele)
        chord = np.concatenate([[0.0], np.cumsum(net.seg_length_m[segs])])
        at = np.interp(along[good], chord, node_s)  # chord length along the nodes → smoothed s
        order = np.argsort(at)
        z = np.interp(s, at[order], ele[good][order])
        elevation, grade = smoothed_grade(s, z, GPS_ELEVATION_SMOOTHING_M)
        source = "gps"
    else:
        incl = np.array([ways[w].incline if ways[w].incline is not None else np.nan for w in way_idx])
        if np.isfinite(incl).any():
            grade = np.where(np.isfinite(incl), np.where(forward, incl, -incl), 0.0)
            source = "incline"
        else:
            grade = np.zeros_like(s)
            source = "flat"
    countries = collections.Counter(ways[w].country for w in way_idx)
    country = countries.most_common(1)[0][0] or net.country
    mirrored = bool(country in LEFT_HAND_TRAFFIC)
    kappa = np.clip(line.curvature, -MAX_CURVATURE, MAX_CURVATURE)
    if mirrored:
        kappa = -kappa
    profile = RoadProfile(s, kappa, np.clip(grade, -0.5, 0.5), width, limit_kmh / 3.6)
    return RouteProfile(
        profile=profile,
        lat=lat,
        lon=lon,
        way_id=np.array([ways[w].way_id for w in way_idx], dtype=np.int64),
        elevation_m=elevation,
        grade_source=source,
        mirrored=mirrored,
        nodes=np.asarray(nodes, dtype=np.int64),
        node_jitter_m=line.jitter_m,
        node_jitter_source=source_jitter,
    )


def surrounding_jitter_m(
    net: RoadNetwork, nodes: NDArray[np.int64], radius_m: float = 2000.0, max_ways: int = 200
) -> float | None:
    """The node noise of the ways around a route, m: the median of
    :func:`~curveguard.road.geometry.node_jitter_m` over the ways within ``radius_m`` of its nodes
    that have enough nodes to tell (at most ``max_ways`` of them, those with the most segments
    nearby); None where none has. For a route too short to read its own: the ways of one map were
    mostly drawn by the same hands and from the same imagery.
    """
    _, near = net.segments_near(net.x_m[nodes], net.y_m[nodes], radius_m)
    way_idx, count = np.unique(net.seg_way[near], return_counts=True)
    way_idx = way_idx[np.argsort(-count, kind="stable")][:max_ways]
    estimates = [node_jitter_m(net.x_m[chain], net.y_m[chain]) for chain in way_chains(net, way_idx)]
    told = [e for e in estimates if e is not None]
    return float(np.median(told)) if told else None


def way_chains(net: RoadNetwork, way_idx: NDArray[np.int64] | None = None) -> list[NDArray[np.int64]]:
    """The node chain (indices) of each way (``way_idx``; None: all), in the way's own node order;
    a way whose forward segments do not run as one chain is left out."""
    chosen = net.seg_forward if way_idx is None else net.seg_forward & np.isin(net.seg_way, way_idx)
    forward = np.nonzero(chosen)[0]
    by_way = forward[np.argsort(net.seg_way[forward], kind="stable")]
    cuts = np.nonzero(np.diff(net.seg_way[by_way]))[0] + 1
    chains = []
    for segs in np.split(by_way, cuts) if by_way.size else []:
        if np.all(net.seg_from[segs[1:]] == net.seg_to[segs[:-1]]):
            chains.append(np.r_[net.seg_from[segs], net.seg_to[segs[-1:]]])
    return chains
