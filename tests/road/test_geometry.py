"""Curvature from OSM-like node chains against roads of known geometry."""

import numpy as np
import pytest
from scipy.ndimage import maximum_filter1d
from scipy.spatial import cKDTree

from curveguard.errors import RoadProfileError
from curveguard.params import Vehicle
from curveguard.road.curves import find_curves
from curveguard.road.geometry import (
    JITTER_RANGE_M,
    curvature_three_point,
    drop_close_nodes,
    node_jitter_m,
    smooth_centreline,
)
from curveguard.sim.mapfile import mapper_picks
from curveguard.sim.roads import Segment, centreline_xy, osm_like_nodes, random_road, road_from_segments


def fitted_against_truth(road, seed, jitter=0.5):
    """Fit the nodes a mapper would draw; return the fit and the true curvature at its points."""
    xn, yn, sn = osm_like_nodes(road, np.random.default_rng(seed), jitter_m=jitter)
    fit = smooth_centreline(xn, yn, ds_m=1.0, jitter_m=0.5)
    x, y, _ = centreline_xy(road.curvature, float(road.s_m[1] - road.s_m[0]))
    _, j = cKDTree(np.c_[x, y]).query(np.c_[fit.x_m, fit.y_m])
    return fit, road.curvature[j], (xn, yn, sn)


def test_sign_follows_the_design():
    # clockwise (right-hand) arc: positive; counter-clockwise: negative
    t = np.linspace(0, np.pi / 2, 40)
    cw = smooth_centreline(100 * np.sin(t), 100 * np.cos(t), jitter_m=0.0)
    ccw = smooth_centreline(100 * np.sin(t), -100 * np.cos(t), jitter_m=0.0)
    mid = slice(20, -20)
    assert np.median(cw.curvature[mid]) == pytest.approx(0.01, rel=0.02)
    assert np.median(ccw.curvature[mid]) == pytest.approx(-0.01, rel=0.02)
    assert cw.s_m[-1] == pytest.approx(100 * np.pi / 2, rel=0.01)


@pytest.mark.parametrize(
    ("segments", "ramp"),
    [
        ([Segment(100), Segment(200, 1 / 100), Segment(100)], 30),
        ([Segment(100), Segment(300, -1 / 300), Segment(100)], 30),
        ([Segment(80), Segment(60, 1 / 60), Segment(60, -1 / 60), Segment(80)], 30),
    ],
)
def test_arcs_and_s_bends_beat_the_three_point_baseline(segments, ramp):
    road = road_from_segments(segments, ds_m=0.5, ramp_m=ramp)
    fit, truth, (xn, yn, sn) = fitted_against_truth(road, seed=1)
    rmse = np.sqrt(np.mean((fit.curvature - truth) ** 2))
    naive = curvature_three_point(xn, yn)
    rmse_naive = np.sqrt(np.nanmean((naive - np.interp(sn, road.s_m, road.curvature)) ** 2))
    assert rmse < 0.003
    assert rmse < rmse_naive
    assert fit.s_m[-1] == pytest.approx(road.length_m, rel=0.01)


def test_a_hairpin_comes_out_as_a_hairpin():
    road = road_from_segments([Segment(100), Segment(np.pi * 15, 1 / 15), Segment(100)], ds_m=0.5, ramp_m=10)
    radii = []
    for seed in range(5):
        fit, truth, _ = fitted_against_truth(road, seed)
        core = truth > 0.999 / 15
        radii.append(1 / np.mean(fit.curvature[core]))
        # the whole turn: the heading changes by 180°
        turn = np.unwrap(fit.heading_rad)[-1] - fit.heading_rad[0]
        assert turn == pytest.approx(-np.pi, abs=0.1)
    assert np.mean(radii) == pytest.approx(15.0, rel=0.15)


def test_country_roads_meet_the_curvature_target():
    errors = []
    for seed in range(3):
        road = random_road(2000, seed=seed, ds_m=0.5)
        fit, truth, _ = fitted_against_truth(road, seed)
        errors.append(np.sqrt(np.mean((fit.curvature - truth) ** 2)))
        assert fit.s_m[-1] == pytest.approx(road.length_m, rel=0.01)
    assert np.mean(errors) <= 0.002


def test_near_duplicate_nodes_invent_no_curve():
    # a straight road digitised with a node pair 0.2 m apart and a slight kink between them
    x = np.array([0, 30, 60, 60.2, 90, 120.0])
    y = np.array([0, 0, 0, 0.15, 0, 0.0])
    assert np.nanmax(np.abs(curvature_three_point(x, y))) > 0.03  # the baseline invents a 25 m curve
    fit = smooth_centreline(x, y, jitter_m=0.5)
    assert np.abs(fit.curvature).max() < 2e-3
    assert drop_close_nodes(x, y).tolist() == [0, 1, 2, 4, 5]


def test_too_short_or_broken_lines_are_refused():
    with pytest.raises(RoadProfileError, match="long"):
        smooth_centreline([0, 0.5], [0, 0])
    with pytest.raises(RoadProfileError, match="non-finite"):
        smooth_centreline([0, np.nan, 2], [0, 0, 0])


@pytest.mark.parametrize(("jitter", "rel"), [(0.1, 0.6), (0.25, 0.25), (0.5, 0.25), (1.0, 0.25)])
def test_node_jitter_is_read_from_the_chain(jitter, rel):
    # country roads drawn as a mapper draws them, with known noise: the median over roads within 25 %
    # (at 0.1 m the estimate runs high: within 60 %)
    roads = [(random_road(3000, seed=s), np.random.default_rng(s)) for s in range(5)]
    nodes = [osm_like_nodes(road, rng, jitter_m=jitter) for road, rng in roads]
    estimates = [node_jitter_m(xn, yn) for xn, yn, _ in nodes]
    assert np.median(estimates) == pytest.approx(jitter, rel=rel)


