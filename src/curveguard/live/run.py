"""``curveguard live``: the sources, the engine and what the rider gets, wired together.

Each source is a :class:`~curveguard.live.transport.LineSource` on its own thread; their lines meet
in one queue, tagged, in arrival order. The loop decodes them (:mod:`curveguard.live.nmea`,
:mod:`curveguard.live.imu`), hands them to the :class:`~curveguard.live.engine.LiveEngine`, and
gives each frame it computes to the sound (once per onset), the status line, the dashboard and
the record. It sleeps only until the next line or the next frame's deadline.
"""

from __future__ import annotations

import contextlib
import math
import queue
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from curveguard.live.engine import GPS_LOST, LiveEngine, LiveFrame, LiveOptions, warm_up
from curveguard.live.sound import Sound, onset
from curveguard.params import CostWeights, Vehicle
from curveguard.pipeline.rider_profile import RiderProfile, rider_settings
from curveguard.warning import UNKNOWN

if TYPE_CHECKING:
    from curveguard.live.camera import CameraSource
    from curveguard.live.dashboard import Dashboard
    from curveguard.live.record import Recorder
    from curveguard.live.replay import ReplayServer


@dataclass(frozen=True)
class LiveConfig:
    """A live run, as the command line gives it."""

    map_path: Path
    gps: str
    """The GPS source (:func:`curveguard.live.transport.parse_source`)."""
    dem_path: Path | None = None
    imu: str | None = None
    """The IMU source, or None."""
    camera: str | None = None
    """The forward camera (:class:`~curveguard.live.camera.CameraSource`), or None."""
    onnx: bool = True
    """Run LNet and RNet through ONNX Runtime (else PyTorch)."""
    route: Path | None = None
    """A planned route (any GPS file); None: the most probable path."""
    warning: dict[str, Any] = field(default_factory=dict)
    """Warning settings (:meth:`~curveguard.warning.WarningConfig.from_dict` fields)."""
    rider: RiderProfile | None = None
    """The rider's profile (``--rider``): his brake floor where ``warning`` gives none and his price
    on g-g usage (:func:`~curveguard.pipeline.rider_profile.rider_settings`)."""
    deadline_s: float = 0.3
    """Wall-clock bound of each plan, s: a plan that misses it is not judged (never safe)."""
    solver: str = "rti"
    """The planner's solver, by name (:func:`curveguard.planning.backends.names`): real-time
    iterations by default, the fastest that agrees with the converged plans (BENCHMARKS.md)."""
    horizon_m: float = 300.0
    plan_hz: float = 5.0
    rate_hz: float = 10.0
    dashboard_port: int | None = None
    host: str = "127.0.0.1"
    sound: str = "auto"
    record: Path | None = None
    seconds: float | None = None
    """Stop after this much of the ride (GPS clock), s; None: until stopped or the replay ends."""
    clock_rate: float = 1.0
    """How fast the sources' clock runs against the host's (a replay served faster)."""
    status_line: bool = True
    wait_s: float = 0.3
    """The longest a frame waits for its sources past its time, s (:class:`LiveOptions`)."""
    catch_up: bool = True
    """Behind its frames, plan only the newest (:class:`LiveOptions`)."""
    keep_frames: bool = False
    """Keep every frame for :attr:`LiveSummary.results` (tests, benchmarks); off, a long ride keeps
    only its counts and latencies."""


@dataclass(frozen=True)
class LiveSummary:
    frames: int
    levels: dict[str, int]
    latency_p50_ms: float
    latency_p99_ms: float
    deadline_missed: int
    tones: list[tuple[float, str]]
    """(GPS-clock time s, tone) of each onset said."""
    counts: dict[str, int]
    record: list[Path]
    results: list[LiveFrame] = field(repr=False)
    """Every frame, where ``LiveConfig.keep_frames`` (else empty)."""


