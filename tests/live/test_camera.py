"""The live camera: a video delivered at its own pace, newest frame only; LNet/RNet on it in the
live loop; a camera that is lost is said, and the ride goes on without it."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from curveguard.errors import LiveError
from curveguard.live.camera import CameraSource
from curveguard.live.engine import CAMERA_LOST, CAMERA_OK, LiveEngine
from curveguard.live.replay import ReplayServer
from curveguard.live.run import LiveConfig, run_live
from curveguard.pipeline.stream import offline_planner
from curveguard.road.maps import load_map
from tests.live.conftest import LIVE_STREAM


def _wait(condition, timeout_s: float = 60.0) -> None:  # type: ignore[no-untyped-def]
    for _ in range(int(timeout_s / 0.05)):
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError("condition not met in time")


def test_a_video_is_delivered_at_its_pace_newest_frame_only(video_ride: Path) -> None:
    cam = CameraSource(str(video_ride / "video.mp4"), speed=8.0).start()
    try:
        _wait(lambda: cam.latest() is not None)
        first = cam.latest()
        assert first is not None and first.rgb.shape == (180, 320, 3)
        _wait(lambda: cam.ended)
        last = cam.latest()
        assert last is not None and last.index == cam.decoded >= 150  # 40 s at 4 frames a second
        assert last.arrival_s > first.arrival_s
    finally:
        cam.stop()


def test_a_missing_video_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(LiveError, match="camera video not found"):
        CameraSource(str(tmp_path / "none.mp4")).start()


def test_a_lost_camera_is_said_and_the_ride_goes_on(live_ride: Path) -> None:
    seen: dict[str, tuple[float, float, float]] = {}
    engine = LiveEngine(
        load_map(live_ride / "map.osm"),
        offline_planner(),
        imu=True,
        vision=lambda: seen.get("v"),
        stream=LIVE_STREAM,
    )
    frames = []

    def vision_at(t: float) -> None:  # the camera's newest frame: fresh until 5 s, then none
        if t <= 5.0:
            seen["v"] = (t, 0.2, 0.0)

    from curveguard.live.imu import ImuDecoder
    from curveguard.live.nmea import make_decoder
    from curveguard.live.replay import ride_events

    events, _ = ride_events(live_ride, "gpsd")
    gps, imu = make_decoder("gpsd"), ImuDecoder()
    for e in events:
        if e.time_s > 9.0:
            break
        vision_at(e.time_s)
        for line in e.payload.decode().splitlines():
            if e.kind == "gps" and (fix := gps.feed(line)) is not None:
                engine.add_fix(fix, e.time_s)
            elif e.kind == "imu" and (sample := imu.feed(line)) is not None:
                engine.add_imu(sample, e.time_s)
        frames += engine.poll(e.time_s)
    ok = [f for f in frames if f.camera == CAMERA_OK and f.result is not None]
    lost = [f for f in frames if f.camera == CAMERA_LOST]
    assert ok and all(f.time_s <= 6.0 + 1e-9 for f in ok)
    assert all(f.result.lane_offset_m == 0.2 for f in ok if f.result is not None)
    assert lost and min(f.time_s for f in lost) <= 6.0 + 0.2  # within the camera-lost time
    judged = [f for f in lost if f.result is not None and f.level != "unknown"]
    assert judged, "without the camera the ride is still judged (lane centre, the logger's lean)"
    assert all(math.isfinite(f.result.roll_rad) for f in judged if f.result is not None)


def test_a_video_ride_replayed_with_its_camera(video_ride: Path) -> None:
    server = ReplayServer(video_ride, speed=2.0, protocol="gpsd")
    assert server.video is not None
    config = LiveConfig(
        video_ride / "map.osm", server.gps_url, imu="udp://127.0.0.1:0", route=video_ride / "ride.gpx",
        camera=str(server.video), sound="off", status_line=False, clock_rate=2.0, deadline_s=10.0,
        wait_s=3.0, seconds=16.0, plan_hz=2.0, keep_frames=True,
    )  # fmt: skip
    summary = run_live(config, replay=server)
    with_camera = [f for f in summary.results if f.camera == CAMERA_OK]
    assert len(with_camera) > 0.6 * summary.frames
    assert sum(f.result is not None and f.result.vision_valid for f in with_camera) > 0.5 * len(with_camera)
    assert {f.level for f in summary.results} - {"unknown"}
