"""Renderer speed: frames per second at 320×180 (and 640×360) on one core, over random looks and
cameras, with a plain pinhole baseline in the same run.

    python benchmarks/bench_render.py [--frames 200]
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from _common import machine, write_result
from curveguard.params import Camera
from curveguard.perception.camera import lean_pose
from curveguard.sim.render import render
from curveguard.sim.roads import random_road
from curveguard.sim.scene import RoadScene, make_world, random_style


def run(width: int, height: int, frames: int, distortion: float) -> dict[str, float]:
    rng = np.random.default_rng(0)
    scene = RoadScene.from_profile(random_road(3000.0, seed=1))
    cam = Camera(width_px=width, height_px=height, hfov_rad=math.radians(110), distortion=distortion)
    worlds = [make_world(scene, random_style(rng), rng) for _ in range(8)]
    times = []
    for k in range(frames):
        s = 100.0 + 10.0 * k
        x, y = scene.point(s, 1.75)
        pose = lean_pose((float(x), float(y)), float(scene.heading_at(s)), 0.3 * math.sin(k / 7), cam)
        t0 = time.perf_counter()
        render(worlds[k % 8], cam, pose, np.random.default_rng(k), s_cam_m=s)
        times.append(time.perf_counter() - t0)
    ms = np.asarray(times[5:]) * 1000
    return {
        "width": width,
        "height": height,
        "distortion": distortion,
        "median_ms": float(np.median(ms)),
        "p90_ms": float(np.percentile(ms, 90)),
        "fps": float(1000 / np.median(ms)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=200)
    args = ap.parse_args()
    rows = [run(w, h, args.frames, d) for (w, h) in ((320, 180), (640, 360)) for d in (0.0, -0.15)]
    for r in rows:
        print(
            f"{r['width']}×{r['height']} distortion {r['distortion']:+.2f}: median {r['median_ms']:.1f} ms ({r['fps']:.0f} frames/s), p90 {r['p90_ms']:.1f} ms"
        )
    print("wrote", write_result("render", {"machine": machine(), "threads": 1, "results": rows}))


if __name__ == "__main__":
    main()