class _Tagged:
    """A queue's ``put_nowait`` that tags each item with its source."""

    def __init__(self, out: queue.Queue[tuple[str, float, str]], tag: str) -> None:
        self.out, self.tag = out, tag

    def put_nowait(self, item: tuple[float, str]) -> None:
        self.out.put_nowait((self.tag, *item))

    def put(self, item: tuple[float, str], block: bool = True, timeout: float | None = None) -> None:
        self.out.put((self.tag, *item), block, timeout)


def dashboard_state(frame: LiveFrame | None, engine: LiveEngine) -> dict[str, Any]:
    """What the dashboard shows of a frame (its page reads these keys); None: nothing yet."""
    if frame is None:
        camera = "none" if engine.vision is None else "lost"
        return {"level": UNKNOWN, "status": "waiting for GPS", "gps": "lost", "camera": camera, "frames": 0}
    state: dict[str, Any] = {
        "level": frame.level, "time_utc": frame.utc.isoformat(timespec="milliseconds"),
        "speed_kmh": 3.6 * frame.speed_mps, "lean_deg": math.degrees(frame.roll_rad),
        "target_speed_kmh": 3.6 * frame.target_speed_mps, "status": frame.status,
        "gps": "lost" if frame.status == GPS_LOST else "ok", "camera": frame.camera,
        "deadline_missed": engine.counts.deadline_missed, "frames": engine.counts.frames,
        "curves": [
            {"start_m": a, "end_m": b, "radius_m": r, "direction": d} for a, b, r, d in frame.curves_ahead
        ],
        "plan": {"s_m": list(frame.plan_speed[0]), "speed_kmh": [3.6 * u for u in frame.plan_speed[1]]},
    }  # fmt: skip
    if frame.next_curve is not None:
        d, r, side = frame.next_curve
        state.update(next_curve_m=d, next_curve_radius_m=r, next_curve_direction=side)
    return state


def status_text(frame: LiveFrame | None) -> str:
    """The terminal's status line for a frame."""
    if frame is None:
        return "UNKNOWN  waiting for GPS"
    parts = [f"{frame.level.upper():8}", f"{3.6 * frame.speed_mps:4.0f} km/h"]
    if math.isfinite(frame.roll_rad):
        lean = math.degrees(frame.roll_rad)
        parts.append(f"lean {abs(lean):2.0f}°{'R' if lean > 0 else 'L'}")
    if frame.next_curve is not None:
        d, r, side = frame.next_curve
        parts.append(f"next curve {d:4.0f} m, radius {r:3.0f} m {side}")
    if math.isfinite(frame.target_speed_mps):
        parts.append(f"target {3.6 * frame.target_speed_mps:3.0f} km/h")
    parts.append(frame.status)
    if frame.camera == "lost":
        parts.append("camera lost: lane centre, lean from the IMU or the track")
    return "  ".join(parts)


