"""Road geometry from node chains: arc length, resampling and signed curvature.

OSM stores a road as a chain of nodes: irregular (2–40 m apart, dense in curves), jittered (about
0.5 m), sometimes with near-duplicate nodes where ways meet. The curvature of such a chain must not
come from the circle through three raw nodes (:func:`curvature_three_point`, the baseline kept for
comparison): that estimate divides the jitter by the square of the node spacing, invents sharp
curves wherever two nodes lie close together, and has no value between nodes.

:func:`smooth_centreline` fits cubic smoothing splines x(t), y(t) over the chord length t of the
cleaned chain (Reinsch, "Smoothing by spline functions", Numer. Math. 10, 1967; computed with
scipy's ``make_smoothing_spline``), with penalty λ = h⁴/Δ for a target smoothing length ``h``
metres at the median node spacing Δ. By Silverman's equivalent kernel ("Spline smoothing: the
equivalent variable kernel method", Ann. Statist. 12, 1984) the local smoothing length is then
(λ·Δᵢ)^¼: short where mappers put nodes close together — in curves — and long on sparse straights.
``h`` follows from the jitter σ and the spacing so that the curvature's noise stays near 1e-3 1/m:
the noise of a second derivative smoothed over h scales as σ·√(Δ/h⁵). Curvature is then
κ = (x′y″ − y′x″)/(x′² + y′²)^{3/2} of the fitted curve, sampled every ds of its own arc length,
and its sign turned to DESIGN §2 (right-hand curve > 0, in x east / y north coordinates).

One smoothing length for the whole chain is wrong in curves, two ways. A tight curve smoothed over
more than a fraction of its radius is pulled inwards (a circle smoothed over h shrinks by about
h²/2R). And a short curve smoothed over a length near its own is spread along the road: its
curvature's peak comes out low, the grip speed it allows high, which is the one error a curve
warning must not make (a 45 m curve of radius 76 m read at 0.60 of its curvature, in a simulated
ride, hid an approach at 1.2 × its grip speed). The smoothing penalty is a linear filter of the
curvature, so a bump of width W filtered over h keeps nearly its peak only while h ≪ W. After a
first fit at h, :func:`smooth_centreline` therefore shortens the smoothing in each curve to the
smaller of ``curve_fraction`` × its radius and ``bump_fraction`` × the width at half height of its
curvature bump (:mod:`curveguard.road.bumps`), and fits again, twice: the second time with the
widths read again from the sharper fit, which the first had spread. What the shorter smoothing must
not do is build curves out of the nodes' noise, and three rules keep it from that, each read from
the first fit, whose noise is the ~1e-3 1/m the smoothing is set for (a sharper fit read for them
would argue itself sharper still):

- only bumps that peak above a radius of 250 m (where a curve starts to limit a motorcycle's
  speed) and turn the road by 8.6° are sharpened;
- no bump is smoothed so short that the noise (∝ h^-5/2, :func:`curvature_noise`) would reach
  ``noise_share`` of its first peak;
- where a sharper fit turns the wrong way inside a bump, it is swinging between nodes further apart
  than its smoothing (:func:`~curveguard.road.bumps.rings`), and that bump is smoothed over half as
  long again.

On roads of tight curves drawn by the simulator's mapper with 0.25 m of noise
(``benchmarks/bench_roads.py --node-noise``), short curves are read at 0.93 of their peak instead
of 0.78 (with 10 m of tolerance on where), long curves and straights as before. On the bundled real
maps, against the circle through the nodes within about 10 m of each curve's peak, curves are read
at 0.86 (IGN's Écrins) and 0.99 (OSM's Monaco) of it, where one smoothing length per curve read 0.43
and 0.72.

The jitter σ is the chain's own unless given: :func:`node_jitter_m` reads it from the nodes'
scatter about a light fit. Maps differ by a factor of ten (the bundled IGN Écrins ways about
0.5 m, OpenStreetMap's Monaco about 0.25 m, a surveyed or simulated map a few centimetres), and a
smoothing length set for the worst would flatten the short curves of the best: a 45 m curve comes
out at half its curvature when 0.5 m is assumed of exact nodes (``benchmarks/bench_roads.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import make_smoothing_spline

from curveguard.errors import RoadProfileError
from curveguard.road.bumps import (
    curve_bumps,
    curve_smoothing_m,
    longer,
    narrowed,
    parametric_curvature,
    rings,
)

FloatArray = NDArray[np.float64]


def chord_length(x: ArrayLike, y: ArrayLike) -> FloatArray:
    """Cumulative length along a polyline, m, starting at 0.

    >>> chord_length([0, 3, 3], [0, 4, 10]).tolist()
    [0.0, 5.0, 11.0]
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])


