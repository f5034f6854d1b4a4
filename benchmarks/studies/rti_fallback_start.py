"""Where a real-time iteration is rejected, what should IPOPT's full solve start from?

Simulated 90 s rides without a camera are fed to the live engine on the ride's own clock (no
sockets, no deadline: every plan bounded by iterations alone, so the figures are the same on any
machine), on the most probable path and along the ride's track as a planned route, with the live
path's planner (solver ``rti``, the live stream settings). Every plan whose SQP steps were rejected
(residual above ``rti_tol``) is kept, and its problem solved again by IPOPT from three starts, side
by side:

- ``warm``: the shifted plan, primal and dual, with IPOPT's warm-start options (a small barrier,
  hardly any push from the bounds), as a warm IPOPT re-solve starts;
- ``primal``: the shifted plan's primal alone, with a cold start's options (the rti fallback);
- ``cold``: the planner's cold initial guess from the road alone;
- ``fatrop primal`` and ``fatrop cold``: FATROP (the structure-exploiting interior-point solver in
  CasADi's wheel, :mod:`curveguard.planning.backends.fatrop`) from the shifted plan's primal and
  from the road alone, with the planner's own options (FATROP takes no dual start and no deadline).

Iterations (median, p90, max), solve time (median, ms) and the largest |j_x*(0)| gap to the cold
solve's, per road and in all.

    python benchmarks/studies/rti_fallback_start.py [--seeds 21,40,41,42] [--seconds 90]
        [--out study_rti_fallback]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import dataclasses
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules
from _common import machine, write_result
from curveguard.planning import Planner
from curveguard.planning import solver as planner_module

STARTS = ("warm", "primal", "cold", "fatrop primal", "fatrop cold")


def rejected_steps(ride: Path, planned: bool) -> tuple[int, list[tuple[Any, Any, float]]]:
    """Plans made, and (problem, previous plan, shift) of each plan whose SQP steps were rejected,
    for the ride fed to the live engine on its own clock."""
    from curveguard.live.engine import LiveEngine
    from curveguard.live.imu import ImuDecoder
    from curveguard.live.nmea import make_decoder
    from curveguard.live.replay import ride_events
    from curveguard.live.road import planned_road
    from curveguard.live.run import LiveConfig
    from curveguard.pipeline.stream import StreamOptions, offline_planner
    from curveguard.road.maps import load_map
    from curveguard.sources.gps import clean, read_gps

    cfg = LiveConfig(ride / "map.osm", "")
    net = load_map(ride / "map.osm")
    road = planned_road(net, clean(read_gps(ride / "ride.gpx"))[0]) if planned else None
    stream = StreamOptions(horizon_m=cfg.horizon_m, plan_period_s=1.0 / cfg.plan_hz)
    engine = LiveEngine(net, offline_planner(solver=cfg.solver), planned=road, imu=True, stream=stream)
    kept: list[tuple[Any, Any, float]] = []
    made = [0]
    solve = planner_module.Planner.solve

    def watched(self: Planner, problem: Any, warm_start: Any = None, shift_m: float = 0.0) -> Any:
        sol = solve(self, problem, warm_start, shift_m)
        made[0] += 1
        if "then a full solve" in sol.solver_status:
            kept.append((problem, warm_start, shift_m))
        return sol

    planner_module.Planner.solve = watched  # type: ignore[method-assign]
    try:
        events, _ = ride_events(ride, "gpsd")
        gps, imu = make_decoder("gpsd"), ImuDecoder()
        for e in events:
            for line in e.payload.decode().splitlines():
                item = gps.feed(line) if e.kind == "gps" else imu.feed(line)
                if item is not None:
                    (engine.add_fix if e.kind == "gps" else engine.add_imu)(item, e.time_s)  # type: ignore[arg-type]
            engine.poll(e.time_s)
    finally:
        planner_module.Planner.solve = solve  # type: ignore[method-assign]
    return made[0], kept


def resolve(planner: Planner, fatrop: Planner, problem: Any, prev: Any, shift_m: float) -> dict[str, Any]:
    """The problem solved by IPOPT (``planner``) and FATROP (``fatrop``) from each start: iterations,
    ms, j_x*(0)."""
    args: dict[str, tuple[Planner, Any, dict[str, Any], Any]] = {}
    for who, name in ((planner, ""), (fatrop, "fatrop ")):
        tr = who.transcription(problem.n_steps, problem.ds_m)
        bounds = {"p": tr.parameters(problem), "lbx": tr.lbw, "ubx": tr.ubw, "lbg": tr.lbg, "ubg": tr.ubg}
        shifted = who._shifted(prev, tr, shift_m / problem.ds_m, problem)
        if not name:
            args["warm"] = (who, tr, {**bounds, **shifted}, "warm")
        args[f"{name}primal"] = (who, tr, {**bounds, "x0": shifted["x0"]}, "cold")
        args[f"{name}cold"] = (who, tr, {**bounds, "x0": who.initial_guess(problem, tr)}, "cold")
    out = {}
    for start, (who, tr, a, mode) in args.items():
        sol = who._run(problem, tr, a, mode)
        out[start] = {"iterations": sol.iterations, "ms": 1e3 * sol.solve_time_s, "jerk": sol.jerk_now_mps3,
                      "solved": sol.solved, "status": sol.solver_status}  # fmt: skip
    return out


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"fallbacks": len(rows)}
    for start in STARTS:
        it = np.array([r[start]["iterations"] for r in rows], dtype=float)
        ms = np.array([r[start]["ms"] for r in rows])
        gap = [
            abs(r[start]["jerk"] - r["cold"]["jerk"])
            for r in rows
            if r[start]["solved"] and r["cold"]["solved"]
        ]
        out[start] = {
            "iterations_median": float(np.median(it)) if it.size else math.nan,
            "iterations_p90": float(np.percentile(it, 90)) if it.size else math.nan,
            "iterations_max": int(it.max()) if it.size else 0,
            "ms_median": float(np.median(ms)) if ms.size else math.nan,
            "unsolved": sum(not r[start]["solved"] for r in rows),
            "jerk_gap_to_cold_max_mps3": max(gap, default=0.0),
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="21,40,41,42")
    ap.add_argument("--seconds", type=float, default=90.0)
    ap.add_argument("--out", default="study_rti_fallback")
    args = ap.parse_args()
    from curveguard.live.run import LiveConfig
    from curveguard.pipeline.stream import offline_planner
    from curveguard.sim.ride import RideOptions, write_ride

    planner = offline_planner(solver=LiveConfig.solver)
    planner = Planner(dataclasses.replace(planner.options, solver="ipopt"))
    fatrop = Planner(dataclasses.replace(planner.options, solver="fatrop"))
    by_road: dict[str, list[dict[str, Any]]] = {"most probable path": [], "planned route": []}
    plans: dict[str, int] = dict.fromkeys(by_road, 0)
    with tempfile.TemporaryDirectory(prefix="curveguard-rti-fallback-") as tmp:
        for seed in (int(s) for s in args.seeds.split(",")):
            ride = Path(tmp) / str(seed)
            write_ride(ride, RideOptions(seconds=args.seconds, video=False), seed, progress=False)
            for road in by_road:
                made, kept = rejected_steps(ride, planned=road == "planned route")
                plans[road] += made
                by_road[road] += [{"seed": seed, **resolve(planner, fatrop, *case)} for case in kept]
                print(f"seed {seed}, {road}: {made} plans, {len(kept)} rejected steps", flush=True)
    result = {
        "machine": machine(), "seeds": args.seeds, "seconds": args.seconds, "plans": plans,
        "roads": {road: summary(rows) for road, rows in by_road.items()},
        "all": summary([r for rows in by_road.values() for r in rows]),
        "cases": by_road,
    }  # fmt: skip
    for name, s in [*result["roads"].items(), ("all", result["all"])]:
        print(name, s["fallbacks"], "fallbacks:", ", ".join(
            f"{k} {s[k]['iterations_median']:.0f}/{s[k]['iterations_p90']:.0f}/{s[k]['iterations_max']} it, "
            f"{s[k]['ms_median']:.0f} ms" for k in STARTS))  # fmt: skip
    print(write_result(args.out, result))


if __name__ == "__main__":
    main()
