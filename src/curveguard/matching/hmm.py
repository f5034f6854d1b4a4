"""The hidden Markov model of map matching: candidates, emission and transition, after Newson and
Krumm, "Hidden Markov Map Matching Through Noise and Sparseness" (ACM SIGSPATIAL GIS 2009).

- States of fix i are its *candidates*: the projections of the fix onto the directed road segments
  within a search radius.
- Emission (their eq. 1): GPS error is Gaussian, so log p(z | r) = −½ (d/σ_z)² − log(√(2π) σ_z)
  for the distance d between fix and candidate.
- Transition (their eq. 2): the route distance between consecutive candidates is close to the
  great-circle distance between the fixes; the difference is exponential,
  log p = −|d_route − d_gc| / β − log β.

σ_z is estimated from the trace itself as N&K do, by the median absolute deviation of the distances
to the nearest road (1.4826 · median), kept within 2–30 m. Route distances come from bounded
shortest paths (scipy's Dijkstra with a distance limit, as FMM's upper-bounded origin-destination
table bounds them), computed once per source node for the whole trace, on the part of the map
within reach (:meth:`RoadNetwork.distances_within`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.road.network import RoadNetwork

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)


@dataclass(frozen=True)
class MatchParams:
    """Parameters of the matcher (units in the names)."""

    radius_m: float = 50.0
    """Search radius for candidates, m (a fix with none is left unmatched and breaks the chain)."""
    max_candidates: int = 16
    """Most candidates kept per fix (the nearest)."""
    one_per_way: bool = False
    """Keep one candidate per way and direction (its nearest segment) before the cut. Off by default:
    on simulated drives it helped dense Monaco at σ 15 m and cost a little on sparse Kotka."""
    sigma_m: float | None = None
    """GPS noise σ_z, m; ``None`` estimates it from the trace."""
    beta_m: float = 5.0
    """Transition scale β at 1 s between fixes, m; grows with the time step (β·max(1, √Δt))."""
    route_factor: float = 3.0
    """A route longer than this many times the fixes' distance (plus 2 radii) is impossible."""
    gap_s: float = 30.0
    """A time gap longer than this breaks the chain; matching restarts after it."""
    min_spacing_sigmas: float = 5.0
    """Fixes nearer than this many σ_z to the previously kept fix are left out of the HMM and placed
    on the matched route afterwards (N&K §4.1 use 2; 5 was chosen on simulated 1 Hz drives apart from
    the benchmark's own, ``benchmarks/bench_matching.py --spacing-study``); 0 keeps every fix."""
    spacing_smooth: int = 0
    """Half-width, in fixes, of the moving average the spacing rule measures distances on (0: the
    raw fixes, as N&K). On raw fixes the rule keeps, of each run, the first fix whose error happens
    to carry it far enough — a choice biased towards large errors; 2 matched 1 Hz drives better
    (``benchmarks/bench_matching.py --smoothing-study``) but is not yet the default: the end-to-end
    benchmarks were measured without it."""
    heading_sigma_deg: float = 45.0
    """Spread of the course-vs-road heading plausibility (used where the trace gives course and
    speed above 3 m/s); 0 turns it off."""


def emission_log(d_m: FloatArray, sigma_m: float) -> FloatArray:
    """Gaussian emission log-probability of fix-to-candidate distances (N&K eq. 1).

    >>> round(float(emission_log(np.array([0.0]), 1.0)[0]), 6)
    -0.918939
    """
    return -0.5 * (d_m / sigma_m) ** 2 - LOG_SQRT_2PI - math.log(sigma_m)


def transition_log(route_m: FloatArray, gc_m: float | FloatArray, beta_m: float) -> FloatArray:
    """Exponential transition log-probability of route against great-circle distance (N&K eq. 2).

    >>> float(transition_log(np.array([10.0]), 10.0, 2.0)[0]) == -math.log(2.0)
    True
    """
    return -np.abs(route_m - gc_m) / beta_m - math.log(beta_m)


@dataclass(frozen=True, eq=False)
class Candidates:
    """Candidates of all fixes, flat: fix ``fix[k]``, segment ``seg[k]``, fraction ``t[k]`` along it,
    distance ``dist_m[k]``; ``start[i]:start[i+1]`` are fix i's."""

    fix: IntArray
    seg: IntArray
    t: FloatArray
    dist_m: FloatArray
    x_m: FloatArray
    y_m: FloatArray
    start: IntArray


