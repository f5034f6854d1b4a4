"""The rider's profile: the simulator's riders read back from their own rides (truth sampled at
10 Hz as an analysis's timeline), ``rider.toml`` written and read, its faults one line each."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from curveguard.errors import InputError
from curveguard.params import Vehicle
from curveguard.pipeline.rider_profile import RiderProfile, density_mode, profile_from_timelines
from curveguard.sim.rider import RIDER_PROFILES, ride_motion
from curveguard.sim.roads import random_road
from tests.conftest import DATA
from tests.planning.test_scenario import run_cli


def ridden(style_name: str, seed: int, length_m: float = 12000.0) -> dict[str, np.ndarray]:
    """The simulated rider's ride of a country road as a 10 Hz timeline (its true speed and
    acceleration; the road's curvature and limit at his position)."""
    road = random_road(length_m, seed)
    motion = ride_motion(road, Vehicle(), RIDER_PROFILES[style_name], np.random.default_rng(seed))
    t = np.arange(motion.time_s[0], motion.time_s[-1], 0.1)
    at = motion.at_time(t)
    s = at["s_m"]
    return {
        "time": t, "s": s, "speed": at["speed_mps"], "accel": at["accel_mps2"],
        "curvature": np.interp(s, road.s_m, road.curvature),
        "speed_limit": np.interp(s, road.s_m, road.speed_limit_mps),
    }  # fmt: skip


@pytest.mark.parametrize("name", sorted(RIDER_PROFILES))
def test_each_simulated_rider_is_read_back_within_ten_percent(name: str) -> None:
    timelines = [ridden(name, seed) for seed in (1, 2, 3)]
    profile = profile_from_timelines(timelines, Vehicle())
    style = RIDER_PROFILES[name]
    assert profile.minutes > 20
    for field in ("lateral_mps2", "brake_mps2", "accel_mps2"):
        truth = getattr(style, field)
        assert getattr(profile, field) == pytest.approx(truth, rel=0.10), field


def test_the_mode_is_what_he_does_most_often() -> None:
    rng = np.random.default_rng(0)
    values = np.concatenate([rng.normal(2.0, 0.1, 60), rng.normal(3.4, 0.3, 25), rng.normal(1.0, 0.3, 15)])
    assert density_mode(values) == pytest.approx(2.0, abs=0.1)
    assert density_mode(np.array([1.5, 1.5])) == 1.5


def test_too_little_riding_is_said() -> None:
    tl = ridden("calm", 4, length_m=600.0)
    with pytest.raises(InputError, match="too little riding"):
        profile_from_timelines([tl], Vehicle())


def test_rider_toml_round_trip_and_faults(tmp_path: Path) -> None:
    p = RiderProfile(2.4, 1.6, 1.1, curves=40, braking_runs=30, accel_runs=31, minutes=32.5)
    path = p.write(tmp_path / "rider.toml")
    assert RiderProfile.read(path) == p
    assert p.brake_floor_mps2() == pytest.approx(0.25 * 1.6)
    for text, said in (
        ("[rider]\nlateral_mps2 = 2\nbrake_mps2 = -1\naccel_mps2 = 1\n", "brake_mps2 must be a number"),
        ("[rider]\nlateral_mps2 = 2\n", "brake_mps2 must be a number"),
        ("[rider]\nlateral_mps2 = 2\nbrake_mps2 = 1\naccel_mps2 = 1\nspeed = 3\n", "unknown key"),
        ("lateral_mps2 = 2\n", "no [rider] table"),
        ("[rider\n", "not a readable rider profile"),
    ):
        bad = tmp_path / "bad.toml"
        bad.write_text(text)
        with pytest.raises(InputError, match=said.replace("[", r"\[")):
            RiderProfile.read(bad)
    with pytest.raises(InputError, match="not found"):
        RiderProfile.read(tmp_path / "missing.toml")


