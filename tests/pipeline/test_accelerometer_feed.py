"""What ``analyze`` feeds the live path from a ride's inertial sensor: the folder's ``imu.csv``
(accelerometer, and the gyroscope's roll rate), or a GoPro MP4's own ACCL in the camera's axes,
its forward axis found against the GPS speed; and a clear note where neither serves."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from curveguard.pipeline.sensors import imu_feed
from curveguard.sim.ride import RideOptions, write_ride
from curveguard.sources.gps import clean, read_gps
from curveguard.sources.imu import read_imu_csv, window_means
from curveguard.sources.ride import RideConfig, RideFolder, find_ride, time_offset_s
from tests.sources.gpmf_write import ride_payloads
from tests.sources.mp4 import gpmf_mp4

GPMF = Path(__file__).resolve().parents[1] / "data" / "gpmf"


@pytest.fixture(scope="module")
def ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A simulated minute on a country road, GPS and accelerometer only (no video)."""
    out = tmp_path_factory.mktemp("accel_ride")
    write_ride(out, RideOptions(seconds=60.0, video=False, dropouts_per_min=0.0), 4, progress=False)
    return out


def _gopro_folder(ride: Path, out: Path, mirrored: bool = False, gps_from_s: int = 0) -> Path:
    """The ride as a GoPro would have written it: one MP4 with a GPMF track
    (:func:`tests.sources.gpmf_write.ride_payloads`)."""
    out.mkdir()
    (out / "GX010001.MP4").write_bytes(gpmf_mp4(ride_payloads(ride, mirrored, gps_from_s)))
    return out


@pytest.mark.parametrize(("mirrored", "gps_from_s"), [(False, 0), (True, 0), (False, 3)])
def test_a_gopro_accelerometer_and_gyroscope_are_calibrated_and_fed(
    ride: Path, tmp_path: Path, mirrored: bool, gps_from_s: int
) -> None:
    found = find_ride(_gopro_folder(ride, tmp_path / "gopro", mirrored, gps_from_s))
    assert found.gps_in_video and found.imu is None
    trace, _ = clean(read_gps(found.gps))
    # the video (timed from the container's 0, as the simulated ride is) and the GPS (from its first
    # fix) are as far apart as the camera took to find the satellites
    offset, how = time_offset_s(found, None, None, 0.0, trace.clock_s)
    assert (offset, how) == (-gps_from_s, "GoPro container")
    notes: list[str] = []
    t, mean, n, gyro_t, roll_rate = imu_feed(found, trace, offset, 0.1, notes)
    assert notes[0].startswith("accelerometer: the camera's (GX010001.MP4)")
    assert notes[1].startswith("gyroscope: the camera's")
    # against the bike's own forward axis, as imu.csv holds it: the same up to the sensor's mounting
    # pitch (the found axis is the level one, DESIGN §3's a_x = u̇ + g·grade), within 0.1 m/s²
    bike = read_imu_csv(ride / "imu.csv")
    t_b, mean_b, _ = window_means(bike.time_s, bike.forward_mps2, 0.1)
    common = np.intersect1d(np.round(t, 3), np.round(t_b, 3))
    a = mean[np.isin(np.round(t, 3), common)]
    b = mean_b[np.isin(np.round(t_b, 3), common)]
    assert common.size > 500 and n.min() >= 1
    assert np.std(a - b) < 0.1
    # the roll rate, with its sign right however the camera's axes run
    assert bike.roll_rate_rps is not None
    gx_t, gx, _ = window_means(bike.time_s, bike.roll_rate_rps, 0.1)
    both = np.intersect1d(np.round(gyro_t, 3), np.round(gx_t, 3))
    ours = roll_rate[np.isin(np.round(gyro_t, 3), both)]
    theirs = gx[np.isin(np.round(gx_t, 3), both)]
    assert both.size > 500 and np.abs(theirs).max() > 0.1
    assert np.sqrt(np.mean((ours - theirs) ** 2)) < 0.01


def test_the_folders_imu_csv_is_taken_as_it_is(ride: Path) -> None:
    # the folder of a ride without video (find_ride wants one): its GPX and imu.csv
    folder = RideFolder(ride, ride / "video.mp4", ride / "ride.gpx", RideConfig(), ride / "imu.csv")
    trace, _ = clean(read_gps(folder.gps))
    notes: list[str] = []
    _, mean, _, gyro_t, roll_rate = imu_feed(folder, trace, 0.0, 0.1, notes)
    bike = read_imu_csv(ride / "imu.csv")
    assert notes == [
        f"accelerometer: imu.csv, {bike.time_s.size} samples at 100 Hz, with a gyroscope's roll rate"
    ]
    np.testing.assert_array_equal(mean, window_means(bike.time_s, bike.forward_mps2, 0.1)[1])
    # the gyroscope's gx, 0.1 s means, against the simulated rider's roll rate
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    t_true, roll = np.asarray(truth["time"]), np.asarray(truth["roll"])
    true_rate = np.interp(gyro_t - 0.05, t_true, np.gradient(roll, t_true))
    assert np.abs(roll).max() > 0.2  # the minute leans
    assert np.sqrt(np.mean((roll_rate - true_rate) ** 2)) < 0.02


def test_a_clip_too_short_to_calibrate_is_said_and_left_out(tmp_path: Path) -> None:
    from tests.sources.test_gps import _payloads

    folder = tmp_path / "clip"
    folder.mkdir()
    (folder / "GX010002.MP4").write_bytes(gpmf_mp4(_payloads((GPMF / "hero7.raw").read_bytes())))
    found = find_ride(folder)
    trace, _ = clean(read_gps(found.gps))
    notes: list[str] = []
    t, mean, n, gyro_t, _ = imu_feed(found, trace, 0.0, 0.1, notes)
    assert t.size == mean.size == n.size == gyro_t.size == 0
    assert len(notes) == 1
    assert notes[0].startswith("camera accelerometer not used: the accelerometer and the GPS overlap")
