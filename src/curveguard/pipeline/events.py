"""A ride's warnings as events: each onset of a caution or danger, where it was and the curve it
was for (``warnings.csv``, DESIGN §5)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from curveguard.params import Vehicle
from curveguard.pipeline.stream import FrameResult
from curveguard.road.curves import find_curves
from curveguard.road.route import RouteProfile


def warning_events(results: list[FrameResult], route: RouteProfile, vehicle: Vehicle) -> list[dict[str, Any]]:
    """Each onset of a caution or danger warning: time, place, level, the curve ahead and the lead
    time to its entry (from the frame at which the rider reached it; NaN if the ride ended first)."""
    curves = find_curves(route.profile, vehicle)
    starts = np.array([c.start_m for c in curves])
    times = np.array([r.time_s for r in results])
    s = np.array([r.s_m for r in results])
    events = []
    order = {"safe": 0, "unknown": 0, "caution": 1, "danger": 2}
    prev = "safe"
    for i, r in enumerate(results):
        if order[r.level] > order[prev]:
            ahead = np.nonzero(starts >= r.s_m - 5.0)[0] if math.isfinite(r.s_m) else np.array([], int)
            entry_t, curve = math.nan, None
            if ahead.size:
                curve = curves[int(ahead[0])]
                reached = np.nonzero(np.nan_to_num(s, nan=-1e9) >= curve.start_m)[0]
                if reached.size:
                    entry_t = float(times[reached[0]])
            events.append(
                {
                    "frame": i,
                    "time": r.time_s,
                    "lat": r.lat,
                    "lon": r.lon,
                    "s": r.s_m,
                    "level": r.level,
                    "jerk_now": r.jerk_now_mps3,
                    "speed_kmh": r.speed_mps * 3.6,
                    "curve_start_s": curve.start_m if curve else math.nan,
                    "curve_radius_m": 1 / abs(curve.peak_curvature) if curve else math.nan,
                    "lead_time_s": entry_t - r.time_s if math.isfinite(entry_t) else math.nan,
                }
            )
        prev = r.level
    return events
