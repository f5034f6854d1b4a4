"""Camera geometry: pixel rays, projection with radial distortion, and the camera's pose on a road.

Frames. World: x east, y north, z up (m), a local plane. Camera: x right, y down, z forward (the
computer-vision convention). A pose is the camera centre in the world and the rotation whose columns
are the camera's right, down and forward axes in world coordinates.

Distortion is the one-parameter division model, x_u = x_d / (1 + λ·r_d²) on normalised coordinates
(Fitzgibbon, CVPR 2001), which stays invertible over the wide fields of action cameras where the
polynomial Brown model folds over. Rendering needs x_u from x_d (closed form above); projection
needs the inverse, the root r_d = (1 − √(1 − 4λr_u²)) / (2λr_u) of λr_u·r_d² − r_d + r_u = 0.
OpenCV has neither this model's projection nor a small footprint, so the two formulas are here.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from curveguard.params import Camera

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=16)
def pixel_rays(cam: Camera) -> NDArray[np.float32]:
    """Unit ray of every pixel centre in the camera frame, shape (height, width, 3), float32.

    >>> rays = pixel_rays(Camera(width_px=32, height_px=18))
    >>> bool(np.allclose(np.linalg.norm(rays, axis=-1), 1.0, atol=1e-6)), bool((rays[..., 2] > 0).all())
    (True, True)
    """
    f = cam.focal_px
    u = (np.arange(cam.width_px) + 0.5 - cam.width_px / 2) / f
    v = (np.arange(cam.height_px) + 0.5 - cam.height_px / 2) / f
    xd, yd = np.meshgrid(u, v)
    factor = 1.0 + cam.distortion * (xd * xd + yd * yd)
    xu, yu = xd / factor, yd / factor
    rays = np.stack([xu, yu, np.ones_like(xu)], axis=-1)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    rays.setflags(write=False)
    return rays.astype(np.float32)


def project(cam: Camera, points_cam: FloatArray) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Pixel coordinates (u, v; continuous, pixel centres at +0.5) of points given in the camera frame
    (shape (..., 3)), and whether each lies in front of the camera.

    >>> cam = Camera(width_px=320, height_px=180)
    >>> u, v, ok = project(cam, np.array([[0.0, 0.0, 10.0]]))
    >>> float(u[0]), float(v[0]), bool(ok[0])
    (160.0, 90.0, True)
    """
    p = np.asarray(points_cam, dtype=np.float64)
    z = p[..., 2]
    front = z > 1e-6
    zs = np.where(front, z, np.nan)
    x, y = p[..., 0] / zs, p[..., 1] / zs
    lam = cam.distortion
    if lam != 0.0:
        r_u = np.hypot(x, y)
        r_d = (1 - np.sqrt(np.maximum(1 - 4 * lam * r_u * r_u, 0.0))) / (2 * lam * np.maximum(r_u, 1e-12))
        factor = np.where(r_u > 1e-12, r_d / np.maximum(r_u, 1e-12), 1.0)
    else:
        factor = np.ones_like(x)
    f = cam.focal_px
    return f * x * factor + cam.width_px / 2, f * y * factor + cam.height_px / 2, front


@dataclass(frozen=True, eq=False)
class Pose:
    """Where a camera is and how it is turned."""

    position_m: FloatArray
    """Camera centre in the world, (x, y, z), m."""
    rotation: FloatArray
    """3×3; columns: the camera's right, down and forward axes in world coordinates."""

    def to_camera(self, points_world: FloatArray) -> FloatArray:
        """World points (..., 3) in the camera frame."""
        return (np.asarray(points_world, dtype=np.float64) - self.position_m) @ self.rotation


def camera_rotation(heading_rad: float, pitch_rad: float, roll_rad: float) -> FloatArray:
    """Camera axes for a forward heading (counter-clockwise from east), a downward pitch and a roll.

    Roll φ > 0 (leaning right) turns the camera clockwise as the rider sees it: its right axis dips and
    the horizon in the image rises to the right by φ (DESIGN §2). The roll turns about the bike's
    longitudinal (horizontal) axis, then the camera is pitched on the bike.
    """
    ch, sh = np.cos(heading_rad), np.sin(heading_rad)
    forward0 = np.array([ch, sh, 0.0])
    right0 = np.array([sh, -ch, 0.0])
    down0 = np.array([0.0, 0.0, -1.0])
    cr, sr = np.cos(roll_rad), np.sin(roll_rad)
    right1 = cr * right0 + sr * down0
    down1 = cr * down0 - sr * right0
    cp, sp = np.cos(pitch_rad), np.sin(pitch_rad)
    forward = cp * forward0 + sp * down1
    down = cp * down1 - sp * forward0
    return np.stack([right1, down, forward], axis=1)


def lean_pose(
    ground_xy_m: tuple[float, float],
    heading_rad: float,
    roll_rad: float,
    cam: Camera,
    *,
    pitch_offset_rad: float = 0.0,
    ground_z_m: float = 0.0,
) -> Pose:
    """Pose of a camera mounted ``cam.height_m`` above a tyre contact point on a bike leaning by
    ``roll_rad`` about that point: the camera moves right by h_c·sin φ and drops to h_c·cos φ (the
    inverse of DESIGN §2's n(0) = b_r/2 + offset − h_c·sin φ)."""
    right = np.array([np.sin(heading_rad), -np.cos(heading_rad), 0.0])
    h = cam.height_m
    position = np.array([ground_xy_m[0], ground_xy_m[1], ground_z_m]) + h * (
        np.sin(roll_rad) * right + np.array([0.0, 0.0, np.cos(roll_rad)])
    )
    return Pose(position, camera_rotation(heading_rad, cam.pitch_rad + pitch_offset_rad, roll_rad))


def horizon_angle_rad(pose: Pose) -> float:
    """Angle by which the horizon rises to the right in a pinhole image, rad.

    The horizon is the image line of level rays: x·r_z + y·d_z + f_z = 0 on normalised coordinates
    (r, d, f the camera axes), so its direction is (−d_z, r_z). Upright it is 0; rolled by φ with
    pitch β it is atan2(sin φ, cos β·cos φ), φ itself when the camera is level.
    """
    right_z, down_z = pose.rotation[2, 0], pose.rotation[2, 1]
    return float(np.arctan2(-right_z, -down_z))
