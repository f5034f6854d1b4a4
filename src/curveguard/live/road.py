"""The road the live path plans on: a route known before the ride (a navigator's, matched to the map
once) or, where none is given or the rider has left it, the electronic horizon — the most probable
path ahead (:mod:`curveguard.road.horizon`) from where the rider is and heads, rebuilt before the
rider nears its end and whenever the fixes leave it.

A rebuilt road keeps the nodes of the old one behind the rider (``behind_m``), so that the fixes of
the last seconds, replayed into the new road's stream, still lie on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import InputError
from curveguard.road.elevation import Dem
from curveguard.road.horizon import most_probable_path
from curveguard.road.network import RoadNetwork
from curveguard.road.route import RouteProfile, profile_along
from curveguard.sources.gps import GpsTrace

PLANNED, HORIZON = "planned route", "most probable path"
"""Where a live road came from."""


@dataclass(frozen=True, eq=False)
class LiveRoad:
    """One road of the live path and where it came from."""

    route: RouteProfile
    kind: str
    """:data:`PLANNED` or :data:`HORIZON`."""

    @property
    def length_m(self) -> float:
        return self.route.profile.length_m


def planned_road(net: RoadNetwork, route: GpsTrace, dem: Dem | None = None) -> LiveRoad:
    """The road along a route known before the ride: a track (a navigator's route, a ride's GPS
    file) matched to the map and profiled as ``analyze`` profiles a ride's track — its own
    elevations give the grade where there is no DEM."""
    from curveguard.matching.along import profile_along_trace

    profile, _ = profile_along_trace(net, route, ds_m=1.0, dem=dem)
    return LiveRoad(profile, PLANNED)


def horizon_road(
    net: RoadNetwork,
    lon: float,
    lat: float,
    heading_deg: float,
    ahead_m: float,
    dem: Dem | None = None,
    previous: LiveRoad | None = None,
    behind_m: float = 300.0,
) -> LiveRoad:
    """The most probable path ahead of a rider at (lon, lat) heading ``heading_deg`` (compass
    degrees) for ``ahead_m`` metres, preceded by up to ``behind_m`` metres of ``previous``'s nodes
    where the new path starts on them. Raises :class:`~curveguard.errors.InputError` where no road
    near the rider runs the way he heads (off the map)."""
    nodes, _ = most_probable_path(net, lon, lat, heading_deg, ahead_m)
    if previous is not None:
        nodes = _after_behind(net, previous.route.nodes, nodes, behind_m)
    return LiveRoad(profile_along(net, nodes, ds_m=1.0, dem=dem), HORIZON)


def _after_behind(
    net: RoadNetwork, old: NDArray[np.int64], new: NDArray[np.int64], behind_m: float
) -> NDArray[np.int64]:
    """``new`` preceded by the nodes of ``old`` up to ``behind_m`` before its first node, where
    ``old`` runs into that node; ``new`` alone otherwise."""
    at = np.nonzero(old == new[0])[0]
    if not at.size or at[-1] == 0:
        return new
    k = int(at[-1])
    seg_len = np.hypot(np.diff(net.x_m[old[: k + 1]]), np.diff(net.y_m[old[: k + 1]]))
    back = np.concatenate([[0.0], np.cumsum(seg_len[::-1])])  # distance back from node k
    first = max(k - int(np.searchsorted(back, behind_m)), 0)
    behind = old[first:k]
    if np.intersect1d(behind, new).size:  # the path ahead comes back on the one behind: not joined
        return new
    return np.concatenate([behind, new]).astype(np.int64)


def heading_deg(lat0: float, lon0: float, lat1: float, lon1: float) -> float:
    """The compass heading from one position to another, degrees (0 north, 90 east), by the local
    flat-earth approximation (positions metres apart); NaN where they coincide.

    >>> round(heading_deg(45.0, 6.0, 45.001, 6.0), 1), round(heading_deg(45.0, 6.0, 45.0, 6.001), 1)
    (0.0, 90.0)
    """
    north = math.radians(lat1 - lat0)
    east = math.radians(lon1 - lon0) * math.cos(math.radians(0.5 * (lat0 + lat1)))
    if north == 0.0 and east == 0.0:
        return math.nan
    return math.degrees(math.atan2(east, north)) % 360.0


def off_map_message(lat: float, lon: float, exc: InputError) -> str:
    """What the rider is told where no road can be built: one line."""
    return f"off the map at ({lat:.5f}, {lon:.5f}): {exc}"
