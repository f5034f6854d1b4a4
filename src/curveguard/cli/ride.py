"""``curveguard analyze | align | demo``: a ride in, its warnings out (the product's main commands).
Heavy libraries (torch, PyAV, CasADi) are imported inside the commands, so that ``--help`` and
argument errors answer at once."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table
from rich.text import Text

from curveguard.cli._common import WARNING_HELP, err, out
from curveguard.errors import InputError, RideError
from curveguard.planning.backends import backend, names


def analyze_cmd(
    rides: Annotated[
        list[Path],
        typer.Argument(
            help="Ride folder (video and/or one GPS file or a GoPro MP4, ride.toml, imu.csv if any), a "
            "bare GPS file (GPX, FIT, NMEA, CSV: a ride without a camera), or several, or a folder of them."
        ),
    ],
    map_path: Annotated[
        Path, typer.Option("--map", help="OSM file or GIS line layer with the ride's roads.")
    ],
    dem: Annotated[Path | None, typer.Option(help="DEM for the grades (any raster GDAL reads).")] = None,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Output folder (default: RIDE_DIR/analysis).")
    ] = None,
    horizon_m: Annotated[float, typer.Option(help="Planning look-ahead, m.")] = 300.0,
    solver: Annotated[str, typer.Option(help=f"Planner: {' or '.join(names())}.")] = "ipopt",
    plan_hz: Annotated[
        float,
        typer.Option(help="Plans per second (1 … 10); frames between plans keep the last plan's level."),
    ] = 5.0,
    no_overlay: Annotated[bool, typer.Option("--no-overlay", help="Skip overlay.mp4.")] = False,
    no_imu: Annotated[
        bool, typer.Option("--no-imu", help="Leave the ride's accelerometer (imu.csv) out: GPS alone.")
    ] = False,
    no_camera: Annotated[
        bool,
        typer.Option(
            "--no-camera",
            help="Leave the video out: the ride from its GPS (a GoPro MP4's telemetry too) and IMU, "
            "at the lane centre.",
        ),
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
            help="Show a plan's danger only once the rider is this many seconds from his point of no "
            "return for braking at act_brake_mps2 (2 m/s²) (0: always; default 6)."
        ),
    ] = None,
    warning: Annotated[
        list[str] | None,
        typer.Option(
            "--warning",
            help="A warning setting KEY=VALUE (repeatable), over ride.toml's [warning]: danger_mps3, "
            "caution_mps3, brake_floor_mps2, act_within_s, act_brake_mps2, hold_brake_mps2, confirm_s, "
            "clear_after_s, refractory_s, min_speed_kmh, limits=lane_left,lane_right,gg, … (DESIGN §5).",
        ),
    ] = None,
    strict: Annotated[
        bool,
        typer.Option(
            "--strict",
            help="Exit with an error (status 2, outputs kept) when most of the ride was not judged.",
        ),
    ] = False,
    rider: Annotated[
        Path | None,
        typer.Option(
            help="rider.toml (curveguard rider-profile): the warning's brake floor from his comfortable "
            "braking (unless --warning sets brake_floor_mps2) and the planner's price on g-g usage from "
            "his comfortable lateral acceleration."
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            help="Many rides: a Dask scheduler's address (default: a LocalCluster on this machine)."
        ),
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Many rides: the LocalCluster's workers (default: one per core).")
    ] = None,
) -> None:
    """Analyse a recorded ride: timeline.parquet/.csv, warnings.csv, report.html, overlay.mp4.
    Several rides (or a folder of them): each analysed into OUT/<ride>/ as a task on Dask, then
    OUT/summary.csv (one row per ride) and OUT/season.html; a rerun analyses only what is missing."""
    from dataclasses import replace

    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
    from curveguard.pipeline.stream import StreamOptions
    from curveguard.report.outputs import analysis_folder, write_outputs
    from curveguard.report.overlay import overlay_to
    from curveguard.sources.ride import find_ride
    from curveguard.warning.rule import WarningConfig, overrides_from_text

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
    profile = None
    if rider is not None:  # read now; its comfort is checked against each ride's vehicle
        from curveguard.pipeline.rider_profile import RiderProfile

        profile = RiderProfile.read(rider)
    WarningConfig.from_dict(given)  # bad settings fail here, before any work
    stream = replace(StreamOptions(), horizon_m=horizon_m, plan_period_s=1.0 / plan_hz)
    opts = AnalyzeOptions(
        stream=stream,
        use_imu=not no_imu,
        align_by_roll=not no_align,
        use_video=not no_camera,
        warning=given,
        rider=profile,
        solver=backend(solver).name,
    )
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be at least 1, not {workers}")
    missing = [str(r) for r in rides if not r.exists()]
    if missing:
        raise RideError(f"ride not found: {', '.join(missing)}")
    single = len(rides) == 1 and (rides[0].is_file() or _is_ride_folder(rides[0]))
    if not single:
        if out_dir is None:
            raise InputError("several rides: give --out, the folder for their analyses")
        _analyze_many(rides, out_dir, map_path, dem, opts, not no_overlay, workers, scheduler)
        return
    ride_dir = rides[0]
    out_dir = out_dir or (
        ride_dir / "analysis" if ride_dir.is_dir() else ride_dir.with_name(f"{ride_dir.stem}-analysis")
    )
    with analysis_folder(out_dir, find_ride(ride_dir)) as folder:  # checked and locked before any work
        overlay = None if no_overlay else overlay_to(folder.stage("overlay.mp4"))
        analysis = analyze_ride(ride_dir, map_path, dem, options=opts, frame_sink=overlay)
        write_outputs(analysis, folder)
        paths = folder.commit()
    say_coverage(analysis, paths, strict)


def _is_ride_folder(path: Path) -> bool:
    from curveguard.sources.ride import is_ride_folder

    return path.is_dir() and is_ride_folder(path)


def _analyze_many(
    rides: list[Path], out_dir: Path, map_path: Path, dem: Path | None, opts: Any, overlay: bool,
    workers: int | None, scheduler: str | None,
) -> None:  # fmt: skip
    from rich.progress import Progress, TaskID

    from curveguard.report.batch import analyze_season

    with Progress(console=err, transient=True) as bar:
        job: list[TaskID] = []

        def said(o: Any) -> None:
            line = f"{o.name}: {o.status}" + (f": {o.error}" if o.error else f" → {o.out_dir}")
            (err if o.status == "failed" else out).print(line, soft_wrap=True, markup=False)
            bar.advance(job[0])

        outcomes, paths = analyze_season(
            rides, out_dir, map_path, dem, options=opts, overlay=overlay, workers=workers,
            scheduler=scheduler, on_start=lambda n: job.append(bar.add_task(f"{n} rides", total=n)),
            on_done=said,
        )  # fmt: skip
    failed = [o for o in outcomes if o.status == "failed"]
    out.print(
        f"{len(outcomes) - len(failed)} of {len(outcomes)} rides analysed; table: {paths['summary.csv']}; "
        f"season: {paths['season.html']}",
        soft_wrap=True, markup=False,
    )  # fmt: skip
    if failed:
        raise RideError(f"{len(failed)} of {len(outcomes)} rides failed: {', '.join(o.name for o in failed)}")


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
        err.print(f"curveguard: warning: {message}", style="bold red")


def align_cmd(
    ride_dir: Annotated[Path, typer.Argument(help="Ride folder: video and one GPS file (DESIGN §5).")],
) -> None:
    """Read the video–GPS offset from the ride's camera roll against its GPS track's lean.

    The camera's roll (RNet) is correlated with the lean the GPS track asks for; the offset is printed
    beside what ride.toml, a GoPro container or the creation times say, with the line that puts it in
    ride.toml."""
    from curveguard.perception.infer import Perception
    from curveguard.pipeline.align import offset_from_roll
    from curveguard.sources.gps import clean, read_gps
    from curveguard.sources.ride import find_ride, time_offset_s
    from curveguard.sources.video import video_info

    ride = find_ride(ride_dir)
    if ride.video is None:
        raise RideError(f"{ride.root}: no video, so nothing to align with the GPS")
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


def demo_cmd(
    out_dir: Annotated[Path, typer.Option("--out", help="Folder for the ride and its analysis.")] = Path(
        "out/demo"
    ),
    seconds: Annotated[float, typer.Option(help="Length of the simulated ride, s.")] = 60.0,
    warning: Annotated[list[str] | None, typer.Option("--warning", help=WARNING_HELP)] = None,
) -> None:
    """The main job on the embedded default: a simulated ride on the bundled Écrins road, analysed.

    The ride is analysed end to end (video, LNet/RNet, map matching, road profile, planning,
    warnings) and scored against the simulation's truth."""
    from curveguard.pipeline.demo import run_demo
    from curveguard.warning.rule import WarningConfig, overrides_from_text

    given = overrides_from_text(warning)
    WarningConfig.from_dict(given)  # bad settings fail here, before any work
    result = run_demo(out_dir, seconds=seconds, warning=given)
    q, m = result["quality"], result["measure"]
    analysis = result["analysis"]
    table = Table(
        title="curveguard demo: a simulated ride on the Écrins mountain road (IGN)", show_header=False
    )
    table.add_row(
        "ride",
        f"{analysis.results[-1].time_s:.0f} s, {analysis.route.profile.length_m / 1000:.2f} km, "
        f"seed {result['seed']}",
    )
    table.add_row(
        "warnings shown",
        f"{len(analysis.warnings)} ({sum(w['level'] == 'danger' for w in analysis.warnings)} danger)",
    )
    table.add_row(
        "dangerous approaches (truth)",
        f"{m['warnable_dangerous']} warnable ({m['unwarnable_dangerous']} too early to warn); "
        f"danger in time, while braking at 2 m/s² after 1.5 s still mends them: {m['in_time']}; "
        f"late: {m['late']}; missed: {m['missed']}",
    )
    lead = m["lead_s_p5_median_p95"]
    table.add_row("median lead before the point of no return", f"{lead[1]:.1f} s" if lead else "–")
    table.add_row(
        "nuisance dangers",
        f"{m['nuisance']} over {m['clear_km']:.2f} km away from every dangerous or grey approach; "
        f"clearly safe approaches warned: {m['safe_warned']} of {m['clearly_safe_approaches']}",
    )
    table.add_row("judged", analysis.coverage.line())
    table.add_row("earlier measure", f"warned ≥ 3 s before entry: {q.warned} of {q.dangerous}")
    table.add_row("time per stage", ", ".join(f"{k} {v:.1f} s" for k, v in analysis.timings_s.items()))
    out.print(table)
    report, ride = str(result["paths"]["report.html"]), str(result["ride"])
    out.print(Text.assemble("report: ", (report, "bold"), f"  (ride folder: {ride})"))


