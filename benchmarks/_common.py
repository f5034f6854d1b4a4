"""Helpers shared by the benchmark scripts: machine description, atomic result files."""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
from pathlib import Path
from typing import Any

import casadi
import numpy as np

from curveguard._io import atomic_open

RESULTS = Path(__file__).resolve().parent / "results"


def machine() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "numpy": np.__version__,
    }


def write_result(name: str, data: dict[str, Any]) -> Path:
    path = RESULTS / f"{name}.json"
    with atomic_open(path) as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
    return path


def keep_run_figures(result: dict[str, Any], previous: Path, keys: tuple[str, ...]) -> None:
    """Into a summary recomputed without running (``--no-run``), the run's own figures (``keys``:
    wall time, cost, failures, …) from its earlier result at ``previous``, and the run's machine as
    ``ran_on``; keys the summary already has are kept as they are."""
    if not previous.is_file():
        return
    ran = json.loads(previous.read_text())
    for key in keys:
        if key in ran and key not in result:
            result[key] = ran[key]
    result["ran_on"] = ran.get("ran_on", ran["machine"])


def percentile_ms(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values) * 1000, q))
