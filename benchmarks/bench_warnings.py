"""Warning quality on simulated rides with ground truth (issue: end to end).

Each ride is simulated (procedural country roads, or routes of the bundled Écrins layer over its
DEM), its GPX map-matched and profiled, and fed through the live path (``RideStream``) at 10 Hz.
The GPS and the road go on ``TAIL_S`` seconds past the analysed frames, as a ride does, so that a
curve just after the last frame is on the map. Perception is the ride's true lane offset and roll
(``--perception oracle``, quick: it isolates estimation, planning and the warning policy) or
LNet/RNet on the rendered video through ``analyze_ride`` (``--perception models``: every frame is
rendered and decoded, a few minutes a ride). Reported per set: the dangerous approaches warned
(danger) at least 3 s before curve entry, the median lead time, and false dangers per 100 km of
safe riding (``pipeline/quality.py``); and the same scores for other brake floors, re-levelled
offline from the logged plans with the default policy.

    python benchmarks/bench_warnings.py [--rides 4] [--seconds 90] [--sets procedural,ecrins]
        [--seed-offset 0] [--perception oracle|models] [--jobs 2] [--out warnings]
        [--accel-weight 0.1] [--time-weight 1] [--jerk-yaw-weight 1] [--horizon-m 300]
        [--no-slope] [--no-lane-limits]   (studies)
        [--plan-period 0.2] [--gps-hz 1] [--steady-lean] [--true-fixes] [--true-state] [--act-within-s 6]
        [--act-accel-for-s 0]
        [--late-brake-share 0.5] [--accel-change-s 0.3]   (the simulated rider)
        [--no-imu] [--no-gyro] [--route-jitter-m 0.5] [--map-jitter-m 0.25]   (the sensors and the map)
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from _common import RESULTS, machine, write_result
from curveguard._io import atomic_path
from curveguard.params import CostWeights, Vehicle
from curveguard.pipeline.analyze import AnalyzeOptions
from curveguard.pipeline.measure import measure_ride, read_truth, summarise
from curveguard.pipeline.quality import false_onsets, read_curves, warning_quality
from curveguard.pipeline.relevel import log_frames
from curveguard.pipeline.relevel import relevel as replay
from curveguard.pipeline.stream import (
    HELD,
    FrameResult,
    RideStream,
    SensorFeed,
    StreamOptions,
    offline_planner,
)
from curveguard.sim.rider import RiderStyle
from curveguard.warning import (
    Level,
    Screen,
    WarningConfig,
    plan_facts,
    plan_level,
    time_to_brake_s,
    time_to_overspeed_s,
)  # fmt: skip

TAIL_S = 15.0
FLOORS = (0.5, 1.0, 1.5, 2.0, 2.5)
REFRACTORY_S = (5.0, 10.0, 20.0)
"""Alarm-fatigue rule of the policy re-levelled at the default floor: a danger within this long of
the last one's clearing is shown as caution."""


