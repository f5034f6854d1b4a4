"""``curveguard match`` the way a user runs it: real-shaped 1 Hz traces of the Monaco extract written
as GPX files and matched from the command line (start-up, reading, clean-up, matching and writing
included), fixes per second end to end; with ``--baseline REV``, the same command of that commit (a
git worktree) side by side, run for run in turn, and whether both wrote the same bytes. Then the
work of the command split by stage, timed in-process by wall clock around each stage's function
(no profiler: it slows the Python-level parts most), the rest of the command's wall time being its
start-up (interpreter, imports) and console output.

    python benchmarks/bench_match_cli.py [--traces 50] [--seed 800] [--repeat 3] [--baseline REV]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import contextlib
import filecmp
import io
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, write_result

ROOT = Path(__file__).resolve().parents[1]
MONACO = ROOT / "tests" / "data" / "monaco.osm.pbf"
STAGES = {  # stage: (module, function) as the command calls it
    "load map": ("curveguard.road.maps", "load_map"),
    "read": ("curveguard.matching.output", "read_gps"),
    "clean": ("curveguard.matching.output", "clean"),
    "match": ("curveguard.matching.output", "match"),
    "per trace": ("curveguard.matching.output", "write_match"),
}


def write_traces(folder: Path, n: int, seed: int) -> int:
    from curveguard.road.maps import load_map
    from curveguard.sim.ride import write_gpx
    from curveguard.sim.traces import drive, random_route

    net = load_map(MONACO)
    rng = np.random.default_rng(seed)
    fixes = 0
    for k in range(n):
        tr = drive(net, random_route(net, rng, 2000, 8000), rng, 12.0, 1.0, 5.0, 0.02).trace
        ele = np.full(len(tr), 50.0)
        write_gpx(folder / f"trace{k:03d}.gpx", {"time": tr.time_s, "lat": tr.lat, "lon": tr.lon, "ele": ele,
                                                 "speed": np.full(len(tr), 12.0)})  # fmt: skip
        fixes += len(tr)
    return fixes


@contextlib.contextmanager
def timed(stages: dict[str, tuple[str, str]]) -> Iterator[dict[str, float]]:
    """Wall seconds spent in each stage's function (inclusive), while the block runs."""
    import importlib

    spent = dict.fromkeys(stages, 0.0)
    saved: list[tuple[Any, str, Callable[..., Any]]] = []

    def wrap(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def run(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[name] += time.perf_counter() - t0

        return run

    for name, (module, attr) in stages.items():
        mod = importlib.import_module(module)
        saved.append((mod, attr, getattr(mod, attr)))
        setattr(mod, attr, wrap(name, getattr(mod, attr)))
    try:
        yield spent
    finally:
        for mod, attr, fn in saved:
            setattr(mod, attr, fn)


def stage_split(gpx: list[Path], out: Path) -> dict[str, float]:
    """Wall seconds per stage of the match command's own function, in-process (after one warm-up
    run, so that imports are not counted in the stages)."""
    from curveguard.cli.map import match_cmd

    with contextlib.redirect_stdout(io.StringIO()):
        match_cmd(gpx[:1], MONACO, out / "warm")
        with timed(STAGES) as spent:
            t0 = time.perf_counter()
            match_cmd(gpx, MONACO, out / "split")
            total = time.perf_counter() - t0
    split = {"total": total, **spent}
    split["write"] = split.pop("per trace") - split["read"] - split["clean"] - split["match"]
    split["other"] = total - sum(split[k] for k in ("load map", "read", "clean", "match", "write"))
    return split


def run_cli(src: Path | None, gpx: list[Path], out: Path) -> float:
    """Wall seconds of one ``curveguard match`` run (``python -m curveguard.cli``, as the installed
    ``curveguard`` script runs it), of the working tree or of the sources at ``src``."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    cmd = [
        sys.executable,
        "-m",
        "curveguard.cli",
        "match",
        "--map",
        str(MONACO),
        *map(str, gpx),
        "--out",
        str(out),
    ]
    t0 = time.perf_counter()
    run = subprocess.run(cmd, capture_output=True, text=True, check=False, env=env)
    wall = time.perf_counter() - t0
    if run.returncode != 0:
        raise SystemExit(run.stderr)
    return wall


def same_outputs(a: Path, b: Path) -> bool:
    names = sorted(p.name for p in a.iterdir() if not p.name.startswith("."))
    if names != sorted(p.name for p in b.iterdir() if not p.name.startswith(".")):
        return False
    return all(filecmp.cmp(a / n, b / n, shallow=False) for n in names)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--traces", type=int, default=50)
    ap.add_argument("--seed", type=int, default=800)
    ap.add_argument("--repeat", type=int, default=3, help="Runs of each command line (the median is kept).")
    ap.add_argument("--baseline", help="A git revision whose `curveguard match` runs side by side.")
    ap.add_argument("--out", default="match_cli")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="match-cli-"))
    result: dict[str, Any] = {"machine": machine(), "traces": args.traces}
    try:
        traces = work / "traces"
        traces.mkdir()
        fixes = write_traces(traces, args.traces, args.seed)
        gpx = sorted(traces.glob("*.gpx"))
        versions: dict[str, Path | None] = {"this tree": None}
        if args.baseline:
            tree = work / "baseline"
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(tree), args.baseline],
                           check=True)  # fmt: skip
            versions = {f"baseline {args.baseline}": tree / "src", **versions}
        walls: dict[str, list[float]] = {name: [] for name in versions}
        for _ in range(args.repeat):
            for name, src in versions.items():
                out = work / f"out-{len(walls[name])}-{name.split()[0]}"
                walls[name].append(run_cli(src, gpx, out))
        outs = [work / f"out-0-{name.split()[0]}" for name in versions]
        result.update(fixes=fixes, runs={
            name: {"wall_s": w, "median_s": statistics.median(w), "fixes_per_s": fixes / statistics.median(w)}
            for name, w in walls.items()
        })  # fmt: skip
        if len(outs) == 2:
            result["same_outputs"] = same_outputs(*outs)
        split = stage_split(gpx, work)
        split["start-up and console"] = result["runs"]["this tree"]["median_s"] - split["total"]
        result["stages_s"] = split
    finally:
        if args.baseline:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(work / "baseline")],
                           check=False, capture_output=True)  # fmt: skip
        shutil.rmtree(work, ignore_errors=True)
    for name, run in result["runs"].items():
        print(f"{name}: {fixes} fixes in {run['median_s']:.2f} s (median of {args.repeat}): "
              f"{run['fixes_per_s']:,.0f} fixes/s")  # fmt: skip
    if "same_outputs" in result:
        print("same output bytes:", result["same_outputs"])
    print("stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in result["stages_s"].items()))
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