def test_exact_nodes_show_next_to_no_jitter():
    for seed in range(3):
        xn, yn, _ = osm_like_nodes(random_road(3000, seed=seed), np.random.default_rng(seed), jitter_m=0.0)
        assert node_jitter_m(xn, yn) < 0.15
        # the smoothing is set for the floor, not for the estimate
        assert smooth_centreline(xn, yn).jitter_m == JITTER_RANGE_M[0]


def test_a_short_curve_on_a_precise_map_keeps_its_curvature():
    # a 45 m curve of radius 75 m, nodes 10 m apart in it: one smoothing length for the chain spreads
    # it to three quarters of its curvature; smoothed over a fifth of its bump's width (the default),
    # it keeps it, whether smoothed for the nodes' own noise or for 0.5 m they do not have. On nodes
    # this sparse, a smoothing shorter than their spacing overshoots between them: up to 30 % over.
    road = road_from_segments([Segment(200), Segment(45, 1 / 75), Segment(200)], ds_m=0.5, ramp_m=10)
    own, assumed, one_length = [], [], []
    for seed in range(3):
        xn, yn, _ = osm_like_nodes(road, np.random.default_rng(seed), jitter_m=0.05)
        own.append(np.abs(smooth_centreline(xn, yn).curvature).max() * 75)
        assumed.append(np.abs(smooth_centreline(xn, yn, jitter_m=0.5).curvature).max() * 75)
        flat = smooth_centreline(xn, yn, jitter_m=0.5, bump_fraction=np.inf)
        one_length.append(np.abs(flat.curvature).max() * 75)
    assert max(one_length) < 0.8
    assert min(own) > 0.9 and max(own) < 1.3
    assert min(assumed) > 0.9 and max(assumed) < 1.3


def test_short_tight_curves_are_not_drawn_flat_by_node_noise():
    # sixteen country-road curves of 10–45 m (40–70 m with their 30 m transitions), radius 30–150 m,
    # their nodes drawn as a mapper draws them (one every 6° of turning) with 0.25 m of noise: the
    # peak curvature read in each against the road's. So short a curve has few nodes, and the
    # noise the shorter smoothing lets in bounds how far it may go: most, not all, of the loss is
    # made good
    rng = np.random.default_rng(8)
    segments = [Segment(150)]
    for _ in range(16):
        kappa = float(rng.choice([-1, 1])) / float(rng.uniform(30, 150))
        segments += [Segment(float(rng.uniform(10, 45)), kappa), Segment(float(rng.uniform(80, 200)))]
    road = road_from_segments(segments, ds_m=1.0, ramp_m=30)
    x, y, _ = centreline_xy(road.curvature, 1.0)
    picks = mapper_picks(road.s_m, road.curvature)
    noise = np.random.default_rng(9).normal(0.0, 0.25, (2, len(picks)))
    curves = find_curves(road, Vehicle())
    assert len(curves) == 16
    ratios = {}
    for name, fraction in (("bumps", 0.2), ("one length", np.inf)):
        fit = smooth_centreline(x[picks] + noise[0], y[picks] + noise[1], bump_fraction=fraction)
        fit_at = np.interp(road.s_m, fit.s_m, np.abs(fit.curvature))  # both start at the first node
        ratios[name] = np.array(
            [fit_at[(road.s_m >= c.start_m - 5) & (road.s_m <= c.end_m + 5)].max() for c in curves]
        ) / np.abs([c.peak_curvature for c in curves])
    assert np.median(ratios["one length"]) < 0.72
    assert np.median(ratios["bumps"]) > np.median(ratios["one length"]) + 0.1
    assert 0.75 < np.median(ratios["bumps"]) < 1.1
    assert np.percentile(ratios["bumps"], 75) < 1.25


def test_the_shorter_smoothing_in_curves_builds_no_sharp_curve_from_noise():
    # country roads drawn with 1 m of node noise, four times the bundled maps': nowhere does the
    # curvature read exceed the road's within 10 m by more than 0.006 1/m (a radius of 170 m)
    for seed in range(6):
        road = random_road(3000, seed=seed)
        x, y, _ = centreline_xy(road.curvature, 1.0)
        picks = mapper_picks(road.s_m, road.curvature)
        noise = np.random.default_rng(seed).normal(0.0, 1.0, (2, len(picks)))
        fit = smooth_centreline(x[picks] + noise[0], y[picks] + noise[1])
        _, j = cKDTree(np.c_[x, y]).query(np.c_[fit.x_m, fit.y_m])
        envelope = maximum_filter1d(np.abs(road.curvature), size=21)[j]
        assert np.max(np.abs(fit.curvature) - envelope) < 0.006


def test_a_chain_too_short_to_judge_is_smoothed_as_before():
    x = np.array([0.0, 30.0, 60.0, 90.0, 120.0, 150.0])
    assert node_jitter_m(x, np.zeros(6)) is None
    assert smooth_centreline(x, np.zeros(6)).jitter_m == 0.5


def test_a_chain_that_doubles_back_is_judged_without_a_warning():
    # out and back along the same nodes (a route turning on a dead end): neighbours coincide
    x = np.r_[np.arange(0.0, 200.0, 10.0), np.arange(190.0, -10.0, -10.0)[1:]]
    y = np.r_[np.zeros(20), np.full(19, 0.0)]
    assert node_jitter_m(x, y) is not None
