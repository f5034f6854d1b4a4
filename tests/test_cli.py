import itertools
import json

import pytest

from tests.conftest import EXAMPLES
from tests.planning.test_scenario import run_cli


def test_every_command_has_help():
    for args in (
        [],
        ["plan"],
        ["demo"],
        ["sim", "ride"],
        ["sim", "dataset"],
        ["train"],
        ["eval"],
        ["analyze"],
    ):
        res = run_cli(*args, "--help")
        assert res.returncode == 0 and "Usage" in res.stdout


@pytest.mark.slow
def test_demo_runs_end_to_end(tmp_path):
    """The embedded default: a simulated Écrins ride analysed end to end (minutes: a slow test)."""
    res = run_cli("demo", "--out", str(tmp_path), "--seconds", "40")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "analysis" / "report.html").stat().st_size > 50_000
    assert (tmp_path / "analysis" / "overlay.mp4").is_file()
    assert "report:" in res.stdout and "[bold]" not in res.stdout  # styled, not markup shown
    assert not list(tmp_path.rglob("*.tmp*"))  # nothing half-written left behind


def test_unknown_solver_is_one_line():
    res = run_cli("plan", "--scenario", str(EXAMPLES / "case_study_80kmh.json"), "--solver", "snopt")
    assert res.returncode != 0 and res.stderr.strip().startswith("curveguard: error: unknown solver")


def test_profile_writes_the_contract_csv(tmp_path):
    from tests.conftest import DATA

    out, png = tmp_path / "route[night].csv", tmp_path / "route.png"  # brackets: no rich markup
    res = run_cli(
        "profile",
        "--map",
        str(DATA / "monaco.osm.pbf"),
        "--via",
        "43.7398,7.4290",
        "--via",
        "43.7411,7.4288",
        "--out",
        str(out),
        "--plot",
        str(png),
    )
    assert res.returncode == 0, res.stderr
    lines = out.read_text().splitlines()
    assert lines[0] == "s,lat,lon,curvature,grade,width,speed_limit,way_id"
    rows = [line.split(",") for line in lines[1:]]
    assert len(rows) > 500
    s = [float(r[0]) for r in rows]
    assert s[0] == 0.0 and all(b - a == 1.0 for a, b in itertools.pairwise(s))
    assert max(abs(float(r[3])) for r in rows) > 0.05  # the hairpin
    assert {round(float(r[6]) * 3.6) for r in rows} == {50}
    said = " ".join(res.stdout.split())  # as printed, wrapped to the terminal
    assert "grade from flat" in said
    assert "smoothed for 0." in said and "m of node noise;" in said  # Monaco: read from the route
    assert said.endswith("route[night].csv")
    assert png.stat().st_size > 10_000


def test_profile_errors_are_one_line(tmp_path):
    from tests.conftest import DATA, write_osm_xml

    monaco = str(DATA / "monaco.osm.pbf")
    no_roads = write_osm_xml(
        tmp_path / "paths.osm", [({"highway": "footway"}, [1, 2])], {1: (7.0, 45.0), 2: (7.001, 45.0)}
    )
    cases = [
        (["--map", monaco, "--via", "43.74", "--via", "43.74,7.43"], "LAT,LON"),
        (["--map", monaco, "--via", "43.0,7.0", "--via", "43.74,7.43"], "from the nearest drivable road"),
        (["--map", str(tmp_path / "none.osm.pbf"), "--via", "43.7,7.4", "--via", "43.74,7.43"], "not found"),
        (["--map", str(no_roads), "--via", "45.0,7.0", "--via", "45.0,7.001"], "no drivable roads"),
        (["--map", monaco, "--via", "43.7398,7.4290"], "at least two via points"),
    ]
    for args, needle in cases:
        res = run_cli("profile", *args, "--out", str(tmp_path / "x.csv"))
        assert res.returncode == 2, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], res.stderr
    assert not (tmp_path / "x.csv").exists()