@dataclass(frozen=True)
class Variant:
    """What a study changes: in the live path the cost weights, the horizon, the slope, the
    roll-dependent lane limits (the paper's studies, DESIGN §3) and the plan rate; in the simulated
    ride the GPS rate and the rider's lean."""

    accel_weight: float = CostWeights().accel
    time_weight: float = CostWeights().time
    jerk_yaw_weight: float = CostWeights().jerk_yaw
    horizon_m: float = StreamOptions().horizon_m
    slope: bool = True
    lane_limits: bool = True
    plan_period_s: float = StreamOptions().plan_period_s
    gps_rate_hz: float = 1.0
    lean: str = "balanced"
    """The simulated rider's lean (``steady``: the kinematic rider of earlier versions)."""
    late_brake_share: float = RiderStyle().late_brake_share
    """Share of the rider's too-fast approaches braked late (0: all slowed comfortably to the
    intended entry speed, the rider of earlier versions)."""
    accel_change_s: float = RiderStyle().accel_change_s
    """How gradually the rider changes his acceleration, s (0: at once, as in earlier versions)."""
    true_fixes: bool = False
    """Feed the live path the ride's true position and speed at every truth sample (30 Hz) instead
    of its GPS: a perfect receiver, still through the along-track filter (oracle perception only)."""
    act_within_s: float = WarningConfig().act_within_s
    """The live path's time to act, s (inf: the jerk rule alone)."""
    true_state: bool = False
    """Start every plan from the ride's true speed and acceleration (the filter's arc length kept):
    a perfect along-track state, as an accelerometer would come close to (oracle perception only)."""
    imu: bool = True
    """Fuse the ride's accelerometer (``imu.csv``) into the along-track filter, as ``analyze`` does
    (False: GPS alone, as in earlier versions)."""
    route_jitter_m: float | None = None
    """The map nodes' noise the matched route is smoothed for, m (None: read from its nodes, as
    ``analyze`` does; 0.5: every route alike, as in earlier versions). Oracle perception only."""
    map_jitter_m: float = 0.25
    """Noise of the procedural rides' map nodes, m (0: exact nodes, as in earlier versions)."""
    act_accel_for_s: float = WarningConfig().act_accel_for_s
    """How long an accelerating rider is taken to go on accelerating in the time to act, s (inf: as
    earlier versions did)."""
    gyro: bool = True
    """Start the plans from the ride's gyroscope roll rate (``imu.csv`` ``gx``) where it has one
    (False: the rate of the filtered camera roll, as in earlier versions)."""
    solver: str = AnalyzeOptions().solver
    """The plans' solver, by name (``analyze``'s default unless a study names another)."""
    screen: Screen | None = None
    """Frames clear ahead are safe without a plan (``warning.screen``); None (as ``analyze``'s
    default): every plan solved."""

    def warning_config(self) -> WarningConfig:
        """The warning configuration the rides are run with: the default, with this time to act."""
        return WarningConfig(act_within_s=self.act_within_s, act_accel_for_s=self.act_accel_for_s)


def with_floor(config: WarningConfig, floor_mps2: float) -> WarningConfig:
    return replace(config, brake_floor_mps2=floor_mps2)


def with_refractory(config: WarningConfig, refractory_s: float) -> WarningConfig:
    return replace(config, policy=replace(config.policy, refractory_s=refractory_s))


def ride_options(seconds: float, v: Variant | None = None, video: bool = False) -> Any:
    """The benchmark rides' simulation: ``seconds`` analysed plus ``TAIL_S``, 40 % of the curves
    that slow the rider approached too fast; the GPS rate and the rider as the variant ``v`` says."""
    from curveguard.sim.ride import RideOptions

    v = v or Variant()
    rider = RiderStyle(
        danger_share=0.4, lean=v.lean, late_brake_share=v.late_brake_share, accel_change_s=v.accel_change_s
    )
    return RideOptions(
        seconds=seconds + TAIL_S,
        video=video,
        gps_rate_hz=v.gps_rate_hz,
        rider=rider,
        map_jitter_m=v.map_jitter_m,
    )


def write_benchmark_ride(out: str | Path, name: str, seed: int, opts: Any) -> tuple[Path, Path | None]:
    """Ride ``seed`` of set ``name`` written to ``out``: Écrins rides on the bundled layer and DEM
    (simulator seed 100 + seed), procedural ones on their own road (200 + seed). Returns the map and
    DEM to analyse it with."""
    from curveguard.pipeline.demo import bundled_road
    from curveguard.sim.ride import write_ride

    if name == "ecrins":
        roads, dem = bundled_road()
        write_ride(out, opts, 100 + seed, map_path=roads, dem_path=dem, progress=False)
        return roads, dem
    write_ride(out, opts, 200 + seed, progress=False)
    return Path(out) / "map.osm", None


def matched_route(
    ride: Path, map_path: Path, dem: Path | None, jitter_m: float | None = None
) -> tuple[Any, Any, Any]:
    """The map, the cleaned GPS trace and the profiled matched route of a ride folder (``jitter_m``:
    the map nodes' noise the route is smoothed for, None: read from them)."""
    from curveguard.matching.along import profile_along_trace
    from curveguard.road.elevation import Dem
    from curveguard.road.maps import load_map
    from curveguard.sources.gps import clean, read_gps

    net = load_map(map_path)
    trace, _ = clean(read_gps(ride / "ride.gpx"))
    route, _ = profile_along_trace(net, trace, dem=Dem.read(dem) if dem else None, jitter_m=jitter_m)
    return net, trace, route


