"""The video–GPS offset read from the ride: the GPS track's lean against the simulated rider's
roll, and against the shipped RNet's roll of a rendered video; and the rides that cannot tell it."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from curveguard.errors import InputError
from curveguard.pipeline.align import (
    best_offset,
    offset_from_roll,
    on_grid,
    trace_lean_rad,
    track_lean_rad,
    video_roll_rad,
)
from curveguard.sim.ride import RideOptions, write_ride
from curveguard.sources.gps import clean, read_gps
from tests.conftest import video_camera


@pytest.fixture(scope="module")
def gps_ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two simulated minutes on a country road: GPS at 1 Hz with its noise, no video."""
    out = tmp_path_factory.mktemp("align_ride")
    write_ride(out, RideOptions(seconds=120.0, video=False, dropouts_per_min=0.0), 7, progress=False)
    return out


def test_the_track_asks_for_the_lean_of_a_steady_turn() -> None:
    # a right-hand circle of radius 80 m at 20 m/s, a fix a second: atan(20²/(80·9.81)) = 27°
    t = np.arange(0.0, 60.0)
    w = 20.0 / 80.0
    grid, lean = track_lean_rad(t, 80 * np.sin(w * t), 80 * np.cos(w * t))
    assert grid[1] - grid[0] == pytest.approx(0.1)
    inner = lean[50:-50]
    assert np.degrees(np.median(inner)) == pytest.approx(np.degrees(np.arctan(400 / (80 * 9.81))), abs=1.0)
    # slower than 3 m/s, and inside a gap of more than 3 s: no lean
    _, slow = track_lean_rad(t, 2.0 * t, np.zeros_like(t))
    assert np.isnan(slow).all()
    gappy = np.r_[t[:20], t[30:]]
    g2, l2 = track_lean_rad(gappy, 80 * np.sin(w * gappy), 80 * np.cos(w * gappy))
    assert np.isnan(l2[(g2 > 20.5) & (g2 < 28.5)]).all() and np.isfinite(l2[g2 < 18]).all()


@pytest.mark.parametrize("shift_s", [0.0, 7.3, -12.0])
def test_the_riders_roll_gives_the_offset_of_the_clocks(gps_ride: Path, shift_s: float) -> None:
    # the rider's true roll, noisy as RNet's (2.5°), at 2 Hz, from a video that starts shift_s
    # after the GPS's first fix (shift_s < 0: the GPS's first fixes lost)
    trace, _ = clean(read_gps(gps_ride / "ride.gpx"))
    truth = pq.read_table(gps_ride / "truth.parquet").to_pydict()
    t, roll = np.asarray(truth["time"]), np.asarray(truth["roll"])
    rng = np.random.default_rng(1)
    noisy = roll + rng.normal(0.0, np.radians(2.5), roll.size)
    if shift_s >= 0:
        video = on_grid(t[t >= shift_s][::5] - shift_s, noisy[t >= shift_s][::5])
        lean = trace_lean_rad(trace)
    else:
        video = on_grid(t[::5], noisy[::5])
        late = trace.take(trace.time_s >= -shift_s)
        lean = trace_lean_rad(replace(late, time_s=late.time_s + shift_s))
    est = best_offset(video, lean)
    assert est.trusted, est.why_not
    assert est.offset_s == pytest.approx(shift_s, abs=0.4)
    assert est.correlation > 0.8 and est.overlap_s > 90.0


def test_the_shipped_rnet_on_rendered_frames_gives_the_offset(video_ride: Path) -> None:
    from curveguard.perception.infer import Perception

    ride = video_ride
    trace, _ = clean(read_gps(ride / "ride.gpx"))
    est = offset_from_roll(ride / "video.mp4", Perception.from_files(), trace)
    assert est.trusted, est.why_not
    assert est.offset_s == pytest.approx(0.0, abs=0.5)  # the simulated clocks agree
    # searched around the creation times' offset: none within reach of 2 minutes … 5 min away
    with pytest.raises(InputError, match="cannot overlap"):
        offset_from_roll(ride / "video.mp4", Perception.from_files(), trace, around_s=300.0)
    # a long video is read for its first minutes only
    first = video_roll_rad(ride / "video.mp4", Perception.from_files(), max_s=10.0)
    assert 90 <= first.size <= 101


