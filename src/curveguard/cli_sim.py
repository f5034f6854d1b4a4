"""``curveguard sim …``: simulated learning datasets and rides (thin: parse, call the library)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

sim_app = typer.Typer(
    help="Simulated world: 7-camera learning datasets and rides with ground truth.", no_args_is_help=True
)
out = Console()


@sim_app.command("dataset")
def dataset_cmd(
    out_dir: Annotated[Path, typer.Option("--out", help="Folder to write images and manifest.parquet into.")],
    sequences: Annotated[
        int, typer.Option(help="Number of sequences (each its own road, look and camera).")
    ] = 20,
    frames: Annotated[int, typer.Option(help="Frames per sequence, at --rate-hz.")] = 20,
    seed: Annotated[int, typer.Option(help="Seed: the same seed gives the same dataset.")] = 0,
    rate_hz: Annotated[float, typer.Option(help="Frame rate along a sequence, Hz.")] = 10.0,
    width: Annotated[int, typer.Option(help="Image width, pixels.")] = 320,
    height: Annotated[int, typer.Option(help="Image height, pixels.")] = 180,
    cameras: Annotated[int, typer.Option(help="Cameras on the rig, 0.3 m apart, centred on the lane.")] = 7,
    max_roll_deg: Annotated[
        float,
        typer.Option(help="0: upright rig (the paper's); above 0: frames rolled at random within ±this."),
    ] = 0.0,
    image_format: Annotated[str, typer.Option("--format", help="jpg or png.")] = "jpg",
    split: Annotated[str, typer.Option(help="Shares of sequences in train,val,test.")] = "0.75,0.05,0.2",
) -> None:
    """Render a learning dataset as the paper's camera rig records it (DESIGN §5 manifest)."""
    from curveguard.errors import InputError
    from curveguard.sim.dataset import DatasetOptions, write_sim_dataset

    try:
        shares = tuple(float(v) for v in split.split(","))
    except ValueError:
        raise InputError(f"--split must be three numbers like 0.75,0.05,0.2, got {split!r}") from None
    if len(shares) != 3:
        raise InputError(f"--split must be three numbers like 0.75,0.05,0.2, got {split!r}")
    if cameras < 1:
        raise InputError("--cameras must be at least 1")
    offsets = tuple(round(0.3 * (k - (cameras - 1) / 2), 3) for k in range(cameras))
    opts = DatasetOptions(
        sequences=sequences,
        frames_per_sequence=frames,
        rate_hz=rate_hz,
        width_px=width,
        height_px=height,
        offsets_m=offsets,
        split=(shares[0], shares[1], shares[2]),
        max_roll_rad=math.radians(max_roll_deg),
        image_format=image_format,
    )
    manifest = write_sim_dataset(out_dir, opts, seed=seed)
    out.print(f"{sequences * frames * cameras} images; manifest: {manifest}")
