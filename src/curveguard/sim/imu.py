"""A simulated inertial sensor on the bike: what an accelerometer fixed to the frame reads over a ride.

An accelerometer measures specific force, f = a − g (the acceleration less gravity), in its own
axes. In the road-aligned frame (x forward along the ground, y right, z down; SAE J670) a bike on a
grade θ = atan(grade) turning at yaw rate ω reads f = (u̇ + g·sin θ, u·ω, −g·cos θ). The sensor rolls
with the bike by φ about x (φ > 0 leaning right, DESIGN §2):

    f_y = u·ω·cos φ − g·cos θ·sin φ,      f_z = −u·ω·sin φ − g·cos θ·cos φ

(f_y = 0 and f_z = −g/cos φ in a balanced turn, tan φ = u·ω/g). Its x axis is pitched nose-up by
δ = δ_mount + k·u̇ against the bike's — a mounting error, and the pitch of the suspension (squat
when accelerating, dive when braking) — so that f_x = (u̇ + g·sin θ)·cos δ − f_z·sin δ. Each sample
adds white noise for the engine's and the road's vibration. The forward axis is then the planner's
a_x = u̇ + g·grade (DESIGN §3) up to the mounting bias g·sin δ/cos φ, the dive's few per cent and the
noise.

A gyroscope in the same housing reads the frame's angular rate: the roll rate φ̇ about x, and the
yaw rate ω about the vertical, which the rolled frame sees as ω·(0, sin φ, cos φ); the pitched
x axis reads ω_x = φ̇·cos δ − ω·cos φ·sin δ. So gx is the roll rate up to a few per cent of the yaw
rate (the mounting pitch) and its own noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard._io import atomic_open
from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2
from curveguard.road.profile import RoadProfile
from curveguard.sim.rider import RiderMotion

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ImuOptions:
    rate_hz: float = 100.0
    """Samples per second (10 … 1000)."""
    noise_mps2: float = 1.0
    """Standard deviation of the white vibration noise on each axis and sample, m/s² (≥ 0)."""
    mount_pitch_sigma_deg: float = 1.5
    """Standard deviation of the sensor's mounting pitch against the bike's frame, degrees (≥ 0):
    drawn once per ride."""
    dive_deg_per_mps2: float = 0.3
    """Pitch of the suspension per m/s² of the bike's acceleration (squat > 0 accelerating, dive
    braking), degrees per m/s² (≥ 0)."""
    gyro_noise_rps: float = 0.02
    """Standard deviation of the gyroscope's white noise on each axis and sample, rad/s (≥ 0)."""

    def __post_init__(self) -> None:
        if not 10.0 <= self.rate_hz <= 1000.0:
            raise InputError(f"the IMU rate must be within 10 … 1000 Hz, got {self.rate_hz:g}")
        for name in ("noise_mps2", "mount_pitch_sigma_deg", "dive_deg_per_mps2", "gyro_noise_rps"):
            if not getattr(self, name) >= 0:
                raise InputError(f"ImuOptions.{name} must be >= 0, got {getattr(self, name)}")


def specific_force(
    accel_mps2: FloatArray,
    speed_mps: FloatArray,
    yaw_rate_rps: FloatArray,
    roll_rad: FloatArray,
    grade: FloatArray,
    pitch_rad: FloatArray | float = 0.0,
) -> FloatArray:
    """(n, 3) specific force in the sensor's axes (x forward, y right, z down), m/s², of a bike with
    speed rate ``accel_mps2`` (u̇), speed, yaw rate, roll and the road's grade, the sensor pitched
    nose-up by ``pitch_rad`` (module docstring).

    A bike at rest on the level reads (0, 0, −g); a balanced turn reads no lateral force:

    >>> f = specific_force(np.array([0.0]), np.array([20.0]), np.array([0.2]), np.arctan([0.4 / 9.81 * 10]),
    ...                    np.array([0.0]))
    >>> bool(abs(f[0, 1]) < 1e-9)
    True
    """
    theta = np.arctan(grade)
    fx = accel_mps2 + GRAVITY_MPS2 * np.sin(theta)
    lat = speed_mps * yaw_rate_rps
    fy = lat * np.cos(roll_rad) - GRAVITY_MPS2 * np.cos(theta) * np.sin(roll_rad)
    fz = -lat * np.sin(roll_rad) - GRAVITY_MPS2 * np.cos(theta) * np.cos(roll_rad)
    fx_sensor = fx * np.cos(pitch_rad) - fz * np.sin(pitch_rad)
    return np.column_stack([fx_sensor, fy, fz])


