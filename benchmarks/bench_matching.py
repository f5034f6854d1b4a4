"""Map matching: accuracy and speed on simulated traces over real OSM networks, against
leuvenmapmatching on the same graph and traces.

    python benchmarks/bench_matching.py [--traces 3] [--no-leuven] [--spacing-study | --smoothing-study]

Sets: Monaco and Kotka (Finland) extracts; routes of 2–8 km at 12 m/s; sampling 1 s and 5 s; noise
σ 5 m and 15 m; 2 % outliers thrown 60 m off. Scores: point accuracy (the fix matched to the right
way in the right direction), Newson & Krumm's route mismatch fraction ((length wrongly left out +
length wrongly added) / true length), points per second on one core (matching only; map loading
and index building excluded for both). Writes benchmarks/results/matching.json and a Markdown table.
"""

from __future__ import annotations

import argparse
import itertools
import os
import time
from pathlib import Path

import numpy as np

from _common import machine, write_result
from curveguard.matching.hmm import MatchParams
from curveguard.matching.matcher import match
from curveguard.road.network import RoadNetwork
from curveguard.road.osm import read_osm
from curveguard.sim.traces import SimulatedTrace, drive, random_route

HERE = Path(__file__).resolve().parent
MAPS = {"Monaco": HERE.parent / "tests" / "data" / "monaco.osm.pbf", "Kotka": HERE / "data" / "kotka.osm.pbf"}
SETS = [(1.0, 5.0), (1.0, 15.0), (5.0, 5.0), (5.0, 15.0)]  # (interval s, sigma m)


def point_accuracy(net: RoadNetwork, seg: np.ndarray, truth: np.ndarray) -> float:
    ok = seg >= 0
    right = np.zeros(seg.size, bool)
    same_way = net.seg_way[seg[ok]] == net.seg_way[truth[ok]]
    same_dir = np.cos(net.seg_heading_rad(seg[ok]) - net.seg_heading_rad(truth[ok])) > 0
    right[ok] = same_way & same_dir
    return float(right.mean())


def route_mismatch(net: RoadNetwork, matched: np.ndarray, truth: np.ndarray) -> float:
    """Newson & Krumm (2009) eq. 5 over directed segments."""
    m, t = set(int(s) for s in matched), set(int(s) for s in truth)
    length = net.seg_length_m
    d0 = sum(length[s] for s in t)
    d_minus = sum(length[s] for s in t - m)
    d_plus = sum(length[s] for s in m - t)
    return float((d_minus + d_plus) / d0)


class Leuven:
    """leuvenmapmatching's DistanceMatcher on the same directed graph (local metres)."""

    def __init__(self, net: RoadNetwork) -> None:
        from leuvenmapmatching.map.inmem import InMemMap

        self.net = net
        self.map = InMemMap("net", use_latlon=False, index_edges=True, use_rtree=False)
        for i in range(net.n_nodes):
            self.map.add_node(i, (float(net.y_m[i]), float(net.x_m[i])))
        for a, b in zip(net.seg_from, net.seg_to, strict=True):
            self.map.add_edge(int(a), int(b))
        self.seg_of = {
            (int(a), int(b)): i for i, (a, b) in enumerate(zip(net.seg_from, net.seg_to, strict=True))
        }

    def match(self, sim: SimulatedTrace, sigma: float) -> tuple[np.ndarray, np.ndarray]:
        from leuvenmapmatching.matcher.distance import DistanceMatcher

        x, y = self.net.to_xy(sim.trace.lon, sim.trace.lat)
        matcher = DistanceMatcher(
            self.map, max_dist=3 * sigma + 30, max_dist_init=3 * sigma + 30, obs_noise=sigma, obs_noise_ne=1.5 * sigma,
            dist_noise=sigma, non_emitting_states=True, max_lattice_width=5,
        )  # fmt: skip
        matcher.match(list(zip(y, x, strict=True)))
        seg = np.full(x.size, -1, dtype=np.int64)
        for m in matcher.lattice_best:  # one emitting state per matched observation
            if m.obs_ne == 0 and m.obs < x.size:
                seg[m.obs] = self.seg_of.get((int(m.edge_m.l1), int(m.edge_m.l2)), -1)
        nodes = matcher.path_pred_onlynodes
        route = np.array([self.seg_of[(a, b)] for a, b in itertools.pairwise(nodes) if (a, b) in self.seg_of])
        return seg, route


