"""OSM XML for simulated roads, so that a simulated ride can be analysed like a real one (with a map).

Written by hand: the format is a few lines of XML, and pyosmium's writer would need every object
built through its own classes for no gain here.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from curveguard._io import atomic_open


def write_osm_xml(
    path: str | Path,
    ways: list[tuple[dict[str, str], list[int]]],
    nodes: dict[int, tuple[float, float]],
    generator: str = "curveguard",
) -> Path:
    """Write an OSM XML file atomically: ``nodes`` maps id → (lon, lat); each way is (tags, node ids)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', f'<osm version="0.6" generator="{generator}">']
    for nid, (lon, lat) in nodes.items():
        lines.append(f'  <node id="{nid}" version="1" lat="{lat:.8f}" lon="{lon:.8f}"/>')
    for wid, (tags, refs) in enumerate(ways, start=1):
        lines.append(f'  <way id="{wid}" version="1">')
        lines += [f'    <nd ref="{r}"/>' for r in refs]
        lines += [f"    <tag k={quoteattr(k)} v={quoteattr(v)}/>" for k, v in tags.items()]
        lines.append("  </way>")
    lines.append("</osm>")
    with atomic_open(path) as fh:
        fh.write("\n".join(lines) + "\n")
    return Path(path)


def mapper_picks(
    s_m: NDArray[np.float64], curvature: NDArray[np.float64], degrees_per_node: float = 6.0
) -> list[int]:
    """Indices of the stations ``s_m`` (m) where a mapper puts a node: one every ``degrees_per_node``
    of turning at the curvature (1/m) there, 2–30 m apart, and the two ends.

    >>> s = np.arange(0.0, 101.0)
    >>> mapper_picks(s, np.zeros(101))  # a straight: every 30 m
    [0, 30, 60, 90, 100]
    """
    radius = 1.0 / np.maximum(np.abs(curvature), 1e-9)
    spacing = np.clip(np.radians(degrees_per_node) * radius, 2.0, 30.0)
    picks = [0]
    while True:
        nxt = int(np.searchsorted(s_m, s_m[picks[-1]] + spacing[picks[-1]]))
        if nxt >= s_m.size - 1:
            break
        picks.append(nxt)
    picks.append(s_m.size - 1)
    return picks


def road_osm(
    path: str | Path,
    lon: NDArray[np.float64],
    lat: NDArray[np.float64],
    s_m: NDArray[np.float64],
    curvature: NDArray[np.float64],
    speed_limit_mps: NDArray[np.float64],
    lane_width_m: float,
    degrees_per_node: float = 6.0,
    jitter_m: float = 0.0,
    rng: np.random.Generator | None = None,
) -> Path:
    """A two-way road as a mapper would draw it: a node every ``degrees_per_node`` of turning (2–30 m
    apart), each displaced by Gaussian noise of ``jitter_m`` metres (drawn from ``rng``), a new way
    wherever the speed limit changes (``maxspeed`` in km/h), ``highway=secondary``, ``lanes=2`` and
    ``width`` = two lanes."""
    picks = mapper_picks(s_m, curvature, degrees_per_node)
    lon, lat = np.array(lon[picks], dtype=np.float64), np.array(lat[picks], dtype=np.float64)
    if jitter_m > 0:
        rng = rng if rng is not None else np.random.default_rng()
        metres_per_deg = 6_371_000.0 * np.pi / 180.0
        lat += rng.normal(0.0, jitter_m, lat.size) / metres_per_deg
        lon += rng.normal(0.0, jitter_m, lon.size) / (metres_per_deg * np.cos(np.radians(lat)))
    kmh = np.round(speed_limit_mps[picks] * 3.6).astype(int)
    nodes = {k + 1: (float(lon[k]), float(lat[k])) for k in range(len(picks))}
    ways: list[tuple[dict[str, str], list[int]]] = []
    start = 0
    for k in range(1, len(picks)):
        if k == len(picks) - 1 or kmh[k] != kmh[start]:
            tags = {
                "highway": "secondary",
                "maxspeed": str(int(kmh[start])),
                "lanes": "2",
                "width": f"{2 * lane_width_m:.2f}",
                "name": "Simulated road",
            }
            ways.append((tags, list(range(start + 1, k + 2))))
            start = k
    return write_osm_xml(path, ways, nodes, generator="curveguard-sim")