def angular_rate(
    roll_rate_rps: FloatArray,
    yaw_rate_rps: FloatArray,
    roll_rad: FloatArray,
    pitch_rad: FloatArray | float = 0.0,
) -> FloatArray:
    """(n, 3) angular rate in the sensor's axes (x forward, y right, z down), rad/s, of a bike
    rolling at φ̇ and turning at yaw rate ω with roll φ, the sensor pitched by ``pitch_rad``
    (module docstring).

    A steady right-hand turn leaned at 30°, 0.2 rad/s of yaw: (0, 0.1, 0.173); leaning in at
    0.5 rad/s on a straight: (0.5, 0, 0):

    >>> w = angular_rate(np.array([0.0, 0.5]), np.array([0.2, 0.0]), np.radians([30.0, 0.0]))
    >>> np.round(w, 3).tolist()
    [[0.0, 0.1, 0.173], [0.5, 0.0, 0.0]]
    """
    wx = roll_rate_rps * np.cos(pitch_rad) - yaw_rate_rps * np.cos(roll_rad) * np.sin(pitch_rad)
    return np.column_stack([wx, yaw_rate_rps * np.sin(roll_rad), yaw_rate_rps * np.cos(roll_rad)])


def imu_samples(
    motion: RiderMotion, road: RoadProfile, seconds: float, opts: ImuOptions, rng: np.random.Generator
) -> dict[str, FloatArray]:
    """The sensor's samples over the first ``seconds`` of a ride: ``time`` (s), ``ax``, ``ay``,
    ``az`` (m/s², sensor axes), ``gx``, ``gy``, ``gz`` (rad/s) and the mounting pitch drawn
    (``mount_pitch_rad``, one value)."""
    t = np.arange(0.0, min(seconds, float(motion.time_s[-1])), 1.0 / opts.rate_hz)
    q = motion.at_time(t)
    grade = np.interp(q["s_m"], road.s_m, road.grade)
    mount = math.radians(opts.mount_pitch_sigma_deg) * float(rng.standard_normal())
    pitch = mount + math.radians(opts.dive_deg_per_mps2) * q["accel_mps2"]
    f = specific_force(q["accel_mps2"], q["speed_mps"], q["yaw_rate_rps"], q["roll_rad"], grade, pitch)
    f = f + opts.noise_mps2 * rng.standard_normal(f.shape)
    roll_rate = np.gradient(q["roll_rad"], t) if t.size > 1 else np.zeros_like(t)
    w = angular_rate(roll_rate, q["yaw_rate_rps"], q["roll_rad"], pitch)
    w = w + opts.gyro_noise_rps * rng.standard_normal(w.shape)  # drawn after: the accelerometer's stay
    return {
        "time": t, "ax": f[:, 0], "ay": f[:, 1], "az": f[:, 2], "gx": w[:, 0], "gy": w[:, 1], "gz": w[:, 2],
        "mount_pitch_rad": np.array([mount]),
    }  # fmt: skip


def write_imu_csv(path: str | Path, samples: dict[str, FloatArray]) -> None:
    """Write samples as a ride folder's ``imu.csv`` (:mod:`curveguard.sources.imu`), atomically."""
    columns = [c for c in ("ax", "ay", "az", "gx", "gy", "gz", "roll_deg") if c in samples]
    table = np.column_stack([samples["time"], *(samples[c] for c in columns)])
    with atomic_open(Path(path)) as fh:
        fh.write(",".join(["time", *columns]) + "\n")
        np.savetxt(fh, table, fmt=["%.3f"] + ["%.4f"] * len(columns), delimiter=",")
