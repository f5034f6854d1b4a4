"""How fast a ride without a camera is analysed (issue 21: ≥ 20× real time on one core): simulated
rides with GPS and a lean logger but no video (``sim ride --no-video``), each analysed by
``analyze_ride`` end to end (matching, profile, the 10 Hz live path with its plans at 5 Hz),
one thread, with the time per stage; the same ride three times in the run, its lean from the
logger's ``roll_deg``, from the gyroscope over the GPS track's lean (``roll_deg`` dropped), and
from the track alone (``gx`` dropped too), each against the true lean; and first, as the baseline
side by side, the logger's lean with every due plan solved (``analyze``'s default), against which
the runs with the screen (``AnalyzeOptions.screen``: frames clear ahead safe without a plan) count
the frames whose level differs.

    python benchmarks/bench_cameraless.py [--rides 3] [--seconds 300] [--out cameraless]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the target says

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, write_result

VARIANTS = {
    "logger_no_screen": ((), False),
    "logger": ((), True),
    "gyroscope": (("roll_deg",), True),
    "gps_track": (("roll_deg", "gx"), True),
}
"""Name: (the ``imu.csv`` columns dropped, the screen on)."""


def _drop(imu_csv: Path, columns: tuple[str, ...]) -> None:
    """The file without ``columns`` (the same ride, its lean from what is left)."""
    lines = imu_csv.read_text().splitlines()
    head = lines[0].split(",")
    keep = [i for i, name in enumerate(head) if name not in columns]
    imu_csv.write_text("\n".join(",".join(row.split(",")[i] for i in keep) for row in lines) + "\n")


def one_ride(seed: int, seconds: float, work: Path) -> dict[str, Any]:
    import pyarrow.parquet as pq

    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
    from curveguard.pipeline.stream import SCREENED
    from curveguard.planning.status import SolveStatus
    from curveguard.sim.ride import RideOptions, write_ride
    from curveguard.warning import Screen

    ride = work / f"ride{seed}"
    write_ride(ride, RideOptions(seconds=seconds, video=False), seed)
    truth = pq.read_table(ride / "truth.parquet", columns=["time", "roll"]).to_pydict()
    out: dict[str, Any] = {"seed": seed, "seconds": seconds}
    levels = {}
    for name, (dropped, screen) in VARIANTS.items():
        _drop(ride / "imu.csv", dropped)
        opts = AnalyzeOptions(overlay=False, screen=Screen() if screen else None)
        t0 = time.perf_counter()
        analysis = analyze_ride(ride, ride / "map.osm", options=opts, progress=False)
        wall = time.perf_counter() - t0
        tl = analysis.timeline()
        err = np.abs(tl["roll"] - np.interp(tl["time"], truth["time"], truth["roll"]))
        out[name] = {
            "wall_s": wall, "real_time_x": float(np.ptp(tl["time"])) / wall,
            "stages_s": {k: v for k, v in analysis.timings_s.items() if v > 0},
            "lean_source": str(tl["lean_source"][0]),
            "lean_error_deg_median": float(np.degrees(np.median(err))),
            "lean_error_deg_p95": float(np.degrees(np.quantile(err, 0.95))),
            "levels": {lv: int((tl["level"] == lv).sum()) for lv in ("safe", "caution", "danger", "unknown")},
            "plans_solved": int(np.isin(tl["status"], [str(s) for s in SolveStatus]).sum()),
            "frames_screened": int((tl["status"] == SCREENED).sum()),
        }  # fmt: skip
        levels[name] = tl["level"]
        if name == "logger":
            out[name]["frames_level_differs_from_no_screen"] = int(
                (levels[name] != levels["logger_no_screen"]).sum()
            )
            out[name]["speedup_over_no_screen"] = out["logger_no_screen"]["wall_s"] / wall
        print(
            f"seed {seed} {name:9s}: {out[name]['real_time_x']:5.1f}× real time, lean error median "
            f"{out[name]['lean_error_deg_median']:.1f}° ({out[name]['lean_source']})",
            flush=True,
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rides", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=500, help="First seed (apart from the warning rides').")
    ap.add_argument("--out", default="cameraless")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="cameraless-"))
    try:
        rides = [one_ride(args.seed + k, args.seconds, work) for k in range(args.rides)]
    finally:
        shutil.rmtree(work, ignore_errors=True)
    summary = {
        name: {
            "real_time_x_median": float(np.median([r[name]["real_time_x"] for r in rides])),
            "lean_error_deg_median": float(np.median([r[name]["lean_error_deg_median"] for r in rides])),
        }
        for name in VARIANTS
    }
    summary["screen_speedup_median"] = float(
        np.median([r["logger"]["speedup_over_no_screen"] for r in rides])
    )
    summary["frames_level_differs"] = int(
        sum(r["logger"]["frames_level_differs_from_no_screen"] for r in rides)
    )
    print(summary)
    print("wrote", write_result(args.out, {"machine": machine(), "rides": rides, "summary": summary}))


if __name__ == "__main__":
    main()
