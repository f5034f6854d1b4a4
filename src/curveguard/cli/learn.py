"""``curveguard train | eval | export`` and ``curveguard dataset from-rig``: LNet and RNet on learning
datasets, and learning datasets from a real camera rig."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from curveguard.cli._common import out, parse_shares
from curveguard.errors import InputError

TASK_HELP = "lnet (lane offset) or rnet (roll)."
dataset_app = typer.Typer(help="Learning datasets from real recordings.", no_args_is_help=True)


def _task(task: str) -> str:
    if task not in ("lnet", "rnet"):
        raise InputError(f"the network must be lnet or rnet, got {task!r}")
    return task


def _load(task: str, model: Path | None):  # type: ignore[no-untyped-def]
    from curveguard.errors import ModelError
    from curveguard.perception.models import load_checkpoint, shipped_model_path

    loaded = load_checkpoint(model or shipped_model_path(task))
    if loaded.spec.task != task:
        raise ModelError(f"{model}: this checkpoint is a {loaded.spec.task}, not a {task}")
    return loaded


def _show(title: str, result: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in result.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    out.print(table)


def train_cmd(
    task: Annotated[str, typer.Argument(help=TASK_HELP)],
    data: Annotated[Path, typer.Option("--data", help="Learning dataset folder (DESIGN §5 manifest).")],
    out_path: Annotated[Path, typer.Option("--out", help="Checkpoint to write (the best on val).")],
    model: Annotated[
        str | None, typer.Option(help="Registry name (default: the task's CPU default).")
    ] = None,
    epochs: Annotated[int, typer.Option()] = 10,
    batch_size: Annotated[int, typer.Option()] = 32,
    lr: Annotated[float, typer.Option(help="Adam learning rate (the paper's: 1e-5).")] = 1e-5,
    workers: Annotated[int, typer.Option(help="DataLoader workers.")] = 2,
    device: Annotated[str, typer.Option(help="auto, cpu or cuda.")] = "auto",
    seed: Annotated[int, typer.Option()] = 0,
    resume: Annotated[bool, typer.Option(help="Continue from OUT's .last.pt checkpoint.")] = False,
    max_minutes: Annotated[
        float, typer.Option(help="Stop after the epoch that passes this budget (0: none).")
    ] = 0.0,
    max_images: Annotated[
        int, typer.Option(help="Training images per epoch, drawn anew each epoch (0: all).")
    ] = 0,
    threads: Annotated[int, typer.Option(help="torch CPU threads (0: default).")] = 0,
    scratch: Annotated[bool, typer.Option(help="Start from random weights, not ImageNet.")] = False,
) -> None:
    """Train LNet or RNet (Adam; L1 loss for RNet, smooth L1 for LNet)."""
    from curveguard.perception.train import TrainConfig, train

    cfg = TrainConfig(
        model=model or _task(task),
        epochs=epochs,
        batch_size=batch_size,
        lr=lr,
        workers=workers,
        seed=seed,
        device=device,
        pretrained=not scratch,
        max_minutes=max_minutes,
        max_train_images=max_images,
        threads=threads,
    )
    result = train(data, out_path, cfg, resume=resume)
    out.print(f"best val MAE {result['best_val_mae']:.4f} {result.get('unit', '')}; checkpoint: {out_path}")


def eval_cmd(
    task: Annotated[str, typer.Argument(help=TASK_HELP)],
    data: Annotated[
        Path | None, typer.Option("--data", help="Learning dataset folder (DESIGN §5 manifest).")
    ] = None,
    model: Annotated[Path | None, typer.Option(help="Checkpoint (default: the shipped model).")] = None,
    split: Annotated[
        str, typer.Option(help="train, val, test or all (a folder without that split: all rows).")
    ] = "test",
    sweep: Annotated[
        bool, typer.Option(help="Run the paper-style sweep instead: lane crossing (lnet) or roll (rnet).")
    ] = False,
    plot: Annotated[Path | None, typer.Option(help="PNG for the sweep's plot.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the metrics as JSON.")] = False,
    workers: Annotated[int, typer.Option()] = 0,
) -> None:
    """Evaluate LNet (MAE in m and camera units) or RNet (MAE in degrees, AUC at 1°, 5°, 10°)."""
    from curveguard.perception.evaluate import evaluate_dataset, run_sweep

    loaded = _load(_task(task), model)
    if sweep:
        from curveguard.sim.sweep import render_sweep

        kind = "lane" if task == "lnet" else "roll"
        frames, truth = render_sweep(kind)
        result, pred = run_sweep(loaded, kind, frames, truth)
        if plot is not None:
            from curveguard.report.plots import save_figure, sweep_figure

            scale = 1.0 if kind == "lane" else 180 / math.pi  # the plot in m, or degrees
            save_figure(sweep_figure(truth * scale, pred * scale, kind), plot)
    else:
        if data is None:
            raise InputError("give --data DIR (a learning dataset), or --sweep")
        result = evaluate_dataset(loaded, data, split=None if split == "all" else split, workers=workers)
    if as_json:
        print(
            json.dumps(
                {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in result.items()}
            )
        )
    else:
        _show(f"{task} evaluation", result)


def export_cmd(
    task: Annotated[str, typer.Argument(help=TASK_HELP)],
    out_path: Annotated[Path, typer.Option("--out", help="ONNX file to write.")],
    model: Annotated[Path | None, typer.Option(help="Checkpoint (default: the shipped model).")] = None,
) -> None:
    """Export LNet or RNet to ONNX (dynamic batch; input 'frames', normalised as the checkpoint says)."""
    from curveguard.perception.infer import export_onnx

    export_onnx(_load(_task(task), model), out_path)
    out.print(f"wrote {out_path}")


def from_rig_cmd(
    videos: Annotated[list[Path], typer.Argument(help="One video per camera, left to right.")],
    out_dir: Annotated[
        Path, typer.Option("--out", help="Dataset folder (images, manifest.parquet, sync.json).")
    ],
    offsets: Annotated[
        str | None,
        typer.Option(help="Camera offsets from the lane centre, m, comma-separated, left to right."),
    ] = None,
    spacing: Annotated[
        float | None, typer.Option(help="Or: the rig's camera spacing, m (centred on the lane).")
    ] = None,
    rate_hz: Annotated[float, typer.Option(help="Frames extracted per second.")] = 10.0,
    image_format: Annotated[str, typer.Option("--format", help="jpg or png.")] = "jpg",
    size: Annotated[str | None, typer.Option(help="Resize to WxH (default: keep).")] = None,
    sequence_s: Annotated[float, typer.Option(help="Sequence length, s (also split at gaps).")] = 60.0,
    split: Annotated[str, typer.Option(help="Shares of sequences in train,val,test.")] = "0.75,0.05,0.2",
    seed: Annotated[int, typer.Option(help="Seed of the split.")] = 0,
    gps: Annotated[Path | None, typer.Option(help="GPS track of the rig (for --min-speed).")] = None,
    gps_offset_s: Annotated[float, typer.Option(help="GPS time = camera 0's video time + this, s.")] = 0.0,
    min_speed: Annotated[float, typer.Option(help="With --gps: drop frames slower than this, m/s.")] = 0.0,
) -> None:
    """Synchronise a camera rig's videos, extract frames at common instants and write the manifest
    (resumable: run the same command again after an interruption)."""
    from curveguard.datasets.rig import RigOptions, write_rig_dataset
    from curveguard.errors import InputError

    if (offsets is None) == (spacing is None):
        raise InputError("give the cameras' positions as --offsets or as --spacing (one of the two)")
    try:
        if offsets is not None:
            offs = [float(v) for v in offsets.split(",")]
        else:
            offs = [round(float(spacing) * (k - (len(videos) - 1) / 2), 4) for k in range(len(videos))]  # type: ignore[arg-type]
        wh = tuple(int(v) for v in size.lower().split("x")) if size else None
    except ValueError:
        raise InputError("--offsets and --size must be numbers (e.g. -0.9,-0.6 / 640x360)") from None
    if wh is not None and len(wh) != 2:
        raise InputError(f"--size takes one WxH (e.g. 640x360), got {size!r}")
    shares = parse_shares(split)
    opts = RigOptions(
        rate_hz=rate_hz,
        sequence_s=sequence_s,
        split=shares,
        seed=seed,
        image_format=image_format,
        size=wh,
        min_speed_mps=min_speed,
    )
    summary = write_rig_dataset(videos, offs, out_dir, opts, gps=gps, gps_offset_s=gps_offset_s)
    sync = summary.sync
    for k, (o, c) in enumerate(zip(sync.offsets_s, sync.confidence, strict=True)):
        out.print(f"camera {k}: {videos[k].name}  offset {o:+.3f} s  confidence {c:.2f}")
    out.print(f"synchronised by {sync.method}; {summary.images} images in {summary.sequences} sequences")
    out.print(f"manifest: {out_dir / 'manifest.parquet'}")


def register(app: typer.Typer, panel: str) -> None:
    app.command("train", rich_help_panel=panel)(train_cmd)
    app.command("eval", rich_help_panel=panel)(eval_cmd)
    app.command("export", rich_help_panel=panel)(export_cmd)
    dataset_app.command("from-rig")(from_rig_cmd)
    app.add_typer(dataset_app, name="dataset", rich_help_panel=panel)
