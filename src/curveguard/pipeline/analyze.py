"""A recorded ride in, a timeline out: the whole chain of DESIGN §1 over a ride folder.

GPS → clean → HMM map matching → the matched route's road profile (with the DEM where given) →
frames at 10 Hz → LNet/RNet (batched) → :class:`~curveguard.pipeline.stream.RideStream`, fed fix by
fix, accelerometer window by window (where the ride has ``imu.csv``: means over each frame period,
at the window's end) and frame by frame in time order (the live path) → timeline, warnings, report
and overlay. A ride without a camera goes the same way with LNet/RNet replaced by the lane centre
and the lean of :mod:`curveguard.pipeline.lean`, its frames on the GPS clock.
"""

from __future__ import annotations

import datetime as dt
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import InputError, VideoError
from curveguard.params import GRAVITY_MPS2, CostWeights
from curveguard.perception.protocol import FramePerception
from curveguard.pipeline.coverage import Coverage, ride_coverage
from curveguard.pipeline.events import warning_events
from curveguard.pipeline.lean import LANE_CENTRE
from curveguard.pipeline.rider_profile import RiderProfile, rider_settings
from curveguard.pipeline.sensors import ImuMeans, imu_feed, track_lean
from curveguard.pipeline.stream import (
    TOO_SLOW,
    FrameResult,
    RideStream,
    SensorFeed,
    StreamOptions,
    offline_planner,
)
from curveguard.planning import Planner
from curveguard.road.route import RouteProfile
from curveguard.warning import UNKNOWN, Screen, WarningConfig

if TYPE_CHECKING:
    from curveguard.sources.gps import GpsTrace
    from curveguard.sources.ride import RideFolder
    from curveguard.sources.video import VideoInfo

TIMELINE_COLUMNS = (
    "time", "lat", "lon", "s", "way_id", "curvature", "grade", "lane_width", "speed_limit", "speed",
    "accel", "lane_offset", "roll", "n", "level", "raw_level", "jerk_now", "status", "solve_ms",
    "gps_valid", "vision_valid",
)  # fmt: skip


class FrameSink(Protocol):
    """Takes each analysed frame with its result (an overlay video, a live view)."""

    def write(self, frame: NDArray[np.uint8], result: FrameResult) -> None: ...

    def close(self) -> None:
        """The ride is done: finish the output."""
        ...

    def abort(self) -> None:
        """The analysis failed or was interrupted: leave nothing behind."""
        ...


FrameSinkFactory = Callable[["VideoInfo", "RideFolder", float], FrameSink]
"""Makes a :class:`FrameSink` for a ride from its video's info, its folder and the analysed frame
rate, Hz."""


@dataclass(frozen=True)
class AnalyzeOptions:
    rate_hz: float = 10.0
    """Frames analysed per second of video."""
    stream: StreamOptions = field(default_factory=StreamOptions)
    batch: int = 16
    """Frames per perception batch."""
    overlay: bool = True
    keep_plans_every_s: float = 1.0
    """Plans kept for the report: at every level change and at least this often, s."""
    use_imu: bool = True
    """Fuse the ride's accelerometer (``imu.csv``) where it has one."""
    align_by_roll: bool = True
    """Where neither ``ride.toml`` nor a GoPro container gives the video–GPS offset, read it from
    the camera's roll against the GPS track's lean (:mod:`curveguard.pipeline.align`)."""
    use_video: bool = True
    """Analyse the ride's video; False: the ride without its camera (its GPS, a GoPro MP4's
    telemetry included, and its IMU; the lane centre), as a ride that has none."""
    warning: dict[str, Any] = field(default_factory=dict)
    """Warning settings given for this run (the command line's), over ``ride.toml``'s ``[warning]``
    and ``stream.warning``: :meth:`~curveguard.warning.WarningConfig.from_dict` fields."""
    weights: CostWeights = field(default_factory=CostWeights)
    """The planner's cost weights (DESIGN §3)."""
    rider: RiderProfile | None = None
    """The rider's profile (``rider.toml``, ``analyze --rider``): his brake floor where ``warning``
    (the command line's) sets none, over ``ride.toml``'s, and his price on g-g usage over ``weights``
    for the ride's vehicle (:func:`~curveguard.pipeline.rider_profile.rider_settings`); None:
    neither."""
    solver: str = "ipopt"
    """The planner's solver, by name (:func:`curveguard.planning.backends.names`), where no planner
    is passed in."""
    screen: Screen | None = None
    """Frames whose road ahead cannot ask the plan to brake are safe without a solve
    (:mod:`curveguard.warning.screen`, over ``stream.screen``; fewer solves, but on held-out rides
    3 of 1,487 plans it called clear were caution when solved: BENCHMARKS.md; its thresholds were
    chosen under the paper's cost weights, not a rider's); None (the default): every due plan is
    solved."""


