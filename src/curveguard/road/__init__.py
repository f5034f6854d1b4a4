"""The road: profiles over arc length, the network from a map (OSM or a GIS layer), routes through
it, elevation from a DEM and the one definition of a curve; imported on first use (the DEM reader
brings scipy's interpolation, which matching a trace does not need)."""

from curveguard._lazy import lazy_exports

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
