"""Analysis outputs (DESIGN §5): ``timeline.parquet`` and ``timeline.csv`` (one row per analysed
frame), ``warnings.csv``, ``report.html`` and ``overlay.mp4``, written as one set through an
:class:`~curveguard._io.OutputFolder`: the folder is checked and locked before any work, and the
set lands at once when the analysis is done, so that the folder never mixes two runs' outputs."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from curveguard._io import OutputFolder
from curveguard.report.html import write_report
from curveguard.sources.ride import RideFolder

ANALYSIS_OUTPUTS = ("timeline.parquet", "timeline.csv", "warnings.csv", "report.html", "overlay.mp4")
"""The files one analysis owns in its output folder; a run that does not write one of them (no
overlay) removes an earlier run's."""

WARNING_COLUMNS = (
    "time", "level", "lat", "lon", "s", "speed_kmh", "jerk_now", "curve_start_s", "curve_radius_m",
    "lead_time_s",
)  # fmt: skip
"""The columns of ``warnings.csv`` (DESIGN §5)."""


def analysis_folder(out_dir: str | Path, ride: RideFolder | None = None) -> OutputFolder:
    """The output folder of one analysis; ``ride``'s files are inputs no output may replace."""
    inputs = () if ride is None else tuple(p for p in (ride.video, ride.gps, ride.imu) if p is not None)
    protect = (*inputs, ride.root / "ride.toml") if ride is not None else ()
    return OutputFolder(out_dir, owned=ANALYSIS_OUTPUTS, protect=protect)


def write_outputs(analysis: Any, folder: OutputFolder, *, report: bool = True) -> None:
    """Stage the timeline, the warnings and (``report``) the report of an
    :class:`~curveguard.pipeline.analyze.Analysis` in ``folder``; they land on ``folder.commit()``."""
    table = pa.table({k: np.asarray(v) for k, v in analysis.timeline().items()})
    pq.write_table(table, folder.stage("timeline.parquet"))
    pacsv.write_csv(table, folder.stage("timeline.csv"))
    warnings = (
        pa.table({k: [w[k] for w in analysis.warnings] for k in WARNING_COLUMNS})
        if analysis.warnings
        else pa.table({k: pa.array([], pa.float64()) for k in WARNING_COLUMNS})
    )
    pacsv.write_csv(warnings, folder.stage("warnings.csv"))
    if report:
        t0 = time.perf_counter()
        write_report(folder.stage("report.html"), analysis)
        analysis.timings_s["report"] = time.perf_counter() - t0


def save_analysis(analysis: Any, out_dir: str | Path, *, report: bool = True) -> dict[str, Path]:
    """Write an analysis's outputs into ``out_dir`` at once (for analyses made outside an
    :func:`analysis_folder` block); returns their paths."""
    owned = tuple(name for name in ANALYSIS_OUTPUTS if name != "overlay.mp4")  # no overlay is made here
    with OutputFolder(out_dir, owned=owned) as folder:
        write_outputs(analysis, folder, report=report)
        return folder.commit()
