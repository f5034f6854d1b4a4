"""The live path on a ride with a known answer: a rider who arrives far too fast at a tight curve is
warned seconds ahead; one who slows early in comfort is not. Perception is replaced by the ride's
true offset and roll (an oracle), so the test isolates estimation, planning and the warning policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curveguard.params import Vehicle
from curveguard.pipeline.quality import warning_quality
from curveguard.pipeline.stream import (
    HELD,
    FrameResult,
    RideStream,
    SensorFeed,
    StreamOptions,
    offline_planner,
)
from curveguard.road.route import RouteProfile
from curveguard.sim.ride import RideOptions, SimRoad, gps_fixes
from curveguard.sim.rider import RiderMotion, RiderStyle, grip_usage, ride_motion
from curveguard.sim.roads import Segment, road_from_segments
from curveguard.sim.scene import RoadScene
from curveguard.warning import WarningConfig, time_to_overspeed_s


@pytest.fixture(scope="module")
def road() -> SimRoad:
    prof = road_from_segments([Segment(450.0), Segment(90.0, 1 / 40.0), Segment(250.0)], speed_limit_mps=25.0)
    return SimRoad(prof, RoadScene.from_profile(prof), 6.1, 44.97)


def _stream_on(road: SimRoad, vehicle: Vehicle, options: StreamOptions) -> RideStream:
    """The live path on the simulated road itself as the route (no map matching)."""
    from curveguard.road.network import local_projection

    lon, lat = road.to_lonlat(road.scene.x_m, road.scene.y_m)
    route = RouteProfile(
        road.profile.resample(0.5), lat, lon, np.ones(lat.size, np.int64), None, "flat", False,
        np.zeros(0, np.int64),
    )  # fmt: skip
    proj = local_projection(road.lon0, road.lat0)
    return RideStream(
        route, lambda lo, la: proj.transform(lo, la), offline_planner(), vehicle, options=options
    )


def _frames(
    road: SimRoad, style: RiderStyle, times: np.ndarray, options: StreamOptions | None = None
) -> tuple[RiderMotion, list[FrameResult]]:
    """The ride's frames at ``times`` through the live path, with oracle perception."""
    rng = np.random.default_rng(1)
    vehicle = Vehicle()
    motion = ride_motion(road.profile, vehicle, style, rng)
    opts = RideOptions(seconds=float(motion.time_s[-1]) - 1.0, video=False, dropouts_per_min=0.0)
    fixes = gps_fixes(motion, road, opts, rng)
    stream = _stream_on(road, vehicle, options or StreamOptions())
    q = motion.at_time(times)
    k, results = 0, []
    for i, t in enumerate(times):
        while k < fixes["time"].size and fixes["time"][k] <= t:
            stream.push_fix(fixes["time"][k], fixes["lat"][k], fixes["lon"][k], fixes["speed"][k])
            k += 1
        offset = q["n_m"][i] + stream.camera.height_m * np.sin(q["roll_rad"][i]) - 1.75
        results.append(stream.push_observation(float(t), float(offset), float(q["roll_rad"][i])))
    return motion, results


def _run(road: SimRoad, style: RiderStyle) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    vehicle = Vehicle()
    duration = float(ride_motion(road.profile, vehicle, style, np.random.default_rng(1)).time_s[-1])
    times = np.arange(0.0, duration - 1.0, 0.2)
    motion, results = _frames(road, style, times)
    levels = [r.level for r in results]
    q = motion.at_time(times)
    (curve,) = motion.curves
    entry = float(np.interp(curve.start_m, motion.s_m, motion.time_s))
    exit_ = float(np.interp(curve.end_m, motion.s_m, motion.time_s))
    inside = (motion.s_m >= curve.start_m) & (motion.s_m <= curve.end_m)
    truth = {
        "curve": np.array([0]),
        "entry_time": np.array([entry]),
        "exit_time": np.array([exit_]),
        "dangerous": np.array([grip_usage(motion, vehicle)[inside].max() > 1.0]),
    }
    return times, np.asarray(levels), q["speed_mps"], truth


