"""The overlay video (paper Fig. 5): LNet's lane position, RNet's roll and the planned trajectory drawn
over the analysed frames, with the warning level. Written frame by frame (H.264, PyAV)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from curveguard._io import atomic_path
from curveguard.params import Camera
from curveguard.perception.camera import lean_pose, project
from curveguard.pipeline.stream import HELD
from curveguard.road.geometry import centreline_xy

if TYPE_CHECKING:
    from curveguard.sources.ride import RideFolder
    from curveguard.sources.video import VideoInfo

LEVEL_RGB = {
    "safe": (40, 170, 70),
    "caution": (240, 180, 20),
    "danger": (220, 40, 40),
    "unknown": (130, 130, 130),
}


def plan_pixels(
    plan: Any, roll_rad: float, cam: Camera, max_m: float = 150.0
) -> tuple[np.ndarray, np.ndarray]:
    """Image points of the planned contact-point path ahead, seen from the camera at the plan's start
    (road geometry from the plan's curvature, flat ground)."""
    road = plan.problem.road
    keep = plan.s_m <= max_m
    ds = float(road.s_m[1] - road.s_m[0])
    x, y, th = centreline_xy(road.curvature, ds)
    n = plan.state("n")
    px = x + n * np.sin(th)
    py = y - n * np.cos(th)
    heading0 = -float(plan.state("heading")[0])
    pose = lean_pose((float(px[0]), float(py[0])), heading0, roll_rad, cam)
    pts = np.column_stack([px[keep], py[keep], np.zeros(int(keep.sum()))])
    u, v, front = project(cam, pose.to_camera(pts))
    ok = front & np.isfinite(u) & np.isfinite(v)
    return u[ok], v[ok]


def overlay_to(path: str | Path) -> Callable[[VideoInfo, RideFolder, float], OverlayWriter]:
    """A frame sink for :func:`~curveguard.pipeline.analyze.analyze_ride` that writes the overlay
    video to ``path`` (atomically), sized and timed as the ride's video and analysis."""

    def make(info: VideoInfo, ride: RideFolder, rate_hz: float) -> OverlayWriter:
        return OverlayWriter(path, info.width_px, info.height_px, rate_hz, ride.config.camera)

    return make


class OverlayWriter:
    """The overlay video: each analysed frame with its lane, roll and level drawn on it. ``camera``:
    the ride's camera (height, field of view, pitch), resized to the frames' ``width_px`` ×
    ``height_px``; ``fps``: the analysed frame rate, Hz."""

    def __init__(
        self,
        path: str | Path,
        width_px: int,
        height_px: int,
        fps: float,
        camera: Camera,
    ) -> None:
        import av

        self._atomic = atomic_path(path)
        self._tmp = self._atomic.__enter__()
        self.container = av.open(str(self._tmp), mode="w", format="mp4")
        self.stream = self.container.add_stream("libx264", rate=Fraction(fps).limit_denominator(1001))
        self.stream.width, self.stream.height, self.stream.pix_fmt = (
            width_px - width_px % 2,
            height_px - height_px % 2,
            "yuv420p",
        )
        self.stream.options = {"crf": "26", "preset": "veryfast"}
        self.cam = dataclasses.replace(camera, width_px=width_px, height_px=height_px)
        self.scale = max(width_px / 640.0, 0.5)
        self._last_plan: Any = None

    def draw(self, frame: NDArray[np.uint8], res: Any) -> NDArray[np.uint8]:
        img = Image.fromarray(frame)
        d = ImageDraw.Draw(img)
        w, h = img.size
        k = self.scale
        colour = LEVEL_RGB.get(res.level, (130, 130, 130))
        # a frame between two plans shows the last plan (a tenth of a second old)
        held = res.plan is None and res.status == HELD
        plan = res.plan if res.plan is not None else (self._last_plan if held else None)
        self._last_plan = plan
        if plan is not None:
            u, v = plan_pixels(plan, res.roll_rad, self.cam)
            if u.size > 1:
                d.line(list(zip(u.tolist(), v.tolist(), strict=True)), fill=colour, width=max(int(3 * k), 1))
        # roll: a horizon bar through the centre, turned by the estimated roll
        r = 0.18 * w
        c, s = math.cos(res.roll_rad), math.sin(res.roll_rad)
        d.line(
            [(w / 2 - r * c, h / 2 + r * s), (w / 2 + r * c, h / 2 - r * s)],
            fill=(255, 255, 255),
            width=max(int(2 * k), 1),
        )
        # lane position gauge at the bottom
        lane = res.lane_width_m if math.isfinite(res.lane_width_m) else 3.5
        gx0, gx1, gy = 0.3 * w, 0.7 * w, h - 18 * k
        d.rectangle([gx0, gy - 6 * k, gx1, gy + 6 * k], outline=(255, 255, 255), width=1)
        if math.isfinite(res.lane_offset_m):
            gx = gx0 + (gx1 - gx0) * (0.5 + res.lane_offset_m / lane)
            d.rectangle([gx - 3 * k, gy - 9 * k, gx + 3 * k, gy + 9 * k], fill=(60, 160, 255))
        d.rectangle([0, 0, w, 26 * k + 12], fill=colour)
        jerk = f"{res.jerk_now_mps3:+.2f} m/s³" if math.isfinite(res.jerk_now_mps3) else "–"
        speed = f"{res.speed_mps * 3.6:.0f} km/h" if math.isfinite(res.speed_mps) else "–"
        d.text(
            (6 * k, 3 * k),
            f"{res.level.upper()}  j* {jerk}  {speed} (limit {res.speed_limit_mps * 3.6:.0f})",
            fill=(0, 0, 0),
        )
        d.text(
            (6 * k, 3 * k + 13),
            f"roll {math.degrees(res.roll_rad):+.0f}°  lane {res.lane_offset_m:+.2f} m  t {res.time_s:.1f} s",
            fill=(0, 0, 0),
        )
        return np.asarray(img)

    def write(self, frame: NDArray[np.uint8], res: Any) -> None:
        import av

        img = self.draw(frame, res)[: self.stream.height, : self.stream.width]
        for packet in self.stream.encode(
            av.VideoFrame.from_ndarray(np.ascontiguousarray(img), format="rgb24")
        ):
            self.container.mux(packet)

    def abort(self) -> None:
        """Give up: close the encoder and remove the temporary file (nothing half-written stays)."""
        try:
            self.container.close()
        finally:
            self._atomic.__exit__(RuntimeError, RuntimeError("aborted"), None)

    def close(self) -> None:
        for packet in self.stream.encode(None):
            self.container.mux(packet)
        self.container.close()
        self._atomic.__exit__(None, None, None)
