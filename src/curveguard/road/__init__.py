"""The road: profiles over arc length, the network from a map (OSM or a GIS layer), routes through
it, elevation from a DEM and the one definition of a curve; imported on first use (the DEM reader
brings scipy's interpolation, which matching a trace does not need)."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.road.curves import find_curves as find_curves
    from curveguard.road.elevation import Dem as Dem
    from curveguard.road.maps import load_map as load_map
    from curveguard.road.network import RoadNetwork as RoadNetwork
    from curveguard.road.profile import RoadProfile as RoadProfile
    from curveguard.road.route import RouteProfile as RouteProfile
    from curveguard.road.route import profile_along as profile_along
    from curveguard.road.route import route_via as route_via

_WHERE = {
    "find_curves": "curves",
    "Dem": "elevation",
    "load_map": "maps",
    "RoadNetwork": "network",
    "RoadProfile": "profile",
    "RouteProfile": "route",
    "profile_along": "route",
    "route_via": "route",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
