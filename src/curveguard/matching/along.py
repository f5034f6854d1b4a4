"""The road profile along a matched GPS trace: the route the matcher found, profiled as any route,
with the trace's own altitude for the grade where no DEM is given."""

from __future__ import annotations

import numpy as np

from curveguard.errors import MatchError
from curveguard.matching.hmm import MatchParams
from curveguard.matching.matcher import match
from curveguard.road.elevation import Dem
from curveguard.road.network import RoadNetwork
from curveguard.road.route import RouteProfile, profile_along
from curveguard.sources.gps import GpsTrace


def profile_along_trace(
    net: RoadNetwork,
    trace: GpsTrace,
    ds_m: float = 1.0,
    dem: Dem | None = None,
    params: MatchParams = MatchParams(),
    use_advisory: bool = False,
    jitter_m: float | None = None,
) -> tuple[RouteProfile, str]:
    """Match ``trace`` and profile its route; returns the profile and a note (which stretch was used
    where the match broke into several). ``jitter_m``: the map nodes' noise, m, as
    :func:`~curveguard.road.route.profile_along` takes it (None: read from the route's nodes)."""
    result = match(net, trace, params)
    route = result.route
    if route.size == 0:
        raise MatchError(f"{trace.source}: no fix could be matched to the map")
    # the route may jump between chains (gaps, fixes off the map): take the longest connected run
    joins = np.nonzero(net.seg_to[route[:-1]] != net.seg_from[route[1:]])[0] + 1
    runs = np.split(np.arange(route.size), joins)
    lengths = [float(net.seg_length_m[route[r]].sum()) for r in runs]
    best = runs[int(np.argmax(lengths))]
    segs = route[best]
    nodes = np.r_[net.seg_from[segs[:1]], net.seg_to[segs]]
    note = "" if len(runs) == 1 else f"the match broke into {len(runs)} pieces; profiled the longest"
    # altitude of the fixes on that run, at their distance along it
    start = float(np.concatenate([[0.0], np.cumsum(net.seg_length_m[route])])[best[0]])
    on = np.isin(result.seg, segs) & np.isfinite(trace.ele_m)
    gps = (result.s_along_m[on] - start, trace.ele_m[on]) if on.sum() >= 5 else None
    profile = profile_along(
        net, nodes, ds_m=ds_m, dem=dem, use_advisory=use_advisory, gps_elevation=gps, jitter_m=jitter_m
    )
    return profile, note
