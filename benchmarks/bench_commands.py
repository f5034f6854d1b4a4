"""Each command as a user runs it, split by stage: ``profile``, ``match``, ``sim ride`` (with and
without a camera) and ``analyze`` (a camera-less ride and a video ride), each run once from the
command line in a child process that times the command's stages by wall clock around their
functions (no profiler) and reports its imports (``-X importtime``). What the wall time has beyond
the stages and the imports is the interpreter's start and exit, the console and the command's own
glue.

    python benchmarks/bench_commands.py [--out commands] [--only profile,match]

The stages of a command are its :data:`COMMANDS` entry; the core ones (the work the command exists
for) are listed first and marked, so that the share of everything else is the table's last column.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import contextlib
import functools
import importlib
import importlib.abc
import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
MONACO = ROOT / "tests" / "data" / "monaco.osm.pbf"


@dataclass(frozen=True)
class Command:
    """A command line (``{work}`` is the scratch folder) and the functions of its stages."""

    argv: tuple[str, ...]
    core: dict[str, tuple[str, str]]
    """Stage → (module, function): the work the command exists for."""
    edges: dict[str, tuple[str, str]]
    """Stage → (module, function): reading and writing files, loading the map."""


_SIM = {
    "road": ("curveguard.sim.ride", "procedural_road"),
    "motion": ("curveguard.sim.ride", "ride_motion"),
    "truth": ("curveguard.sim.ride", "truth_tables"),
    "world": ("curveguard.sim.ride", "make_world"),
    "GPS": ("curveguard.sim.ride", "gps_fixes"),
    "IMU": ("curveguard.sim.ride", "imu_samples"),
    "video": ("curveguard.sim.ride", "write_ride_video"),
}
_SIM_FILES = {
    "map file": ("curveguard.sim.mapfile", "road_osm"),
    "GPX": ("curveguard.sim.ride", "write_gpx"),
    "imu.csv": ("curveguard.sim.ride", "write_imu_csv"),
    "Parquet": ("curveguard.sim.ride", "_write_parquet"),
}
_ANALYZE = {"analysis": ("curveguard.pipeline.analyze", "analyze_ride")}
_REPORT = {
    "IMU and lean": ("curveguard.pipeline.analyze", "imu_feed"),
    "outputs and report": ("curveguard.report.outputs", "write_outputs"),
}
_MODELS = {"load the models": ("curveguard.perception.infer", "Perception.from_files")}  # imports torch

COMMANDS: dict[str, Command] = {
    "profile": Command(
        ("profile", "--map", str(MONACO), "--gps", "{work}/traces/trace000.gpx", "--out", "{work}/route.csv"),
        {"match and profile": ("curveguard.matching.along", "profile_along_trace")},
        {
            "load map": ("curveguard.road.maps", "load_map"),
            "read GPS": ("curveguard.sources.gps", "read_gps"),
            "write CSV": ("curveguard.road.route", "write_profile_csv"),
        },
    ),
    "match": Command(
        ("match", "--map", str(MONACO), "{work}/traces/*.gpx", "--out", "{work}/matched"),
        {"match": ("curveguard.matching.output", "match")},
        {
            "load map": ("curveguard.road.maps", "load_map"),
            "read GPS": ("curveguard.matching.output", "read_gps"),
            "write (per trace)": ("curveguard.matching.output", "write_match"),
        },
    ),
    "sim ride --no-video (60 s)": Command(
        ("sim", "ride", "--seconds", "60", "--seed", "4", "--no-video", "--out", "{work}/ride60"),
        _SIM,
        _SIM_FILES,
    ),
    "sim ride (20 s of video)": Command(
        (
            "sim",
            "ride",
            "--seconds",
            "20",
            "--seed",
            "5",
            "--fps",
            "15",
            "--width",
            "480",
            "--height",
            "270",
            "--out",
            "{work}/ride20",
        ),
        _SIM,
        _SIM_FILES,
    ),
    "analyze, no camera (60 s)": Command(
        ("analyze", "{work}/ride60", "--map", "{work}/ride60/map.osm", "--out", "{work}/an60"),
        _ANALYZE,
        _REPORT,
    ),
    "analyze, video (20 s)": Command(
        ("analyze", "{work}/ride20", "--map", "{work}/ride20/map.osm", "--out", "{work}/an20"),
        _ANALYZE,
        {**_MODELS, **_REPORT},
    ),
}
ANALYSIS_CORE = ("perception", "alignment", "profile", "planning")
"""An analysis's own stages (``Analysis.timings_s``) that are its core work; its ``matching`` stage
is reading the GPS file, the map and the DEM (the matching itself is in ``profile``), shown here as
"read GPS, map, DEM"."""
NESTED = {"write (per trace)": ("read GPS", "match")}
"""Stages timed inside another: subtracted from it."""


STAGE_IN, STAGE_OUT = "@@ stage in", "@@ stage out"
"""Lines a timed stage writes to standard error as it starts and ends, among ``-X importtime``'s
lines, so that an import made inside a stage is counted in that stage and not again as start-up."""


@contextlib.contextmanager
def timed(stages: dict[str, tuple[str, str]], seen: dict[str, Any]) -> Iterator[dict[str, float]]:
    """Wall seconds spent in each stage's function (inclusive) while the block runs; the last value
    each returned is kept in ``seen``."""
    spent = dict.fromkeys(stages, 0.0)
    saved: list[tuple[Any, str, Callable[..., Any]]] = []

    def wrap(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def run(*args: Any, **kwargs: Any) -> Any:
            print(STAGE_IN, name, file=sys.stderr, flush=True)
            t0 = time.perf_counter()
            try:
                seen[name] = fn(*args, **kwargs)
                return seen[name]
            finally:
                spent[name] += time.perf_counter() - t0
                print(STAGE_OUT, name, file=sys.stderr, flush=True)

        return run

    def patch(name: str, attr_path: str, module: Any) -> None:
        owner = module
        *path, attr = attr_path.split(".")  # "Class.method": a method of a class of the module
        for part in path:
            owner = getattr(owner, part)
        saved.append((owner, attr, vars(owner)[attr]))
        fn = wrap(name, getattr(owner, attr))
        setattr(owner, attr, staticmethod(fn) if path else fn)

    hook = _OnImport()
    for name, (module, attr) in stages.items():
        hook.then(module, functools.partial(patch, name, attr))
    sys.meta_path.insert(0, hook)
    try:
        yield spent
    finally:
        sys.meta_path.remove(hook)
        for owner, attr, fn in saved:
            setattr(owner, attr, fn)


class _OnImport(importlib.abc.MetaPathFinder):
    """Calls each module's callbacks as soon as the command imports it (before any importer binds
    its names), so that timing a stage imports nothing the command would not: wrapping
    ``Perception.from_files`` must not import torch at start-up."""

    def __init__(self) -> None:
        self.pending: dict[str, list[Callable[[Any], None]]] = {}

    def then(self, module: str, callback: Callable[[Any], None]) -> None:
        if module in sys.modules:
            callback(sys.modules[module])
        else:
            self.pending.setdefault(module, []).append(callback)

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname not in self.pending:
            return None
        others = (f for f in sys.meta_path if f is not self and hasattr(f, "find_spec"))
        spec = next((sp for f in others if (sp := f.find_spec(fullname, path, target)) is not None), None)
        if spec is None or spec.loader is None:
            return spec
        run_module, callbacks = spec.loader.exec_module, self.pending.pop(fullname)

        def exec_module(module: Any) -> None:
            run_module(module)
            for callback in callbacks:
                callback(module)

        spec.loader.exec_module = exec_module
        return spec


def child(name: str, work: str, out: str) -> None:
    """Run one command's ``main`` with its stages timed; write the times to ``out``."""
    from curveguard.cli import main

    t_main = time.perf_counter()
    cmd = COMMANDS[name]
    seen: dict[str, Any] = {}
    argv = [a.format(work=work) for a in cmd.argv]
    argv = [
        g for a in argv for g in (sorted(map(str, Path(a).parent.glob(Path(a).name))) if "*" in a else [a])
    ]
    sys.argv = ["curveguard", *argv]
    with timed({**cmd.core, **cmd.edges}, seen) as spent:
        code: object = 0
        try:
            main()
        except SystemExit as exc:
            code = exc.code
    done = time.perf_counter()
    stages = dict(spent)
    for outer, inner in NESTED.items():
        if outer in stages:
            stages[outer] -= sum(stages[k] for k in inner)
    inside = getattr(seen.get("analysis"), "timings_s", None)
    result = {"exit": code, "main_s": done - t_main, "stages_s": stages,
              "analysis_stages_s": inside or {}}  # fmt: skip
    Path(out).write_text(json.dumps(result))