def oracle_stream(
    ride: Path, map_path: Path, dem: Path | None, v: Variant, warning: WarningConfig | None = None
) -> tuple[RideStream, SensorFeed, dict[str, list]]:
    """The live path of a simulated ride as the benchmark runs it (route matched on the ride's GPS,
    the variant's planner and warning configuration, or ``warning``), its sensors and its truth."""
    import pyarrow.parquet as pq

    net, trace, route = matched_route(ride, map_path, dem, v.route_jitter_m)
    stream = RideStream(
        route, net.to_xy, offline_planner(solver=v.solver, slope=v.slope, roll_lane_limits=v.lane_limits),
        weights=CostWeights(time=v.time_weight, accel=v.accel_weight, jerk_yaw=v.jerk_yaw_weight),
        options=StreamOptions(
            horizon_m=v.horizon_m, plan_period_s=v.plan_period_s, warning=warning or v.warning_config(),
            screen=v.screen,
        ),
    )  # fmt: skip
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    if v.true_state:
        stream.track = _TrueAlongTrack(stream, np.asarray(truth["time"]), truth)  # type: ignore[assignment]
    fixes = (trace.time_s, trace.lat, trace.lon, trace.speed_mps)
    if v.true_fixes:
        fixes = tuple(np.asarray(truth[k], dtype=float) for k in ("time", "lat", "lon", "speed"))
    return stream, SensorFeed(*fixes, *ride_imu_means(ride, trace, v)), truth


def oracle_results(
    ride: Path,
    map_path: Path,
    dem: Path | None,
    seconds: float,
    v: Variant,
    warning: WarningConfig | None = None,
) -> list[FrameResult]:
    """The live path over the first ``seconds`` of a simulated ride, perception being the truth, with
    the variant's warning configuration (or ``warning``)."""
    stream, feed, truth = oracle_stream(ride, map_path, dem, v, warning)
    t_all = np.asarray(truth["time"])
    out = []
    for i in np.arange(0, t_all.size, 3):  # 30 fps truth → 10 Hz
        t = float(t_all[i])
        if t > seconds:
            break
        feed.feed(stream, t)
        out.append(stream.push_observation(t, float(truth["offset_m"][i]), float(truth["roll"][i])))
    return out


def ride_imu_means(ride: Path, trace: Any, v: Variant) -> tuple[np.ndarray, ...]:
    """The ride's ``imu.csv`` as ``SensorFeed`` takes it, through ``analyze``'s own
    ``imu_feed`` (0.1 s means): the accelerometer, and the gyroscope's roll rate unless the variant
    leaves it out; nothing where the variant leaves the sensor out or the ride has none."""
    from curveguard.pipeline.sensors import imu_feed
    from curveguard.sources.ride import RideConfig, RideFolder

    if not (v.imu and (ride / "imu.csv").is_file()):
        return ()
    folder = RideFolder(ride, ride / "video.mp4", ride / "ride.gpx", RideConfig(), ride / "imu.csv")
    means = imu_feed(folder, trace, 0.0, 0.1, [])
    return means if v.gyro else means[:3]


class _TrueAlongTrack:
    """The stream's along-track filter with the ride's true speed and acceleration put in for its
    own (the benchmark's oracle; its arc length and validity stay the filter's). The filter runs on
    the reference line, ṡ = u/(1 − nκ): the truth is turned into that line's rates with the
    stream's own lateral estimate."""

    def __init__(self, stream: RideStream, time_s: np.ndarray, truth: dict[str, list]) -> None:
        self._track, self._stream = stream.track, stream
        self._t, self._u, self._a = time_s, np.asarray(truth["speed"]), np.asarray(truth["accel"])

    def __getattr__(self, name: str) -> Any:
        return getattr(self._track, name)

    def state(self, t: float) -> tuple[float, float, float, bool]:
        s, _, _, ok = self._track.state(t)
        if not ok:
            return s, math.nan, math.nan, ok
        st = self._stream
        prof = st.route.profile
        width = st.options.lane_width_m or float(np.interp(s, prof.s_m, prof.width_m))
        offset = st.offset.value if math.isfinite(st.offset.value) else 0.0
        roll = st.roll.value if math.isfinite(st.roll.value) else 0.0
        n = width / 2 + offset - st.camera.height_m * math.sin(roll)
        ground = st._ground_factor(n, float(np.interp(s, prof.s_m, prof.curvature)))
        u, a = float(np.interp(t, self._t, self._u)), float(np.interp(t, self._t, self._a))
        return s, u / ground, a / ground, ok


