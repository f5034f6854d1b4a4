"""Road data quality and speed: curvature from OSM-like node chains (against the three-point
baseline), grade from a DEM, explicit speed limits on the real Monaco extract, and how fast and how
big the network build is.

    python benchmarks/bench_roads.py [--seeds 10]
    python benchmarks/bench_roads.py --node-noise [--seeds 20]
    python benchmarks/bench_roads.py --curvature [--seeds 10]   (the curvature table alone, no timings)

``--node-noise``: the map nodes' noise read from the chains themselves (``node_jitter_m``) on
country roads drawn with known noise, by the simulator's mapper (a node every 6° of turning, 2–30 m
apart) and by the tests' OSM-like one (8°, 2–40 m, ± 30 %); what the smoothing it sets does to short
curves (< 60 m) and long ones, against the fixed 0.5 m of earlier versions; and what it reads on the
bundled real maps (IGN's Écrins, OpenStreetMap's Monaco), way by way, and how sharp their curves are read
against the circle through the nodes near each peak; and on roads of tight curves
(radius 30–150 m), each curve smoothed over at most a fifth of its curvature bump's width (the
default) against one smoothing length per curve (as before 2026-12-14). The default run's curvature
table has the latter beside it too.

Writes benchmarks/results/roads.json and prints Markdown tables (copied into BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.ndimage import maximum_filter1d
from scipy.spatial import cKDTree

from _common import machine, write_result
from curveguard.params import Vehicle
from curveguard.road.curves import find_curves
from curveguard.road.elevation import bilinear, smoothed_grade
from curveguard.road.geometry import chord_length, curvature_three_point, node_jitter_m, smooth_centreline
from curveguard.road.maps import load_map
from curveguard.road.osm import read_osm
from curveguard.road.route import profile_along, way_chains
from curveguard.sim.mapfile import mapper_picks
from curveguard.sim.roads import Segment, centreline_xy, osm_like_nodes, random_road, road_from_segments

MONACO = Path(__file__).resolve().parents[1] / "tests" / "data" / "monaco.osm.pbf"
ECRINS = Path(__file__).resolve().parents[1] / "src" / "curveguard" / "data" / "ecrins" / "roads.geojson"

CASES = {
    "arc R 100 m": ([Segment(100), Segment(200, 1 / 100), Segment(100)], 30.0),
    "arc R 300 m, left": ([Segment(100), Segment(300, -1 / 300), Segment(100)], 30.0),
    "S-bend R 60 m": ([Segment(80), Segment(60, 1 / 60), Segment(60, -1 / 60), Segment(80)], 30.0),
    "hairpin R 25 m, left": ([Segment(100), Segment(np.pi * 25, -1 / 25), Segment(100)], 15.0),
    "hairpin R 15 m": ([Segment(100), Segment(np.pi * 15, 1 / 15), Segment(100)], 10.0),
}


def curvature_case(road, seed: int, jitter: float, bump_fraction: float = 0.2) -> dict:
    xn, yn, sn = osm_like_nodes(road, np.random.default_rng(seed), jitter_m=jitter)
    fit = smooth_centreline(xn, yn, ds_m=1.0, jitter_m=0.5, bump_fraction=bump_fraction)
    x, y, _ = centreline_xy(road.curvature, float(road.s_m[1] - road.s_m[0]))
    _, j = cKDTree(np.c_[x, y]).query(np.c_[fit.x_m, fit.y_m])
    truth = road.curvature[j]
    naive = curvature_three_point(xn, yn)
    naive_truth = np.interp(sn, road.s_m, road.curvature)
    kmax = np.abs(road.curvature).max()
    core = np.abs(truth) > 0.999 * kmax
    return {
        "rmse": float(np.sqrt(np.mean((fit.curvature - truth) ** 2))),
        "rmse_naive": float(np.sqrt(np.nanmean((naive - naive_truth) ** 2))),
        "radius_ratio": float(kmax / np.mean(np.abs(fit.curvature[core]))) if core.any() else float("nan"),
        "radius_ratio_naive": float(kmax / np.nanmedian(np.abs(naive[np.abs(naive_truth) > 0.999 * kmax])))
        if (np.abs(naive_truth) > 0.999 * kmax).any()
        else float("nan"),
        "length_ratio": float(fit.s_m[-1] / road.length_m),
        "nodes": int(xn.size),
    }


def curvature_table(seeds: int, jitter: float) -> list[dict]:
    rows = []
    roads = {name: road_from_segments(segs, ds_m=0.5, ramp_m=ramp) for name, (segs, ramp) in CASES.items()}
    roads["country road 3 km (random_road)"] = [random_road(3000, seed=s, ds_m=0.5) for s in range(seeds)]
    for name, road in roads.items():
        each = road if isinstance(road, list) else [road] * seeds
        row = _summary(name, [curvature_case(each[s], s, jitter) for s in range(seeds)], each[0].length_m)
        before = _summary(
            name, [curvature_case(each[s], s, jitter, np.inf) for s in range(seeds)], each[0].length_m
        )
        rows.append({**row, "rmse_one_length": before["rmse"], "radius_err_one_length": before["radius_err"]})
    return rows


def _summary(name: str, res: list[dict], length: float) -> dict:
    def med(key: str) -> float:
        return float(np.nanmedian([r[key] for r in res]))

    return {
        "case": name, "length_m": length, "nodes": med("nodes"), "rmse": med("rmse"), "rmse_naive": med("rmse_naive"),
        "radius_err": med("radius_ratio") - 1, "radius_err_naive": med("radius_ratio_naive") - 1,
        "length_err": med("length_ratio") - 1,
    }  # fmt: skip


def grade_case(seeds: int) -> dict:
    """A road over an analytic surface (5 % slope plus a 20 m hill) sampled as a 5 m DEM with 0.3 m
    noise; grade along the road against the surface's exact gradient."""
    rmses, naive = [], []
    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        road = random_road(2000, seed=seed, ds_m=1.0)
        x, y, _ = centreline_xy(road.curvature, 1.0)

        def z_of(xx, yy):
            return 0.05 * xx + 20 * np.exp(-((xx - 500) ** 2 + (yy - 200) ** 2) / 300.0**2)

        cell = 5.0
        xs = np.arange(x.min() - 50, x.max() + 50, cell)
        ys = np.arange(y.max() + 50, y.min() - 50, -cell)
        grid = z_of(xs[None, :], ys[:, None]) + rng.normal(0, 0.3, (ys.size, xs.size))
        col = (x - xs[0]) / cell
        row = (ys[0] - y) / cell
        z = bilinear(grid, row, col)
        _, grade = smoothed_grade(road.s_m, z, 3 * cell)
        eps = 0.01
        dz = (z_of(x + eps * np.gradient(x), y + eps * np.gradient(y)) - z_of(x, y)) / eps
        truth = dz / np.hypot(np.gradient(x), np.gradient(y))
        inner = slice(30, -30)
        rmses.append(np.sqrt(np.mean((grade[inner] - truth[inner]) ** 2)))
        naive.append(np.sqrt(np.mean((np.gradient(z, road.s_m)[inner] - truth[inner]) ** 2)))
    return {"grade_rmse": float(np.median(rmses)), "grade_rmse_unsmoothed": float(np.median(naive))}


