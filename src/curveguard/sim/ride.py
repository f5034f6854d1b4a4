"""Simulated rides: a rider on a procedural or a real road, filmed by a windshield camera, tracked by GPS.

A ride folder (DESIGN §5) holds ``video.mp4`` (H.264, PyAV, written frame by frame so that long rides
never sit in memory), ``ride.gpx``, ``imu.csv`` (an accelerometer on the bike, :mod:`curveguard.sim.imu`),
``ride.toml`` (camera, time offset), ``map.osm`` (the procedural
road as an OSM map; for a real road, the user's map is the map), and the ground truth:
``truth.parquet`` (per frame: time, s, n, lane offset of the camera, roll, speed, …, lat, lon) and
``curves.parquet`` (per curve: entry time and speed, the speed the curve allows at the vehicle's
lateral limit, the peak g-g usage as ridden, and whether the approach was dangerous: a usage above 1,
more grip than the vehicle has, somewhere in the curve; and how long before the entry braking at
a_x,max, and at the rider's comfortable rate, could no longer have kept the ride within grip,
``no_return_s`` and ``comfort_return_s``, NaN where it always could (``sim.rider.no_return_s``).

GPS error is a first-order Gauss–Markov process per axis (σ, correlation time τ; the usual model of
the slowly wandering error of consumer receivers) plus white noise, with dropouts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard._io import atomic_open, atomic_path
from curveguard.errors import InputError
from curveguard.params import Camera, Vehicle
from curveguard.road.network import local_projection
from curveguard.road.profile import RoadProfile
from curveguard.sim.imu import ImuOptions, imu_samples, write_imu_csv
from curveguard.sim.rider import RiderMotion, RiderStyle, grip_usage, no_return_s, ride_motion
from curveguard.sim.roads import random_road
from curveguard.sim.scene import RoadScene, make_world, random_style
from curveguard.sim.video import write_ride_video

FloatArray = NDArray[np.float64]
START_UTC = "2025-06-21T08:00:00Z"


def default_ride_camera() -> Camera:
    """A GoPro-like windshield camera: 640×360, 110° with barrel distortion, 1.1 m, pitched 5° down."""
    return Camera(
        width_px=640, height_px=360, hfov_rad=math.radians(110), distortion=-0.15, pitch_rad=math.radians(5)
    )


@dataclass(frozen=True)
class RideOptions:
    seconds: float = 120.0
    """Length of the ride, s (the road is made long enough)."""
    fps: float = 30.0
    gps_rate_hz: float = 1.0
    """GPS fix rate, Hz (1 … 10)."""
    gps_sigma_m: float = 2.5
    """Standard deviation of the slowly wandering GPS error per axis, m."""
    gps_tau_s: float = 30.0
    gps_white_m: float = 0.7
    gps_speed_sigma_mps: float = 0.3
    """Error of the receiver's speed over ground, m/s."""
    dropouts_per_min: float = 0.3
    """Mean number of GPS dropouts (3–12 s each) per minute."""
    camera: Camera = field(default_factory=default_ride_camera)
    vehicle: Vehicle = field(default_factory=Vehicle)
    rider: RiderStyle = field(default_factory=RiderStyle)
    origin_lonlat: tuple[float, float] = (6.1, 44.97)
    """Where a procedural road is placed on the globe."""
    video: bool = True
    """Render the video (off: GPS and truth only, for quick studies)."""
    imu: ImuOptions | None = field(default_factory=ImuOptions)
    """The accelerometer written to ``imu.csv`` (None: the ride has none)."""
    map_jitter_m: float = 0.25
    """Position noise of the nodes of a procedural road's ``map.osm``, m (0 … 2): a mapper tracing
    imagery. OpenStreetMap's Monaco ways scatter about 0.25 m
    (:func:`~curveguard.road.geometry.node_jitter_m`, ``benchmarks/bench_roads.py``)."""

    def __post_init__(self) -> None:
        if not (self.seconds > 0 and self.fps > 0):
            raise InputError("a ride needs a positive length and frame rate")
        if not 0.0 <= self.map_jitter_m <= 2.0:
            raise InputError(f"map node jitter {self.map_jitter_m} m is outside 0 … 2 m")
        if not 0.2 <= self.gps_rate_hz <= 20:
            raise InputError(f"the GPS rate must be within 0.2 … 20 Hz, got {self.gps_rate_hz}")


