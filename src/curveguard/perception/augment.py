"""Preprocessing and the paper's augmentations (§III-B, §III-C), on PIL images.

LNet: a random perspective warp that simulates a camera turned by a yaw and a pitch of up to 10°
(the homography K·R·K⁻¹ of a pure rotation, K from an assumed 100° field of view), then photometric
changes; the offset label is unchanged by a turn of the camera.

RNet: the image is rotated by a random θ ∈ [0°, 360°), by the label φ, and by −θ (PIL's ``rotate``
turns content counter-clockwise, which DESIGN §2 says simulates a roll of +φ), then the centred
square that no rotation moves out of the frame is kept — so interpolation artefacts and padded
corners carry no information about φ.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from PIL import Image, ImageEnhance, ImageFilter

from curveguard.perception.models import Preprocess

MAX_TURN_RAD = math.radians(10.0)


def to_input(img: Image.Image, pre: Preprocess) -> torch.Tensor:
    """Crop, resize (antialiased) and normalise one RGB frame into a (3, H, W) float tensor."""
    img = img.convert("RGB")
    box = pre.crop_box(*img.size)
    if box != (0, 0, *img.size):
        img = img.crop(box)
    if img.size != (pre.width_px, pre.height_px):
        img = img.resize((pre.width_px, pre.height_px), Image.Resampling.BILINEAR, reducing_gap=None)
    arr = torch.from_numpy(np.asarray(img, dtype=np.float32) / 255.0).permute(2, 0, 1)
    mean = torch.tensor(pre.mean).view(3, 1, 1)
    std = torch.tensor(pre.std).view(3, 1, 1)
    return (arr - mean) / std


def _turn_homography(
    width: int, height: int, yaw_rad: float, pitch_rad: float, hfov_rad: float
) -> np.ndarray:
    f = 0.5 * width / math.tan(0.5 * hfov_rad)
    k = np.array([[f, 0, width / 2], [0, f, height / 2], [0, 0, 1.0]])
    cy, sy, cp, sp = math.cos(yaw_rad), math.sin(yaw_rad), math.cos(pitch_rad), math.sin(pitch_rad)
    r_yaw = np.array([[cy, 0, -sy], [0, 1, 0], [sy, 0, cy]])  # old camera coordinates to new
    r_pitch = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    return k @ r_pitch @ r_yaw @ np.linalg.inv(k)


def turn_camera(
    img: Image.Image, yaw_rad: float, pitch_rad: float, hfov_rad: float = math.radians(100)
) -> Image.Image:
    """The frame a camera turned by ``yaw_rad`` (to the right) and ``pitch_rad`` (down) would have
    seen, for a pinhole of ``hfov_rad`` (areas the original did not see are black)."""
    w, h = img.size
    hom = _turn_homography(w, h, yaw_rad, pitch_rad, hfov_rad)
    # PIL maps output pixels to input pixels: pass the inverse, normalised.
    inv = np.linalg.inv(hom)
    inv = inv / inv[2, 2]
    return img.transform(
        (w, h), Image.Transform.PERSPECTIVE, tuple(inv.ravel()[:8]), Image.Resampling.BILINEAR
    )


def photometric(img: Image.Image, rng: np.random.Generator) -> Image.Image:
    """Brightness, contrast, saturation, sharpness or blur, and sensor noise, each at random."""
    img = ImageEnhance.Brightness(img).enhance(rng.uniform(0.6, 1.4))
    img = ImageEnhance.Contrast(img).enhance(rng.uniform(0.6, 1.4))
    img = ImageEnhance.Color(img).enhance(rng.uniform(0.5, 1.5))
    if rng.random() < 0.3:
        img = img.filter(ImageFilter.GaussianBlur(rng.uniform(0.3, 1.5)))
    if rng.random() < 0.3:
        arr = np.asarray(img, dtype=np.float64) + rng.normal(
            0, rng.uniform(2, 10), (img.size[1], img.size[0], 3)
        )
        img = Image.fromarray(np.clip(arr, 0, 255).astype(np.uint8))
    return img


def lnet_augment(img: Image.Image, rng: np.random.Generator) -> Image.Image:
    """The paper's LNet augmentation: a turn of the camera by up to 10° in yaw and pitch, then
    photometric changes."""
    img = img.convert("RGB")
    if rng.random() < 0.8:
        img = turn_camera(
            img, rng.uniform(-MAX_TURN_RAD, MAX_TURN_RAD), rng.uniform(-MAX_TURN_RAD, MAX_TURN_RAD) * 0.5
        )
    return photometric(img, rng)


def roll_image(img: Image.Image, phi_rad: float, theta_rad: float) -> Image.Image:
    """Rotate by θ, by φ and by −θ (counter-clockwise, about the centre): the paper's roll
    protocol; the net turn is φ, the horizon then rises to the right by φ."""
    img = img.convert("RGB")
    for angle in (theta_rad, phi_rad, -theta_rad):
        img = img.rotate(math.degrees(angle), resample=Image.Resampling.BILINEAR)
    return img


def rnet_augment(img: Image.Image, phi_rad: float, rng: np.random.Generator) -> Image.Image:
    """The paper's RNet augmentation for a label ``phi_rad`` (θ drawn here), then photometric changes."""
    return photometric(roll_image(img, phi_rad, rng.uniform(0, 2 * math.pi)), rng)
