"""Inputs of a ride: GPS files (GPX, FIT, NMEA, CSV, GoPro telemetry), the accelerometer, the video
and the ride folder that holds them; imported on first use."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.sources.gps import CleanReport as CleanReport
    from curveguard.sources.gps import GpsTrace as GpsTrace
    from curveguard.sources.gps import clean as clean
    from curveguard.sources.gps import read_gps as read_gps
    from curveguard.sources.ride import RideConfig as RideConfig
    from curveguard.sources.ride import RideFolder as RideFolder
    from curveguard.sources.ride import find_ride as find_ride
    from curveguard.sources.ride import find_rides as find_rides

_WHERE = {
    "CleanReport": "gps",
    "GpsTrace": "gps",
    "clean": "gps",
    "read_gps": "gps",
    "RideConfig": "ride",
    "RideFolder": "ride",
    "find_ride": "ride",
    "find_rides": "ride",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