def explicit_limits() -> dict:
    net = read_osm(MONACO)
    right = total = 0
    for wi, way in enumerate(net.ways):
        if way.limit_source != "explicit":
            continue
        segs = np.nonzero(net.seg_way == wi)[0]
        fwd = segs[net.seg_forward[segs]]
        segs = fwd if fwd.size else segs[::-1]
        nodes = np.r_[net.seg_from[segs][0], net.seg_to[segs]]
        if net.seg_length_m[segs].sum() < 3.0:
            continue
        route = profile_along(net, nodes)
        expected = way.limit_forward_kmh if net.seg_forward[segs[0]] else way.limit_backward_kmh
        total += 1
        right += bool(np.allclose(route.profile.speed_limit_mps * 3.6, expected))
    return {"explicit_ways": total, "explicit_right": right}


_FRESH_BUILD = (
    "import sys, time, pathlib; from curveguard.road.osm import read_osm\n"
    "def kb(key):\n"
    "    line = next(l for l in pathlib.Path('/proc/self/status').read_text().splitlines() if l.startswith(key))\n"
    "    return int(line.split()[1])\n"
    "before = kb('VmRSS'); t = time.perf_counter(); n = read_osm(sys.argv[1]); el = time.perf_counter() - t\n"
    "print(el, n.n_nodes, n.n_segments, before, kb('VmHWM'))"
)


