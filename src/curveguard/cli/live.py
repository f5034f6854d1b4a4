"""``curveguard live``: the warning while riding, from real sensor streams (or a replayed ride)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from curveguard.cli._common import WARNING_HELP, err, finite, out
from curveguard.errors import InputError
from curveguard.planning.backends import backend, names

SOURCE_HELP = (
    "tcp://HOST:PORT (NMEA over TCP), udp://HOST:PORT (listen), gpsd://HOST[:PORT], "
    "serial:///dev/ttyUSB0?baud=9600 or /dev/ttyACM0"
)


def live_cmd(
    map_path: Annotated[Path, typer.Option("--map", help="OSM file or GIS line layer of the roads ridden.")],
    dem: Annotated[Path | None, typer.Option(help="DEM for the grades (any raster GDAL reads).")] = None,
    gps: Annotated[str | None, typer.Option(help=f"The GPS receiver: {SOURCE_HELP}.")] = None,
    imu: Annotated[
        str | None,
        typer.Option(help="An IMU sending imu.csv lines (time in ISO 8601 UTC): udp://HOST:PORT or serial."),
    ] = None,
    camera: Annotated[
        str | None,
        typer.Option(
            help="The forward camera: a V4L2 device (/dev/video0), an RTSP/HTTP stream or a video file."
        ),
    ] = None,
    no_camera: Annotated[
        bool, typer.Option("--no-camera", help="--replay: leave the ride's video out (GPS and IMU only).")
    ] = False,
    torch_perception: Annotated[
        bool, typer.Option("--torch", help="Run LNet and RNet in PyTorch instead of ONNX Runtime.")
    ] = False,
    route: Annotated[
        Path | None,
        typer.Option(help="A planned route (a GPS file) to plan along; default: the most probable path."),
    ] = None,
    rider: Annotated[
        Path | None,
        typer.Option(
            help="rider.toml (curveguard rider-profile): the warning's brake floor and the planner's price "
            "on g-g usage, his own."
        ),
    ] = None,
    warning: Annotated[list[str] | None, typer.Option("--warning", help=WARNING_HELP)] = None,
    dashboard: Annotated[
        int | None, typer.Option(help="Serve the dashboard on this port (0: any free port).")
    ] = None,
    host: Annotated[
        str, typer.Option(help="The dashboard's address (0.0.0.0: the whole network).")
    ] = "127.0.0.1",
    sound: Annotated[str, typer.Option(help="auto (a system player, else the bell), bell or off.")] = "auto",
    record: Annotated[
        Path | None, typer.Option(help="Record the streams and levels here (a ride folder analyze reads).")
    ] = None,
    replay: Annotated[
        Path | None,
        typer.Option(help="Serve a recorded ride through the same sockets and parsers, at its own pace."),
    ] = None,
    speed: Annotated[float, typer.Option(help="--replay: how many times its own pace.")] = 1.0,
    protocol: Annotated[str, typer.Option(help="--replay: serve the GPS as nmea or gpsd.")] = "nmea",
    seconds: Annotated[
        float | None, typer.Option(help="Stop after this much of the ride, s (default: until Ctrl-C).")
    ] = None,
    deadline_ms: Annotated[
        float, typer.Option(help="Wall-clock bound of each plan, ms; a plan past it is not judged.")
    ] = 300.0,
    horizon_m: Annotated[float, typer.Option(help="Planning look-ahead, m.")] = 300.0,
    plan_hz: Annotated[float, typer.Option(help="Plans per second (1 … 10).")] = 5.0,
    solver: Annotated[str, typer.Option(help=f"Planner: {' or '.join(names())}.")] = "rti",
    no_status: Annotated[bool, typer.Option("--no-status", help="No status line on the terminal.")] = False,
    summary_json: Annotated[
        Path | None, typer.Option("--summary-json", help="Write the run's summary (levels, latency) as JSON.")
    ] = None,
) -> None:
    """Warn while riding: GPS (and an IMU) in, the level out by sound, a status line and a local
    dashboard. --replay RIDE serves a recorded ride through the same sockets, to try it all
    without a bike."""
    from curveguard.live.replay import ReplayServer
    from curveguard.live.run import LiveConfig, run_live
    from curveguard.warning.rule import WarningConfig, overrides_from_text

    if (gps is None) == (replay is None):
        raise InputError("give the GPS source (--gps) or a ride to replay (--replay), one of them")
    if replay is not None and imu is not None:
        raise InputError("--replay serves the ride's own IMU; leave --imu out")
    if not 1.0 <= plan_hz <= 10.0:
        raise InputError(f"--plan-hz must lie in 1 … 10, not {plan_hz:g}")
    if not (math.isfinite(deadline_ms) and deadline_ms > 0):
        raise InputError(f"--deadline-ms must be positive, not {deadline_ms:g}")
    for path, what in ((map_path, "map"), (dem, "DEM"), (route, "route"), (rider, "rider.toml")):
        if path is not None and not path.exists():
            raise InputError(f"{what} not found: {path}")
    given = overrides_from_text(warning)
    profile = None
    if rider is not None:
        from curveguard.params import CostWeights, Vehicle
        from curveguard.pipeline.rider_profile import RiderProfile, rider_settings

        profile = RiderProfile.read(rider)
        try:  # a comfort beyond the vehicle's grip fails here, before any source is opened
            rider_settings(profile, given, Vehicle(), CostWeights())
        except InputError as exc:
            raise InputError(f"{rider}: {exc}") from None
    WarningConfig.from_dict(given)  # bad settings fail here, before any source is opened
    server = None
    if replay is not None:
        server = ReplayServer(replay, speed=speed, protocol=protocol)
        gps = server.gps_url
        has_imu = any(e.kind == "imu" for e in server.events)
        imu = "udp://127.0.0.1:0" if has_imu else None
        if server.video is not None and not no_camera:
            if camera is not None:
                raise InputError("--replay serves the ride's own video as the camera; leave --camera out")
            camera = str(server.video)
    assert gps is not None
    config = LiveConfig(
        map_path, gps, dem_path=dem, imu=imu, route=route, warning=given, rider=profile,
        deadline_s=deadline_ms / 1000.0,
        horizon_m=horizon_m, plan_hz=plan_hz, dashboard_port=dashboard, host=host, sound=sound,
        record=record, seconds=seconds,
        clock_rate=speed if server is not None else 1.0, status_line=not no_status, camera=camera,
        onnx=not torch_perception, solver=backend(solver).name,
    )  # fmt: skip
    board = None
    if dashboard is not None:
        from curveguard.live.dashboard import Dashboard

        board = Dashboard(dashboard, host).start()  # bound before the sources open: a port in use fails first
        err.print(f"dashboard: {board.url}")
    try:
        summary = run_live(config, replay=server, dashboard=board)
    finally:
        if board is not None:
            board.stop()
    levels = ", ".join(f"{n} {k}" for k, n in sorted(summary.levels.items()))
    out.print(
        f"{summary.frames} frames ({levels}); latency p50 {summary.latency_p50_ms:.0f} ms, "
        f"p99 {summary.latency_p99_ms:.0f} ms; {summary.deadline_missed} plans missed their deadline; "
        f"{len(summary.tones)} warnings said; {summary.counts['malformed_gps_lines']} malformed GPS lines"
    )
    for path in summary.record:
        out.print(f"recorded: {path}")
    if summary_json is not None:
        from curveguard._io import atomic_open

        data = {
            "frames": summary.frames, "levels": summary.levels, "latency_p50_ms": summary.latency_p50_ms,
            "latency_p99_ms": summary.latency_p99_ms, "deadline_missed": summary.deadline_missed,
            "tones": summary.tones, "counts": summary.counts, "record": [str(p) for p in summary.record],
        }  # fmt: skip
        with atomic_open(summary_json) as fh:
            fh.write(json.dumps(finite(data), indent=2) + "\n")


def register(app: typer.Typer, panel: str) -> None:
    app.command("live", rich_help_panel=panel)(live_cmd)