def drop_close_nodes(x: ArrayLike, y: ArrayLike, min_gap_m: float = 1.0) -> NDArray[np.intp]:
    """Indices of the nodes to keep so that consecutive kept nodes are at least ``min_gap_m`` apart
    (the first and last node always kept).

    >>> drop_close_nodes([0, 0.2, 5, 5.3, 10], [0, 0, 0, 0, 0]).tolist()
    [0, 2, 4]
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    keep = [0]
    for i in range(1, x.size - 1):
        if (
            np.hypot(x[i] - x[keep[-1]], y[i] - y[keep[-1]]) >= min_gap_m
            and np.hypot(x[-1] - x[i], y[-1] - y[i]) >= min_gap_m
        ):
            keep.append(i)
    if x.size > 1:
        keep.append(x.size - 1)
    return np.asarray(keep, dtype=np.intp)


def curvature_three_point(x: ArrayLike, y: ArrayLike) -> FloatArray:
    """Signed curvature of the circle through each node and its two neighbours (1/m, right > 0);
    NaN at the two ends. The naive baseline.

    >>> t = np.radians([0, 10, 20]); k = curvature_three_point(100 * np.cos(t), 100 * np.sin(t))
    >>> round(float(k[1]), 6)  # counter-clockwise: a left-hand curve of radius 100 m
    -0.01
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    out = np.full(x.size, np.nan)
    if x.size < 3:
        return out
    ax, ay = x[1:-1] - x[:-2], y[1:-1] - y[:-2]
    bx, by = x[2:] - x[1:-1], y[2:] - y[1:-1]
    cross = ax * by - ay * bx
    a, b = np.hypot(ax, ay), np.hypot(bx, by)
    c = np.hypot(x[2:] - x[:-2], y[2:] - y[:-2])
    with np.errstate(divide="ignore", invalid="ignore"):
        out[1:-1] = -2.0 * cross / (a * b * c)
    return out


DEFAULT_JITTER_M = 0.5
"""Node jitter assumed where a chain is too short to show its own, m (OSM traced from imagery)."""
JITTER_RANGE_M = (0.1, 2.0)
"""Bounds on an estimated node jitter, m: no map is trusted to better than 0.1 m between nodes."""
_JITTER_MIN_NODES = 8


def node_jitter_m(x: ArrayLike, y: ArrayLike) -> float | None:
    """The position noise σ of a node chain's nodes (per coordinate), m, read from the chain itself;
    None where fewer than 8 nodes (after dropping near-duplicates) can be judged.

    Each interior node is predicted from its four neighbours (two each side) by the cubic through
    them, in the frame of the chord between its next neighbours: across the chord, the cubic's value
    at the node is Σ cₖvₖ with Lagrange weights cₖ. On a smooth road the prediction misses an exact
    node by the fourth derivative of the line times Δ⁴/24, millimetres at a mapper's spacing; with
    noise σ on every node it misses by σ·√(1 + Σcₖ²). The estimate is the median of those misses,
    each scaled by its √(1 + Σcₖ²), over 0.6745 (the median absolute value of a unit normal): a
    median, so that the few nodes where the curvature jumps (a curve's ends) do not count. Nodes
    whose neighbours do not run in order along the chord (a sparse hairpin) are left out. On chains
    drawn as a mapper draws them (``benchmarks/bench_roads.py --node-noise``) it gives 0.01–0.05 m
    for exact nodes, and for σ from 0.1 to 1 m its median over roads lies within 0.05 m of σ (the
    simulator's mapper) or up to 0.08 m above it (the OSM-like one).

    >>> t = np.linspace(0.0, 3.0, 181)
    >>> x, y = 300.0 * np.cos(t), 300.0 * np.sin(t)  # an exact arc of radius 300 m, 5 m a node
    >>> bool(node_jitter_m(x, y) < 0.001)
    True
    >>> rng = np.random.default_rng(1)
    >>> round(node_jitter_m(x + rng.normal(0, 0.5, 181), y + rng.normal(0, 0.5, 181)), 1)
    0.5
    >>> node_jitter_m(x[:8], y[:8]) is None
    True
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    keep = drop_close_nodes(x, y, min_gap_m=1.0)
    x, y = x[keep], y[keep]
    if x.size < _JITTER_MIN_NODES + 4:
        return None
    i = np.arange(2, x.size - 2)
    ex, ey = x[i + 1] - x[i - 1], y[i + 1] - y[i - 1]
    norm = np.hypot(ex, ey)
    apart = norm > 0.5  # a chain that doubles back can bring a node's neighbours together
    ex, ey = ex / np.maximum(norm, 1e-9), ey / np.maximum(norm, 1e-9)
    nb = np.stack([i - 2, i - 1, i + 1, i + 2], axis=1)
    dx, dy = x[nb] - x[i, None], y[nb] - y[i, None]
    u = dx * ex[:, None] + dy * ey[:, None]  # along the chord, from the node
    v = dy * ex[:, None] - dx * ey[:, None]  # across it
    ordered = apart & np.all(np.diff(u, axis=1) > 0.1, axis=1) & (u[:, 1] < 0) & (u[:, 2] > 0)
    u, v = u[ordered], v[ordered]
    if u.shape[0] < _JITTER_MIN_NODES:
        return None
    weights = np.ones_like(u)
    for a in range(4):  # Lagrange weights of the cubic through the four neighbours, at u = 0
        for b in range(4):
            if a != b:
                weights[:, a] *= -u[:, b] / (u[:, a] - u[:, b])
    miss = np.abs(np.sum(weights * v, axis=1)) / np.sqrt(1.0 + np.sum(weights**2, axis=1))
    return float(np.median(miss) / 0.6745)


def jitter_to_smooth_for(estimate: float | None) -> float:
    """The node jitter to smooth for, m, from an estimate (None: :data:`DEFAULT_JITTER_M`), kept
    within :data:`JITTER_RANGE_M`.

    >>> jitter_to_smooth_for(None), jitter_to_smooth_for(0.01), jitter_to_smooth_for(0.3)
    (0.5, 0.1, 0.3)
    """
    return DEFAULT_JITTER_M if estimate is None else float(np.clip(estimate, *JITTER_RANGE_M))


def _local_spacing(t: FloatArray) -> FloatArray:
    """Each node's mean distance to its neighbours along the chord length ``t``, m."""
    gaps = np.diff(t)
    local = np.empty_like(t)
    local[1:-1] = 0.5 * (gaps[1:] + gaps[:-1])
    local[0], local[-1] = gaps[0], gaps[-1]
    return local


