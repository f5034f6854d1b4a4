"""Warning configurations compared on a stored evaluation (``eval_warnings.py``), without planning
again: each ride's logged frames replayed under each configuration (``pipeline.relevel``) and
scored by the measure of DESIGN §8: the open-loop figures of configurations, on the tuning split
or the test split (which is reported as it comes, never chosen on).

    python benchmarks/tune_warnings.py --store warning_eval/tuning-120s [--out warning_tuning]
        [--config 'act_within_s=8,brake_floor_mps2=0.5' ...]
        [--rider-profiles rider_profile --rider-floor-shares 0.25,0.5]

With ``--rider-profiles`` (a ``bench_rider_profile.py`` result: each rider profile's comfortable
braking as estimated from his own rides) each share k is replayed twice: personal, every ride's brake
floor k × its rider's estimated braking (what ``analyze --rider rider.toml`` sets), and one profile
for all, k × the mean of the three.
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
from eval_warnings import rider_estimates, summary  # noqa: E402

PREVIOUS = "act_brake_mps2=inf,act_within_s=8"
"""The defaults before the time to act was read at the point of no return for 2 m/s² (6 s)."""
GRID = (
    PREVIOUS,
    "",
    "act_within_s=4",
    "act_within_s=8",
    "hold_brake_mps2=inf",
    "refractory_s=8",
    "min_speed_kmh=30",
)
"""The configurations compared by default (over the defaults; "": the default itself): the open-loop
figures of the default and its neighbours, without planning again. A default is chosen on the
tuning rides by a rule on these replays and kept only where the closed loop on the same rides
agrees (``eval_closed_loop.py --warning …``; BENCHMARKS.md "Warnings")."""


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


def rider_configs(name: str, shares: list[float]) -> list[tuple[str, Any]]:
    """Per share k: the personal brake floors (a mapping profile → configuration) and one for all."""
    from curveguard.warning import WarningConfig

    own = rider_estimates(name, "brake_mps2")
    mean = sum(own.values()) / len(own)
    out: list[tuple[str, Any]] = []
    for k in shares:
        out.append(
            (
                f"brake floor {k:g} × own braking",
                {p: WarningConfig(brake_floor_mps2=k * b) for p, b in own.items()},
            )
        )
        out.append(
            (f"brake floor {k:g} × mean braking", {p: WarningConfig(brake_floor_mps2=k * mean) for p in own})
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True, help="A ride store under benchmarks/results/.")
    ap.add_argument("--config", action="append", help="KEY=VALUE,… over the defaults (repeatable).")
    ap.add_argument("--out", default="warning_tuning")
    ap.add_argument("--rider-profiles", help="A bench_rider_profile.py result under benchmarks/results/.")
    ap.add_argument(
        "--rider-floor-shares", default="0.25,0.5", help="Shares k of the brake floor k × braking."
    )
    args = ap.parse_args()
    root = RESULTS / args.store
    names = sorted(p.name for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    if not names:
        raise SystemExit(f"no rides in {root}")
    rows = []
    print(
        f"{'configuration':36s} {'in time':>14s} {'floor':>6s} {'nuisance/100 km':>16s} {'/h':>6s} {'safe warned':>12s}"
    )
    runs: list[tuple[str, Any]] = [(text, None) for text in (args.config or GRID)]
    if args.rider_profiles:
        runs += rider_configs(args.rider_profiles, [float(k) for k in args.rider_floor_shares.split(",")])
    for text, given in runs:
        try:
            out = summary(root, names, given if given is not None else config_of(text))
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
    print("wrote", write_result(args.out, {"machine": machine(), "store": args.store, "rows": rows}))


if __name__ == "__main__":
    main()
