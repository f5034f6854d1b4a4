"""Rendered images against the pinhole geometry: marking positions, the horizon under roll, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.params import Camera
from curveguard.perception.camera import lean_pose
from curveguard.sim.render import render
from curveguard.sim.roads import Segment, random_road, road_from_segments
from curveguard.sim.scene import RoadScene, Style, make_world, random_style

PLAIN = Style(
    asphalt_rgb=(0.1, 0.1, 0.1),
    asphalt_texture=0.0,
    centre_line="solid",
    centre_rgb=(1.0, 1.0, 1.0),
    edge_lines=False,
    line_width_m=0.15,
    shoulder_m=5.0,
    verge_rgb=(0.0, 0.0, 0.0),
    terrain_rgb=(0.0, 0.0, 0.0),
    ground_texture=0.0,
    sky_top_rgb=(1.0, 1.0, 1.0),
    sky_horizon_rgb=(1.0, 1.0, 1.0),
    relief_height_rad=0.0,
    fog_m=1e9,
    post_spacing_m=0.0,
    tree_density_per_km=0.0,
    noise_sigma=0.0,
    vignetting=0.0,
)


@pytest.fixture(scope="module")
def straight() -> RoadScene:
    return RoadScene.from_profile(road_from_segments([Segment(1000.0)], width_m=3.5))


def _frame(scene: RoadScene, cam: Camera, offset_m: float, roll_rad: float = 0.0) -> np.ndarray:
    world = make_world(scene, PLAIN, np.random.default_rng(0))
    s = 100.0
    n = 1.75 + offset_m - cam.height_m * math.sin(roll_rad)
    x, y = scene.point(s, n)
    pose = lean_pose((float(x), float(y)), float(scene.heading_at(s)), roll_rad, cam)
    return render(world, cam, pose, np.random.default_rng(0), s_cam_m=s).astype(np.float64) / 255


def _line_centre(row: np.ndarray) -> float:
    w = np.clip(row.mean(axis=-1) - 0.2, 0, None)
    return float((w * (np.arange(row.shape[0]) + 0.5)).sum() / w.sum())


def test_centre_line_where_the_pinhole_puts_it_and_shifts_with_offset(straight: RoadScene) -> None:
    cam = Camera(width_px=320, height_px=180, pitch_rad=0.0, height_m=1.0)
    rows = [115, 130, 150]
    base = _frame(straight, cam, 0.0)
    moved = _frame(straight, cam, 0.3)
    for v in rows:
        dv = v + 0.5 - 90  # pixels below the horizon
        # The line lies b_r/2 + offset left of the camera, at ground distance f·h/dv.
        expected = 160 - dv * (1.75 + 0.0) / cam.height_m
        assert _line_centre(base[v]) == pytest.approx(expected, abs=0.3)
        shift = _line_centre(moved[v]) - _line_centre(base[v])
        assert shift == pytest.approx(-0.3 * dv / cam.height_m, abs=0.3)


@pytest.mark.parametrize("roll_deg", [-25.0, 10.0, 30.0])
def test_roll_makes_the_horizon_rise_to_the_right_by_phi(straight: RoadScene, roll_deg: float) -> None:
    cam = Camera(width_px=320, height_px=180, pitch_rad=0.0, height_m=1.1)
    img = _frame(straight, cam, 0.0, math.radians(roll_deg))
    grey = img.mean(axis=-1)
    cols = np.arange(60, 260)
    # First row (from the top) that is darker than the sky, interpolated to sub-pixel.
    rows = []
    for c in cols:
        col = grey[:, c]
        k = int(np.argmax(col < 0.75))
        rows.append(k - 1 + (col[k - 1] - 0.75) / (col[k - 1] - col[k]) + 0.5)
    slope = np.polyfit(cols + 0.5, np.asarray(rows), 1)[0]
    assert math.degrees(math.atan(-slope)) == pytest.approx(roll_deg, abs=0.3)


def test_same_seed_same_frame_and_styles_differ() -> None:
    scene = RoadScene.from_profile(random_road(600.0, seed=4))
    cam = Camera(width_px=96, height_px=54)

    def frame(seed: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        world = make_world(scene, random_style(rng), rng)
        x, y = scene.point(50.0, 1.75)
        pose = lean_pose((float(x), float(y)), float(scene.heading_at(50.0)), 0.1, cam)
        return render(world, cam, pose, np.random.default_rng(seed), s_cam_m=50.0)

    a, b, c = frame(3), frame(3), frame(5)
    assert a.shape == (54, 96, 3) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    assert np.abs(a.astype(int) - c.astype(int)).mean() > 5
