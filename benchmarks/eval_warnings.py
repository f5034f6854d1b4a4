"""The warning evaluation of DESIGN §8, over road families and rider profiles, as tasks on Dask.

Each ride is a task: simulated (``sim.ride``; 40 % of the curves that slow the rider approached too
fast), map-matched, profiled and fed through the live path at 10 Hz with oracle perception (the
ride's true lane offset and roll: ``bench_warnings.oracle_results``), then stored as a folder of
Parquet files — the frames as the warning decision read them (``pipeline.relevel.log_frames``), the
truth the measure needs, the curves — written under a temporary name and renamed into place, so an
interrupted run resumes where it stopped and every metric (and another warning configuration, by
``pipeline.relevel.relevel``) is recomputed from the files without planning again. A ride that fails
is reported in one line and the rest go on.

Road families: ``procedural`` (country roads), ``ecrins`` (hairpin stacks of the bundled IGN layer
over its DEM), ``monaco`` (the town streets of ``tests/data/monaco.osm.pbf``, flat). Rider profiles:
``sim.rider.RIDER_PROFILES``. Seeds: ``--split tuning`` rides 0, 1, …; ``--split test`` rides
10000, 10001, … of each (family, profile): parameters are chosen on tuning rides only.

    python benchmarks/eval_warnings.py --split tuning [--rides 4] [--seconds 120]
        [--families procedural,ecrins,monaco] [--profiles calm,sporty,novice]
        [--workers 2 | --scheduler ADDRESS] [--out warning_eval] [--speedup SECONDS] [--solver NAME]
        [--rider-profiles rider_profile]
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
import traceback
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import RESULTS, keep_run_figures, machine, write_result  # noqa: E402

FAMILIES = ("procedural", "ecrins", "monaco")
MONACO = HERE.parent / "tests" / "data" / "monaco.osm.pbf"
TAIL_S = 15.0
SPLIT_SEED = {"tuning": 0, "test": 10_000}
SIM_SEED = {"procedural": 200, "ecrins": 100, "monaco": 300}
ACT_BRAKES_MPS2 = (1.5, 2.0, 2.5, 3.0, 4.0, float("inf"))
"""The brakings (``WarningConfig.act_brake_mps2``) whose time to act each frame also logs, so that a
replay (``tune_warnings.py``) can gate the danger on any of them without planning again."""


def default_solver() -> str:
    """The solver the rides are planned with where ``--solver`` names none: ``analyze``'s."""
    from curveguard.pipeline.analyze import AnalyzeOptions

    return AnalyzeOptions().solver


def ride_name(family: str, profile: str, k: int) -> str:
    return f"{family}-{profile}-{k:05d}"


def simulate(out: Path, family: str, profile: str, seed: int, seconds: float) -> tuple[Path, Path | None]:
    """Ride ``seed`` of a family and profile into ``out``; the map and DEM to analyse it with."""
    from curveguard.pipeline.demo import bundled_road
    from curveguard.sim.ride import RideOptions, write_ride
    from curveguard.sim.rider import RIDER_PROFILES

    rider = replace(RIDER_PROFILES[profile], danger_share=0.4)
    opts = RideOptions(seconds=seconds + TAIL_S, video=False, rider=rider)
    sim_seed = SIM_SEED[family] + seed
    if family == "ecrins":
        roads, dem = bundled_road()
        write_ride(out, opts, sim_seed, map_path=roads, dem_path=dem, progress=False)
        return roads, dem
    if family == "monaco":
        write_ride(out, opts, sim_seed, map_path=MONACO, progress=False)
        return MONACO, None
    write_ride(out, opts, sim_seed, progress=False)
    return out / "map.osm", None


def rider_estimates(name: str, key: str) -> dict[str, float]:
    """Each rider profile's estimate ``key`` (``lateral_mps2``, ``brake_mps2``, …) in a
    ``bench_rider_profile.py`` result, the mean over the result's families."""
    import json

    path = RESULTS / f"{name}.json"
    if not path.is_file():
        raise SystemExit(f"no rider profile result {path}")
    values: dict[str, list[float]] = {}
    for cell_name, cell in json.loads(path.read_text())["cells"].items():
        values.setdefault(cell_name.split("/")[1], []).append(cell["estimate"][key])
    return {profile: float(np.mean(v)) for profile, v in values.items()}