def test_match_writes_the_contract_files(tmp_path):
    import csv

    import numpy as np

    from curveguard.road.osm import read_osm
    from curveguard.sim.traces import drive, random_route
    from tests.conftest import DATA

    net = read_osm(DATA / "monaco.osm.pbf")
    rng = np.random.default_rng(11)
    sim = drive(net, random_route(net, rng, 1000, 2000), rng, sigma_m=4)
    gpx = tmp_path / "ride.csv"
    gpx.write_text(
        "time,lat,lon\n"
        + "".join(
            f"{t},{a:.7f},{b:.7f}\n"
            for t, a, b in zip(sim.trace.time_s, sim.trace.lat, sim.trace.lon, strict=True)
        )
    )
    bad = tmp_path / "broken.gpx"
    bad.write_text("<gpx><trk>")
    out = tmp_path / "out"
    res = run_cli("match", "--map", str(DATA / "monaco.osm.pbf"), str(gpx), str(bad), "--out", str(out))
    assert res.returncode == 2  # one trace failed: said, and the other one still written
    assert res.stderr.strip().splitlines() == [
        line for line in res.stderr.strip().splitlines() if "broken.gpx" in line
    ]

    def read(name):
        with (out / name).open() as fh:
            return list(csv.DictReader(fh))

    rows = read("ride.csv")
    assert list(rows[0]) == ["point_index", "way_id", "from_node", "to_node", "lat", "lon"]
    assert len(rows) == len(sim.trace)
    ways = {w.way_id for w in net.ways}
    assert all(int(r["way_id"]) in ways for r in rows if r["way_id"])
    route = read("ride.route.csv")
    assert list(route[0]) == ["way_id", "from_node", "to_node"]
    assert all(a["to_node"] == b["from_node"] for a, b in itertools.pairwise(route))  # a connected path
    geo = json.loads((out / "ride.geojson").read_text())
    assert {f["properties"]["kind"] for f in geo["features"]} == {"fix", "matched", "route"}
    summary = read("summary.csv")
    assert [(r["trace"], r["status"]) for r in summary] == [("ride.csv", "ok"), ("broken.gpx", "failed")]


def test_profile_along_a_gps_track_takes_its_altitude(tmp_path):
    import csv

    import numpy as np

    from curveguard.road.osm import read_osm
    from curveguard.sim.traces import drive, random_route
    from tests.conftest import DATA

    net = read_osm(DATA / "monaco.osm.pbf")
    rng = np.random.default_rng(11)
    sim = drive(net, random_route(net, rng, 1500, 2500), rng, sigma_m=4)
    # a steady 5 % climb at 12 m/s, heights with 3 m of GPS scatter
    ele = 100 + 0.05 * 12 * sim.trace.time_s + rng.normal(0, 3, len(sim.trace))
    track = tmp_path / "climb.csv"
    rows = zip(sim.trace.time_s, sim.trace.lat, sim.trace.lon, ele, strict=True)
    track.write_text("time,lat,lon,ele\n" + "".join(f"{t},{a:.7f},{b:.7f},{z:.1f}\n" for t, a, b, z in rows))
    out = tmp_path / "p.csv"
    res = run_cli("profile", "--map", str(DATA / "monaco.osm.pbf"), "--gps", str(track), "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "grade from gps" in " ".join(res.stdout.split())  # as printed, wrapped to the terminal
    with out.open() as fh:
        grade = np.array([float(r["grade"]) for r in csv.DictReader(fh)])
    assert np.median(grade) == pytest.approx(0.05, abs=0.005)
    both = run_cli(
        "profile",
        "--map",
        str(DATA / "monaco.osm.pbf"),
        "--gps",
        str(track),
        "--via",
        "43.74,7.42",
        "--out",
        str(out),
    )
    assert both.returncode == 2 and "one of the two" in both.stderr


def test_sim_ride_rejects_a_late_brake_share_out_of_range(tmp_path):
    res = run_cli("sim", "ride", "--out", str(tmp_path / "ride"), "--late-brake-share", "1.5", "--no-video")
    assert res.returncode != 0
    assert res.stderr.strip().startswith("curveguard: error:") and "late_brake_share" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "ride").exists()


def test_sim_ride_writes_an_accelerometer_unless_told_not_to(tmp_path):
    for flags, has_imu in (((), True), (("--no-imu",), False)):
        out = tmp_path / f"ride{len(flags)}"
        res = run_cli("sim", "ride", "--out", str(out), "--seconds", "5", "--no-video", *flags)
        assert res.returncode == 0, res.stderr
        assert (out / "imu.csv").is_file() == has_imu
        assert ("imu_mount_pitch_deg" in (out / "ride.toml").read_text()) == has_imu
