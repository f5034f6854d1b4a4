"""``curveguard sim dataset | ride``: simulated learning datasets and rides with ground truth."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from curveguard.cli._common import out, parse_shares

sim_app = typer.Typer(
    help="Simulated world: 7-camera learning datasets and rides with ground truth.", no_args_is_help=True
)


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

    shares = parse_shares(split)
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
        split=shares,
        max_roll_rad=math.radians(max_roll_deg),
        image_format=image_format,
    )
    manifest = write_sim_dataset(out_dir, opts, seed=seed)
    out.print(f"{sequences * frames * cameras} images; manifest: {manifest}")


def ride_cmd(
    out_dir: Annotated[
        Path, typer.Option("--out", help="Ride folder to write (DESIGN §5, plus the ground truth).")
    ],
    seconds: Annotated[float, typer.Option(help="Length of the ride, s.")] = 120.0,
    seed: Annotated[int, typer.Option(help="Seed: the same seed gives the same ride.")] = 0,
    map_path: Annotated[Path | None, typer.Option("--map", help="Ride a random route of this map.")] = None,
    dem: Annotated[Path | None, typer.Option(help="DEM for the grades of a map route.")] = None,
    fps: Annotated[float, typer.Option(help="Video frame rate.")] = 30.0,
    width: Annotated[int, typer.Option(help="Video width, pixels.")] = 640,
    height: Annotated[int, typer.Option(help="Video height, pixels.")] = 360,
    gps_hz: Annotated[float, typer.Option(help="GPS fix rate, Hz.")] = 1.0,
    danger_share: Annotated[
        float, typer.Option(help="Share of speed-limiting curves approached too fast.")
    ] = 0.3,
    late_brake_share: Annotated[
        float,
        typer.Option(help="Share of the too-fast approaches braked late and hard (0: none)."),
    ] = 0.5,
    no_video: Annotated[
        bool, typer.Option("--no-video", help="No camera: GPS, imu.csv with a logger's roll_deg, truth.")
    ] = False,
    no_imu: Annotated[bool, typer.Option("--no-imu", help="Write no accelerometer (imu.csv).")] = False,
    map_jitter: Annotated[
        float, typer.Option("--map-jitter-m", help="Position noise of a procedural map's nodes, m (0 … 2).")
    ] = 0.25,
) -> None:
    """Simulate a ride: video.mp4, ride.gpx, imu.csv, ride.toml, map.osm (procedural road),
    truth.parquet and curves.parquet."""
    import dataclasses

    from curveguard.sim.imu import ImuOptions
    from curveguard.sim.ride import RideOptions, default_ride_camera, write_ride
    from curveguard.sim.rider import RiderStyle

    cam = dataclasses.replace(default_ride_camera(), width_px=width, height_px=height)
    opts = RideOptions(
        seconds=seconds,
        fps=fps,
        gps_rate_hz=gps_hz,
        camera=cam,
        rider=RiderStyle(danger_share=danger_share, late_brake_share=late_brake_share),
        video=not no_video,
        imu=None if no_imu else ImuOptions(),
        map_jitter_m=map_jitter,
    )
    summary = write_ride(out_dir, opts, seed, map_path=map_path, dem_path=dem)
    out.print(
        f"{summary.seconds:.0f} s on a {summary.source} road: {summary.frames} frames, "
        f"{summary.fixes} GPS fixes, {summary.curves} curves "
        f"({summary.dangerous} approached too fast); "
        f"folder: {out_dir}"
    )


def register(app: typer.Typer, panel: str) -> None:
    sim_app.command("dataset")(dataset_cmd)
    sim_app.command("ride")(ride_cmd)
    app.add_typer(sim_app, name="sim", rich_help_panel=panel)
