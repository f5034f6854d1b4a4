"""Analysis outputs (DESIGN §5): ``timeline.parquet`` and ``timeline.csv`` (one row per analysed
frame), ``warnings.csv`` and ``report.html``; each written atomically."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from curveguard._io import atomic_path


def write_outputs(analysis: Any, out_dir: str | Path, *, report: bool = True) -> dict[str, Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    table = pa.table({k: np.asarray(v) for k, v in analysis.timeline().items()})
    paths = {
        "timeline": out / "timeline.parquet",
        "timeline_csv": out / "timeline.csv",
        "warnings": out / "warnings.csv",
    }
    with atomic_path(paths["timeline"]) as tmp:
        pq.write_table(table, tmp)
    with atomic_path(paths["timeline_csv"]) as tmp:
        pacsv.write_csv(table, tmp)
    keys = [
        "time",
        "level",
        "lat",
        "lon",
        "s",
        "speed_kmh",
        "jerk_now",
        "curve_start_s",
        "curve_radius_m",
        "lead_time_s",
    ]
    warnings = (
        pa.table({k: [w[k] for w in analysis.warnings] for k in keys})
        if analysis.warnings
        else pa.table({k: pa.array([], pa.float64()) for k in keys})
    )
    with atomic_path(paths["warnings"]) as tmp:
        pacsv.write_csv(warnings, tmp)
    if report:
        from curveguard.report.html import write_report

        t0 = time.perf_counter()
        paths["report"] = write_report(out / "report.html", analysis)
        analysis.timings_s["report"] = time.perf_counter() - t0
    return paths
