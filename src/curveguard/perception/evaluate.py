"""Evaluation of LNet and RNet: the paper's metrics on a learning dataset, and its two sweeps.

LNet: MAE in metres and in camera units (the rig's 0.3 m spacing, as the paper quotes it). RNet:
MAE in degrees and the area under the cumulative error curve up to 1°, 5° and 10° (AUC@t =
(1/t)·∫₀ᵗ P(|error| ≤ x) dx, 1 for a perfect model). The sweeps render with the simulator: a
camera crossing a 3.2 m lane in 126 frames, and a roll from −50° to +50°.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from torch.utils.data import DataLoader

from curveguard.datasets.manifest import read_manifest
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


def run_sweep(
    loaded: LoadedModel,
    kind: str,
    frames: list[NDArray[np.uint8]],
    truth: NDArray[np.float64],
) -> tuple[dict[str, Any], NDArray[np.float64]]:
    """Predict along a sweep (``lane``: true camera offsets, m; ``roll``: true rolls, rad; the frames
    from ``sim.sweep.render_sweep`` or a recorded rig): the metrics and the predictions (the unit of
    ``truth``), for :func:`curveguard.report.plots.sweep_figure`."""
    with torch.inference_mode():
        pred = loaded.model(batch_inputs(frames, loaded)).float().numpy().ravel().astype(np.float64)
    out = metrics(loaded.spec.task, pred, truth)
    out.update(model=loaded.spec.name, sweep=kind, frames=len(frames))
    return out, pred
