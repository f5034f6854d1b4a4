"""``curveguard train|eval|export``: LNet and RNet on learning datasets (thin: parse, call the library)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from curveguard.errors import InputError

out = Console(markup=False)  # user paths may hold brackets
TASK_HELP = "lnet (lane offset) or rnet (roll)."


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
        result = run_sweep(loaded, kind, *render_sweep(kind), plot)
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


def analyze_cmd(
    ride_dir: Annotated[
        Path,
        typer.Argument(help="Ride folder: video, one GPS file (or a GoPro MP4), ride.toml, imu.csv if any."),
    ],
    map_path: Annotated[
        Path, typer.Option("--map", help="OSM file or GIS line layer with the ride's roads.")
    ],
    dem: Annotated[Path | None, typer.Option(help="DEM for the grades (any raster GDAL reads).")] = None,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Output folder (default: RIDE_DIR/analysis).")
    ] = None,
    horizon_m: Annotated[float, typer.Option(help="Planning look-ahead, m.")] = 300.0,
    plan_hz: Annotated[
        float,
        typer.Option(help="Plans per second (1 … 10); frames between plans keep the last plan's level."),
    ] = 5.0,
    no_overlay: Annotated[bool, typer.Option("--no-overlay", help="Skip overlay.mp4.")] = False,
    no_imu: Annotated[
        bool, typer.Option("--no-imu", help="Leave the ride's accelerometer (imu.csv) out: GPS alone.")
    ] = False,
    no_align: Annotated[
        bool,
        typer.Option(
            "--no-align",
            help="Where ride.toml and the container give no video–GPS offset, take the creation times' "
            "(or 0) instead of reading it from the camera's roll against the GPS track's lean.",
        ),
    ] = False,
    refractory_s: Annotated[
        float | None,
        typer.Option(help="Show a danger within this long of the last as caution (0: off; default 4)."),
    ] = None,
    act_within_s: Annotated[
        float | None,
        typer.Option(
            help="Show a plan's danger only once keeping the present acceleration would take a curve "
            "too fast within this many seconds (0: always; default 6)."
        ),
    ] = None,
    warning: Annotated[
        list[str] | None,
        typer.Option(
            "--warning",
            help="A warning setting KEY=VALUE (repeatable), over ride.toml's [warning]: danger_mps3, "
            "caution_mps3, brake_floor_mps2, act_within_s, confirm_s, clear_after_s, refractory_s, "
            "min_speed_kmh, limits=lane_left,lane_right,gg, … (DESIGN §5).",
        ),
    ] = None,
    strict: Annotated[
        bool,
        typer.Option(
            "--strict",
            help="Exit with an error (status 2, outputs kept) when most of the ride was not judged.",
        ),
    ] = False,
) -> None:
    """Analyse a recorded ride: timeline.parquet/.csv, warnings.csv, report.html, overlay.mp4."""
    from dataclasses import replace

    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
    from curveguard.pipeline.output import analysis_folder, write_outputs
    from curveguard.pipeline.stream import StreamOptions
    from curveguard.sources.ride import find_ride
    from curveguard.warning.rule import WarningConfig, overrides_from_text

    out_dir = out_dir or ride_dir / "analysis"
    if not 1.0 <= plan_hz <= 10.0:
        raise InputError(f"--plan-hz must lie in 1 … 10, not {plan_hz:g}")
    if act_within_s is not None and not act_within_s >= 0:
        raise InputError(f"--act-within-s must be >= 0 s (0: always), not {act_within_s:g}")
    if refractory_s is not None and not refractory_s >= 0:
        raise InputError(f"--refractory-s must be >= 0 s (0: off), not {refractory_s:g}")
    given = overrides_from_text(warning)
    for key, value in (("refractory_s", refractory_s), ("act_within_s", act_within_s)):
        if value is not None:
            given[key] = value
    WarningConfig.from_dict(given)  # bad settings fail here, before any work
    stream = replace(StreamOptions(), horizon_m=horizon_m, plan_period_s=1.0 / plan_hz)
    opts = AnalyzeOptions(stream=stream, use_imu=not no_imu, align_by_roll=not no_align, warning=given)
    with analysis_folder(out_dir, find_ride(ride_dir)) as folder:  # checked and locked before any work
        overlay = None if no_overlay else folder.stage("overlay.mp4")
        analysis = analyze_ride(ride_dir, map_path, dem, options=opts, overlay_path=overlay)
        write_outputs(analysis, folder)
        paths = folder.commit()
    say_coverage(analysis, paths, strict)


def say_coverage(analysis: Any, paths: dict[str, Path], strict: bool = False) -> None:
    """The terminal's summary of an analysis: warnings, the share of the ride judged, one line per
    problem; a ride mostly not judged is said on stderr (and is an error with ``strict``)."""
    from curveguard.errors import CoverageError

    cov = analysis.coverage
    danger = sum(1 for w in analysis.warnings if w["level"] == "danger")
    out.print(
        f"{len(analysis.results)} frames, {len(analysis.warnings)} warnings ({danger} danger); "
        f"{cov.line()}; report: {paths['report.html']}",
        soft_wrap=True,
    )
    for problem in cov.problems:
        out.print(f"  {problem}", soft_wrap=True)
    if cov.mostly_unknown:
        message = (
            f"{100 * cov.unknown_share:.0f} % of the ride could not be judged: its warnings do not "
            "say that the rest was safe"
        )
        if strict:
            raise CoverageError(f"{message} (--strict; outputs written to {paths['report.html'].parent})")
        Console(stderr=True, markup=False, highlight=False).print(
            f"curveguard: warning: {message}", style="bold red"
        )


def align_cmd(
    ride_dir: Annotated[Path, typer.Argument(help="Ride folder: video and one GPS file (DESIGN §5).")],
) -> None:
    """Read the video–GPS offset from the ride: the camera's roll (RNet) against the lean the GPS
    track asks for. Prints it beside what ride.toml, a GoPro container or the creation times say, and
    the line that puts it in ride.toml."""
    from curveguard.perception.infer import Perception
    from curveguard.pipeline.align import offset_from_roll
    from curveguard.sources.gps import clean, read_gps
    from curveguard.sources.ride import find_ride, time_offset_s
    from curveguard.sources.video import video_info

    ride = find_ride(ride_dir)
    info = video_info(ride.video)
    trace, _ = clean(read_gps(ride.gps))
    given, how = time_offset_s(ride, info.creation_utc, trace.utc0, info.start_s, trace.clock_s)
    around = given if how == "creation times" else None
    est = offset_from_roll(ride.video, Perception.from_files(), trace, around_s=around)
    out.print(f"the files: GPS time = video time {given:+.2f} s ({how})")
    out.print(
        f"the roll: GPS time = video time {est.offset_s:+.2f} s (correlation {est.correlation:.2f}, "
        f"next best {est.runner_up:.2f} more than 5 s away, over {est.overlap_s:.0f} s)"
    )
    if not est.trusted:
        out.print(f"not trusted: {est.why_not}")
        raise typer.Exit(1)
    out.print(f"to keep it, put in {ride.root / 'ride.toml'}:  [time]  offset_s = {est.offset_s:.2f}")


def register(app: typer.Typer) -> None:
    app.command("train")(train_cmd)
    app.command("eval")(eval_cmd)
    app.command("export")(export_cmd)
    app.command("analyze")(analyze_cmd)
    app.command("align")(align_cmd)
