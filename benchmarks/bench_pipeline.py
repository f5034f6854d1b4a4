"""Time per stage of the end-to-end analysis against the ride's own length: the demo's simulated
Écrins ride (480×270 video at 15 fps, analysed at 10 Hz), with the default models. The same ride is
then analysed again with a plan at every frame (``--baseline-plan-period``, default 0), side by
side, so that the effect of the plan rate is measured on one machine in one run; or, with
``--baseline-no-imu``, at the default plan rate without the ride's accelerometer.

    python benchmarks/bench_pipeline.py [--seconds 60] [--baseline-plan-period 0 | --baseline-no-imu]
        [--out pipeline]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from _common import machine, write_result
from curveguard.params import Vehicle
from curveguard.pipeline.analyze import Analysis, AnalyzeOptions, analyze_ride
from curveguard.pipeline.demo import bundled_road, run_demo
from curveguard.pipeline.measure import measure_ride, read_truth
from curveguard.pipeline.quality import read_curves
from curveguard.pipeline.stream import StreamOptions
from curveguard.report.outputs import save_analysis
from curveguard.report.overlay import overlay_to


def summary(analysis: Analysis, wall_s: float, ride_dir: Path) -> dict[str, Any]:
    tl = analysis.timeline()
    m = measure_ride(tl["time"], tl["level"], read_truth(ride_dir), read_curves(ride_dir), Vehicle().ay_max)
    ride_s = analysis.results[-1].time_s - analysis.results[0].time_s
    solves = [r for r in analysis.results if r.solve_ms > 0]
    return {
        "ride_s": ride_s,
        "frames": len(analysis.results),
        "solves": len(solves),
        "solves_over_250ms": sum(r.solve_ms > 250 for r in solves),
        "stages_s": dict(analysis.timings_s),
        "analysis_wall_s": wall_s,
        "realtime_factor": wall_s / ride_s,
        "measure": {  # DESIGN §8
            "warnable_dangerous": len(m.approaches),
            "unwarnable_dangerous": len(m.unscored),
            "in_time": sum(a.in_time for a in m.approaches),
            "lead_s": [round(float(a.lead_s), 1) for a in m.approaches if not a.missed],
            "nuisance": m.nuisance,
            "clear_km": m.clear_km,
            "clearly_safe_approaches": m.safe_approaches,
            "safe_warned": m.safe_warned,
        },
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument(
        "--baseline-plan-period", type=float, default=0.0,
        help="Plan period (s) of the side-by-side baseline run; negative: no baseline.",
    )  # fmt: skip
    ap.add_argument(
        "--baseline-no-imu", action="store_true",
        help="The baseline: the default plan rate, the ride's accelerometer left out.",
    )  # fmt: skip
    ap.add_argument("--out", default="pipeline", help="Result name under benchmarks/results/.")
    args = ap.parse_args()
    roads, dem = bundled_road()
    runs: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = run_demo(tmp, seconds=args.seconds)
        total = time.perf_counter() - t0
        ride_dir = Path(result["ride"])
        period = StreamOptions().plan_period_s
        runs[f"plan every {period:g} s (default)"] = summary(
            result["analysis"], result["analysis_wall_s"], ride_dir
        )
        options, name = None, ""
        if args.baseline_no_imu:
            options, name = AnalyzeOptions(use_imu=False), f"plan every {period:g} s, no accelerometer"
        elif args.baseline_plan_period >= 0:
            options = AnalyzeOptions(stream=replace(StreamOptions(), plan_period_s=args.baseline_plan_period))
            name = f"plan every {args.baseline_plan_period:g} s"
        if options is not None:
            t1 = time.perf_counter()
            base = analyze_ride(
                ride_dir,
                roads,
                dem,
                options=options,
                frame_sink=overlay_to(Path(tmp) / "base" / "overlay.mp4"),
            )
            save_analysis(base, Path(tmp) / "base")
            runs[name] = summary(base, time.perf_counter() - t1, ride_dir)
    for name, run in runs.items():
        print(f"== {name}: {run['solves']} solves, {run['solves_over_250ms']} over 250 ms")
        for k, v in run["stages_s"].items():
            print(f"{k:10s} {v:6.1f} s  ({1000 * v / run['frames']:.1f} ms/frame)")
        q = run["measure"]
        print(
            f"analysis wall time (reading to report, overlay included) {run['analysis_wall_s']:.1f} s "
            f"for {run['ride_s']:.1f} s of ride: {run['realtime_factor']:.2f}× real time; "
            f"{q['in_time']} of {q['warnable_dangerous']} warnable dangerous warned in time "
            f"(t_PNR(2) − onset {q['lead_s']} s), {q['nuisance']} nuisance dangers"
        )
    out = {"machine": machine(), "demo_total_s": total, "seed": result["seed"], "runs": runs}
    print(f"whole demo (simulation, rendering, analysis) {total:.0f} s")
    print("wrote", write_result(args.out, out))


if __name__ == "__main__":
    main()
