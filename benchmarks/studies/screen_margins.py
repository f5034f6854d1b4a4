"""The screen's thresholds (``curveguard.warning.screen``): which frames can be called safe without a
plan, and does calling them so change any level?

Each ride of the warning evaluation (``eval_warnings.simulate``: the road families and rider
profiles, ``--split tuning`` or ``test`` seeds) goes through the benchmark's live path
(``bench_warnings.oracle_results``: oracle perception, 10 Hz, plans at 5 Hz bounded by iterations
alone) twice, as one task on Dask: once with every due plan solved (the screen off), logging for each
plan the screen's facts (``warning.screen_facts``) and the level it got; once with the screen as
given. From the first run, for the default thresholds and a sweep of each: the share of plans the
screen would have saved and how many of them were not safe (which must be none); from the two runs
side by side, every frame whose shown or raw level differs, and the CPU time of each run. Thresholds
are chosen on tuning rides and checked on test rides; ``--first K`` runs test seeds not run before
(held out). Per-frame rows go to Parquet
(``<out>/<ride>.parquet``, a ride kept is not run again), the summary to ``results/<out>.json``.

    python benchmarks/studies/screen_margins.py --split tuning [--rides 1] [--first 0] [--seconds 120]
        [--families procedural,ecrins,monaco] [--profiles calm,sporty,novice] [--workers 2]
        [--screen brake_demand_max_mps2=0.1,...] [--out study_screen_tuning] [--no-run]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import dataclasses
import json
import math
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))  # the benchmarks' shared modules
from _common import RESULTS, machine, write_result  # noqa: E402

SWEEP = {
    "brake_demand_max_mps2": (0.0, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0),
    "accel_min_mps2": (-2.0, -1.0, -0.5, -0.25, 0.0),
    "accel_max_mps2": (0.1, 0.2, 0.3, 0.4, 0.5, 1.0, 3.0),
    "usage_max": (0.05, 0.1, 0.25, 0.5, 1.0),
    "lane_margin_m": (0.0, 0.25, 0.5, 0.75),
    "roll_max_rad": (0.05, 0.1, 0.15, 0.25, 0.5),
    "heading_max_rad": (0.02, 0.05, 0.1, 0.5),
    "grade_min": (-0.12, -0.09, -0.06, -0.03, -0.01),
    "flat_grade": (-0.06, -0.03, -0.02, -0.01, -0.005, 0.0),
}
FACTS = ("accel_mps2", "usage", "lane_margin_m", "roll_rad", "heading_rad", "grade_min", "brake_demand_mps2")


def screen_ride(
    family: str, profile: str, split: str, k: int, seconds: float, out: str, screen: dict
) -> dict:
    """One task: the ride run without and with the screen; its per-frame rows under ``out``."""
    if str(HERE) not in sys.path:  # a worker of a cluster started elsewhere
        sys.path.insert(0, str(HERE))
    import pyarrow as pa
    import pyarrow.parquet as pq

    from bench_warnings import Variant, oracle_results
    from curveguard._io import atomic_path
    from curveguard.pipeline.stream import SCREENED
    from curveguard.planning.status import SolveStatus
    from curveguard.warning import Screen, screen_facts
    from eval_warnings import SPLIT_SEED, ride_name, simulate

    name = ride_name(family, profile, k)
    final = Path(out) / f"{name}.parquet"
    if final.is_file():
        return {"ride": name, "status": "kept"}
    solved = {str(s) for s in SolveStatus}
    window = Variant().warning_config().brake_window_s
    with tempfile.TemporaryDirectory() as tmp:
        ride = Path(tmp) / "ride"
        map_path, dem = simulate(ride, family, profile, SPLIT_SEED[split] + k, seconds)
        runs, cpu = {}, {}
        for key, scr in (("off", None), ("on", Screen(**screen))):
            t0 = time.process_time()
            runs[key] = oracle_results(ride, map_path, dem, seconds, Variant(screen=scr))
            cpu[key] = time.process_time() - t0
    rows: dict[str, list] = {k: [] for k in ("time", "status_off", "raw_off", "level_off", "jerk_off",
                                             "status_on", "raw_on", "level_on", *FACTS)}  # fmt: skip
    for a, b in zip(runs["off"], runs["on"], strict=True):
        facts = screen_facts(a.plan.problem, window) if a.plan is not None and a.status in solved else None
        for key, value in (("time", a.time_s), ("status_off", a.status), ("raw_off", a.raw_level),
                           ("level_off", a.level), ("jerk_off", a.jerk_now_mps3), ("status_on", b.status),
                           ("raw_on", b.raw_level), ("level_on", b.level)):  # fmt: skip
            rows[key].append(value)
        for f in FACTS:
            rows[f].append(getattr(facts, f) if facts is not None else math.nan)
    table = pa.table(rows).replace_schema_metadata(
        {"screen_on": json.dumps(dataclasses.asdict(Screen(**screen)))}
    )
    with atomic_path(final) as tmp_path:
        pq.write_table(table, tmp_path)
    screened = sum(r.status == SCREENED for r in runs["on"])
    return {
        "ride": name,
        "status": "done",
        "cpu_s_off": cpu["off"],
        "cpu_s_on": cpu["on"],
        "screened": screened,
    }


def analyse(tables: dict[str, dict[str, np.ndarray]], screen: dict) -> dict[str, Any]:
    """The screen's share and its misses for the given thresholds and a sweep of each; the two runs'
    level differences."""
    from curveguard.warning import Screen, ScreenFacts, clear_ahead

    def planned(t: dict[str, np.ndarray]) -> np.ndarray:
        return ~np.isnan(t["brake_demand_mps2"])

    def passing(t: dict[str, np.ndarray], scr: Any) -> np.ndarray:
        ok = planned(t)
        idx = np.nonzero(ok)[0]
        out = np.zeros(t["time"].size, bool)
        out[idx] = [clear_ahead(ScreenFacts(*(float(t[f][i]) for f in FACTS)), scr) for i in idx]
        return out

    def tally(scr: Any) -> dict[str, Any]:
        n = hit = wrong = 0
        misses = []
        for name, t in tables.items():
            p = passing(t, scr)
            n += int(planned(t).sum())
            hit += int(p.sum())
            bad = p & (t["raw_off"] != "safe")
            wrong += int(bad.sum())
            misses += [{"ride": name, "time": float(t["time"][i]), "raw": str(t["raw_off"][i]),
                        "jerk": float(t["jerk_off"][i]), **{f: float(t[f][i]) for f in FACTS}}
                       for i in np.nonzero(bad)[0]]  # fmt: skip
        return {"plans": n, "screened": hit, "share": hit / n if n else math.nan, "not_safe": wrong,
                "misses": misses[:20]}  # fmt: skip

    base = Screen(**screen)
    sweep = {
        field: {str(v): {k: v2 for k, v2 in tally(dataclasses.replace(base, **{field: v})).items()
                         if k != "misses"} for v in values}
        for field, values in SWEEP.items()
    }  # fmt: skip
    diffs = []
    # the second run's levels are those of the thresholds it ran with: compared where those are these
    same = {n: t for n, t in tables.items() if t.get("_screen_on") == dataclasses.asdict(base)}
    for name, t in same.items():
        for i in np.nonzero((t["level_off"] != t["level_on"]) | (t["raw_off"] != t["raw_on"]))[0]:
            diffs.append({"ride": name, "time": float(t["time"][i]),
                          **{k: str(t[k][i]) for k in ("status_off", "raw_off", "level_off",
                                                       "status_on", "raw_on", "level_on")}})  # fmt: skip
    frames = sum(t["time"].size for t in same.values())
    return {"thresholds": dataclasses.asdict(base), "at_thresholds": tally(base), "sweep": sweep,
            "rides_run_at_thresholds": len(same), "frames": frames, "frames_differing": len(diffs),
            "differences": diffs[:50]}  # fmt: skip


def read_ride(path: Path) -> dict[str, Any]:
    """A ride's rows, and under ``_screen_on`` the thresholds its second run used."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    rows: dict[str, Any] = {k: np.asarray(v) for k, v in table.to_pydict().items()}
    meta = table.schema.metadata or {}
    rows["_screen_on"] = json.loads(meta[b"screen_on"]) if b"screen_on" in meta else None
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", choices=("tuning", "test"), default="tuning")
    ap.add_argument("--rides", type=int, default=1, help="Rides per family and profile.")
    ap.add_argument("--first", type=int, default=0, help="The first ride of each (its seed in the split).")
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--families", default="procedural,ecrins,monaco")
    ap.add_argument("--profiles", default="calm,sporty,novice")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--screen", default="", help="Thresholds over the defaults: key=value,…")
    ap.add_argument("--out", default=None)
    ap.add_argument("--no-run", action="store_true", help="Analyse the rides stored, run none.")
    args = ap.parse_args()

    from eval_warnings import ride_name, run_all_tasks

    screen = {k: float(v) for k, v in (kv.split("=") for kv in args.screen.split(",") if kv)}
    out = args.out or f"study_screen_{args.split}"
    store = RESULTS / out
    store.mkdir(parents=True, exist_ok=True)
    jobs = [(f, p, args.split, k, args.seconds, str(store), screen)
            for f in args.families.split(",") for p in args.profiles.split(",")
            for k in range(args.first, args.first + args.rides)]  # fmt: skip
    t0 = time.perf_counter()
    rows = [] if args.no_run else run_all_tasks(screen_ride, jobs, args.workers, args.scheduler)
    wall = time.perf_counter() - t0
    names = [ride_name(f, p, k) for f, p, _, k, *_ in jobs]
    tables = {n: read_ride(store / f"{n}.parquet") for n in names if (store / f"{n}.parquet").is_file()}
    done = [r for r in rows if r["status"] == "done"]
    cpu_off, cpu_on = sum(r["cpu_s_off"] for r in done), sum(r["cpu_s_on"] for r in done)
    families = {f: analyse({n: t for n, t in tables.items() if n.startswith(f + "-")}, screen)
                for f in args.families.split(",")}  # fmt: skip
    result = {
        "machine": machine(), "split": args.split, "seconds": args.seconds, "rides": len(tables),
        "wall_s": wall, "tasks": rows,
        "cpu_s": {"off": cpu_off, "on": cpu_on, "ratio_on_off": cpu_on / cpu_off if cpu_off else math.nan,
                  "rides_run_now": len(done)},
        "all": analyse(tables, screen),
        "families": {f: {k: v for k, v in a.items() if k not in ("sweep",)} for f, a in families.items()},
    }  # fmt: skip
    write_result(out, result)
    a = result["all"]["at_thresholds"]
    print(f"{len(tables)} rides: {a['screened']} of {a['plans']} plans screened ({a['share']:.1%}), "
          f"{a['not_safe']} of them not safe; frames differing with the screen on: "
          f"{result['all']['frames_differing']} of {result['all']['frames']}; "
          f"CPU {cpu_off:.0f} s off, {cpu_on:.0f} s on")  # fmt: skip
    for f, fa in families.items():
        t = fa["at_thresholds"]
        print(f"  {f}: {t['screened']} of {t['plans']} ({t['share']:.1%}), not safe {t['not_safe']}, "
              f"frames differing {fa['frames_differing']}")  # fmt: skip


if __name__ == "__main__":
    main()