def test_too_fast_approach_is_warned_ahead(road: SimRoad) -> None:
    times, levels, speed, truth = _run(road, RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3)))
    assert truth["dangerous"][0]
    q = warning_quality(times, levels, speed, truth)
    assert q.warned == 1 and q.lead_times_s[0] >= 3.0


def test_comfortable_approach_is_not_warned(road: SimRoad) -> None:
    _, levels, _, truth = _run(road, RiderStyle(danger_share=0.0, lateral_mps2=2.0, brake_mps2=1.5))
    assert not truth["dangerous"][0]
    assert "danger" not in set(levels.tolist())


def test_arc_length_does_not_drift_on_the_inside_of_a_long_bend() -> None:
    # Right-hand bends of 25 m radius for 600 m, the rider 1.75 m right of the reference line (the
    # lane centre): over the ground he rides 7 % less than the line's arc length. Perfect fixes and
    # Doppler speed; the filter must convert the speed, or its arc length falls behind the truth.
    prof = road_from_segments(
        [Segment(100.0), Segment(600.0, 1 / 25.0), Segment(100.0)], speed_limit_mps=12.0
    )
    road = SimRoad(prof, RoadScene.from_profile(prof), 6.1, 44.97)
    rng = np.random.default_rng(0)
    motion = ride_motion(prof, Vehicle(), RiderStyle(lateral_mps2=6.0, drift_m=0.0, cut_m=0.0), rng)
    opts = RideOptions(
        seconds=float(motion.time_s[-1]) - 1.0, video=False, dropouts_per_min=0.0, gps_sigma_m=0.0,
        gps_white_m=0.0, gps_speed_sigma_mps=0.0,
    )  # fmt: skip
    fixes = gps_fixes(motion, road, opts, rng)
    stream = _stream_on(road, Vehicle(), StreamOptions())
    errors = []
    for t, la, lo, u in zip(fixes["time"], fixes["lat"], fixes["lon"], fixes["speed"], strict=True):
        assert stream.push_fix(t, la, lo, u)
        # half a second after each fix: the prediction, which leans on the speed
        s_est = stream.track.state(t + 0.5)[0]
        errors.append(s_est - float(np.interp(t + 0.5, motion.time_s, motion.s_m)))
    inside = (fixes["time"] > 20.0) & (fixes["time"] < opts.seconds - 20.0)
    assert np.abs(np.asarray(errors)[inside]).max() < 0.5


@pytest.mark.parametrize("period_s", [0.0, 0.2])
def test_frames_between_plans_keep_the_last_plans_level(road: SimRoad, period_s: float) -> None:
    # 10 Hz frames on the approach to the curve taken too fast: planning at 5 Hz solves every
    # other frame and the frames between hold the plan's level; period 0 plans every frame.
    times = np.arange(8.0, 12.0, 0.1)
    _, results = _frames(
        road, RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3)), times, StreamOptions(plan_period_s=period_s)
    )
    judged = [r for r in results if r.raw_level != "unknown"]
    assert len(judged) >= 35
    held = [i for i, r in enumerate(results) if r.status == HELD]
    if period_s == 0.0:
        assert held == []
        return
    assert len(held) == pytest.approx(len(judged) / 2, abs=1)
    for i in held:
        assert results[i].plan is None and results[i - 1].plan is not None
        assert results[i].raw_level == results[i - 1].raw_level
        assert results[i].jerk_now_mps3 == results[i - 1].jerk_now_mps3


