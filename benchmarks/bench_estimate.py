"""Along-track estimation against the simulator's truth: the speed and acceleration that the live
path would start its plans from, per filter setting, on the rides of ``bench_warnings.py`` (the same
seeds; GPS and truth only, no video and no planning, so it is quick).

At every 10 Hz frame the filter's state (prediction from the last fix, DESIGN §2) is turned into the
bike's speed with the true lateral offset (u = ṡ·(1 − nκ)) and compared with the true speed and
acceleration. Reported per setting: RMS and 95th percentile of the speed error, RMS of the
acceleration error, and the RMS speed error in tight bends (|κ| > 1/50 m⁻¹), where a start speed
that is too low makes the plan's steady-turn yaw rate g·tan φ/u too high.

A fourth field of a setting fuses the ride's accelerometer (``imu.csv``, means over each 0.1 s, as
``analyze`` feeds it) with that error per sample, m/s² (0 or absent: GPS alone). ``--camera-imu``
turns the sensor's three axes by a random rotation per ride, as a camera's accelerometer (a GoPro's)
would read them, and finds the forward axis against the GPS speed as ``analyze`` does
(``sources/mounting.py``); it prints the found axis's angle to the sensor's own per ride. Every row
also gives the RMS error of the roll rate the plans start from against the ride's, the true roll
put through the live path's filter (oracle perception); ``--gyro`` feeds the ride's gyroscope
(``gx``) with the accelerometer.

    python benchmarks/bench_estimate.py [--rides 6] [--seconds 120] [--gps-hz 1] [--seed-offset 0]
        [--settings 0.3:inf,10:1.5,10:1.5:0.5:1] [--camera-imu] [--gyro]
        (jerk PSD (m/s³)²/Hz : acceleration τ s [: speed σ m/s [: accelerometer σ m/s²]])
"""

from __future__ import annotations

import argparse
import math
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from _common import machine, write_result
from bench_warnings import Variant, matched_route, ride_options, write_benchmark_ride
from curveguard.pipeline.estimate import EstimatorOptions
from curveguard.pipeline.stream import RideStream, SensorFeed, StreamOptions, offline_planner
from curveguard.sources.imu import read_imu_csv, window_means


