"""BENCHMARKS.md and EXPERIMENTS.md checked against the results they quote (nothing is rerun).

- Tables written from the stored JSON (the planner's, the camera-less rides', the end-to-end stages
  and the warnings' through ``tables_warnings.py``) must appear in BENCHMARKS.md row for row, and
  the date of each result file must be stated beside them.
- Every ``benchmarks/…py`` script a document names exists; every result file BENCHMARKS.md or
  EXPERIMENTS.md names exists under ``benchmarks/results/``; every result file there is named by a
  document (BENCHMARKS.md, EXPERIMENTS.md, ``docs/``, the model card), so nothing stale is kept.

    python benchmarks/check_documents.py            # exit 1 and one line per mismatch
    python benchmarks/check_documents.py --print planner   # a table, to paste after a rerun
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import compare_warnings  # noqa: E402
import tables_warnings  # noqa: E402

RESULTS = HERE / "results"
DOCUMENTS = ("BENCHMARKS.md", "EXPERIMENTS.md")
NAMING = (*DOCUMENTS, "README.md", "docs", "src/curveguard/weights/MODEL_CARD.md")


def _f(x: float, digits: int) -> str:
    return f"{x:.{digits}f}"


def planner_horizons(d: dict[str, Any]) -> list[str]:
    return [
        f"| {r['solver']} | {r['horizon_m']} | {_f(r['build_s'], 2)} | {_f(r['cold_median_s'], 3)} | "
        f"{r['iterations']} | {r['status']} | {_f(r['jerk_now'], 3)} |"
        for r in d["horizons"]
    ]


def planner_receding(d: dict[str, Any]) -> list[str]:
    out = []
    for r in d["receding"]:
        lv = r["levels"]
        out.append(
            f"| {r['solver']} | {r['road_km']:g} km | {r['horizon_m']:g} m | {r['steps']} | "
            f"{_f(r['warm_median_ms'], 1)} | {_f(r['warm_p99_ms'], 1)} | {_f(r['warm_max_ms'], 1)} | "
            f"{r['warm_iterations_median']:g} | {_f(r['cold_median_ms'], 1)} | {r['cold_iterations_median']:g} | "
            f"{100 * r['optimal_fraction']:.1f}% | {lv['safe']}/{lv['caution']}/{lv['danger']} |"
        )
    return out


CAMERALESS = (
    ("logger_no_screen", "`roll_deg` (a logger) | off"),
    ("logger", "`roll_deg` (a logger) | on"),
    ("gyroscope", "gyroscope over the GPS track's lean | on"),
    ("gps_track", "the GPS track's lean atan(u²κ/g) | on"),
)


def cameraless(d: dict[str, Any]) -> list[str]:
    import numpy as np

    out = []
    for key, name in CAMERALESS:
        runs = [r[key] for r in d["rides"]]
        x = float(np.median([r["real_time_x"] for r in runs]))
        med = float(np.median([r["lean_error_deg_median"] for r in runs]))
        p95 = ", ".join(f"{r['lean_error_deg_p95']:.1f}°" for r in runs)
        out.append(f"| {name} | {x:.1f}× | {med:.1f}° | {p95} |")
    return out


def pipeline_stages(d: dict[str, Any]) -> list[str]:
    runs = list(d["runs"].values())
    names = list(runs[0]["stages_s"])
    out = []
    for k in names:
        cells = " | ".join(
            f"{_f(r['stages_s'].get(k, 0.0), 1)} | {_f(1000 * r['stages_s'].get(k, 0.0) / r['frames'], 1)}"
            for r in runs
        )
        out.append(f"| {k} | {cells} |")
    walls = " | ".join(f"**{_f(r['analysis_wall_s'], 1)}** | {_f(r['realtime_factor'], 2)}×" for r in runs)
    out.append(f"| **analysis wall time** | {walls} |")
    return out


def season_runs(d: dict[str, Any]) -> list[str]:
    return [
        f"| {name} | {r['rides']} | {r['km']:.2f} | {_f(r['wall_s'], 1)} | {_f(r['wall_s_per_km'], 1)} | "
        f"{_f(r['cpu_s_per_km'], 1)} |"
        for name, r in d["runs"].items()
    ]


def match_cli(d: dict[str, Any]) -> list[str]:
    runs = d["runs"]
    base = next((r for name, r in runs.items() if name.startswith("baseline")), None)
    out = []
    for name, r in runs.items():
        ratio = f"{r['median_s'] / base['median_s']:.2f}" if base else "–"
        walls = ", ".join(_f(w, 2) for w in r["wall_s"])
        out.append(
            f"| {name} | {d['fixes']:,} | {walls} | {_f(r['median_s'], 2)} | {r['fixes_per_s']:,.0f} | {ratio} |"
        )
    st = d["stages_s"]
    stages = ("load map", "read", "clean", "match", "write", "other", "start-up and console")
    out.append("| " + " | ".join(_f(st[k], 2) for k in stages) + " |")
    return out


def commands(d: dict[str, Any]) -> list[str]:
    out = []
    for name, c in d["commands"].items():
        core = ", ".join(f"{k} {_f(v, 2)}" for k, v in c["core_stages_s"].items() if v >= 0.005)
        edges = ", ".join(f"{k} {_f(v, 2)}" for k, v in c["edge_stages_s"].items() if v >= 0.005)
        out.append(
            f"| {name} | {_f(c['wall_s'], 2)} | {_f(c['core_s'], 2)} ({core}) | {edges} | {_f(c['imports_s'], 2)} | "
            f"{_f(c['other_s'], 2)} | {100 * c['not_core_share']:.0f} % |"
        )
    return out


def rider_recovery(d: dict[str, Any]) -> list[str]:
    out = []
    for name, c in d["cells"].items():
        if "error" in c:
            out.append(f"| {name} | {c['rides']} | {c['error']} | | |")
            continue
        cells = " | ".join(
            f"{c['estimate'][q]:.2f} / {c['truth'][q]:.2f} ({100 * c['relative_error'][q]:+.0f} %)"
            for q in ("lateral_mps2", "brake_mps2", "accel_mps2")
        )
        out.append(f"| {name} | {c['rides']} | {cells} |")
    return out


def planner_modes(d: dict[str, Any]) -> list[str]:
    out = []
    for r in d["rows"]:
        full = str(r["full_solves"]) if r["mode"] == "rti" else "–"
        out.append(
            f"| {r['mode']} | {r['horizon_m']:g} m / {r['ds_m']:g} m | {r['seed']} | {r['plans']} | "
            f"{_f(r['median_ms'], 1)} | {_f(r['p99_ms'], 1)} | {_f(r['max_ms'], 1)} | "
            f"{r['iterations_median']:.0f} | {full} | {r['jerk_within_share']:.1%} | "
            f"{r['jerk_gap_max']:.4f} | {r['level_differences']} |"
        )
    return out


def live_runs(d: dict[str, Any]) -> list[str]:
    out = [
        f"| analyze, {hz} (offline, no deadline) | {d['offline_frames']} | | | {_f(v['p50_ms'], 0)} / "
        f"{_f(v['p99_ms'], 0)} | | | | |"
        for hz, v in d["offline_solve"].items()
    ]
    for name, r in d["runs"].items():
        differ = (
            r["levels_differ_at_missed_deadline"]
            + r["levels_differ_at_skipped"]
            + r["levels_differ_otherwise"]
        )
        out.append(
            f"| {name} | {r['frames']} | {_f(r['latency_p50_ms'], 0)} / {_f(r['latency_p99_ms'], 0)} | "
            f"{_f(r['planned_latency_p50_ms'], 0)} / {_f(r['planned_latency_p99_ms'], 0)} | "
            f"{_f(r['solve_p50_ms'], 0)} / {_f(r['solve_p99_ms'], 0)} | {r['behind']} | {r['skipped']} | "
            f"{r['deadline_missed']} | {r['levels_equal']} ({differ} differ: {r['levels_differ_otherwise']} "
            "neither skipped nor past the deadline) |"
        )
    return out


TABLES: dict[str, tuple[str, Callable[[dict[str, Any]], list[str]]]] = {
    "planner": ("planner", planner_horizons),
    "receding": ("planner", planner_receding),
    "planner_modes": ("planner_modes", planner_modes),
    "cameraless": ("cameraless", cameraless),
    "pipeline": ("pipeline", pipeline_stages),
    "season": ("season", season_runs),
    "season_8": ("season_8", season_runs),
    "match_cli": ("match_cli", match_cli),
    "commands": ("commands", commands),
    "live": ("live", live_runs),
    "rider_recovery": ("rider_profile", rider_recovery),
    "rider_tuning": ("warning_rider_tuning", tables_warnings.tuning_table),
    "rider_test": ("warning_rider_test", tables_warnings.tuning_table),
    "rider_weights_tuning": ("warning_rider_weights_compare_tuning", compare_warnings.compare_table),
    "rider_full_tuning": ("warning_rider_full_tuning", tables_warnings.tuning_table),
    "rider_weights_test": ("warning_rider_weights_compare_test", compare_warnings.compare_table),
    "rider_full_test": ("warning_rider_full_test", tables_warnings.tuning_table),
    "warning_tuning": ("warning_tuning", tables_warnings.tuning_table),
    "warning_act_grid": ("warning_pnr_tuning_grid", tables_warnings.act_grid_table),
    "warning_test": ("warning_pnr_test", tables_warnings.test_table),
    "warning_grid": ("warning_pnr_test", tables_warnings.grid_table),
    "closed_loop_test": (tables_warnings.TEST_CLOSED_LOOP, tables_warnings.closed_table),
}


def read_result(name: str) -> dict[str, Any]:
    return json.loads((RESULTS / f"{name}.json").read_text())


def table_problems(text: str) -> list[str]:
    problems = []
    for table, (name, make) in TABLES.items():
        data = read_result(name)
        for row in make(data):
            if row not in text:
                problems.append(f"BENCHMARKS.md: a row of table {table!r} ({name}.json) differs: {row}")
        date = data.get("machine", {}).get("date", "")[:10]
        if date and date not in text:
            problems.append(f"BENCHMARKS.md: the date of {name}.json ({date}) is not stated")
    return problems


def _expand(name: str) -> list[str]:
    """``a_{x,y}.json`` → ``a_x.json``, ``a_y.json`` (one level of braces)."""
    m = re.search(r"\{([^{}]*)\}", name)
    if not m:
        return [name]
    return [e for part in m.group(1).split(",") for e in _expand(name[: m.start()] + part + name[m.end() :])]


RESULT_NAME = re.compile(r"[\w\-{},.*<>/]+\.(?:json|parquet|png)")


OUT_NAME = re.compile(r"--out\s+([\w\-]+)")


def named_results(text: str, outs: bool = True) -> set[str]:
    """Result files a text names: by file name (not those of another folder, such as ``examples/``),
    or as a benchmark's ``--out NAME`` (``NAME.json`` and files beginning ``NAME_``)."""
    raws = [r for r in RESULT_NAME.findall(text) if "/" not in r or "results/" in r]
    names = {n for raw in raws for n in _expand(raw.split("/")[-1])}
    if not outs:
        return names
    return names | {
        f"{n}{tail}" for n in OUT_NAME.findall(text) for tail in (".json", "_*.json", "_*.parquet")
    }


