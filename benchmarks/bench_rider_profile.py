"""The rider's profile read back from his rides: for each simulated rider profile
(``sim.rider.RIDER_PROFILES``), rides without a camera (GPS at 1 Hz, ``imu.csv`` with a lean logger)
analysed as ``curveguard analyze RIDE... --out DIR`` does (tasks on Dask), then
``curveguard rider-profile``'s estimate (``pipeline.rider_profile``) against the profile's own
comfortable lateral acceleration, braking and acceleration.

    python benchmarks/bench_rider_profile.py [--rides 10] [--seconds 180] [--families procedural,ecrins]
        [--seed 20000] [--workers 2] [--work DIR] [--out rider_profile]

The rides and their analyses stay in ``--work`` (default ``$TMPDIR/curveguard-rider-profile``): a
rerun analyses only what is missing, so the estimate can be made again without riding again.

Seeds 20000, 20001, … of each (family, profile): apart from the warning benchmark's (0…, 10000…).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import tempfile
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, write_result

QUANTITIES = ("lateral_mps2", "brake_mps2", "accel_mps2")


def simulate(ride: Path, family: str, profile: str, seed: int, seconds: float) -> tuple[Path, Path | None]:
    from curveguard.pipeline.demo import bundled_road
    from curveguard.sim.ride import RideOptions, write_ride
    from curveguard.sim.rider import RIDER_PROFILES

    opts = RideOptions(seconds=seconds, video=False, rider=replace(RIDER_PROFILES[profile]))
    if family == "ecrins":
        roads, dem = bundled_road()
        write_ride(ride, opts, seed, map_path=roads, dem_path=dem, progress=False)
        return Path(roads), Path(dem)
    write_ride(ride, opts, seed, progress=False)
    return ride / "map.osm", None


def main() -> None:
    import pyarrow.parquet as pq

    from curveguard.errors import InputError
    from curveguard.params import Vehicle
    from curveguard.pipeline.demo import bundled_road
    from curveguard.pipeline.rider_profile import TIMELINE_COLUMNS, profile_from_timelines, relative_error
    from curveguard.report.batch import RideTask, run_tasks
    from curveguard.sim.rider import RIDER_PROFILES

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rides", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=180.0)
    ap.add_argument("--families", default="procedural,ecrins")
    ap.add_argument("--profiles", default=",".join(RIDER_PROFILES))
    ap.add_argument("--seed", type=int, default=20000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="rider_profile")
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "curveguard-rider-profile")
    args = ap.parse_args()
    work = args.work
    cells: dict[str, Any] = {}
    t0 = time.perf_counter()
    tasks, where = [], {}
    for family in args.families.split(","):
        for profile in args.profiles.split(","):
            for k in range(args.rides):
                name = f"{family}-{profile}-{k:02d}"
                ride = work / "rides" / f"{name}-{args.seed + k}-{args.seconds:g}s"
                if not (ride / "ride.gpx").is_file():
                    map_path, dem = simulate(ride, family, profile, args.seed + k, args.seconds)
                elif family == "ecrins":
                    map_path, dem = (Path(p) for p in bundled_road())
                else:
                    map_path, dem = ride / "map.osm", None
                tasks.append(RideTask(name, ride, work / "out" / ride.name, map_path, dem))
                where.setdefault((family, profile), []).append(name)
    print(f"{len(tasks)} rides simulated in {time.perf_counter() - t0:.0f} s", flush=True)
    outcomes = run_tasks(tasks, workers=args.workers, on_done=lambda o: print(o.name, o.status, o.error))
    failed = [o.name for o in outcomes if o.status == "failed"]
    for (family, profile), names in where.items():
        tls = []
        for name in names:
            if name in failed:
                continue
            out_dir = next(t.out_dir for t in tasks if t.name == name)
            table = pq.read_table(out_dir / "timeline.parquet", columns=list(TIMELINE_COLUMNS))
            tls.append({k: np.asarray(v, float) for k, v in table.to_pydict().items()})
        try:
            est = profile_from_timelines(tls, Vehicle())
        except InputError as exc:  # too little of something: said in the result, the rest go on
            cells[f"{family}/{profile}"] = {"rides": len(tls), "error": str(exc)}
            print(f"{family:10s} {profile:7s} {exc}", flush=True)
            continue
        truth = RIDER_PROFILES[profile]
        cells[f"{family}/{profile}"] = {
            "rides": len(tls), "estimate": asdict(est),
            "truth": {q: getattr(truth, q) for q in QUANTITIES},
            "relative_error": {q: relative_error(getattr(est, q), getattr(truth, q)) for q in QUANTITIES},
        }  # fmt: skip
        e = cells[f"{family}/{profile}"]["relative_error"]
        print(
            f"{family:10s} {profile:7s} " + "  ".join(
                f"{q} {getattr(est, q):.2f} / {getattr(truth, q):.2f} ({100 * e[q]:+.0f} %)" for q in QUANTITIES
            ),
            flush=True,
        )  # fmt: skip
    errors = [abs(v) for c in cells.values() for v in c.get("relative_error", {}).values()]
    worst = max(errors) if errors and all("error" not in c for c in cells.values()) else None
    result = {
        "machine": machine(), "rides_per_cell": args.rides, "seconds_per_ride": args.seconds,
        "first_seed": args.seed, "failed": failed, "cells": cells, "worst_relative_error": worst,
        "within_10_percent": worst is not None and worst <= 0.10, "wall_s": time.perf_counter() - t0,
    }  # fmt: skip
    print("worst relative error", "–" if worst is None else f"{100 * worst:.1f} %")
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
