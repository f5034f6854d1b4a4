"""Warning configurations compared on a stored evaluation (``eval_warnings.py``), without planning
again: each ride's logged frames replayed under each configuration (``pipeline.relevel``) and
scored by the measure of DESIGN §8. Choose on the tuning split; report the test split as it comes.

    python benchmarks/tune_warnings.py --store warning_eval/tuning-120s [--out warning_tuning]
        [--config 'act_within_s=8,brake_floor_mps2=0.5' ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import RESULTS, machine, write_result  # noqa: E402
from curveguard.errors import InputError  # noqa: E402
from eval_warnings import summary  # noqa: E402

PREVIOUS = "hold_brake_mps2=inf"
"""The defaults before this comparison chose the danger hold (refractory 4 s, none below 20 km/h,
chosen by the round before over refractory times and minimum speeds; its table is in git's history
of BENCHMARKS.md)."""
GRID = (
    PREVIOUS,
    *(f"hold_brake_mps2={x}" for x in ("0.5", "1.0", "1.5")),
    "hold_brake_mps2=0.5,refractory_s=0",
    "hold_brake_mps2=0.5,refractory_s=8",
    "hold_brake_mps2=0.5,act_within_s=8",
    "hold_brake_mps2=0.5,min_speed_kmh=30",
    "",
)
"""The configurations compared by default (over the defaults; "": the default itself). The rule
of choice, fixed before the comparison: the lowest nuisance per 100 km among the configurations that
warn at least as many tuning approaches in time as the previous defaults (no approach given up);
ties go to the fewest clearly safe approaches warned."""


def config_of(text: str) -> Any:
    from curveguard.warning import WarningConfig
    from curveguard.warning.rule import overrides_from_text

    items: list[str] = []
    for piece in (t for t in text.split(",") if t):  # limits=lane_left,gg keeps its commas
        if "=" in piece or not items:
            items.append(piece)
        else:
            items[-1] += f",{piece}"
    return WarningConfig.from_dict(overrides_from_text(items))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True, help="A ride store under benchmarks/results/.")
    ap.add_argument("--config", action="append", help="KEY=VALUE,… over the defaults (repeatable).")
    ap.add_argument("--out", default="warning_tuning")
    args = ap.parse_args()
    root = RESULTS / args.store
    names = sorted(p.name for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    if not names:
        raise SystemExit(f"no rides in {root}")
    rows = []
    print(
        f"{'configuration':36s} {'in time':>14s} {'floor':>6s} {'nuisance/100 km':>16s} {'/h':>6s} {'safe warned':>12s}"
    )
    for text in args.config or GRID:
        try:
            out = summary(root, names, config_of(text))
        except InputError as exc:  # a configuration the logged plans cannot tell
            print(f"{text or 'default':36s} not replayable: {exc}", flush=True)
            continue
        del out["approach_rows"], out["km_by_ride"]
        a = out["all"]
        rows.append({"config": text or "default", "km": out["km"], **a, "cells": out["cells"]})
        n = a["warnable_dangerous"]
        print(
            f"{text or 'default':36s} {a['in_time']:>4d} of {n:<3d} ({100 * (a['in_time_share'] or 0):3.0f} %) "
            f"{a['floor']:>6d} {a['nuisance_per_100km'] or 0:>16.1f} {a['nuisance_per_h'] or 0:>6.1f} "
            f"{100 * (a['safe_warned_share'] or 0):>10.1f} %",
            flush=True,
        )
    chosen = choose(rows)
    print(f"chosen by the rule of GRID: {chosen}")
    print(
        "wrote",
        write_result(args.out, {"machine": machine(), "store": args.store, "rows": rows, "chosen": chosen}),
    )


def choose(rows: list[dict[str, Any]]) -> str | None:
    """The rule of :data:`GRID`'s docstring over the rows compared (None without the previous
    defaults among them)."""
    base = [r for r in rows if r["config"] == PREVIOUS]
    if not base:
        return None
    keep = [r for r in rows if r["in_time"] >= base[0]["in_time"] and r["nuisance_per_100km"] is not None]
    return str(min(keep, key=lambda r: (round(r["nuisance_per_100km"], 6), r["safe_warned_share"]))["config"])


if __name__ == "__main__":
    main()