def rider_weights(name: str) -> dict[str, float]:
    """Each rider profile's q_a from its estimated comfortable lateral acceleration
    (:func:`rider_estimates`) through ``planning.comfort.comfort_weights``, as
    ``RiderProfile.cost_weights`` does for ``analyze --rider``."""
    from curveguard.params import CostWeights, Vehicle
    from curveguard.planning.comfort import comfort_weights

    lateral = rider_estimates(name, "lateral_mps2")
    return {p: comfort_weights(a, Vehicle(), CostWeights()).accel for p, a in lateral.items()}


def run_ride(
    family: str,
    profile: str,
    split: str,
    k: int,
    seconds: float,
    root: str,
    warning: dict[str, Any],
    solver: str | None = None,
    accel_weight: float | None = None,
) -> dict[str, Any]:
    """One task: the ride's folder of results under ``root`` (kept if it is already there), run with
    the warning settings ``warning`` over the defaults, the plans' ``solver`` and their price on g-g
    usage q_a, ``accel_weight`` (None: the defaults)."""
    name = ride_name(family, profile, k)
    final = Path(root) / name
    if final.is_dir():
        return {"ride": name, "status": "kept"}
    t0 = time.process_time()
    try:
        if str(HERE) not in sys.path:  # a worker of a cluster started elsewhere
            sys.path.insert(0, str(HERE))
        import pyarrow as pa
        import pyarrow.parquet as pq

        from bench_warnings import Variant, oracle_results
        from curveguard.pipeline.measure import read_truth
        from curveguard.pipeline.quality import read_curves
        from curveguard.pipeline.relevel import log_frames
        from curveguard.warning import WarningConfig

        with tempfile.TemporaryDirectory() as tmp:
            ride = Path(tmp) / "ride"
            map_path, dem = simulate(ride, family, profile, SPLIT_SEED[split] + k, seconds)
            config = WarningConfig.from_dict(warning, base=Variant().warning_config())
            variant = Variant()
            if solver is not None:
                variant = replace(variant, solver=solver)
            if accel_weight is not None:
                variant = replace(variant, accel_weight=accel_weight)
            results = oracle_results(ride, map_path, dem, seconds, variant, config)
            part = Path(root) / f".{name}.part"
            shutil.rmtree(part, ignore_errors=True)
            part.mkdir(parents=True)
            log = log_frames(results, config, ACT_BRAKES_MPS2)
            for fname, table in (("frames", log), ("truth", read_truth(ride)), ("curves", read_curves(ride))):
                pq.write_table(
                    pa.table({key: np.asarray(v) for key, v in table.items()}), part / f"{fname}.parquet"
                )
            os.replace(part, final)
    except Exception as exc:  # a failed ride is reported, the rest go on
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return {"ride": name, "status": "failed", "error": last}
    return {"ride": name, "status": "done", "cpu_s": time.process_time() - t0}


def read_ride(folder: Path) -> dict[str, dict[str, np.ndarray]]:
    import pyarrow.parquet as pq

    return {
        part: {k: np.asarray(v) for k, v in pq.read_table(folder / f"{part}.parquet").to_pydict().items()}
        for part in ("frames", "truth", "curves")
    }


def run_all(jobs: list[tuple], workers: int, scheduler: str | None, progress: bool = True) -> list[dict]:
    """:func:`run_all_tasks` of :func:`run_ride`."""
    return run_all_tasks(run_ride, jobs, workers, scheduler, progress)


def run_all_tasks(
    task: Any, jobs: list[tuple], workers: int, scheduler: str | None, progress: bool = True
) -> list[dict]:
    """``task(*job)`` for each job on Dask distributed: a ``LocalCluster`` of ``workers``
    single-threaded processes, or the cluster at ``scheduler``; progress as they finish."""
    from dask.distributed import Client, LocalCluster, as_completed
    from rich.progress import Progress

    cluster = None if scheduler else LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)
    with Client(scheduler or cluster) as client:
        futures = {client.submit(task, *job, pure=False): job for job in jobs}
        out = []
        with Progress(disable=not progress, transient=True) as bar:
            task = bar.add_task("rides", total=len(futures))
            for fut in as_completed(futures):
                try:
                    row = fut.result()
                except Exception as exc:  # a worker lost, …: that ride fails, the rest go on
                    f, p, _, k, *_ = futures[fut]
                    row = {
                        "ride": ride_name(f, p, k),
                        "status": "failed",
                        "error": f"{type(exc).__name__}: {exc}",
                    }
                if row["status"] == "failed":
                    print(f"failed: {row['ride']}: {row['error']}", flush=True)
                out.append(row)
                bar.advance(task)
    if cluster is not None:
        cluster.close()
    return out


