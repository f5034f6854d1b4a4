"""Evaluation of LNet and RNet: the paper's metrics on a learning dataset, and its two sweeps.

LNet: MAE in metres and in camera units (the rig's 0.3 m spacing, as the paper quotes it). RNet:
MAE in degrees and the area under the cumulative error curve up to 1°, 5° and 10° (AUC@t =
(1/t)·∫₀ᵗ P(|error| ≤ x) dx, 1 for a perfect model). The sweeps render with the simulator: a
camera crossing a 3.2 m lane in 126 frames, and a roll from −50° to +50°.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from torch.utils.data import DataLoader

from curveguard.manifest import read_manifest
from curveguard.perception.data import FrameDataset
from curveguard.perception.infer import batch_inputs
from curveguard.perception.models import LoadedModel
from curveguard.perception.train import evaluate_loader

RIG_SPACING_M = 0.3


def auc_at(errors: NDArray[np.float64], threshold: float, steps: int = 1000) -> float:
    """Area under the cumulative distribution of |errors| on [0, threshold], normalised to 1.

    >>> auc_at(np.zeros(5), 1.0), round(auc_at(np.full(4, 0.5), 1.0), 3)
    (1.0, 0.5)
    """
    err = np.sort(np.abs(np.asarray(errors, dtype=np.float64)))
    grid = np.linspace(0.0, threshold, steps + 1)
    cdf = np.searchsorted(err, grid, side="right") / err.size
    return float(np.trapezoid(cdf, grid) / threshold)


def metrics(task: str, pred: NDArray[np.float64], target: NDArray[np.float64]) -> dict[str, Any]:
    err = pred - target
    if task == "lnet":
        mae = float(np.mean(np.abs(err)))
        return {
            "n": int(err.size),
            "mae_m": mae,
            "mae_cameras": mae / RIG_SPACING_M,
            "median_abs_m": float(np.median(np.abs(err))),
            "bias_m": float(np.mean(err)),
        }
    deg = np.degrees(err)
    return {
        "n": int(err.size),
        "mae_deg": float(np.mean(np.abs(deg))),
        "median_abs_deg": float(np.median(np.abs(deg))),
        "auc_1deg": auc_at(deg, 1.0),
        "auc_5deg": auc_at(deg, 5.0),
        "auc_10deg": auc_at(deg, 10.0),
        "bias_deg": float(np.mean(deg)),
    }


def evaluate_dataset(
    loaded: LoadedModel,
    data_dir: str | Path,
    *,
    split: str | None = "test",
    batch_size: int = 64,
    workers: int = 0,
    seed: int = 12345,
    device: str = "cpu",
) -> dict[str, Any]:
    """Metrics of a model on a split of a dataset (``split`` None: every row; where the split is empty
    the whole manifest is used, so a folder of test images only works as it is). RNet is evaluated
    on the images as they are where a row has ``roll_deg``, and by the rotation protocol (rolls
    drawn from ``seed``) where it has not."""
    manifest = read_manifest(data_dir)
    idx = manifest.select(split)
    if idx.size == 0:
        idx = manifest.select(None)
    recorded = int(np.isfinite(manifest.roll_deg[idx]).sum())
    dataset = FrameDataset(manifest, idx, loaded.spec, train=False, seed=seed, as_recorded="auto")
    loader = DataLoader(dataset, batch_size=batch_size, num_workers=workers)
    pred, target = evaluate_loader(loaded.model, loader, torch.device(device))
    out = metrics(loaded.spec.task, pred, target)
    out.update(
        model=loaded.spec.name, data=str(data_dir), split=split if manifest.select(split).size else "all"
    )
    if loaded.spec.task == "rnet":
        if recorded == idx.size:
            out["protocol"] = "as recorded (roll_deg)"
        elif recorded == 0:
            out["protocol"] = "rotation (paper §III-C)"
        else:
            out["protocol"] = f"{recorded} rows as recorded (roll_deg), {idx.size - recorded} by rotation"
    return out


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
    from curveguard.sim.camera import lean_pose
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


def run_sweep(
    loaded: LoadedModel, kind: str, plot: str | Path | None = None, **kwargs: Any
) -> dict[str, Any]:
    """Predict along a sweep; metrics, and a plot of prediction against truth where asked."""
    frames, truth = render_sweep(kind, **kwargs)
    with torch.inference_mode():
        pred = loaded.model(batch_inputs(frames, loaded)).float().numpy().ravel().astype(np.float64)
    out = metrics(loaded.spec.task, pred, truth)
    out.update(model=loaded.spec.name, sweep=kind, frames=len(frames))
    if plot is not None:
        from curveguard.report.plots import save_figure, sweep_figure

        scale = 1.0 if kind == "lane" else 180 / math.pi
        save_figure(sweep_figure(truth * scale, pred * scale, kind), plot)
    return out
