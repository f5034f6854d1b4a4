"""Procedural roads as curvature profiles: straights and arcs joined by linear curvature ramps.

A road is a list of :class:`Segment` (length, curvature, grade). Curvature changes between segments
are spread over a ramp of ``ramp_m`` metres centred on the joint: a linear change of curvature with
arc length is a clothoid, the transition curve road design uses. The paper's case study (§IV-C) is
rebuilt here as :func:`case_study`, the default the demo and the examples use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curveguard.errors import RoadProfileError
from curveguard.planning.ocp import RiderState
from curveguard.road.geometry import centreline_xy
from curveguard.road.profile import RoadProfile


@dataclass(frozen=True)
class Segment:
    """A stretch of constant nominal curvature and grade."""

    length_m: float
    """Length along the reference line, m (> 0)."""
    curvature: float = 0.0
    """Nominal curvature, 1/m, > 0 for a right-hand curve (radius = 1/|curvature|)."""
    grade: float = 0.0
    """Grade, rise over run, > 0 uphill."""


def ramped(s_m: np.ndarray, joints_m: np.ndarray, steps: np.ndarray, ramp_m: float) -> np.ndarray:
    """Sum of steps of size ``steps`` at ``joints_m``, each spread linearly over ``ramp_m`` metres
    centred on its joint (a step where ``ramp_m`` is 0).

    >>> ramped(np.array([0.0, 5, 10, 15, 20]), np.array([10.0]), np.array([1.0]), 10.0).tolist()
    [0.0, 0.0, 0.5, 1.0, 1.0]
    """
    s = np.asarray(s_m, dtype=np.float64)[:, None]
    if ramp_m > 0:
        frac = np.clip((s - joints_m[None, :] + ramp_m / 2) / ramp_m, 0.0, 1.0)
    else:
        frac = (s >= joints_m[None, :]).astype(np.float64)
    return frac @ steps


def road_from_segments(
    segments: list[Segment],
    ds_m: float = 1.0,
    width_m: float = 3.5,
    speed_limit_mps: float = 80 / 3.6,
    ramp_m: float = 20.0,
    length_m: float | None = None,
) -> RoadProfile:
    """The profile of a road made of ``segments`` every ``ds_m`` metres. Curvature is ramped over
    ``ramp_m``; grade changes as a step at each joint (``s`` in ``[start, end)`` of a segment)."""
    if not segments:
        raise RoadProfileError("a procedural road needs at least one segment")
    lengths = np.array([seg.length_m for seg in segments], dtype=np.float64)
    if (lengths <= 0).any():
        raise RoadProfileError("every road segment must have a positive length")
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    total = float(lengths.sum()) if length_m is None else float(length_m)
    n = round(total / ds_m)
    s = np.asarray(ds_m * np.arange(n + 1), dtype=np.float64)
    kap = np.array([seg.curvature for seg in segments])
    grd = np.array([seg.grade for seg in segments])
    curvature = kap[0] + ramped(s, starts[1:], np.diff(kap), ramp_m)
    grade = grd[0] + ramped(s, starts[1:], np.diff(grd), 0.0)
    full = np.ones_like(s)
    return RoadProfile(s, curvature, grade, width_m * full, speed_limit_mps * full)


def case_study(speed_kmh: float = 80.0, ds_m: float = 1.0) -> tuple[RoadProfile, RiderState]:
    """The paper's case-study situation as a synthetic road and start state.

    120 m straight, right-hand curve of radius 45 m over 70 m, 30 m straight, left-hand curve of
    radius 60 m over 80 m, straight to 500 m; 20 m curvature ramps; a 6 % descent on 60 ≤ s < 200 m;
    lane 3.5 m; limit 80 km/h; start at ``speed_kmh`` in the lane centre, upright.
    """
    segments = [
        Segment(60.0),
        Segment(60.0, grade=-0.06),
        Segment(70.0, 1 / 45, grade=-0.06),
        Segment(10.0, grade=-0.06),
        Segment(20.0),
        Segment(80.0, -1 / 60),
        Segment(200.0),
    ]
    road = road_from_segments(segments, ds_m=ds_m, length_m=500.0)
    return road, RiderState(n=1.75, speed=speed_kmh / 3.6)


def random_road(length_m: float, seed: int, ds_m: float = 1.0, width_m: float = 3.5) -> RoadProfile:
    """A country road of ``length_m`` metres: straights and curves of both hands (radius 40–400 m),
    gentle grades, limits between 50 and 100 km/h, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    segments: list[Segment] = []
    total = 0.0
    while total < length_m:
        if rng.random() < 0.45:
            seg = Segment(float(rng.uniform(50, 300)), 0.0, float(rng.uniform(-0.05, 0.05)))
        else:
            radius = float(rng.uniform(40, 400))
            seg = Segment(
                float(rng.uniform(30, 150)),
                float(rng.choice([-1, 1])) / radius,
                float(rng.uniform(-0.06, 0.06)),
            )
        segments.append(seg)
        total += seg.length_m
    road = road_from_segments(segments, ds_m=ds_m, width_m=width_m, ramp_m=30.0, length_m=length_m)
    limits = rng.choice(np.array([50, 70, 80, 100]) / 3.6, size=len(segments))
    starts = np.concatenate([[0.0], np.cumsum([seg.length_m for seg in segments])[:-1]])
    idx = np.searchsorted(starts, road.s_m, side="right") - 1
    return road.with_(speed_limit_mps=limits[idx])


def osm_like_nodes(
    road: RoadProfile,
    rng: np.random.Generator,
    jitter_m: float = 0.5,
    min_spacing_m: float = 2.0,
    max_spacing_m: float = 40.0,
    degrees_per_node: float = 8.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes as a mapper would draw this road: one every ``degrees_per_node`` of turning (clipped to
    2–40 m, ±30 % at random), each displaced by Gaussian jitter of ``jitter_m`` metres. Returns
    the nodes' x, y (m) and their true arc length s (m)."""
    ds = float(road.s_m[1] - road.s_m[0])
    x, y, _ = centreline_xy(road.curvature, ds)
    radius = 1.0 / np.maximum(np.abs(road.curvature), 1e-9)
    wanted = np.clip(np.radians(degrees_per_node) * radius, min_spacing_m, max_spacing_m)
    s_nodes = [0.0]
    end = float(road.s_m[-1] - road.s_m[0])
    while s_nodes[-1] < end:
        step = float(np.interp(s_nodes[-1], road.s_m - road.s_m[0], wanted)) * rng.uniform(0.7, 1.3)
        s_nodes.append(min(s_nodes[-1] + max(step, min_spacing_m * 0.7), end))
    s_arr = np.asarray(s_nodes)
    rel = road.s_m - road.s_m[0]
    xn = np.interp(s_arr, rel, x) + rng.normal(0, jitter_m, s_arr.size)
    yn = np.interp(s_arr, rel, y) + rng.normal(0, jitter_m, s_arr.size)
    return xn, yn, s_arr
