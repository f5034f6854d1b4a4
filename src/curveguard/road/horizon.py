"""The electronic horizon: the most probable road ahead when no route is known.

From a position and heading, the rider is placed on the nearest segment that runs the way they
head; from there the path ahead is grown one junction at a time, choosing at each node, among the
segments leaving it (not turning back), by these rules in order — the rules of the ADASIS "most
probable path" (ADASIS v2 Protocol, ERTICO, 2010), reduced to what an OSM map knows:

1. the same way, or a way of the same name or ref;
2. the higher road class;
3. the smallest turn angle.

Turns sharper than :data:`MAX_TURN_DEG` are taken only where nothing else leaves the node. The
path ends after the requested length, at a dead end, or where it would come back on itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import InputError
from curveguard.road.elevation import Dem
from curveguard.road.network import RoadNetwork
from curveguard.road.profile import RoadProfile
from curveguard.road.route import RouteProfile, profile_along

MAX_TURN_DEG = 120.0
SNAP_RADIUS_M = 30.0
HEADING_TOLERANCE_DEG = 75.0

CLASS_RANK = {
    "motorway": 8, "trunk": 7, "primary": 6, "secondary": 5, "tertiary": 4, "unclassified": 3,
    "residential": 3, "living_street": 1, "motorway_link": 7, "trunk_link": 6, "primary_link": 5,
    "secondary_link": 4, "tertiary_link": 3,
}  # fmt: skip


@dataclass(frozen=True, eq=False)
class Horizon:
    """The most probable path ahead and its profile."""

    route: RouteProfile
    """Profile of the whole path, from the start of the segment the rider is on."""
    start_s_m: float
    """Where the rider is along ``route``, m."""

    def road_ahead(self, length_m: float, ds_m: float = 1.0) -> RoadProfile:
        """The profile of the next ``length_m`` metres from the rider (held at the path's end if it
        ends sooner: a dead end or the edge of the map)."""
        return self.route.profile.ahead(self.start_s_m, length_m, ds_m, pad=True)


def _angle(a: float | np.ndarray, b: float | np.ndarray) -> np.ndarray:
    return np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)


def most_probable_path(
    net: RoadNetwork, lon: float, lat: float, heading_deg: float, length_m: float
) -> tuple[NDArray[np.int64], float]:
    """Node path ahead of a rider at (lon, lat) heading ``heading_deg`` (compass: 0 north, 90 east)
    for at least ``length_m`` metres where the map allows; and the rider's distance along its
    first segment, m."""
    x, y = net.to_xy(np.array([lon]), np.array([lat]))
    cand = net.segments_within(float(x[0]), float(y[0]), SNAP_RADIUS_M)
    if cand.size == 0:
        raise InputError(f"no drivable road within {SNAP_RADIUS_M:.0f} m of ({lat:.6f}, {lon:.6f})")
    heading = np.radians(90.0 - heading_deg)  # compass → counter-clockwise from east
    off = _angle(net.seg_heading_rad(cand), heading)
    cand = cand[off <= np.radians(HEADING_TOLERANCE_DEG)]
    if cand.size == 0:
        raise InputError(
            f"no road near ({lat:.6f}, {lon:.6f}) runs in the heading {heading_deg:.0f}° (one-way?)"
        )
    ax, ay = net.x_m[net.seg_from[cand]], net.y_m[net.seg_from[cand]]
    bx, by = net.x_m[net.seg_to[cand]], net.y_m[net.seg_to[cand]]
    vx, vy = bx - ax, by - ay
    t = np.clip(((x[0] - ax) * vx + (y[0] - ay) * vy) / np.maximum(vx**2 + vy**2, 1e-12), 0, 1)
    dist = np.hypot(ax + t * vx - x[0], ay + t * vy - y[0])
    score = dist + 10.0 * _angle(net.seg_heading_rad(cand), heading)  # 10 m per radian off the heading
    k = int(np.argmin(score))
    seg = int(cand[k])
    start = float(t[k] * np.hypot(vx[k], vy[k]))
    nodes = [int(net.seg_from[seg]), int(net.seg_to[seg])]
    travelled = float(net.seg_length_m[seg]) - start
    outgoing = net.outgoing_segments
    visited = set(nodes)
    while travelled < length_m:
        nxt = _choose(net, seg, outgoing)
        if nxt is None or int(net.seg_to[nxt]) in visited:
            break
        seg = nxt
        nodes.append(int(net.seg_to[seg]))
        visited.add(nodes[-1])
        travelled += float(net.seg_length_m[seg])
    return np.asarray(nodes, dtype=np.int64), start


def _choose(net: RoadNetwork, seg: int, outgoing: list[NDArray[np.int64]]) -> int | None:
    here, back = int(net.seg_to[seg]), int(net.seg_from[seg])
    options = outgoing[here]
    options = options[net.seg_to[options] != back]
    if options.size == 0:
        return None
    way = net.ways[int(net.seg_way[seg])]
    turn = _angle(net.seg_heading_rad(options), float(net.seg_heading_rad(np.array([seg]))[0]))

    def key(i: int) -> tuple[int, int, int, float]:
        w = net.ways[int(net.seg_way[options[i]])]
        same = int(net.seg_way[options[i]]) == int(net.seg_way[seg]) or bool(
            (way.name and w.name == way.name) or (way.ref and w.ref == way.ref)
        )
        sharp = int(np.degrees(turn[i]) > MAX_TURN_DEG)
        return (sharp, -int(same), -CLASS_RANK.get(w.highway, 0), float(turn[i]))

    return int(options[min(range(options.size), key=key)])


def horizon(
    net: RoadNetwork,
    lon: float,
    lat: float,
    heading_deg: float,
    length_m: float = 500.0,
    ds_m: float = 1.0,
    dem: Dem | None = None,
) -> Horizon:
    """The electronic horizon of ``length_m`` metres for a rider at (lon, lat) heading
    ``heading_deg`` (compass degrees), with its road profile every ``ds_m``."""
    nodes, start = most_probable_path(net, lon, lat, heading_deg, length_m)
    route = profile_along(net, nodes, ds_m=ds_m, dem=dem)
    return Horizon(route=route, start_s_m=min(start, route.profile.length_m))
