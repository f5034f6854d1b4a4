"""The closed loop of DESIGN §8 over a stored warning evaluation (``eval_warnings.py``): each stored
ride simulated again (the same seed; checked to give the stored truth), matched, and ridden again
by a rider who reacts to the live path's danger warnings (``curveguard.sim.closed_loop``, reaction
R after the onset, braking at D). Each ride is a task on Dask distributed (a ``LocalCluster`` by
default, ``--scheduler ADDRESS`` for a cluster); its frames, truth as ridden, curves as ridden and
reactions go to ``closed-D<D>-R<R>/`` in the ride's folder (``-<key><value>`` added for each
``--warning`` setting), with the warning configuration they were ridden under (``warning.json``),
written under a temporary name and renamed into place, so an interrupted run resumes, a loop
stored under another configuration (an earlier default) is refused rather than taken, and a failed
ride is reported in one line.

    python benchmarks/eval_closed_loop.py --split test [--rides 10] [--seconds 120]
        [--decel 2] [--reaction 1.5] [--families …] [--profiles …] [--workers 2 | --scheduler ADDRESS]
        [--store warning_eval] [--warning KEY=VALUE …] [--no-run] [--out NAME]

The summary (``results/closed_loop_<split>_<loop>.json``; ``closed_loop_<store>_<split>_<loop>.json``
for a store other than ``warning_eval``; ``results/<NAME>.json`` with ``--out``, so that a summary of
fewer rides, ``--rides 6 --no-run``, does not replace the whole run's): per (family, profile), family and over all, the
dangerous approaches made safe and the clearly safe ones made dangerous (Wilson 95 % intervals,
``pipeline.measure.closed_loop_summary``), the reactions and why each ended, and every approach
still dangerous or made dangerous by name.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import RESULTS, keep_run_figures, machine, write_result  # noqa: E402
from eval_warnings import FAMILIES, SPLIT_SEED, ride_name, simulate  # noqa: E402


def loop_name(decel: float, reaction: float, warning: dict[str, Any] | None = None) -> str:
    """The closed loop's folder in a ride's: the rider, and the warning settings over the defaults.

    >>> loop_name(2.0, 1.5), loop_name(2.0, 1.5, {"refractory_s": 8.0})
    ('closed-D2-R1.5', 'closed-D2-R1.5-refractory_s8')
    """
    extra = "".join(
        f"-{k}{v:g}" if isinstance(v, float | int) else f"-{k}{v}" for k, v in sorted((warning or {}).items())
    )
    return f"closed-D{decel:g}-R{reaction:g}{extra}"


def loop_config(warning: dict[str, Any]) -> str:
    """The warning configuration a closed loop is ridden under (``warning`` over the defaults), as
    text: kept beside the loop (``warning.json``), so that a loop stored under an earlier default is
    never taken for one of today's.

    >>> loop_config({}) == loop_config({"act_within_s": 6.0}), loop_config({}) == loop_config({"act_within_s": 8.0})
    (True, False)
    """
    from bench_warnings import Variant
    from curveguard.warning import WarningConfig

    return repr(WarningConfig.from_dict(warning, base=Variant().warning_config()))


def run_closed(
    family: str, profile: str, split: str, k: int, seconds: float, root: str, warning: dict[str, Any],
    rider: dict[str, float],
) -> dict[str, Any]:  # fmt: skip
    """One task: the closed loop of a stored ride (kept if already there)."""
    name = ride_name(family, profile, k)
    folder = Path(root) / name
    final = folder / loop_name(rider["decel_mps2"], rider["reaction_s"], warning)
    if str(HERE) not in sys.path:  # a worker started elsewhere (``--scheduler``)
        sys.path.insert(0, str(HERE))
    wanted = loop_config(warning)
    if final.is_dir():
        record = final / "warning.json"
        if not record.is_file() or json.loads(record.read_text())["warning"] != wanted:
            return {"ride": name, "status": "failed", "error": f"{final.name} was ridden under another "
                    "warning configuration (an earlier default?), or has no record of one: move it away, or name the settings with --warning"}  # fmt: skip
        return {"ride": name, "status": "kept"}
    t0 = time.process_time()
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq

        from bench_warnings import Variant, oracle_stream
        from curveguard.params import Vehicle
        from curveguard.pipeline.measure import read_truth
        from curveguard.pipeline.quality import read_curves
        from curveguard.pipeline.relevel import log_frames
        from curveguard.sim.closed_loop import ReactingRider, peak_usage, ride_closed_loop
        from curveguard.sim.ride import RideOptions
        from curveguard.warning import WarningConfig

        if not folder.is_dir():
            raise FileNotFoundError(f"{name} is not in the store: run eval_warnings.py for it first")
        with tempfile.TemporaryDirectory() as tmp:
            ride = Path(tmp) / "ride"
            map_path, dem = simulate(ride, family, profile, SPLIT_SEED[split] + k, seconds)
            stored = pq.read_table(folder / "truth.parquet").to_pydict()
            again = read_truth(ride)
            if any(not np.array_equal(np.asarray(stored[c]), again[c]) for c in again if c in stored):
                raise RuntimeError("the simulator no longer gives the stored ride: run the open loop again")
            if set(again) - set(stored):  # a store from before the measure read the yaw rate
                pq.write_table(pa.table(again), folder / ".truth.parquet.part")
                os.replace(folder / ".truth.parquet.part", folder / "truth.parquet")
            config = WarningConfig.from_dict(warning, base=Variant().warning_config())
            stream, feed, truth = oracle_stream(ride, map_path, dem, Variant(), config)
            curves = read_curves(ride)
            loop = ride_closed_loop(
                stream, {c: np.asarray(v) for c, v in truth.items() if c != "frame"}, curves, feed,
                ReactingRider(**rider), seconds, camera_height_m=RideOptions().camera.height_m,
                vehicle=Vehicle(),
            )  # fmt: skip
            part = folder / f".{final.name}.part"
            shutil.rmtree(part, ignore_errors=True)
            part.mkdir()
            reactions = {
                key: [getattr(r, key) for r in loop.reactions]
                for key in ("onset_s", "brake_s", "release_s", "curve", "why")
            }
            tables = {
                "frames": log_frames(list(loop.frames), config), "truth": loop.truth,
                "curves": {
                    **loop.curves_as_ridden(curves, Vehicle()),
                    "peak_grip_first": peak_usage(truth, curves, Vehicle()),
                },
                "reactions": reactions,
            }  # fmt: skip
            (part / "warning.json").write_text(json.dumps({"warning": wanted}) + "\n")
            for fname, table in tables.items():
                arrays = {key: np.asarray(v) for key, v in table.items()}
                if fname == "reactions" and not loop.reactions:
                    arrays = {"onset_s": np.zeros(0), "brake_s": np.zeros(0), "release_s": np.zeros(0),
                              "curve": np.zeros(0, np.int64), "why": np.zeros(0, str)}  # fmt: skip
                pq.write_table(pa.table(arrays), part / f"{fname}.parquet")
            os.replace(part, final)
    except Exception as exc:  # a failed ride is reported, the rest go on
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return {"ride": name, "status": "failed", "error": last}
    return {"ride": name, "status": "done", "cpu_s": time.process_time() - t0}


def summary(
    root: Path, names: list[str], loop: str, config: str | None = None, decel_mps2: float = 2.0
) -> dict[str, Any]:
    """The closed loop per (family, profile), per family and over all, from the stored rides; with
    ``config`` (:func:`loop_config`), a loop recorded under another configuration is refused;
    ``decel_mps2`` is the reacting rider's braking D (m/s², the loop's)."""
    import pyarrow.parquet as pq

    from curveguard.params import Vehicle
    from curveguard.pipeline.measure import DANGER_USAGE, SAFE_USAGE, closed_loop_summary, measure_ride
    from curveguard.sim.closed_loop import line_grip_mps
    from eval_warnings import read_ride

    pairs: dict[tuple[str, str], list] = {}
    warnable_pairs: dict[tuple[str, str], list] = {}
    why: dict[str, int] = {}
    listed: list[dict[str, Any]] = []
    reactions = 0
    causes: dict[str, int] = {}
    for name in names:
        folder = root / name / loop
        if not folder.is_dir():
            continue
        record = folder / "warning.json"
        if config is not None and (
            not record.is_file() or json.loads(record.read_text())["warning"] != config
        ):
            raise SystemExit(f"{name}/{loop} was ridden under another warning configuration (an earlier "
                             "default?), or has no record of one: name its settings with --warning")  # fmt: skip
        family, profile, _ = name.split("-")
        first = pq.read_table(root / name / "curves.parquet").to_pydict()
        again = pq.read_table(folder / "curves.parquet").to_pydict()
        # both rides' usage on the same 30 Hz samples (stores before peak_grip_first: the simulator's)
        o = np.asarray(again.get("peak_grip_first", first["peak_grip"]), float)
        c = np.asarray(again["peak_grip"], float)
        pairs.setdefault((family, profile), []).append((o, c))
        # which dangerous approaches the measure calls warnable (the truth's t_PNR, not the levels)
        r = read_ride(root / name)
        m = measure_ride(r["frames"]["time"], r["frames"]["level"], r["truth"], r["curves"], Vehicle().ay_max)
        w = np.isin(np.asarray(first["curve"]), [a.curve for a in m.approaches])
        warnable_pairs.setdefault((family, profile), []).append((o[w], c[w]))
        reacted = pq.read_table(folder / "reactions.parquet").to_pydict()
        ridden = {
            k: np.asarray(v, float) for k, v in pq.read_table(folder / "truth.parquet").to_pydict().items()
        }
        for ended in reacted["why"]:
            why[ended] = why.get(ended, 0) + 1
            reactions += 1
        braked = np.asarray(reacted["brake_s"], float)
        scores = {a.curve: a for a in m.approaches}
        grip = line_grip_mps(r["truth"], first, Vehicle().ay_max)
        for i in np.nonzero(np.isfinite(c) & (c > DANGER_USAGE) & ((o > DANGER_USAGE) | (o < SAFE_USAGE)))[0]:
            curve = int(first["curve"][i])
            row = {"ride": name, "curve": curve, "usage_first": float(o[i]), "usage_closed_loop": float(c[i])}
            if o[i] < SAFE_USAGE:
                row["was"] = "clearly safe"
            else:
                row["was"] = "dangerous"
                own = _own_braking(ridden, first, i, decel_mps2)
                row["why"] = _why_not_mended(scores.get(curve), float(grip[i]), again, i, braked, own)
                causes[row["why"]] = causes.get(row["why"], 0) + 1
            listed.append(row)
    out: dict[str, Any] = {"rides": sum(len(v) for v in pairs.values()), "reactions": reactions, "ended": why}
    out["cells"] = {
        f"{f}/{p}": {"rides": len(v), **closed_loop_summary(v)} for (f, p), v in sorted(pairs.items())
    }
    for family in sorted({f for f, _ in pairs}):
        rides = [x for (f, _), v in pairs.items() if f == family for x in v]
        out["cells"][f"{family}/all"] = {"rides": len(rides), **closed_loop_summary(rides)}
    out["all"] = closed_loop_summary([x for v in pairs.values() for x in v])
    keys = ("dangerous", "made_safe", "made_safe_share", "made_safe_ci95")
    for (f, p), v in sorted(warnable_pairs.items()):
        out["cells"][f"{f}/{p}"]["warnable"] = {k: closed_loop_summary(v)[k] for k in keys}
    for family in sorted({f for f, _ in warnable_pairs}):
        rides = [x for (f, _), v in warnable_pairs.items() if f == family for x in v]
        out["cells"][f"{family}/all"]["warnable"] = {k: closed_loop_summary(rides)[k] for k in keys}
    everything = [x for v in warnable_pairs.values() for x in v]
    out["all"]["warnable"] = {k: closed_loop_summary(everything)[k] for k in keys}
    out["not_made_safe_because"] = causes
    out["still_or_made_dangerous"] = listed
    return out


def _own_braking(ridden: dict[str, np.ndarray], curves: dict[str, list], i: int, decel_mps2: float) -> bool:
    """Whether curve ``i``, dangerous as ridden again, would have been within grip had the rider
    braked no harder than the loop's D (m/s²) inside it: its g-g usage with every deceleration
    harder than D cut to D is at most 1 (``ridden``: the loop's truth samples). The closed loop's
    rider brakes harder than D only as his own ride did (``sim.closed_loop``: where he is back at
    its speed, or already braking so when he reacts), so such a curve is dangerous by his own
    braking, which the warning he reacted to did not change."""
    from curveguard.params import Vehicle
    from curveguard.pipeline.measure import DANGER_USAGE, gg_usage

    s = ridden["s"]
    inside = (s >= float(curves["start_s"][i])) & (s <= float(curves["end_s"][i]))
    if not inside.any():
        return False
    v = Vehicle()
    ax, lateral = ridden["accel"][inside], (ridden["speed"] * ridden["yaw_rate"])[inside]
    capped = gg_usage(np.maximum(ax, -decel_mps2), lateral, v.ax_max, v.ay_max)
    return bool(ax.min() < -decel_mps2 and capped.max() <= DANGER_USAGE)


def _why_not_mended(
    score: Any, grip_mps: float, again: dict[str, list], i: int, braked: np.ndarray, own_braking: bool = False
) -> str:  # fmt: skip
    """Why a dangerous approach stayed dangerous in the closed loop: ``unwarnable`` (its point of
    no return too early for the measure), ``tighter than he can ride`` (the grip speed on his line,
    ``grip_mps``, below the slowest the simulated rider rides), ``not warned`` / ``warned late`` (no
    danger by its exit / none by t_PNR(2) − 1.5 s, as first ridden), ``no reaction`` (no braking
    started between 20 s before its entry and its exit, as ridden again), ``his own braking``
    (warned in time and a braking started in its window, but within grip had he braked no harder
    than D in it: :func:`_own_braking`), else ``braked, not enough`` (warned in time, braked, still
    over: the measure's promise broken, to be looked at)."""
    from curveguard.sim.closed_loop import MIN_SPEED_MPS

    if score is None:
        return "unwarnable"
    if grip_mps < MIN_SPEED_MPS:
        return "tighter than he can ride"
    if score.missed:
        return "not warned"
    if not score.in_time:
        return "warned late"
    entry, leave = float(again["entry_time"][i]), float(again["exit_time"][i])
    if not ((braked >= entry - 20.0) & (braked <= leave)).any():
        return "no reaction"
    return "his own braking" if own_braking else "braked, not enough"


def main() -> None:
    from curveguard.sim.rider import RIDER_PROFILES
    from curveguard.warning import WarningConfig
    from curveguard.warning.rule import overrides_from_text
    from eval_warnings import run_all_tasks

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", choices=tuple(SPLIT_SEED), required=True)
    ap.add_argument("--rides", type=int, default=10, help="Rides per family and profile.")
    ap.add_argument("--seconds", type=float, default=120.0, help="Analysed seconds per ride (the store's).")
    ap.add_argument("--decel", type=float, default=2.0, help="The reacting rider's braking, m/s².")
    ap.add_argument("--reaction", type=float, default=1.5, help="His reaction time, s.")
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--profiles", default=",".join(RIDER_PROFILES))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler", default=None, help="A Dask scheduler's address (default: a LocalCluster).")
    ap.add_argument("--store", default="warning_eval", help="The ride store of eval_warnings.py.")
    ap.add_argument("--warning", action="append", metavar="KEY=VALUE", help="A warning setting (repeatable).")
    ap.add_argument("--no-run", action="store_true", help="Summarise the closed loops already stored.")
    ap.add_argument(
        "--out", default=None, help="The summary's name in results/ (default: from the split and loop)."
    )
    args = ap.parse_args()
    root = RESULTS / args.store / f"{args.split}-{args.seconds:g}s"
    warning = overrides_from_text(args.warning)
    WarningConfig.from_dict(warning)  # bad settings fail here
    rider = {"reaction_s": args.reaction, "decel_mps2": args.decel}
    jobs = [
        (f, p, args.split, k, args.seconds, str(root), warning, rider)
        for k in range(args.rides)
        for f in args.families.split(",")
        for p in args.profiles.split(",")
    ]
    t0 = time.perf_counter()
    rows = [] if args.no_run else run_all_tasks(run_closed, jobs, args.workers, args.scheduler)
    names = [ride_name(f, p, k) for f, p, _, k, *_ in jobs]
    loop = loop_name(args.decel, args.reaction, warning)
    out_name = (
        args.out
        or f"closed_loop_{'' if args.store == 'warning_eval' else args.store + '_'}{args.split}_{loop}"
    )
    result: dict[str, Any] = {"machine": machine(), "split": args.split, "seconds": args.seconds,
                              "rider": rider, "warning": {k: v if not isinstance(v, float) or np.isfinite(v) else str(v)
                                                          for k, v in warning.items()},
                              "warning_config": loop_config(warning),
                              "workers": args.workers}  # fmt: skip
    result.update(summary(root, names, loop, loop_config(warning), args.decel))
    result["failed"] = [r for r in rows if r["status"] == "failed"]
    for r in result["failed"]:
        print(f"{r['ride']}: {r['error']}", flush=True)
    result["wall_s"] = time.perf_counter() - t0
    done = [r for r in rows if r["status"] == "done"]
    result["cpu_s_per_ride"] = sum(r["cpu_s"] for r in done) / len(done) if done else None
    if args.no_run:  # the run's own figures stay those of the run
        for key in ("workers", "wall_s", "cpu_s_per_ride", "failed"):
            result.pop(key, None)
        keep_run_figures(
            result,
            RESULTS / f"{out_name}.json",
            ("workers", "wall_s", "cpu_s_per_ride", "failed"),
        )
    a = result["all"]
    print(
        f"{result['rides']} rides: {a['made_safe']} of {a['dangerous']} dangerous approaches made safe "
        f"{a['made_safe_ci95']}, {a['made_dangerous']} of {a['clearly_safe']} clearly safe made dangerous",
        flush=True,
    )
    print("wrote", write_result(out_name, result))


if __name__ == "__main__":
    main()
