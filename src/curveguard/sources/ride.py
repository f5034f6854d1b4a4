"""A ride folder (DESIGN §5): the video, one GPS file (or a GoPro MP4 carrying both), ride.toml and,
where the rider has one, an accelerometer's ``imu.csv`` (:mod:`curveguard.sources.imu`). A folder
with a GPS file and no video is a ride without a camera (its times are the GPS file's).

``ride.toml`` (all optional)::

    [camera]            # Camera.from_dict: height_m, hfov_deg, pitch_deg, distortion, …
    height_m = 1.1      # the camera's height above the ground, m: the one the analysis uses
    [time]
    offset_s = 0.0      # GPS time (from its first fix) = video time + offset
    [lane]
    width_m = 3.5       # overrides the map's lane width
    [vehicle]           # Vehicle fields, e.g. mass = 250; camera_height = 1.3 (m, as older files
                        # give it) is the camera's height_m where [camera] gives none
    [warning]           # WarningConfig fields (curveguard.warning), e.g. danger_mps3 = -0.8,
    min_speed_kmh = 25  # refractory_s = 8, act_within_s = 4, limits = ["lane_left", "lane_right", "gg"]
"""

from __future__ import annotations

import datetime as dt
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from curveguard.errors import InputError, RideError
from curveguard.params import Camera, Vehicle

VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv", ".avi", ".m4v", ".webm")
GPS_SUFFIXES = (".gpx", ".fit", ".nmea", ".csv")


@dataclass(frozen=True)
class RideConfig:
    camera: Camera = field(default_factory=Camera)
    """The forward camera; its ``height_m`` is the ride's one camera height."""
    offset_s: float | None = None
    """GPS time = video time + offset, s; None: from the files (a GoPro MP4: its container's clock;
    else creation times)."""
    lane_width_m: float | None = None
    vehicle: Vehicle = field(default_factory=Vehicle)
    warning: dict[str, Any] = field(default_factory=dict)
    """The ``[warning]`` table as written; the analysis reads it as a ``WarningConfig`` over its
    defaults (``curveguard.warning.WarningConfig.from_dict``)."""


@dataclass(frozen=True)
class RideFolder:
    root: Path
    video: Path | None
    """The forward camera's video; None for a ride without a camera."""
    gps: Path
    """The GPS file; the video itself for a GoPro MP4 with GPS in its GPMF track."""
    config: RideConfig
    imu: Path | None = None
    """``imu.csv`` where the folder has one."""

    @property
    def gps_in_video(self) -> bool:
        return self.video is not None and self.gps == self.video


