"""Simulated routes and drives on a real network (the Monaco extract)."""

import numpy as np

from curveguard.road.osm import read_osm
from curveguard.sim.traces import random_route
from tests.conftest import DATA


def test_random_routes_are_connected_long_enough_and_never_turn_round() -> None:
    net = read_osm(DATA / "monaco.osm.pbf")
    graph = net.graph.tocsr()
    rng = np.random.default_rng(2)  # a seed whose routes turned round on spurs before the rule
    for _ in range(5):
        nodes = random_route(net, rng, 2000.0, 8000.0)
        steps = list(zip(nodes[:-1].tolist(), nodes[1:].tolist(), strict=True))
        assert all(graph[a, b] > 0 for a, b in steps)  # every step is a drivable segment
        assert 2000.0 <= sum(graph[a, b] for a, b in steps) <= 8000.0
        # no step straight back along the segment just ridden (out and back along a spur)
        assert all(nodes[k + 1] != nodes[k - 1] for k in range(1, nodes.size - 1))