def import_seconds(stderr: str) -> float:
    """Seconds of the imports made outside every timed stage, from ``-X importtime``'s report: the
    sum of those top-level imports' cumulative times (an import made inside a stage, e.g. torch on
    loading the models, is that stage's time)."""
    total, depth = 0, 0
    for line in stderr.splitlines():
        depth += line.startswith(STAGE_IN) - line.startswith(STAGE_OUT)
        if (
            depth == 0
            and line.startswith("import time:")
            and line.count("|") == 2
            and "cumulative" not in line
        ):
            name = line.split("|")[2]
            if name.startswith(" ") and not name.startswith("  "):  # one space: a top-level import
                total += int(line.split("|")[1])
    return total / 1e6


def run(name: str, work: Path) -> dict[str, Any]:
    times = work / f"{name.split()[0]}-{abs(hash(name))}.json"
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", __file__, "--child", name, "--work", str(work), "--times", str(times)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    if proc.returncode != 0 or not times.is_file():
        raise SystemExit(f"{name}: {proc.stderr.strip().splitlines()[-1:] or proc.returncode}")
    got = json.loads(times.read_text())
    if got["exit"] not in (0, None):
        raise SystemExit(f"{name}: exit {got['exit']}: {proc.stderr.strip()[-300:]}")
    cmd = COMMANDS[name]
    core_stages = {k: got["stages_s"][k] for k in cmd.core}
    edges = {k: got["stages_s"][k] for k in cmd.edges}
    inside = {  # "report" is write_outputs' own; the analysis' "matching" is reading its files
        ("read GPS, map, DEM" if k == "matching" else k): v
        for k, v in got["analysis_stages_s"].items()
        if k != "report"
    }
    if inside:  # an analysis: its own split, the files (decode, overlay, the rest) apart
        set_up = sum(v for k, v in edges.items() if k in ("load the models", "IMU and lean"))
        rest = core_stages.pop("analysis") - sum(inside.values()) - set_up
        core_stages = {k: v for k, v in inside.items() if k in ANALYSIS_CORE}
        edges = {
            **{k: v for k, v in inside.items() if k not in ANALYSIS_CORE},
            "analysis, the rest": rest,
            **edges,
        }
    core = sum(core_stages.values())
    imports = import_seconds(proc.stderr)
    return {
        "wall_s": wall, "core_s": core, "core_stages_s": core_stages, "edge_stages_s": edges,
        "imports_s": imports, "other_s": wall - core - sum(edges.values()) - imports,
        "not_core_share": (wall - core) / wall, "analysis_stages_s": got["analysis_stages_s"],
    }  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="commands")
    ap.add_argument("--only", help="Comma-separated command names (a prefix is enough).")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--work", help=argparse.SUPPRESS)
    ap.add_argument("--times", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child, args.work, args.times)
        return
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from _common import machine, write_result
    from bench_match_cli import write_traces

    names = [n for n in COMMANDS if not args.only or any(n.startswith(p) for p in args.only.split(","))]
    result: dict[str, Any] = {"machine": machine(), "commands": {}}
    with tempfile.TemporaryDirectory(prefix="commands-") as tmp:
        work = Path(tmp)
        (work / "traces").mkdir()
        result["match_fixes"] = write_traces(work / "traces", 50, 800)
        for name in names:
            got = run(name, work)
            result["commands"][name] = got
            print(f"{name}: {got['wall_s']:.2f} s; core {got['core_s']:.2f} s; imports {got['imports_s']:.2f} s;"
                  f" not core {100 * got['not_core_share']:.0f} %; "
                  + ", ".join(f"{k} {v:.2f}" for k, v in got["edge_stages_s"].items()), flush=True)  # fmt: skip
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