def model_results(
    ride: Path, map_path: Path, dem: Path | None, seconds: float, v: Variant
) -> list[FrameResult]:
    """LNet and RNet on the rendered video, through the whole analysis (``analyze_ride``)."""
    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride

    rider = ("gps_rate_hz", "lean", "late_brake_share", "accel_change_s")
    if not v.imu:
        raise SystemExit("--no-imu applies to --perception oracle only")
    if replace(v, **{k: getattr(Variant(), k) for k in rider}) != Variant():
        raise SystemExit("the planning study options apply to --perception oracle only")
    a = analyze_ride(ride, map_path, dem, options=AnalyzeOptions(overlay=False), progress=False)
    return [r for r in a.results if r.time_s <= seconds]


def kinematics(plan: Any, speed_mps: float, accel_mps2: float) -> dict[str, float]:
    """What the road ahead of a plan asks of the rider, without the optimisation, from the grip speed
    v(s) = √(a_y,max/|κ(s)|) of each station: the deceleration needed now to meet it,
    max (u0² − v²)/(2s), the time until keeping the present acceleration would exceed it
    (:func:`~curveguard.warning.time_to_overspeed_s`, the live path's time to act), and the
    same time were the rider to stop accelerating now (the present acceleration where negative, else
    0: a rider who accelerates towards a curve does not go on doing so for seconds) or after 1 or 2 s
    (``t_over_a1``, ``t_over_a2``), and the time he
    may keep his acceleration (or that time with it at most 0) before he must brake at 2 or 3 m/s²
    (:func:`~curveguard.warning.time_to_brake_s`: 0 once the point of no return for that
    braking is behind him)."""
    road, veh = plan.problem.road, plan.problem.vehicle
    s = road.s_m - road.s_m[0]
    v_grip = np.sqrt(veh.ay_max / np.maximum(np.abs(road.curvature), 1e-6))
    far = s > 5.0
    need = float(np.max((speed_mps**2 - v_grip[far] ** 2) / (2 * s[far]), initial=0.0))
    t_over = time_to_overspeed_s(road.s_m, road.curvature, speed_mps, accel_mps2, veh.ay_max)
    coast = min(accel_mps2, 0.0) if np.isfinite(accel_mps2) else 0.0
    t_coast = time_to_overspeed_s(road.s_m, road.curvature, speed_mps, coast, veh.ay_max)
    out = {"need_decel": need, "t_over": t_over, "t_over_coast": t_coast}
    for held in ACCEL_HELD_S:
        out[f"t_over_a{held:g}"] = time_to_overspeed_s(
            road.s_m, road.curvature, speed_mps, accel_mps2, veh.ay_max, held
        )
    for b in (2.0, 3.0):
        out[f"t_brake{b:.0f}"] = time_to_brake_s(
            road.s_m, road.curvature, speed_mps, accel_mps2, veh.ay_max, b
        )
        out[f"t_brake{b:.0f}_coast"] = time_to_brake_s(
            road.s_m, road.curvature, speed_mps, coast, veh.ay_max, b
        )
    return out


ACCEL_HELD_S = (1.0, 2.0)
"""How long an accelerating rider goes on accelerating in the logged ``t_over_a*`` features, s."""
KINEMATICS = (
    "need_decel",
    "t_over",
    "t_over_coast",
    *(f"t_over_a{held:g}" for held in ACCEL_HELD_S),
    "t_brake2",
    "t_brake2_coast",
    "t_brake3",
    "t_brake3_coast",
)


def features(results: list[FrameResult], config: WarningConfig) -> dict[str, np.ndarray]:
    """Per frame: what the warning decision read (:func:`~curveguard.pipeline.relevel.log_frames`),
    the estimated acceleration, whether the rule forced the plan to danger (failed or violated) or
    it was cut short, the route's curvature at the estimated position, and the road's demands of
    :func:`kinematics` (NaN without a plan)."""
    cols: dict[str, list] = {k: [] for k in ("accel", "forced", "cut", "held", "curvature", *KINEMATICS)}
    for r in results:
        forced, cut = False, False
        kin = dict.fromkeys(KINEMATICS, math.nan)
        if r.plan is not None:
            facts = plan_facts(r.plan, config)
            kin = kinematics(r.plan, r.speed_mps, r.accel_mps2)
            cut = facts.status.cut_short
            forced = not cut and plan_level(replace(facts, jerk_now_mps3=0.0), config) == Level.DANGER
        row = {"accel": r.accel_mps2, "forced": forced, "cut": cut, "held": r.status == HELD,
               "curvature": r.curvature, **kin}  # fmt: skip
        for key, value in row.items():
            cols[key].append(value)
    return {**log_frames(results, config), **{k: np.asarray(v) for k, v in cols.items()}}


