"""A simulated ride folder: the video reads back, the GPS and truth agree, the map loads."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from curveguard.errors import InputError
from curveguard.params import Camera
from curveguard.road.maps import load_map
from curveguard.sim.ride import RideOptions, write_ride
from curveguard.sources.gps import read_gps


@pytest.fixture(scope="module")
def ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ride")
    cam = Camera(width_px=160, height_px=90, hfov_rad=math.radians(110), distortion=-0.15)
    opts = RideOptions(seconds=6.0, fps=10.0, gps_rate_hz=5.0, camera=cam, dropouts_per_min=0.0)
    write_ride(out, opts, seed=5, progress=False)
    return out


def test_video_reads_back_with_frame_count_and_timestamps(ride: Path) -> None:
    import av

    with av.open(str(ride / "video.mp4")) as container:
        stream = container.streams.video[0]
        frames = [(f.time, f.to_ndarray(format="rgb24").shape) for f in container.decode(stream)]
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    assert len(frames) == len(truth["time"]) == 60
    assert [t for t, _ in frames] == pytest.approx(truth["time"], abs=1e-6)
    assert frames[0][1] == (90, 160, 3)


def test_gps_follows_the_truth_within_its_noise(ride: Path) -> None:
    trace = read_gps(ride / "ride.gpx")
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    assert trace.time_s.size == 30
    lat = np.interp(trace.time_s, truth["time"], truth["lat"])
    lon = np.interp(trace.time_s, truth["time"], truth["lon"])
    err_m = np.hypot((trace.lat - lat) * 111_195, (trace.lon - lon) * 111_195 * np.cos(np.radians(lat)))
    assert np.median(err_m) < 10.0
    assert err_m.max() < 25.0


def test_truth_offset_is_the_contact_point_seen_from_the_camera(ride: Path) -> None:
    t = pq.read_table(ride / "truth.parquet").to_pydict()
    n, roll, width, offset = (np.asarray(t[k]) for k in ("n", "roll", "lane_width", "offset_m"))
    assert offset == pytest.approx(n + 1.1 * np.sin(roll) - width / 2)  # DESIGN §2, solved for offset
    assert (np.diff(t["s"]) > 0).all()


def test_the_procedural_map_loads_and_carries_the_limits(ride: Path) -> None:
    net = load_map(ride / "map.osm")
    assert net.n_segments > 10
    assert {w.highway for w in net.ways} == {"secondary"}


def test_same_seed_same_ride_without_video(tmp_path: Path) -> None:
    opts = RideOptions(seconds=20.0, video=False)
    a = write_ride(tmp_path / "a", opts, seed=2, progress=False)
    b = write_ride(tmp_path / "b", opts, seed=2, progress=False)
    assert a == b and not (tmp_path / "a" / "video.mp4").exists()
    assert (tmp_path / "a" / "ride.gpx").read_bytes() == (tmp_path / "b" / "ride.gpx").read_bytes()
    with pytest.raises(InputError, match="--dem needs --map"):
        write_ride(tmp_path / "c", opts, seed=2, dem_path=tmp_path / "x.tif", progress=False)


def test_the_accelerometer_reads_back_and_measures_the_rides_acceleration(ride: Path) -> None:
    import tomllib

    from curveguard.params import GRAVITY_MPS2
    from curveguard.sources.imu import read_imu_csv

    track = read_imu_csv(ride / "imu.csv")
    assert track.rate_hz == pytest.approx(100.0) and track.time_s[-1] == pytest.approx(5.99)
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    pitch = math.radians(tomllib.loads((ride / "ride.toml").read_text())["simulation"]["imu_mount_pitch_deg"])
    t = np.asarray(truth["time"])
    a = np.interp(track.time_s, t, truth["accel"])
    grade = np.interp(track.time_s, t, truth["grade"])
    # forward specific force = u̇ + g·grade (small angles), plus the mounting's g·sin δ and noise
    resid = track.forward_mps2 - a - GRAVITY_MPS2 * np.sin(np.arctan(grade))
    assert resid.mean() == pytest.approx(GRAVITY_MPS2 * math.sin(pitch), abs=0.15)
    assert resid.std() == pytest.approx(1.0, abs=0.15)


def test_the_map_is_drawn_with_its_node_noise_and_the_ride_stays_that_of_the_seed(tmp_path: Path) -> None:
    import tomllib

    exact, noisy = tmp_path / "a", tmp_path / "b"
    write_ride(exact, RideOptions(seconds=60.0, video=False, map_jitter_m=0.0), 3, progress=False)
    write_ride(noisy, RideOptions(seconds=60.0, video=False, map_jitter_m=0.5), 3, progress=False)
    assert (exact / "ride.gpx").read_bytes() == (noisy / "ride.gpx").read_bytes()
    a, b = load_map(exact / "map.osm"), load_map(noisy / "map.osm")
    assert a.lon.size == b.lon.size > 30
    metres_lat = (b.lat - a.lat) * 111_195
    metres_lon = (b.lon - a.lon) * 111_195 * np.cos(np.radians(a.lat))
    assert np.std(np.r_[metres_lat, metres_lon]) == pytest.approx(0.5, rel=0.2)
    assert tomllib.loads((noisy / "ride.toml").read_text())["simulation"]["map_jitter_m"] == 0.5
    with pytest.raises(InputError, match="jitter"):
        RideOptions(map_jitter_m=3.0)