def spacing_study() -> None:
    """Accuracy against the spacing of the fixes kept in the HMM, on 1 Hz drives with seeds apart
    from the benchmark's (900+), 4 traces per set."""
    print("| map | σ | spacing (σ_z) | point accuracy | route mismatch |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for map_name, path in MAPS.items():
        net = read_osm(path)
        for sigma in (5.0, 15.0):
            rng = np.random.default_rng(900 + int(10 + sigma))
            sims = [
                drive(net, random_route(net, rng, 2000, 8000), rng, 12.0, 1.0, sigma, 0.02) for _ in range(4)
            ]
            for spacing in (2.0, 3.0, 4.0, 5.0):
                params = MatchParams(radius_m=max(50.0, 3 * sigma + 20), min_spacing_sigmas=spacing)
                res = [match(net, s.trace, params) for s in sims]
                acc = np.mean(
                    [point_accuracy(net, r.seg, s.true_seg) for r, s in zip(res, sims, strict=True)]
                )
                mis = np.mean([route_mismatch(net, r.route, s.route) for r, s in zip(res, sims, strict=True)])
                print(f"| {map_name} | {sigma:g} m | {spacing:g} | {acc:.1%} | {mis:.3f} |", flush=True)


def smoothing_study() -> None:
    """Accuracy against the moving average the spacing rule measures on (``spacing_smooth``), on
    drives with seeds apart from the benchmark's and the spacing study's (700+), 6 traces per set."""
    print(
        "| map | interval | σ | smoothing (fixes each side) | spacing (σ_z) | point accuracy | route mismatch |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for map_name, path in MAPS.items():
        net = read_osm(path)
        for sigma, interval in itertools.product((5.0, 15.0), (1.0, 5.0)):
            rng = np.random.default_rng(700 + int(interval * 10 + sigma))
            sims = [
                drive(net, random_route(net, rng, 2000, 8000), rng, 12.0, interval, sigma, 0.02)
                for _ in range(6)
            ]
            for smooth, spacing in ((0, 5.0), (2, 5.0), (2, 3.0), (3, 4.0)):
                params = MatchParams(
                    radius_m=max(50.0, 3 * sigma + 20), spacing_smooth=smooth, min_spacing_sigmas=spacing
                )
                res = [match(net, s.trace, params) for s in sims]
                acc = np.mean(
                    [point_accuracy(net, r.seg, s.true_seg) for r, s in zip(res, sims, strict=True)]
                )
                mis = np.mean([route_mismatch(net, r.route, s.route) for r, s in zip(res, sims, strict=True)])
                print(
                    f"| {map_name} | {interval:g} s | {sigma:g} m | {smooth} | {spacing:g} | {acc:.1%} | {mis:.3f} |",
                    flush=True,
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--traces", type=int, default=3, help="traces per set and map")
    ap.add_argument("--no-leuven", action="store_true")
    ap.add_argument("--spacing-study", action="store_true", help="only the spacing study (see spacing_study)")
    ap.add_argument(
        "--smoothing-study", action="store_true", help="only the smoothing study (smoothing_study)"
    )
    args = ap.parse_args()
    if args.spacing_study:
        spacing_study()
        return
    if args.smoothing_study:
        smoothing_study()
        return
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    rows = []
    for map_name, path in MAPS.items():
        net = read_osm(path)
        match(
            net,
            drive(
                net, random_route(net, np.random.default_rng(0), 500, 1000), np.random.default_rng(0)
            ).trace,
        )  # warm indexes
        leuven = None if args.no_leuven else Leuven(net)
        for interval, sigma in SETS:
            rng = np.random.default_rng(100 + int(interval * 10 + sigma))
            sims = [
                drive(
                    net,
                    random_route(net, rng, 2000, 8000),
                    rng,
                    speed_mps=12.0,
                    interval_s=interval,
                    sigma_m=sigma,
                    outlier_rate=0.02,
                )
                for _ in range(args.traces)
            ]
            for name in ("curveguard", "leuvenmapmatching"):
                if name == "leuvenmapmatching" and leuven is None:
                    continue
                acc, mis, pts, secs = [], [], 0, 0.0
                for sim in sims:
                    t0 = time.perf_counter()
                    if name == "curveguard":
                        r = match(net, sim.trace, MatchParams(radius_m=max(50.0, 3 * sigma + 20)))
                        seg, route = r.seg, r.route
                    else:
                        seg, route = leuven.match(sim, sigma)  # type: ignore[union-attr]
                    secs += time.perf_counter() - t0
                    pts += len(sim.trace)
                    acc.append(point_accuracy(net, seg, sim.true_seg))
                    mis.append(route_mismatch(net, route, sim.route))
                rows.append({
                    "map": map_name, "interval_s": interval, "sigma_m": sigma, "matcher": name, "points": pts,
                    "point_accuracy": float(np.mean(acc)), "route_mismatch": float(np.mean(mis)), "points_per_s": pts / secs,
                })  # fmt: skip
                print(rows[-1], flush=True)
    path = write_result("matching", {"machine": machine(), "traces_per_set": args.traces, "rows": rows})
    print(f"\nmachine: {machine()}\n")
    print("| map | interval | σ | matcher | points | point accuracy | route mismatch | points/s |")
    print("| --- | ---: | ---: | --- | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(
            f"| {r['map']} | {r['interval_s']:g} s | {r['sigma_m']:g} m | {r['matcher']} | {r['points']} | "
            f"{r['point_accuracy']:.1%} | {r['route_mismatch']:.3f} | {r['points_per_s']:,.0f} |"
        )
    print(f"\nwritten to {path}")


if __name__ == "__main__":
    main()
