"""How well the live path forecasts the measure's point of no return, approach by approach.

For every warnable dangerous approach of a stored warning evaluation (``eval_warnings.py``; its
``*_approaches.parquet``), the frames 2–4 s before the measure's t_PNR(2 m/s²)
(``pipeline.measure.no_return_time``: braking eased by the g-g ellipse on the line the rider rode)
each forecast it as their own time plus the time to act they logged for braking at b
(``WarningConfig.act_brake_mps2``: :func:`curveguard.warning.time_to_brake_s` on the map's road
ahead, the grip speed √(a_y,max/|κ|) met at full braking; b = inf: the time before the held speed
exceeds a grip speed). The forecast error is the median of those frames' forecasts minus t_PNR(2),
s (> 0: the forecast is late); "none" counts approaches where no such frame forecast one: "no
braking" where planned frames did not (the map's road ahead asks for no braking at b then), "no
plan" where no frame there had a plan. By the gate alone (a broken limit, no optimum or a held
danger warn past it), a time-to-act gate of T s warns in time only where the error is below
T − 1.5 s − the confirmation time, so the spread of the error, not its median, bounds what any
single T can do.

    python benchmarks/studies/pnr_forecast.py --store warning_pnr --split tuning [--out study_pnr_forecast]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path as _Path
from typing import Any

import numpy as np

sys.path.insert(0, str(_Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules

from _common import RESULTS, machine, write_result
from eval_warnings import ACT_BRAKES_MPS2, read_ride

BEFORE_S = (2.0, 4.0)
"""The frames that forecast: this many seconds before the measure's point of no return, s."""


def forecast_error(frames: dict[str, np.ndarray], t_pnr_s: float, brake_mps2: float) -> float:
    """Median over the frames in :data:`BEFORE_S` before ``t_pnr_s`` of (frame time + logged time to
    act for ``brake_mps2``) − ``t_pnr_s``, s; inf where planned frames there forecast none, NaN where
    none of them had a plan."""
    from curveguard.pipeline.relevel import time_to_act_column

    t, left = frames["time"], frames[time_to_act_column(brake_mps2)]
    near = (t >= t_pnr_s - BEFORE_S[1]) & (t <= t_pnr_s - BEFORE_S[0])
    if not (near & ~np.isnan(left)).any():
        return float("nan")
    near &= np.isfinite(left)
    return float(np.median(t[near] + left[near]) - t_pnr_s) if near.any() else float("inf")


def main() -> None:
    import pyarrow.parquet as pq

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default="warning_pnr", help="An eval_warnings.py store (its --out).")
    ap.add_argument("--split", default="tuning")
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--out", default="study_pnr_forecast")
    args = ap.parse_args()
    root = RESULTS / args.store / f"{args.split}-{args.seconds:g}s"
    rows = pq.read_table(RESULTS / f"{args.store}_{args.split}_approaches.parquet").to_pylist()
    frames = {name: read_ride(root / name)["frames"] for name in {r["ride"] for r in rows}}
    result: dict[str, Any] = {"machine": machine(), "store": args.store, "split": args.split,
                              "approaches": len(rows), "by_braking": {}}  # fmt: skip
    print(f"{len(rows)} warnable dangerous approaches; forecast error of t_PNR(2), s (> 0: late)")
    for b in ACT_BRAKES_MPS2:
        err = np.array([forecast_error(frames[r["ride"]], r["t_pnr2_s"], b) for r in rows])
        by_family: dict[str, Any] = {}
        for family in sorted({r["family"] for r in rows}):
            e = err[[r["family"] == family for r in rows]]
            fin = e[np.isfinite(e)]
            by_family[family] = {"n": int(e.size), "no_braking": int(np.isinf(e).sum()),
                                 "no_plan": int(np.isnan(e).sum()),
                                 "median_s": float(np.median(fin)) if fin.size else None}  # fmt: skip
        fin = err[np.isfinite(err)]
        q = np.percentile(fin, [10, 25, 50, 75, 90]).round(2).tolist() if fin.size else []
        none = {"no_braking": int(np.isinf(err).sum()), "no_plan": int(np.isnan(err).sum())}
        result["by_braking"][f"{b:g}"] = {**none, "p10_25_50_75_90_s": q, "by_family": by_family}
        print(f"  b = {b:g} m/s²: {none}, p10/25/50/75/90 {q}")
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
