"""Augmentations against geometry: the roll protocol's convention and crop, the camera turn."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image, ImageDraw

from curveguard.perception.augment import lnet_augment, roll_image, to_input, turn_camera
from curveguard.perception.models import Preprocess


def _horizon_image(w: int = 320, h: int = 180) -> Image.Image:
    img = Image.new("RGB", (w, h), (255, 255, 255))
    ImageDraw.Draw(img).rectangle([0, h // 2, w, h], fill=(0, 0, 0))
    return img


def _horizon_angle_deg(img: Image.Image) -> float:
    grey = np.asarray(img.convert("L"), dtype=np.float64) / 255
    # Only inside the circle every rotation keeps (outside it lies padding).
    cols = np.arange(grey.shape[1] // 2 - 40, grey.shape[1] // 2 + 40)
    top = 20
    rows = [top + np.argmax(grey[top:, c] < 0.5) for c in cols]
    return math.degrees(math.atan(-np.polyfit(cols, rows, 1)[0]))


@pytest.mark.parametrize("phi_deg", [-60.0, -12.0, 25.0])
def test_roll_protocol_turns_the_horizon_up_to_the_right_by_phi(phi_deg: float) -> None:
    out = roll_image(_horizon_image(), math.radians(phi_deg), theta_rad=math.radians(137.0))
    assert _horizon_angle_deg(out) == pytest.approx(phi_deg, abs=1.0)


def test_rotation_safe_crop_sees_no_padding() -> None:
    pre = Preprocess(112, 112, "rotation_safe")
    white = Image.new("RGB", (640, 360), (255, 255, 255))
    for theta in (0.3, 1.1, 2.5):
        rolled = roll_image(white, 0.7, theta)
        left, top, right, bottom = pre.crop_box(640, 360)
        crop = np.asarray(rolled.crop((left, top, right, bottom)))
        assert crop.min() >= 250  # no black border or padding inside the crop
    assert to_input(white, pre).shape == (3, 112, 112)


def test_turning_the_camera_right_moves_the_scene_left() -> None:
    img = Image.new("RGB", (320, 180))
    ImageDraw.Draw(img).ellipse([157, 87, 163, 93], fill=(255, 255, 255))
    yaw = math.radians(8.0)
    out = np.asarray(turn_camera(img, yaw, 0.0, hfov_rad=math.radians(100)).convert("L"), dtype=np.float64)
    cols = np.nonzero(out.max(axis=0) > 100)[0]
    f = 160 / math.tan(math.radians(50))
    assert cols.mean() + 0.5 == pytest.approx(160 - f * math.tan(yaw), abs=1.0)


def test_lnet_augment_is_reproducible_by_seed() -> None:
    img = _horizon_image()
    a = lnet_augment(img, np.random.default_rng(4))
    b = lnet_augment(img, np.random.default_rng(4))
    assert np.array_equal(np.asarray(a), np.asarray(b))
