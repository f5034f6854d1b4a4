"""Many rides at once (``curveguard analyze RIDE... --out DIR``'s tasks on Dask): the same set of
simulated camera-less rides on the bundled Écrins road analysed with a ``LocalCluster`` of 1 and then
of 2 single-threaded workers, side by side in one command, each into a fresh folder; the speed-up,
the cost per km ridden, and a check that both runs give the same table.

    python benchmarks/bench_season.py [--rides 4] [--seconds 90] [--seed 600] [--out season]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core per worker

import argparse
import csv
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, write_result


def main() -> None:
    from curveguard.pipeline.demo import bundled_road
    from curveguard.report.batch import RideTask, run_tasks, write_summary
    from curveguard.sim.ride import RideOptions, write_ride

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rides", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=90.0)
    ap.add_argument("--seed", type=int, default=600, help="First seed (apart from the warning rides').")
    ap.add_argument("--out", default="season")
    args = ap.parse_args()
    roads, dem = bundled_road()
    work = Path(tempfile.mkdtemp(prefix="season-"))
    runs: dict[str, Any] = {}
    try:
        rides = {}
        for k in range(args.rides):
            ride = work / "rides" / f"ride{args.seed + k}"
            write_ride(ride, RideOptions(seconds=args.seconds, video=False), args.seed + k,
                       map_path=roads, dem_path=dem, progress=False)  # fmt: skip
            rides[ride.name] = ride
        tables = {}
        for workers in (1, 2):
            out = work / f"out{workers}"
            tasks = [RideTask(name, path, out / name, Path(roads), Path(dem)) for name, path in rides.items()]
            t0 = time.perf_counter()
            outcomes = run_tasks(tasks, workers=workers)
            wall = time.perf_counter() - t0
            rows = write_summary(out / "summary.csv", outcomes)
            km = sum(float(r["km"]) for r in rows if r["status"] == "ok")
            runs[f"{workers} worker{'s' if workers > 1 else ''}"] = {
                "workers": workers, "wall_s": wall, "rides": len(rows),
                "failed": sum(r["status"] == "failed" for r in rows), "km": km,
                "wall_s_per_km": wall / km if km else None,
                "cpu_s_per_km": workers * wall / km if km else None,
            }  # fmt: skip
            tables[workers] = list(csv.DictReader((out / "summary.csv").read_text().splitlines()))
            print(f"{workers} worker(s): {wall:.1f} s for {len(rows)} rides, {km:.2f} km", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    one, two = runs["1 worker"], runs["2 workers"]
    result = {
        "machine": machine(),
        "rides": args.rides, "seconds_per_ride": args.seconds, "first_seed": args.seed, "runs": runs,
        "speedup_1_to_2": one["wall_s"] / two["wall_s"],
        "same_table": tables[1] == tables[2],
    }  # fmt: skip
    print(f"speed-up 1 → 2 workers: {result['speedup_1_to_2']:.2f}; same table: {result['same_table']}")
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
