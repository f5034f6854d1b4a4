"""The ride's own sensors as the live path takes them: ``imu.csv`` or a GoPro's telemetry as means
over each frame period (the along-track filter's accelerometer, the plans' roll rate), and, for a
ride without a camera, the lean that stands in for RNet's (:mod:`curveguard.pipeline.lean`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from curveguard.pipeline.lean import TrackLean

if TYPE_CHECKING:
    from curveguard.sources.gps import GpsTrace
    from curveguard.sources.ride import RideFolder

ImuMeans = tuple[
    NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]
]
"""Accelerometer window ends (s), forward specific force means (m/s²) and sample counts; gyroscope
window ends (s) and roll-rate means (rad/s): the tail of the fields of a
:class:`~curveguard.pipeline.stream.SensorFeed`."""


def imu_feed(
    ride: RideFolder, trace: GpsTrace, offset_s: float, period_s: float, notes: list[str]
) -> ImuMeans:
    """The ride's inertial sensor as ``period_s`` means on the video's clock, for the along-track
    filter and the plans' roll rate: the folder's ``imu.csv`` where it has one (its ``gx`` as the
    roll rate where given), else the accelerometer of a GoPro's telemetry (``trace.imu``, camera
    axes) with its forward axis found against the GPS speed, and its gyroscope's rate about that
    axis (:mod:`curveguard.sources.mounting`); nothing where neither can be had. What was used, or
    why not, goes to ``notes``. ``offset_s``: GPS time = video time + offset."""
    from curveguard.errors import ImuError
    from curveguard.sources.imu import read_imu_csv, window_means
    from curveguard.sources.mounting import camera_accelerometer, camera_roll_rate

    none = np.zeros(0)
    if ride.imu is not None:
        imu = read_imu_csv(ride.imu).on_video_clock(trace.utc0, offset_s)
        gyro = ""
        gyro_t, gyro_mean = none, none
        if imu.roll_rate_rps is not None and np.isfinite(imu.roll_rate_rps).any():
            gyro_t, gyro_mean, _ = window_means(imu.time_s, imu.roll_rate_rps, period_s)
            gyro = ", with a gyroscope's roll rate"
        notes.append(
            f"accelerometer: {ride.imu.name}, {imu.time_s.size} samples at {imu.rate_hz:.0f} Hz{gyro}"
        )
        return (*window_means(imu.time_s, imu.forward_mps2, period_s), gyro_t, gyro_mean)
    nothing: ImuMeans = (none, none, np.zeros(0, np.int64), none, none)
    if trace.imu is None or not trace.imu.accel.shape[0]:
        return nothing
    try:
        camera, mounting = camera_accelerometer(trace)
    except ImuError as exc:
        notes.append(f"camera accelerometer not used: {exc}")
        return nothing
    axis = ", ".join(f"{v:+.2f}" for v in mounting.forward)
    notes.append(
        f"accelerometer: the camera's ({trace.source}), {camera.time_s.size} samples at "
        f"{camera.rate_hz:.0f} Hz; forward axis ({axis}) in its axes, found against the GPS "
        f"speed (correlation {mounting.correlation:.2f}, gain {mounting.gain:.2f})"
    )
    gyro_t, gyro_mean = none, none
    if trace.imu.gyro.shape[0]:
        try:
            t_rate, rate = camera_roll_rate(trace, mounting)
        except ImuError as exc:
            notes.append(f"camera gyroscope not used: {exc}")
        else:
            gyro_t, gyro_mean, _ = window_means(t_rate - offset_s, rate, period_s)
            notes.append("gyroscope: the camera's, its rate about that axis as the roll rate")
    return (*window_means(camera.time_s - offset_s, camera.forward_mps2, period_s), gyro_t, gyro_mean)


def track_lean(ride: RideFolder, trace: GpsTrace, means: ImuMeans, notes: list[str]) -> TrackLean:
    """The lean of a ride without a camera (:mod:`curveguard.pipeline.lean`): ``imu.csv``'s
    ``roll_deg`` where given, else its gyroscope's roll rate (``means``, the along-track filter's
    means) over the GPS track's lean, else that lean alone; said in ``notes``."""
    from curveguard.sources.imu import read_imu_csv

    logger = (np.zeros(0), np.zeros(0))
    if ride.imu is not None:
        imu = read_imu_csv(ride.imu).on_video_clock(trace.utc0, 0.0)
        if imu.roll_rad is not None:
            logger = (imu.time_s, imu.roll_rad)
    lean = TrackLean(logger, (means[3], means[4]))
    notes.append(f"no camera: lane position at the lane centre, lean from the {lean.source}")
    return lean