@dataclass(frozen=True, eq=False)
class Analysis:
    results: list[FrameResult]
    route: RouteProfile
    warnings: list[dict[str, Any]]
    timings_s: dict[str, float]
    notes: list[str]
    plans: dict[int, Any]
    """Frame index → PlanSolution kept for the report."""
    warning: WarningConfig = field(default_factory=WarningConfig)
    """The warning configuration the levels were decided with."""
    coverage: Coverage | None = None
    """How much of the ride was judged, and why not the rest."""
    sources: tuple[str, str] = ("RNet", "LNet")
    """Where the lean and the lane position came from (:mod:`curveguard.pipeline.lean`)."""
    utc0: dt.datetime | None = None
    """UTC of the GPS file's first fix (None where it has no date)."""
    offset_s: float = 0.0
    """GPS time (from its first fix) = frame time + offset, s."""

    def timeline(self) -> dict[str, np.ndarray]:
        r = self.results
        cols: dict[str, list[Any]] = {
            "time": [x.time_s for x in r], "lat": [x.lat for x in r], "lon": [x.lon for x in r],
            "s": [x.s_m for x in r], "way_id": [x.way_id for x in r], "curvature": [x.curvature for x in r],
            "grade": [x.grade for x in r], "lane_width": [x.lane_width_m for x in r],
            "speed_limit": [x.speed_limit_mps for x in r], "speed": [x.speed_mps for x in r],
            "accel": [x.accel_mps2 for x in r], "lane_offset": [x.lane_offset_m for x in r],
            "roll": [x.roll_rad for x in r], "n": [x.n_m for x in r], "level": [x.level for x in r],
            "raw_level": [x.raw_level for x in r], "jerk_now": [x.jerk_now_mps3 for x in r],
            "status": [x.status for x in r], "solve_ms": [x.solve_ms for x in r],
            "gps_valid": [x.gps_valid for x in r], "vision_valid": [x.vision_valid for x in r],
        }  # fmt: skip
        out = {k: np.asarray(v) for k, v in cols.items()}
        seconds = out["time"] + self.offset_s
        if self.utc0 is None:
            out["utc"] = np.full(seconds.size, np.datetime64("NaT"), "datetime64[ms]")
        else:  # UTC, without a zone in the array (numpy's datetime64 has none)
            start = np.datetime64(self.utc0.astimezone(dt.UTC).replace(tzinfo=None), "ms")
            out["utc"] = start + np.round(seconds * 1000.0).astype("timedelta64[ms]")
        out["lean_source"] = np.full(seconds.size, self.sources[0])
        out["lane_source"] = np.full(seconds.size, self.sources[1])
        return out


def _offset_by_roll(
    video: Path, perception: FramePerception, trace: GpsTrace, offset_s: float, how: str
) -> tuple[float, str]:
    """The offset read from the camera's roll against the GPS track's lean, searched around the
    creation times' offset where there is one; the files' own (``offset_s``, ``how``), with why,
    where the roll cannot tell."""
    from curveguard.pipeline.align import offset_from_roll

    try:
        around = offset_s if how == "creation times" else None
        est = offset_from_roll(video, perception, trace, around_s=around)
    except InputError as exc:
        return offset_s, f"{how}; the roll could not tell it: {exc}"
    if not est.trusted:
        return offset_s, f"{how}; the roll could not tell it: {est.why_not}"
    return est.offset_s, (
        f"read from the camera's roll against the GPS track's lean, correlation {est.correlation:.2f}"
        + (f"; the creation times said {offset_s:+.2f} s" if how == "creation times" else "")
    )


def frame_times(first_s: float, last_s: float, rate_hz: float) -> list[float]:
    """The frame times of a ride without a camera, s: every 1/``rate_hz`` from its first fix to its
    last, on the GPS clock (the live path ticks on the same grid).

    >>> frame_times(0.0, 0.25, 10.0)
    [0.0, 0.1, 0.2]
    """
    return [float(t) for t in np.arange(first_s, last_s + 1e-9, 1.0 / rate_hz)]