def find_candidates(net: RoadNetwork, x: FloatArray, y: FloatArray, params: MatchParams) -> Candidates:
    """Projections of every fix onto the segments within the search radius (vectorised)."""
    fix, seg = net.segments_near(x, y, params.radius_m)
    ax, ay = net.x_m[net.seg_from[seg]], net.y_m[net.seg_from[seg]]
    bx, by = net.x_m[net.seg_to[seg]], net.y_m[net.seg_to[seg]]
    vx, vy = bx - ax, by - ay
    t = np.clip(((x[fix] - ax) * vx + (y[fix] - ay) * vy) / np.maximum(vx**2 + vy**2, 1e-12), 0.0, 1.0)
    px, py = ax + t * vx, ay + t * vy
    d = np.hypot(px - x[fix], py - y[fix])
    if params.one_per_way:
        # segments are node-to-node pieces: keep only the nearest of each way and direction per fix,
        # so that the candidate budget covers distinct roads, not the pieces of one
        key = (fix * len(net.ways) + net.seg_way[seg]) * 2 + net.seg_forward[seg]
        order = np.lexsort((d, key))
        first = order[np.r_[True, key[order][1:] != key[order][:-1]]]
        fix, seg, t, px, py, d = fix[first], seg[first], t[first], px[first], py[first], d[first]
    # keep the nearest few per fix; ties (both directions of a road) stay together
    order = np.lexsort((d, fix))
    fix, seg, t, d, px, py = fix[order], seg[order], t[order], d[order], px[order], py[order]
    first = np.searchsorted(fix, np.arange(x.size))
    rank = np.arange(fix.size) - first[fix]
    # the k-th nearest distance of each fix; everything as near is kept too, so that the two
    # directions of a road (at exactly the same distance) are never split by the cut
    count = np.diff(np.append(first, fix.size))
    kth = first + np.minimum(count, params.max_candidates) - 1
    cut = np.full(x.size, -np.inf)
    has = count > 0
    cut[has] = d[kth[has]]
    keep = (rank < params.max_candidates) | (d <= cut[fix] + 1e-9)
    fix, seg, t, d, px, py = fix[keep], seg[keep], t[keep], d[keep], px[keep], py[keep]
    start = np.searchsorted(fix, np.arange(x.size + 1))
    return Candidates(fix, seg, t, d, px, py, start.astype(np.int64))


def estimate_sigma(c: Candidates) -> float:
    """σ_z from the distance of each fix to its nearest candidate (N&K: 1.4826 · median)."""
    nearest = c.dist_m[c.start[:-1][np.diff(c.start) > 0]]
    if nearest.size == 0:
        return 10.0
    return float(np.clip(1.4826 * np.median(nearest), 2.0, 30.0))


def route_distances(
    net: RoadNetwork, c: Candidates, pairs_a: IntArray, pairs_b: IntArray, limit_m: float | FloatArray
) -> FloatArray:
    """Route distance, m, from candidate ``pairs_a[k]`` to candidate ``pairs_b[k]`` along directed
    segments (``inf`` beyond ``limit_m``, a scalar or one limit per pair): the rest of a's segment,
    the shortest path from its end node to the start node of b's segment, and b's part of its
    segment; along one segment forward, just the difference. Turning back onto the same segment's
    other direction is not allowed."""
    sa, sb = c.seg[pairs_a], c.seg[pairs_b]
    la, lb = net.seg_length_m[sa], net.seg_length_m[sb]
    limit = np.broadcast_to(np.asarray(limit_m, dtype=np.float64), sa.shape)
    out = np.full(pairs_a.size, np.inf)
    same = (sa == sb) & (c.t[pairs_b] >= c.t[pairs_a] - 1e-9)
    out[same] = (c.t[pairs_b[same]] - c.t[pairs_a[same]]) * la[same]
    rest = ~same
    base = (1.0 - c.t[pairs_a[rest]]) * la[rest] + c.t[pairs_b[rest]] * lb[rest]
    out[rest] = base + net.distances_within(net.seg_to[sa[rest]], net.seg_from[sb[rest]], limit[rest])
    # no U-turn onto the other direction of the segment just travelled: it would cost no distance at
    # the node and let noise flip the direction of travel
    twin = (net.seg_from[sb] == net.seg_to[sa]) & (net.seg_to[sb] == net.seg_from[sa])
    out[twin & ~same] = np.inf
    out[out > limit] = np.inf
    return out