def build_in_fresh_process(path: Path) -> dict:
    """Build the network of ``path`` in a fresh process: build time, size, and peak memory above the
    imported libraries (VmHWM at the end against VmRSS before the build, Linux /proc)."""
    out = subprocess.run(
        [sys.executable, "-c", _FRESH_BUILD, str(path)], capture_output=True, text=True, check=True
    )
    el, nodes, segs, before, peak = out.stdout.split()
    return {
        "build_s": float(el), "nodes": int(nodes), "segments": int(segs),
        "peak_mb": (int(peak) - int(before)) / 1024, "rss_total_mb": int(peak) / 1024,
    }  # fmt: skip


def build_speed(repeats: int) -> dict:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        net = read_osm(MONACO)
        times.append(time.perf_counter() - t0)
    size_mb = MONACO.stat().st_size / 1e6
    fresh = build_in_fresh_process(MONACO)
    median = statistics.median(times)
    return {
        "file_mb": size_mb, "build_median_s": median, "mb_per_s": size_mb / median, "nodes": net.n_nodes,
        "segments": net.n_segments, "ways": len(net.ways), "peak_rss_increase_mb": fresh["peak_mb"],
        "rss_total_mb": fresh["rss_total_mb"], "seconds_per_gb_extrapolated": 1000 / (size_mb / median),
    }  # fmt: skip


def write_grid_city(path: Path, n: int, spacing_m: float = 80.0, nodes_per_block: int = 4) -> None:
    """A synthetic city as an OSM file: an n × n grid of streets, every block edge drawn with
    ``nodes_per_block`` nodes (as OSM draws streets), residential ways with tags like real ones."""
    import osmium

    lat0, lon0 = 45.0, 7.0
    dlat = spacing_m / nodes_per_block / 111_320.0
    dlon = dlat / np.cos(np.radians(lat0))
    m = (n - 1) * nodes_per_block + 1  # nodes along a street
    w = osmium.SimpleWriter(str(path))
    node_id = lambda i, j: 1 + i * m + j  # noqa: E731
    for i in range(m):
        for j in range(m):
            if i % nodes_per_block == 0 or j % nodes_per_block == 0:
                w.add_node(
                    osmium.osm.mutable.Node(id=node_id(i, j), location=(lon0 + j * dlon, lat0 + i * dlat))
                )
    way = 1
    tags = {"highway": "residential", "maxspeed": "30", "name": "Street"}
    for i in range(0, m, nodes_per_block):
        w.add_way(osmium.osm.mutable.Way(id=way, nodes=[node_id(i, j) for j in range(m)], tags=tags))
        w.add_way(osmium.osm.mutable.Way(id=way + 1, nodes=[node_id(j, i) for j in range(m)], tags=tags))
        way += 2
    w.close()


def scaling(sizes: list[int]) -> list[dict]:
    """Build time and peak memory of the network for synthetic cities of growing size, each in a
    fresh process."""
    import tempfile

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            path = Path(tmp) / f"grid{n}.osm.pbf"
            write_grid_city(path, n)
            rows.append({"grid": n, "file_mb": path.stat().st_size / 1e6, **build_in_fresh_process(path)})
            r = rows[-1]
            print(f"| {n}×{n} | {r['nodes']:,} | {r['segments']:,} | {r['build_s']:.2f} | "
                  f"{r['nodes'] / r['build_s']:,.0f} | {r['peak_mb']:.0f} | {1024 * r['peak_mb'] / r['nodes']:.2f} |", flush=True)  # fmt: skip
    return rows


