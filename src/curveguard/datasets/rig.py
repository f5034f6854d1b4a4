"""A learning dataset from a real camera rig: synchronise the cameras' videos, extract frames at a fixed
rate at common instants, split into sequences and write the DESIGN §5 manifest.

Synchronisation, in order of preference: GoPro GPMF timestamps (each camera's first GPS fix in UTC),
the containers' creation times plus the streams' start times, or — when neither is there or they
disagree — the footage itself: the frame-to-frame motion energy (mean absolute difference of
consecutive small grey frames) of each camera is cross-correlated with the reference camera's, and
the lag of the peak is the offset; all cameras on one rig shake, turn and pass things together. The
confidence of a lag is the peak's normalised correlation. Cameras that cannot be aligned within
one frame at the output rate are refused.

Extraction streams: every camera's decoder advances in lockstep and only the chosen frames are
converted and written, so hours of video never sit in memory. Each written image and its manifest row
are recorded in ``rows.jsonl`` as the run goes, so an interrupted run resumes where it stopped,
writing no frame twice and losing none.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from curveguard._io import atomic_path
from curveguard.datasets.split import PAPER_SPLIT, assign_splits, check_split
from curveguard.errors import InputError, RigError


@dataclass(frozen=True)
class RigOptions:
    """How a rig's videos become a learning dataset."""

    rate_hz: float = 10.0
    """Frames extracted per second of the common time, Hz."""
    sequence_s: float = 60.0
    """Length of a sequence, s; a new one also starts at any gap in the kept frames."""
    split: tuple[float, float, float] = PAPER_SPLIT
    """Shares of the sequences in train, val and test (three shares >= 0 summing to 1)."""
    seed: int = 0
    """Seed of the split's draw."""
    image_format: str = "jpg"
    """``jpg`` (quality 95) or ``png``."""
    size: tuple[int, int] | None = None
    """(width, height) to resize to, pixels; None keeps the frames as they are."""
    min_speed_mps: float = 0.0
    """With GPS: drop frames where the rig moves slower than this, m/s (stationary, parking)."""
    max_lag_s: float = 10.0
    """Largest offset between cameras searched for in the footage, s."""

    def __post_init__(self) -> None:
        check_split(self.split)


@dataclass(frozen=True)
class Sync:
    """How the cameras' videos line up in time (written to ``sync.json``)."""

    offsets_s: tuple[float, ...]
    """Time of each camera's video at the reference instant 0, s (camera 0 is the reference)."""
    confidence: tuple[float, ...]
    """Per camera, the peak normalised correlation of its motion energy with camera 0's (0 … 1;
    1 for camera 0 itself)."""
    method: str
    """How the offsets were found, in words (the clocks, confirmed or not, or the footage)."""


@dataclass(frozen=True)
class RigRow:
    """One image written by the converter, as ``rows.jsonl`` records it: a manifest row
    (:mod:`curveguard.datasets.manifest`) without its sequence and split."""

    path: str
    """The image's path relative to the dataset folder (``images/<frame>_<camera>.<format>``)."""
    camera: int
    """Index of the camera in the rig, in the order the videos were given."""
    offset_m: float
    """The camera's offset from the lane centre, m, positive right."""
    frame: int
    """Index of the instant at the output rate, from the start of the time all cameras cover."""
    time_s: float
    """Time of the instant from the start of the time all cameras cover, s (``frame / rate_hz``)."""

    def to_dict(self) -> dict[str, object]:
        """The row as ``rows.jsonl`` and the manifest write it (``time`` for ``time_s``)."""
        return {
            "path": self.path,
            "camera": self.camera,
            "offset_m": self.offset_m,
            "frame": self.frame,
            "time": self.time_s,
        }

    @classmethod
    def from_dict(cls, row: Mapping[str, Any]) -> RigRow:
        """A row read back from ``rows.jsonl``; raises KeyError, TypeError or ValueError where it is
        not one of :meth:`to_dict`."""
        path, camera, offset, frame, time = (row[k] for k in ("path", "camera", "offset_m", "frame", "time"))
        return cls(str(path), int(camera), float(offset), int(frame), float(time))