@dataclass(frozen=True)
class SimRideSummary:
    """What :func:`write_ride` wrote."""

    frames: int
    """Frames of ``video.mp4`` (0 for a ride without video)."""
    fixes: int
    """GPS fixes in ``ride.gpx`` (dropouts left out)."""
    seconds: float
    """Time of the last frame of ``truth.parquet``, s: the ride's length to within a frame."""
    curves: int
    """Curves in ``curves.parquet``: those entered before the ride ends."""
    dangerous: int
    """Of those, the curves ridden above the vehicle's grip (peak g-g usage above 1)."""
    source: str
    """The road: ``procedural``, or the path of the map a route was drawn from."""


@dataclass(frozen=True, eq=False)
class SimRoad:
    """A road to ride: its profile, its plane layout and how plane metres map to WGS84."""

    profile: RoadProfile
    scene: RoadScene
    lon0: float
    lat0: float
    """Centre of the local projection the scene's plane coordinates are in."""

    def to_lonlat(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
        lon, lat = local_projection(self.lon0, self.lat0).transform(x, y, direction="INVERSE")
        return np.asarray(lon), np.asarray(lat)


def procedural_road(
    length_m: float, seed: int, origin_lonlat: tuple[float, float], width_m: float = 3.5
) -> SimRoad:
    road = random_road(length_m, seed=seed, width_m=width_m)
    return SimRoad(road, RoadScene.from_profile(road), origin_lonlat[0], origin_lonlat[1])


def map_road(
    map_path: str | Path, dem_path: str | Path | None, length_m: float, rng: np.random.Generator
) -> SimRoad:
    """A random drivable route of the map, ``length_m`` long where the map has one, else the longest
    of 3/4, (3/4)², … of it down to 1 km that it has (a ride on a small map ends where its route does;
    routes never turn round on the spot, so a small map may have no long one). Grades from the DEM."""
    from curveguard.road.elevation import Dem
    from curveguard.road.maps import load_map
    from curveguard.road.route import profile_along
    from curveguard.sim.traces import random_route

    net = load_map(map_path)
    dem = Dem.read(dem_path) if dem_path is not None else None
    want = length_m
    while True:
        try:
            nodes = random_route(net, rng, want, want * 1.6 + 2000.0)
            break
        except RuntimeError:
            if want <= 1000.0:
                raise InputError(
                    f"{map_path}: no drivable route of {min(length_m, 1000.0):.0f} m or more for the ride"
                ) from None
            want = max(0.75 * want, 1000.0)
    route = profile_along(net, nodes, ds_m=1.0, dem=dem)
    x, y = net.to_xy(route.lon, route.lat)
    scene = RoadScene.from_xy(x, y, route.profile.width_m, z_m=route.elevation_m)
    return SimRoad(route.profile, scene, *net.origin_lonlat)


def gps_fixes(
    motion: RiderMotion, road: SimRoad, opts: RideOptions, rng: np.random.Generator
) -> dict[str, FloatArray]:
    """GPS fixes along the ride: times, lat, lon, elevation (m), with correlated error and dropouts."""
    dt = 1.0 / opts.gps_rate_hz
    t = np.arange(0.0, min(opts.seconds, float(motion.time_s[-1])), dt)
    q = motion.at_time(t)
    x, y = road.scene.point(q["s_m"], q["n_m"])
    decay = math.exp(-dt / opts.gps_tau_s)
    drive = opts.gps_sigma_m * math.sqrt(1 - decay**2)
    err = np.zeros((t.size, 2))
    err[0] = rng.normal(0, opts.gps_sigma_m, 2)
    for k in range(1, t.size):
        err[k] = decay * err[k - 1] + rng.normal(0, drive, 2)
    x = x + err[:, 0] + rng.normal(0, opts.gps_white_m, t.size)
    y = y + err[:, 1] + rng.normal(0, opts.gps_white_m, t.size)
    keep = np.ones(t.size, bool)
    for _ in range(rng.poisson(opts.dropouts_per_min * t[-1] / 60.0) if t.size else 0):
        start = rng.uniform(5.0, max(t[-1] - 5.0, 5.0))
        keep &= ~((t >= start) & (t < start + rng.uniform(3.0, 12.0)))
    lon, lat = road.to_lonlat(x, y)
    z = road.scene.z_m
    ele = (
        np.interp(q["s_m"], road.scene.s_m, z) + rng.normal(0, 3.0, t.size)
        if z is not None
        else np.full(t.size, np.nan)
    )
    # Receivers measure speed from the carrier's Doppler shift: a few tenths of a m/s.
    speed = np.maximum(q["speed_mps"] + rng.normal(0, opts.gps_speed_sigma_mps, t.size), 0.0)
    return {
        "time": t[keep],
        "lat": lat[keep],
        "lon": lon[keep],
        "ele": np.asarray(ele)[keep],
        "speed": speed[keep],
    }


def write_gpx(path: Path, fixes: dict[str, FloatArray], start_utc: str = START_UTC) -> None:
    import datetime as dt

    import gpxpy.gpx

    t0 = dt.datetime.fromisoformat(start_utc.replace("Z", "+00:00"))
    gpx = gpxpy.gpx.GPX()
    track = gpxpy.gpx.GPXTrack(name="curveguard simulated ride")
    segment = gpxpy.gpx.GPXTrackSegment()
    for t, lat, lon, ele, speed in zip(
        fixes["time"], fixes["lat"], fixes["lon"], fixes["ele"], fixes["speed"], strict=True
    ):
        segment.points.append(
            gpxpy.gpx.GPXTrackPoint(
                float(lat),
                float(lon),
                elevation=None if not np.isfinite(ele) else round(float(ele), 1),
                time=t0 + dt.timedelta(seconds=float(t)),
                speed=round(float(speed), 2),
            )
        )
    track.segments.append(segment)
    gpx.tracks.append(track)
    with atomic_open(path) as fh:
        fh.write(gpx.to_xml(version="1.0"))  # GPX 1.0 has <speed>; 1.1 dropped it


def _ride_toml(opts: RideOptions, seed: int, source: str, imu_pitch_rad: float | None = None) -> str:
    jitter = f"map_jitter_m = {opts.map_jitter_m}\n" if source == "procedural" else ""
    cam = opts.camera
    return (
        "# Ride configuration (DESIGN §5). Written by curveguard sim ride.\n"
        "[camera]\n"
        f"height_m = {cam.height_m}\nhfov_deg = {math.degrees(cam.hfov_rad):.4f}\n"
        f"pitch_deg = {math.degrees(cam.pitch_rad):.4f}\ndistortion = {cam.distortion}\n\n"
        "[time]\n# GPS time = video time + offset, s\noffset_s = 0.0\n\n"
        f'[simulation]\nseed = {seed}\nroad = "{source}"\nstart_utc = "{START_UTC}"\n'
        + jitter
        + ("" if imu_pitch_rad is None else f"imu_mount_pitch_deg = {math.degrees(imu_pitch_rad):.3f}\n")
    )


def truth_tables(
    motion: RiderMotion, road: SimRoad, opts: RideOptions
) -> tuple[dict[str, FloatArray], dict[str, NDArray]]:
    """Per-frame and per-curve ground truth of a ride."""
    n_frames = math.floor(min(opts.seconds, float(motion.time_s[-1])) * opts.fps)
    t = np.arange(n_frames) / opts.fps
    q = motion.at_time(t)
    prof = road.profile
    width = np.interp(q["s_m"], prof.s_m, prof.width_m)
    x, y = road.scene.point(q["s_m"], q["n_m"])
    lon, lat = road.to_lonlat(x, y)
    h = opts.camera.height_m
    frames = {
        "frame": np.arange(n_frames),
        "time": t,
        "s": q["s_m"],
        "n": q["n_m"],
        "offset_m": q["n_m"] + h * np.sin(q["roll_rad"]) - width / 2,
        "roll_deg": np.degrees(q["roll_rad"]),
        "roll": q["roll_rad"],
        "speed": q["speed_mps"],
        "accel": q["accel_mps2"],
        "yaw_rate": q["yaw_rate_rps"],
        "heading": q["heading_rad"],
        "lat": lat,
        "lon": lon,
        "lane_width": width,
        "curvature": np.interp(q["s_m"], prof.s_m, prof.curvature),
        "grade": np.interp(q["s_m"], prof.s_m, prof.grade),
        "speed_limit": np.interp(q["s_m"], prof.s_m, prof.speed_limit_mps),
    }
    end_t = t[-1] if n_frames else 0.0
    rows: dict[str, list] = {
        k: []
        for k in (
            "curve",
            "start_s",
            "end_s",
            "radius_m",
            "direction",
            "entry_time",
            "exit_time",
            "entry_speed",
            "allowed_speed",
            "peak_grip",
            "dangerous",
            "intended_too_fast",
            "peak_roll_deg",
            "no_return_s",
            "comfort_return_s",
        )
    }
    usage = grip_usage(motion, opts.vehicle)
    for i, c in enumerate(motion.curves):
        t_entry = float(np.interp(c.start_m, motion.s_m, motion.time_s))
        if t_entry > end_t:
            break
        inside = (motion.s_m >= c.start_m) & (motion.s_m <= c.end_m)
        entry_speed = float(np.interp(c.start_m, motion.s_m, motion.speed_mps))
        rows["curve"].append(i)
        rows["start_s"].append(c.start_m)
        rows["end_s"].append(c.end_m)
        rows["radius_m"].append(1.0 / abs(c.peak_curvature))
        rows["direction"].append("right" if c.peak_curvature > 0 else "left")
        rows["entry_time"].append(t_entry)
        rows["exit_time"].append(float(np.interp(c.end_m, motion.s_m, motion.time_s)))
        rows["entry_speed"].append(entry_speed)
        rows["allowed_speed"].append(c.allowed_mps)
        peak = float(usage[inside].max()) if inside.any() else 0.0
        rows["peak_grip"].append(peak)
        rows["dangerous"].append(peak > 1.0)
        rows["intended_too_fast"].append(c.too_fast)
        rows["peak_roll_deg"].append(float(np.degrees(np.abs(motion.roll_rad[inside]).max())))
        ay = opts.vehicle.ay_max
        rows["no_return_s"].append(no_return_s(motion, prof, c, opts.vehicle.ax_max, ay))
        rows["comfort_return_s"].append(no_return_s(motion, prof, c, opts.rider.brake_mps2, ay))
    return frames, {k: np.asarray(v) for k, v in rows.items()}


def _write_parquet(path: Path, columns: dict[str, NDArray]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    with atomic_path(path) as tmp:
        pq.write_table(pa.table({k: np.asarray(v) for k, v in columns.items()}), tmp)


def write_ride(
    out_dir: str | Path,
    opts: RideOptions,
    seed: int = 0,
    *,
    map_path: str | Path | None = None,
    dem_path: str | Path | None = None,
    progress: bool = True,
) -> SimRideSummary:
    """Simulate a ride into ``out_dir`` (the module docstring's files); returns what was written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    length = opts.seconds * 30.0 + 600.0
    if map_path is not None:
        road = map_road(map_path, dem_path, length, rng)
        source = str(map_path)
    else:
        if dem_path is not None:
            raise InputError("--dem needs --map: a procedural road has its own grades")
        road = procedural_road(
            length, int(rng.integers(2**31)), opts.origin_lonlat, width_m=float(rng.uniform(3.0, 3.75))
        )
        source = "procedural"
    motion = ride_motion(road.profile, opts.vehicle, opts.rider, rng)
    world = make_world(road.scene, random_style(rng), rng)
    frames, curves = truth_tables(motion, road, opts)
    fixes = gps_fixes(motion, road, opts, rng)
    if fixes["time"].size < 2:
        raise InputError("the ride is too short for two GPS fixes")
    if map_path is None:
        from curveguard.sim.mapfile import road_osm

        lon, lat = road.to_lonlat(road.scene.x_m, road.scene.y_m)
        prof = road.profile.resample(float(road.scene.s_m[1] - road.scene.s_m[0]))
        road_osm(
            out / "map.osm",
            lon,
            lat,
            road.scene.s_m,
            prof.curvature,
            prof.speed_limit_mps,
            float(road.profile.width_m[0]),
            jitter_m=opts.map_jitter_m,
            rng=np.random.default_rng([seed, 2]),  # its own stream: the ride stays that of the seed
        )
    write_gpx(out / "ride.gpx", fixes)
    pitch = None
    if opts.imu is not None:  # its own random stream: the GPS, world and video stay those of the seed
        imu = imu_samples(motion, road.profile, opts.seconds, opts.imu, np.random.default_rng([seed, 1]))
        if not opts.video:  # a ride without a camera has a lean logger instead (1° of noise)
            lean = np.degrees(motion.at_time(imu["time"])["roll_rad"])
            imu["roll_deg"] = lean + np.random.default_rng([seed, 3]).normal(0.0, 1.0, lean.size)
        write_imu_csv(out / "imu.csv", imu)
        pitch = float(imu["mount_pitch_rad"][0])
    with atomic_open(out / "ride.toml") as fh:
        fh.write(_ride_toml(opts, seed, source, pitch))
    _write_parquet(out / "truth.parquet", frames)
    _write_parquet(out / "curves.parquet", curves)
    n_video = write_ride_video(out / "video.mp4", world, motion, opts, rng, progress) if opts.video else 0
    return SimRideSummary(
        frames=n_video,
        fixes=int(fixes["time"].size),
        seconds=float(frames["time"][-1]) if frames["time"].size else 0.0,
        curves=int(curves["curve"].size),
        dangerous=int(curves["dangerous"].sum()) if curves["curve"].size else 0,
        source=source,
    )
