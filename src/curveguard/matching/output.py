"""Files of a match (DESIGN §5): per trace ``<stem>.csv`` (one row per fix:
``point_index,way_id,from_node,to_node,lat,lon``, empty where a fix is unmatched), ``<stem>.route.csv``
(``way_id,from_node,to_node`` in travel order) and ``<stem>.geojson`` (fixes, matched positions and
the route, for viewing). All written atomically."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from curveguard._io import atomic_open
from curveguard.matching.hmm import MatchParams
from curveguard.matching.matcher import MatchResult, match
from curveguard.road.network import RoadNetwork
from curveguard.sources.gps import GpsTrace, clean, read_gps


def write_match(net: RoadNetwork, gps_path: Path, out_dir: Path, params: MatchParams) -> tuple[int, int, str]:
    """Read, clean, match and write one trace; returns (fixes kept, fixes matched, clean-up summary)."""
    trace, report = clean(read_gps(gps_path))
    result = match(net, trace, params)
    stem = gps_path.stem
    out_dir.mkdir(parents=True, exist_ok=True)
    with atomic_open(out_dir / f"{stem}.csv") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["point_index", "way_id", "from_node", "to_node", "lat", "lon"])
        for i, seg in enumerate(result.seg):
            if seg < 0:
                w.writerow([i, "", "", "", "", ""])
                continue
            way = net.ways[int(net.seg_way[seg])]
            w.writerow([i, way.way_id, int(net.node_id[net.seg_from[seg]]), int(net.node_id[net.seg_to[seg]]),
                        f"{result.lat[i]:.7f}", f"{result.lon[i]:.7f}"])  # fmt: skip
    with atomic_open(out_dir / f"{stem}.route.csv") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["way_id", "from_node", "to_node"])
        for seg in result.route:
            w.writerow([net.ways[int(net.seg_way[seg])].way_id, int(net.node_id[net.seg_from[seg]]),
                        int(net.node_id[net.seg_to[seg]])])  # fmt: skip
    with atomic_open(out_dir / f"{stem}.geojson") as fh:
        json.dump(geojson(net, trace, result), fh)
    return len(trace), int(result.matched.sum()), report.summary()


def _feature(kind: str, geometry: dict[str, object], **props: object) -> dict[str, object]:
    return {"type": "Feature", "properties": {"kind": kind, **props}, "geometry": geometry}


def _point(lon: float, lat: float) -> dict[str, object]:
    return {"type": "Point", "coordinates": [float(lon), float(lat)]}


def geojson(net: RoadNetwork, trace: GpsTrace, result: MatchResult) -> dict[str, object]:
    """Fixes (points), matched positions (points) and the route (a line) as a FeatureCollection."""
    features: list[dict[str, object]] = []
    for i in range(len(trace)):
        features.append(
            _feature("fix", _point(trace.lon[i], trace.lat[i]), index=i, time_s=float(trace.time_s[i]))
        )
        if result.seg[i] >= 0:
            features.append(_feature("matched", _point(result.lon[i], result.lat[i]), index=i))
    if result.route.size:
        nodes = np.r_[net.seg_from[result.route[:1]], net.seg_to[result.route]]
        line: dict[str, object] = {
            "type": "LineString",
            "coordinates": [[float(net.lon[n]), float(net.lat[n])] for n in nodes],
        }
        features.append(_feature("route", line))
    return {"type": "FeatureCollection", "features": features}
