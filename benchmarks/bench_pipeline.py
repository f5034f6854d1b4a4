"""Time per stage of the end-to-end analysis against the ride's own length: the demo's simulated
Écrins ride (480×270 video at 15 fps, analysed at 10 Hz), with the default models.

    python benchmarks/bench_pipeline.py [--seconds 60]
"""

from __future__ import annotations

import argparse
import tempfile
import time

from _common import machine, write_result
from curveguard.pipeline.demo import run_demo


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=60.0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = run_demo(tmp, seconds=args.seconds)
        total = time.perf_counter() - t0
    analysis = result["analysis"]
    ride_s = analysis.results[-1].time_s - analysis.results[0].time_s
    stages = dict(analysis.timings_s)
    analysed = sum(stages.values())
    q = result["quality"]
    out = {
        "machine": machine(),
        "ride_s": ride_s,
        "frames": len(analysis.results),
        "stages_s": stages,
        "analysis_s": analysed,
        "analysis_wall_s": result["analysis_wall_s"],
        "realtime_factor": result["analysis_wall_s"] / ride_s,
        "demo_total_s": total,
        "quality": {
            "dangerous": q.dangerous,
            "warned_3s": q.warned,
            "false_dangers": q.false_dangers,
            "safe_km": q.safe_km,
        },
    }
    for k, v in stages.items():
        print(f"{k:10s} {v:6.1f} s  ({1000 * v / len(analysis.results):.1f} ms/frame)")
    wall = result["analysis_wall_s"]
    print(
        f"stages {analysed:.1f} s; analysis wall time (reading to report, overlay included) {wall:.1f} s "
        f"for {ride_s:.1f} s of ride: {wall / ride_s:.2f}× real time; whole demo {total:.0f} s"
    )
    print("wrote", write_result("pipeline", out))


if __name__ == "__main__":
    main()
