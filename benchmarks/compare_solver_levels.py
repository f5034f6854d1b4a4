"""Do two solvers give the same warnings? The frames of two ride stores of
``eval_warnings.py`` (the same rides, planned by two solvers: ``--solver ipopt --out A`` and
``--solver rti --out B``) compared frame by frame: the shown and raw levels, each difference listed
with both plans' status, j_x*(0) and its cause (``cause``); the j_x*(0) gap and the raw level
differences over the frames both planned and accepted; and each store's planning cost (CPU-s per
km, from its run's result).

    python benchmarks/compare_solver_levels.py --a solver_agree_ipopt --b solver_agree_rti
        [--split tuning] [--seconds 120] [--out solver_levels]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS, machine, write_result

JERK_TOL_MPS3 = 0.02
"""The agreement asked of j_x*(0) (issue 22), m/s³."""

CONVERGED = ("optimal", "acceptable")
"""Frame statuses of a plan made at that frame and accepted (IPOPT converged, or the real-time
iteration's residual within its bound)."""

UNCONVERGED = ("iteration limit", "deadline missed", "infeasible", "failed")
"""Frame statuses of a plan made at that frame and not accepted (``planning.status.SolveStatus``)."""


def frames(folder: Path) -> dict[str, np.ndarray]:
    import pyarrow.parquet as pq

    return {k: np.asarray(v) for k, v in pq.read_table(folder / "frames.parquet").to_pydict().items()}


def compare_ride(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> dict[str, Any]:
    """Level differences and the j_x*(0) gap of one ride's frames under the two solvers."""
    if a["time"].size != b["time"].size or not np.allclose(a["time"], b["time"]):
        raise SystemExit("the two stores' rides have different frames: not the same rides")
    shown = np.nonzero(a["level"] != b["level"])[0]
    raw = np.nonzero(a["raw"] != b["raw"])[0]
    both = np.isfinite(a["jerk"]) & np.isfinite(b["jerk"])
    gap = np.abs(a["jerk"][both] - b["jerk"][both])
    solved = np.isin(a["status"], CONVERGED) & np.isin(b["status"], CONVERGED)
    solved_gap = np.abs(a["jerk"][solved] - b["jerk"][solved])
    return {
        "frames": int(a["time"].size),
        "planned_both": int(both.sum()),
        "jerk_gap_max_mps3": float(gap.max()) if gap.size else 0.0,
        "jerk_within_tol": int((gap <= JERK_TOL_MPS3).sum()),
        "solved_both": int(solved.sum()),
        "solved_jerk_within_tol": int((solved_gap <= JERK_TOL_MPS3).sum()),
        "solved_raw_differences": int((a["raw"][solved] != b["raw"][solved]).sum()),
        "shown_differences": [difference(a, b, int(i)) for i in shown],
        "raw_differences": int(raw.size),
        "a_status_counts": counts(a["status"]),
        "b_status_counts": counts(b["status"]),
    }


def difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray], i: int) -> dict[str, Any]:
    """Frame ``i`` under both solvers: its time, shown and raw levels, statuses and j_x*(0)."""
    row: dict[str, Any] = {"time_s": float(a["time"][i])}
    for side, f in (("a", a), ("b", b)):
        row |= {side: str(f["level"][i]), f"{side}_raw": str(f["raw"][i]), f"{side}_status": str(f["status"][i]),
                f"{side}_jerk": float(f["jerk"][i])}  # fmt: skip
    return row | {"cause": cause(row)}


def cause(row: dict[str, Any]) -> str:
    """Why a frame's shown level differs: ``unconverged`` (a plan at this frame that was not
    accepted, e.g. IPOPT's iteration limit), ``cadence`` (one solver planned at this frame, the other
    held its last plan: the two plan on different frames since an earlier difference), ``raw`` (both
    planned and the plans' levels differ), or ``state`` (the same raw levels, the warning's confirm /
    clear timers set apart by an earlier difference)."""
    statuses = (row["a_status"], row["b_status"])
    if any(s in UNCONVERGED for s in statuses):
        return "unconverged"
    if statuses.count("between plans") == 1:
        return "cadence"
    return "raw" if row["a_raw"] != row["b_raw"] else "state"


