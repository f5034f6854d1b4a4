"""`RoadNetwork`: the drivable roads of a map as a directed graph of node-to-node segments.

Every OSM node of a drivable way is a graph node (OSM ids kept); every pair of consecutive nodes of a
way is a segment, once per allowed direction of travel. Segments carry their way, so each keeps the
way's attributes (class, name, ref, speed limit per direction, lane width, incline). Positions are in
a local azimuthal equidistant projection centred on the map (pyproj), in metres, where lengths and
curvature are true to well under 0.1 % across a region.

Queries: nearest segment of a point (shapely STRtree), shortest paths (scipy.sparse.csgraph
Dijkstra). The network is built by the readers in ``osm.py`` (and ``gis.py``) and holds no I/O.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pyproj
import shapely
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from curveguard.errors import InputError, NoRouteError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def local_projection(lon0: float, lat0: float) -> pyproj.Transformer:
    """A WGS84 → local azimuthal equidistant (metres) transformer centred at (lon0, lat0)."""
    crs = pyproj.CRS.from_proj4(f"+proj=aeqd +lat_0={lat0:.7f} +lon_0={lon0:.7f} +datum=WGS84 +units=m")
    return pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True)


@dataclass(frozen=True)
class Way:
    """A drivable way and the attributes the road profile needs."""

    way_id: int
    highway: str
    name: str = ""
    ref: str = ""
    oneway: int = 0
    """+1 travel only along the node order, −1 only against it, 0 both."""
    limit_forward_kmh: float = 50.0
    limit_backward_kmh: float = 50.0
    limit_source: str = "default"
    advisory_kmh: float | None = None
    lane_width_m: float = 3.0
    lane_width_source: str = "default"
    incline: float | None = None
    """Grade along the node order (rise over run) from OSM ``incline``, if tagged with a number."""
    country: str | None = None


@dataclass(frozen=True, eq=False)
class RoadNetwork:
    """Nodes, directed segments and ways of a road map."""

    node_id: IntArray
    """OSM node id of each node."""
    lon: FloatArray
    lat: FloatArray
    x_m: FloatArray
    """Position in the network's local projection, m (east)."""
    y_m: FloatArray
    """Position in the network's local projection, m (north)."""
    seg_from: IntArray
    """Start node (index) of each directed segment."""
    seg_to: IntArray
    seg_way: IntArray
    """Way (index into ``ways``) of each segment."""
    seg_forward: NDArray[np.bool_]
    """Whether the segment runs along its way's node order."""
    ways: tuple[Way, ...]
    origin_lonlat: tuple[float, float]
    country: str | None = None
    """The map's main country (ISO 3166-1 alpha-2), if known."""

    def __post_init__(self) -> None:
        if self.seg_from.size == 0:
            raise InputError("the map has no drivable roads")

    # -- construction ------------------------------------------------------------------------------

    @classmethod
    def from_ways(
        cls,
        chains: list[tuple[Way, IntArray]],
        node_ids: IntArray,
        node_lon: FloatArray,
        node_lat: FloatArray,
        country: str | None = None,
    ) -> RoadNetwork:
        """Build from ways and their node-id chains; ``node_ids``/``node_lon``/``node_lat`` give the
        nodes' positions (repeats allowed: a node shared by two ways may be listed twice)."""
        chains = [(w, np.asarray(c, dtype=np.int64)) for w, c in chains if len(c) >= 2]
        if not chains:
            raise InputError("the map has no drivable roads")
        known, first = np.unique(np.asarray(node_ids, dtype=np.int64), return_index=True)
        ids = np.unique(np.concatenate([c for _, c in chains]))
        pos = np.searchsorted(known, ids)
        found = (pos < known.size) & (known[np.minimum(pos, known.size - 1)] == ids)
        if not found.all():
            missing = ids[~found]
            raise InputError(
                f"the map references {missing.size} node(s) without a position, e.g. {missing[0]}"
            )
        lon = np.asarray(node_lon, dtype=np.float64)[first[pos]]
        lat = np.asarray(node_lat, dtype=np.float64)[first[pos]]
        lon0, lat0 = float(np.median(lon)), float(np.median(lat))
        x, y = local_projection(lon0, lat0).transform(lon, lat)
        seg_from, seg_to, seg_way, seg_fwd = [], [], [], []
        ways = []
        for wi, (way, chain) in enumerate(chains):
            idx = np.searchsorted(ids, chain)
            ways.append(way)
            a, b = idx[:-1], idx[1:]
            keep = a != b
            a, b = a[keep], b[keep]
            for allowed, start, end, along in ((way.oneway >= 0, a, b, True), (way.oneway <= 0, b, a, False)):
                if allowed:
                    seg_from.append(start)
                    seg_to.append(end)
                    seg_way.append(np.full(a.size, wi))
                    seg_fwd.append(np.full(a.size, along))
        return cls(
            node_id=ids,
            lon=lon,
            lat=lat,
            x_m=np.asarray(x, dtype=np.float64),
            y_m=np.asarray(y, dtype=np.float64),
            seg_from=np.concatenate(seg_from).astype(np.int64),
            seg_to=np.concatenate(seg_to).astype(np.int64),
            seg_way=np.concatenate(seg_way).astype(np.int64),
            seg_forward=np.concatenate(seg_fwd),
            ways=tuple(ways),
            origin_lonlat=(lon0, lat0),
            country=country,
        )  # fmt: skip

    # -- geometry ------------------------------------------------------------------------------------

    @property
    def n_nodes(self) -> int:
        return int(self.node_id.size)

    @property
    def n_segments(self) -> int:
        return int(self.seg_from.size)

    @functools.cached_property
    def projection(self) -> pyproj.Transformer:
        return local_projection(*self.origin_lonlat)

    def to_xy(self, lon: np.ndarray, lat: np.ndarray) -> tuple[FloatArray, FloatArray]:
        x, y = self.projection.transform(np.asarray(lon, dtype=np.float64), np.asarray(lat, dtype=np.float64))
        return np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)

    def to_lonlat(self, x: np.ndarray, y: np.ndarray) -> tuple[FloatArray, FloatArray]:
        lon, lat = self.projection.transform(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64), direction="INVERSE"
        )
        return np.asarray(lon, dtype=np.float64), np.asarray(lat, dtype=np.float64)

    @functools.cached_property
    def seg_length_m(self) -> FloatArray:
        return np.hypot(
            self.x_m[self.seg_to] - self.x_m[self.seg_from], self.y_m[self.seg_to] - self.y_m[self.seg_from]
        )

    def seg_heading_rad(self, seg: IntArray) -> FloatArray:
        """Direction of travel along segments, rad, counter-clockwise from east."""
        dx = self.x_m[self.seg_to[seg]] - self.x_m[self.seg_from[seg]]
        dy = self.y_m[self.seg_to[seg]] - self.y_m[self.seg_from[seg]]
        return np.asarray(np.arctan2(dy, dx), dtype=np.float64)

    @functools.cached_property
    def _segment_lines(self) -> np.ndarray:
        starts = np.c_[self.x_m[self.seg_from], self.y_m[self.seg_from]]
        ends = np.c_[self.x_m[self.seg_to], self.y_m[self.seg_to]]
        return shapely.linestrings(np.stack([starts, ends], axis=1))

    @functools.cached_property
    def segment_tree(self) -> shapely.STRtree:
        """Spatial index of the segments (tree index = segment index), in the local projection."""
        return shapely.STRtree(self._segment_lines)

    def nearest_segments(self, x: np.ndarray, y: np.ndarray) -> tuple[IntArray, FloatArray]:
        """The nearest segment to each point (x, y), m, and its distance, m (vectorised)."""
        pts = shapely.points(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        (i_pt, i_seg), dist = self.segment_tree.query_nearest(pts, return_distance=True, all_matches=False)
        out_seg = np.empty(len(pts), dtype=np.int64)
        out_dist = np.empty(len(pts))
        out_seg[i_pt], out_dist[i_pt] = i_seg, dist
        return out_seg, out_dist

    def segments_within(self, x: float, y: float, radius_m: float) -> IntArray:
        """Segments within ``radius_m`` of the point (x, y)."""
        return self.segments_near(np.array([x]), np.array([y]), radius_m)[1]

    def segments_near(self, x: np.ndarray, y: np.ndarray, radius_m: float) -> tuple[IntArray, IntArray]:
        """All (point index, segment) pairs within ``radius_m`` of the points (x, y) (vectorised)."""
        pts = shapely.points(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        pair = self.segment_tree.query(pts, predicate="dwithin", distance=radius_m)
        return pair[0].astype(np.int64), pair[1].astype(np.int64)

    # -- routing --------------------------------------------------------------------------------------

    @functools.cached_property
    def outgoing_segments(self) -> list[IntArray]:
        """For each node, the segments that leave it."""
        order = np.argsort(self.seg_from, kind="stable")
        bounds = np.searchsorted(self.seg_from[order], np.arange(self.n_nodes + 1))
        return [order[bounds[i] : bounds[i + 1]] for i in range(self.n_nodes)]

    @functools.cached_property
    def _pair_segment(self) -> dict[tuple[int, int], int]:
        """The segment joining each (from, to) node pair (the shortest where ways run in parallel)."""
        order = np.argsort(-self.seg_length_m)  # later (shorter) ones win
        return {(int(self.seg_from[i]), int(self.seg_to[i])): int(i) for i in order}

    @functools.cached_property
    def graph(self) -> csr_matrix:
        """Directed adjacency, n_nodes × n_nodes, weighted by segment length (m), for scipy.sparse.csgraph."""
        pairs = np.array(list(self._pair_segment.keys()), dtype=np.int64).reshape(-1, 2)
        segs = np.array(list(self._pair_segment.values()), dtype=np.int64)
        weights = np.maximum(self.seg_length_m[segs], 1e-3)  # zero would read as "no edge"
        return csr_matrix((weights, (pairs[:, 0], pairs[:, 1])), shape=(self.n_nodes, self.n_nodes))

    def shortest_path(self, source: int, target: int) -> IntArray:
        """Node indices of the shortest drivable path from ``source`` to ``target`` (node indices)."""
        if source == target:
            return np.array([source], dtype=np.int64)
        dist, pred = dijkstra(self.graph, directed=True, indices=source, return_predecessors=True)
        if not np.isfinite(dist[target]):
            raise NoRouteError(
                f"no drivable route from node {self.node_id[source]} to node {self.node_id[target]} "
                "(one-way streets or a disconnected map)"
            )
        path = [target]
        while path[-1] != source:
            path.append(int(pred[path[-1]]))
        return np.asarray(path[::-1], dtype=np.int64)

    def distances_within(
        self, sources: IntArray, targets: IntArray, limit_m: float | FloatArray, group: int = 64
    ) -> FloatArray:
        """Shortest-path distance, m, from node ``sources[k]`` to node ``targets[k]`` where it is at
        most ``limit_m`` (a scalar or one limit per pair), ``inf`` beyond (and where a limit is NaN
        or negative: no distance is within it).

        A bounded Dijkstra (scipy) from each distinct source, searched on the part of the graph within
        reach: a path no longer than L stays within L of its start, because a segment is no shorter
        than its chord. Sources are taken in groups, in the order the pairs first use them (along a
        trace, neighbours), each group on the nodes in its bounding box grown by its largest limit.
        The distances are the whole graph's; the cost grows with the reach, not with the map (a dense
        row per source over a city's 100,000 nodes is 0.8 MB).

        >>> net = RoadNetwork.from_ways([(Way(1, "primary"), np.array([1, 2, 3]))], np.array([1, 2, 3]),
        ...                             np.array([7.0, 7.001, 7.002]), np.array([45.0, 45.0, 45.0]))
        >>> net.distances_within(np.array([0, 0, 2, 1]), np.array([2, 0, 0, 2]), 200.0).round().tolist()
        [158.0, 0.0, 158.0, 79.0]
        >>> net.distances_within(np.array([0, 0]), np.array([2, 1]), np.array([150.0, 90.0])).round().tolist()
        [inf, 79.0]
        >>> nan_limits = np.array([np.nan, np.nan, 90.0])  # NaN: nothing within it
        >>> net.distances_within(np.array([0, 0, 1]), np.array([1, 0, 2]), nan_limits).round().tolist()
        [inf, inf, 79.0]
        """
        out = np.full(np.shape(sources), np.inf)
        limit = np.broadcast_to(np.asarray(limit_m, dtype=np.float64), out.shape)
        limit = np.where(np.isnan(limit), -np.inf, limit)  # NaN: nothing is within it
        out[(sources == targets) & (limit >= 0)] = 0.0
        for pairs, nodes, dist, row in self._searches(sources, targets, limit, group):
            col = np.minimum(np.searchsorted(nodes, targets[pairs]), nodes.size - 1)
            inside = nodes[col] == targets[pairs]
            out[pairs[inside]] = dist[row[inside], col[inside]]
        out[out > limit] = np.inf
        return out

    def _searches(
        self, sources: IntArray, targets: IntArray, limit: FloatArray, group: int
    ) -> Iterator[tuple[IntArray, IntArray, FloatArray, IntArray]]:
        """For each group of distinct sources: its pairs (indices), the nodes searched (sorted node
        indices), the bounded distances from each of its sources to those nodes, and each pair's row
        among them."""
        todo = np.nonzero(sources != targets)[0]
        if todo.size == 0:
            return
        uniq, first, inv = np.unique(sources[todo], return_index=True, return_inverse=True)
        order = np.argsort(first, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        pos = rank[inv]  # each pair's source, counted in order of first use
        local = np.full(self.n_nodes, -1, dtype=np.int32)  # node index → its index in a group's nodes
        by = np.argsort(pos // group, kind="stable")
        bounds = np.searchsorted(pos[by] // group, np.arange(-(-order.size // group) + 1))
        for g in range(bounds.size - 1):
            pairs = todo[by[bounds[g] : bounds[g + 1]]]
            src = uniq[order[g * group : (g + 1) * group]]
            reach = float(limit[pairs].max())
            if not reach >= 0:
                continue
            pad = reach * (1 + 1e-9) + 1e-6
            x, y = self.x_m[src], self.y_m[src]
            nodes = np.nonzero(
                (self.x_m >= x.min() - pad) & (self.x_m <= x.max() + pad)
                & (self.y_m >= y.min() - pad) & (self.y_m <= y.max() + pad)
            )[0]  # fmt: skip
            local[nodes] = np.arange(nodes.size, dtype=np.int32)
            dist = dijkstra(self._subgraph(nodes, local), directed=True, indices=local[src], limit=reach)
            local[nodes] = -1
            yield pairs, nodes, np.atleast_2d(dist), pos[by[bounds[g] : bounds[g + 1]]] - g * group

    def _subgraph(self, nodes: IntArray, local: NDArray[np.int32]) -> csr_matrix:
        """The graph among ``nodes`` (sorted), renumbered by ``local`` (−1 off the set); built from the
        CSR arrays directly, as scipy's double fancy index costs more than the search on a few
        hundred nodes."""
        g = self.graph
        lo, hi = g.indptr[nodes], g.indptr[nodes + 1]
        count = hi - lo
        at = np.repeat(lo - np.cumsum(count) + count, count) + np.arange(int(count.sum()))
        col = local[g.indices[at]]
        keep = col >= 0
        row = np.repeat(np.arange(nodes.size), count)[keep]
        indptr = np.searchsorted(row, np.arange(nodes.size + 1)).astype(np.int32)
        return csr_matrix((g.data[at][keep], col[keep], indptr), shape=(nodes.size, nodes.size))

    def path_segments(self, nodes: IntArray) -> IntArray:
        """The directed segment between each pair of consecutive nodes of a path."""
        best = self._pair_segment
        try:
            return np.array([best[(int(a), int(b))] for a, b in itertools.pairwise(nodes)], dtype=np.int64)
        except KeyError as exc:
            raise NoRouteError(f"nodes {exc.args[0]} are not joined by a drivable segment") from None
