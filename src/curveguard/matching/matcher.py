"""Match GPS traces to a :class:`RoadNetwork`: batch (a whole trace) and online (fixed lag).

Both use the HMM of :mod:`.hmm` and the decoder of :mod:`.viterbi`. A batch match returns, per fix,
the matched directed segment (its way and end nodes), the matched position and its arc length along
the matched route, and the route itself as a sequence of segments in travel order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.csgraph import dijkstra

from curveguard.errors import MatchError
from curveguard.matching.hmm import (
    Candidates,
    MatchParams,
    emission_log,
    estimate_sigma,
    find_candidates,
    route_distances,
    transition_log,
)
from curveguard.matching.viterbi import decode
from curveguard.road.network import RoadNetwork
from curveguard.sources.gps import GpsTrace

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
MAX_LIMIT_M = 10_000.0


@dataclass(frozen=True, eq=False)
class MatchResult:
    """Per fix: matched segment (−1 unmatched), fraction along it, position; and the route."""

    seg: IntArray
    t: FloatArray
    lat: FloatArray
    lon: FloatArray
    s_along_m: FloatArray
    """Arc length of the matched position along ``route`` (NaN where unmatched)."""
    route: IntArray
    """Directed segments of the matched route in travel order (across all chains)."""
    chains: list[tuple[int, int]]
    """(first fix, last fix) of each independently matched stretch."""
    sigma_m: float

    @property
    def matched(self) -> NDArray[np.bool_]:
        return self.seg >= 0


def _emissions(
    net: RoadNetwork, trace: GpsTrace, c: Candidates, sigma: float, params: MatchParams
) -> FloatArray:
    e = emission_log(c.dist_m, sigma)
    if params.heading_sigma_deg > 0:
        course, speed = trace.course_deg[c.fix], trace.speed_mps[c.fix]
        use = np.isfinite(course) & np.isfinite(speed) & (speed > 3.0)
        if use.any():
            compass = (90.0 - np.degrees(net.seg_heading_rad(c.seg[use]))) % 360.0
            diff = np.abs((compass - course[use] + 180.0) % 360.0 - 180.0)
            e[use] += -0.5 * (diff / params.heading_sigma_deg) ** 2
    return e


def _transitions(
    net: RoadNetwork, c: Candidates, x: FloatArray, y: FloatArray, time_s: FloatArray, params: MatchParams
) -> list[FloatArray | None]:
    n = x.size
    counts = np.diff(c.start)
    gc = np.hypot(np.diff(x), np.diff(y))
    dt = np.diff(time_s)
    steps = [i for i in range(n - 1) if counts[i] and counts[i + 1] and dt[i] <= params.gap_s]
    out: list[FloatArray | None] = [None] * max(n - 1, 0)
    if not steps:
        return out
    st = np.asarray(steps, dtype=np.int64)
    na, nb = counts[st], counts[st + 1]
    sizes = na * nb
    # every (a, b) pair of every step, without a Python loop: pair q of step k is a = q // nb, b = q % nb
    step_of = np.repeat(np.arange(st.size), sizes)
    q = np.arange(step_of.size) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    pa = c.start[st][step_of] + q // nb[step_of]
    pb = c.start[st + 1][step_of] + q % nb[step_of]
    lim = (params.route_factor * gc[st] + 2 * params.radius_m)[step_of]
    route = route_distances(net, c, pa, pb, np.minimum(lim, MAX_LIMIT_M))
    pos = 0
    for i in steps:
        na, nb = counts[i], counts[i + 1]
        beta = params.beta_m * max(1.0, math.sqrt(max(dt[i], 0.0)))
        block = route[pos : pos + na * nb].reshape(na, nb)
        out[i] = transition_log(block, gc[i], beta)
        pos += na * nb
    return out


def _route_between(
    net: RoadNetwork, pairs: list[tuple[int, int]], limit_m: float
) -> dict[tuple[int, int], IntArray]:
    """Shortest node paths for (source node, target node) pairs, by bounded Dijkstra per source."""
    paths: dict[tuple[int, int], IntArray] = {}
    if not pairs:
        return paths
    graph = net.graph
    sources = sorted({a for a, _ in pairs})
    pred_rows: dict[int, NDArray[np.int32]] = {}
    for lo in range(0, len(sources), 128):
        chunk = sources[lo : lo + 128]
        _, pred = dijkstra(graph, directed=True, indices=chunk, limit=limit_m, return_predecessors=True)
        for k, s in enumerate(chunk):
            pred_rows[s] = pred[k]
    for a, b in pairs:
        row = pred_rows[a]
        nodes = [b]
        while nodes[-1] != a:
            p = int(row[nodes[-1]])
            if p < 0:
                break
            nodes.append(p)
        paths[(a, b)] = np.asarray(nodes[::-1], dtype=np.int64)
    return paths


def _spaced(
    x: FloatArray, y: FloatArray, time_s: FloatArray, min_m: float, gap_s: float, smooth: int = 0
) -> IntArray:
    """Fixes at least ``min_m`` from the previously kept one (and every fix after a time gap), the
    first and last always kept. With ``smooth`` > 0 the distances are measured on the track averaged
    over ``2·smooth + 1`` fixes: on raw fixes the rule keeps, of each run, the first fix whose error
    happens to carry it far enough, a selection biased towards large errors."""
    if smooth > 0 and x.size > 2 * smooth + 1:
        kernel = np.ones(2 * smooth + 1) / (2 * smooth + 1)
        xs = np.convolve(np.pad(x, smooth, mode="edge"), kernel, mode="valid")
        ys = np.convolve(np.pad(y, smooth, mode="edge"), kernel, mode="valid")
    else:
        xs, ys = x, y
    keep = [0]
    for i in range(1, x.size - 1):
        k = keep[-1]
        if math.hypot(xs[i] - xs[k], ys[i] - ys[k]) >= min_m or time_s[i] - time_s[k] > gap_s:
            keep.append(i)
    if x.size > 1:
        keep.append(x.size - 1)
    return np.asarray(keep, dtype=np.int64)


def _subset(c: Candidates, fixes: IntArray) -> Candidates:
    """The candidates of some fixes only, renumbered 0 … len(fixes) − 1."""
    counts = np.diff(c.start)[fixes]
    rows = (
        np.concatenate([np.arange(c.start[f], c.start[f + 1]) for f in fixes])
        if fixes.size
        else np.zeros(0, np.int64)
    )
    start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return Candidates(np.repeat(np.arange(fixes.size), counts), c.seg[rows], c.t[rows], c.dist_m[rows],
                      c.x_m[rows], c.y_m[rows], start)  # fmt: skip


def _box(lat: np.ndarray, lon: np.ndarray) -> str:
    """A bounding box as a reader takes it in: latitudes then longitudes, degrees."""
    if lat.size == 0:
        return "nothing"
    return f"lat {np.min(lat):.4f}…{np.max(lat):.4f}, lon {np.min(lon):.4f}…{np.max(lon):.4f}"


def match(net: RoadNetwork, trace: GpsTrace, params: MatchParams = MatchParams()) -> MatchResult:
    """Match a (cleaned) trace to the network.

    As Newson and Krumm do (§4.1), fixes within ``min_spacing_sigmas``·σ_z of the previously kept fix
    are left out of the HMM, where their noise would swamp the distance travelled; they are then
    placed on the matched route between their kept neighbours.
    """
    if len(trace) < 2:
        raise MatchError(f"{trace.source}: a trace needs at least two fixes to match, got {len(trace)}")
    x, y = net.to_xy(trace.lon, trace.lat)
    c_all = find_candidates(net, x, y, params)
    if c_all.seg.size == 0:
        raise MatchError(
            f"{trace.source}: no fix lies within {params.radius_m:.0f} m of a drivable road of the map "
            f"(the track spans {_box(trace.lat, trace.lon)}, the map's roads {_box(net.lat, net.lon)})"
        )
    sigma = params.sigma_m if params.sigma_m is not None else estimate_sigma(c_all)
    n = x.size
    kept = _spaced(x, y, trace.time_s, params.min_spacing_sigmas * sigma, params.gap_s, params.spacing_smooth)
    if kept.size == n:
        c, sub = c_all, trace
    else:
        sub = trace.take(kept)
        c = _subset(c_all, kept)
    xk, yk = x[kept], y[kept]
    emission = _emissions(net, sub, c, sigma, params)
    trans = _transitions(net, c, xk, yk, sub.time_s, params)
    best, chains_k = decode(c.start, emission, trans)
    seg_k = np.where(best >= 0, c.seg[np.maximum(best, 0)], -1)
    t_k = np.where(best >= 0, c.t[np.maximum(best, 0)], np.nan)
    route, route_at = _assemble_route(net, seg_k, chains_k, xk, yk, params)
    cum = np.concatenate([[0.0], np.cumsum(net.seg_length_m[route])]) if route.size else np.zeros(1)

    seg = np.full(n, -1, dtype=np.int64)
    t = np.full(n, np.nan)
    px, py = np.full(n, np.nan), np.full(n, np.nan)
    s_along = np.full(n, np.nan)
    matched_k = best >= 0
    seg[kept[matched_k]] = seg_k[matched_k]
    t[kept[matched_k]] = t_k[matched_k]
    px[kept[matched_k]] = c.x_m[best[matched_k]]
    py[kept[matched_k]] = c.y_m[best[matched_k]]
    s_along[kept[matched_k]] = cum[route_at[matched_k]] + t_k[matched_k] * net.seg_length_m[seg_k[matched_k]]
    # the fixes left out: projected onto the stretch of route between their kept neighbours
    drop, r0, r1 = [], [], []
    for first, last in chains_k:
        for a in range(first, last):
            idx = np.arange(int(kept[a]) + 1, int(kept[a + 1]))
            drop.append(idx)
            r0.append(np.full(idx.size, route_at[a]))
            r1.append(np.full(idx.size, route_at[a + 1]))
    if drop and sum(d.size for d in drop):
        di, lo, hi = np.concatenate(drop), np.concatenate(r0), np.concatenate(r1)
        r, tt, qx, qy = _project_onto_stretches(net, route, lo, hi, x[di], y[di])
        seg[di], t[di], px[di], py[di] = route[r], tt, qx, qy
        s_along[di] = cum[r] + tt * net.seg_length_m[route[r]]
    ok = seg >= 0
    lon, lat = net.to_lonlat(np.nan_to_num(px), np.nan_to_num(py))
    chains = [(int(kept[a]), int(kept[b])) for a, b in chains_k]
    return MatchResult(
        seg=seg, t=t, lat=np.where(ok, lat, np.nan), lon=np.where(ok, lon, np.nan), s_along_m=s_along,
        route=route, chains=chains, sigma_m=sigma,
    )  # fmt: skip


def _project_onto_stretches(
    net: RoadNetwork, route: IntArray, lo: IntArray, hi: IntArray, x: FloatArray, y: FloatArray
) -> tuple[IntArray, FloatArray, FloatArray, FloatArray]:
    """Nearest point of each (x[i], y[i]) on the route segments ``route[lo[i] … hi[i]]``: the route
    index, the fraction along that segment and the point (vectorised over a padded stretch)."""
    width = int((hi - lo).max()) + 1
    r = np.minimum(lo[:, None] + np.arange(width)[None, :], hi[:, None])  # padding repeats the last
    sg = route[r]
    ax, ay = net.x_m[net.seg_from[sg]], net.y_m[net.seg_from[sg]]
    vx, vy = net.x_m[net.seg_to[sg]] - ax, net.y_m[net.seg_to[sg]] - ay
    t = np.clip(((x[:, None] - ax) * vx + (y[:, None] - ay) * vy) / np.maximum(vx**2 + vy**2, 1e-12), 0, 1)
    qx, qy = ax + t * vx, ay + t * vy
    k = np.argmin(np.hypot(qx - x[:, None], qy - y[:, None]), axis=1)
    rows = np.arange(x.size)
    return r[rows, k], t[rows, k], qx[rows, k], qy[rows, k]


def _assemble_route(
    net: RoadNetwork,
    seg: IntArray,
    chains: list[tuple[int, int]],
    x: FloatArray,
    y: FloatArray,
    params: MatchParams,
) -> tuple[IntArray, IntArray]:
    """The route (segments in travel order) through the matched segments of each chain, joined by
    shortest paths; and the route index of each matched fix (−1 where unmatched)."""
    needed = []
    for first, last in chains:
        for i in range(first, last):
            a, b = seg[i], seg[i + 1]
            if a != b and net.seg_to[a] != net.seg_from[b]:
                needed.append((int(net.seg_to[a]), int(net.seg_from[b])))
    gc_max = float(np.hypot(np.diff(x), np.diff(y)).max()) if x.size > 1 else 0.0
    paths = _route_between(net, needed, min(params.route_factor * gc_max + 2 * params.radius_m, MAX_LIMIT_M))
    route: list[int] = []
    at = np.full(seg.size, -1, dtype=np.int64)
    for first, last in chains:
        for i in range(first, last + 1):
            s_i = int(seg[i])
            if i > first and s_i != route[-1]:
                a, b = int(net.seg_to[route[-1]]), int(net.seg_from[s_i])
                if a != b:
                    route.extend(int(sg) for sg in net.path_segments(paths[(a, b)]))
                route.append(s_i)
            elif i == first:
                route.append(s_i)
            at[i] = len(route) - 1
    return np.asarray(route, dtype=np.int64), at


@dataclass(frozen=True)
class MatchedFix:
    """The decision for one fix of an online match."""

    index: int
    """The fix's number, counting from 0 in the order pushed."""
    seg: int
    """Matched directed segment, −1 where the fix could not be matched."""
    t: float
    lat: float
    lon: float


