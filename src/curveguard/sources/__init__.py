"""Inputs of a ride: GPS files (GPX, FIT, NMEA, CSV, GoPro telemetry), the accelerometer, the video
and the ride folder that holds them."""

from curveguard.sources.gps import CleanReport, GpsTrace, clean, read_gps
from curveguard.sources.ride import RideConfig, RideFolder, find_ride, find_rides

__all__ = [
    "CleanReport",
    "GpsTrace",
    "RideConfig",
    "RideFolder",
    "clean",
    "find_ride",
    "find_rides",
    "read_gps",
]