def run_live(
    config: LiveConfig,
    *,
    replay: ReplayServer | None = None,
    stop: threading.Event | None = None,
    on_frame: Callable[[LiveFrame], None] | None = None,
    dashboard: Dashboard | None = None,
) -> LiveSummary:
    """Run until ``stop`` is set, ``config.seconds`` of the ride have passed, or ``replay`` has
    served the whole ride; returns what happened. ``dashboard``: one made (not started) by the
    caller, in place of ``config.dashboard_port``'s."""
    from curveguard.live.dashboard import Dashboard
    from curveguard.live.imu import ImuDecoder
    from curveguard.live.nmea import make_decoder
    from curveguard.live.record import Recorder
    from curveguard.live.road import planned_road
    from curveguard.live.transport import LineSource, parse_source
    from curveguard.pipeline.stream import StreamOptions, live_planner
    from curveguard.road.elevation import Dem
    from curveguard.road.maps import load_map
    from curveguard.sources.gps import clean, read_gps
    from curveguard.warning import WarningConfig

    gps_spec = parse_source(config.gps)
    imu_spec = parse_source(config.imu) if config.imu else None
    given, weights = rider_settings(config.rider, config.warning, Vehicle(), CostWeights())
    warning = WarningConfig.from_dict(given)
    net = load_map(config.map_path)
    dem = Dem.read(config.dem_path) if config.dem_path is not None else None
    planned = planned_road(net, clean(read_gps(config.route))[0], dem) if config.route else None
    # no screen on the bike (StreamOptions' default): a plan after frames called clear without one
    # would start cold, and a cold solve is what misses a live deadline
    stream = StreamOptions(horizon_m=config.horizon_m, plan_period_s=1.0 / config.plan_hz, warning=warning)
    planner = live_planner(config.deadline_s, solver=config.solver)
    warm_up(planner, stream)
    options = LiveOptions(rate_hz=config.rate_hz, wait_s=config.wait_s, catch_up=config.catch_up)
    camera = _camera(config, replay)
    engine = LiveEngine(
        net, planner, dem=dem, weights=weights, stream=stream, planned=planned, options=options,
        imu=imu_spec is not None, clock_rate=config.clock_rate,
        vision=_vision(camera, config.onnx) if camera is not None else None,
    )  # fmt: skip
    stop = stop or threading.Event()
    lines: queue.Queue[tuple[str, float, str]] = queue.Queue(maxsize=100_000)
    sources = [LineSource(gps_spec, _Tagged(lines, "gps"), name="gps")]  # type: ignore[arg-type]
    if imu_spec is not None:
        sources.append(LineSource(imu_spec, _Tagged(lines, "imu"), name="imu"))  # type: ignore[arg-type]
    sound = Sound(config.sound)
    if dashboard is None and config.dashboard_port is not None:
        dashboard = Dashboard(config.dashboard_port, config.host)
    recorder = Recorder(config.record) if config.record is not None else None
    gps_decoder, imu_decoder = make_decoder(gps_spec.protocol), ImuDecoder()
    frames: list[LiveFrame] = []
    latencies: list[float] = []
    levels: Counter[str] = Counter()
    tones: list[tuple[float, str]] = []
    last: LiveFrame | None = None
    paths: list[Path] = []
    try:
        for src in sources:
            src.start()
        if camera is not None:
            camera.start()
        if dashboard is not None:
            dashboard.start()
            dashboard.publish(dashboard_state(None, engine))
        if replay is not None:
            address = sources[1].address if imu_spec is not None else None
            if address is not None:
                replay.send_imu_to(("127.0.0.1", int(address[1])))
            replay.start()
        with _StatusLine(config.status_line) as show, contextlib.suppress(KeyboardInterrupt):
            # Ctrl-C is how a ride ends: the summary follows, the record is finished
            published = flushed = time.monotonic()
            while not stop.is_set():
                now = time.monotonic()
                wait = min(max(engine.next_due(now) - now, 0.0), 0.05)
                items: list[tuple[str, float, str]] = []
                try:
                    items.append(lines.get(timeout=wait))
                    while True:
                        items.append(lines.get_nowait())
                except queue.Empty:
                    pass
                for tag, arrival, line in items:
                    _take(tag, arrival, line, engine, gps_decoder, imu_decoder, recorder, gps_spec.protocol)
                new = engine.poll()
                for frame in new:
                    tone = onset(
                        last.level if last else UNKNOWN, frame.level, last.status if last else "",
                        frame.status, GPS_LOST,
                    )  # fmt: skip
                    if tone is not None:
                        sound.say(tone)
                        tones.append((frame.time_s, tone))
                    last = frame
                    latencies.append(frame.latency_ms)
                    levels[frame.level] += 1
                    if config.keep_frames:
                        frames.append(frame)
                    if recorder is not None:
                        recorder.frame(frame)
                    if on_frame is not None:
                        on_frame(frame)
                    if dashboard is not None:  # every frame: the page coalesces what it cannot show
                        dashboard.publish(dashboard_state(frame, engine))
                        published = now
                if dashboard is not None and now - published > 0.5:  # at least twice a second
                    dashboard.publish(dashboard_state(last, engine))
                    published = now
                show(status_text(last))
                if recorder is not None and now - flushed > 1.0:
                    recorder.flush()
                    flushed = now
                if config.seconds is not None and last is not None and last.time_s >= config.seconds:
                    break
                if replay is not None and _replay_done(replay, engine, lines):
                    break
        if recorder is not None:
            paths = recorder.close()
    finally:
        for src in sources:
            src.stop()
        if camera is not None:
            camera.stop()
        if replay is not None:
            replay.stop()
        if dashboard is not None:
            dashboard.stop()
        sound.close()
        if recorder is not None and not recorder.closed:
            paths = recorder.close()  # interrupted: what was recorded up to here is whole lines
    lat = np.asarray(latencies)
    p50, p99 = (float(np.percentile(lat, q)) for q in (50, 99)) if lat.size else (math.nan, math.nan)
    counts = {k: int(v) for k, v in vars(engine.counts).items()}
    counts.update(malformed_gps_lines=gps_decoder.counts.malformed, malformed_imu_lines=imu_decoder.malformed)
    return LiveSummary(
        engine.counts.frames,
        dict(levels),
        p50,
        p99,
        engine.counts.deadline_missed,
        tones,
        counts,
        paths,
        frames,
    )


