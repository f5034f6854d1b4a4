"""imu.csv: the accelerometer file of a ride folder, read back with its errors in one line."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import pytest

from curveguard.errors import ImuError
from curveguard.sources.imu import read_imu_csv, window_means


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "imu.csv"
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_seconds_and_skips_samples_the_sensor_did_not_give(tmp_path: Path) -> None:
    track = read_imu_csv(
        _write(tmp_path, "time,ax,ay,az\n0.00,0.5,0,-9.8\n0.01,nan,0,-9.8\n0.02,,0,-9.8\n0.03,-1.25,0,-9.8\n")
    )
    assert track.time_s.tolist() == [0.0, 0.03]
    assert track.forward_mps2.tolist() == [0.5, -1.25]
    assert track.utc0 is None and track.on_video_clock(None, 3.0) is track
    assert track.rate_hz == pytest.approx(1 / 0.03)


def test_a_gyroscope_column_gives_the_roll_rate(tmp_path: Path) -> None:
    track = read_imu_csv(
        _write(tmp_path, "time,ax,ay,az,gx,gy,gz\n0.0,0.5,0,-9.8,0.12,0,0\n0.1,0.4,0,-9.8,,0,0\n")
    )
    assert track.roll_rate_rps is not None
    assert track.roll_rate_rps[0] == 0.12 and np.isnan(track.roll_rate_rps[1])
    # a window without a gyroscope sample has no mean
    t_end, mean, n = window_means(track.time_s, track.roll_rate_rps, 0.1)
    assert t_end.tolist() == pytest.approx([0.1]) and mean.tolist() == [0.12] and n.tolist() == [1]
    assert read_imu_csv(_write(tmp_path, "time,ax\n0,1\n1,1\n")).roll_rate_rps is None


def test_a_loggers_lean_is_read_in_degrees_positive_to_the_right(tmp_path: Path) -> None:
    track = read_imu_csv(_write(tmp_path, "time,ax,roll_deg\n0.0,0.5,-30\n0.1,0.4,\n0.2,0.4,12.5\n"))
    assert track.roll_rad is not None and track.roll_rate_rps is None
    assert track.roll_rad[0] == pytest.approx(np.radians(-30.0)) and np.isnan(track.roll_rad[1])
    utc = read_imu_csv(
        _write(tmp_path, "time,ax,roll_deg\n2025-06-21T08:00:10Z,1,3\n2025-06-21T08:00:11Z,1,4\n")
    )
    moved = utc.on_video_clock(dt.datetime(2025, 6, 21, 8, 0, 0, tzinfo=dt.UTC), 0.0)
    assert moved.time_s.tolist() == [10.0, 11.0] and moved.roll_rad is not None
    assert read_imu_csv(_write(tmp_path, "time,ax\n0,1\n1,1\n")).roll_rad is None


def test_utc_times_come_onto_the_video_clock_through_the_gps(tmp_path: Path) -> None:
    track = read_imu_csv(_write(tmp_path, "time,ax\n2025-06-21T08:00:10Z,1.0\n2025-06-21T08:00:10.5Z,2.0\n"))
    gps_utc0 = dt.datetime(2025, 6, 21, 8, 0, 0, tzinfo=dt.UTC)
    # GPS time = video time + offset: 10 s after the first fix is video time 10 − 2 s
    assert track.on_video_clock(gps_utc0, 2.0).time_s.tolist() == pytest.approx([8.0, 8.5])
    with pytest.raises(ImuError, match="has none"):
        track.on_video_clock(None, 0.0)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("t,ax\n0,1\n1,1\n", "columns time and ax"),
        ("time,ay\n0,1\n1,1\n", "columns time and ax"),
        ("time,ax\n0,1\n0.1,fast\n", "line 3: ax 'fast' is not a number"),
        ("time,ax\n0,1\n0.1,1e6\n", "line 3"),
        ("time,ax\n0,1\n", "fewer than two"),
        ("time,ax\n0,1\n0.2,1\n0.1,1\n", "do not increase at line 4"),
        ("time,ax\n0,1\nnoon,1\n", "line 3: time 'noon'"),
        ("time,ax\n0,1\n2025-06-21T08:00:00Z,1\n", "mix"),
        ("time,ax\n2025-06-21T08:00:00,1\n2025-06-21T08:00:01,1\n", "time zone"),
        ("", "columns time and ax"),
        ("time,ax,gx\n0,1,0.1\n0.1,1,spin\n", "line 3: gx 'spin' is not a number"),
        ("time,ax,gx\n0,1,0.1\n0.1,1,99\n", "line 3: gx 99 rad/s"),
        ("time,ax,roll_deg\n0,1,5\n0.1,1,95\n", "line 3: roll_deg 95 ° is not a lean"),
    ],
)
def test_bad_files_fail_in_one_line_naming_the_place(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ImuError, match=message) as info:
        read_imu_csv(_write(tmp_path, text))
    assert "\n" not in str(info.value) and "imu.csv" in str(info.value)


def test_binary_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "imu.csv"
    path.write_bytes(b"\xff\xfe\x00\x81" * 20)
    with pytest.raises(ImuError, match="not a text CSV"):
        read_imu_csv(path)


def test_window_means_are_the_means_of_each_window_at_its_end() -> None:
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 10.0, 0.01)
    x = rng.normal(size=t.size)
    t_end, mean, n = window_means(t, x, 0.1)
    assert n.sum() == t.size and (n == 10).all()
    assert t_end == pytest.approx(np.arange(1, 101) * 0.1)
    assert mean == pytest.approx(x.reshape(100, 10).mean(axis=1))
