"""Many rides at once from the command line: a folder of a ride folder, a bare GPX file (a ride
without a camera) and a broken GPX file, each a task on Dask; the table, the season page (in a real
headless browser), the broken file reported in one line, and a rerun that redoes nothing."""

from __future__ import annotations

import csv
import os
import shutil
from pathlib import Path

import pytest

from curveguard.errors import RideError
from curveguard.sources.ride import find_rides
from tests.browser import offline_page
from tests.planning.test_scenario import run_cli

ECRINS = Path(__file__).resolve().parents[2] / "src" / "curveguard" / "data" / "ecrins" / "roads.geojson"


@pytest.fixture(scope="module")
def season(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, object]:
    root = tmp_path_factory.mktemp("season")
    rides = root / "rides"
    ride = rides / "morning"
    args = ["--seconds", "20", "--seed", "2", "--map", str(ECRINS), "--no-video"]
    res = run_cli("sim", "ride", "--out", str(ride), *args)
    assert res.returncode == 0, res.stderr
    shutil.copy(ride / "ride.gpx", rides / "evening.gpx")
    (rides / "broken.gpx").write_text("<gpx>not closed")
    out = root / "out"
    res = run_cli("analyze", str(rides), "--map", str(ECRINS), "--out", str(out), "--workers", "1")
    return rides, out, res


def test_each_ride_is_analysed_and_the_broken_one_reported_in_one_line(season) -> None:
    _, out, res = season
    assert res.returncode == 2  # the batch failed in part: said, and its outputs kept
    errors = [line for line in res.stderr.splitlines() if line.strip()]
    assert any(line.startswith("broken: failed: ") and "broken.gpx" in line for line in errors)
    assert errors[-1] == "curveguard: error: 1 of 3 rides failed: broken"
    for name in ("morning", "evening"):
        assert {"timeline.parquet", "warnings.csv", "report.html", "ride.json"} <= {
            p.name for p in (out / name).iterdir()
        }
    rows = {r["ride"]: r for r in csv.DictReader((out / "summary.csv").read_text().splitlines())}
    assert set(rows) == {"morning", "evening", "broken"}
    assert rows["broken"]["status"] == "failed" and "not a readable GPX file" in rows["broken"]["error"]
    for name in ("morning", "evening"):
        r = rows[name]
        assert r["status"] == "ok" and r["start_utc"].endswith("Z")
        assert 0.15 < float(r["km"]) < 0.6 and float(r["minutes"]) == pytest.approx(20 / 60, abs=0.05)
        assert int(r["curves"]) >= 1 and 0.0 < float(r["fastest_ratio"]) < 2.0


def test_a_rerun_redoes_only_what_is_missing(season) -> None:
    rides, out, _ = season
    before = (out / "morning" / "ride.json").stat().st_mtime_ns
    res = run_cli("analyze", str(rides), "--map", str(ECRINS), "--out", str(out), "--workers", "1")
    assert res.returncode == 2
    assert "morning: done earlier" in res.stdout and "evening: done earlier" in res.stdout
    assert (out / "morning" / "ride.json").stat().st_mtime_ns == before
    # a ride's file changed since: that ride, and that ride alone, is analysed again
    gpx = rides / "evening.gpx"
    os.utime(gpx, ns=(gpx.stat().st_atime_ns, gpx.stat().st_mtime_ns + 10**9))
    res = run_cli("analyze", str(rides), "--map", str(ECRINS), "--out", str(out), "--workers", "1")
    assert "evening: analysed" in res.stdout and "morning: done earlier" in res.stdout


def test_the_season_page_opens_offline_with_its_table_figures_and_curves(season) -> None:
    _, out, _ = season
    with offline_page() as (page, requests, errors):
        page.goto((out / "season.html").as_uri())
        assert page.title() == "curveguard season"
        assert page.locator("table").nth(0).locator("tr").count() == 4  # header and three rides
        widths = page.eval_on_selector_all("img", "els => els.map(e => e.naturalWidth)")
        assert len(widths) == 2 and min(widths) > 100  # the g-g envelope and the map, drawn
        assert "failed" in page.locator("table").nth(0).inner_text()
        assert page.locator("table").nth(1).locator("tr").count() >= 2
        assert requests == [] and errors == []


def test_find_rides_names_each_ride_once(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "ride.gpx").write_text("<gpx/>")
    (tmp_path / "a" / "imu.csv").write_text("time,ax\n")
    (tmp_path / "a.gpx").write_text("<gpx/>")  # the same name as the folder: made unique
    (tmp_path / "b.fit").write_bytes(b"")
    (tmp_path / "summary.csv").write_text("ride\n")  # an earlier batch's table is no ride
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "x.gpx").write_text("<gpx/>")  # the output folder, left out
    (tmp_path / "notes").mkdir()  # a folder without a ride
    found = find_rides([tmp_path], skip=tmp_path / "out")
    assert found == {"a": tmp_path / "a", "a-2": tmp_path / "a.gpx", "b": tmp_path / "b.fit"}
    assert find_rides([tmp_path / "a.gpx"]) == {"a": tmp_path / "a.gpx"}
    assert find_rides([tmp_path / "a", tmp_path / "a"]) == {"a": tmp_path / "a"}  # named twice: once
    (tmp_path / "two").mkdir()  # two tracks beside a ride.toml: one ride folder, whose analysis says so
    for name in ("x.gpx", "y.gpx", "ride.toml"):
        (tmp_path / "two" / name).write_text("")
    assert find_rides([tmp_path / "two"]) == {"two": tmp_path / "two"}
    with pytest.raises(RideError, match="no ride"):
        find_rides([tmp_path / "notes"])
    with pytest.raises(RideError, match="not found"):
        find_rides([tmp_path / "missing"])


def test_several_rides_need_an_output_folder(tmp_path: Path) -> None:
    res = run_cli("analyze", str(tmp_path), str(tmp_path), "--map", str(ECRINS))
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        "curveguard: error: several rides: give --out, the folder for their analyses"
    ]


def test_a_real_track_off_the_map_is_said_in_one_line_with_both_boxes(tmp_path: Path) -> None:
    data = Path(__file__).resolve().parents[1] / "data"
    gpx, monaco = data / "gps" / "around-visnjan-with-car.gpx", data / "monaco.osm.pbf"
    res = run_cli("analyze", str(gpx), "--map", str(monaco), "--out", str(tmp_path / "a"))
    assert res.returncode == 2
    (line,) = res.stderr.strip().splitlines()
    assert "no fix lies within 50 m of a drivable road of the map" in line
    assert "the track spans lat 45.2725…45.2809, lon 13.7115…13.7224" in line
    assert "the map's roads lat 43.72" in line
    assert not (tmp_path / "a" / "timeline.parquet").exists()
