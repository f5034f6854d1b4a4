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