@dataclass
class _Step:
    """One fix waiting in the online window: its candidates and Viterbi back-pointers."""

    index: int
    time_s: float
    x: float
    y: float
    seg: IntArray
    t: FloatArray
    px: FloatArray
    py: FloatArray
    back: IntArray


class OnlineMatcher:
    """Fixed-lag online matching for live use: each fix pushed is decided once ``lag`` more fixes
    have arrived (or at :meth:`flush`), from the Viterbi path through the best state at that time —
    a bounded delay of ``lag`` fixes. The model is that of :func:`match`, with σ_z given (5 m if
    not: a live matcher cannot look at the whole trace first).
    """

    def __init__(self, net: RoadNetwork, params: MatchParams = MatchParams(), lag: int = 5) -> None:
        if lag < 0:
            raise MatchError(f"the matcher's lag must be >= 0 fixes, not {lag}")
        self.net, self.params, self.lag = net, params, lag
        self.sigma = params.sigma_m if params.sigma_m is not None else 5.0
        self._count = 0
        self._window: list[_Step] = []
        self._score: FloatArray | None = None

    def push(
        self, time_s: float, lat: float, lon: float, speed_mps: float = math.nan, course_deg: float = math.nan
    ) -> list[MatchedFix]:
        """Add a fix; return the fixes decided now (in order)."""
        net, p = self.net, self.params
        x, y = net.to_xy(np.array([lon]), np.array([lat]))
        one = np.array([math.nan])
        trace = GpsTrace(
            np.array([time_s]), np.array([lat]), np.array([lon]), one, np.array([speed_mps]),
            np.array([course_deg]), one, np.array([-1], np.int8), source="online",
        )  # fmt: skip
        c = find_candidates(net, x, y, p)
        e = _emissions(net, trace, c, self.sigma, p)
        step = _Step(self._count, time_s, float(x[0]), float(y[0]), c.seg, c.t, c.x_m, c.y_m,
                     np.zeros(c.seg.size, dtype=np.int64))  # fmt: skip
        self._count += 1
        out: list[MatchedFix] = []
        if c.seg.size == 0:
            out += self._finish_all()
            out.append(MatchedFix(step.index, -1, math.nan, math.nan, math.nan))
            return out
        prev = self._window[-1] if self._window else None
        linked = False
        if prev is not None and self._score is not None and time_s - prev.time_s <= p.gap_s:
            na, nb = prev.seg.size, c.seg.size
            both = Candidates(
                fix=np.r_[np.zeros(na, np.int64), np.ones(nb, np.int64)], seg=np.r_[prev.seg, c.seg],
                t=np.r_[prev.t, c.t], dist_m=np.zeros(0), x_m=np.zeros(0), y_m=np.zeros(0),
                start=np.array([0, na, na + nb], dtype=np.int64),
            )  # fmt: skip
            gc = math.hypot(step.x - prev.x, step.y - prev.y)
            pa, pb = np.repeat(np.arange(na), nb), np.tile(np.arange(na, na + nb), na)
            route = route_distances(net, both, pa, pb, min(p.route_factor * gc + 2 * p.radius_m, MAX_LIMIT_M))
            beta = p.beta_m * max(1.0, math.sqrt(max(time_s - prev.time_s, 0.0)))
            total = self._score[:, None] + transition_log(route.reshape(na, nb), gc, beta)
            arg = np.argmax(total, axis=0)
            val = total[arg, np.arange(nb)]
            if np.isfinite(val).any():
                step.back = arg
                self._score = val + e
                linked = True
        if not linked:
            out += self._finish_all()
            self._score = e.copy()
        self._window.append(step)
        if len(self._window) > self.lag:
            states = self._path()
            out.append(self._emit(self._window.pop(0), states[0]))  # final: never revisited
        return out

    def flush(self) -> list[MatchedFix]:
        """Decide every fix still waiting (the end of a ride)."""
        return self._finish_all()

    def _path(self) -> list[int]:
        """States of the window's fixes on the best path through the newest fix's best state."""
        assert self._score is not None
        j = int(np.argmax(self._score))
        states = [j]
        for step in reversed(self._window[1:]):
            j = int(step.back[j])
            states.append(j)
        return states[::-1]

    def _emit(self, step: _Step, j: int) -> MatchedFix:
        lon, lat = self.net.to_lonlat(step.px[j : j + 1], step.py[j : j + 1])
        return MatchedFix(step.index, int(step.seg[j]), float(step.t[j]), float(lat[0]), float(lon[0]))

    def _finish_all(self) -> list[MatchedFix]:
        if not self._window or self._score is None:
            self._window = []
            return []
        out = [self._emit(step, j) for step, j in zip(self._window, self._path(), strict=True)]
        self._window, self._score = [], None
        return out