def _take(
    tag: str, arrival: float, line: str, engine: LiveEngine, gps: Any, imu: Any, recorder: Recorder | None,
    protocol: str,
) -> None:  # fmt: skip
    """One line from a source: decoded, handed to the engine, recorded."""
    if tag == "gps":
        fix = gps.feed(line)
        if recorder is not None and protocol == "nmea":
            recorder.nmea(line)
        if fix is not None:
            engine.add_fix(fix, arrival)
            if recorder is not None and protocol != "nmea":
                recorder.fix(fix)
        return
    sample = imu.feed(line)
    if sample is not None:
        engine.add_imu(sample, arrival)
        if recorder is not None:
            recorder.imu(sample)


def _camera(config: LiveConfig, replay: ReplayServer | None) -> CameraSource | None:
    """The camera source: ``config.camera``, a replayed ride's video delivered in step with its GPS."""
    from curveguard.live.camera import CameraSource

    if config.camera is None:
        return None
    if replay is not None and replay.video is not None and Path(config.camera) == replay.video:
        return CameraSource(config.camera, speed=replay.speed, begin=replay.video_begin)
    return CameraSource(config.camera)


def _vision(camera: CameraSource, onnx: bool) -> Callable[[], tuple[float, float, float] | None]:
    """The camera's newest frame through LNet and RNet, each frame read once (the networks exported
    to ONNX and run by ONNX Runtime where ``onnx``)."""
    from curveguard.perception.infer import Perception

    perception = Perception.from_files(backend="onnx" if onnx else "torch")
    seen: dict[str, Any] = {"index": -1, "value": None}

    def newest() -> tuple[float, float, float] | None:
        frame = camera.latest()
        if frame is None:
            return None
        if frame.index != seen["index"]:
            offsets, rolls = perception.predict([frame.rgb])
            seen.update(index=frame.index, value=(frame.arrival_s, float(offsets[0]), float(rolls[0])))
        value: tuple[float, float, float] = seen["value"]
        return value

    return newest


def _replay_done(replay: ReplayServer, engine: LiveEngine, lines: queue.Queue[Any]) -> bool:
    """The replay has served its ride, every line is in, and its last frame is past."""
    if not (replay.finished.is_set() and lines.empty()):
        return False
    return engine.clock(time.monotonic()) > replay.duration_s + 2 * engine.options.wait_s


class _StatusLine:
    """The terminal's one status line (rich), or nothing."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self._live: Any = None

    def __enter__(self) -> Callable[[str], None]:
        if not self.enabled:
            return lambda _text: None
        from rich.console import Console
        from rich.live import Live
        from rich.text import Text

        self._live = Live(Text(""), console=Console(stderr=True), refresh_per_second=4, transient=False)
        self._live.__enter__()
        return lambda text: self._live.update(Text(text))

    def __exit__(self, *exc: object) -> None:
        if self._live is not None:
            self._live.__exit__(None, None, None)
