"""A GoPro clip end to end: one MP4 with the video and its GPMF track (GPS, accelerometer, gyroscope),
the camera having found the satellites 3 s after it began filming, analysed as a real one is."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
from tests.sources.gpmf_write import ride_payloads
from tests.sources.mp4 import gopro_mp4


def test_a_gopro_clip_is_analysed_on_its_container_clock(video_ride: Path, tmp_path: Path) -> None:
    folder = tmp_path / "gopro"
    folder.mkdir()
    (folder / "GX010001.MP4").write_bytes(
        gopro_mp4(video_ride / "video.mp4", ride_payloads(video_ride, gps_from_s=3))
    )
    analysis = analyze_ride(
        folder, video_ride / "map.osm", options=AnalyzeOptions(overlay=False), progress=False
    )
    notes = " | ".join(analysis.notes)
    # the first fix came 3 s into the clip: GPS time = video time − 3 s, from the container alone
    assert "video–GPS offset -3.00 s (GoPro container)" in notes
    assert "accelerometer: the camera's (GX010001.MP4)" in notes and "gyroscope: the camera's" in notes
    assert "alignment" not in analysis.timings_s  # the container says it: nothing read from the roll
    # the frames are placed where the bike was, and read as leaning as it did
    truth = pq.read_table(video_ride / "truth.parquet").to_pydict()
    tl = analysis.timeline()
    ok = tl["gps_valid"].astype(bool)
    assert ok.sum() > 100 and not ok[tl["time"] < 2.5].any()  # no position before the first fix
    t = tl["time"][ok]
    lat, lon = np.interp(t, truth["time"], truth["lat"]), np.interp(t, truth["time"], truth["lon"])
    north = (tl["lat"][ok] - lat) * 111_195.0
    east = (tl["lon"][ok] - lon) * 111_195.0 * np.cos(np.radians(lat))
    assert np.median(np.hypot(north, east)) < 10.0
    speed = np.interp(t, truth["time"], truth["speed"])
    assert np.median(np.abs(tl["speed"][ok] - speed)) < 1.0


def test_a_gopro_clip_for_its_telemetry_alone(video_ride: Path, tmp_path: Path) -> None:
    """``--no-camera``: the same MP4 read for its GPS, accelerometer and gyroscope only, as a ride
    without a camera (lean from the camera's gyroscope over the track's lean, the lane centre)."""
    folder = tmp_path / "gopro"
    folder.mkdir()
    (folder / "GX010001.MP4").write_bytes(
        gopro_mp4(video_ride / "video.mp4", ride_payloads(video_ride, gps_from_s=3))
    )
    options = AnalyzeOptions(overlay=False, use_video=False)
    analysis = analyze_ride(folder, video_ride / "map.osm", options=options, progress=False)
    notes = " | ".join(analysis.notes)
    assert "video left out" in notes and "gyroscope: the camera's" in notes
    tl = analysis.timeline()
    assert set(tl["lane_source"]) == {"lane centre (no camera)"}
    assert "gyroscope" in str(tl["lean_source"][0])
    assert "perception" not in analysis.timings_s or analysis.timings_s["perception"] == 0.0
    truth = pq.read_table(video_ride / "truth.parquet").to_pydict()
    ok = tl["gps_valid"].astype(bool)
    roll = np.interp(tl["time"][ok], truth["time"], truth["roll"])
    assert np.median(np.abs(tl["roll"][ok] - roll)) < np.radians(3.0)
