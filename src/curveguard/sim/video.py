"""The video of a simulated ride: the world rendered from the windshield camera, frame by frame, into
an H.264 MP4 (PyAV), so that long rides never sit in memory (:func:`curveguard.sim.ride.write_ride`)."""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from curveguard._io import atomic_path
from curveguard.perception.camera import lean_pose
from curveguard.sim.render import render
from curveguard.sim.rider import RiderMotion
from curveguard.sim.scene import World

if TYPE_CHECKING:
    from curveguard.sim.ride import RideOptions


def write_ride_video(
    path: Path, world: World, motion: RiderMotion, opts: RideOptions, rng: np.random.Generator, progress: bool
) -> int:
    """Render ``video.mp4`` of a simulated ride (H.264, frame by frame, atomically): the ride's
    camera (``opts.camera``) at ``opts.fps`` over ``opts.seconds`` or the ride's end, on the bike's
    lean and mount pitch jitter; returns the number of frames."""
    import av
    from rich.progress import Progress

    cam = opts.camera
    n_frames = math.floor(min(opts.seconds, float(motion.time_s[-1])) * opts.fps)
    times = np.arange(n_frames) / opts.fps
    q = motion.at_time(times)
    pitch_jitter = np.radians(0.25) * rng.standard_normal(n_frames) + np.radians(0.3) * np.sin(
        2 * np.pi * 1.3 * times
    )
    with atomic_path(path) as tmp:
        container = av.open(str(tmp), mode="w", format="mp4")
        stream = container.add_stream("libx264", rate=Fraction(opts.fps).limit_denominator(1001))
        stream.width, stream.height, stream.pix_fmt = cam.width_px, cam.height_px, "yuv420p"
        stream.options = {"crf": "23", "preset": "veryfast"}
        with Progress(disable=not progress, transient=True) as bar:
            task = bar.add_task("rendering the ride", total=n_frames)
            for k in range(n_frames):
                s = float(q["s_m"][k])
                x, y = world.scene.point(s, q["n_m"][k])
                heading = float(world.scene.heading_at(s)) - float(q["heading_rad"][k])
                pose = lean_pose(
                    (float(x), float(y)),
                    heading,
                    float(q["roll_rad"][k]),
                    cam,
                    pitch_offset_rad=float(pitch_jitter[k]),
                )
                img = render(world, cam, pose, np.random.default_rng([k, 77]), s_cam_m=s)
                frame = av.VideoFrame.from_ndarray(img, format="rgb24")
                for packet in stream.encode(frame):
                    container.mux(packet)
                bar.advance(task)
        for packet in stream.encode(None):
            container.mux(packet)
        container.close()
    return n_frames