def act_feature(rec: dict[str, np.ndarray], accel_for_s: float) -> np.ndarray:
    """The logged time to act (per frame) for an acceleration kept ``accel_for_s`` seconds: the
    rule's own (``t_act``, for the run's ``act_brake_mps2``) for the runs' ``act_accel_for_s``;
    for others, the time before a grip speed is exceeded (``act_brake_mps2`` inf), the only other
    these logs hold."""
    if "run_act_accel_for_s" in rec and accel_for_s == float(rec["run_act_accel_for_s"][0]):
        return rec["t_act"]
    key = (
        "t_over"
        if accel_for_s == math.inf
        else "t_over_coast"
        if accel_for_s == 0
        else f"t_over_a{accel_for_s:g}"
    )
    if key not in rec:
        raise SystemExit(f"the frames have no {key}: rerun bench_warnings.py for this time to act")
    return rec[key]


def relevel(
    rec: dict[str, np.ndarray],
    config: WarningConfig,
    gate: np.ndarray | None = None,
    extra_danger: np.ndarray | None = None,
) -> np.ndarray:
    """The shown levels of a ride's logged frames under ``config``
    (:func:`curveguard.pipeline.relevel.relevel`), with the time to act of its ``act_accel_for_s``
    (:func:`act_feature`) or, where ``gate`` (per frame) is given, the jerk rule's danger shown only
    where it is true."""
    run_b = float(rec["run_act_brake_mps2"][0]) if "run_act_brake_mps2" in rec else math.inf
    same_accel = (
        "run_act_accel_for_s" in rec and float(rec["run_act_accel_for_s"][0]) == config.act_accel_for_s
    )
    if gate is None and (config.act_brake_mps2 != run_b or (math.isfinite(run_b) and not same_accel)):
        raise SystemExit(
            "bench_warnings.py logs the time to act of its run's braking only: replay eval_warnings.py's store"
        )
    t_act = np.where(gate, 0.0, math.inf) if gate is not None else act_feature(rec, config.act_accel_for_s)
    return replay(rec, config, t_act, extra_danger)


def one_ride(
    job: tuple[str, int, float, str, Variant],
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], dict[str, np.ndarray]]:
    name, seed, seconds, perception, variant = job
    run = oracle_results if perception == "oracle" else model_results
    with tempfile.TemporaryDirectory() as tmp:
        opts = ride_options(seconds, variant, video=perception == "models")
        map_path, dem = write_benchmark_ride(tmp, name, seed, opts)
        results = run(Path(tmp), map_path, dem, seconds, variant)
        return features(results, variant.warning_config()), read_curves(tmp), read_truth(tmp)


CAUSES = (
    "limit broken or no optimum",
    "solve cut short",
    "rider accelerating",
    "plan brakes < 1.5 m/s²",
    "plan brakes ≥ 1.5 m/s²",
    "other",
)


def false_causes(recs: list, curves: list, levels: list[np.ndarray], confirm_s: float) -> dict[str, int]:
    """Each false danger by what raised it, from the plans over the confirmation time before its
    onset: a plan that broke a limit or found no optimum; a solve cut short (the last level held);
    else the jerk rule, with the rider accelerating (estimated a > 0.5 m/s²) or with a plan braking
    less, or more, than 1.5 m/s² within the brake window."""
    counts = dict.fromkeys(CAUSES, 0)
    for r, c, lv in zip(recs, curves, levels, strict=True):
        for t in false_onsets(r["time"], lv, c):
            near = (r["time"] >= t - confirm_s - 0.05) & (r["time"] <= t) & (r["raw"] == "danger")
            if not near.any():
                counts["other"] += 1
            elif r["forced"][near].any():
                counts["limit broken or no optimum"] += 1
            elif r["cut"][near].any():
                counts["solve cut short"] += 1
            elif np.nanmedian(r["accel"][near]) > 0.5:
                counts["rider accelerating"] += 1
            elif np.nanmin(r["min_accel"][near]) > -1.5:
                counts["plan brakes < 1.5 m/s²"] += 1
            else:
                counts["plan brakes ≥ 1.5 m/s²"] += 1
    return counts


