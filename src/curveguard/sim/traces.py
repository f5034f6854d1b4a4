"""Simulated GPS traces along routes of a real road network, with their ground truth: the matcher's
test and benchmark data (noise, sampling and outliers as in the map-matching literature)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import MapError
from curveguard.road.network import RoadNetwork
from curveguard.sources.gps import GpsTrace


@dataclass(frozen=True, eq=False)
class SimulatedTrace:
    trace: GpsTrace
    true_seg: NDArray[np.int64]
    """The directed segment the vehicle was on at each fix."""
    route: NDArray[np.int64]
    """The true route's segments in travel order."""


def random_route(
    net: RoadNetwork, rng: np.random.Generator, min_m: float, max_m: float, tries: int = 200
) -> NDArray[np.int64]:
    """Node path of a random drivable route of ``min_m``–``max_m`` metres: shortest paths between
    random nodes, chained leg after leg (on a small map one leg is not long enough). No leg ends at
    a dead end and none starts by turning back the way the last one came, so the route never turns
    round on the spot (a rider does not ride out and back along a spur)."""
    from scipy.sparse.csgraph import dijkstra

    graph = net.graph.tocsr()
    through = np.diff(graph.indptr) >= 2  # nodes one can leave by more than one segment
    for _ in range(tries):
        nodes = [int(rng.integers(net.n_nodes))]
        length = 0.0
        for _leg in range(50):
            dist, pred = dijkstra(graph, directed=True, indices=nodes[-1], return_predecessors=True)
            reach = np.nonzero(np.isfinite(dist) & (dist > 200.0) & (dist <= max_m - length) & through)[0]
            leg: list[int] = []
            for b in rng.permutation(reach)[:20].tolist():
                leg = [int(b)]
                while leg[-1] != nodes[-1]:
                    leg.append(int(pred[leg[-1]]))
                leg = leg[::-1]
                if len(nodes) < 2 or leg[1] != nodes[-2]:
                    break
                leg = []
            if not leg:
                break
            nodes += leg[1:]
            length += float(dist[leg[-1]])
            if length >= min_m:
                return np.asarray(nodes, dtype=np.int64)
    raise MapError(f"no route of {min_m:.0f}–{max_m:.0f} m found in {tries} tries")


def drive(
    net: RoadNetwork,
    nodes: NDArray[np.int64],
    rng: np.random.Generator,
    speed_mps: float = 12.0,
    interval_s: float = 1.0,
    sigma_m: float = 5.0,
    outlier_rate: float = 0.0,
    outlier_m: float = 60.0,
) -> SimulatedTrace:
    """Fixes every ``interval_s`` of a drive at ``speed_mps`` along the node path, with Gaussian
    noise ``sigma_m`` and a fraction ``outlier_rate`` of fixes thrown ``outlier_m`` metres off."""
    segs = net.path_segments(nodes)
    lengths = net.seg_length_m[segs]
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    s = np.arange(0.0, cum[-1], speed_mps * interval_s)
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, segs.size - 1)
    frac = (s - cum[k]) / np.maximum(lengths[k], 1e-9)
    a, b = net.seg_from[segs[k]], net.seg_to[segs[k]]
    x = net.x_m[a] + frac * (net.x_m[b] - net.x_m[a]) + rng.normal(0, sigma_m, s.size)
    y = net.y_m[a] + frac * (net.y_m[b] - net.y_m[a]) + rng.normal(0, sigma_m, s.size)
    out = rng.random(s.size) < outlier_rate
    angle = rng.uniform(0, 2 * np.pi, s.size)
    x[out] += outlier_m * np.cos(angle[out])
    y[out] += outlier_m * np.sin(angle[out])
    lon, lat = net.to_lonlat(x, y)
    n = s.size
    nan = np.full(n, np.nan)
    times = np.asarray(np.arange(n) * interval_s, dtype=np.float64)
    trace = GpsTrace(
        times,
        lat,
        lon,
        nan,
        np.full(n, speed_mps),
        nan.copy(),
        nan.copy(),
        np.full(n, -1, np.int8),
        source="simulated",
    )
    return SimulatedTrace(trace, segs[k], segs)
