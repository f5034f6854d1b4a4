"""The scenario JSON contract (DESIGN §4) through the command line, as other tools use it."""

import json
import subprocess
import sys

import numpy as np
import pytest

from curveguard.errors import ScenarioError
from curveguard.planning.scenario import parse_scenario
from curveguard.sim.roads import case_study
from tests.conftest import EXAMPLES


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "curveguard.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_examples_are_the_embedded_case_study(scenario_80):
    road, state = case_study(80.0)
    r = scenario_80["road"]
    np.testing.assert_allclose(road.curvature, r["curvature"], atol=1e-9)
    np.testing.assert_allclose(road.grade, r["grade"], atol=1e-12)
    np.testing.assert_allclose(road.width_m, r["width"])
    np.testing.assert_allclose(road.speed_limit_mps, r["speed_limit"], atol=1e-9)
    assert state.as_array().tolist() == pytest.approx([scenario_80["state"][k] for k in scenario_80["state"]])


def test_plan_json_has_the_contract_keys(tmp_path):
    png = tmp_path / "plan.png"
    res = run_cli("plan", "--scenario", str(EXAMPLES / "case_study_80kmh.json"), "--json", "--plot", str(png))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)  # stdout holds exactly one JSON object
    for key in (
        "status",
        "objective",
        "jerk_now",
        "jerk_min",
        "level",
        "travel_time",
        "solve_time",
        "iterations",
        "trajectory",
    ):
        assert key in out
    assert out["status"] == "optimal" and out["level"] == "danger"
    traj = out["trajectory"]
    assert len(traj["s"]) == len(traj["speed"]) == 501 and len(traj["jerk_x"]) == 500
    assert traj["jerk_x"][0] == out["jerk_now"]
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_fatrop_keeps_stdout_clean():
    res = run_cli(
        "plan",
        "--scenario",
        str(EXAMPLES / "case_study_80kmh.json"),
        "--json",
        "--solver",
        "fatrop",
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["status"] == "optimal"


def test_the_100kmh_start_is_optimal_and_danger():
    res = run_cli("plan", "--scenario", str(EXAMPLES / "case_study_100kmh.json"), "--json")
    out = json.loads(res.stdout)
    assert out["status"] == "optimal" and out["level"] == "danger"
    assert out["violations"]["speed"] == pytest.approx(100 / 3.6 - 80 / 3.6, abs=1e-3)


def _broken(scenario: dict, path: tuple, value) -> dict:
    data = json.loads(json.dumps(scenario))
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


BAD = {
    "nan": (("road", "curvature", 3), float("nan")),
    "negative width": (("road", "width", 10), -1.0),
    "lengths differ": (("road", "grade"), [0.0] * 7),
    "missing state": (("state",), KeyError),
    "missing speed": (("state", "speed"), KeyError),
    "text in array": (("road", "speed_limit", 0), "fast"),
    "unknown vehicle field": (("vehicle", "wings"), 2),
    "bad option": (("options", "slope"), "yes"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenarios_give_one_clear_line(tmp_path, scenario_80, case):
    path, value = BAD[case]
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(_broken(scenario_80, path, value)))
    with pytest.raises(ScenarioError):
        parse_scenario(json.loads(f.read_text()))
    res = run_cli("plan", "--scenario", str(f))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("curveguard: error: scenario"), res.stderr
    assert res.stdout == ""


def test_unreadable_scenarios(tmp_path):
    (tmp_path / "trunc.json").write_text('{"ds": 1.0, "road": {"curvature": [0, 0')
    for name, needle in [("trunc.json", "not valid JSON"), ("missing.json", "not found")]:
        res = run_cli("plan", "--scenario", str(tmp_path / name))
        assert res.returncode == 2 and needle in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_partial_vehicle_and_weights_override_defaults(scenario_80):
    data = dict(scenario_80, vehicle={"ay_max": 5.0}, weights={"time": 2.0}, options={"slope": False})
    problem, options = parse_scenario(data)
    assert problem.vehicle.ay_max == 5.0 and problem.vehicle.mass == 270.0
    assert problem.weights.time == 2.0 and problem.weights.jerk_yaw == 1.0
    assert options.slope is False and options.roll_lane_limits is True
