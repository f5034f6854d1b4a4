"""Files of a match (DESIGN §5): per trace ``<stem>.csv`` (one row per fix of the file:
``point_index,way_id,from_node,to_node,lat,lon``, empty where a fix is unmatched or was dropped as
unusable), ``<stem>.route.csv``
(``way_id,from_node,to_node`` in travel order) and ``<stem>.geojson`` (fixes, matched positions and
the route, for viewing); for a run over several traces, ``summary.csv``
(``trace,status,fixes,matched,message``: one row per trace). All written atomically."""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from curveguard._io import atomic_open
from curveguard.matching.hmm import MatchParams
from curveguard.matching.matcher import MatchResult, match
from curveguard.road.network import RoadNetwork
from curveguard.sources.gps import GpsTrace, clean, read_gps

MATCH_SUFFIXES = (".csv", ".route.csv", ".geojson")
"""The files of one trace's match: ``<name>`` + each suffix."""


def output_names(gps_paths: list[Path]) -> list[str]:
    """The output name of each trace: its stem, or its whole file name where two traces share a
    stem (``ride.gpx`` and ``ride.csv`` give ``ride.gpx`` and ``ride.csv``, so ``ride.gpx.csv`` …)."""
    stems = [p.stem for p in gps_paths]
    return [p.stem if stems.count(p.stem) == 1 else p.name for p in gps_paths]


def write_match(
    net: RoadNetwork, gps_path: Path, targets: tuple[Path, Path, Path], params: MatchParams
) -> tuple[int, int, str]:
    """Read, clean, match and write one trace to ``targets`` (the fixes', the route's and the
    GeoJSON's paths); returns (fixes kept, fixes matched, clean-up summary). ``point_index`` counts
    the file's fixes: a fix the clean-up dropped has a row of its own, empty like an unmatched one."""
    trace, report = clean(read_gps(gps_path))
    result = match(net, trace, params)
    row_of = np.full(report.n_in, -1, dtype=np.int64)
    row_of[report.kept] = np.arange(report.kept.size)
    seg_of = np.where(row_of >= 0, result.seg[np.maximum(row_of, 0)], -1)
    link = _segment_text(net, np.unique(seg_of[seg_of >= 0]))
    lines = ["point_index,way_id,from_node,to_node,lat,lon"]
    for k, seg in enumerate(seg_of.tolist()):
        i = row_of[k]
        lines.append(f"{k},{link[seg]},{result.lat[i]:.7f},{result.lon[i]:.7f}" if seg >= 0 else f"{k},,,,,")
    with atomic_open(targets[0]) as fh:
        fh.write("\n".join(lines) + "\n")
    link = _segment_text(net, np.unique(result.route))
    with atomic_open(targets[1]) as fh:
        fh.write("\n".join(["way_id,from_node,to_node", *(link[s] for s in result.route.tolist())]) + "\n")
    with atomic_open(targets[2]) as fh:  # one write of text made at once
        fh.write(geojson_text(net, trace, result, report.kept))
    return len(trace), int(result.matched.sum()), report.summary()


@dataclass(frozen=True)
class MatchOutcome:
    """How one trace of a match run went: a row of ``summary.csv``."""

    trace: str
    """The GPS file's name."""
    ok: bool
    """Whether it was matched and written (status ``ok``, else ``failed``)."""
    fixes: int | None = None
    """Fixes kept by the clean-up (:func:`write_match`); None where it failed."""
    matched: int | None = None
    """Of those, the fixes matched to a road; None where it failed."""
    message: str = ""
    """The clean-up summary where it was matched, the error where it failed."""


SUMMARY_COLUMNS = ("trace", "status", "fixes", "matched", "message")
"""The columns of ``summary.csv``."""


def write_match_summary(path: str | Path, outcomes: Iterable[MatchOutcome]) -> Path:
    """Write ``summary.csv`` (:data:`SUMMARY_COLUMNS`, one row per trace; fixes and matched empty
    where a trace failed) atomically; returns ``path``."""
    with atomic_open(path) as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(SUMMARY_COLUMNS)
        for o in outcomes:
            counts = ("", "") if o.fixes is None or o.matched is None else (str(o.fixes), str(o.matched))
            w.writerow((o.trace, "ok" if o.ok else "failed", *counts, o.message))
    return Path(path)


