"""LNet + RNet throughput on the CPU at the default input sizes: torch (eager) and ONNX Runtime, batch
1 (live) and batch 16 (offline), frames of 640×360 including the preprocessing.

    python benchmarks/bench_perception.py [--frames 160] [--threads 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np
import torch

from _common import machine, write_result
from curveguard.perception.infer import Perception


def run(perception: Perception, frames: list[np.ndarray], batch: int) -> dict[str, float]:
    perception.predict(frames[:batch], batch_size=batch)  # warm up
    t0 = time.perf_counter()
    for i in range(0, len(frames), batch):
        perception.predict(frames[i : i + batch], batch_size=batch)
    dt = time.perf_counter() - t0
    return {"batch": batch, "frames_per_s": len(frames) / dt, "ms_per_frame": 1000 * dt / len(frames)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=160)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 255, (360, 640, 3), dtype=np.uint8) for _ in range(args.frames)]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for backend in ("torch", "onnx"):
            p = Perception.from_files(backend=backend, onnx_dir=tmp, threads=args.threads)
            for batch in (1, 16):
                r = {"backend": backend, **run(p, frames, batch)}
                rows.append(r)
                print(
                    f"{backend:5s} batch {batch:2d}: {r['frames_per_s']:.1f} frames/s ({r['ms_per_frame']:.1f} ms/frame, both networks)"
                )
    print(
        "wrote", write_result("perception", {"machine": machine(), "threads": args.threads, "results": rows})
    )


if __name__ == "__main__":
    main()
