import itertools
import json

from tests.conftest import EXAMPLES
from tests.planning.test_scenario import run_cli


def test_every_command_has_help():
    for args in ([], ["plan"], ["demo"]):
        res = run_cli(*args, "--help")
        assert res.returncode == 0 and "Usage" in res.stdout


def test_demo_writes_its_results(tmp_path):
    res = run_cli("demo", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    for kmh in (80, 100):
        data = json.loads((tmp_path / f"case_study_{kmh}kmh.json").read_text())
        assert data["status"] == "optimal" and data["level"] == "danger"
        assert (tmp_path / f"case_study_{kmh}kmh.png").stat().st_size > 10_000
    assert str(tmp_path) in res.stdout.replace("\n", "")
    assert not list(tmp_path.glob("*.tmp*"))  # nothing half-written left behind


def test_unknown_solver_is_one_line():
    res = run_cli("plan", "--scenario", str(EXAMPLES / "case_study_80kmh.json"), "--solver", "snopt")
    assert res.returncode != 0 and res.stderr.strip().startswith("curveguard: error: unknown solver")


def test_profile_writes_the_contract_csv(tmp_path):
    from tests.conftest import DATA

    out, png = tmp_path / "route.csv", tmp_path / "route.png"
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
    assert "grade from flat" in res.stdout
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