def _segment_text(net: RoadNetwork, segs: np.ndarray) -> dict[int, str]:
    """``way_id,from_node,to_node`` of each of the segments ``segs``, as the CSV files spell it."""
    way_ids = [net.ways[w].way_id for w in net.seg_way[segs].tolist()]
    ends = zip(net.node_id[net.seg_from[segs]].tolist(), net.node_id[net.seg_to[segs]].tolist(), strict=True)
    return {seg: f"{w},{a},{b}" for seg, w, (a, b) in zip(segs.tolist(), way_ids, ends, strict=True)}


def _feature(kind: str, geometry: dict[str, object], **props: object) -> dict[str, object]:
    return {"type": "Feature", "properties": {"kind": kind, **props}, "geometry": geometry}


def _point(lon: float, lat: float) -> dict[str, object]:
    return {"type": "Point", "coordinates": [float(lon), float(lat)]}


def geojson(
    net: RoadNetwork, trace: GpsTrace, result: MatchResult, index: np.ndarray | None = None
) -> dict[str, object]:
    """Fixes (points), matched positions (points) and the route (a line) as a FeatureCollection;
    ``index``: each fix's index in its file (default: its place in ``trace``)."""
    features: list[dict[str, object]] = []
    index = np.arange(len(trace)) if index is None else index
    for i in range(len(trace)):
        k = int(index[i])
        features.append(
            _feature("fix", _point(trace.lon[i], trace.lat[i]), index=k, time_s=float(trace.time_s[i]))
        )
        if result.seg[i] >= 0:
            features.append(_feature("matched", _point(result.lon[i], result.lat[i]), index=k))
    if result.route.size:
        nodes = np.r_[net.seg_from[result.route[:1]], net.seg_to[result.route]]
        line: dict[str, object] = {
            "type": "LineString",
            "coordinates": [[float(net.lon[n]), float(net.lat[n])] for n in nodes],
        }
        features.append(_feature("route", line))
    return {"type": "FeatureCollection", "features": features}


def geojson_text(
    net: RoadNetwork, trace: GpsTrace, result: MatchResult, index: np.ndarray | None = None
) -> str:
    """:func:`geojson` as the text ``json.dumps`` gives it, written feature by feature from templates
    (the numbers by ``float.__repr__`` and ``int.__repr__``, as the encoder writes them): the dicts
    of a long trace cost more to build and encode than the matching of it. A trace or match with a
    number that is not finite goes through the encoder itself (``NaN``); the route's map coordinates
    are not checked (a map read by ``load_map`` has finite ones).

    """
    index = np.arange(len(trace)) if index is None else index
    values = [trace.lon, trace.lat, trace.time_s, result.lon[result.seg >= 0], result.lat[result.seg >= 0]]
    if not all(np.isfinite(v).all() for v in values):
        return json.dumps(geojson(net, trace, result, index))
    fix = ('{"type": "Feature", "properties": {"kind": "fix", "index": %d, "time_s": %r}, '
           '"geometry": {"type": "Point", "coordinates": [%r, %r]}}')  # fmt: skip
    matched = ('{"type": "Feature", "properties": {"kind": "matched", "index": %d}, '
               '"geometry": {"type": "Point", "coordinates": [%r, %r]}}')  # fmt: skip
    parts: list[str] = []
    rows = zip(index.tolist(), trace.time_s.tolist(), trace.lon.tolist(), trace.lat.tolist(),
               result.seg.tolist(), result.lon.tolist(), result.lat.tolist(), strict=True)  # fmt: skip
    for k, t, lon, lat, seg, mlon, mlat in rows:
        parts.append(fix % (k, t, lon, lat))
        if seg >= 0:
            parts.append(matched % (k, mlon, mlat))
    if result.route.size:
        nodes = np.r_[net.seg_from[result.route[:1]], net.seg_to[result.route]]
        coords = ", ".join(
            f"[{lon!r}, {lat!r}]"
            for lon, lat in zip(net.lon[nodes].tolist(), net.lat[nodes].tolist(), strict=True)
        )
        parts.append('{"type": "Feature", "properties": {"kind": "route"}, '
                     f'"geometry": {{"type": "LineString", "coordinates": [{coords}]}}}}')  # fmt: skip
    return '{"type": "FeatureCollection", "features": [' + ", ".join(parts) + "]}"
