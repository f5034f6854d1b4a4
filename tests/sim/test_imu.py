"""The simulated accelerometer: analytic specific forces, and its forward axis integrates to the ride's
speed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2, Vehicle
from curveguard.sim.imu import ImuOptions, imu_samples, specific_force
from curveguard.sim.rider import RiderStyle, ride_motion
from curveguard.sim.roads import Segment, road_from_segments

G = GRAVITY_MPS2


def _one(**kw: float) -> np.ndarray:
    args = {"accel_mps2": 0.0, "speed_mps": 0.0, "yaw_rate_rps": 0.0, "roll_rad": 0.0, "grade": 0.0} | kw
    return specific_force(*(np.array([args[k]]) for k in ("accel_mps2", "speed_mps", "yaw_rate_rps",
                                                             "roll_rad", "grade")),
                          pitch_rad=kw.get("pitch_rad", 0.0))[0]  # fmt: skip


def test_specific_force_in_analytic_cases() -> None:
    assert _one() == pytest.approx([0.0, 0.0, -G])  # standing level
    assert _one(accel_mps2=2.0) == pytest.approx([2.0, 0.0, -G])
    theta = math.atan(0.1)  # riding steadily up a 10 % grade: gravity pulls back, the sensor reads it
    assert _one(speed_mps=15.0, grade=0.1) == pytest.approx([G * math.sin(theta), 0, -G * math.cos(theta)])
    # a balanced turn: no side force, the seat pressed by g / cos φ
    u, w = 20.0, 0.3
    phi = math.atan(u * w / G)
    assert _one(speed_mps=u, yaw_rate_rps=w, roll_rad=phi) == pytest.approx([0.0, 0.0, -G / math.cos(phi)])
    # a sensor pitched nose-up by δ on a bike at rest reads g·sin δ forward
    assert _one(pitch_rad=0.02)[0] == pytest.approx(G * math.sin(0.02))


def test_forward_axis_integrates_to_the_rides_speed() -> None:
    road = road_from_segments(
        [Segment(300.0), Segment(80.0, 1 / 40.0), Segment(300.0, 0.0, 0.06), Segment(80.0, -1 / 60.0)],
        speed_limit_mps=25.0,
    )
    motion = ride_motion(road, Vehicle(), RiderStyle(), np.random.default_rng(3))
    opts = ImuOptions(noise_mps2=0.0, mount_pitch_sigma_deg=0.0, dive_deg_per_mps2=0.0)
    imu = imu_samples(motion, road, 1e9, opts, np.random.default_rng(0))
    q = motion.at_time(imu["time"])
    grade = np.interp(q["s_m"], road.s_m, road.grade)
    assert grade.max() > 0.05  # the ride climbs
    u_dot = imu["ax"] - G * np.sin(np.arctan(grade))
    # the speed from the accelerometer alone (trapezoids) against the ride's own
    dt = np.diff(imu["time"])
    speed = q["speed_mps"][0] + np.concatenate([[0.0], np.cumsum(0.5 * (u_dot[1:] + u_dot[:-1]) * dt)])
    assert np.abs(speed - q["speed_mps"]).max() < 0.1
    assert np.ptp(q["speed_mps"]) > 5.0  # it brakes and accelerates


def test_mounting_pitch_and_noise_as_drawn() -> None:
    road = road_from_segments([Segment(600.0)], speed_limit_mps=20.0)
    motion = ride_motion(road, Vehicle(), RiderStyle(), np.random.default_rng(0))
    imu = imu_samples(motion, road, 20.0, ImuOptions(), np.random.default_rng(4))
    q = motion.at_time(imu["time"])
    mount = float(imu["mount_pitch_rad"][0])
    steady = np.abs(q["accel_mps2"]) < 1e-6
    resid = imu["ax"][steady] - G * math.sin(mount)
    assert resid.std() == pytest.approx(1.0, rel=0.1)  # the vibration noise
    assert abs(resid.mean()) < 0.1
    assert imu["time"].size == 2000


def test_the_gyroscope_reads_the_roll_and_yaw_rates(tmp_path) -> None:
    from curveguard.sim.imu import write_imu_csv
    from curveguard.sources.imu import read_imu_csv

    road = road_from_segments(
        [Segment(200.0), Segment(120.0, 1 / 50.0), Segment(200.0)], speed_limit_mps=20.0
    )
    motion = ride_motion(road, Vehicle(), RiderStyle(), np.random.default_rng(2))
    opts = ImuOptions(noise_mps2=0.0, mount_pitch_sigma_deg=0.0, dive_deg_per_mps2=0.0, gyro_noise_rps=0.0)
    imu = imu_samples(motion, road, 1e9, opts, np.random.default_rng(0))
    q = motion.at_time(imu["time"])
    roll = q["roll_rad"]
    assert np.abs(roll).max() > 0.3  # it leans into the curve and out again
    assert imu["gx"] == pytest.approx(np.gradient(roll, imu["time"]), abs=1e-9)
    assert imu["gz"] == pytest.approx(q["yaw_rate_rps"] * np.cos(roll), abs=1e-9)
    assert imu["gy"] == pytest.approx(q["yaw_rate_rps"] * np.sin(roll), abs=1e-9)
    write_imu_csv(tmp_path / "imu.csv", imu)
    back = read_imu_csv(tmp_path / "imu.csv")
    assert back.roll_rate_rps is not None
    assert back.roll_rate_rps == pytest.approx(imu["gx"], abs=1e-4)


@pytest.mark.parametrize(
    "kw", [{"rate_hz": 5.0}, {"noise_mps2": -1.0}, {"dive_deg_per_mps2": math.nan}, {"gyro_noise_rps": -0.1}]
)
def test_options_out_of_range_are_refused(kw: dict) -> None:
    with pytest.raises(InputError):
        ImuOptions(**kw)
