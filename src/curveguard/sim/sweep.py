"""Rendered sweeps for checking LNet and RNet by eye and by number: the camera moved across the lane,
or rolled from −50° to +50°, on one simulated road (``curveguard eval … --sweep``)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray


def _sweep_world(seed: int, lane_m: float):  # type: ignore[no-untyped-def]
    from curveguard.sim.roads import Segment, road_from_segments
    from curveguard.sim.scene import RoadScene, make_world, random_style

    rng = np.random.default_rng(seed)
    road = road_from_segments([Segment(300.0), Segment(200.0, 1 / 400.0), Segment(400.0)], width_m=lane_m)
    scene = RoadScene.from_profile(road)
    return scene, make_world(scene, random_style(rng), rng)


def render_sweep(
    kind: str,
    *,
    seed: int = 7,
    frames: int = 126,
    lane_m: float = 3.2,
    width_px: int = 640,
    height_px: int = 360,
) -> tuple[list[NDArray[np.uint8]], NDArray[np.float64]]:
    """The frames and true values of a sweep: ``lane`` (camera offset from −lane/2 to +lane/2 while
    riding on, m) or ``roll`` (−50° … +50°, rad, camera in the lane centre)."""
    from curveguard.params import Camera
    from curveguard.perception.camera import lean_pose
    from curveguard.sim.render import render

    scene, world = _sweep_world(seed, lane_m)
    cam = Camera(
        width_px=width_px,
        height_px=height_px,
        hfov_rad=math.radians(100),
        distortion=-0.1,
        pitch_rad=math.radians(4),
    )
    truth = (
        np.linspace(-lane_m / 2, lane_m / 2, frames)
        if kind == "lane"
        else np.radians(np.linspace(-50, 50, frames))
    )
    images = []
    for k, value in enumerate(truth):
        s = 80.0 + 1.5 * k
        offset, roll = (value, 0.0) if kind == "lane" else (0.0, value)
        n = lane_m / 2 + offset - cam.height_m * math.sin(roll)
        x, y = scene.point(s, n)
        pose = lean_pose((float(x), float(y)), float(scene.heading_at(s)), roll, cam)
        images.append(render(world, cam, pose, np.random.default_rng([seed, k]), s_cam_m=s))
    return images, truth