def drawn_nodes(road, mapper: str, jitter: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The nodes of ``road`` as the simulator's mapper (``sim``) or the OSM-like one (``osm``) draws
    them, with ``jitter`` metres of noise."""
    if mapper == "osm":
        xn, yn, _ = osm_like_nodes(road, rng, jitter_m=jitter)
        return xn, yn
    x, y, _ = centreline_xy(road.curvature, float(road.s_m[1] - road.s_m[0]))
    picks = mapper_picks(road.s_m, road.curvature)
    return x[picks] + rng.normal(0, jitter, len(picks)), y[picks] + rng.normal(0, jitter, len(picks))


def node_noise_case(mapper: str, jitter: float, seeds: int) -> dict:
    """Per setting: the estimated noise's median and range over ``seeds`` 4 km country roads; the
    peak curvature of the fit in each curve over the road's, short (< 60 m) and long curves, with the
    smoothing set for the estimate and for 0.5 m; the 99th percentile of |κ| on straights."""
    est: list[float] = []
    peaks: dict[str, dict[str, list[float]]] = {k: {"short": [], "long": []} for k in ("own", "fixed")}
    straight: dict[str, list[np.ndarray]] = {"own": [], "fixed": []}
    for seed in range(seeds):
        road = random_road(4000, seed=seed)
        xn, yn = drawn_nodes(road, mapper, jitter, np.random.default_rng(seed + 1000))
        est.append(float(node_jitter_m(xn, yn) or np.nan))
        x, y, _ = centreline_xy(road.curvature, 1.0)
        tree = cKDTree(np.c_[x, y])
        for key, kw in (("own", {}), ("fixed", {"jitter_m": 0.5})):
            fit = smooth_centreline(xn, yn, ds_m=1.0, **kw)
            _, j = tree.query(np.c_[fit.x_m, fit.y_m])
            along = np.full(road.s_m.size, np.nan)
            along[j] = np.abs(fit.curvature)
            for c in find_curves(road, Vehicle()):
                inside = (road.s_m >= c.start_m) & (road.s_m <= c.end_m)
                kind = "short" if c.end_m - c.start_m < 60 else "long"
                peaks[key][kind].append(float(np.nanmax(along[inside]) / abs(c.peak_curvature)))
            straight[key].append(np.abs(fit.curvature[np.abs(road.curvature[j]) < 1e-3]))
    row: dict = {"mapper": mapper, "jitter_m": jitter, "estimate_median_m": float(np.nanmedian(est)),
                 "estimate_range_m": [float(np.nanmin(est)), float(np.nanmax(est))]}  # fmt: skip
    for key in ("own", "fixed"):
        for kind in ("short", "long"):
            row[f"{kind}_{key}"] = [float(q) for q in np.percentile(peaks[key][kind], [10, 50, 90])]
            row[f"{kind}_curves"] = len(peaks[key][kind])
        row[f"straight_p99_{key}"] = float(np.percentile(np.concatenate(straight[key]), 99))
    return row


def tight_road(seed: int) -> Any:
    """A road of fourteen curves of radius 30–150 m and 20–90 m (before their 30 m transitions),
    between straights of 80–200 m: the curves that limit a motorcycle's speed most."""
    rng = np.random.default_rng(seed)
    segments = [Segment(150.0)]
    for _ in range(14):
        kappa = float(rng.choice([-1, 1])) / float(rng.uniform(30, 150))
        segments += [Segment(float(rng.uniform(20, 90)), kappa), Segment(float(rng.uniform(80, 200)))]
    return road_from_segments(segments, ds_m=1.0, width_m=3.5, ramp_m=30.0)


def tight_curves_case(mapper: str, jitter: float, seeds: int) -> dict:
    """Per setting, over ``seeds`` roads of :func:`tight_road`, each curve (short: < 70 m with its
    transitions) smoothed over at most a fifth of its bump's width (``bumps``, the default) and over
    one length per curve (``one``, as before 2026-12-14), read with 10 m of tolerance on where: its
    *peak* is the largest curvature of the fit within 10 m of the road's peak over that peak; its
    *over-read* the largest ratio, anywhere in the curve, of the fit's curvature to the road's
    largest within 10 m. Also the shares of peaks read flat (< 0.8) and sharp (> 1.25)."""
    keys = ("bumps", "one")
    peak: dict[str, dict[str, list[float]]] = {k: {"short": [], "long": []} for k in keys}
    over: dict[str, dict[str, list[float]]] = {k: {"short": [], "long": []} for k in keys}
    for seed in range(seeds):
        road = tight_road(seed)
        xn, yn = drawn_nodes(road, mapper, jitter, np.random.default_rng(seed + 1000))
        x, y, _ = centreline_xy(road.curvature, 1.0)
        tree = cKDTree(np.c_[x, y])
        envelope = maximum_filter1d(np.abs(road.curvature), size=21)  # the road's, ± 10 m
        curves = find_curves(road, Vehicle())
        for key, fraction in (("bumps", 0.2), ("one", np.inf)):
            fit = smooth_centreline(xn, yn, ds_m=1.0, bump_fraction=fraction)
            _, j = tree.query(np.c_[fit.x_m, fit.y_m])
            along = np.zeros(road.s_m.size)
            np.maximum.at(along, j, np.abs(fit.curvature))
            near = maximum_filter1d(along, size=21)
            for c in curves:
                inside = np.flatnonzero((road.s_m >= c.start_m) & (road.s_m <= c.end_m))
                kind = "short" if c.end_m - c.start_m < 70 else "long"
                top = inside[np.argmax(np.abs(road.curvature[inside]))]
                peak[key][kind].append(float(near[top] / abs(road.curvature[top])))
                over[key][kind].append(float(np.max(along[inside] / envelope[inside])))
    row: dict = {"mapper": mapper, "jitter_m": jitter}
    for key in keys:
        for kind in ("short", "long"):
            v = np.asarray(peak[key][kind])
            row[f"{kind}_{key}"] = [float(q) for q in np.percentile(v, [10, 50, 90])]
            row[f"{kind}_{key}_over"] = [float(q) for q in np.percentile(over[key][kind], [10, 50, 90])]
            row[f"{kind}_{key}_flat"] = float(np.mean(v < 0.8))
            row[f"{kind}_{key}_sharp"] = float(np.mean(v > 1.25))
            row[f"{kind}_curves"] = int(v.size)
    return row


def real_map_noise(path: Path, net: Any) -> dict:
    """The noise read from each way of a real map with enough nodes to tell (quartiles)."""
    est = []
    for chain in way_chains(net):
        if chain.size - 1 < 12:
            continue  # too short
        e = node_jitter_m(net.x_m[chain], net.y_m[chain])
        if e is not None:
            est.append(e)
    return {
        "map": path.name,
        "ways": len(est),
        "quartiles_m": [float(q) for q in np.percentile(est, [25, 50, 75])],
    }


def _circle_curvature(x: np.ndarray, y: np.ndarray) -> float:
    """The curvature, 1/m, of the least-squares circle through the points (Kåsa's algebraic fit)."""
    a = np.c_[2 * x, 2 * y, np.ones_like(x)]
    (cx, cy, c), *_ = np.linalg.lstsq(a, x**2 + y**2, rcond=None)
    return float(1.0 / np.sqrt(c + cx**2 + cy**2))


def real_map_curves(path: Path, net: Any) -> dict:
    """On a real map, which has no truth: each way's curves (|κ| > 1/150 1/m, 10 m or more from its
    ends) against the circle through its nodes within 8 m of the peak (12 m where fewer than four),
    the fit smoothed over at most a fifth of each bump's width (``bumps``, the default) and over one
    length per curve (``one``, as before 2026-12-14): the ratio of each fit's peak to the circle's."""
    ratios: dict[str, list[float]] = {"bumps": [], "one": []}
    for chain in way_chains(net):
        if chain.size < 6:
            continue
        x, y = net.x_m[chain], net.y_m[chain]
        t = chord_length(x, y)
        fit = smooth_centreline(x, y)
        before = smooth_centreline(x, y, bump_fraction=np.inf)
        k = np.abs(fit.curvature)
        edges = np.flatnonzero(np.diff(np.r_[0, (k > 1 / 150).astype(int), 0]))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            top = a + int(np.argmax(k[a:b]))
            s_top = float(fit.s_m[top])
            if s_top < 10.0 or s_top > t[-1] - 10.0:
                continue
            near = np.abs(t - s_top) <= 8.0
            if near.sum() < 4:
                near = np.abs(t - s_top) <= 12.0
            if near.sum() < 4:
                continue
            circle = _circle_curvature(x[near], y[near])
            ratios["bumps"].append(k[top] / circle)
            ratios["one"].append(float(np.abs(before.curvature[max(a - 10, 0) : b + 10]).max()) / circle)
    return {
        "map": path.name,
        "curves": len(ratios["bumps"]),
        **{key: [float(q) for q in np.percentile(v, [10, 50, 90])] for key, v in ratios.items()},
    }


def node_noise(seeds: int) -> None:
    rows = [node_noise_case(m, j, seeds) for m in ("sim", "osm") for j in (0.0, 0.1, 0.25, 0.5, 1.0)]
    tight = [tight_curves_case(m, j, seeds) for m in ("sim", "osm") for j in (0.1, 0.25, 0.5)]
    nets = {path: load_map(path) for path in (ECRINS, MONACO)}
    maps = [real_map_noise(path, net) for path, net in nets.items()]
    real = [real_map_curves(path, net) for path, net in nets.items()]
    path = write_result(
        "roads_node_noise",
        {
            "machine": machine(),
            "seeds": seeds,
            "rows": rows,
            "tight": tight,
            "maps": maps,
            "real_curves": real,
        },
    )
    print(f"machine: {machine()}\n")
    print("| mapper | node noise | read from the nodes (median, range) | short curves' peak, own · 0.5 m | "
          "long curves' peak, own · 0.5 m | straights' p99 abs(κ), own · 0.5 m |")  # fmt: skip
    print("| --- | ---: | ---: | ---: | ---: | ---: |")

    def q(v: list[float]) -> str:
        return f"{v[1]:.2f} ({v[0]:.2f}–{v[2]:.2f})"

    for r in rows:
        lo, hi = r["estimate_range_m"]
        print(
            f"| {r['mapper']} | {r['jitter_m']:.2f} m | {r['estimate_median_m']:.2f} ({lo:.2f}–{hi:.2f}) | "
            f"{q(r['short_own'])} · {q(r['short_fixed'])} | {q(r['long_own'])} · {q(r['long_fixed'])} | "
            f"{r['straight_p99_own']:.4f} · {r['straight_p99_fixed']:.4f} |"
        )
    print(
        f"\n({rows[0]['short_curves']} short and {rows[0]['long_curves']} long curves; peaks: median (10th–90th percentile))"
    )
    print(
        "\nTight curves (radius 30–150 m), each smoothed over at most a fifth of its bump's width · over "
        "one length (10 m of tolerance on where):\n"
    )
    print(
        "| mapper | node noise | short curves' peak | read < 0.8 | read > 1.25 | short curves' over-read | "
        "long curves' peak | long curves' over-read |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in tight:
        print(
            f"| {r['mapper']} | {r['jitter_m']:.2f} m | {q(r['short_bumps'])} · {q(r['short_one'])} | "
            f"{r['short_bumps_flat']:.0%} · {r['short_one_flat']:.0%} | "
            f"{r['short_bumps_sharp']:.0%} · {r['short_one_sharp']:.0%} | "
            f"{q(r['short_bumps_over'])} · {q(r['short_one_over'])} | "
            f"{q(r['long_bumps'])} · {q(r['long_one'])} | {q(r['long_bumps_over'])} · {q(r['long_one_over'])} |"
        )
    print(f"\n({tight[0]['short_curves']} short and {tight[0]['long_curves']} long tight curves)")
    for m in maps:
        a, b, c = m["quartiles_m"]
        print(f"{m['map']}: {m['ways']} ways, node noise read {b:.2f} m (quartiles {a:.2f}–{c:.2f})")
    print("\nReal maps' curves, peak over the circle through the nodes near it (bumps · one length):")
    for m in real:
        print(f"{m['map']}: {m['curves']} curves, {q(m['bumps'])} · {q(m['one'])}")
    print(f"\nwritten to {path}")


def smoothing_time(repeats: int = 5) -> str:
    """How long smoothing a 4 km country road's nodes (0.25 m of noise) takes, each curve smoothed over
    at most a fifth of its bump's width against one length per curve: medians of ``repeats``."""
    road = random_road(4000, seed=0)
    xn, yn = drawn_nodes(road, "sim", 0.25, np.random.default_rng(1))
    out = []
    for fraction in (0.2, np.inf):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            smooth_centreline(xn, yn, bump_fraction=fraction)
            times.append(time.perf_counter() - t0)
        out.append(1000 * statistics.median(times))
    return f"smoothing a 4 km road ({xn.size} nodes): {out[0]:.0f} ms, one length per curve {out[1]:.0f} ms (ratio {out[0] / out[1]:.2f})"


def print_curvature(rows: list[dict]) -> None:
    print(
        "| case | nodes | curvature RMSE, spline (1/m) | RMSE, three-point (1/m) | radius error, spline | radius error, three-point | length error | RMSE · radius error, one smoothing length per curve |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(
            f"| {r['case']} | {r['nodes']:.0f} | {r['rmse']:.4f} | {r['rmse_naive']:.4f} | "
            f"{r['radius_err']:+.1%} | {r['radius_err_naive']:+.1%} | {r['length_err']:+.2%} | "
            f"{r['rmse_one_length']:.4f} · {r['radius_err_one_length']:+.1%} |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--scaling", action="store_true", help="only the build-scaling study on synthetic cities")
    ap.add_argument("--node-noise", action="store_true", help="only the node-noise study")
    ap.add_argument("--curvature", action="store_true", help="only the curvature table (no timings)")
    args = ap.parse_args()
    if args.node_noise:
        node_noise(args.seeds)
        return
    if args.curvature:
        print_curvature(curvature_table(args.seeds, jitter=0.5))
        print(smoothing_time())
        return
    if args.scaling:
        print("| grid | nodes | segments | build (s) | nodes/s | peak memory (MB) | KB per node |")
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        write_result("roads_scaling", {"machine": machine(), "rows": scaling([50, 100, 200, 300])})
        return
    rows = curvature_table(args.seeds, jitter=0.5)
    grade = grade_case(min(args.seeds, 5))
    limits = explicit_limits()
    build = build_speed(5)
    result = {"machine": machine(), "curvature": rows, "grade": grade, "limits": limits, "build": build}
    path = write_result("roads", result)
    print(f"machine: {result['machine']}\n")
    print_curvature(rows)
    print(
        f"\ngrade RMSE: smoothed {grade['grade_rmse']:.4f}, unsmoothed {grade['grade_rmse_unsmoothed']:.4f}"
    )
    print(f"explicit limits right on Monaco: {limits['explicit_right']}/{limits['explicit_ways']}")
    print(f"\nbuild: {json.dumps(build)}")
    print(f"\nwritten to {path}")


if __name__ == "__main__":
    main()