def test_danger_waits_until_the_rider_must_act(road: SimRoad) -> None:
    """With the time to act read at the grip speed (``act_brake_mps2`` inf), danger by the jerk rule
    is shown once keeping his speed would carry the too-fast rider over the curve's grip speed
    within ``act_within_s``; without the gate the plans ask for it earlier."""
    style = RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3))
    times = np.arange(0.0, 24.0, 0.2)
    act = 4.0  # short, so that the gate clearly holds the danger back here
    grip = WarningConfig(act_brake_mps2=math.inf, act_within_s=act)
    motion, gated = _frames(road, style, times, StreamOptions(warning=grip))
    _, ungated = _frames(road, style, times, StreamOptions(warning=WarningConfig(act_within_s=math.inf)))
    # where the ridden speed first exceeds the grip speed √(a_y,max/|κ|) of the simulated road
    kappa = np.abs(np.interp(motion.s_m, road.profile.s_m, road.profile.curvature))
    over = motion.speed_mps > np.sqrt(Vehicle().ay_max / np.maximum(kappa, 1e-9))
    t_over = float(motion.time_s[np.nonzero(over)[0][0]])

    def first_danger(results: list[FrameResult]) -> float:
        return min(r.time_s for r in results if r.raw_level == "danger")

    assert first_danger(gated) >= t_over - act - 0.5  # 0.5 s for the speed estimate
    assert first_danger(ungated) < first_danger(gated) - 1.0


def test_danger_waits_until_the_rider_nears_his_point_of_no_return(road: SimRoad) -> None:
    """By default (``act_brake_mps2`` 2 m/s²) danger by the jerk rule is shown once the too-fast
    rider, holding his speed, is within ``act_within_s`` of the point after which braking at 2 m/s²
    no longer keeps him within the curve's grip speed √(a_y,max/|κ|) on the simulated road: the
    distance to it is the least over the stations s he would take too fast of s − (u² − v(s)²)/(2·b)."""
    style = RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3))
    times = np.arange(0.0, 24.0, 0.2)
    config = WarningConfig()
    motion, results = _frames(road, style, times, StreamOptions(warning=config))
    grip_sq = Vehicle().ay_max / np.maximum(np.abs(road.profile.curvature), 1e-9)
    b = config.act_brake_mps2

    def must_brake_within(k: int) -> float:  # the time to act of the rider at motion sample k, s
        s0, u = float(motion.s_m[k]), float(motion.speed_mps[k])
        ahead = road.profile.s_m >= s0
        s, v_sq = road.profile.s_m[ahead] - s0, grip_sq[ahead]
        over = u * u > v_sq
        return float(np.min(s[over] - (u * u - v_sq[over]) / (2 * b))) / u if over.any() else math.inf

    left = np.array([must_brake_within(k) for k in range(motion.time_s.size)])
    t_act = float(motion.time_s[np.nonzero(left <= config.act_within_s)[0][0]])
    first = min(r.time_s for r in results if r.raw_level == "danger")
    assert first >= t_act - 0.5  # 0.5 s for the speed estimate
    assert first <= float(motion.time_s[np.nonzero(left <= 0.0)[0][0]])  # and before it is too late


def test_a_rider_accelerating_towards_a_curve_is_taken_to_hold_his_speed(road: SimRoad) -> None:
    """The time to overspeed (the time to act with ``act_brake_mps2`` inf), 50 m before an arc of
    radius 40 m (grip speed √(7·40) ≈ 16.7 m/s): at 15 m/s and 2 m/s² the rider would meet the arc
    too fast in 3.5 s if he went on accelerating; by default he is taken to hold 15 m/s, which never
    gets there. At a steady 20 m/s he meets it
    too fast in under 3 s, within the default 6 s, either way; braking at 2 m/s² he never does."""
    ahead = road.profile.ahead(400.0, 300.0, 1.0)
    ay, act = Vehicle().ay_max, WarningConfig().act_within_s

    def must_act(speed: float, accel: float, accel_for_s: float) -> bool:
        return time_to_overspeed_s(ahead.s_m, ahead.curvature, speed, accel, ay, accel_for_s) <= act

    default, counted = WarningConfig().act_accel_for_s, math.inf
    assert not must_act(15.0, 2.0, default)
    assert must_act(15.0, 2.0, counted)
    for held in (default, counted):
        assert must_act(20.0, 0.0, held)
        assert not must_act(20.0, -2.0, held)
        assert must_act(20.0, math.nan, held)  # an acceleration not known counts as 0