def test_a_straight_ride_or_evenly_spaced_curves_cannot_tell() -> None:
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 200.0)
    x, y = 20.0 * t, rng.normal(0.0, 1.0, t.size)  # a straight, with GPS noise
    _, lean = track_lean_rad(t, x, y)
    straight = best_offset(rng.normal(0.0, 0.04, 1500), on_grid(np.arange(lean.size) * 0.1, lean))
    assert not straight.trusted and "turns too little" in straight.why_not
    # a weave of 10 s period (more than PEAK_APART_S): every period fits as well
    grid = np.arange(0.0, 200.0, 0.1)
    weave = 0.3 * np.sin(2 * np.pi * grid / 10.0)
    same = best_offset(weave[30:1500] + rng.normal(0.0, 0.02, 1470), weave)
    assert not same.trusted and "two offsets fit" in same.why_not


def test_analyze_reads_the_offset_from_the_roll_where_the_files_do_not_say(
    video_ride: Path, tmp_path: Path
) -> None:
    import gpxpy

    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride

    # the GPS logger's first fix 5 s after the camera began filming, and no offset in ride.toml:
    # GPS time (from its first fix) = video time − 5 s
    folder = tmp_path / "no_offset"
    folder.mkdir()
    for name in ("video.mp4", "imu.csv", "map.osm"):
        (folder / name).write_bytes((video_ride / name).read_bytes())
    gpx = gpxpy.parse((video_ride / "ride.gpx").read_text())
    points = gpx.tracks[0].segments[0].points
    start = points[0].time
    gpx.tracks[0].segments[0].points = [q for q in points if (q.time - start).total_seconds() >= 5.0]
    (folder / "ride.gpx").write_text(gpx.to_xml(version="1.0"))
    toml = (video_ride / "ride.toml").read_text()
    (folder / "ride.toml").write_text(toml.replace("offset_s = 0.0", ""))
    analysis = analyze_ride(folder, folder / "map.osm", options=AnalyzeOptions(overlay=False), progress=False)
    said = next(n for n in analysis.notes if n.startswith("video–GPS offset"))
    assert "read from the camera's roll against the GPS track's lean" in said
    # within the estimator's measured bound: no trusted estimate more than 1 s off (BENCHMARKS.md,
    # "Video–GPS offset"; RNet on rendered frames is off by up to 0.86 s there)
    assert float(said.split()[2]) == pytest.approx(-5.0, abs=1.0)
    assert analysis.timings_s["alignment"] > 0
    # so the frames are placed where the bike was: within metres of the truth, not 5 s (100 m) off
    truth = pq.read_table(video_ride / "truth.parquet").to_pydict()
    tl = analysis.timeline()
    ok = tl["gps_valid"].astype(bool)
    lat = np.interp(tl["time"][ok], truth["time"], truth["lat"])
    lon = np.interp(tl["time"][ok], truth["time"], truth["lon"])
    north, east = (
        (tl["lat"][ok] - lat) * 111_195.0,
        (tl["lon"][ok] - lon) * 111_195.0 * np.cos(np.radians(lat)),
    )
    metres = np.hypot(north, east)
    assert ok.sum() > 100 and np.median(metres) < 10.0


def test_the_align_command_says_both_offsets(video_ride: Path, tmp_path: Path) -> None:
    from tests.planning.test_scenario import run_cli

    res = run_cli("align", str(video_ride))
    assert res.returncode == 0, res.stderr
    said = " ".join(res.stdout.split())
    assert "the files: GPS time = video time +0.00 s (ride.toml)" in said
    offset = float(said.split("the roll: GPS time = video time ")[1].split()[0])
    assert abs(offset) < 0.5
    assert f"[time] offset_s = {offset:.2f}" in said
    # a clip too short to compare: one line, non-zero
    short = tmp_path / "short"
    short.mkdir()
    write_ride(short, RideOptions(seconds=8.0, fps=4.0, camera=video_camera()), 3, progress=False)
    res = run_cli("align", str(short))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot overlap by 30 s" in lines[0]


def test_a_real_drive_asks_for_a_lean_that_places_a_clip_of_it() -> None:
    # the real car drive in Istria (gpxpy's test file; fixes a second apart, with 34 gaps of 3 to
    # 49 s): the lean its track asks for stays within what a car's turns need, and a video of the
    # drive from 20 s on (its roll that lean with 2° of noise) is placed in time
    trace, _ = clean(
        read_gps(Path(__file__).resolve().parents[1] / "data" / "gps" / "around-visnjan-with-car.gpx")
    )
    lean = trace_lean_rad(trace)
    assert np.nanmax(np.abs(np.degrees(lean))) < 30.0 and np.nanstd(lean) > np.radians(2.3)
    rng = np.random.default_rng(3)
    clip = lean[200:] + rng.normal(0.0, np.radians(2.0), lean.size - 200)
    est = best_offset(clip, lean)
    assert est.trusted, est.why_not
    assert est.offset_s == pytest.approx(20.0, abs=0.2)