def summary(root: Path, names: list[str], config: Any) -> dict[str, Any]:
    """The measure per (family, profile), per family and over all, from the stored rides, with the
    shown levels replayed under ``config`` (the runs' own: the levels as shown), or under
    ``config[profile]`` where it is a mapping from rider profile to configuration (a personal one)."""
    from curveguard.params import Vehicle
    from curveguard.pipeline.measure import measure_ride, summarise
    from curveguard.pipeline.relevel import relevel

    by_cell: dict[tuple[str, str], list] = {}
    rows: list[dict[str, Any]] = []
    km_by_ride: dict[str, float] = {}
    km_total, seconds_total = 0.0, 0.0
    for name in names:
        folder = root / name
        if not folder.is_dir():
            continue
        family, profile, _ = name.split("-")
        r = read_ride(folder)
        levels = relevel(r["frames"], config[profile] if isinstance(config, dict) else config)
        m = measure_ride(r["frames"]["time"], levels, r["truth"], r["curves"], Vehicle().ay_max)
        by_cell.setdefault((family, profile), []).append(m)
        rows.extend(
            {"ride": name, "family": family, "profile": profile, **_approach_row(a)} for a in m.approaches
        )
        t = r["truth"]
        keep = t["time"] <= r["frames"]["time"][-1]
        km_by_ride[name] = float(np.ptp(t["s"][keep])) / 1000
        km_total += km_by_ride[name]
        seconds_total += float(r["frames"]["time"][-1] - r["frames"]["time"][0])
    out: dict[str, Any] = {
        "rides": sum(len(v) for v in by_cell.values()),
        "km": km_total,
        "hours": seconds_total / 3600,
    }
    out["cells"] = {f"{f}/{p}": {"rides": len(v), **summarise(v)} for (f, p), v in sorted(by_cell.items())}
    for family in sorted({f for f, _ in by_cell}):
        rides = [m for (f, _), v in by_cell.items() if f == family for m in v]
        out["cells"][f"{family}/all"] = {"rides": len(rides), **summarise(rides)}
    out["all"] = summarise([m for v in by_cell.values() for m in v])
    out["approach_rows"] = rows
    out["km_by_ride"] = km_by_ride
    return out


def _approach_row(a: Any) -> dict[str, Any]:
    return {
        "curve": a.curve, "entry_s": a.entry_s, "t_pnr2_s": a.t_pnr2_s, "t_pnr4_s": a.t_pnr4_s,
        "first_danger_s": a.first_danger_s, "in_time": a.in_time, "floor": a.floor, "missed": a.missed,
        "lead_s": a.lead_s,
    }  # fmt: skip