def smoothing_length_m(spacing_m: float, jitter_m: float, target_noise: float = 1e-3) -> float:
    """The smoothing length h, m, at which the curvature's noise from node jitter ``jitter_m`` at
    node spacing ``spacing_m`` is about ``target_noise`` 1/m (h ∝ (σ²Δ/noise²)^⅕), kept within
    8 … 60 m.

    >>> round(smoothing_length_m(5.0, 0.5), 1)
    13.3
    """
    h = 0.8 * (jitter_m**2 * spacing_m / target_noise**2) ** 0.2
    return float(np.clip(h, 8.0, 60.0))


def curvature_noise(spacing_m: float, jitter_m: float, smoothing_m: float) -> float:
    """The curvature's noise, 1/m, from node jitter ``jitter_m`` at node spacing ``spacing_m`` smoothed
    over ``smoothing_m``: the inverse of :func:`smoothing_length_m` (without its bounds).

    >>> round(curvature_noise(5.0, 0.5, smoothing_length_m(5.0, 0.5)), 6)
    0.001
    """
    return float(jitter_m * np.sqrt(spacing_m) * (0.8 / smoothing_m) ** 2.5)


@dataclass(frozen=True)
class Centreline:
    """A smoothed road line sampled every ``ds`` metres of its own arc length."""

    s_m: FloatArray
    """Arc length of the smoothed line, m."""
    x_m: FloatArray
    y_m: FloatArray
    curvature: FloatArray
    """Signed curvature, 1/m, > 0 for a right-hand curve."""
    heading_rad: FloatArray
    """Direction of travel, rad, counter-clockwise from x (east)."""
    node_s_m: FloatArray
    """Arc length at each input node (nearest point of the smoothed line), m."""
    jitter_m: float = DEFAULT_JITTER_M
    """The nodes' position noise the smoothing was set for, m (given, or :func:`node_jitter_m`)."""


