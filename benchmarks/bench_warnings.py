"""Warning quality on simulated rides with ground truth (issue: end to end).

Each ride is simulated (procedural country roads, or routes of the bundled Écrins layer over its
DEM), its GPX map-matched and profiled, and fed through the live path (``RideStream``) at 10 Hz.
Perception is the ride's true lane offset and roll (``--perception oracle``, quick: it isolates
estimation, planning and the warning policy) or LNet/RNet on the rendered video (``--perception
models``, slow: every frame is rendered). Reported per set: the share of dangerous approaches warned
(danger) at least 3 s before curve entry, the median lead time, and false dangers per 100 km of
safe riding; and the same scores for other danger thresholds, recomputed from the logged j_x*(0).

    python benchmarks/bench_warnings.py [--rides 4] [--seconds 90] [--sets procedural,ecrins]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import machine, write_result
from curveguard.matching.along import profile_along_trace
from curveguard.params import WarningThresholds
from curveguard.pipeline.demo import bundled_road
from curveguard.pipeline.quality import read_curves, warning_quality
from curveguard.pipeline.stream import RideStream, live_planner
from curveguard.planning.warning import Level, WarningPolicy, WarningState
from curveguard.road.elevation import Dem
from curveguard.road.maps import load_map
from curveguard.sim.ride import RideOptions, write_ride
from curveguard.sim.rider import RiderStyle
from curveguard.sources.gps import clean, read_gps


def ride_levels(ride: Path, map_path: Path, dem: Path | None) -> dict[str, np.ndarray]:
    """The live path over one simulated ride with oracle perception; per frame time, speed, shown
    level, raw j_x*(0) and the plan's lowest acceleration within the brake window."""
    import pyarrow.parquet as pq

    net = load_map(map_path)
    trace, _ = clean(read_gps(ride / "ride.gpx"))
    route, _ = profile_along_trace(net, trace, dem=Dem.read(dem) if dem else None)
    stream = RideStream(route, net.to_xy, live_planner())
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    t_all = np.asarray(truth["time"])
    frames = np.arange(0, t_all.size, 3)  # 30 fps truth → 10 Hz
    k = 0
    out: dict[str, list] = {"time": [], "speed": [], "level": [], "jerk": [], "min_accel": []}
    for i in frames:
        t = float(t_all[i])
        while k < trace.time_s.size and trace.time_s[k] <= t:
            stream.push_fix(trace.time_s[k], trace.lat[k], trace.lon[k], trace.speed_mps[k])
            k += 1
        r = stream.push_observation(t, float(truth["offset_m"][i]), float(truth["roll"][i]))
        min_accel = math.nan
        if r.plan is not None:
            ahead = r.plan.s_m <= max(r.speed_mps, 1.0) * stream.options.brake_window_s
            min_accel = float(r.plan.state("accel")[ahead].min())
        for key, value in (
            ("time", t),
            ("speed", r.speed_mps),
            ("level", r.level),
            ("jerk", r.jerk_now_mps3),
            ("min_accel", min_accel),
        ):
            out[key].append(value)
    return {key: np.asarray(v) for key, v in out.items()}


def relevel(rec: dict[str, np.ndarray], danger: float, caution: float, floor: float) -> np.ndarray:
    """Shown levels for another jerk threshold and brake floor (the deceleration, m/s², the plan must
    reach within the window for a warning), with the default policy, from the logged plans."""
    state = WarningState(WarningPolicy())
    shown = []
    for t, u, j, a in zip(rec["time"], rec["speed"], rec["jerk"], rec["min_accel"], strict=True):
        brakes = bool(np.isfinite(a) and a < -floor)
        if not (np.isfinite(j) and brakes):
            raw = Level.SAFE
        else:
            raw = Level.DANGER if j <= danger else Level.CAUTION if j < caution else Level.SAFE
        shown.append(str(state.update(float(t), raw, float(u) if np.isfinite(u) else 0.0)))
    return np.asarray(shown)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rides", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=90.0)
    ap.add_argument("--sets", default="procedural,ecrins")
    ap.add_argument("--seed-offset", type=int, default=0, help="Another set of rides (a check set: e.g. 50).")
    ap.add_argument("--out", default="warnings", help="Result name under benchmarks/results/.")
    args = ap.parse_args()
    roads, dem = bundled_road()
    variants = [(j, f) for f in (0.5, 1.0, 1.5, 2.0, 2.5) for j in (-0.5, -0.25)]
    result: dict[str, object] = {
        "machine": machine(),
        "rides_per_set": args.rides,
        "seconds": args.seconds,
        "sets": {},
    }
    for name in args.sets.split(","):
        recs, curves = [], []
        t0 = time.perf_counter()
        for seed in range(args.rides):
            with tempfile.TemporaryDirectory() as tmp:
                opts = RideOptions(seconds=args.seconds, video=False, rider=RiderStyle(danger_share=0.4))
                if name == "ecrins":
                    write_ride(
                        tmp, opts, 100 + args.seed_offset + seed, map_path=roads, dem_path=dem, progress=False
                    )
                    rec = ride_levels(Path(tmp), roads, dem)
                else:
                    write_ride(tmp, opts, 200 + args.seed_offset + seed, progress=False)
                    rec = ride_levels(Path(tmp), Path(tmp) / "map.osm", None)
                recs.append(rec)
                curves.append(read_curves(tmp))
        rows = []
        for thr, floor in variants:
            caution = WarningThresholds().caution_mps3
            qs = [
                warning_quality(r["time"], relevel(r, thr, caution, floor), r["speed"], c)
                for r, c in zip(recs, curves, strict=True)
            ]
            dangerous = sum(q.dangerous for q in qs)
            warned = sum(q.warned for q in qs)
            leads = [x for q in qs for x in q.lead_times_s]
            false = sum(q.false_dangers for q in qs)
            km = sum(q.safe_km for q in qs)
            rows.append({
                "danger_threshold": thr, "brake_floor": floor, "dangerous": dangerous, "warned_3s": warned,
                "warned_share": warned / dangerous if dangerous else None,
                "median_lead_s": float(np.median(leads)) if leads else None,
                "false_dangers": false, "safe_km": km, "false_per_100km": 100 * false / km if km else None,
            })  # fmt: skip
            print(
                f"{name:10s} j ≤ {thr:+.2f}, plan brakes > {floor:.1f} m/s²: warned ≥3 s {warned}/{dangerous}, "
                f"median lead {rows[-1]['median_lead_s']}, false {false} in {km:.1f} km"
            )
        result["sets"][name] = {"rows": rows, "seconds_taken": time.perf_counter() - t0}  # type: ignore[index]
    result["seed_offset"] = args.seed_offset
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
