"""One warning configuration, set from defaults, ``ride.toml``'s ``[warning]`` and the command line,
in that order; bad settings fail at once in one line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from curveguard.errors import InputError, RideError
from curveguard.params import CostWeights, Vehicle
from curveguard.pipeline.analyze import AnalyzeOptions, run_config
from curveguard.pipeline.rider_profile import RiderProfile
from curveguard.planning.comfort import comfort_weights
from curveguard.sources.ride import RideConfig, RideFolder, read_config
from curveguard.warning import WarningConfig
from curveguard.warning.rule import overrides_from_text
from tests.conftest import EXAMPLES
from tests.planning.test_scenario import run_cli


def test_fields_of_every_part_are_set_from_one_flat_table() -> None:
    c = WarningConfig.from_dict(
        {"danger_mps3": -0.8, "refractory_s": 8, "min_speed_kmh": 36, "brake_floor_mps2": 0.5,
         "limits": ["gg"], "act_within_s": 0}
    )  # fmt: skip
    assert c.thresholds.danger_mps3 == -0.8 and c.thresholds.caution_mps3 == -0.1
    assert c.policy.refractory_s == 8.0 and c.policy.min_speed_mps == pytest.approx(10.0)
    assert c.brake_floor_mps2 == 0.5 and c.limits == ("gg",)
    assert c.act_within_s == math.inf  # 0: always
    assert WarningConfig.from_dict({}) == WarningConfig()


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"danger": -0.8}, "unknown warning field"),
        ({"danger_mps3": "high"}, "must be a number"),
        ({"danger_mps3": 0.2}, "<= 0"),
        ({"caution_mps3": -0.9}, "below the caution"),
        ({"limits": ["grip"]}, "unknown limit"),
        ({"confirm_s": -1}, "confirm_s"),
        ({"brake_window_s": 0}, "brake_window_s"),
        ({"min_speed_kmh": -10}, "min_speed_kmh must be >= 0 km/h"),
        ({"act_brake_mps2": 0}, "act_brake_mps2 must be > 0"),
        ({"act_brake_mps2": 2, "act_accel_for_s": 1}, "act_accel_for_s must be 0 or inf"),
    ],
)
def test_a_bad_setting_is_refused_in_one_line(table: dict, message: str) -> None:
    with pytest.raises(InputError, match=message):
        WarningConfig.from_dict(table)


def test_the_command_line_goes_over_the_ride_toml_which_goes_over_the_defaults(tmp_path: Path) -> None:
    toml = "[warning]\ndanger_mps3 = -0.8\nrefractory_s = 8\n[vehicle]\nay_max = 8\n"
    (tmp_path / "ride.toml").write_text(toml)
    folder = RideFolder(tmp_path, tmp_path / "v.mp4", tmp_path / "r.gpx", read_config(tmp_path / "ride.toml"))
    given = overrides_from_text(["refractory_s=3", "limits=lane_left,lane_right"])
    c, weights = run_config(folder, AnalyzeOptions(warning=given))
    assert c.thresholds.danger_mps3 == -0.8 and c.policy.refractory_s == 3.0
    assert c.limits == ("lane_left", "lane_right") and c.brake_floor_mps2 == 0.0
    assert weights == CostWeights()
    # a rider's profile: his brake floor where nothing sets one, his price on g-g usage for the
    # ride's vehicle; a floor given on the command line stays
    rider = RiderProfile(lateral_mps2=4.5, brake_mps2=2.0, accel_mps2=1.5)
    c, weights = run_config(folder, AnalyzeOptions(warning=given, rider=rider))
    assert c.brake_floor_mps2 == pytest.approx(0.25 * 2.0) and c.policy.refractory_s == 3.0
    assert weights == comfort_weights(4.5, Vehicle(ay_max=8.0), CostWeights())  # the ride's vehicle
    assert weights != comfort_weights(4.5, Vehicle(), CostWeights())
    c, _ = run_config(folder, AnalyzeOptions(warning={"brake_floor_mps2": 1.0}, rider=rider))
    assert c.brake_floor_mps2 == 1.0
    bad = RideFolder(tmp_path, tmp_path / "v.mp4", tmp_path / "r.gpx", RideConfig(warning={"x": 1}))
    with pytest.raises(RideError, match=r"ride.toml: unknown warning field\(s\) x"):
        run_config(bad, AnalyzeOptions())
    with pytest.raises(InputError, match="KEY=VALUE"):
        overrides_from_text(["danger_mps3"])


def test_plan_takes_the_thresholds_from_the_command_line() -> None:
    scenario = str(EXAMPLES / "case_study_80kmh.json")  # j_x*(0) ≈ −0.64 m/s³: danger by default
    res = run_cli("plan", "--scenario", scenario, "--json", "--warning", "danger_mps3=-0.8")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["level"] == "caution"
    res = run_cli("plan", "--scenario", scenario, "--warning", "danger=-0.8")
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [res.stderr.strip()]
    assert res.stderr.startswith("curveguard: error: unknown warning field(s) danger")