def analyze_ride(
    ride_dir: str | Path,
    map_path: str | Path,
    dem_path: str | Path | None = None,
    *,
    options: AnalyzeOptions = AnalyzeOptions(),
    perception: FramePerception | None = None,
    planner: Planner | None = None,
    frame_sink: FrameSinkFactory | None = None,
    progress: bool = True,
) -> Analysis:
    """Analyse a ride folder end to end (see the module docstring). ``perception`` (the frames' lane
    offset and roll) defaults to the shipped LNet and RNet; ``frame_sink`` makes what each analysed
    frame and its result are handed to while analysing (the overlay video:
    :func:`curveguard.report.overlay.overlay_to`)."""
    from rich.progress import Progress

    from curveguard.matching.along import profile_along_trace
    from curveguard.road.elevation import Dem
    from curveguard.road.maps import load_map
    from curveguard.sources.gps import clean, read_gps
    from curveguard.sources.ride import find_ride, time_offset_s
    from curveguard.sources.video import iter_frames, video_info

    stages = ("decode", "perception", "matching", "profile", "planning", "overlay", "report")
    timings: dict[str, float] = {k: 0.0 for k in stages}
    notes: list[str] = []
    ride = find_ride(ride_dir)
    if not options.use_video and ride.video is not None:
        ride = replace(ride, video=None)
        notes.append("video left out (--no-camera): the ride analysed from its GPS and IMU")
    warning, weights = run_config(ride, options)
    if options.rider is not None:
        notes.append(
            f"rider's profile: brake floor {warning.brake_floor_mps2:.2f} m/s², price on g-g usage "
            f"q_a = {weights.accel:.3f} (a steady 100 m curve at {options.rider.lateral_mps2:.2f} m/s²)"
        )
    info = video_info(ride.video) if ride.video is not None else None
    t0 = time.perf_counter()
    trace, report = clean(read_gps(ride.gps))
    problems: list[str] = []
    if report.gaps:
        longest = max(b - a for a, b in report.gaps)
        problems.append(f"GPS: {len(report.gaps)} gap(s) longer than 5 s (the longest {longest:.0f} s)")
    net = load_map(map_path)
    dem = Dem.read(dem_path) if dem_path is not None else None
    timings["matching"] += time.perf_counter() - t0
    t0 = time.perf_counter()
    route, note = profile_along_trace(net, trace, ds_m=1.0, dem=dem)
    if note:
        notes.append(note)
    notes.append(f"map: curvature smoothed for {route.jitter_note}")
    timings["profile"] += time.perf_counter() - t0
    offset = 0.0  # without a camera the frames are on the GPS file's clock
    if ride.video is not None and info is not None:
        offset, how = time_offset_s(ride, info.creation_utc, trace.utc0, info.start_s, trace.clock_s)
        if perception is None:
            from curveguard.perception.infer import Perception

            perception = Perception.from_files()
        if options.align_by_roll and how not in ("ride.toml", "GoPro container"):
            t0 = time.perf_counter()
            offset, how = _offset_by_roll(ride.video, perception, trace, offset, how)
            timings["alignment"] = time.perf_counter() - t0
        notes.append(f"video–GPS offset {offset:+.2f} s ({how})")
    means: ImuMeans = (
        imu_feed(ride, trace, offset, 1.0 / options.rate_hz, notes)
        if options.use_imu
        else (np.zeros(0), np.zeros(0), np.zeros(0, np.int64), np.zeros(0), np.zeros(0))
    )
    planner = planner or offline_planner(solver=options.solver)
    vehicle = ride.config.vehicle
    stream_opts = replace(options.stream, warning=warning, screen=options.screen)
    if ride.config.lane_width_m is not None:
        stream_opts = replace(stream_opts, lane_width_m=ride.config.lane_width_m)
    stream = RideStream(
        route, net.to_xy, planner, vehicle, weights, options=stream_opts, camera=ride.config.camera
    )
    feed = SensorFeed(trace.time_s - offset, trace.lat, trace.lon, trace.speed_mps, *means)
    results: list[FrameResult] = []
    plans: dict[int, Any] = {}
    overlay = (
        frame_sink(info, ride, options.rate_hz)
        if frame_sink is not None and options.overlay and info is not None
        else None
    )
    duration = info.duration_s if info is not None else float(np.ptp(trace.time_s))
    total = int(duration * options.rate_hz) if duration > 0 else None
    batch: list[tuple[float, np.ndarray]] = []
    last_kept = -math.inf

    change_pending = False
    broken = ""

    def flush() -> None:
        if not batch:
            return
        assert perception is not None  # frames come from a video, which is given its perception
        t_p = time.perf_counter()
        offsets, rolls = perception.predict([f for _, f in batch], batch_size=len(batch))
        timings["perception"] += time.perf_counter() - t_p
        for (t, frame), off, roll in zip(batch, offsets, rolls, strict=True):
            feed.feed(stream, t)
            push(t, frame, partial(stream.push_observation, t, float(off), float(roll)))
        batch.clear()

    def push(t: float, frame: np.ndarray | None, observe: Callable[[], FrameResult]) -> None:
        nonlocal last_kept, change_pending
        t_s = time.perf_counter()
        res = observe()
        timings["planning"] += time.perf_counter() - t_s
        idx = len(results)
        # a level that changes on a frame between plans keeps the next plan (the report's figure)
        change_pending |= bool(results) and results[-1].level != res.level
        if res.plan is not None and (change_pending or t - last_kept >= options.keep_plans_every_s):
            plans[idx] = res.plan
            last_kept, change_pending = t, False
        results.append(replace(res, plan=None))
        if overlay is not None and frame is not None:
            t_o = time.perf_counter()
            overlay.write(frame, res)
            timings["overlay"] += time.perf_counter() - t_o

    lean = track_lean(ride, trace, means, notes) if ride.video is None else None

    try:
        with Progress(disable=not progress, transient=True) as bar:
            task = bar.add_task("analysing the ride", total=total)
            if lean is not None:  # no camera: the frames on the GPS clock, the lean from the track
                for t in frame_times(float(trace.time_s[0]), float(trace.time_s[-1]), options.rate_hz):
                    feed.feed(stream, t)
                    push(t, None, partial(stream.push_lean, t, lean))
                    bar.advance(task)
            frames = iter_frames(ride.video, options.rate_hz) if ride.video is not None else iter(())
            t_d = time.perf_counter()
            try:
                for t, item in frames:
                    timings["decode"] += time.perf_counter() - t_d
                    batch.append((t, item))
                    if len(batch) >= options.batch:
                        flush()
                        bar.advance(task, options.batch)
                    t_d = time.perf_counter()
            except VideoError as exc:
                if not results and not batch:
                    raise
                broken = str(exc)
            flush()
            if broken:
                problems.append(f"video: {broken}; analysed up to {results[-1].time_s:.0f} s")
    except BaseException:
        if overlay is not None:
            overlay.abort()
        raise
    if overlay is not None:
        overlay.close()
    if means[0].size and math.isfinite(stream.track.bias_mps2):
        bias = stream.track.bias_mps2
        pitch = math.degrees(math.asin(float(np.clip(bias / GRAVITY_MPS2, -1.0, 1.0))))
        notes.append(f"accelerometer bias at the end {bias:+.2f} m/s² (as a mounting pitch: {pitch:+.1f}°)")
    if not results:
        raise InputError(f"{ride.video or ride.gps}: no frames to analyse")
    warnings = warning_events(results, route, vehicle)
    unjudged = unjudged_note(results)
    problems += [] if unjudged == JUDGED_ALL else [unjudged]
    span = (
        (0.0, info.duration_s if info.duration_s > 0 else results[-1].time_s)
        if info is not None
        else (float(trace.time_s[0]), float(trace.time_s[-1]))
    )
    coverage = ride_coverage(
        span,
        (float(trace.time_s[0]) - offset, float(trace.time_s[-1]) - offset),
        np.array([r.level for r in results]),
        1.0 / options.rate_hz,
        tuple(problems),
    )
    notes = [*coverage.problems, *notes]
    sources = (lean.source, LANE_CENTRE) if lean is not None else ("RNet", "LNet")
    return Analysis(
        results, route, warnings, timings, notes, plans, warning, coverage, sources, trace.utc0, offset
    )


