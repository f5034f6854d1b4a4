"""A minimal GPMF writer for tests: one ``DEVC`` payload a second holding a ``GPS5`` stream (or
none), an ``ACCL`` stream and a ``GYRO`` stream (or none), encoded as GoPro's gpmf-parser documents
the KLV format (a four-character key, a type character, the size of one sample, the repeat count,
the data padded to four bytes; nested items have type 0). Scaled integers with their ``SCAL``, as
the cameras write them."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np


def klv(key: str, type_c: str, size: int, repeat: int, data: bytes) -> bytes:
    head = key.encode("ascii") + type_c.encode("latin-1") + bytes([size]) + struct.pack(">H", repeat)
    return head + data + b"\0" * (-len(data) % 4)


def nested(key: str, *children: bytes) -> bytes:
    body = b"".join(children)
    return klv(key, "\0", 1, len(body), body)


def payload(
    gps: np.ndarray | None, accel: np.ndarray, gyro: np.ndarray | None = None, accel_scale: float = 100.0
) -> bytes:
    """One second's ``DEVC``: ``gps`` rows (lat °, lon °, altitude m, 2D speed m/s, 3D speed m/s;
    None: no GPS stream, as before the camera has found the satellites), ``accel`` rows (m/s², the
    camera's three axes) and ``gyro`` rows (rad/s, the same axes)."""
    streams = []
    if gps is not None:
        gps_scale = np.array([1e7, 1e7, 1000.0, 1000.0, 100.0])
        gps_rows = np.round(gps * gps_scale).astype(">i4")
        streams.append(
            nested(
                "STRM",
                klv("GPSF", "L", 4, 1, struct.pack(">I", 3)),
                klv("GPSP", "S", 2, 1, struct.pack(">H", 150)),
                klv("SCAL", "l", 4, 5, gps_scale.astype(">i4").tobytes()),
                klv("GPS5", "l", 20, len(gps_rows), gps_rows.tobytes()),
            )
        )
    accel_rows = np.round(accel * accel_scale).astype(">i2")
    streams.append(
        nested(
            "STRM",
            klv("SCAL", "s", 2, 1, struct.pack(">h", int(accel_scale))),
            klv("ACCL", "s", 6, len(accel_rows), accel_rows.tobytes()),
        )
    )
    if gyro is not None:
        gyro_rows = np.round(gyro * 1000.0).astype(">i2")
        streams.append(
            nested(
                "STRM",
                klv("SCAL", "s", 2, 1, struct.pack(">h", 1000)),
                klv("GYRO", "s", 6, len(gyro_rows), gyro_rows.tobytes()),
            )
        )
    return nested("DEVC", *streams)


def ride_payloads(ride: Path, mirrored: bool = False, gps_from_s: int = 0) -> list[bytes]:
    """A simulated ride's telemetry as a GoPro would write it, a payload a second: GPS5 at 10 Hz
    from the ride's truth, and its accelerometer and gyroscope (``imu.csv``) turned into the
    camera's axes (``mirrored``: axes that are a mirror image of a right-handed frame, which turns
    the sign of every rate; ``gps_from_s``: no GPS in the first seconds, a camera that found the
    satellites late)."""
    import pyarrow.parquet as pq
    from scipy.spatial.transform import Rotation

    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    t_true = np.asarray(truth["time"])
    table = np.loadtxt(ride / "imu.csv", delimiter=",", skiprows=1)
    turn = Rotation.from_euler("zyx", [90.0, 20.0, -90.0], degrees=True)  # a camera facing forward, tilted
    camera, rates = turn.apply(table[:, 1:4]), turn.apply(table[:, 4:7])
    if mirrored:
        camera[:, 0], rates[:, 0] = -camera[:, 0], -rates[:, 0]
        rates = -rates
    payloads = []
    for second in range(int(table[-1, 0])):
        tg = second + np.arange(10) / 10.0
        speed = np.interp(tg, t_true, truth["speed"])
        gps = np.c_[np.interp(tg, t_true, truth["lat"]), np.interp(tg, t_true, truth["lon"]),
                    np.full(10, 500.0), speed, speed]  # fmt: skip
        rows = (table[:, 0] >= second) & (table[:, 0] < second + 1)
        payloads.append(payload(gps if second >= gps_from_s else None, camera[rows], rates[rows]))
    return payloads
