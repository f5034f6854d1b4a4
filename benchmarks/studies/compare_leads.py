"""Two runs of ``bench_warnings.py`` on the same rides, dangerous approach by approach: the lead of
each (the first danger shown in the 15 s before its entry, as ``pipeline.quality`` scores it), so
that one can see which approaches a change gained or lost, and read them with ``inspect_ride.py``.
Beside each: its length, how long before the entry the comfortable point of no return lay
(``comfort_return_s``: > 0, too fast by the entry), and the second run's route's peak curvature in
the curve over the simulated road's (a short curve drawn flat shows a grip speed too high).

    python benchmarks/studies/compare_leads.py warnings_large_noimu warnings_large_imu [--set procedural]
        [--seed-offset 100]   (prints the inspect_ride seed of each ride)
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path as _Path

import numpy as np

sys.path.insert(0, str(_Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules

from study_warning_rules import load


def lead_s(rec: dict[str, np.ndarray], entry_s: float, window_s: float = 15.0) -> float:
    """Seconds from the first danger in the window before ``entry_s`` to it (NaN: none)."""
    t = rec["time"]
    shown = (t >= entry_s - window_s) & (t <= entry_s) & (rec["level"] == "danger")
    return float(entry_s - t[shown][0]) if shown.any() else math.nan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("a", help="bench_warnings result name (the baseline)")
    ap.add_argument("b", help="bench_warnings result name (the change)")
    ap.add_argument("--set", default="procedural")
    ap.add_argument("--seed-offset", type=int, default=0, help="The runs' --seed-offset.")
    args = ap.parse_args()
    recs_a, curves = load(args.a, args.set)
    recs_b, curves_b = load(args.b, args.set)
    if len(recs_a) != len(recs_b) or any(
        not np.array_equal(c["entry_time"], d["entry_time"]) for c, d in zip(curves, curves_b, strict=True)
    ):
        raise SystemExit("the two runs are not of the same rides")
    print(f"seed  entry s  length m  peak g-g  no return s  route κ / road κ  lead {args.a}  lead {args.b}")
    for i, (ra, rb, c) in enumerate(zip(recs_a, recs_b, curves, strict=True)):
        for k in np.nonzero(c["dangerous"].astype(bool))[0]:
            entry = float(c["entry_time"][k])
            scored = ra["time"][0] + 5.0 <= entry <= ra["time"][-1]
            back = float(c["comfort_return_s"][k])
            inside = (rb["time"] >= entry) & (rb["time"] <= c["exit_time"][k])
            ratio = (
                float(np.abs(rb["curvature"][inside]).max() * c["radius_m"][k]) if inside.any() else math.nan
            )
            print(
                f"{args.seed_offset + i:4d}  {entry:7.1f}  {float(c['end_s'][k] - c['start_s'][k]):8.0f}  "
                f"{float(c['peak_grip'][k]):8.2f}  {back:11.1f}  {ratio:16.2f}  "
                f"{lead_s(ra, entry):{len(args.a) + 5}.1f}  {lead_s(rb, entry):{len(args.b) + 5}.1f}"
                f"{'' if scored else '  (unscored)'}"
            )


if __name__ == "__main__":
    main()
