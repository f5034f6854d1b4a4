"""The video–GPS offset read from the ride (``pipeline.align``): how close, how often trusted, and how
often trusted yet wrong, on simulated rides whose clocks are known.

Each ride is simulated for ``--seconds`` (GPS at 1 Hz with the simulator's wandering error and
dropouts, procedural country roads and routes of the bundled Écrins layer); the "video" is a clip of
``--clip-s`` starting at a random time of it, so that the true offset (GPS time = video time +
offset) is the clip's start. Its roll is the rider's true roll with Gaussian noise of
``--roll-noise-deg`` at 2 Hz (RNet's held-out error is 1.0°, MODEL_CARD.md; real frames will be
worse). Every offset is searched, with no creation-time prior. With ``--rendered K``, K more rides
are rendered (320×180, 4 frames a second) and read by the shipped RNet, clip from the ride's start.

    python benchmarks/bench_alignment.py [--rides 12] [--seconds 180] [--clip-s 90]
        [--roll-noise-deg 2.5] [--rendered 2] [--out alignment]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from _common import machine, write_result
from curveguard.pipeline.align import best_offset, offset_from_roll, on_grid, trace_lean_rad
from curveguard.pipeline.demo import bundled_road
from curveguard.sim.ride import RideOptions, default_ride_camera, write_ride
from curveguard.sources.gps import clean, read_gps


def simulate(out: Path, name: str, seed: int, opts: RideOptions) -> None:
    if name == "ecrins":
        roads, dem = bundled_road()
        write_ride(out, opts, 400 + seed, map_path=roads, dem_path=dem, progress=False)
    else:
        write_ride(out, opts, 500 + seed, progress=False)


def clip_case(ride: Path, clip_s: float, noise_rad: float, rng: np.random.Generator) -> dict:
    trace, _ = clean(read_gps(ride / "ride.gpx"))
    truth = pq.read_table(ride / "truth.parquet").to_pydict()
    t, roll = np.asarray(truth["time"]), np.asarray(truth["roll"])
    start = float(rng.uniform(0.0, max(t[-1] - clip_s, 0.0)))
    inside = (t >= start) & (t < start + clip_s)
    tv = t[inside][::5] - start  # 2 Hz, from the clip's first frame
    video = on_grid(tv, roll[inside][::5] + rng.normal(0.0, noise_rad, tv.size))
    est = best_offset(video, trace_lean_rad(trace))
    return {"true_s": start, "offset_s": est.offset_s, "error_s": est.offset_s - start,
            "correlation": est.correlation, "runner_up": est.runner_up, "trusted": est.trusted,
            "why_not": est.why_not}  # fmt: skip


def rendered_case(ride: Path, perception, video_s: float) -> dict:
    trace, _ = clean(read_gps(ride / "ride.gpx"))
    t0 = time.perf_counter()
    est = offset_from_roll(ride / "video.mp4", perception, trace)
    per_min = (time.perf_counter() - t0) / (video_s / 60.0)
    return {"true_s": 0.0, "offset_s": est.offset_s, "error_s": est.offset_s, "correlation": est.correlation,
            "runner_up": est.runner_up, "trusted": est.trusted, "why_not": est.why_not,
            "seconds_per_video_minute": per_min}  # fmt: skip


def summary(rows: list[dict]) -> dict:
    ok = [r for r in rows if r["trusted"]]
    err = np.array([r["error_s"] for r in ok])
    return {
        "cases": len(rows),
        "trusted": len(ok),
        "trusted_wrong_over_1s": int(np.sum(np.abs(err) > 1.0)) if ok else 0,
        "median_error_s": float(np.median(err)) if ok else None,
        "median_abs_error_s": float(np.median(np.abs(err))) if ok else None,
        "p90_abs_error_s": float(np.percentile(np.abs(err), 90)) if ok else None,
        "refused_why": sorted({r["why_not"].split(" (")[0] for r in rows if not r["trusted"]}),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rides", type=int, default=12, help="Rides per set.")
    ap.add_argument("--seconds", type=float, default=180.0)
    ap.add_argument("--clip-s", type=float, default=90.0)
    ap.add_argument("--roll-noise-deg", type=float, default=2.5)
    ap.add_argument("--rendered", type=int, default=2)
    ap.add_argument("--out", default="alignment")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    noise = np.radians(args.roll_noise_deg)
    result: dict = {"machine": machine(), "args": vars(args), "sets": {}}
    print(f"machine: {result['machine']}\n")
    print(
        "| set | clips | trusted | trusted, > 1 s off | median error s | median abs error s | p90 abs error s |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("procedural", "ecrins"):
            rows = []
            for i in range(args.rides):
                ride = Path(tmp) / f"{name}{i}"
                simulate(ride, name, i, RideOptions(seconds=args.seconds, video=False))
                rows.append(clip_case(ride, args.clip_s, noise, rng))
            result["sets"][name] = {"rows": rows, **summary(rows)}
            _print(name, result["sets"][name])
        if args.rendered:
            from curveguard.perception.infer import Perception

            perception = Perception.from_files()
            camera = replace(default_ride_camera(), width_px=320, height_px=180)
            rows = []
            for i in range(args.rendered):
                ride = Path(tmp) / f"rendered{i}"
                simulate(
                    ride, "procedural", 100 + i, RideOptions(seconds=args.clip_s, fps=4.0, camera=camera)
                )
                rows.append(rendered_case(ride, perception, args.clip_s))
            result["sets"]["rendered, shipped RNet"] = {"rows": rows, **summary(rows)}
            _print("rendered, shipped RNet", result["sets"]["rendered, shipped RNet"])
            cost = np.median([r["seconds_per_video_minute"] for r in rows])
            print(f"reading the offset (decode, RNet at 2 Hz, search): {cost:.1f} s per minute of video "
                  f"(320×180 at 4 frames a second)")  # fmt: skip
    print(f"\nwritten to {write_result(args.out, result)}")


def _print(name: str, s: dict) -> None:
    def f(v: float | None) -> str:
        return "—" if v is None else f"{v:+.2f}" if v < 0 else f"{v:.2f}"

    print(
        f"| {name} | {s['cases']} | {s['trusted']} | {s['trusted_wrong_over_1s']} | {f(s['median_error_s'])} | "
        f"{f(s['median_abs_error_s'])} | {f(s['p90_abs_error_s'])} |"
        + (f" refused: {'; '.join(s['refused_why'])}" if s["refused_why"] else ""),
        flush=True,
    )


if __name__ == "__main__":
    main()
