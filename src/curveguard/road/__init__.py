"""The road: profiles over arc length, the network from a map (OSM or a GIS layer), routes through
it, elevation from a DEM and the one definition of a curve."""

from curveguard.road.curves import find_curves
from curveguard.road.elevation import Dem
from curveguard.road.maps import load_map
from curveguard.road.network import RoadNetwork
from curveguard.road.profile import RoadProfile
from curveguard.road.route import RouteProfile, profile_along, route_via

__all__ = [
    "Dem",
    "RoadNetwork",
    "RoadProfile",
    "RouteProfile",
    "find_curves",
    "load_map",
    "profile_along",
    "route_via",
]
