"""What a curve is, the one definition: a run of |κ| > 1/400 m⁻¹ (radius under 400 m) at least
15 m long, neighbours of one direction closer than 10 m merged. The analysis (warning events), the
simulator (its rider's curves) and the curvature smoothing (``road.bumps``) all read it from here."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.params import Vehicle
from curveguard.road.profile import RoadProfile

CURVE_KAPPA = 1 / 400.0
"""A stretch with |κ| above this (radius below 400 m) for at least ``MIN_CURVE_M`` is a curve."""
MIN_CURVE_M = 15.0
"""The shortest run of |κ| above ``CURVE_KAPPA`` that is a curve, m."""


@dataclass(frozen=True, eq=False)
class Curve:
    start_m: float
    end_m: float
    peak_curvature: float
    """Signed curvature of largest magnitude, 1/m."""
    allowed_mps: float
    """√(a_y,max/|κ_peak|): the speed the curve allows at the vehicle's lateral limit."""
    too_fast: bool = False
    """Approached too fast: a simulated rider meant to and was above ``allowed_mps`` at the entry
    (``sim.rider``; False for a real road's curves)."""


def find_curves(
    road: RoadProfile, vehicle: Vehicle, too_fast: NDArray[np.bool_] | None = None
) -> list[Curve]:
    """Curves of a road: runs of |κ| > 1/400 m⁻¹ at least 15 m long (neighbours closer than 10 m merge)."""
    return curves_along(road.s_m, road.curvature, vehicle, too_fast)


def curves_along(
    s_m: NDArray[np.float64],
    curvature: NDArray[np.float64],
    vehicle: Vehicle,
    too_fast: NDArray[np.bool_] | None = None,
) -> list[Curve]:
    """:func:`find_curves` on samples (s increasing, m; signed κ, 1/m): a timeline's, say.

    >>> s = np.arange(0.0, 100.0, 2.0)
    >>> [(c.start_m, c.end_m) for c in curves_along(s, np.where((s > 30) & (s < 60), 0.02, 0.0), Vehicle())]
    [(32.0, 58.0)]
    """
    s, k = np.asarray(s_m, float), np.asarray(curvature, float)
    inside = np.abs(k) > CURVE_KAPPA
    edges = np.diff(np.concatenate([[0], inside.astype(np.int8), [0]]))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1
    runs: list[list[int]] = []
    for first, last in zip(starts.tolist(), ends.tolist(), strict=True):
        if runs and s[first] - s[runs[-1][1]] < 10.0 and np.sign(k[first]) == np.sign(k[runs[-1][1]]):
            runs[-1][1] = last
        else:
            runs.append([first, last])
    curves: list[Curve] = []
    for run in runs:
        a, b = run
        if s[b] - s[a] < MIN_CURVE_M:
            continue
        peak = float(k[a + int(np.argmax(np.abs(k[a : b + 1])))])
        flag = bool(too_fast[len(curves)]) if too_fast is not None and len(curves) < too_fast.size else False
        curves.append(Curve(float(s[a]), float(s[b]), peak, math.sqrt(vehicle.ay_max / abs(peak)), flag))
    return curves
