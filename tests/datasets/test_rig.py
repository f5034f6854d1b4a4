"""Rig videos rendered by the simulator with known time offsets between the cameras: the offsets are
recovered within a frame, each manifest row is the image of the right instant, the splits share no
sequence, and an interrupted run resumes to the same result."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from curveguard.datasets.manifest import read_manifest
from curveguard.datasets.rig import RigOptions, lag_by_correlation, synchronise, write_rig_dataset
from curveguard.errors import RigError
from curveguard.params import Camera
from curveguard.perception.camera import lean_pose
from curveguard.sim.render import render
from curveguard.sim.roads import random_road
from curveguard.sim.scene import RoadScene, make_world, random_style

FPS = 30
STARTS = (0, 7, -12)  # global frame at which each camera's video begins
N = 150


def _write(path: Path, frames: list[np.ndarray]) -> None:
    import av

    with av.open(str(path), mode="w", format="mp4") as c:
        st = c.add_stream("libx264", rate=FPS)
        st.width, st.height, st.pix_fmt = frames[0].shape[1], frames[0].shape[0], "yuv420p"
        st.options = {"crf": "12", "preset": "veryfast"}
        for f in frames:
            for p in st.encode(__import__("av").VideoFrame.from_ndarray(f, format="rgb24")):
                c.mux(p)
        for p in st.encode(None):
            c.mux(p)


@pytest.fixture(scope="module")
def rig(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[Path], dict[tuple[int, int], np.ndarray]]:
    out = tmp_path_factory.mktemp("rig_videos")
    rng = np.random.default_rng(5)
    scene = RoadScene.from_profile(random_road(800.0, seed=8))
    world = make_world(scene, random_style(rng), rng)
    cam = Camera(width_px=96, height_px=54, hfov_rad=math.radians(100))
    g_lo, g_hi = min(STARTS), max(STARTS) + N
    shake = np.radians(1.5) * rng.standard_normal(g_hi - g_lo)  # the rig shakes as one
    rendered: dict[tuple[int, int], np.ndarray] = {}
    videos = []
    for c, start in enumerate(STARTS):
        frames = []
        for g in range(start, start + N):
            s = 50.0 + 0.6 * g + 0.1 * g * math.sin(g / 9)
            x, y = scene.point(s, 1.75 + 0.3 * (c - 1))
            pose = lean_pose(
                (float(x), float(y)),
                float(scene.heading_at(s)),
                0.0,
                cam,
                pitch_offset_rad=float(shake[g - g_lo]),
            )
            img = render(world, cam, pose, np.random.default_rng([g + 100, c]), s_cam_m=s)
            rendered[(c, g)] = img
            frames.append(img)
        path = out / f"cam{c}.mp4"
        _write(path, frames)
        videos.append(path)
    return videos, rendered


def test_offsets_are_recovered_within_a_frame(rig: tuple[list[Path], dict]) -> None:
    videos, _ = rig
    sync = synchronise(videos, RigOptions(rate_hz=10.0))
    assert sync.method == "motion energy cross-correlation"
    expected = [-s / FPS for s in STARTS]
    assert sync.offsets_s == pytest.approx(expected, abs=0.5 / FPS)
    assert min(sync.confidence) > 0.5


def test_rows_show_the_right_instant_and_splits_share_no_sequence(
    rig: tuple[list[Path], dict], tmp_path: Path
) -> None:
    videos, rendered = rig
    opts = RigOptions(rate_hz=10.0, sequence_s=1.0, split=(0.5, 0.25, 0.25))
    summary = write_rig_dataset(videos, [-0.3, 0.0, 0.3], tmp_path, opts, progress=False)
    m = read_manifest(tmp_path)
    assert len(m) == 3 * summary.frames == summary.images
    t_start = max(s / FPS for s in STARTS)  # reference time zero is camera 0's video start
    for i in range(0, len(m), 5):
        cam = int(m.camera[i])
        g_expected = round((t_start + m.time[i]) * FPS)
        img = np.asarray(Image.open(m.image_path(i)), dtype=np.float64)
        errors = {
            g: np.abs(img - rendered[(cam, g)]).mean()
            for g in range(g_expected - 2, g_expected + 3)
            if (cam, g) in rendered
        }
        assert min(errors, key=errors.get) == g_expected
    owners: dict[int, set[str]] = {}
    for seq, split in zip(m.sequence.tolist(), m.split.tolist(), strict=True):
        owners.setdefault(seq, set()).add(split)
    assert all(len(v) == 1 for v in owners.values())


def test_an_interrupted_run_resumes_to_the_same_result(rig: tuple[list[Path], dict], tmp_path: Path) -> None:
    videos, _ = rig
    opts = RigOptions(rate_hz=10.0, sequence_s=2.0)
    whole = write_rig_dataset(videos, [-0.3, 0.0, 0.3], tmp_path / "whole", opts, progress=False)
    part = write_rig_dataset(videos, [-0.3, 0.0, 0.3], tmp_path / "part", opts, progress=False, stop_after=6)
    assert part.interrupted and part.sequences is None and (part.frames, part.images) == (6, 18)
    assert not (tmp_path / "part" / "manifest.parquet").exists()
    write_rig_dataset(videos, [-0.3, 0.0, 0.3], tmp_path / "part", opts, progress=False)
    a, b = read_manifest(tmp_path / "whole"), read_manifest(tmp_path / "part")
    assert a.path.tolist() == b.path.tolist() and a.split.tolist() == b.split.tolist()
    assert not whole.interrupted and whole.frames == len(set(b.frame.tolist()))
    lines = (tmp_path / "part" / "rows.jsonl").read_text().splitlines()
    assert len(lines) == len(set(lines))  # no frame written twice
    first = json.loads(lines[0])
    assert list(first) == ["path", "camera", "offset_m", "frame", "time"]
    assert (first["camera"], first["offset_m"], first["frame"], first["time"]) == (0, -0.3, 0, 0.0)
    (tmp_path / "part" / "rows.jsonl").write_text('{"frame": 3}\n')
    with pytest.raises(RigError, match="line 1 is not a row"):
        write_rig_dataset(videos, [-0.3, 0.0, 0.3], tmp_path / "part", opts, progress=False)


def test_unalignable_or_mismatched_input_is_refused(rig: tuple[list[Path], dict], tmp_path: Path) -> None:
    videos, _ = rig
    with pytest.raises(RigError, match="one offset per camera"):
        write_rig_dataset(videos, [0.0], tmp_path, progress=False)
    assert lag_by_correlation(np.ones(100), np.ones(100), 5)[1] < 0.3  # nothing moves: no confidence
