"""Inputs of a ride: GPS files (GPX, FIT, NMEA, CSV, GoPro telemetry), the accelerometer, the video
and the ride folder that holds them; imported on first use."""

from curveguard._lazy import lazy_exports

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
