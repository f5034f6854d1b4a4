"""The road: profiles over arc length (and, later, networks and maps)."""

from curveguard.road.profile import RoadProfile

__all__ = ["RoadProfile"]
