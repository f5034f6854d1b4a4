"""Training LNet and RNet: Adam, L1 (RNet, the paper's mean absolute error) or smooth L1 (LNet).

On a GPU it uses mixed precision (bfloat16 autocast) and channels-last; on the CPU plain float32.
Checkpoints (config, metrics, preprocessing, optimizer state) are written atomically after every
epoch, and ``resume`` continues from the last one. ``max_minutes`` stops at an epoch boundary once
the budget is spent, for CPU runs.
"""

from __future__ import annotations

import math
import random
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn
from torch.utils.data import DataLoader

from curveguard.datasets.manifest import read_manifest
from curveguard.errors import InputError
from curveguard.perception.data import FrameDataset
from curveguard.perception.models import build_model, get_spec, load_checkpoint, save_checkpoint


@dataclass(frozen=True)
class TrainConfig:
    """A training run."""

    model: str = "lnet"
    """Registry name, or ``lnet``/``rnet`` for the task's default."""
    epochs: int = 10
    batch_size: int = 32
    lr: float = 1e-5
    """Adam's learning rate (the paper's 1e-5)."""
    weight_decay: float = 0.0
    workers: int = 2
    """DataLoader worker processes (0: load in the training process)."""
    seed: int = 0
    device: str = "auto"
    """``auto`` (CUDA where present), ``cpu`` or ``cuda``."""
    pretrained: bool = True
    """Start from ImageNet weights where they ship locally."""
    max_minutes: float = 0.0
    """Stop after the epoch that passes this wall-clock budget (0: no budget)."""
    max_train_images: int = 0
    """Use at most this many training images per epoch, drawn anew each epoch (0: all)."""
    threads: int = 0
    """torch CPU threads (0: torch's default)."""

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise InputError("epochs and batch size must be at least 1")
        if not (self.lr > 0 and math.isfinite(self.lr)):
            raise InputError("the learning rate must be a positive number")
        if self.device not in ("auto", "cpu", "cuda"):
            raise InputError(f"device must be auto, cpu or cuda, got {self.device!r}")


def resolve_device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise InputError("--device cuda was asked for but no CUDA device is available")
    return torch.device(name)


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def _loss(task: str) -> nn.Module:
    return nn.L1Loss() if task == "rnet" else nn.SmoothL1Loss(beta=0.05)


def evaluate_loader(
    model: nn.Module, loader: DataLoader, device: torch.device
) -> tuple[np.ndarray, np.ndarray]:
    """Predictions and targets over a loader (inference mode, float32 outputs)."""
    model.eval()
    preds, targets = [], []
    use_amp = device.type == "cuda"
    with torch.inference_mode():
        for x, y in loader:
            x = x.to(device, non_blocking=True)
            if use_amp:
                x = x.to(memory_format=torch.channels_last)
            with torch.autocast(device.type, dtype=torch.bfloat16, enabled=use_amp):
                out = model(x)
            preds.append(out.float().cpu().numpy().ravel())
            targets.append(y.numpy().ravel())
    return np.concatenate(preds), np.concatenate(targets)


def train(
    data_dir: str | Path,
    out_path: str | Path,
    cfg: TrainConfig,
    *,
    resume: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Train on the ``train`` split of a learning dataset, validate on ``val`` after each epoch and
    keep the checkpoint with the lowest validation MAE at ``out_path`` (the last one beside it as
    ``*.last.pt``, for resuming). Returns the final metrics."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    seed_everything(cfg.seed)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    device = resolve_device(cfg.device)
    spec = get_spec(cfg.model)
    manifest = read_manifest(data_dir)
    train_idx, val_idx = manifest.select("train"), manifest.select("val")
    if val_idx.size == 0:
        val_idx = manifest.select("test")
    train_set = FrameDataset(manifest, train_idx, spec, train=True, seed=cfg.seed)
    val_set = FrameDataset(manifest, val_idx, spec, train=False, seed=cfg.seed + 1)
    out_path = Path(out_path)
    last_path = out_path.with_suffix(".last.pt")

    model = build_model(spec, pretrained=cfg.pretrained).to(device)
    if device.type == "cuda":
        model = model.to(memory_format=torch.channels_last)
    optimizer = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    history: list[dict[str, float]] = []
    start_epoch, best = 0, math.inf
    if resume and last_path.is_file():
        loaded = load_checkpoint(last_path, device)
        model.load_state_dict(loaded.model.state_dict())
        if "optimizer" in loaded.checkpoint:
            optimizer.load_state_dict(loaded.checkpoint["optimizer"])
            for group in optimizer.param_groups:  # the resumed run's learning rate is this config's
                group["lr"] = cfg.lr
        start_epoch = int(loaded.checkpoint["epoch"])
        history = list(loaded.checkpoint["metrics"].get("history", []))
        best = min((h["val_mae"] for h in history), default=math.inf)
    loss_fn = _loss(spec.task)
    use_amp = device.type == "cuda"
    val_loader = DataLoader(val_set, batch_size=cfg.batch_size * 2, num_workers=cfg.workers)
    t_start = time.perf_counter()
    metrics: dict[str, Any] = {"history": history}
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    with Progress(*columns, disable=not progress) as bar:
        for epoch in range(start_epoch, cfg.epochs):
            train_set.epoch = epoch
            rng = np.random.default_rng([cfg.seed, epoch])
            order = rng.permutation(len(train_set))
            if cfg.max_train_images:
                order = order[: cfg.max_train_images]
            loader = DataLoader(
                torch.utils.data.Subset(train_set, order.tolist()),
                batch_size=cfg.batch_size,
                num_workers=cfg.workers,
                drop_last=len(order) > cfg.batch_size,
                persistent_workers=False,
                pin_memory=device.type == "cuda",
            )
            task = bar.add_task(f"{spec.name} epoch {epoch + 1}/{cfg.epochs}", total=len(loader), info="")
            model.train()
            running, seen = 0.0, 0
            for x, y in loader:
                x, y = x.to(device, non_blocking=True), y.to(device, non_blocking=True)
                if use_amp:
                    x = x.to(memory_format=torch.channels_last)
                with torch.autocast(device.type, dtype=torch.bfloat16, enabled=use_amp):
                    loss = loss_fn(model(x).float(), y)
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                optimizer.step()
                running += float(loss.detach()) * len(y)
                seen += len(y)
                bar.update(task, advance=1, info=f"loss {running / seen:.4f}")
            pred, target = evaluate_loader(model, val_loader, device)
            val_mae = float(np.mean(np.abs(pred - target)))
            history.append({"epoch": epoch + 1, "train_loss": running / max(seen, 1), "val_mae": val_mae})
            bar.update(
                task, info=f"loss {running / max(seen, 1):.4f} val MAE {val_mae:.4f} {spec.target_unit}"
            )
            metrics = {
                "history": history,
                "val_mae": val_mae,
                "unit": spec.target_unit,
                "minutes": (time.perf_counter() - t_start) / 60,
            }
            config = {**asdict(cfg), "data": str(data_dir), "device_used": str(device)}
            save_checkpoint(
                last_path, spec, model, config=config, metrics=metrics, optimizer=optimizer, epoch=epoch + 1
            )
            if val_mae < best:
                best = val_mae
                save_checkpoint(
                    out_path,
                    spec,
                    model,
                    config=config,
                    metrics={**metrics, "best_epoch": epoch + 1},
                    epoch=epoch + 1,
                    half=True,
                )
            if cfg.max_minutes and (time.perf_counter() - t_start) / 60 >= cfg.max_minutes:
                break
    return {**metrics, "best_val_mae": best}
