"""Two stored warning evaluations (``eval_warnings.py`` ride stores, planned differently) side by side:
the same rides, each store's frames replayed under today's default warning (``pipeline.relevel``)
and scored by the measure of DESIGN §8, per road family, per rider profile and over all.

    python benchmarks/compare_warnings.py --a warning_pnr/tuning-120s --b warning_rider_weights/tuning-120s \\
        --out warning_rider_weights_compare_tuning

Only the rides both stores hold are compared (the count is in the result); nothing is planned again.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import RESULTS, machine, write_result  # noqa: E402
from eval_warnings import read_ride  # noqa: E402

METRICS = ("warnable_dangerous", "in_time", "floor", "nuisance_per_100km", "safe_warned_share")


def measures(root: Path, names: list[str]) -> dict[str, Any]:
    """Each ride's measure under today's default warning."""
    from curveguard.params import Vehicle
    from curveguard.pipeline.measure import measure_ride
    from curveguard.pipeline.relevel import relevel
    from curveguard.warning import WarningConfig

    out = {}
    for name in names:
        r = read_ride(root / name)
        levels = relevel(r["frames"], WarningConfig())
        out[name] = measure_ride(r["frames"]["time"], levels, r["truth"], r["curves"], Vehicle().ay_max)
    return out


def groups(names: list[str]) -> dict[str, list[str]]:
    """The rides of each family, of each rider profile (over the families) and of all."""
    out: dict[str, list[str]] = {}
    for name in names:
        family, profile, _ = name.split("-")
        out.setdefault(f"{family}/all", []).append(name)
        out.setdefault(f"all/{profile}", []).append(name)
    return {**dict(sorted(out.items())), "all": list(names)}


def compare(a: Path, b: Path) -> dict[str, Any]:
    from curveguard.pipeline.measure import summarise

    names = sorted(p.name for p in a.iterdir() if p.is_dir() and (b / p.name).is_dir())
    if not names:
        raise SystemExit(f"compare_warnings.py: no ride is in both {a} and {b}")
    ma, mb = measures(a, names), measures(b, names)
    rows = []
    for group, rides in groups(names).items():
        sa, sb = summarise([ma[n] for n in rides]), summarise([mb[n] for n in rides])
        rows.append(
            {
                "group": group,
                "rides": len(rides),
                "a": {k: sa[k] for k in METRICS},
                "b": {k: sb[k] for k in METRICS},
            }
        )
    return {"rides": len(names), "rows": rows}


def compare_table(data: dict[str, Any]) -> list[str]:
    """In time, floor, nuisance per 100 km and clearly safe approaches warned, a against b."""
    out = [
        f"| rides | count | in time: {data['a_label']} · {data['b_label']} | floor | nuisance / 100 km | "
        "clearly safe warned |",
        "| --- | ---: | --- | --- | --- | --- |",
    ]
    for r in data["rows"]:
        a, b = r["a"], r["b"]
        name = "**all**" if r["group"] == "all" else r["group"]

        def pair(key: str, fmt: str, x: dict[str, Any] = a, y: dict[str, Any] = b) -> str:
            return " · ".join("–" if v[key] is None else format(v[key], fmt) for v in (x, y))

        n = (
            a["warnable_dangerous"]
            if a["warnable_dangerous"] == b["warnable_dangerous"]
            else (f"{a['warnable_dangerous']} · {b['warnable_dangerous']}")
        )
        out.append(
            f"| {name} | {r['rides']} | {a['in_time']} · {b['in_time']} of {n} | "
            f"{pair('floor', 'd')} | {pair('nuisance_per_100km', '.1f')} | {pair('safe_warned_share', '.1%')} |"
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", required=True, help="A ride store under benchmarks/results/ (the baseline).")
    ap.add_argument("--b", required=True, help="Another, of the same rides.")
    ap.add_argument("--a-label", default="a")
    ap.add_argument("--b-label", default="b")
    ap.add_argument("--out", required=True, help="The result's name under benchmarks/results/.")
    args = ap.parse_args()
    for store in (args.a, args.b):
        if not (RESULTS / store).is_dir():
            raise SystemExit(f"compare_warnings.py: no ride store {RESULTS / store}")
    result = {
        "machine": machine(),
        "a": args.a,
        "b": args.b,
        "a_label": args.a_label,
        "b_label": args.b_label,
    }
    result.update(compare(RESULTS / args.a, RESULTS / args.b))
    print("\n".join(compare_table(result)))
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