def write_approaches(rows: list[dict[str, Any]], path: Path) -> Path:
    """Every warnable dangerous approach scored, one row each (Parquet, written atomically)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from curveguard._io import atomic_path

    cols = list(rows[0]) if rows else ["ride"]
    with atomic_path(path) as tmp:
        pq.write_table(pa.table({c: [r[c] for r in rows] for c in cols}), tmp)
    return path


def speedup(seconds: float, rides: int) -> dict[str, float]:
    """Wall time of the same rides on 1 and on 2 workers (fresh folders each), s, and their ratio."""
    jobs = [("procedural", "calm", "tuning", k, seconds) for k in range(rides)]
    wall = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_all([(*j, tmp, {}) for j in jobs], workers, None, progress=False)
            wall[workers] = time.perf_counter() - t0
    return {
        "rides": rides,
        "seconds": seconds,
        "wall_1_s": wall[1],
        "wall_2_s": wall[2],
        "speedup": wall[1] / wall[2],
    }


def main() -> None:
    from curveguard.errors import InputError
    from curveguard.sim.rider import RIDER_PROFILES
    from curveguard.warning import WarningConfig
    from curveguard.warning.rule import overrides_from_text

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", choices=tuple(SPLIT_SEED), required=True)
    ap.add_argument("--rides", type=int, default=4, help="Rides per family and profile.")
    ap.add_argument("--seconds", type=float, default=120.0, help="Analysed seconds per ride.")
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--profiles", default=",".join(RIDER_PROFILES))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler", default=None, help="A Dask scheduler's address (default: a LocalCluster).")
    ap.add_argument("--out", default="warning_eval", help="Name of the ride store and the result.")
    ap.add_argument("--no-run", action="store_true", help="Summarise the rides already stored; run none.")
    ap.add_argument("--solver", default=None, help="The plans' solver (default: analyze's).")
    ap.add_argument(
        "--rider-profiles", metavar="NAME",
        help="A bench_rider_profile.py result under benchmarks/results/: plan each ride with its rider "
        "profile's comfort weights (RiderProfile.cost_weights of the estimate), as analyze --rider does.",
    )  # fmt: skip
    ap.add_argument(
        "--warning", action="append", metavar="KEY=VALUE",
        help="A warning setting the rides are run with (e.g. min_speed_kmh=20, to plan slower frames "
        "for replays); the summary is of the default configuration.",
    )  # fmt: skip
    ap.add_argument(
        "--speedup", type=float, default=0.0, metavar="SECONDS",
        help="Also time 4 procedural rides of this many seconds on 1 and on 2 workers (0: no).",
    )  # fmt: skip
    args = ap.parse_args()
    families, profiles = args.families.split(","), args.profiles.split(",")
    for f in families:
        if f not in FAMILIES:
            raise SystemExit(f"unknown family {f!r}; known: {', '.join(FAMILIES)}")
    for p in profiles:
        if p not in RIDER_PROFILES:
            raise SystemExit(f"unknown profile {p!r}; known: {', '.join(RIDER_PROFILES)}")
    root = RESULTS / args.out / f"{args.split}-{args.seconds:g}s"
    root.mkdir(parents=True, exist_ok=True)
    run_warning = overrides_from_text(args.warning)
    WarningConfig.from_dict(run_warning)  # bad settings fail here
    weights = rider_weights(args.rider_profiles) if args.rider_profiles else {}
    jobs = [
        (f, p, args.split, k, args.seconds, str(root), run_warning, args.solver, weights.get(p))
        for k in range(args.rides)
        for f in families
        for p in profiles
    ]
    t0 = time.perf_counter()
    rows = [] if args.no_run else run_all(jobs, args.workers, args.scheduler)
    wall = time.perf_counter() - t0
    names = [ride_name(f, p, k) for f, p, _, k, *_ in jobs]
    result: dict[str, Any] = {
        "machine": machine(),
        "split": args.split,
        "seconds": args.seconds,
        "workers": args.workers,
        "solver": args.solver or default_solver(),
    }
    if weights:
        result["rider_accel_weights"] = {"from": args.rider_profiles, **weights}
    try:
        result.update(summary(root, names, WarningConfig()))
    except InputError as exc:  # a store logged before today's default cannot be replayed under it
        raise SystemExit(f"eval_warnings.py: {exc}") from None
    approaches = write_approaches(
        result.pop("approach_rows"), RESULTS / f"{args.out}_{args.split}_approaches.parquet"
    )
    print("wrote", approaches)
    done = [r for r in rows if r["status"] == "done"]
    result["failed"] = [r for r in rows if r["status"] == "failed"]
    result["wall_s"] = wall
    km_done = sum(result["km_by_ride"][r["ride"]] for r in done if r["ride"] in result["km_by_ride"])
    result["cpu_s_per_km"] = sum(r["cpu_s"] for r in done) / km_done if km_done else None
    if args.speedup:
        result["speedup_1_to_2_workers"] = speedup(args.speedup, 4)
    if args.no_run:  # the run's own figures stay those of the run
        for key in ("workers", "wall_s", "cpu_s_per_km", "failed"):
            result.pop(key, None)
        keep_run_figures(
            result, RESULTS / f"{args.out}_{args.split}.json",
            ("workers", "wall_s", "cpu_s_per_km", "failed", "speedup_1_to_2_workers"),
        )  # fmt: skip
    a = result["all"]
    print(
        f"{result['rides']} rides, {result['km']:.1f} km: in time {a['in_time']} of {a['warnable_dangerous']} "
        f"{a['in_time_ci95']}, nuisance {a['nuisance_per_100km']} per 100 km, safe warned {a['safe_warned_share']}",
        flush=True,
    )
    print("wrote", write_result(f"{args.out}_{args.split}", result))


if __name__ == "__main__":
    main()