def read_config(path: Path) -> RideConfig:
    if not path.is_file():
        return RideConfig()
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise RideError(f"{path}: not valid TOML ({exc})") from None
    known = {"camera", "time", "lane", "vehicle", "simulation", "warning"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise RideError(f"{path}: unknown section(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    camera_table, vehicle_table = _camera_height_onto_camera(path, data.get("camera"), data.get("vehicle"))
    try:
        camera = Camera.from_dict(camera_table)
        vehicle = Vehicle.from_dict(vehicle_table)
    except InputError as exc:
        raise RideError(f"{path}: {exc}") from None
    warning = data.get("warning", {})
    if not isinstance(warning, dict):
        raise RideError(f"{path}: [warning] must be a table of named fields")
    offset = data.get("time", {}).get("offset_s")
    width = data.get("lane", {}).get("width_m")
    for name, value in (("time.offset_s", offset), ("lane.width_m", width)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise RideError(f"{path}: {name} must be a number, got {value!r}")
    if width is not None and not 2.0 <= width <= 6.0:
        raise RideError(f"{path}: lane.width_m must be within 2 … 6 m, got {width}")
    return RideConfig(
        camera,
        None if offset is None else float(offset),
        None if width is None else float(width),
        vehicle,
        warning,
    )


def _camera_height_onto_camera(path: Path, camera: Any, vehicle: Any) -> tuple[Any, Any]:
    """The ``[camera]`` and ``[vehicle]`` tables with an older file's ``[vehicle] camera_height``
    (m) moved onto the camera's ``height_m``, where the camera gives none (its own wins)."""
    if not isinstance(vehicle, dict) or "camera_height" not in vehicle:
        return camera, vehicle
    vehicle = dict(vehicle)
    height = vehicle.pop("camera_height")
    if (
        isinstance(height, bool)
        or not isinstance(height, int | float)
        or not math.isfinite(height)
        or height <= 0
    ):
        raise RideError(f"{path}: vehicle.camera_height must be a positive number of metres, got {height!r}")
    if camera is None:
        camera = {}
    if isinstance(camera, dict) and "height_m" not in camera:
        camera = {**camera, "height_m": height}
    return camera, vehicle


def _has_gpmf(video: Path) -> bool:
    from curveguard.sources.gps import read_gopro_mp4

    try:
        read_gopro_mp4(video)
    except InputError:
        return False
    return True


NOT_GPS_STEMS = ("timeline", "truth", "imu", "warnings", "summary", "rides", "levels")
"""CSV files a ride folder or an analysis holds that are not GPS tracks."""


def find_ride(root: str | Path) -> RideFolder:
    """The video (None where there is none), GPS file and configuration of a ride folder; or a bare
    GPS file (GPX, FIT, NMEA, CSV), a ride without a camera, an IMU or a ``ride.toml``."""
    root = Path(root)
    if root.is_file() and root.suffix.lower() in GPS_SUFFIXES:
        return RideFolder(root.parent, None, root, RideConfig())
    if not root.is_dir():
        raise RideError(f"ride folder not found: {root}")
    files = sorted(p for p in root.iterdir() if p.is_file() and not p.name.startswith("."))
    videos = [p for p in files if p.suffix.lower() in VIDEO_SUFFIXES and p.stem != "overlay"]
    preferred = [p for p in videos if p.stem == "video"]
    video = (preferred or videos)[0] if videos else None
    gps_files = _gps_files(files)
    if len(gps_files) > 1:
        names = ", ".join(p.name for p in gps_files)
        raise RideError(f"{root}: more than one GPS file ({names}); keep one")
    if gps_files:
        gps = gps_files[0]
    elif video is not None and video.suffix.lower() == ".mp4" and _has_gpmf(video):
        gps = video
    elif video is None:
        raise RideError(f"{root}: no GPS file ({', '.join(GPS_SUFFIXES)}) and no video")
    else:
        raise RideError(f"{root}: no GPS file ({', '.join(GPS_SUFFIXES)}) and no GPS in the video")
    imu = root / "imu.csv"
    return RideFolder(root, video, gps, read_config(root / "ride.toml"), imu if imu.is_file() else None)


def _gps_files(files: list[Path]) -> list[Path]:
    return [
        p for p in files
        if p.suffix.lower() in GPS_SUFFIXES and not (p.suffix.lower() == ".csv" and p.stem in NOT_GPS_STEMS)
    ]  # fmt: skip


def find_rides(paths: list[Path], skip: Path | None = None) -> dict[str, Path]:
    """The rides among ``paths``, by a name unique among them: a ride folder (a video or one GPS
    file) is one ride; a bare GPS file is one (camera-less); any other folder holds rides, its
    sub-folders that are ride folders and each of its GPS files. ``skip``: a folder left out (the
    output folder, where it lies among the inputs). Nothing found raises :class:`RideError`."""
    found: list[Path] = []
    for path in paths:
        if not path.exists():
            raise RideError(f"ride not found: {path}")
        if path.is_file() and path.suffix.lower() not in GPS_SUFFIXES:
            kinds = ", ".join(GPS_SUFFIXES)
            raise RideError(f"{path}: not a GPS file ({kinds}); give a ride folder for a video")
        if path.is_file() or is_ride_folder(path):
            found.append(path)
            continue
        entries = sorted(p for p in path.iterdir() if not p.name.startswith("."))
        subs = [p for p in entries if p.is_dir() and is_ride_folder(p)]
        subs = [p for p in subs if skip is None or p.resolve() != skip.resolve()]
        found += subs + _gps_files([p for p in entries if p.is_file()])
    if not found:
        kinds, where = ", ".join(GPS_SUFFIXES), ", ".join(map(str, paths))
        raise RideError(f"no ride (a ride folder or a GPS file: {kinds}) in {where}")
    names: dict[str, Path] = {}
    seen: set[Path] = set()
    for ride in found:
        if ride.resolve() in seen:  # the same ride named twice
            continue
        seen.add(ride.resolve())
        base = ride.stem if ride.is_file() else ride.name
        name, k = base, 2
        while name in names:
            name, k = f"{base}-{k}", k + 1
        names[name] = ride
    return names


def is_ride_folder(path: Path) -> bool:
    """A folder is one ride where it holds a video, or one GPS file, or GPS files beside a
    ``ride.toml`` or an ``imu.csv`` (whose analysis then says to keep one)."""
    files = [p for p in path.iterdir() if p.is_file() and not p.name.startswith(".")]
    videos = [p for p in files if p.suffix.lower() in VIDEO_SUFFIXES and p.stem != "overlay"]
    gps = _gps_files(files)
    own = (path / "ride.toml").is_file() or (path / "imu.csv").is_file()
    return bool(videos) or len(gps) == 1 or (bool(gps) and own)


def time_offset_s(
    ride: RideFolder,
    video_utc: dt.datetime | None,
    gps_utc: dt.datetime | None,
    video_start_s: float = 0.0,
    gps_clock_s: float | None = None,
) -> tuple[float, str]:
    """GPS time = video time + offset; and how it was found: ride.toml's, else a GoPro container's
    (the first frame at ``video_start_s`` and the first fix at ``gps_clock_s`` on its clock: the
    offset is their difference, the time the camera took to find the satellites after it began
    filming), else the two files' creation times."""
    if ride.config.offset_s is not None:
        return ride.config.offset_s, "ride.toml"
    if ride.gps_in_video:
        return video_start_s - (gps_clock_s or 0.0), "GoPro container"
    if video_utc is not None and gps_utc is not None:
        offset = (video_utc - gps_utc).total_seconds()
        if abs(offset) < 6 * 3600:
            return offset, "creation times"
    return 0.0, "assumed 0 (no ride.toml offset and no usable creation times)"
