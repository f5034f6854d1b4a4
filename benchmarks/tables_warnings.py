"""The tables of BENCHMARKS.md "Warnings", written from the stored results (nothing is rerun):
the previous tuning comparison (``warning_tuning.json``), the test rides per family and profile
(``warning_pnr_test.json``), the D×R grid, and the closed loops (``closed_loop_<store>_<split>_<loop>.json``).

    python benchmarks/tables_warnings.py [--closed-loop NAME ...] [--act-grid warning_pnr_tuning_grid] > tables.md

``--act-grid`` names a ``tune_warnings.py`` result over ``act_brake_mps2=B,act_within_s=T``
configurations, printed as a table of B against T.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import RESULTS  # noqa: E402

TEST_CLOSED_LOOP = "closed_loop_warning_pnr_test_closed-D2-R1.5-act_brake_mps22-act_within_s6"
"""The closed loop of today's default on the test rides (its settings named, as in BENCHMARKS.md)."""


def pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f} %"


def ci(pair: list[float] | None) -> str:
    return "–" if not pair else f"{100 * pair[0]:.0f}–{100 * pair[1]:.0f} %"


def num(x: float | None, digits: int = 1) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def tuning_table(data: dict[str, Any]) -> list[str]:
    out = [
        "| configuration | in time | floor | nuisance / 100 km | / h | clearly safe warned |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in data["rows"]:
        name = r["config"] if r["config"] != "default" else "**default**"
        out.append(
            f"| {name} | {r['in_time']} of {r['warnable_dangerous']} | {r['floor']} | "
            f"{num(r['nuisance_per_100km'])} | {num(r['nuisance_per_h'])} | {pct(r['safe_warned_share'])} |"
        )
    return out


def act_grid_table(data: dict[str, Any]) -> list[str]:
    """In time, floor and nuisance per 100 km of each (act_brake_mps2, act_within_s) replay, and the
    default's, as a table of brakings against times to act."""
    cells: dict[tuple[str, str], dict[str, Any]] = {}
    grip: list[tuple[str, dict[str, Any]]] = []  # b = inf: the time before a grip speed is exceeded
    default = None
    for r in data["rows"]:
        if r["config"] == "default":
            default = r
            continue
        items = dict(kv.partition("=")[::2] for kv in r["config"].split(","))
        if set(items) == {"act_brake_mps2", "act_within_s"}:  # other rows are not of the grid
            if items["act_brake_mps2"] == "inf":
                grip.append((items["act_within_s"], r))
            else:
                cells[(items["act_brake_mps2"], items["act_within_s"])] = r
    brakes = sorted({b for b, _ in cells}, key=float)
    times = sorted({t for _, t in cells}, key=float)

    def cell(r: dict[str, Any]) -> str:
        return f"{r['in_time']} · {r['floor']} · {num(r['nuisance_per_100km'])}"

    out = ["| braking \\ time to act | " + " | ".join(f"{t} s" for t in times) + " |"]
    out.append("| --- |" + " --- |" * len(times))
    out += [f"| {b} m/s² | " + " | ".join(cell(cells[(b, t)]) if (b, t) in cells else "–" for t in times) + " |"
            for b in brakes]  # fmt: skip
    for t, r in grip:
        out.append(f"| inf (the grip speed), {t} s | {cell(r)} |" + " |" * (len(times) - 1))
    if default is not None:
        n = default["warnable_dangerous"]
        out.append(f"| default | {cell(default)} (of {n}) |" + " |" * (len(times) - 1))
    return out


def test_table(data: dict[str, Any]) -> list[str]:
    out = [
        "| family / profile | rides | warnable dangerous (unwarnable) | in time (Wilson 95 %) | floor | "
        "late / missed | nuisance / 100 km | / h | clearly safe warned | km outside approaches |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    rows = [(k, v) for k, v in data["cells"].items()] + [("**all**", {"rides": data["rides"], **data["all"]})]
    for name, c in rows:
        n = c["warnable_dangerous"]
        out.append(
            f"| {name} | {c['rides']} | {n} ({c['unwarnable_dangerous']}) | {c['in_time']} ({ci(c['in_time_ci95'])}) | "
            f"{c['floor']} | {c['late']} / {c['missed']} | {num(c['nuisance_per_100km'])} | "
            f"{num(c['nuisance_per_h'])} | {c['safe_warned']} of {c['clearly_safe_approaches']} | "
            f"{num(c['clear_km'])} |"
        )
    return out


def grid_table(data: dict[str, Any]) -> list[str]:
    grid = data["all"]["in_time_grid"]
    decels = sorted({k.split(",")[0] for k in grid}, key=lambda k: float(k[2:]))
    reactions = sorted({k.split(",")[1] for k in grid}, key=lambda k: float(k[2:]))
    n = data["all"]["warnable_dangerous"]
    out = ["| braking D \\ reaction R | " + " | ".join(f"{r[2:]} s" for r in reactions) + " |"]
    out.append("| --- |" + " --- |" * len(reactions))
    for d in decels:
        cells = [grid[f"{d},{r}"] for r in reactions]
        out.append(
            f"| {d[2:]} m/s² | "
            + " | ".join(f"{c['in_time']} of {n} ({ci(c['ci95'])})" for c in cells)
            + " |"
        )
    return out


def closed_table(data: dict[str, Any]) -> list[str]:
    out = [
        "| family / profile | rides | dangerous made safe (Wilson 95 %) | of them warnable | "
        "clearly safe made dangerous |",
        "| --- | --- | --- | --- | --- |",
    ]
    rows = [(k, v) for k, v in data["cells"].items()] + [("**all**", {"rides": data["rides"], **data["all"]})]
    for name, c in rows:
        w = c["warnable"]
        out.append(
            f"| {name} | {c['rides']} | {c['made_safe']} of {c['dangerous']} ({ci(c['made_safe_ci95'])}) | "
            f"{w['made_safe']} of {w['dangerous']} ({ci(w['made_safe_ci95'])}) | "
            f"{c['made_dangerous']} of {c['clearly_safe']} ({ci(c['made_dangerous_ci95'])}) |"
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--closed-loop", action="append", default=[], help="A closed-loop result's name.")
    ap.add_argument("--act-grid", help="A tune_warnings.py result over act_brake_mps2 × act_within_s.")
    args = ap.parse_args()

    def read(name: str) -> dict[str, Any]:
        return json.loads((RESULTS / f"{name}.json").read_text())

    blocks = [
        ("The previous choice on the tuning rides", tuning_table(read("warning_tuning"))),
        ("The test rides", test_table(read("warning_pnr_test"))),
        ("In time by braking and reaction (test rides)", grid_table(read("warning_pnr_test"))),
        *((f"Closed loop: {name}", closed_table(read(name))) for name in args.closed_loop),
        *(
            [("Time to act against a braking (tuning rides)", act_grid_table(read(args.act_grid)))]
            if args.act_grid
            else []
        ),
    ]
    for title, lines in blocks:
        print(f"<!-- {title} -->")
        print("\n".join(lines))
        print()


if __name__ == "__main__":
    main()