@dataclass(frozen=True)
class RigSummary:
    """What :func:`write_rig_dataset` did."""

    interrupted: bool
    """True where the run stopped (``stop_after``) before writing the manifest."""
    frames: int
    """Instants with every camera's image recorded (so far, where interrupted)."""
    images: int
    """Images recorded: the manifest's rows (so far, where interrupted)."""
    sequences: int | None
    """Sequences the frames were cut into; None where interrupted (they are cut at the end)."""
    sync: Sync
    """How the cameras were synchronised."""


def motion_energy(
    path: Path, max_s: float | None = None, size: tuple[int, int] = (64, 36)
) -> tuple[NDArray[np.float64], float]:
    """Per-frame motion energy of a video (mean |Δ| of consecutive small grey frames), and its fps."""
    import av

    from curveguard.sources.video import video_info

    fps = video_info(path).fps
    energy, prev = [], None
    try:
        with av.open(str(path)) as container:
            for k, frame in enumerate(container.decode(video=0)):
                if max_s is not None and k / fps > max_s:
                    break
                grey = np.asarray(
                    frame.to_image().convert("L").resize(size, Image.Resampling.BILINEAR), dtype=np.float64
                )
                energy.append(0.0 if prev is None else float(np.abs(grey - prev).mean()))
                prev = grey
    except av.error.FFmpegError as exc:
        raise RigError(f"{path}: the video cannot be decoded ({exc})") from None
    return np.asarray(energy), fps


def lag_by_correlation(
    ref: NDArray[np.float64], other: NDArray[np.float64], max_lag: int
) -> tuple[int, float]:
    """Lag L (frames) maximising the correlation of ref[t] with other[t + L] over their overlap (at
    least 20 frames; :func:`curveguard.pipeline.align.correlation_by_lag`), and that correlation
    (0 where neither moves).

    >>> x = np.sin(np.arange(300) / 7.0) + np.cos(np.arange(300) / 3.1)
    >>> lag_by_correlation(x[20:220], x[25:225], 15)[0]
    -5
    """
    from curveguard.pipeline.align import correlation_by_lag

    lags = np.arange(-max_lag, max_lag + 1, dtype=np.int64)
    c = correlation_by_lag(np.asarray(ref, np.float64), np.asarray(other, np.float64), lags, 20)
    if not np.isfinite(c).any():
        return 0, 0.0
    j = int(np.nanargmax(c))
    return int(lags[j]), float(c[j])


def _gpmf_clock(path: Path) -> float | None:
    """UTC (s) of a GoPro video's time zero from its telemetry: the first fix's UTC less the video
    time of the first telemetry packet; None without GPMF GPS."""
    import av

    from curveguard.sources.gps import is_gpmf_stream, read_gopro_mp4

    try:
        trace = read_gopro_mp4(path)
        if trace.utc0 is None:
            return None
        with av.open(str(path)) as container:
            stream = next(s for s in container.streams if s.type == "data" and is_gpmf_stream(s))
            first = next(p for p in container.demux(stream) if p.pts is not None and p.size)
            start = float((first.pts or 0) * (first.time_base or 0))
    except (InputError, StopIteration, av.error.FFmpegError):
        return None
    return trace.utc0.timestamp() - start