def reference_problems(texts: dict[str, str]) -> list[str]:
    problems = []
    for doc, text in texts.items():
        for script in set(re.findall(r"benchmarks/[\w/]+\.py", text)):
            if not (ROOT / script).is_file():
                problems.append(f"{doc}: names {script}, which does not exist")
        if doc in DOCUMENTS:
            for name in sorted(named_results(text, outs=False)):
                if "<" in name or "*" in name:
                    continue
                if not list(RESULTS.glob(name)) and not list(RESULTS.glob(f"**/{name}")):
                    problems.append(f"{doc}: names result {name}, which is not in benchmarks/results/")
    named = set().union(*(named_results(t) for t in texts.values()))
    patterns = [
        re.compile(re.escape(n).replace(r"\*", ".*").replace("<", "").replace(">", "")) for n in named
    ]
    wild = [
        re.compile(re.sub(r"<[^>]*>", ".+", re.escape(n).replace(r"\<", "<").replace(r"\>", ">")))
        for n in named
    ]
    for path in sorted(p for p in RESULTS.iterdir() if p.is_file()):
        if path.name in named or any(p.fullmatch(path.name) for p in patterns + wild):
            continue
        problems.append(f"benchmarks/results/{path.name} is named by no document (stale? remove it)")
    return problems


def document_texts() -> dict[str, str]:
    texts: dict[str, str] = {}
    for entry in NAMING:
        path = ROOT / entry
        files = sorted(path.rglob("*.md")) if path.is_dir() else [path]
        for f in files:
            texts[str(f.relative_to(ROOT))] = f.read_text()
    return texts


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--print", dest="table", choices=sorted(TABLES), help="Print a table from its JSON.")
    args = ap.parse_args()
    if args.table:
        name, make = TABLES[args.table]
        print("\n".join(make(read_result(name))))
        return 0
    texts = document_texts()
    problems = table_problems(texts["BENCHMARKS.md"]) + reference_problems(texts)
    for p in problems:
        print(p)
    print(
        f"{len(problems)} problem(s)"
        if problems
        else "BENCHMARKS.md and EXPERIMENTS.md agree with the results"
    )
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
