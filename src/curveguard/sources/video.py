"""Camera video: metadata and frames resampled to a fixed analysis rate, streamed (PyAV).

Frames are decoded one by one and only those nearest to multiples of 1/rate are converted and kept,
so hours of video never sit in memory. Times are seconds from the first frame.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import VideoError


@dataclass(frozen=True)
class VideoInfo:
    path: Path
    width_px: int
    height_px: int
    fps: float
    duration_s: float
    frames: int
    """Frame count from the container (0 where it does not say)."""
    creation_utc: dt.datetime | None
    start_s: float = 0.0
    """Container time of the first frame, s: the frames' times (:func:`iter_frames`) count from it."""


def _open(path: Path):  # type: ignore[no-untyped-def]
    import av

    if not path.is_file():
        raise VideoError(f"video not found: {path}")
    try:
        container = av.open(str(path))
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        raise VideoError(f"{path}: not a readable video ({exc})") from None
    if not container.streams.video:
        container.close()
        raise VideoError(f"{path}: the file has no video stream")
    return container


def video_info(path: str | Path) -> VideoInfo:
    """Size, rate, duration and creation time (UTC, where the container records one)."""
    path = Path(path)
    container = _open(path)
    with container:
        stream = container.streams.video[0]
        fps = float(stream.average_rate or stream.guessed_rate or 0.0)
        if stream.duration is not None and stream.time_base is not None:
            duration = float(stream.duration * stream.time_base)
        elif container.duration is not None:
            duration = container.duration / 1e6
        else:
            duration = 0.0
        created = container.metadata.get("creation_time") or stream.metadata.get("creation_time")
        utc = None
        if created:
            try:
                utc = dt.datetime.fromisoformat(created.replace("Z", "+00:00"))
            except ValueError:
                utc = None
        start = (
            float(stream.start_time * stream.time_base)
            if stream.start_time is not None and stream.time_base is not None
            else 0.0
        )
        width, height = stream.codec_context.width, stream.codec_context.height
        return VideoInfo(path, width, height, fps, duration, stream.frames, utc, start)


def iter_frames(
    path: str | Path, rate_hz: float = 10.0, start_s: float = 0.0
) -> Iterator[tuple[float, NDArray[np.uint8]]]:
    """(time s, RGB frame) for the decoded frame nearest to each of start_s, start_s + 1/rate, …
    (a frame is given once even if the video is slower than the rate). Raises :class:`VideoError`
    for an unreadable file or one with no frames."""
    import av

    path = Path(path)
    container = _open(path)
    step = 1.0 / rate_hz
    target = start_s
    t0: float | None = None
    prev: tuple[float, av.VideoFrame] | None = None
    last_given = -1.0
    produced = 0
    try:
        for frame in container.decode(video=0):
            if frame.time is None:
                continue
            if t0 is None:
                t0 = float(frame.time)
            t = float(frame.time) - t0
            while t >= target:
                pick = prev if prev is not None and target - prev[0] < t - target else (t, frame)
                if pick[0] != last_given:
                    yield pick[0], np.asarray(pick[1].to_ndarray(format="rgb24"), dtype=np.uint8)
                    last_given = pick[0]
                    produced += 1
                target += step
            prev = (t, frame)
    except av.error.FFmpegError as exc:
        raise VideoError(f"{path}: the video is corrupt after {produced} frames ({exc})") from None
    finally:
        container.close()
    if produced == 0:
        raise VideoError(f"{path}: the video holds no frames")