def synchronise(videos: list[Path], opts: RigOptions) -> Sync:
    """Offsets of the cameras against camera 0 (see the module docstring): the cameras' clocks (GPMF,
    else creation times) where the footage confirms them or cannot tell, the footage where it
    contradicts them with confidence."""
    from curveguard.sources.video import video_info

    frame_s = 1.0 / opts.rate_hz
    clocks = [_gpmf_clock(v) for v in videos]
    clock_name = "GoPro GPMF timestamps"
    if any(c is None for c in clocks):
        created = [video_info(v).creation_utc for v in videos]
        clocks = [c.timestamp() if c is not None else None for c in created]
        clock_name = "creation times"
    # camera c's video time at reference time τ is τ + offset_c; a camera started later has a
    # later clock at its time zero, hence a negative offset
    known = [c for c in clocks if c is not None]
    from_clock = [known[0] - c for c in known] if len(known) == len(clocks) else None
    energies = [motion_energy(v, max_s=120.0) for v in videos]
    ref, fps = energies[0]
    foot, conf = [0.0], [1.0]
    for path, (e, f) in zip(videos[1:], energies[1:], strict=True):
        if abs(f - fps) > 0.01 * fps:
            raise RigError(
                f"{path}: {f:.2f} fps against {fps:.2f} for camera 0; a rig's cameras must share a frame rate"
            )
        lag, c = lag_by_correlation(ref, e, int(opts.max_lag_s * fps))
        foot.append(lag / fps)
        conf.append(c)
    strong = [c >= 0.3 for c in conf]
    if from_clock is not None:
        agree = all(abs(a - b) <= frame_s or not s for a, b, s in zip(from_clock, foot, strong, strict=True))
        if agree:
            return Sync(
                tuple(from_clock),
                tuple(conf),
                f"{clock_name}" + (", confirmed by the footage" if all(strong) else ""),
            )
    if not all(strong):
        names = ", ".join(
            f"camera {i} ({videos[i].name}, correlation {conf[i]:.2f})" for i, s in enumerate(strong) if not s
        )
        raise RigError(
            f"cannot align {names} within a frame at {opts.rate_hz:g} Hz: "
            "too little shared motion and no clock to go by"
        )
    return Sync(tuple(foot), tuple(conf), "motion energy cross-correlation")


def _load_done(path: Path) -> dict[int, list[RigRow]]:
    """The rows an earlier run recorded in ``rows.jsonl``, by frame (none where there is no file)."""
    done: dict[int, list[RigRow]] = {}
    if path.is_file():
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            try:
                data = json.loads(line)
            except json.JSONDecodeError:
                break  # a line cut by an interruption: the frame is done again
            try:
                row = RigRow.from_dict(data)
            except (KeyError, TypeError, ValueError):
                raise RigError(
                    f"{path}: line {n} is not a row of this converter; remove the file to start over"
                ) from None
            done.setdefault(row.frame, []).append(row)
    return done


