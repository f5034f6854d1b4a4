"""Curvature bumps of a fitted road line, and how short each may be smoothed.

:func:`curveguard.road.geometry.smooth_centreline` fits a node chain once over one smoothing
length, then again with the smoothing in each curve shortened to a fraction of the width of its
curvature bump, so that short curves keep their peak. This module finds the bumps, sets the
smoothing they get and checks what the sharper fit did; the reasons, the bounds and the figures are
in the docstring of :mod:`curveguard.road.geometry`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from curveguard.road.curves import CURVE_KAPPA

FloatArray = NDArray[np.float64]

BUMP_MIN_CURVATURE = 1.0 / 250.0
"""A curvature bump whose peak (after a first fit) is above this, 1/m, is smoothed over at most
``bump_fraction`` of its width (see :mod:`curveguard.road.geometry`)."""
BUMP_MIN_TURN_RAD = 0.15
"""... and whose turning over its width at half height is above this, rad (8.6°): a spike of the
nodes' noise is narrow, and turns the road little."""
CURVE_MIN_CURVATURE = CURVE_KAPPA
"""Where |κ| is above this (radius 400 m) the road is in a curve (``road.curves``), for
:func:`curve_bumps`."""


def parametric_curvature(fx: Any, fy: Any, t: FloatArray) -> FloatArray:
    """Counter-clockwise curvature, 1/m, of the parametric curve (fx(t), fy(t)) at ``t`` (splines or
    anything called as f(t, derivative))."""
    x1, y1, x2, y2 = fx(t, 1), fy(t, 1), fx(t, 2), fy(t, 2)
    return np.asarray((x1 * y2 - y1 * x2) / np.maximum(np.hypot(x1, y1), 1e-9) ** 3, dtype=np.float64)


@dataclass(frozen=True)
class CurveBump:
    """A stretch of a fitted line where |κ| stands above :data:`CURVE_MIN_CURVATURE`."""

    start_m: float
    """Chord length where it begins, m."""
    end_m: float
    peak: float
    """Largest |κ| in it, 1/m."""
    width_m: float
    """Its width at half height, m."""
    sign: float = 1.0
    """The sign of its curvature (as the fit's: counter-clockwise > 0)."""
    floor_m: float = 0.0
    """The shortest smoothing it may have, m: raised where a shorter one rang (:func:`rings`)."""


def curve_bumps(fx: Any, fy: Any, length_m: float) -> list[CurveBump]:
    """The curvature bumps of the fitted line (fx(t), fy(t)), t in [0, ``length_m``] (chord length,
    m, read every metre), that the shorter smoothing in curves is for: peak above
    :data:`BUMP_MIN_CURVATURE` and turning above :data:`BUMP_MIN_TURN_RAD` over the width at half
    height.

    >>> from scipy.interpolate import make_interp_spline
    >>> t = np.linspace(0.0, 300.0, 3001)
    >>> u = np.clip((t - 120.0) / 80.0, 0.0, 1.0)  # a raised cosine of curvature, 80 m long
    >>> turn = 0.0125 * 40.0 * (u - np.sin(2 * np.pi * u) / (2 * np.pi))  # its integral: 0.5 rad
    >>> x = np.concatenate([[0.0], np.cumsum(np.cos(turn[:-1]) * 0.1)])
    >>> y = np.concatenate([[0.0], np.cumsum(np.sin(turn[:-1]) * 0.1)])
    >>> [bump] = curve_bumps(make_interp_spline(t, x), make_interp_spline(t, y), 300.0)
    >>> bump.width_m, round(bump.peak, 4)
    (40.0, 0.0125)
    """
    grid = np.arange(0.0, float(length_m), 1.0)
    if grid.size < 2:
        return []
    signed = parametric_curvature(fx, fy, grid)
    k_grid = np.abs(signed)
    edges = np.flatnonzero(np.diff(np.r_[0, (k_grid > CURVE_MIN_CURVATURE).astype(int), 0]))
    out = []
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        bump = k_grid[a:b]
        half = bump >= 0.5 * bump.max()
        if bump.max() >= BUMP_MIN_CURVATURE and float(np.sum(bump[half])) >= BUMP_MIN_TURN_RAD:
            sign = float(np.sign(signed[a + int(np.argmax(bump))]))
            out.append(
                CurveBump(float(grid[a]), float(grid[b - 1]), float(bump.max()), float(np.sum(half)), sign)
            )
    return out