def test_rider_profile_from_the_command_line(tmp_path: Path) -> None:
    season = tmp_path / "season"
    for k, seed in enumerate((1, 2, 3)):
        folder = season / f"ride{k}"
        folder.mkdir(parents=True)
        pq.write_table(pa.table(ridden("sporty", seed)), folder / "timeline.parquet")
    res = run_cli("rider-profile", str(season), "--out", str(tmp_path / "rider.toml"))
    assert res.returncode == 0, res.stderr
    assert "3 rides" in res.stdout
    profile = RiderProfile.read(tmp_path / "rider.toml")
    assert profile.brake_mps2 == pytest.approx(RIDER_PROFILES["sporty"].brake_mps2, rel=0.1)
    res = run_cli("rider-profile", str(tmp_path / "nothing"), "--out", str(tmp_path / "x.toml"))
    assert res.returncode == 2 and res.stderr.strip().startswith("curveguard: error: ")
    assert not (tmp_path / "x.toml").exists()


def test_analyze_refuses_a_bad_rider_profile_before_any_work(tmp_path: Path) -> None:
    (tmp_path / "rider.toml").write_text("[rider]\nlateral_mps2 = 2\n")
    ride = tmp_path / "ride.gpx"
    ride.write_text("<gpx/>")
    res = run_cli("analyze", str(ride), "--map", "nowhere.osm", "--rider", str(tmp_path / "rider.toml"))
    assert res.returncode == 2
    said = f"{tmp_path / 'rider.toml'}: [rider] brake_mps2 must be a number in (0, 20) m/s², not None"
    assert res.stderr.strip().splitlines() == [f"curveguard: error: {said}"]


def test_analyze_refuses_a_comfort_beyond_the_vehicles_grip_in_one_line(tmp_path: Path) -> None:
    (tmp_path / "rider.toml").write_text("[rider]\nlateral_mps2 = 7.5\nbrake_mps2 = 2\naccel_mps2 = 1\n")
    ride = tmp_path / "ride.gpx"
    ride.write_bytes((DATA / "gps" / "around-visnjan-with-car.gpx").read_bytes())
    res = run_cli(
        "analyze", str(ride), "--map", str(DATA / "monaco.osm.pbf"), "--rider", str(tmp_path / "rider.toml"),
        "--out", str(tmp_path / "out"),
    )  # fmt: skip
    assert res.returncode == 2
    said = "the rider's profile: a comfortable lateral acceleration of 7.5 m/s² is not below the vehicle's"
    assert res.stderr.strip().splitlines() == [f"curveguard: error: {said} grip (a_y,max = 7 m/s²)"]
    assert not (tmp_path / "out").exists()


def test_analyze_plans_with_the_riders_comfort(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A short camera-less ride analysed with a rider's profile: the live path is given his price on
    g-g usage, and his plans differ from the paper's weights' where the road curves."""
    from curveguard.params import CostWeights
    from curveguard.pipeline import analyze as analyze_module
    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
    from curveguard.planning.comfort import comfort_weights
    from curveguard.sim.ride import RideOptions, write_ride

    ride = tmp_path / "ride"
    write_ride(ride, RideOptions(seconds=12.0, video=False), 4, progress=False)
    seen: list[CostWeights] = []
    real = analyze_module.RideStream

    def recording(*args: object, **kwargs: object) -> object:
        seen.append(args[4])  # type: ignore[arg-type]  # (route, to_xy, planner, vehicle, weights)
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(analyze_module, "RideStream", recording)
    rider = RiderProfile(lateral_mps2=4.5, brake_mps2=3.0, accel_mps2=2.5)
    jerks = []
    for profile in (None, rider):
        opts = AnalyzeOptions(rider=profile, overlay=False)
        analysis = analyze_ride(ride, ride / "map.osm", options=opts, progress=False)
        jerks.append(np.asarray(analysis.timeline()["jerk_now"], float))
        said = [n for n in analysis.notes if n.startswith("rider's profile")]
        assert said == ([] if profile is None else [said[0]])
        assert profile is None or "brake floor 0.75 m/s², price on g-g usage q_a = 0.029" in said[0]
    assert seen == [CostWeights(), comfort_weights(4.5, Vehicle(), CostWeights())]
    both = np.isfinite(jerks[0]) & np.isfinite(jerks[1])
    assert both.sum() > 20 and np.max(np.abs(jerks[0][both] - jerks[1][both])) > 1e-3
