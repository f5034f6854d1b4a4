"""The paper's studies over whole simulated rides, side by side: one figure from the result files of
``bench_warnings.py`` runs (the default and each study variant, on the same rides).

    python benchmarks/studies/plot_warning_studies.py warnings warnings_noslope warnings_h150 ... \
        [--out warning_studies.png]

Per set (procedural, Écrins) and result: the share of dangerous approaches warned at least 3 s
ahead, the median lead time, and false dangers per 100 km of safe riding, as shown by the live path.
"""

from __future__ import annotations

import argparse
import json

import matplotlib

matplotlib.use("Agg")
import sys
from pathlib import Path as _Path

import matplotlib.pyplot as plt

sys.path.insert(0, str(_Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules

from _common import RESULTS


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="+", help="Result names under benchmarks/results/ (no .json).")
    ap.add_argument("--out", default="warning_studies.png")
    args = ap.parse_args()
    runs = {name: json.loads((RESULTS / f"{name}.json").read_text()) for name in args.names}
    sets = sorted({s for r in runs.values() for s in r["sets"]})
    # the names' common stem ("warnings_study_") left off the labels
    stem = args.names[0].rsplit("_", 1)[0] + "_" if len(args.names) > 1 else ""
    labels = [n.removeprefix(stem) if all(m.startswith(stem) for m in args.names) else n for n in args.names]
    metrics = (("warned_share", "warned ≥ 3 s ahead (share)"), ("median_lead_s", "median lead (s)"),
               ("false_per_100km", "false dangers / 100 km"))  # fmt: skip
    fig, axes = plt.subplots(
        len(sets), len(metrics), figsize=(4 * len(metrics), 2.6 * len(sets)), squeeze=False
    )
    for i, set_name in enumerate(sets):
        for j, (key, label) in enumerate(metrics):
            ax = axes[i][j]
            values = [runs[n]["sets"].get(set_name, {}).get("shown", {}).get(key) for n in args.names]
            ax.bar(range(len(values)), [v if v is not None else 0.0 for v in values], color="#4477aa")
            for k, v in enumerate(values):
                ax.text(k, v or 0.0, "–" if v is None else f"{v:.3g}", ha="center", va="bottom", fontsize=8)
            ax.set_xticks(range(len(values)), labels, rotation=20, fontsize=8)
            ax.set_title(f"{set_name}: {label}", fontsize=9)
    fig.tight_layout()
    path = RESULTS / args.out
    fig.savefig(path, dpi=120)
    print("wrote", path)


if __name__ == "__main__":
    main()