def score(recs: list, curves: list, levels: list[np.ndarray]) -> dict[str, float | int | None]:
    qs = [
        warning_quality(r["time"], lv, r["speed"], c) for r, c, lv in zip(recs, curves, levels, strict=True)
    ]
    dangerous = sum(q.dangerous for q in qs)
    warned = sum(q.warned for q in qs)
    leads = [x for q in qs for x in q.lead_times_s if x >= 3.0]
    false = sum(q.false_dangers for q in qs)
    km = sum(q.safe_km for q in qs)
    safe, safe_warned = sum(q.safe_approaches for q in qs), sum(q.safe_warned for q in qs)
    frames = [r["time"].size for r in recs]
    return {
        "dangerous": dangerous, "unscored": sum(q.unscored for q in qs), "warned_3s": warned,
        "warned_any": sum(q.warned_any for q in qs), "warned_share": warned / dangerous if dangerous else None,
        "median_lead_s": float(np.median(leads)) if leads else None, "false_dangers": false, "safe_km": km,
        "false_per_100km": 100 * false / km if km else None,
        "too_fast": sum(q.too_fast for q in qs), "too_fast_warned_3s": sum(q.too_fast_warned for q in qs),
        "safe_approaches": safe, "safe_warned_3s": safe_warned,
        "safe_warned_share": safe_warned / safe if safe else None,
        "danger_share": float(np.average([q.danger_share for q in qs], weights=frames)) if sum(frames) else None,
    }  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rides", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=90.0)
    ap.add_argument("--sets", default="procedural,ecrins")
    ap.add_argument("--seed-offset", type=int, default=0, help="Another set of rides (a check set: e.g. 50).")
    ap.add_argument("--perception", choices=("oracle", "models"), default="oracle")
    ap.add_argument("--jobs", type=int, default=2, help="Rides simulated and analysed at once.")
    ap.add_argument("--accel-weight", type=float, default=Variant().accel_weight, help="The plans' q_a.")
    ap.add_argument("--time-weight", type=float, default=Variant().time_weight, help="The plans' q_t.")
    ap.add_argument(
        "--jerk-yaw-weight", type=float, default=Variant().jerk_yaw_weight, help="The plans' r_ψ."
    )
    ap.add_argument(
        "--horizon-m", type=float, default=Variant().horizon_m, help="Look-ahead of each plan, m."
    )
    ap.add_argument("--no-slope", action="store_true", help="Plan as if the road were flat.")
    ap.add_argument("--no-lane-limits", action="store_true", help="Lane limits without the rider's lean.")
    ap.add_argument(
        "--plan-period", type=float, default=Variant().plan_period_s, help="Time between plans, s."
    )
    ap.add_argument("--gps-hz", type=float, default=Variant().gps_rate_hz, help="The rides' GPS fix rate.")
    ap.add_argument("--steady-lean", action="store_true", help="The kinematic rider of earlier versions.")
    ap.add_argument(
        "--late-brake-share", type=float, default=Variant().late_brake_share,
        help="Share of the too-fast approaches braked late (0: the rider of earlier versions).",
    )  # fmt: skip
    ap.add_argument(
        "--accel-change-s", type=float, default=Variant().accel_change_s,
        help="How gradually the rider changes his acceleration, s (0: at once).",
    )  # fmt: skip
    ap.add_argument(
        "--act-within-s", type=float, default=Variant().act_within_s, help="The time to act, s (inf: off)."
    )
    ap.add_argument(
        "--true-state", action="store_true", help="Plans start from the ride's true speed and acceleration."
    )
    ap.add_argument(
        "--true-fixes", action="store_true", help="The ride's true position and speed at 30 Hz for its GPS."
    )
    ap.add_argument(
        "--act-accel-for-s", type=float, default=Variant().act_accel_for_s,
        help="How long an accelerating rider is taken to go on accelerating in the time to act, s (inf: earlier versions).",
    )  # fmt: skip
    ap.add_argument("--no-gyro", action="store_true", help="The plans' roll rate from the camera alone.")
    ap.add_argument("--no-imu", action="store_true", help="GPS alone: the rides' accelerometer not fused.")
    ap.add_argument(
        "--route-jitter-m", type=float, default=None,
        help="Smooth the matched route for this much map node noise, m (default: read from the nodes).",
    )  # fmt: skip
    ap.add_argument(
        "--map-jitter-m", type=float, default=Variant().map_jitter_m,
        help="Node noise of the procedural rides' maps, m.",
    )  # fmt: skip
    ap.add_argument("--out", default="warnings", help="Result name under benchmarks/results/.")
    args = ap.parse_args()
    variant = Variant(
        args.accel_weight, args.time_weight, args.jerk_yaw_weight, args.horizon_m, not args.no_slope,
        not args.no_lane_limits, args.plan_period, args.gps_hz, "steady" if args.steady_lean else "balanced",
        args.late_brake_share, args.accel_change_s, args.true_fixes, args.act_within_s, args.true_state,
        not args.no_imu, args.route_jitter_m, args.map_jitter_m,
    )  # fmt: skip
    variant = replace(variant, act_accel_for_s=args.act_accel_for_s, gyro=not args.no_gyro)
    config = variant.warning_config()
    result: dict[str, object] = {
        "machine": machine(), "rides_per_set": args.rides, "seconds": args.seconds,
        "seed_offset": args.seed_offset, "perception": args.perception, "variant": asdict(variant),
        "sets": {},
    }  # fmt: skip
    for name in args.sets.split(","):
        t0 = time.perf_counter()
        jobs = [
            (name, args.seed_offset + k, args.seconds, args.perception, variant) for k in range(args.rides)
        ]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            done = list(pool.map(one_ride, jobs))
        recs, curves, truths = [d[0] for d in done], [d[1] for d in done], [d[2] for d in done]
        shown = score(recs, curves, [r["level"] for r in recs])
        measure = summarise([
            measure_ride(r["time"], r["level"], tr, c, Vehicle().ay_max)
            for r, c, tr in zip(recs, curves, truths, strict=True)
        ])  # fmt: skip
        print(f"{name:10s} measure (DESIGN §8): {measure}", flush=True)
        print(f"{name:10s} as shown: {shown}", flush=True)
        rows: list[dict] = []
        agree, causes = None, None
        if args.perception == "oracle":  # analyze_ride keeps only some plans: no re-levelling there
            agree = float(np.mean(np.concatenate([relevel(r, config) == r["level"] for r in recs])))
            for floor in FLOORS:
                rows.append(
                    {
                        "brake_floor": floor,
                        **score(recs, curves, [relevel(r, with_floor(config, floor)) for r in recs]),
                    }
                )
                print(f"{name:10s} floor {floor:.1f} m/s²: {rows[-1]}", flush=True)
            for refractory in REFRACTORY_S:
                levels = [relevel(r, with_refractory(config, refractory)) for r in recs]
                rows.append({"brake_floor": config.brake_floor_mps2, "refractory_s": refractory,
                             **score(recs, curves, levels)})  # fmt: skip
                print(f"{name:10s} refractory {refractory:.0f} s: {rows[-1]}", flush=True)
            print(f"{name:10s} re-levelled at the default floor, {agree:.1%} of frames agree with the shown")
            # every frame's features and every ride's curves, for policy studies without replanning
            with atomic_path(RESULTS / f"{args.out}_{name}_frames.npz") as tmp:
                np.savez_compressed(
                    tmp,
                    **{f"ride{i}_{k}": v for i, r in enumerate(recs) for k, v in r.items()},
                    **{
                        f"ride{i}_curve_{k}": np.asarray(v)
                        for i, c in enumerate(curves)
                        for k, v in c.items()
                    },
                )
            causes = false_causes(recs, curves, [r["level"] for r in recs], config.policy.confirm_s)
            print(f"{name:10s} false dangers by cause: {causes}")
        result["sets"][name] = {  # type: ignore[index]
            "shown": shown,
            "measure": measure,
            "false_causes": causes,
            "relevel_agreement": agree,
            "rows": rows,
            "seconds_taken": time.perf_counter() - t0,
        }
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
