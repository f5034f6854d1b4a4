"""Video frames at the analysis rate, and ride folders with their configuration and errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from curveguard.errors import RideError, VideoError
from curveguard.sources.ride import RideConfig, RideFolder, find_ride, read_config, time_offset_s
from curveguard.sources.video import iter_frames, video_info


def _write_video(path: Path, n: int, fps: int = 30, first_frame: int = 0) -> None:
    """``n`` frames at ``fps``, the first at frame number ``first_frame`` of the container's clock."""
    import fractions

    import av

    with av.open(str(path), mode="w", format="mp4") as c:
        st = c.add_stream("libx264", rate=fps)
        st.width, st.height, st.pix_fmt = 64, 48, "yuv420p"
        st.codec_context.time_base = fractions.Fraction(1, fps)
        for k in range(n):
            img = np.full((48, 64, 3), (k * 7) % 256, np.uint8)
            frame = av.VideoFrame.from_ndarray(img, format="rgb24")
            frame.pts, frame.time_base = first_frame + k, fractions.Fraction(1, fps)
            for p in st.encode(frame):
                c.mux(p)
        for p in st.encode(None):
            c.mux(p)


def test_frames_at_10_hz_from_30_fps(tmp_path: Path) -> None:
    video = tmp_path / "video.mp4"
    _write_video(video, 90)
    info = video_info(video)
    assert (info.width_px, info.height_px, info.fps, info.frames) == (64, 48, 30.0, 90)
    assert info.start_s == 0.0
    times = [t for t, _ in iter_frames(video, 10.0)]
    assert len(times) == 30
    assert times == pytest.approx(np.arange(30) / 10.0, abs=1e-9)
    # Slower video than the rate: each frame at most once.
    slow = [t for t, _ in iter_frames(video, 60.0)]
    assert len(slow) == len(set(slow)) == 90


def test_bad_videos_give_one_clear_error(tmp_path: Path) -> None:
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    with pytest.raises(VideoError, match="not a readable video"):
        video_info(empty)
    with pytest.raises(VideoError, match="not found"):
        video_info(tmp_path / "none.mp4")
    junk = tmp_path / "junk.mp4"
    junk.write_bytes(b"\x00\x00\x00\x18ftypmp42" + bytes(200))
    with pytest.raises(VideoError):
        list(iter_frames(junk))


def test_ride_folder_and_its_config(tmp_path: Path) -> None:
    _write_video(tmp_path / "video.mp4", 3)
    with pytest.raises(RideError, match="no GPS file"):
        find_ride(tmp_path)
    (tmp_path / "ride.gpx").write_text("<gpx/>")
    (tmp_path / "ride.toml").write_text("[camera]\nheight_m = 1.3\nhfov_deg = 120\n[time]\noffset_s = 2.5\n")
    ride = find_ride(tmp_path)
    assert ride.video.name == "video.mp4" and ride.gps.name == "ride.gpx"
    assert ride.config.camera.hfov_rad == pytest.approx(math.radians(120))
    assert ride.config.camera.height_m == 1.3
    assert time_offset_s(ride, None, None) == (2.5, "ride.toml")
    assert ride.imu is None
    (tmp_path / "imu.csv").write_text("time,ax\n0,0\n0.01,0\n")  # an accelerometer, not a GPS file
    ride = find_ride(tmp_path)
    assert ride.gps.name == "ride.gpx" and ride.imu == tmp_path / "imu.csv"
    (tmp_path / "other.csv").write_text("time,lat,lon\n")
    with pytest.raises(RideError, match="more than one GPS file"):
        find_ride(tmp_path)


@pytest.mark.parametrize(
    "text, height",
    [
        ("", 1.1),
        ("[vehicle]\ncamera_height = 1.3\nmass = 250\n", 1.3),  # an older file's camera height
        ("[camera]\nhfov_deg = 120\n[vehicle]\ncamera_height = 1.3\n", 1.3),
        ("[camera]\nheight_m = 1.2\n[vehicle]\ncamera_height = 1.3\n", 1.2),  # the camera's wins
    ],
)
def test_the_camera_height_is_the_cameras_and_older_files_still_load(
    tmp_path: Path, text: str, height: float
) -> None:
    (tmp_path / "ride.toml").write_text(text)
    config = read_config(tmp_path / "ride.toml")
    assert config.camera.height_m == height
    assert not hasattr(config.vehicle, "camera_height")
    assert config.vehicle.mass == (250.0 if "mass" in text else 270.0)


@pytest.mark.parametrize(
    "text, message",
    [
        ("[camera\n", "not valid TOML"),
        ("[vehicle]\ncamera_height = -1\n", "vehicle.camera_height must be a positive number"),
        ('[vehicle]\ncamera_height = "high"\n', "vehicle.camera_height must be a positive number"),
        ("[wheels]\n", "unknown section"),
        ("[lane]\nwidth_m = 9\n", "lane.width_m"),
    ],
)
def test_bad_ride_toml_is_refused(tmp_path: Path, text: str, message: str) -> None:
    (tmp_path / "ride.toml").write_text(text)
    with pytest.raises(RideError, match=message):
        read_config(tmp_path / "ride.toml")


def test_a_gopro_clip_is_aligned_by_its_container_clock(tmp_path: Path) -> None:
    # frames from 0.5 s of the container's clock, the first fix at 2.0 s: GPS time (from its first
    # fix) = video time (from its first frame) − 1.5 s; ride.toml's offset still wins
    video = tmp_path / "GX010001.MP4"
    _write_video(video, 30, first_frame=15)
    info = video_info(video)
    assert info.start_s == pytest.approx(0.5)
    assert [t for t, _ in iter_frames(video, 10.0)][:2] == pytest.approx([0.0, 0.1])
    gopro = RideFolder(tmp_path, video, video, RideConfig())
    assert time_offset_s(gopro, None, None, info.start_s, 2.0) == (pytest.approx(-1.5), "GoPro container")
    configured = RideFolder(tmp_path, video, video, RideConfig(offset_s=0.25))
    assert time_offset_s(configured, None, None, info.start_s, 2.0) == (0.25, "ride.toml")


def test_a_folder_with_gps_and_no_video_is_a_ride_without_a_camera(tmp_path: Path) -> None:
    with pytest.raises(RideError, match=r"no GPS file .* and no video"):
        find_ride(tmp_path)
    (tmp_path / "ride.gpx").write_text("<gpx/>")
    ride = find_ride(tmp_path)
    assert ride.video is None and ride.gps.name == "ride.gpx" and not ride.gps_in_video
