"""Learning datasets as the paper's camera rig records them: 7 cameras 0.3 m apart, 10 Hz, many roads.

Each sequence is its own procedural road, look and camera (field of view, distortion, height and
pitch drawn at random), driven at a steady speed with a slow drift inside the lane and mount
vibration. Every frame is rendered from each camera of the rig; a row of the manifest (DESIGN §5)
gives the camera's true offset from the lane centre (the rig's drift included), the lane width and
the camera height. Splits are drawn by sequence, so no road is in two splits.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from curveguard._io import atomic_path
from curveguard.datasets.split import PAPER_SPLIT, assign_splits, check_split
from curveguard.errors import InputError
from curveguard.params import Camera
from curveguard.perception.camera import lean_pose
from curveguard.sim.render import render
from curveguard.sim.roads import random_road
from curveguard.sim.scene import RoadScene, make_world, random_style

#: The paper's rig: 7 cameras from −0.9 to +0.9 m (index 0 … 6, left to right).
RIG_OFFSETS_M = tuple(round(-0.9 + 0.3 * k, 1) for k in range(7))


@dataclass(frozen=True)
class DatasetOptions:
    """How a simulated learning dataset is drawn."""

    sequences: int = 20
    """Number of sequences (roads), >= 1."""
    frames_per_sequence: int = 20
    """Frames per sequence, at ``rate_hz`` (>= 1)."""
    rate_hz: float = 10.0
    width_px: int = 320
    height_px: int = 180
    offsets_m: tuple[float, ...] = RIG_OFFSETS_M
    split: tuple[float, float, float] = PAPER_SPLIT
    """Shares of the sequences in train, val and test (summing to 1)."""
    max_roll_rad: float = 0.0
    """0 for the upright rig of the paper; above 0, every frame is rolled at random within ±this
    (a leaning camera, rendered as such), and the manifest records ``roll_deg``."""
    image_format: str = "jpg"
    """``jpg`` (quality 95) or ``png``."""

    def __post_init__(self) -> None:
        if self.sequences < 1 or self.frames_per_sequence < 1:
            raise InputError("a dataset needs at least one sequence of at least one frame")
        if not self.offsets_m:
            raise InputError("a rig needs at least one camera offset")
        check_split(self.split)
        if self.image_format not in ("jpg", "png"):
            raise InputError(f"image format must be jpg or png, got {self.image_format!r}")
        if not 0 <= self.max_roll_rad <= math.radians(70):
            raise InputError("the largest roll must be within 0 … 70°")


def random_camera(rng: np.random.Generator, width_px: int, height_px: int) -> Camera:
    """A camera of the kinds riders and rigs use: 80–120° field of view, barrel distortion on half
    of them, 0.9–1.6 m high, pitched 0–10° down."""
    return Camera(
        width_px=width_px,
        height_px=height_px,
        hfov_rad=math.radians(rng.uniform(80, 120)),
        distortion=float(rng.uniform(-0.25, 0.0)) if rng.random() < 0.5 else 0.0,
        height_m=float(rng.uniform(0.9, 1.6)),
        pitch_rad=math.radians(rng.uniform(0.0, 10.0)),
    )


def sequence_rows(
    seq: int, split: str, opts: DatasetOptions, rng: np.random.Generator, images: Path | None
) -> Iterator[dict[str, object]]:
    """Render one sequence; yield its manifest rows (images written under ``images`` when given)."""
    lane = float(rng.uniform(2.75, 3.75))
    speed = float(rng.uniform(8.0, 25.0))
    duration = opts.frames_per_sequence / opts.rate_hz
    road = random_road(speed * duration + 800.0, seed=int(rng.integers(2**31)), width_m=lane)
    scene = RoadScene.from_profile(road, left_width_m=lane + float(rng.uniform(-0.2, 0.2)))
    world = make_world(scene, random_style(rng), rng)
    cam = random_camera(rng, opts.width_px, opts.height_px)
    s0 = float(rng.uniform(10.0, 300.0))
    amp, period, phase = rng.uniform(0.0, 0.3), rng.uniform(4.0, 15.0), rng.uniform(0, 2 * np.pi)
    for frame in range(opts.frames_per_sequence):
        t = frame / opts.rate_hz
        s = s0 + speed * t
        drift = amp * math.sin(2 * math.pi * t / period + phase)
        drift_rate = amp * 2 * math.pi / period * math.cos(2 * math.pi * t / period + phase)
        heading = float(scene.heading_at(s)) - drift_rate / speed + math.radians(rng.normal(0, 0.5))
        pitch_jitter = math.radians(rng.normal(0, 0.5))
        roll = float(rng.uniform(-opts.max_roll_rad, opts.max_roll_rad))
        for cam_idx, cam_off in enumerate(opts.offsets_m):
            # The camera sits at lane centre + drift + its rig offset; with roll, the contact point
            # lies h_c·sin φ left of it (DESIGN §2).
            offset = drift + cam_off
            n_contact = lane / 2 + offset - cam.height_m * math.sin(roll)
            x, y = scene.point(s, n_contact)
            pose = lean_pose((float(x), float(y)), heading, roll, cam, pitch_offset_rad=pitch_jitter)
            frame_rng = np.random.default_rng([seq, frame, cam_idx, int(rng.integers(2**31))])
            rel = Path("images") / f"{seq:05d}" / f"{frame:05d}_{cam_idx}.{opts.image_format}"
            if images is not None:
                img = render(world, cam, pose, frame_rng, s_cam_m=s)
                target = images.parent / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                with atomic_path(target) as tmp:
                    Image.fromarray(img).save(
                        tmp, format="JPEG" if opts.image_format == "jpg" else "PNG", quality=95
                    )
            yield {
                "path": rel.as_posix(),
                "camera": cam_idx,
                "offset_m": offset,
                "sequence": seq,
                "frame": frame,
                "time": t,
                "split": split,
                "roll_deg": math.degrees(roll) if opts.max_roll_rad > 0 else float("nan"),
                "lane_width_m": lane,
                "camera_height_m": cam.height_m,
            }


def write_sim_dataset(
    out_dir: str | Path, opts: DatasetOptions, seed: int = 0, *, progress: bool = True
) -> Path:
    """Render a learning dataset into ``out_dir`` (images plus ``manifest.parquet``); returns the
    manifest's path. The manifest is written last, so a folder without one is an unfinished run."""
    from rich.progress import Progress

    from curveguard.datasets.manifest import write_manifest

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    splits = assign_splits(opts.sequences, opts.split, seed)
    rows: list[dict[str, object]] = []
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task("rendering sequences", total=opts.sequences)
        for seq in range(opts.sequences):
            rng = np.random.default_rng([seed, seq])
            rows.extend(sequence_rows(seq, splits[seq], opts, rng, out / "images"))
            bar.advance(task)
    return write_manifest(rows, out / "manifest.parquet")