def run_config(ride: RideFolder, options: AnalyzeOptions) -> tuple[WarningConfig, CostWeights]:
    """The run's warning configuration: ``options.stream.warning``, then the ride's ``[warning]``,
    then ``options.warning`` (the command line's, with the rider's brake floor where it sets none)
    over both; and the plans' cost weights (the rider's, where there is a profile)."""
    from curveguard.errors import RideError

    try:
        base = WarningConfig.from_dict(ride.config.warning, base=options.stream.warning)
    except InputError as exc:
        raise RideError(f"{ride.root / 'ride.toml'}: {exc}") from None
    given, weights = rider_settings(options.rider, options.warning, ride.config.vehicle, options.weights)
    return WarningConfig.from_dict(given, base=base), weights


JUDGED_ALL = "every frame judged"


def unjudged_note(results: list[FrameResult]) -> str:
    """How many frames could not be judged (shown ``unknown``, or a warning held), and why."""
    from collections import Counter

    why = Counter(r.status.split(":")[0] for r in results if r.raw_level == UNKNOWN and r.status != TOO_SLOW)
    if not why:
        return JUDGED_ALL
    total = sum(why.values())
    return f"{total} of {len(results)} frames not judged: " + ", ".join(
        f"{k} {v}" for k, v in why.most_common()
    )