def write_rig_dataset(
    videos: list[Path],
    offsets_m: list[float],
    out_dir: str | Path,
    opts: RigOptions = RigOptions(),
    *,
    gps: Path | None = None,
    gps_offset_s: float = 0.0,
    progress: bool = True,
    stop_after: int | None = None,
) -> RigSummary:
    """Synchronise, extract and write the dataset (resumable) into ``out_dir``: ``images/``,
    ``sync.json``, ``rows.jsonl`` and, last, ``manifest.parquet``. ``offsets_m``: each camera's
    offset from the lane centre, m, positive right; ``gps`` (for ``opts.min_speed_mps``) is on
    camera 0's video time plus ``gps_offset_s``, s. ``stop_after`` (frames) simulates an
    interruption, for tests."""
    from rich.progress import Progress

    from curveguard.datasets.manifest import write_manifest
    from curveguard.sources.video import iter_frames, video_info

    if len(videos) != len(offsets_m):
        raise RigError(f"{len(videos)} videos but {len(offsets_m)} offsets; give one offset per camera")
    if opts.image_format not in ("jpg", "png"):
        raise RigError(f"image format must be jpg or png, got {opts.image_format!r}")
    infos = [video_info(v) for v in videos]
    sync = synchronise(videos, opts)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "sync.json") as tmp:
        tmp.write_text(
            json.dumps(
                {
                    "videos": [str(v) for v in videos],
                    "offsets_s": sync.offsets_s,
                    "confidence": sync.confidence,
                    "method": sync.method,
                },
                indent=1,
            )
        )
    t_start = max(-o for o in sync.offsets_s)
    t_end = min(i.duration_s - o for i, o in zip(infos, sync.offsets_s, strict=True))
    n_frames = max(math.floor((t_end - t_start) * opts.rate_hz), 0)
    if n_frames == 0:
        raise RigError("the synchronised videos do not overlap in time")
    speed_at = None
    if gps is not None:
        from curveguard.sources.gps import clean, read_gps

        trace, _ = clean(read_gps(gps))
        speed = trace.speed_mps
        if not np.isfinite(speed).any():
            from curveguard.road.network import local_projection

            x, y = local_projection(float(trace.lon[0]), float(trace.lat[0])).transform(trace.lon, trace.lat)
            speed = np.hypot(np.gradient(x, trace.time_s), np.gradient(y, trace.time_s))

        def speed_at(t: float) -> float:
            return float(np.interp(t + gps_offset_s, trace.time_s, speed))

    log_path = out / "rows.jsonl"
    done = _load_done(log_path)
    gens = [
        iter_frames(v, opts.rate_hz, start_s=max(t_start + o, 0.0))
        for v, o in zip(videos, sync.offsets_s, strict=True)
    ]
    half_frame = [0.5 / i.fps for i in infos]
    written = 0
    with Progress(disable=not progress, transient=True) as bar, open(log_path, "a", encoding="utf-8") as log:
        task = bar.add_task("extracting rig frames", total=n_frames)
        for k in range(n_frames):
            try:
                frames = [next(g) for g in gens]
            except StopIteration:
                break
            t = k / opts.rate_hz
            for cam, ((ft, _), o, hf) in enumerate(zip(frames, sync.offsets_s, half_frame, strict=True)):
                if abs(ft - (t_start + o + t)) > hf + 1e-6:
                    raise RigError(
                        f"{videos[cam].name}: no frame near {t_start + o + t:.3f} s (nearest {ft:.3f} s)"
                    )
            bar.advance(task)
            if k in done and len(done[k]) == len(videos):
                continue
            if speed_at is not None and speed_at(t_start + t) < opts.min_speed_mps:
                continue
            rows: list[RigRow] = []
            for cam, (_, img) in enumerate(frames):
                rel = Path("images") / f"{k:07d}_{cam}.{opts.image_format}"
                pil = Image.fromarray(img)
                if opts.size is not None:
                    pil = pil.resize(opts.size, Image.Resampling.BILINEAR)
                with atomic_path(out / rel) as tmp:
                    pil.save(tmp, format="JPEG" if opts.image_format == "jpg" else "PNG", quality=95)
                rows.append(RigRow(rel.as_posix(), cam, float(offsets_m[cam]), k, t))
            log.write("".join(json.dumps(r.to_dict()) + "\n" for r in rows))
            log.flush()
            done[k] = rows
            written += 1
            if stop_after is not None and written >= stop_after:
                images = sum(len(v) for v in done.values())
                return RigSummary(True, len(done), images, None, sync)
    # Sequences: every sequence_s seconds, and anew after any gap in the kept frames.
    kept = sorted(done)
    seq_of: dict[int, int] = {}
    seq, last_k, seq_start = -1, None, 0.0
    for k in kept:
        t = k / opts.rate_hz
        if last_k is None or k - last_k > 1 or t - seq_start >= opts.sequence_s:
            seq, seq_start = seq + 1, t
        seq_of[k] = seq
        last_k = k
    splits = assign_splits(seq + 1, opts.split, opts.seed) if seq >= 0 else []
    manifest_rows = [
        {**r.to_dict(), "sequence": seq_of[k], "split": splits[seq_of[k]]} for k in kept for r in done[k]
    ]
    if not manifest_rows:
        raise RigError("no frames were kept (all filtered out?)")
    write_manifest(manifest_rows, out / "manifest.parquet")
    return RigSummary(False, len(kept), len(manifest_rows), seq + 1, sync)
