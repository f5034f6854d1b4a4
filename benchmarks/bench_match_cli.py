"""``curveguard match`` the way a user runs it: real-shaped 1 Hz traces of the Monaco extract written
as GPX files, matched from the command line (start-up, reading, clean-up, matching and writing
included), fixes per second end to end; then the same work in-process under a profiler, split by
stage (read, clean, match, write).

    python benchmarks/bench_match_cli.py [--traces 50] [--seed 800] [--out match_cli]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import cProfile
import pstats
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, write_result

ROOT = Path(__file__).resolve().parents[1]
MONACO = ROOT / "tests" / "data" / "monaco.osm.pbf"
STAGES = {
    "read": ("sources/gps.py", "read_gps"),
    "clean": ("sources/gps.py", "clean"),
    "match": ("matching/matcher.py", "match"),
    "per trace": ("matching/output.py", "write_match"),
    "load map": ("road/maps.py", "load_map"),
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


def stage_split(gpx: list[Path], out: Path) -> dict[str, float]:
    """Seconds per stage of the match command's own function, in-process, under cProfile."""
    from curveguard.cli.map import match_cmd

    prof = cProfile.Profile()
    prof.enable()
    match_cmd(gpx, MONACO, out)  # the command's body, as the CLI calls it
    prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    total = max(v[3] for v in stats.values())
    split = {"total": total}
    for name, (file, func) in STAGES.items():
        split[name] = sum(v[3] for (f, _, fn), v in stats.items() if f.endswith(file) and fn == func)
    split["write"] = split.pop("per trace") - split["read"] - split["clean"] - split["match"]
    return split


def writers(gpx: list[Path], out: Path) -> dict[str, float]:
    """The GeoJSON of every trace written both ways, side by side: ``json.dump`` (the stream
    encoder, in Python, as before) and ``json.dumps`` then one write (as now); the same bytes."""
    import json

    from curveguard.matching.hmm import MatchParams
    from curveguard.matching.matcher import match
    from curveguard.matching.output import geojson
    from curveguard.road.maps import load_map
    from curveguard.sources.gps import clean, read_gps

    net = load_map(MONACO)
    docs = []
    for path in gpx:
        trace, report = clean(read_gps(path))
        docs.append(geojson(net, trace, match(net, trace, MatchParams()), report.kept))
    times = {}
    for name in ("dump", "dumps"):
        t0 = time.perf_counter()
        for k, doc in enumerate(docs):
            with open(out / f"{k}.{name}.geojson", "w", encoding="utf-8") as fh:
                json.dump(doc, fh) if name == "dump" else fh.write(json.dumps(doc))
        times[name] = time.perf_counter() - t0
    same = all((out / f"{k}.dump.geojson").read_bytes() == (out / f"{k}.dumps.geojson").read_bytes()
               for k in range(len(docs)))  # fmt: skip
    return {"json_dump_s": times["dump"], "json_dumps_s": times["dumps"], "same_bytes": float(same)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--traces", type=int, default=50)
    ap.add_argument("--seed", type=int, default=800)
    ap.add_argument("--out", default="match_cli")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="match-cli-"))
    try:
        traces = work / "traces"
        traces.mkdir()
        fixes = write_traces(traces, args.traces, args.seed)
        gpx = sorted(traces.glob("*.gpx"))
        cmd = [
            str(Path(sys.executable).with_name("curveguard")),
            "match",
            "--map",
            str(MONACO),
            *map(str, gpx),
            "--out",
        ]
        t0 = time.perf_counter()
        run = subprocess.run([*cmd, str(work / "out")], capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t0
        if run.returncode != 0:
            raise SystemExit(run.stderr)
        split = stage_split(gpx, work / "out2")
        (work / "w").mkdir()
        write = writers(gpx, work / "w")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    result: dict[str, Any] = {
        "machine": machine(), "traces": args.traces, "fixes": fixes, "wall_s": wall,
        "fixes_per_s": fixes / wall, "stages_s": split, "geojson_writers": write,
    }  # fmt: skip
    print(f"{fixes} fixes in {wall:.1f} s from the command line: {fixes / wall:,.0f} fixes/s")
    print("in-process: " + ", ".join(f"{k} {v:.2f} s" for k, v in split.items()))
    print(f"GeoJSON: json.dump {write['json_dump_s']:.2f} s, json.dumps {write['json_dumps_s']:.2f} s "
          f"(same bytes: {bool(write['same_bytes'])})")  # fmt: skip
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
