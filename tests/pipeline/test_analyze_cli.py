"""``curveguard sim ride`` → ``curveguard analyze``: a short simulated ride analysed through the CLI
with the shipped models (video decoding, LNet/RNet, matching, profile, planning, outputs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from tests.browser import offline_page
from tests.planning.test_scenario import run_cli


@pytest.fixture(scope="module")
def ride(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cli_ride")
    args = ["--seconds", "8", "--width", "320", "--height", "180", "--fps", "10", "--seed", "3"]
    res = run_cli("sim", "ride", "--out", str(out), *args)
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="module")
def analysed(ride: Path) -> Path:
    out = ride / "analysis"
    res = run_cli("analyze", str(ride), "--map", str(ride / "map.osm"), "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


def test_analyze_writes_the_timeline_and_report(ride: Path, analysed: Path) -> None:
    out = analysed
    table = pq.read_table(out / "timeline.parquet").to_pydict()
    for column in ("time", "lat", "lon", "s", "way_id", "curvature", "grade", "lane_width", "speed_limit",
                   "speed", "lane_offset", "roll", "level", "jerk_now", "status"):  # fmt: skip
        assert column in table
    assert len(table["time"]) == 80
    assert set(table["level"]) <= {"safe", "caution", "danger", "unknown"}
    assert "between plans" in set(table["status"])  # planned at 5 Hz, frames at 10 Hz
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    # The shipped RNet reads the rendered frames (its accuracy is measured by `curveguard eval`; one
    # short ride, whose road may have no edge line, says little about LNet's).
    t = np.asarray(table["time"])
    roll_true = np.interp(t, truth["time"], truth["roll"])
    assert np.median(np.abs(np.asarray(table["roll"]) - roll_true)) < np.radians(5.0)
    assert np.isfinite(table["lane_offset"]).all() and np.abs(table["lane_offset"]).max() < 2.0
    s = np.asarray(table["s"])
    ok = np.asarray(table["gps_valid"])
    assert ok[-40:].all() and np.all(np.diff(s[ok]) > -1.0)
    assert (out / "report.html").stat().st_size > 20_000
    html = (out / "report.html").read_text()
    assert "accelerometer: imu.csv" in html  # the simulated ride has one
    # 6 nodes on its route, too few to read their noise: that of the map's longer ways (drawn with
    # 0.25 m) instead of the 0.5 m assumed
    said = html.split("curvature smoothed for ")[1]
    assert 0.1 <= float(said.split()[0]) <= 0.4
    assert said.split(")")[0].endswith("(read from the ways around the route, too short to tell its own")
    assert "video–GPS offset +0.00 s (ride.toml)" in html
    assert (out / "overlay.mp4").stat().st_size > 10_000
    assert (out / "timeline.csv").read_text().startswith('"time"')


def test_the_report_shows_offline_in_a_real_browser(analysed: Path) -> None:
    with offline_page() as (page, requests, errors):
        page.goto((analysed / "report.html").as_uri())
        page.wait_for_load_state("load")
        assert page.title() == "curveguard ride report"
        assert page.locator("h1").inner_text() == "curveguard ride report"
        sizes = page.eval_on_selector_all("img", "els => els.map(e => [e.complete, e.naturalWidth])")
        assert len(sizes) >= 2 and all(done and width > 100 for done, width in sizes)  # figures decode
        warned = (analysed / "warnings.csv").read_text().strip().splitlines()[1:]
        rows = page.locator("tr.danger, tr.caution").count()
        assert rows == len(warned) or (not warned and "No warnings" in page.content())
    assert requests == [] and errors == []  # nothing fetched from anywhere, no script errors


def test_analyze_refuses_an_empty_video_in_one_line(ride: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "video.mp4").write_bytes(b"")
    (bad / "ride.gpx").write_bytes((ride / "ride.gpx").read_bytes())
    res = run_cli("analyze", str(bad), "--map", str(ride / "map.osm"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("curveguard: error:") and "video" in lines[0]
    assert not (bad / "analysis").exists()


def test_analyze_refuses_a_corrupt_accelerometer_file_in_one_line(ride: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad_imu"
    bad.mkdir()
    for name in ("video.mp4", "ride.gpx", "ride.toml"):
        (bad / name).write_bytes((ride / name).read_bytes())
    (bad / "imu.csv").write_text("time,ax\n0.00,0.1\n0.01,fast\n")
    res = run_cli("analyze", str(bad), "--map", str(ride / "map.osm"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "imu.csv: line 3" in lines[0]
    assert not (bad / "analysis").exists()


@pytest.mark.parametrize("option", [("--plan-hz", "20"), ("--act-within-s", "-1")])
def test_analyze_refuses_an_option_out_of_range_in_one_line(
    ride: Path, tmp_path: Path, option: tuple[str, str]
) -> None:
    out = tmp_path / "out"
    res = run_cli("analyze", str(ride), "--map", str(ride / "map.osm"), "--out", str(out), *option)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and option[0] in lines[0]
    assert not out.exists()


def test_a_ride_without_a_camera_is_analysed_from_its_gps_and_lean_logger(tmp_path: Path) -> None:
    ride = tmp_path / "ride"
    res = run_cli("sim", "ride", "--out", str(ride), "--seconds", "20", "--seed", "5", "--no-video")
    assert res.returncode == 0, res.stderr
    assert not any(ride.glob("*.mp4")) and "roll_deg" in (ride / "imu.csv").read_text().splitlines()[0]
    out = ride / "analysis"
    res = run_cli("analyze", str(ride), "--map", str(ride / "map.osm"), "--out", str(out))
    assert res.returncode == 0, res.stderr
    table = pq.read_table(out / "timeline.parquet").to_pydict()
    assert len(table["time"]) >= 190  # 10 Hz over the GPS file's span
    assert set(table["lean_source"]) == {"imu.csv roll_deg"}
    assert set(table["lane_source"]) == {"lane centre (no camera)"}
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    t = np.asarray(table["time"])
    roll_true = np.interp(t, truth["time"], truth["roll"])
    assert np.median(np.abs(np.asarray(table["roll"]) - roll_true)) < np.radians(2.0)
    utc = table["utc"]
    assert utc[0] is not None and (utc[-1] - utc[0]).total_seconds() == pytest.approx(t[-1] - t[0], abs=0.01)
    assert not (out / "overlay.mp4").exists()
    html = (out / "report.html").read_text()
    assert "Lean from imu.csv roll_deg; lane position from lane centre (no camera)." in html


def test_a_camera_less_ride_warns_as_the_oracle_lean_at_the_lane_centre_does(tmp_path: Path) -> None:
    """The same simulated camera-less ride analysed twice: with its logger's lean (1° of noise) and
    with the true lean in its place (the oracle perception at the lane centre). The levels agree."""
    ride = tmp_path / "ride"
    args = ["--seconds", "40", "--seed", "1", "--danger-share", "1", "--no-video"]
    res = run_cli("sim", "ride", "--out", str(ride), *args)
    assert res.returncode == 0, res.stderr
    oracle = tmp_path / "oracle"
    oracle.mkdir()
    for f in ride.iterdir():
        if f.is_file() and f.name != "imu.csv":
            (oracle / f.name).write_bytes(f.read_bytes())
    lines = (ride / "imu.csv").read_text().splitlines()
    col = lines[0].split(",").index("roll_deg")
    truth = pq.read_table(ride / "truth.parquet", columns=["time", "roll"]).to_pydict()
    rows = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        cells[col] = f"{np.degrees(np.interp(float(cells[0]), truth['time'], truth['roll'])):.4f}"
        rows.append(",".join(cells))
    (oracle / "imu.csv").write_text("\n".join(rows) + "\n")
    levels = []
    for folder in (ride, oracle):
        res = run_cli("analyze", str(folder), "--map", str(folder / "map.osm"), "--out", str(folder / "a"))
        assert res.returncode == 0, res.stderr
        levels.append(np.asarray(pq.read_table(folder / "a" / "timeline.parquet").to_pydict()["level"]))
    assert levels[0].size == levels[1].size
    assert (levels[0] == levels[1]).mean() >= 0.95
    assert "danger" in set(levels[1])  # there was something to warn
