"""How other Python threads slow a plan: the live horizon's warm-up solve (300 m, a straight road at
15 m/s, IPOPT bounded by iterations) five times alone, beside a thread that wakes 200 times a
second for a little work (what the live sources and the replay do), and beside a thread that spins
in Python; each with the interpreter's default switch interval and with 0.2 ms. CasADi takes the
GIL back during a solve, so a thread that holds it makes the solve wait.

    python benchmarks/studies/solve_beside_threads.py [--out study_solve_threads]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the benchmarks' shared modules
from _common import machine, write_result


def _light(stop: threading.Event) -> None:
    while not stop.is_set():
        time.sleep(0.005)
        sum(range(200))


def _spin(stop: threading.Event) -> None:
    x = 0
    while not stop.is_set():
        x += 1


def solve_ms(beside: Callable[[threading.Event], None] | None, repeats: int = 5) -> list[float]:
    from curveguard.live.engine import warm_up
    from curveguard.pipeline.stream import StreamOptions, offline_planner

    planner, options = offline_planner(), StreamOptions()
    warm_up(planner, options)  # the NLP built
    stop = threading.Event()
    thread = threading.Thread(target=beside, args=(stop,), daemon=True) if beside else None
    if thread is not None:
        thread.start()
        time.sleep(0.1)
    out = []
    try:
        for _ in range(repeats):
            t = time.perf_counter()
            warm_up(planner, options)
            out.append(1000 * (time.perf_counter() - t))
    finally:
        stop.set()
        if thread is not None:
            thread.join()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="study_solve_threads")
    args = ap.parse_args()
    default = sys.getswitchinterval()
    cells: dict[str, dict[str, float]] = {}
    for interval in (default, 0.0002):
        sys.setswitchinterval(interval)
        for name, beside in (("alone", None), ("light thread", _light), ("spinning thread", _spin)):
            ms = solve_ms(beside)
            cells[f"{name}, switch {interval * 1000:g} ms"] = {"median_ms": float(np.median(ms))}
            print(name, interval, [round(v) for v in ms], flush=True)
    sys.setswitchinterval(default)
    print(write_result(args.out, {"machine": machine(), "cells": cells}))


if __name__ == "__main__":
    main()
