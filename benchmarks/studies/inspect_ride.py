"""Read one simulated ride of the warning benchmark frame by frame: the live path's estimate beside
the truth, the plan's level, jerk and broken limits, and the route's curvature beside the simulated
road's; at the last frame the plan is made again from the true speed and acceleration, so that an
estimation error can be told from what the plan itself wants. For reading single cases by hand (the
figures it prints are one ride's, not a benchmark's).

    python benchmarks/studies/inspect_ride.py --set ecrins --seed 0 --seconds 100 --at 62.4 [--before 2]
        [--jerk-psd 0.3 --accel-tau inf]      (the earlier filter)  [--profile 10]  (plan beside ride)
    python benchmarks/studies/inspect_ride.py --set procedural --seed 52 --seconds 120 --at 103.2 --before 2
        [--no-imu]   (GPS alone, as before the accelerometer)
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path
from pathlib import Path as _Path

import numpy as np

sys.path.insert(0, str(_Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules

from bench_warnings import Variant, matched_route, ride_imu_means, ride_options, write_benchmark_ride
from curveguard.params import GRAVITY_MPS2
from curveguard.pipeline.estimate import EstimatorOptions
from curveguard.pipeline.stream import RideStream, SensorFeed, StreamOptions, offline_planner
from curveguard.planning import PlanProblem, RiderState


def main() -> None:
    import pyarrow.parquet as pq

    from curveguard.pipeline.quality import read_curves

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--set", choices=("procedural", "ecrins"), default="ecrins")
    ap.add_argument("--seed", type=int, default=0, help="The benchmark's ride number (seed offset + k).")
    ap.add_argument(
        "--seconds", type=float, default=120.0, help="The ride's analysed length, as benchmarked."
    )
    ap.add_argument("--at", type=float, required=True, help="The frame to stop at, s.")
    ap.add_argument("--before", type=float, default=2.0, help="Frames printed before it, s.")
    ap.add_argument(
        "--jerk-psd", type=float, default=EstimatorOptions().jerk_psd, help="The filter's jerk PSD."
    )
    ap.add_argument(
        "--accel-tau", type=float, default=EstimatorOptions().accel_tau_s,
        help="The filter's acceleration correlation time, s (inf: the earlier constant acceleration).",
    )  # fmt: skip
    ap.add_argument("--no-imu", action="store_true", help="GPS alone: the ride's accelerometer not fused.")
    ap.add_argument(
        "--profile", type=float, default=0.0,
        help="Print the replanned plan beside the rider's ride every this many metres (0: not).",
    )  # fmt: skip
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        map_path, dem_path = write_benchmark_ride(tmp, args.set, args.seed, ride_options(args.seconds))
        net, trace, route = matched_route(Path(tmp), map_path, dem_path)
        truth = pq.read_table(Path(tmp) / "truth.parquet").to_pydict()
        curves = read_curves(tmp)
        means = ride_imu_means(Path(tmp), trace, Variant(imu=not args.no_imu))
    feed = SensorFeed(trace.time_s, trace.lat, trace.lon, trace.speed_mps, *means)
    for c in range(len(curves["entry_time"])):
        if args.at - 15.0 <= curves["entry_time"][c] <= args.at + 5.0:
            print(
                f"curve entered at {curves['entry_time'][c]:.1f} s: peak g-g usage as ridden "
                f"{curves['peak_grip'][c]:.2f}, {'dangerous' if curves['dangerous'][c] else 'safe'}"
            )
    planner = offline_planner()
    est = EstimatorOptions(jerk_psd=args.jerk_psd, accel_tau_s=args.accel_tau)
    stream = RideStream(route, net.to_xy, planner, options=StreamOptions(estimator=est))
    t_all = np.asarray(truth["time"])
    i, res = 0, None
    print(
        "time  status        speed est/true  accel est/true  heading plan/true  raw     j*(0)  lowest planned a (3 s)  curvature route/true  limits broken"
    )
    for i in np.arange(0, t_all.size, 3):  # 30 fps truth → 10 Hz
        t = float(t_all[i])
        if t > args.at + 1e-6:
            break
        feed.feed(stream, t)
        res = stream.push_observation(t, float(truth["offset_m"][i]), float(truth["roll"][i]))
        j = int(i)
        if t >= args.at - args.before:
            broken, low, heading = {}, math.nan, math.nan
            if res.plan is not None:
                heading = float(res.plan.state("heading")[0])
                broken = {n: round(v, 2) for n, v in res.plan.violations.items() if v > 1e-3}
                ahead = res.plan.s_m <= max(res.speed_mps, 1.0) * stream.options.warning.brake_window_s
                low = float(res.plan.state("accel")[ahead].min())
            print(
                f"{t:5.1f} {res.status[:13]:13s} {res.speed_mps:5.2f}/{truth['speed'][j]:5.2f}    "
                f"{res.accel_mps2:5.2f}/{truth['accel'][j]:5.2f}     {heading:+.4f}/{truth['heading'][j]:+.4f}    "
                f"{res.raw_level:7s} "
                f"{res.jerk_now_mps3:6.2f}  {low:6.2f}                  "
                f"{res.curvature:.4f}/{truth['curvature'][j]:.4f}       {broken}"
            )
    if res is None or not math.isfinite(res.s_m):
        raise SystemExit("no estimate at that time")
    j = int(i) - 3 if t_all[int(i)] > args.at + 1e-6 else int(i)
    prof = stream.route.profile
    grade = float(np.interp(res.s_m, prof.s_m, prof.grade))
    u, a = float(truth["speed"][j]), float(truth["accel"][j])
    state = RiderState(
        n=res.n_m, heading=float(truth["heading"][j]), roll=res.roll_rad, speed=u,
        yaw_rate=GRAVITY_MPS2 * math.tan(res.roll_rad) / u, roll_rate=float(stream.roll.rate),
        accel=a + GRAVITY_MPS2 * grade,
    )  # fmt: skip
    road = prof.ahead(res.s_m, stream.options.horizon_m, stream.options.ds_m, pad=True)
    road = road.with_(speed_limit_mps=np.maximum(road.speed_limit_mps, u + 1 + 3 * max(a, 0.0)))
    sol = planner.solve(PlanProblem(road, state, stream.vehicle, stream.weights))
    broken = {n: round(v, 2) for n, v in sol.violations.items() if v > 1e-3}
    print(
        f"replanned at {t_all[j]:.1f} s from the true speed {u:.2f} m/s and acceleration {a:.2f} m/s²: "
        f"{sol.status}, j*(0) = {sol.jerk_now_mps3:.2f} m/s³, lowest planned acceleration "
        f"{sol.state('accel').min():.2f} m/s², limits broken {broken}"
    )
    peak = float(np.abs(road.curvature).max())
    print(f"largest |curvature| of the route in the plan's {stream.options.horizon_m:.0f} m: {peak:.4f} 1/m")
    if args.profile:
        # the replanned plan beside what the rider then did, station by station (the truth's arc
        # length s, taken from the frame on: the route's stations and the simulated road's agree
        # to the along-track error)
        s_true = np.asarray(truth["s"]) - float(truth["s"][j])
        ahead = s_true >= 0
        print(
            "  Δs m  κ route/true     plan u  rider u   plan a  rider a   plan n  rider n   plan φ° rider φ°"
        )
        for ds in np.arange(0.0, min(float(sol.s_m[-1]), float(s_true[ahead][-1])), args.profile):
            row = {
                k: float(np.interp(ds, s_true[ahead], np.asarray(truth[k])[ahead]))
                for k in ("speed", "accel", "n", "roll", "curvature")
            }
            kappa = float(np.interp(ds, road.s_m - road.s_m[0], road.curvature))
            plan = {
                k: float(np.interp(ds, sol.s_m - sol.s_m[0], sol.state(k)))
                for k in ("speed", "accel", "n", "roll")
            }
            print(
                f"{ds:6.0f} {kappa:7.4f}/{row['curvature']:7.4f}  {plan['speed']:7.2f} {row['speed']:7.2f}  "
                f"{plan['accel'] - GRAVITY_MPS2 * float(np.interp(ds, road.s_m - road.s_m[0], road.grade)):7.2f} "
                f"{row['accel']:7.2f}  {plan['n']:7.2f} {row['n']:7.2f}  {math.degrees(plan['roll']):7.1f} "
                f"{math.degrees(row['roll']):7.1f}"
            )


if __name__ == "__main__":
    main()
