"""The embedded default: a simulated ride on the bundled Écrins mountain road (IGN data over its 5 m
DEM), analysed end to end by exactly the code a real ride goes through — the video is decoded, LNet
and RNet read it, the GPX is map-matched, the matched route is profiled, planned and warned on —
then scored against the simulation's ground truth."""

from __future__ import annotations

import math
import time
from dataclasses import replace
from importlib.resources import files
from pathlib import Path
from typing import Any

from curveguard.errors import InputError

SEEDS = range(1, 40)


def bundled_road() -> tuple[Path, Path]:
    """The bundled map layer and DEM (see ``curveguard/data/ecrins/README.md`` for the attribution)."""
    root = Path(str(files("curveguard") / "data" / "ecrins"))
    return root / "roads.geojson", root / "dem_5m_lamb93.tif"


def choose_seed(opts: Any) -> int:
    """The first seed whose ride has at least one safe and one dangerous curve approach (checked on
    GPS and ground truth only, which is quick)."""
    import tempfile

    from curveguard.pipeline.quality import read_curves
    from curveguard.sim.ride import write_ride

    roads, dem = bundled_road()
    with tempfile.TemporaryDirectory(prefix="curveguard-demo-") as tmp:
        for seed in SEEDS:
            write_ride(tmp, replace(opts, video=False), seed, map_path=roads, dem_path=dem, progress=False)
            curves = read_curves(tmp)
            dangerous = curves["dangerous"].astype(bool)
            if dangerous.any() and (~dangerous).any() and curves["entry_time"][dangerous].min() > 12.0:
                return seed
    raise InputError("no demo ride with both a safe and a dangerous approach was found")


def run_demo(
    out_dir: str | Path,
    seconds: float = 60.0,
    width_px: int = 480,
    height_px: int = 270,
    fps: float = 15.0,
    warning: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Simulate, analyse, report; returns paths and the warning quality against the truth: the
    measure of DESIGN §8 (``measure``, :mod:`curveguard.pipeline.measure`) and the earlier
    "≥ 3 s before entry" one (``quality``). ``warning``: warning settings over the defaults."""
    from curveguard._io import OutputFolder

    out = OutputFolder(out_dir, owned=("ride", "analysis"))
    with out:  # checked and locked before any work; the ride and its analysis land together
        return _demo(out, seconds, width_px, height_px, fps, warning)


def _demo(
    out: Any, seconds: float, width_px: int, height_px: int, fps: float, warning: dict[str, Any] | None
) -> dict[str, Any]:
    from curveguard.params import Camera, Vehicle
    from curveguard.pipeline.analyze import AnalyzeOptions, analyze_ride
    from curveguard.pipeline.measure import measure_ride, read_truth, summarise
    from curveguard.pipeline.quality import read_curves, warning_quality
    from curveguard.report.outputs import ANALYSIS_OUTPUTS, analysis_folder, write_outputs
    from curveguard.report.overlay import overlay_to
    from curveguard.sim.ride import RideOptions, write_ride
    from curveguard.sim.rider import RiderStyle

    ride_dir, analysis_dir = out.stage("ride", directory=True), out.stage("analysis", directory=True)
    cam = Camera(
        width_px=width_px,
        height_px=height_px,
        hfov_rad=math.radians(110),
        distortion=-0.15,
        pitch_rad=math.radians(5),
    )
    opts = RideOptions(seconds=seconds, fps=fps, camera=cam, rider=RiderStyle(danger_share=0.4))
    seed = choose_seed(opts)
    roads, dem = bundled_road()
    write_ride(ride_dir, opts, seed, map_path=roads, dem_path=dem)
    t0 = time.perf_counter()
    options = AnalyzeOptions(warning=dict(warning or {}))
    with analysis_folder(analysis_dir) as folder:
        overlay = overlay_to(folder.stage("overlay.mp4"))
        analysis = analyze_ride(ride_dir, roads, dem, options=options, frame_sink=overlay)
        write_outputs(analysis, folder)
        folder.commit()
    wall = time.perf_counter() - t0
    tl = analysis.timeline()
    curves = read_curves(ride_dir)
    quality = warning_quality(tl["time"], tl["level"], tl["speed"], curves)
    ay = Vehicle().ay_max
    measure = summarise([measure_ride(tl["time"], tl["level"], read_truth(ride_dir), curves, ay)])
    final = out.commit()
    paths = {name: final["analysis"] / name for name in ANALYSIS_OUTPUTS}
    return {
        "seed": seed, "ride": final["ride"], "paths": paths, "quality": quality, "measure": measure,
        "analysis": analysis, "analysis_wall_s": wall,
    }  # fmt: skip