def counts(values: np.ndarray) -> dict[str, int]:
    names, n = np.unique(values.astype(str), return_counts=True)
    return {str(k): int(v) for k, v in zip(names, n, strict=True)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", required=True, help="Ride store (eval_warnings --out) of the first solver.")
    ap.add_argument("--b", required=True, help="Ride store of the second solver.")
    ap.add_argument("--split", default="tuning")
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--out", default="solver_levels")
    args = ap.parse_args()
    roots = [RESULTS / name / f"{args.split}-{args.seconds:g}s" for name in (args.a, args.b)]
    names = sorted(p.name for p in roots[0].iterdir() if p.is_dir() and not p.name.startswith("."))
    missing = [n for n in names if not (roots[1] / n).is_dir()]
    if missing:
        raise SystemExit(f"{args.b} lacks {len(missing)} of the rides, e.g. {missing[0]}")
    rides = {n: compare_ride(frames(roots[0] / n), frames(roots[1] / n)) for n in names}
    runs = [json.loads((RESULTS / f"{name}_{args.split}.json").read_text()) for name in (args.a, args.b)]
    planned = sum(r["planned_both"] for r in rides.values())
    within = sum(r["jerk_within_tol"] for r in rides.values())
    solved = sum(r["solved_both"] for r in rides.values())
    causes = [d["cause"] for r in rides.values() for d in r["shown_differences"]]
    result = {
        "machine": machine(),
        "stores": {"a": args.a, "b": args.b},
        "solvers": {"a": runs[0].get("solver"), "b": runs[1].get("solver")},
        "cpu_s_per_km": {"a": runs[0].get("cpu_s_per_km"), "b": runs[1].get("cpu_s_per_km")},
        "rides": len(rides),
        "frames": sum(r["frames"] for r in rides.values()),
        "shown_differences": sum(len(r["shown_differences"]) for r in rides.values()),
        "raw_differences": sum(r["raw_differences"] for r in rides.values()),
        "planned_both": planned,
        "jerk_within_tol_share": within / planned if planned else 1.0,
        "jerk_gap_max_mps3": max((r["jerk_gap_max_mps3"] for r in rides.values()), default=0.0),
        "solved_both": solved,
        "solved_jerk_within_tol_share": sum(r["solved_jerk_within_tol"] for r in rides.values())
        / max(solved, 1),
        "solved_raw_differences": sum(r["solved_raw_differences"] for r in rides.values()),
        "difference_causes": {c: causes.count(c) for c in sorted(set(causes))},
        "per_ride": rides,
    }
    print(
        f"{result['rides']} rides, {result['frames']} frames ({result['solvers']['a']} / {result['solvers']['b']}): "
        f"{result['shown_differences']} shown and {result['raw_differences']} raw levels differ; j_x*(0) within "
        f"{JERK_TOL_MPS3} m/s³ on {100 * result['jerk_within_tol_share']:.2f} % of {planned} frames with a plan's "
        f"jerk from both, held frames included (largest gap {result['jerk_gap_max_mps3']:.4f}); on the {solved} frames both planned and "
        f"accepted, j_x*(0) within on {100 * result['solved_jerk_within_tol_share']:.2f} % and "
        f"{result['solved_raw_differences']} raw levels differ; shown differences by cause "
        f"{result['difference_causes']}; CPU-s per km {result['cpu_s_per_km']}"
    )
    for name, r in rides.items():
        for d in r["shown_differences"]:
            print(f"  {name} t={d['time_s']:.1f} s: {d['a']} / {d['b']} (raw {d['a_raw']} / {d['b_raw']}, "
                  f"status {d['a_status']} / {d['b_status']}, j {d['a_jerk']:+.3f} / {d['b_jerk']:+.3f}): {d['cause']}")  # fmt: skip
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