def smooth_centreline(
    x: ArrayLike,
    y: ArrayLike,
    ds_m: float = 1.0,
    jitter_m: float | None = None,
    smoothing_m: float | None = None,
    adaptive: bool = True,
    curve_fraction: float = 0.4,
    bump_fraction: float = 0.2,
    noise_share: float = 0.35,
) -> Centreline:
    """Fit the node chain (x, y), m, with smoothing splines and sample it every ``ds_m``.

    ``jitter_m`` is the nodes' position noise, m: None reads it from the chain
    (:func:`node_jitter_m`, within :data:`JITTER_RANGE_M`; :data:`DEFAULT_JITTER_M` for a chain too
    short to tell). ``smoothing_m`` overrides the smoothing length h that would follow from it (see
    :func:`smoothing_length_m`).
    With ``adaptive`` (and no override), two more passes shorten the smoothing length in curves to
    ``curve_fraction`` times their radius and ``bump_fraction`` times the width of their curvature
    bump, all read from the first pass but the widths, read again from the second; ``noise_share``
    bounds how far (module docstring; :func:`~curveguard.road.bumps.curve_smoothing_m`).
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 1:
        raise RoadProfileError("a road line needs matching one-dimensional x and y")
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        raise RoadProfileError("a road line has non-finite coordinates")
    keep = drop_close_nodes(x, y, min_gap_m=min(1.0, 0.5 * ds_m + 0.5))
    xk, yk = x[keep], y[keep]
    t = chord_length(xk, yk)
    if t[-1] < 2 * ds_m:
        raise RoadProfileError(f"the road line is only {t[-1]:.1f} m long")
    spacing = float(np.median(np.diff(t)))
    if jitter_m is None:
        estimate = node_jitter_m(xk, yk)
        jitter_m = jitter_to_smooth_for(estimate)
    h0 = smoothing_length_m(spacing, jitter_m) if smoothing_m is None else float(smoothing_m)
    if xk.size >= 5:
        # local node spacing as weight: the smoothing length is h0 wherever the nodes lie
        local = _local_spacing(t)
        fx, fy = _fit(t, xk, yk, local, h0)
        if adaptive and smoothing_m is None:
            # at most curve_fraction·R in a curve of radius R (the first fit's), and over each bump
            # of the first fit, bump_fraction of its width, read again from the second fit
            kappa = np.abs(parametric_curvature(fx, fy, t))
            base = np.clip(curve_fraction / np.maximum(kappa, 1e-9), min(h0, 3.0), h0)
            noise = curvature_noise(spacing, jitter_m, h0)
            bumps = curve_bumps(fx, fy, float(t[-1]))
            for second in (False, True):
                if second:
                    sharper = narrowed(bumps, fx, fy)
                    if sharper == bumps:  # (no bumps, or none narrower): the same fit again
                        break
                    bumps = sharper
                for _ in range(3):  # where a bump's fit rings, smooth it over half as long again
                    h_local = curve_smoothing_m(t, base, bumps, h0, bump_fraction, noise, noise_share)
                    gx, gy = _fit(t, xk, yk, local * (h0 / h_local) ** 4, h0)
                    ringing = [rings(b, gx, gy) for b in bumps]
                    if not any(ringing):
                        break
                    bumps = [longer(b, t, h_local) if r else b for b, r in zip(bumps, ringing, strict=True)]
                fx, fy = gx, gy
    else:  # too few nodes to smooth: a straight or gently curved interpolant
        from scipy.interpolate import make_interp_spline

        k = min(3, xk.size - 1)
        fx, fy = make_interp_spline(t, xk, k=k), make_interp_spline(t, yk, k=k)
    # the fitted curve's own arc length on a fine grid of t
    tf = np.linspace(0.0, t[-1], max(int(np.ceil(t[-1] / min(ds_m, 0.5))) + 1, 3))
    dx, dy = fx(tf, 1), fy(tf, 1)
    speed = np.hypot(dx, dy)
    sf = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(tf))])
    n = int(np.floor(sf[-1] / ds_m + 1e-9))
    s = np.asarray(ds_m * np.arange(n + 1), dtype=np.float64)
    tq = np.interp(s, sf, tf)
    x1, y1 = fx(tq, 1), fy(tq, 1)
    kappa_ccw = parametric_curvature(fx, fy, tq)
    node_s = np.interp(chord_length(x, y), np.concatenate([t[:1], t[1:]]), np.interp(t, tf, sf))
    return Centreline(
        s_m=s,
        x_m=fx(tq),
        y_m=fy(tq),
        curvature=-kappa_ccw,
        heading_rad=np.arctan2(y1, x1),
        node_s_m=np.asarray(node_s, dtype=np.float64),
        jitter_m=float(jitter_m),
    )


def _fit(t: FloatArray, x: FloatArray, y: FloatArray, weights: FloatArray, h_m: float) -> tuple[Any, Any]:
    """Smoothing splines x(t), y(t) with per-node ``weights`` (m) and smoothing length ``h_m``: the
    penalty λ = h⁴ against weighted residuals Σ wᵢ rᵢ² (weights in metres make it a per-metre fit)."""
    lam = h_m**4
    return (
        make_smoothing_spline(t, x, w=weights, lam=lam),
        make_smoothing_spline(t, y, w=weights, lam=lam),
    )


def centreline_xy(
    curvature: np.ndarray, ds_m: float, heading0_rad: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Plane coordinates (x east, y north, m) and heading (rad, counter-clockwise from east) of the
    line whose signed curvature (DESIGN §2: right-hand > 0) is ``curvature`` every ``ds_m`` metres.
    Integrates heading and position with the trapezoidal rule, starting at the origin."""
    kappa = np.asarray(curvature, dtype=np.float64)
    turn = -0.5 * (kappa[1:] + kappa[:-1]) * ds_m  # right-hand curvature turns clockwise
    heading = heading0_rad + np.concatenate([[0.0], np.cumsum(turn)])
    c, s = np.cos(heading), np.sin(heading)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * ds_m)])
    y = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * ds_m)])
    return x, y, heading
