"""Inputs of a ride: GPS files, GoPro telemetry (and, later, video and ride folders)."""
