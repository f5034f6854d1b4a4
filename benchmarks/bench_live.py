"""``curveguard live`` at its own pace: a simulated ride without a camera (procedural road, GPS at
1 Hz, imu.csv at 100 Hz with a logger's lean) replayed through the local sockets and parsers at 1×,
along the ride's own track as a planned route and on the most probable path, 5 plans a second, with
each planner side by side (real-time iterations, IPOPT); latency
from each datum's arrival to its level (p50, p99, all frames and planned frames), frames more than
one frame period behind, plans past their deadline, and the levels against ``analyze`` of the same
ride with the same planner (equal, and where not, whether the frame missed its deadline).

    python benchmarks/bench_live.py [--seconds 120] [--seed 21] [--solvers rti,ipopt] [--out live]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, write_result


def run_mode(
    ride: Path, route: bool, offline: list[Any], deadline_s: float, plan_hz: float, solver: str
) -> dict[str, Any]:
    from curveguard.live.replay import ReplayServer
    from curveguard.live.run import LiveConfig, run_live

    server = ReplayServer(ride, speed=1.0, protocol="nmea")
    config = LiveConfig(
        ride / "map.osm", server.gps_url, imu="udp://127.0.0.1:0", route=ride / "ride.gpx" if route else None,
        sound="off", status_line=False, deadline_s=deadline_s, plan_hz=plan_hz, keep_frames=True,
        solver=solver,
    )  # fmt: skip
    s = run_live(config, replay=server)
    frames = s.results[: len(offline)]
    differ = [(a, f) for a, f in zip(offline, frames, strict=False) if a.level != f.level]
    planned = np.array([f.latency_ms for f in frames if f.result is not None and f.result.solve_ms > 0])
    solve = np.array([f.result.solve_ms for f in frames if f.result is not None and f.result.solve_ms > 0])
    return {
        "frames": len(frames),
        "latency_p50_ms": s.latency_p50_ms,
        "latency_p99_ms": s.latency_p99_ms,
        "planned_latency_p50_ms": float(np.percentile(planned, 50)),
        "planned_latency_p99_ms": float(np.percentile(planned, 99)),
        "solve_p50_ms": float(np.percentile(solve, 50)),
        "solve_p99_ms": float(np.percentile(solve, 99)),
        "plan_hz": plan_hz,
        "solver": solver,
        "behind": s.counts["behind"],
        "skipped": s.counts["skipped"],
        "deadline_missed": s.deadline_missed,
        "waited_out": s.counts["waited_out"],
        "roads_built": s.counts["roads_built"],
        "levels_equal": len(frames) - len(differ),
        "levels_differ_at_missed_deadline": sum(f.missed_deadline for _, f in differ),
        "levels_differ_at_skipped": sum(f.status == "behind" for _, f in differ),
        "levels_differ_otherwise": sum(not f.missed_deadline and f.status != "behind" for _, f in differ),
        "levels": s.levels,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=21)
    ap.add_argument("--deadline-ms", type=float, default=300.0)
    ap.add_argument("--solvers", default="rti,ipopt", help="the planners to run, side by side")
    ap.add_argument("--out", default="live")
    args = ap.parse_args()
    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
    from curveguard.pipeline.stream import StreamOptions
    from curveguard.sim.ride import RideOptions, write_ride

    with tempfile.TemporaryDirectory(prefix="curveguard-bench-live-") as tmp:
        ride = Path(tmp)
        write_ride(ride, RideOptions(seconds=args.seconds, video=False), args.seed, progress=False)
        solvers = args.solvers.split(",")
        offline = {
            solver: analyze_ride(ride, ride / "map.osm", options=AnalyzeOptions(
                stream=StreamOptions(plan_period_s=0.2), solver=solver), progress=False).results
            for solver in solvers
        }  # fmt: skip
        runs = {}
        for solver in solvers:
            for where, route in (("planned route", True), ("most probable path", False)):
                name = f"{solver}, {where}, 5 Hz"
                runs[name] = run_mode(ride, route, offline[solver], args.deadline_ms / 1000.0, 5.0, solver)
                print(name, runs[name], flush=True)
    offline_solve = {
        f"{solver}, 5 Hz": {q: float(np.percentile([r.solve_ms for r in res if r.solve_ms > 0], v))
                            for q, v in (("p50_ms", 50), ("p99_ms", 99))}
        for solver, res in offline.items()
    }  # fmt: skip
    result = {
        "machine": machine(), "seconds": args.seconds, "seed": args.seed, "deadline_ms": args.deadline_ms,
        "offline_frames": len(next(iter(offline.values()))), "offline_solve": offline_solve, "runs": runs,
    }  # fmt: skip
    print(write_result(args.out, result))


if __name__ == "__main__":
    main()
