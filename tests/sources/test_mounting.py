"""An accelerometer in the camera's axes (a GoPro's ACCL): its forward axis found against the GPS
speed on simulated rides with a known mounting, and refused where a ride cannot tell it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from curveguard.errors import ImuError
from curveguard.params import Vehicle
from curveguard.sim.imu import ImuOptions, imu_samples
from curveguard.sim.rider import RiderStyle, ride_motion
from curveguard.sim.roads import random_road
from curveguard.sources.gps import ImuSamples, clean, read_gps
from curveguard.sources.mounting import calibrate_forward, camera_accelerometer

GPMF = Path(__file__).resolve().parents[1] / "data" / "gpmf"


def _ride(seed: int, seconds: float = 180.0) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """A simulated country ride's accelerometer (the sensor's axes: x forward, y right, z down; its
    vibration, mounting and suspension pitch) and its GPS speed, 1 Hz with 0.3 m/s of noise."""
    road = random_road(6000, seed=seed)
    motion = ride_motion(road, Vehicle(), RiderStyle(), np.random.default_rng(seed))
    imu = imu_samples(motion, road, seconds, ImuOptions(), np.random.default_rng(seed + 1))
    t_gps = np.arange(0.0, seconds, 1.0)
    speed = motion.at_time(t_gps)["speed_mps"] + np.random.default_rng(seed + 2).normal(0, 0.3, t_gps.size)
    return imu, t_gps, speed


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_forward_axis_of_a_turned_sensor_is_found(seed: int) -> None:
    imu, t_gps, speed = _ride(seed)
    bike = np.c_[imu["ax"], imu["ay"], imu["az"]]
    turn = Rotation.random(random_state=seed)  # the camera, mounted any way round
    camera = turn.apply(bike)
    m = calibrate_forward(imu["time"], camera, t_gps, speed)
    truth = turn.apply([1.0, 0.0, 0.0])
    # the axis found is the bike's level forward axis, at right angles to the mean specific force:
    # it is off the sensor's x axis by the sensor's mounting pitch (drawn, σ 1.5°) and 2.5° more
    pitch = imu["mount_pitch_rad"][0]
    assert np.degrees(np.arccos(np.clip(m.forward @ truth, -1, 1))) < abs(np.degrees(pitch)) + 2.5
    assert m.correlation > 0.8 and 0.85 < m.gain < 1.15
    # read through it, the forward specific force is the sensor's own less the mounting's g·sin δ
    diff = m.forward_mps2(camera) - imu["ax"]
    assert np.median(diff) == pytest.approx(-9.81 * np.sin(pitch), abs=0.1)
    assert np.std(diff) < 0.1


def test_a_ride_at_constant_speed_cannot_tell_the_axis() -> None:
    t = np.arange(0.0, 120.0, 0.01)
    accel = np.c_[np.zeros_like(t), np.zeros_like(t), np.full_like(t, -9.81)]
    accel += np.random.default_rng(0).normal(0, 1.0, accel.shape)
    with pytest.raises(ImuError, match="barely changes"):
        calibrate_forward(t, accel, t[::100], np.full(120, 20.0))


def test_an_accelerometer_that_does_not_follow_the_speed_is_not_trusted() -> None:
    imu, t_gps, speed = _ride(0)
    noise = np.random.default_rng(5).normal(0, 1.0, (imu["time"].size, 3)) + np.array([0.0, 0.0, -9.81])
    with pytest.raises(ImuError, match="poorly"):
        calibrate_forward(imu["time"], noise, t_gps, speed)


def test_a_real_gopro_clip_is_too_short_to_calibrate() -> None:
    # HERO7's 17 s sample: its ACCL and GPS5 read, on the trace's clock, but 17 s cannot tell the axis
    trace, _ = clean(read_gps(GPMF / "hero7.raw"))
    assert trace.imu is not None and trace.imu.accel.shape == (3369, 3)
    assert trace.imu.accel_time_s[0] == pytest.approx(0.0, abs=0.1)
    with pytest.raises(ImuError, match=r"overlap for 1[67] s"):
        camera_accelerometer(trace)


def test_a_trace_without_speed_or_accelerometer_is_refused() -> None:
    trace, _ = clean(read_gps(GPMF / "hero7.raw"))
    from dataclasses import replace

    with pytest.raises(ImuError, match="no accelerometer"):
        camera_accelerometer(replace(trace, imu=None))
    empty = ImuSamples(np.zeros(0), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)))
    with pytest.raises(ImuError, match="no accelerometer"):
        camera_accelerometer(replace(trace, imu=empty))
    with pytest.raises(ImuError, match="no GPS speed"):
        camera_accelerometer(replace(trace, speed_mps=np.full(trace.time_s.size, np.nan)))


def test_a_gyroscope_that_reads_nothing_is_refused() -> None:
    from dataclasses import replace

    from curveguard.sources.mounting import Mounting, camera_roll_rate

    t = np.arange(0.0, 120.0, 0.1)
    lat = 45.0 + 1e-4 * np.sin(t / 10.0)  # a track that wanders: it turns
    lon = 6.0 + 2e-4 * t
    trace, _ = clean(read_gps(GPMF / "hero7.raw"))
    trace = replace(
        trace, time_s=t, lat=lat, lon=lon, speed_mps=np.full(t.size, 15.0),
        imu=ImuSamples(t, np.zeros((t.size, 3)), t, np.zeros((t.size, 3))),
    )  # fmt: skip
    m = Mounting(np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, -1.0]), 1.0, 0.9, 100)
    with pytest.raises(ImuError, match="reads no turning"):
        camera_roll_rate(trace, m)
    with pytest.raises(ImuError, match="no gyroscope"):
        camera_roll_rate(replace(trace, imu=None), m)
