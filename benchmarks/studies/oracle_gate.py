"""What a warning that knew the future line and the grip exactly could do, by the warning measure.

The nuisance of the shipped warning could come from its forecast (the map's centre line, its grip
speeds met at full braking, the plan's jerk) or from the measure itself: a rider who rides
normally may pass as close to his point of no return for 2 m/s² as a dangerous one does, and no
warning that reads only the present state can tell them apart before one of them brakes. This
study separates the two with an **oracle gate** that reads the simulator's truth: at each frame of
the live path (10 Hz) it shows danger when a rider who went on as he is for T more seconds (his
deceleration kept, an acceleration taken as 0: the warning's own assumption) and then braked as
the measure's rider does (to 2 m/s² within 0.5 s, eased by the g-g ellipse,
``pipeline.measure.brakes_within_grip``) would take a curve ahead beyond grip — every curve that
starts within :data:`REACH_M` ahead, on the line he actually rides (``path_curvature``: |ω|/u of the
truth) or, for comparison, on the road's centre line (``truth["curvature"]``). Its levels go through
the shipped policy (``WarningState``: confirmation, clearing, refractory time, minimum speed at the
frames' speeds) and are scored by the measure (``measure_ride``), beside the shipped warning's on
the same frames (today's default, ``relevel``; and the levels the runs showed, under the previous
default, b = inf and T = 8 s, which the stores' frames also log). T = 1.8 s (the measure's 1.5 s
reaction and the 0.3 s confirmation) is the shortest gate that can still be in time: its danger,
confirmed, comes at t_PNR(2) − 1.5 s for a rider who then does what the oracle assumed, later for
one who accelerates more. Where even the gates that warn in time give much nuisance, the nuisance
lies in the riders, not in a warning's forecast: the safe ones pass as close to their point of no
return as the dangerous ones.

    python benchmarks/studies/oracle_gate.py --store warning_pnr --split tuning [--out study_oracle_gate]   # → results/study_oracle_gate_tuning.json
    python benchmarks/studies/oracle_gate.py --split tuning --table [--group sporty]   # the stored result's table
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path as _Path
from typing import Any

import numpy as np

sys.path.insert(0, str(_Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules

from _common import RESULTS, machine, write_result
from eval_warnings import read_ride

GATES_S = (1.8, 2.5, 4.0, 6.0)
"""How long the oracle lets the rider go on as he is before he must brake at 2 m/s², s."""
REACH_M = 300.0
"""Curves that start this far ahead of the rider are looked at, m (the plans' horizon)."""
DECEL_MPS2 = 2.0
"""The measure's braking for t_PNR, m/s²."""


def held_state(
    u: np.ndarray, a: np.ndarray, hold_s: float, keep_accel: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Distance (m) and speed (m/s) after going on for ``hold_s`` s at speed u with acceleration
    min(a, 0) (a deceleration kept, an acceleration taken as 0; ``keep_accel``: a kept too),
    stopping at 0.

    >>> d, v = held_state(np.array([20.0, 10.0]), np.array([1.0, -2.0]), 2.0)
    >>> d.tolist(), v.tolist()
    ([40.0, 16.0], [20.0, 6.0])
    >>> held_state(np.array([20.0]), np.array([1.0]), 2.0, keep_accel=True)[0].tolist()
    [42.0]
    >>> held_state(np.array([4.0]), np.array([-2.0]), 5.0)[0].tolist()  # stops after 2 s, 4 m
    [4.0]
    """
    a0 = a if keep_accel else np.minimum(a, 0.0)
    t_stop = np.where(a0 < 0, u / np.maximum(-a0, 1e-9), np.inf)
    t = np.minimum(hold_s, t_stop)
    return u * t + 0.5 * a0 * t**2, np.maximum(u + a0 * t, 0.0)


def oracle_raw(
    frame_t: np.ndarray, truth: dict[str, np.ndarray], curves: dict[str, np.ndarray], hold_s: float,
    kappa: np.ndarray, ax_max: float, ay_max: float, keep_accel: bool = False,
) -> np.ndarray:  # fmt: skip
    """Per frame, whether going on as he is for ``hold_s`` (:func:`held_state`) and then braking at
    :data:`DECEL_MPS2` takes a curve that starts within :data:`REACH_M` of where he would begin to
    brake beyond grip, on a path of curvature ``kappa`` (1/m, at the truth's samples): in the hold
    itself (u² + 2·a0·x over a_y,max/|κ| at a station of the curve it passes) or in the braking."""
    from curveguard.pipeline.measure import brakes_within_grip

    tt, ts = truth["time"], truth["s"]
    s = np.interp(frame_t, tt, ts)
    u = np.interp(frame_t, tt, truth["speed"])
    a = np.interp(frame_t, tt, truth["accel"])
    a0 = a if keep_accel else np.minimum(a, 0.0)
    ahead, u1 = held_state(u, a, hold_s, keep_accel)
    danger = np.zeros(frame_t.size, bool)
    for start, end in zip(curves["start_s"], curves["end_s"], strict=True):
        near = (s <= end) & (start - (s + ahead) <= REACH_M)
        if not near.any():
            continue
        inside = (ts >= start) & (ts <= end)
        x = ts[inside][None, :] - s[near][:, None]  # from each rider to each station of the curve
        held_sq = u[near][:, None] ** 2 + 2.0 * a0[near][:, None] * x
        passed = (x >= 0) & (x <= ahead[near][:, None])
        over = (passed & (held_sq * kappa[inside][None, :] > ay_max * (1 + 1e-9))).any(axis=1)
        brakes = near.copy()
        brakes[near] = ~over & (u1[near] > 0)
        danger[np.nonzero(near)[0][over]] = True
        if brakes.any():
            ok = brakes_within_grip(
                (s + ahead)[brakes], u1[brakes], a0[brakes], DECEL_MPS2, ts, kappa, float(start),
                float(end), ax_max, ay_max,
            )  # fmt: skip
            danger[np.nonzero(brakes)[0][~ok]] = True
    return danger


def shown(frames: dict[str, np.ndarray], raw_danger: np.ndarray) -> np.ndarray:
    """The levels the shipped policy shows for per-frame danger or safe."""
    from curveguard.warning import Level, WarningConfig, WarningState

    state = WarningState(WarningConfig().policy)
    return np.array(
        [
            str(state.update(float(t), Level.DANGER if d else Level.SAFE, float(v)))
            for t, d, v in zip(frames["time"], raw_danger, frames["speed"], strict=True)
        ]
    )


def brief(summary: dict[str, Any]) -> dict[str, Any]:
    """The headline figures of a ``measure.summarise``."""
    keys = ("warnable_dangerous", "in_time", "floor", "late", "missed", "nuisance", "clear_km",
            "nuisance_per_100km", "clearly_safe_approaches", "safe_warned", "safe_warned_share")  # fmt: skip
    return {k: summary.get(k) for k in keys}


LINES = {"ridden+accel": "the line ridden, acceleration kept", "ridden": "the line ridden",
         "road": "the road's centre line"}  # fmt: skip


def table(result: dict[str, Any], group: str = "all") -> list[str]:
    """The study's result as a Markdown table for ``group`` (a family, a profile or ``all``): in time
    of the warnable dangerous approaches · floor · nuisance per 100 km · clearly safe warned, per
    line and gate, and the shipped warning's on the same frames."""

    def cell(s: dict[str, Any]) -> str:
        share = s["safe_warned_share"]
        safe = "–" if share is None else f"{100 * share:.0f} %"
        return f"{s['in_time']} of {s['warnable_dangerous']} · {s['floor']} · {s['nuisance_per_100km'] or 0:.1f} · {safe}"

    v = result["variants"]
    out = ["| oracle on \\ gate T | " + " | ".join(f"{g:g} s" for g in GATES_S) + " |",
           "| --- |" + " --- |" * len(GATES_S)]  # fmt: skip
    for line, label in LINES.items():
        out.append(
            f"| {label} | " + " | ".join(cell(v[f"oracle_{line}_T{g:g}"][group]) for g in GATES_S) + " |"
        )
    out.append(f"| the shipped warning | {cell(v['shipped'][group])} |" + " |" * (len(GATES_S) - 1))
    out.append(f"| … under the previous default | {cell(v['previous'][group])} |" + " |" * (len(GATES_S) - 1))
    return out


def main() -> None:
    from curveguard.params import Vehicle
    from curveguard.pipeline.measure import measure_ride, path_curvature, summarise
    from curveguard.pipeline.relevel import relevel
    from curveguard.warning import WarningConfig

    previous = WarningConfig(act_brake_mps2=math.inf, act_within_s=8.0)  # the previous default

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default="warning_pnr", help="An eval_warnings.py store (its --out).")
    ap.add_argument("--split", default="tuning")
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--out", default="study_oracle_gate", help="The result's name, before _<split>.")
    ap.add_argument("--table", action="store_true", help="Print the stored result's table; run nothing.")
    ap.add_argument(
        "--group", default="all", help="The table's group: all, a road family or a rider profile."
    )
    args = ap.parse_args()
    if args.table:
        import json

        stored = json.loads((RESULTS / f"{args.out}_{args.split}.json").read_text())
        groups = sorted(stored["variants"]["shipped"])
        if args.group not in groups:
            raise SystemExit(f"no group {args.group!r} in the stored result; it has {', '.join(groups)}")
        print("\n".join(table(stored, args.group)))
        return
    root = RESULTS / args.store / f"{args.split}-{args.seconds:g}s"
    names = sorted(
        p.name for p in root.iterdir() if not p.name.startswith(".") and (p / "frames.parquet").is_file()
    )
    vehicle = Vehicle()
    variants = [("shipped", None, None), ("previous", None, None)] + [
        (f"oracle_{line}_T{g:g}", line, g) for line in ("ridden", "ridden+accel", "road") for g in GATES_S
    ]
    measures: dict[str, dict[str, list[Any]]] = {v[0]: {} for v in variants}
    km: dict[str, float] = {}
    for i, name in enumerate(names):
        family = name.split("-")[0]
        r = read_ride(root / name)
        frames, truth, curves = r["frames"], r["truth"], r["curves"]
        keep = truth["time"] <= frames["time"][-1]
        km[family] = km.get(family, 0.0) + float(np.ptp(truth["s"][keep])) / 1000
        ridden = path_curvature(truth)
        kappa = {"ridden": ridden, "ridden+accel": ridden, "road": np.abs(truth["curvature"])}
        for label, line, gate in variants:
            if line is None:
                levels = relevel(frames, WarningConfig() if label == "shipped" else previous)
            else:
                raw = oracle_raw(frames["time"], truth, curves, gate, kappa[line], vehicle.ax_max,
                                 vehicle.ay_max, keep_accel=line == "ridden+accel")  # fmt: skip
                levels = shown(frames, raw)
            m = measure_ride(frames["time"], levels, truth, curves, vehicle.ay_max, vehicle.ax_max)
            measures[label].setdefault(family, []).append(m)
            measures[label].setdefault(name.split("-")[1], []).append(m)
        print(f"\r{i + 1}/{len(names)} rides", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    families = sorted(km)
    result: dict[str, Any] = {"machine": machine(), "store": args.store, "split": args.split,
                              "rides": len(names), "reach_m": REACH_M, "decel_mps2": DECEL_MPS2,
                              "km": {f: round(v, 2) for f, v in km.items()}, "variants": {}}  # fmt: skip
    print(
        f"{'variant':<22} {'group':<10} {'in time':>10} {'floor':>6} {'nuisance/100km':>15} {'safe warned':>14}"
    )
    for label, _, _ in variants:
        groups = {g: summarise(ms) for g, ms in sorted(measures[label].items())}
        groups["all"] = summarise([m for f in families for m in measures[label][f]])
        out = {g: brief(s) for g, s in groups.items()}
        result["variants"][label] = out
        for g, s in out.items():
            print(f"{label:<22} {g:<10} {s['in_time']:>4} of {s['warnable_dangerous']:<3} {s['floor']:>6}"
                  f" {s['nuisance_per_100km'] or 0:>15.1f} {s['safe_warned']:>6} of {s['clearly_safe_approaches']:<5}")  # fmt: skip
    print("\n".join(table(result)))
    print("wrote", write_result(f"{args.out}_{args.split}", result))


if __name__ == "__main__":
    main()