def rider_profile_cmd(
    analyses: Annotated[
        list[Path],
        typer.Argument(
            help="Analysis folders (each with timeline.parquet, from analyze), or folders of them "
            "(analyze's --out of many rides)."
        ),
    ],
    out_path: Annotated[Path, typer.Option("--out", help="rider.toml to write.")] = Path("rider.toml"),
) -> None:
    """Estimate how the rider rides from his analysed rides: comfortable lateral acceleration,
    braking and acceleration (the mode of each as ridden; pipeline/rider_profile.py), into
    rider.toml for analyze --rider."""
    import numpy as np
    import pyarrow.parquet as pq

    from curveguard.params import Vehicle
    from curveguard.pipeline.rider_profile import TIMELINE_COLUMNS, profile_from_timelines

    files: list[Path] = []
    for path in analyses:
        if (path / "timeline.parquet").is_file():
            files.append(path / "timeline.parquet")
        elif path.is_dir():
            files += sorted(path.glob("*/timeline.parquet"))
        else:
            raise InputError(f"not an analysis folder: {path}")
    if not files:
        raise InputError(f"no timeline.parquet in {', '.join(map(str, analyses))}: analyse the rides first")
    timelines = []
    for f in files:
        try:
            table = pq.read_table(f, columns=list(TIMELINE_COLUMNS)).to_pydict()
        except Exception as exc:  # pyarrow's errors name the file and the column
            raise InputError(f"{f}: not an analysis timeline ({str(exc).splitlines()[0]})") from None
        timelines.append({k: np.asarray(v, float) for k, v in table.items()})
    profile = profile_from_timelines(timelines, Vehicle())
    path = profile.write(out_path)
    out.print(
        f"{len(files)} rides, {profile.minutes:.0f} min: lateral {profile.lateral_mps2:.2f} m/s² "
        f"({profile.curves} curves), braking {profile.brake_mps2:.2f} m/s² ({profile.braking_runs} runs), "
        f"acceleration {profile.accel_mps2:.2f} m/s² ({profile.accel_runs} runs) → {path}",
        soft_wrap=True, markup=False,
    )  # fmt: skip


def register(app: typer.Typer, panel: str) -> None:
    app.command("analyze", rich_help_panel=panel)(analyze_cmd)
    app.command("rider-profile", rich_help_panel=panel)(rider_profile_cmd)
    app.command("align", rich_help_panel=panel)(align_cmd)
    app.command("demo", rich_help_panel=panel)(demo_cmd)
