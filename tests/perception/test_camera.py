"""Camera geometry against pinhole formulas worked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.errors import InputError
from curveguard.params import Camera
from curveguard.perception.camera import camera_rotation, horizon_angle_rad, lean_pose, pixel_rays, project


def test_ground_point_projects_where_the_pinhole_says() -> None:
    # Level camera 1.1 m up, heading east: a ground point 10 m ahead and 1 m right lies
    # f·1/10 right of the centre and f·1.1/10 below it.
    cam = Camera(width_px=320, height_px=180, pitch_rad=0.0)
    pose = lean_pose((0.0, 0.0), 0.0, 0.0, cam)
    u, v, front = project(cam, pose.to_camera(np.array([[10.0, -1.0, 0.0]])))
    f = cam.focal_px
    assert front[0]
    assert u[0] == pytest.approx(160 + f * 0.1, abs=1e-9)
    assert v[0] == pytest.approx(90 + f * 0.11, abs=1e-9)


def test_pitch_moves_the_horizon_up_by_f_tan_pitch() -> None:
    cam = Camera(pitch_rad=math.radians(5.0))
    pose = lean_pose((0.0, 0.0), 0.3, 0.0, cam)
    far = np.array([[1e7 * math.cos(0.3), 1e7 * math.sin(0.3), 1.1]])
    _, v, _ = project(cam, pose.to_camera(far))
    assert v[0] == pytest.approx(90 - cam.focal_px * math.tan(math.radians(5.0)), abs=1e-3)


def test_rays_invert_the_distortion() -> None:
    cam = Camera(width_px=64, height_px=36, hfov_rad=math.radians(120), distortion=-0.25)
    rays = pixel_rays(cam).astype(np.float64)
    u, v, _ = project(cam, rays.reshape(-1, 3))
    uu, vv = np.meshgrid(np.arange(64) + 0.5, np.arange(36) + 0.5)
    assert np.abs(u - uu.ravel()).max() < 1e-3
    assert np.abs(v - vv.ravel()).max() < 1e-3


def test_leaning_right_moves_camera_right_and_horizon_rises_right() -> None:
    cam = Camera(pitch_rad=0.0, height_m=1.0)
    phi = math.radians(30.0)
    pose = lean_pose((0.0, 0.0), math.pi / 2, phi, cam)  # heading north: right is east
    assert pose.position_m == pytest.approx([math.sin(phi), 0.0, math.cos(phi)])
    assert horizon_angle_rad(pose) == pytest.approx(phi)
    # A far point level with the camera, to the right, appears above the image centre row.
    _, v, _ = project(cam, pose.to_camera(np.array([[1e6, 1e6, pose.position_m[2]]])))
    assert v[0] < cam.height_px / 2


def test_rotation_is_orthonormal() -> None:
    r = camera_rotation(1.0, 0.2, -0.4)
    assert r.T @ r == pytest.approx(np.eye(3))
    assert np.linalg.det(r) == pytest.approx(1.0)


@pytest.mark.parametrize(
    "field, value",
    [("width_px", 10.5), ("height_px", 4), ("hfov_rad", 3.0), ("distortion", 0.9), ("pitch_rad", 1.0)],
)
def test_bad_camera_is_refused(field: str, value: float) -> None:
    with pytest.raises(InputError, match=field):
        Camera(**{field: value})


def test_camera_from_config_takes_degrees() -> None:
    cam = Camera.from_dict({"hfov_deg": 90, "pitch_deg": 5, "height_m": 1.2})
    assert cam.hfov_rad == pytest.approx(math.pi / 2)
    assert cam.focal_px == pytest.approx(160.0)
    with pytest.raises(InputError, match="unknown camera field"):
        Camera.from_dict({"fov": 90})


def test_field_of_view_is_edge_to_edge_with_distortion() -> None:
    cam = Camera(width_px=640, height_px=360, hfov_rad=math.radians(110), distortion=-0.2)
    half = math.radians(55)
    u, v, _ = project(cam, np.array([[math.sin(half), 0.0, math.cos(half)]]))
    assert u[0] == pytest.approx(640.0, abs=1e-6) and v[0] == pytest.approx(180.0)
    with pytest.raises(InputError, match="too strong"):
        Camera(hfov_rad=math.radians(140), distortion=0.3)