def rings(bump: CurveBump, fx: Any, fy: Any, share: float = 0.25) -> bool:
    """Whether a sharper fit (fx, fy) turns the wrong way inside the bump by more than ``share`` of
    its peak there: the first fit's |κ| stays above :data:`CURVE_MIN_CURVATURE` over the bump, so it
    keeps one sign, and a counter-curve inside it is the fit swinging between nodes further apart
    than its smoothing, not the road."""
    k = bump.sign * parametric_curvature(fx, fy, np.arange(bump.start_m, bump.end_m + 1.0, 1.0))
    return bool(-k.min() > share * k.max())


def narrowed(bumps: list[CurveBump], fx: Any, fy: Any) -> list[CurveBump]:
    """The same bumps, each with its width at half height read again from a sharper fit (fx, fy)
    over its span, where that is narrower; the peaks are kept."""
    out = []
    for bump in bumps:
        grid = np.arange(bump.start_m, bump.end_m + 1.0, 1.0)
        k = np.abs(parametric_curvature(fx, fy, grid))
        out.append(replace(bump, width_m=min(bump.width_m, float(np.sum(k >= 0.5 * k.max())))))
    return out


def longer(bump: CurveBump, t: FloatArray, h_m: FloatArray) -> CurveBump:
    """The bump with its shortest smoothing raised to 1.5 × the shortest it had."""
    near = (t >= bump.start_m) & (t <= bump.end_m)
    shortest = float(h_m[near].min()) if near.any() else bump.floor_m
    return replace(bump, floor_m=1.5 * max(shortest, bump.floor_m))


def curve_smoothing_m(
    t: FloatArray,
    base_m: FloatArray,
    bumps: list[CurveBump],
    h0_m: float,
    bump_fraction: float = 0.2,
    noise_at_h0: float = 0.0,
    noise_share: float = 0.35,
) -> FloatArray:
    """The smoothing length at each node (chord length ``t``, m): ``base_m`` there, shortened over
    each bump and half its width either side of it to ``bump_fraction`` × its width, but no shorter
    than where the curvature's noise (``noise_at_h0`` at ``h0_m``, ∝ h^-5/2) would reach
    ``noise_share`` of the bump's peak, nor than 3 m. The bumps' peaks are those of the first fit,
    so that a sharper fit cannot argue itself sharper still.

    >>> t = np.arange(0.0, 301.0, 10.0)
    >>> bump = CurveBump(start_m=120.0, end_m=180.0, peak=0.0125, width_m=40.0)
    >>> h = curve_smoothing_m(t, np.full(t.size, 15.0), [bump], 15.0, noise_at_h0=5e-4)
    >>> float(h[0]), float(h[15])  # a straight keeps its length; the curve 0.2 × 40 m
    (15.0, 8.0)
    >>> h = curve_smoothing_m(t, np.full(t.size, 15.0), [bump], 15.0, noise_at_h0=2e-3)
    >>> round(float(h[15]), 1)  # four times the noise: held at 11 m
    11.0
    """
    h = np.asarray(base_m, dtype=np.float64).copy()
    for bump in bumps:
        floor = h0_m * (noise_at_h0 / (noise_share * bump.peak)) ** 0.4
        near = (t >= bump.start_m - 0.5 * bump.width_m) & (t <= bump.end_m + 0.5 * bump.width_m)
        h[near] = np.minimum(h[near], max(bump_fraction * bump.width_m, floor, bump.floor_m, 3.0))
    return h