def camera_forward(imu_csv: Path, trace: object, seed: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The ride's sensor turned by a random rotation (seeded by ``seed``), its forward axis found
    against the trace's GPS speed: sample times, forward specific force, and the found axis's angle
    to the sensor's x axis, degrees."""
    from scipy.spatial.transform import Rotation

    from curveguard.sources.mounting import calibrate_forward

    table = np.loadtxt(imu_csv, delimiter=",", skiprows=1)
    turn = Rotation.random(random_state=seed)
    camera = turn.apply(table[:, 1:4])
    m = calibrate_forward(table[:, 0], camera, trace.time_s, trace.speed_mps)  # type: ignore[attr-defined]
    angle = float(np.degrees(np.arccos(np.clip(m.forward @ turn.apply([1.0, 0.0, 0.0]), -1.0, 1.0))))
    return table[:, 0], m.forward_mps2(camera), angle


def ride_errors(
    name: str,
    seed: int,
    seconds: float,
    gps_hz: float,
    settings: list[tuple[float, ...]],
    planner: object,
    camera_imu: bool = False,
    with_gyro: bool = False,
) -> dict[tuple[float, ...], dict[str, np.ndarray]]:
    import pyarrow.parquet as pq

    with tempfile.TemporaryDirectory() as tmp:
        map_path, dem_path = write_benchmark_ride(
            tmp, name, seed, ride_options(seconds, Variant(gps_rate_hz=gps_hz))
        )
        net, trace, route = matched_route(Path(tmp), map_path, dem_path)
        truth = pq.read_table(Path(tmp) / "truth.parquet").to_pydict()
        imu = read_imu_csv(Path(tmp) / "imu.csv")
        imu_time, imu_forward = imu.time_s, imu.forward_mps2
        if camera_imu:
            imu_time, imu_forward, angle = camera_forward(Path(tmp) / "imu.csv", trace, seed)
            print(
                f"{name} ride {seed}: the camera's forward axis found {angle:.1f}° off the sensor's",
                flush=True,
            )
    imu_t, imu_mean, imu_n = window_means(imu_time, imu_forward, 0.1)
    gyro: tuple[np.ndarray, ...] = ()
    if with_gyro and imu.roll_rate_rps is not None:
        gyro = window_means(imu.time_s, imu.roll_rate_rps, 0.1)[:2]
    roll_rate = np.gradient(np.asarray(truth["roll"]), np.asarray(truth["time"]))
    t_all = np.asarray(truth["time"])
    frames = np.arange(0, t_all.size, 3)  # 30 fps truth → 10 Hz
    frames = frames[t_all[frames] <= seconds]
    prof = route.profile
    out = {}
    for setting in settings:
        jerk_psd, tau = setting[:2]
        speed_sigma = setting[2] if len(setting) > 2 else EstimatorOptions().speed_sigma_mps
        imu_sigma = setting[3] if len(setting) > 3 else 0.0
        est = EstimatorOptions(
            jerk_psd=jerk_psd, accel_tau_s=tau, speed_sigma_mps=speed_sigma,
            imu_noise_mps2=imu_sigma if imu_sigma > 0 else EstimatorOptions().imu_noise_mps2,
        )  # fmt: skip
        stream = RideStream(route, net.to_xy, planner, options=replace(StreamOptions(), estimator=est))  # type: ignore[arg-type]
        rows: dict[str, list[float]] = {"du": [], "da": [], "kappa": [], "dp": []}
        accel = (imu_t, imu_mean, imu_n, *gyro) if imu_sigma > 0 else ()
        feed = SensorFeed(trace.time_s, trace.lat, trace.lon, trace.speed_mps, *accel)
        for i in frames:
            t = float(t_all[i])
            feed.feed(stream, t)
            stream.roll(float(truth["roll"][i]), t)  # the true roll through the live path's filter
            rows["dp"].append(stream._roll_rate(t) - float(roll_rate[i]))
            s, s_rate, s_accel, ok = stream.track.state(t)
            if not ok:
                continue
            kappa = float(np.interp(s, prof.s_m, prof.curvature))
            ground = max(1.0 - float(truth["n"][i]) * kappa, 0.2)
            rows["du"].append(s_rate * ground - float(truth["speed"][i]))
            rows["da"].append(s_accel * ground - float(truth["accel"][i]))
            rows["kappa"].append(kappa)
        out[setting] = {key: np.asarray(v) for key, v in rows.items()}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rides", type=int, default=6)
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--sets", default="procedural,ecrins")
    ap.add_argument("--gps-hz", type=float, default=1.0)
    ap.add_argument("--seed-offset", type=int, default=0, help="Another set of rides (a check set: e.g. 50).")
    ap.add_argument("--settings", default="0.3:inf,1:inf,3:inf,0.3:1.5,1:1.5,1:0.7")
    ap.add_argument("--gyro", action="store_true", help="Also feed the ride's gyroscope roll rate (gx).")
    ap.add_argument(
        "--camera-imu", action="store_true", help="The sensor turned as a camera's; axis calibrated."
    )
    ap.add_argument("--out", default="estimate")
    args = ap.parse_args()
    settings = [tuple(float(v) for v in x.split(":")) for x in args.settings.split(",")]
    planner = offline_planner()  # built once; the filter alone is measured, nothing is planned
    result: dict[str, object] = {
        "machine": machine(), "gps_hz": args.gps_hz, "rides": args.rides, "seconds": args.seconds,
        "seed_offset": args.seed_offset, "camera_imu": args.camera_imu, "gyro": args.gyro, "sets": {},
    }  # fmt: skip
    for name in args.sets.split(","):
        per: dict[tuple[float, ...], list[dict[str, np.ndarray]]] = {s: [] for s in settings}
        for seed in range(args.seed_offset, args.seed_offset + args.rides):
            for key, rows in ride_errors(
                name, seed, args.seconds, args.gps_hz, settings, planner, args.camera_imu, args.gyro
            ).items():
                per[key].append(rows)
        table = []
        print(f"== {name}, GPS {args.gps_hz:g} Hz, {args.rides} rides × {args.seconds:g} s")
        print(
            "jerk PSD  accel τ  speed σ  accel σ   RMS du   P95 |du|  RMS da   RMS du in bends   RMS roll rate"
        )
        for setting, rides in per.items():
            q, tau = setting[:2]
            sigma = setting[2] if len(setting) > 2 else EstimatorOptions().speed_sigma_mps
            imu_sigma = setting[3] if len(setting) > 3 else 0.0
            du = np.concatenate([r["du"] for r in rides])
            da = np.concatenate([r["da"] for r in rides])
            dp = np.concatenate([r["dp"] for r in rides])
            bend = np.abs(np.concatenate([r["kappa"] for r in rides])) > 1 / 50
            row = {
                "jerk_psd": q, "accel_tau_s": tau, "speed_sigma_mps": sigma, "imu_sigma_mps2": imu_sigma,
                "frames": int(du.size),
                "rms_speed_mps": float(np.sqrt(np.mean(du**2))),
                "p95_speed_mps": float(np.percentile(np.abs(du), 95)),
                "rms_accel_mps2": float(np.sqrt(np.mean(da**2))),
                "rms_speed_bends_mps": float(np.sqrt(np.mean(du[bend] ** 2))) if bend.any() else math.nan,
                "bend_frames": int(bend.sum()),
                "rms_roll_rate_rps": float(np.sqrt(np.mean(dp**2))),
            }  # fmt: skip
            table.append(row)
            print(
                f"{q:8g}  {tau:7g}  {sigma:7g}  {imu_sigma:7g}   {row['rms_speed_mps']:.3f}    {row['p95_speed_mps']:.3f}     "
                f"{row['rms_accel_mps2']:.3f}    {row['rms_speed_bends_mps']:.3f} ({row['bend_frames']} frames)   "
                f"{row['rms_roll_rate_rps']:.3f}",
                flush=True,
            )
        result["sets"][name] = table  # type: ignore[index]
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
