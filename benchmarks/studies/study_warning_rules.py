"""Warning rules side by side, on the frames logged by ``bench_warnings.py`` (no replanning).

Every rule re-levels the same logged plans (``<name>_<set>_frames.npz``) through the default warning
policy and is scored against the same curve truth, so the rows differ by the rule alone:

- ``jerk only``: the paper's rule, j_x*(0) ≤ −0.5 m/s³ is danger (where the plan brakes at all
  within the brake window);
- ``brake floor 0.5 m/s²``: the jerk rule where the plan brakes harder than that within the window
  (the live path's rule before ``act_within_s``);
- ``act within T s``: the jerk rule where keeping his present acceleration would take the rider
  beyond a curve's grip speed √(a_y,max/|κ|) within T seconds (the ``t_over`` feature,
  :func:`curveguard.warning.time_to_overspeed_s`); else caution (the default before
  2026-12-14, with T = 6 s);
- ``act within T s, no acceleration``: the same with the rider's acceleration taken as at most 0
  (``t_over_coast``): a rider accelerating towards a curve is not assumed to go on accelerating;
- ``act within T s, acceleration for A s``: the same with an acceleration kept A seconds and the
  speed then held (``t_over_a1``, ``t_over_a2``; ``WarningConfig.act_accel_for_s``);
- ``brake at b m/s² within T s``: the jerk rule where the rider may keep his acceleration (or, "no
  acceleration", that at most 0) for no more than T seconds before he must brake at b to stay
  within every grip speed ahead (``t_brake*``, :func:`curveguard.warning.time_to_brake_s`);
- ``needs ≥ X m/s² now``: the jerk rule where meeting every grip speed ahead needs a deceleration of
  at least X now;
- a refractory time of 5 s and combinations; the default rule with a longer confirmation time
  (0.6 and 1 s instead of 0.3 s), and with no warning below 10.8 km/h (3 m/s, the earlier limit),
  20 or 30 km/h where that is not the policy's own;
- ``or overspeed ≥ r within T s (proxy)``: the default rule, and danger besides wherever the speed
  is r times a grip speed of the route the bike rode in the next T seconds (a kinematic rule read
  from the ride's future, :func:`ridden_overspeed`: not one the live path can run as it stands).

Plans that break a limit or find no optimum are danger under every rule. Besides the dangerous
approaches warned ≥ 3 s ahead, the median lead and the false dangers, each row gives the safe
approaches with danger in the same window (a false positive per approach) and the share of frames
in danger. Per set it also prints how often the default rule re-levelled agrees with the levels
shown live, what the false dangers have in common (a GPS fix's frame, inside a curve, how near the
grip limit), how many dangerous approaches are entered less than 3 s after the previous curve's exit,
the shown levels scored on each approach proper (from the previous curve's exit, so that a danger
belongs to one approach only), and the matched route's peak curvature in each curve against the
simulated road's.

    python benchmarks/studies/study_warning_rules.py [--names warnings,warnings_check] [--sets procedural,ecrins]
        [--out warning_rules]
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path as _Path

import numpy as np

sys.path.insert(0, str(_Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules

from _common import RESULTS, machine, write_result
from bench_warnings import ACCEL_HELD_S, relevel, score, with_floor, with_refractory
from curveguard.warning import WarningConfig

Rule = Callable[[dict[str, np.ndarray]], tuple[float, float | None, np.ndarray | None]]
"""A rule: per ride's frames, its brake floor (m/s²), refractory time (s, None: the policy's) and
danger gate (None: the live path's time to act)."""


def load(name: str, set_name: str) -> tuple[list[dict[str, np.ndarray]], list[dict[str, np.ndarray]]]:
    """The rides' frames and curves saved by ``bench_warnings.py --out name``."""
    path = RESULTS / f"{name}_{set_name}_frames.npz"
    if not path.exists():
        raise SystemExit(f"{path} not found: run bench_warnings.py --out {name} first")
    data = np.load(path)
    recs: dict[int, dict[str, np.ndarray]] = {}
    curves: dict[int, dict[str, np.ndarray]] = {}
    for key in data.files:
        ride, rest = key.split("_", 1)
        i = int(ride.removeprefix("ride"))
        if rest.startswith("curve_"):
            curves.setdefault(i, {})[rest.removeprefix("curve_")] = data[key]
        else:
            recs.setdefault(i, {})[rest] = data[key]
    if "t_over" not in recs[0] or "t_act" not in recs[0]:
        raise SystemExit(f"{path} predates the features the warning rule reads: rerun bench_warnings.py")
    return [recs[i] for i in sorted(recs)], [curves.get(i, {"curve": np.zeros(0)}) for i in sorted(recs)]


def approach_proper(
    curves: list[dict[str, np.ndarray]], recs: list[dict[str, np.ndarray]], lead_s: float = 3.0
) -> dict[str, list[int]]:
    """The shown levels scored on each approach proper: from the previous curve's exit (or 15 s
    before the entry, whichever is later) to the entry, so that a danger belongs to one approach
    only. Per kind (``dangerous``, ``safe``): approaches with at least ``lead_s`` of approach and
    those warned ``lead_s`` ahead within it; approaches with less (entered under ``lead_s`` after
    the previous exit) and those with danger shown anywhere in what approach they have."""
    out = {"dangerous": [0, 0, 0, 0], "safe": [0, 0, 0, 0]}
    for c, r in zip(curves, recs, strict=True):
        if not c["curve"].size:
            continue
        t, danger = r["time"], r["level"] == "danger"
        for j in range(c["curve"].size):
            entry = float(c["entry_time"][j])
            if not t[0] + lead_s + 2.0 <= entry <= t[-1]:
                continue
            start = max(entry - 15.0, float(c["exit_time"][j - 1]) if j else -np.inf)
            row = out["dangerous" if c["dangerous"][j] else "safe"]
            if start <= entry - lead_s:
                row[0] += 1
                row[1] += bool((danger & (t >= start) & (t <= entry - lead_s)).any())
            else:
                row[2] += 1
                row[3] += bool((danger & (t >= start) & (t <= entry)).any())
    return out


def false_anatomy(
    curves: list[dict[str, np.ndarray]], recs: list[dict[str, np.ndarray]], fix_period_s: float = 1.0
) -> dict[str, float]:
    """What the false dangers shown have in common: how many begin (the plan level's rise before
    the shown onset) at a plan on the frame of a GPS fix (the simulated fixes come every
    ``fix_period_s`` from 0; at 5 Hz plans and 1 Hz fixes one plan in five is on such a frame), how
    many are shown inside a curve, how many within 3 s of a dangerous curve's exit (what a grace
    period after one would leave out), and the largest peak g-g usage as ridden of the curves they
    are in or precede (how near the grip limit the rider came where the warning was false)."""
    from curveguard.pipeline.quality import false_onsets

    total = at_fix = inside = after_danger = 0
    usage: list[float] = []
    for c, r in zip(curves, recs, strict=True):
        t, raw = r["time"], r["raw"]
        for onset in false_onsets(t, r["level"], c):
            k = int(np.searchsorted(t, onset))
            while k > 0 and raw[k - 1] == "danger":
                k -= 1
            total += 1
            bad_exits = c["exit_time"][c["dangerous"].astype(bool)] if c["curve"].size else np.zeros(0)
            after_danger += bool(np.any((bad_exits <= onset) & (onset - bad_exits < 3.0)))
            phase = float(t[k]) % fix_period_s
            at_fix += min(phase, fix_period_s - phase) < 0.05
            ahead = np.nonzero(c["exit_time"] >= onset)[0] if c["curve"].size else np.zeros(0, int)
            if ahead.size:
                inside += bool(c["entry_time"][ahead[0]] <= onset)
                usage.append(float(c["peak_grip"][ahead[0]]))
    return {
        "false": total, "at_fix": at_fix, "inside_curve": inside, "after_dangerous_exit": after_danger,
        "max_usage": max(usage) if usage else float("nan"),
    }  # fmt: skip


def ridden_overspeed(rec: dict[str, np.ndarray], within_s: float) -> np.ndarray:
    """Per frame, the estimated speed over the lowest grip speed √(a_y,max/|κ|) of the route where
    the bike was in the next ``within_s`` seconds (the logged curvature at its later positions). A
    proxy for a kinematic rule, "danger where holding his speed would take the rider this far over
    a grip speed within T s": it reads the ride's future, so its look-ahead in metres is what the
    rider then covered, not what his present speed would."""
    from curveguard.params import Vehicle

    t, u = rec["time"], rec["speed"]
    grip = np.sqrt(Vehicle().ay_max / np.maximum(np.abs(rec["curvature"]), 1e-9))
    ends = np.searchsorted(t, t + within_s, side="right")
    return np.asarray([u[i] / np.min(grip[i:e]) for i, e in enumerate(ends)])


def curvature_ratios(
    curves: list[dict[str, np.ndarray]], recs: list[dict[str, np.ndarray]]
) -> tuple[np.ndarray, np.ndarray]:
    """Per curve ridden within the frames: the largest |curvature| of the matched route at the
    frames inside it over the simulated road's peak (1/radius), and the curve's length, m."""
    ratio, length = [], []
    for c, r in zip(curves, recs, strict=True):
        if "curvature" not in r or not c["curve"].size:
            continue
        for j in range(c["curve"].size):
            inside = (r["time"] >= c["entry_time"][j]) & (r["time"] <= c["exit_time"][j])
            if inside.sum() >= 3 and np.isfinite(r["curvature"][inside]).all():
                ratio.append(float(np.abs(r["curvature"][inside]).max() * c["radius_m"][j]))
                length.append(float(c["end_s"][j] - c["start_s"][j]))
    return np.asarray(ratio), np.asarray(length)


def speed_margin(
    curves: list[dict[str, np.ndarray]], recs: list[dict[str, np.ndarray]], lead_s: float = 3.0
) -> tuple[np.ndarray, np.ndarray, float]:
    """The estimated speed ``lead_s`` before each scored curve's entry over the curve's grip speed
    (``allowed_speed`` of the truth), for the dangerous and the safe approaches, and the AUC with
    which it tells them apart (the chance that a dangerous approach is the faster of a pair): how
    much a rule on the state alone could know ``lead_s`` ahead."""
    bad, good = [], []
    for c, r in zip(curves, recs, strict=True):
        for j in range(c["curve"].size):
            at = c["entry_time"][j] - lead_s
            if at < r["time"][0] + 5.0 or c["entry_time"][j] > r["time"][-1]:
                continue
            k = int(np.searchsorted(r["time"], at))
            (bad if c["dangerous"][j] else good).append(float(r["speed"][k] / c["allowed_speed"][j]))
    b, g = np.asarray(bad), np.asarray(good)
    auc = (
        float(np.mean(b[:, None] > g[None, :]) + 0.5 * np.mean(b[:, None] == g[None, :]))
        if b.size and g.size
        else math.nan
    )
    return b, g, auc


def past_no_return(
    curves: list[dict[str, np.ndarray]], recs: list[dict[str, np.ndarray]], lead_s: float = 3.0
) -> tuple[int, int, int]:
    """Of the scored dangerous approaches: how many had passed their comfortable point of no return
    (``comfort_return_s`` of the truth: braking at the rider's comfortable rate from then on could
    no longer keep the ride within grip) ``lead_s`` before the entry, how many by the entry, of how
    many. Before it, a warning forecasts what the rider will do; the state has not yet made the
    danger."""
    before, by_entry, total = 0, 0, 0
    for c, r in zip(curves, recs, strict=True):
        for j in np.nonzero(c["dangerous"].astype(bool))[0]:
            entry = c["entry_time"][j]
            if entry < r["time"][0] + lead_s + 2.0 or entry > r["time"][-1]:
                continue  # as pipeline.quality scores them
            total += 1
            back = float(c["comfort_return_s"][j])
            before += bool(back >= lead_s)
            by_entry += bool(back > 0.0)
    return before, by_entry, total


def act_label(accel_for_s: float) -> str:
    """How a rule's label names the time an acceleration is kept in its time to act."""
    return (
        ""
        if accel_for_s == math.inf
        else ", no acceleration"
        if accel_for_s == 0
        else f", acceleration for {accel_for_s:g} s"
    )


def rules(
    options: WarningConfig, coast: bool = True, brake: bool = True, first: dict[str, np.ndarray] | None = None
) -> dict[str, Rule]:
    """The rules compared; the live path's default is marked. ``coast``, ``brake``: the frames carry
    ``t_over_coast`` and ``t_brake*`` (logged since the rider's late braking came in); ``first``, a
    ride's frames, says which ``t_over_a*`` features were logged."""
    first = first or {}
    act = options.act_within_s

    def always(r: dict[str, np.ndarray]) -> np.ndarray:
        return np.ones(r["time"].size, bool)

    out: dict[str, Rule] = {
        "jerk only (the paper's)": lambda r: (0.0, None, always(r)),
        "brake floor 0.5 m/s² (the previous default)": lambda r: (0.5, None, always(r)),
        "brake floor 0.5, refractory 5 s": lambda r: (0.5, 5.0, always(r)),
    }
    held = options.act_accel_for_s
    grip = math.isinf(options.act_brake_mps2)  # these rules read the grip speed's time to act only
    for t_act in (3.0, 4.0, 5.0, 6.0, 8.0):
        mark = (
            " (default)"
            if grip and t_act == act and options.brake_floor_mps2 == 0.0 and held == math.inf
            else ""
        )
        out[f"act within {t_act:.0f} s{mark}"] = lambda r, t=t_act: (0.0, None, r["t_over"] <= t)
    for t_act in (5.0, 6.0):
        out[f"act within {t_act:.0f} s, brake floor 0.5"] = lambda r, t=t_act: (0.5, None, r["t_over"] <= t)
    if coast:
        for t_act in (4.0, 6.0, 8.0):
            mark = (
                " (default)"
                if grip and t_act == act and options.brake_floor_mps2 == 0.0 and held == 0
                else ""
            )
            out[f"act within {t_act:.0f} s, no acceleration{mark}"] = lambda r, t=t_act: (
                0.0, None, r["t_over_coast"] <= t
            )  # fmt: skip
    for a_s in ACCEL_HELD_S:
        if f"t_over_a{a_s:g}" not in first:
            continue
        for t_act in (6.0, 8.0):
            mark = " (default)" if t_act == act and options.brake_floor_mps2 == 0.0 and held == a_s else ""
            out[f"act within {t_act:.0f} s, acceleration for {a_s:g} s{mark}"] = lambda r, t=t_act, k=a_s: (
                0.0, None, r[f"t_over_a{k:g}"] <= t
            )  # fmt: skip
    if brake:
        for b, coasting, t_b in itertools.product((2, 3), ("", "_coast"), (1.0, 2.0, 3.0)):
            label = f"brake at {b} m/s² within {t_b:.0f} s" + (", no acceleration" if coasting else "")
            out[label] = lambda r, k=f"t_brake{b}{coasting}", t=t_b: (0.0, None, r[k] <= t)
    for need in (0.5, 1.0, 1.5):
        out[f"needs ≥ {need:.1f} m/s² now"] = lambda r, x=need: (0.0, None, r["need_decel"] >= x)
    default = f"act within {act:.0f} s" + act_label(held)
    for refractory in (5.0, 10.0):
        out[f"{default}, refractory {refractory:.0f} s"] = lambda r, x=refractory: (
            options.brake_floor_mps2, x, None
        )  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--names", default="warnings,warnings_check", help="bench_warnings result names.")
    ap.add_argument("--sets", default="procedural,ecrins")
    ap.add_argument("--out", default="warning_rules")
    args = ap.parse_args()
    options = WarningConfig()
    sets: list[dict[str, object]] = []
    rows: list[dict[str, object]] = []
    header = (
        f"{'set':26s} {'rule':44s} {'warned':>9s} {'lead s':>7s} {'false':>6s} {'/100 km':>8s} "
        f"{'safe warned':>12s} {'danger':>7s} {'too fast warned':>16s}"
    )
    print(header)
    for name in args.names.split(","):
        for set_name in args.sets.split(","):
            recs, curves = load(name, set_name)
            ratio, length = curvature_ratios(curves, recs)
            for label, sel in (("all", length >= 0), ("< 60 m", length < 60), ("≥ 60 m", length >= 60)):
                if sel.any():
                    q1, med, q3 = np.percentile(ratio[sel], [25, 50, 75])
                    print(
                        f"{name} {set_name}: route's peak curvature over the road's, curves {label} "
                        f"({sel.sum()}): median {med:.2f} (quartiles {q1:.2f}–{q3:.2f})"
                    )
            shown = np.concatenate([r["level"] for r in recs])
            again = np.concatenate([relevel(r, options) for r in recs])
            print(
                f"{name} {set_name}: the default rule re-levelled agrees with the shown on {np.mean(shown == again):.1%} of frames"
            )
            proper = approach_proper(curves, recs)
            close = proper["dangerous"][2]  # entered < 3 s after the previous curve's exit
            total = proper["dangerous"][0] + close
            print(
                f"{name} {set_name}: {close} of {total} dangerous approaches entered < 3 s after the previous curve's exit"
            )
            anatomy = false_anatomy(curves, recs)
            print(
                f"{name} {set_name}: of {anatomy['false']} false dangers shown, {anatomy['at_fix']} begin at a plan on "
                f"a GPS fix's frame (1 plan in 5 is), {anatomy['inside_curve']} are inside a curve, "
                f"{anatomy['after_dangerous_exit']} within 3 s of a dangerous curve's exit; the curves they "
                f"are in or precede were ridden at a peak g-g usage of {anatomy['max_usage']:.2f} at most"
            )
            bad, good, auc = speed_margin(curves, recs)
            if bad.size and good.size:
                print(
                    f"{name} {set_name}: 3 s before the entry, speed over the curve's grip speed: dangerous "
                    f"{np.median(bad):.2f} ({bad.min():.2f}–{bad.max():.2f}, {bad.size}), safe {np.median(good):.2f} "
                    f"(quartiles {np.percentile(good, 25):.2f}–{np.percentile(good, 75):.2f}, {good.size}); "
                    f"AUC {auc:.2f}"
                )
            before, by_entry, scored = past_no_return(curves, recs)
            print(
                f"{name} {set_name}: of {scored} dangerous approaches, {before} had passed the comfortable point "
                f"of no return 3 s before the entry, {by_entry} by the entry"
            )
            for kind, (room, warned, short, shown_any) in proper.items():
                print(
                    f"{name} {set_name}: {kind} approaches, each from the previous exit: {warned} of {room} with "
                    f"≥ 3 s of approach warned 3 s ahead; {shown_any} of {short} with less shown danger in it"
                )
            sets.append({
                "name": name, "set": set_name, "relevel_agreement": float(np.mean(shown == again)),
                "close_behind": close, "dangerous": total, "approach_proper": proper, "false_anatomy": anatomy,
                "curvature_ratio_short": np.percentile(ratio[length < 60], [25, 50, 75]).tolist()
                if (length < 60).any() else None,
                "curvature_ratio_long": np.percentile(ratio[length >= 60], [25, 50, 75]).tolist()
                if (length >= 60).any() else None,
            })  # fmt: skip
            default = f"act within {options.act_within_s:.0f} s" + act_label(options.act_accel_for_s)
            policies = {
                f"{default}, confirm {c:.1f} s": replace(options.policy, confirm_s=c) for c in (0.6, 1.0)
            }
            policies.update({
                f"{default}, none below {kmh:g} km/h": replace(options.policy, min_speed_mps=kmh / 3.6)
                for kmh in (10.8, 20.0, 30.0)  # 3 m/s: the limit before 2026-12-14
                if not math.isclose(kmh / 3.6, options.policy.min_speed_mps)
            })  # fmt: skip
            table = rules(options, "t_over_coast" in recs[0], "t_brake2" in recs[0], recs[0])
            table.update({label: (lambda r: (options.brake_floor_mps2, None, None)) for label in policies})
            for label, rule in table.items():
                levels = []
                opts = options
                if label in policies:
                    opts = replace(options, policy=policies[label])
                for r in recs:
                    floor, refractory, gate = rule(r)
                    config = with_floor(opts, floor)
                    if refractory is not None:
                        config = with_refractory(config, refractory)
                    levels.append(relevel(r, config, gate))
                row = score(recs, curves, levels)
                rows.append({"name": name, "set": set_name, "rule": label, **row})
                _print_row(name, set_name, label, row)
            for ratio, within in ((1.0, 8.0), (1.1, 8.0), (1.1, 4.0)):  # the kinematic rule, by proxy
                label = f"{default} or overspeed ≥ {ratio:g} within {within:g} s (proxy)"
                levels = [
                    relevel(r, options, extra_danger=ridden_overspeed(r, within) >= ratio) for r in recs
                ]
                row = score(recs, curves, levels)
                rows.append({"name": name, "set": set_name, "rule": label, **row})
                _print_row(name, set_name, label, row)
    print(
        "wrote",
        write_result(args.out, {"machine": machine(), "names": args.names, "sets": sets, "rows": rows}),
    )


def _print_row(name: str, set_name: str, label: str, row: dict) -> None:
    lead = row["median_lead_s"]
    print(
        f"{name + ' ' + set_name:26s} {label:44s} {row['warned_3s']:>4d} of {row['dangerous']:<2d} "
        f"{lead if lead is None else round(lead, 1)!s:>7s} {row['false_dangers']:>6d} "
        f"{row['false_per_100km']:>8.0f} {row['safe_warned_3s']:>5d} of {row['safe_approaches']:<3d} "
        f"{row['danger_share']:>7.0%} {row.get('too_fast_warned_3s', 0):>7d} of {row.get('too_fast', 0):<3d}",
        flush=True,
    )


if __name__ == "__main__":
    main()