def test_a_gyroscope_roll_rate_starts_the_plans_while_it_is_fresh(road: SimRoad) -> None:
    from curveguard.pipeline.stream import GYRO_MAX_AGE_S

    stream = _stream_on(road, Vehicle(), StreamOptions())
    for t in np.arange(0.0, 1.0, 0.1):  # the camera's roll, rising at 0.2 rad/s
        stream.roll(0.2 * t, float(t))
    camera_rate = stream.roll.rate
    stream.push_roll_rate(0.9, 0.35)
    assert stream._roll_rate(0.95) == 0.35
    assert stream._roll_rate(0.9 + GYRO_MAX_AGE_S + 0.01) == camera_rate  # stale: the camera's again
    stream.push_roll_rate(1.0, math.nan)  # a missing sample leaves the last one
    assert stream._roll_rate(1.0) == 0.35


def test_an_accelerometer_brings_the_acceleration_estimate_near_the_riders(road: SimRoad) -> None:
    """The same ride's GPS at 1 Hz with and without its simulated accelerometer (10 Hz means, as
    ``analyze`` feeds it): the filter's acceleration at the frames, against the ride's."""
    from curveguard.sim.imu import ImuOptions, imu_samples
    from curveguard.sources.imu import window_means

    rng = np.random.default_rng(1)
    motion = ride_motion(road.profile, Vehicle(), RiderStyle(danger_share=1.0, overspeed=(1.3, 1.3)), rng)
    opts = RideOptions(seconds=float(motion.time_s[-1]) - 1.0, video=False, dropouts_per_min=0.0)
    fixes = gps_fixes(motion, road, opts, rng)
    imu = imu_samples(motion, road.profile, opts.seconds, ImuOptions(), np.random.default_rng(2))
    means = window_means(imu["time"], imu["ax"], 0.1)
    times = np.arange(0.0, opts.seconds, 0.1)
    truth = motion.at_time(times)["accel_mps2"]
    rms = {}
    for with_imu in (False, True):
        feed = SensorFeed(
            fixes["time"], fixes["lat"], fixes["lon"], fixes["speed"], *(means if with_imu else ())
        )
        stream = _stream_on(road, Vehicle(), StreamOptions())
        err = []
        for t, a_true in zip(times, truth, strict=True):
            feed.feed(stream, float(t))
            _, _, a, ok = stream.track.state(float(t))
            if ok:
                err.append(a - a_true)
        rms[with_imu] = float(np.sqrt(np.mean(np.square(err))))
    assert rms[True] < 0.6 * rms[False]
    assert rms[True] < 0.5


def test_leaning_in_is_not_read_as_heading(road: SimRoad) -> None:
    """The rider holds his line (n constant, no heading) on the straight while leaning from 0 to
    20° in a second: the camera moves sideways by h·sin φ, the contact point does not. The plan
    starts from the contact point's drift, ṅ = u·sin α (DESIGN §3), so with no heading."""
    stream = _stream_on(road, Vehicle(), StreamOptions(plan_period_s=0.0))
    u, n, width, h = 20.0, 1.9, 3.5, stream.camera.height_m
    for t in np.arange(0.0, 6.0, 1.0):  # perfect fixes
        x, y = road.scene.point(np.array([u * t]), np.array([n]))
        lon, lat = road.to_lonlat(x, y)
        stream.push_fix(float(t), float(lat[0]), float(lon[0]), u)
    headings = []
    for t in np.arange(3.0, 6.0, 0.1):
        roll = math.radians(20.0) * float(np.clip(t - 4.0, 0.0, 1.0))
        res = stream.push_observation(float(t), n + h * math.sin(roll) - width / 2, roll)
        if res.plan is not None and 4.2 <= t <= 5.2:
            headings.append(float(res.plan.state("heading")[0]))
    assert len(headings) >= 8
    # the camera's sideways speed h·cos φ·φ̇ ≈ 0.36 m/s would read as 0.018 rad
    assert np.abs(headings).max() < 0.003
