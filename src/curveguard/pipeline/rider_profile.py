"""How a rider rides, read from his analysed rides: his comfortable lateral acceleration in curves,
his comfortable braking before them and his acceleration out of them, written to ``rider.toml``.

The method (each from the analyses' 10 Hz timelines: the along-track filter's speed u and
acceleration u̇, the map's curvature κ and speed limit):

- **lateral**: in each curve (:func:`curveguard.road.curves.find_curves`) that slowed him, the
  90th percentile of u²|κ| along it (the largest would read the speed's and the map's noise); a
  curve slowed him where his lowest speed in it lies below 0.93× his highest in the 250 m before
  it, and his speed in it stayed below 0.95× the speed-limit share he keeps on straights (the
  median of u / limit where |κ| < 1/1000 m⁻¹): a curve he rode at the speed of the road before
  it, or at the limit, says nothing of his comfort in curves;
- **braking** and **acceleration**: each run of at least 2 s in which u̇ stays below −0.4 m/s²
  (above +0.3 m/s²), the run's median |u̇| (its plateau; a peak would read the filter's noise);
- each of the three is the **mode** of its values (a Gaussian kernel density, Scott's bandwidth, on
  a 0.01 m/s² grid): what he does most often, not what he did when he misjudged a curve (the
  approaches taken too fast and braked hard in the curve lie above the mode, the curves whose
  grip speed he never reached below it).

>>> import numpy as np
>>> round(density_mode(np.array([2.0, 2.1, 2.0, 1.9, 2.05, 3.5, 3.8])), 1)
2.0
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from curveguard._io import atomic_open
from curveguard.errors import InputError
from curveguard.params import CostWeights, Vehicle
from curveguard.road.curves import Curve, curves_along

SLOWED_SHARE = 0.93
"""A curve slowed the rider where his lowest speed in it lies below this share of his highest in
the ``APPROACH_M`` before it."""
APPROACH_M = 250.0
LATERAL_PERCENTILE = 90.0
AT_LIMIT_SHARE = 0.95
"""A curve ridden at or above this share of the rider's usual speed-limit share is bound by the limit."""
BRAKE_MPS2, ACCEL_MPS2 = 0.4, 0.3
"""The thresholds of a braking run (u̇ below −0.4 m/s²) and of an acceleration run (above +0.3)."""
MIN_RUN_S = 2.0
"""The shortest run of braking or acceleration counted, s."""
MIN_VALUES = 5
"""Fewer values than this of a quantity: not enough riding to tell it."""
BRAKE_FLOOR_SHARE = 0.25
"""``analyze --rider``: a plan that brakes no harder than this share of the rider's comfortable
braking within the brake window is safe (``WarningConfig.brake_floor_mps2``)."""


@dataclass(frozen=True)
class RiderProfile:
    """A rider's comfortable limits, as estimated from his rides."""

    lateral_mps2: float
    """Comfortable lateral acceleration in curves, m/s²."""
    brake_mps2: float
    """Comfortable braking, m/s² (a positive deceleration)."""
    accel_mps2: float
    """Acceleration out of curves, m/s²."""
    curves: int = 0
    """Curves that slowed him, the lateral estimate's evidence."""
    braking_runs: int = 0
    accel_runs: int = 0
    minutes: float = 0.0
    """Riding read, min."""

    def brake_floor_mps2(self, share: float = BRAKE_FLOOR_SHARE) -> float:
        """The warning's brake floor for this rider, m/s²: ``share`` × his comfortable braking."""
        return share * self.brake_mps2

    def cost_weights(self, vehicle: Vehicle, weights: CostWeights) -> CostWeights:
        """The planner's cost weights for this rider: ``weights`` with the price on g-g usage q_a that
        makes the plan take a steady 100 m curve at his comfortable lateral acceleration
        (:func:`curveguard.planning.comfort.comfort_weights`); the vehicle's limits stay its own."""
        from curveguard.planning.comfort import comfort_weights

        try:
            return comfort_weights(self.lateral_mps2, vehicle, weights)
        except InputError as exc:
            raise InputError(f"the rider's profile: {exc}") from None

    def to_toml(self) -> str:
        lines = [
            "# curveguard rider profile (curveguard rider-profile; method: pipeline/rider_profile.py)",
            "[rider]",
        ]
        lines += [f"{f.name} = {round(getattr(self, f.name), 4)!r}" for f in fields(self)]
        return "\n".join(lines) + "\n"

    def write(self, path: str | Path) -> Path:
        with atomic_open(path) as fh:
            fh.write(self.to_toml())
        return Path(path)

    @classmethod
    def read(cls, path: str | Path) -> RiderProfile:
        """A ``rider.toml``; a missing file, bad TOML or a missing or non-positive limit is one
        :class:`InputError`."""
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise InputError(f"rider profile not found: {path}") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError, OSError) as exc:
            raise InputError(f"{path}: not a readable rider profile ({exc})") from None
        table = data.get("rider")
        if not isinstance(table, dict):
            raise InputError(f"{path}: no [rider] table")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(table) - known)
        if unknown:
            raise InputError(f"{path}: unknown key(s) in [rider]: {', '.join(unknown)}")
        for key in ("lateral_mps2", "brake_mps2", "accel_mps2"):
            value = table.get(key)
            if not isinstance(value, int | float) or isinstance(value, bool) or not 0 < value < 20:
                raise InputError(f"{path}: [rider] {key} must be a number in (0, 20) m/s², not {value!r}")
        evidence = {k: table.get(k, 0) for k in ("curves", "braking_runs", "accel_runs", "minutes")}
        if not all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
            for v in evidence.values()
        ):
            names = "curves, braking_runs, accel_runs, minutes"
            raise InputError(f"{path}: [rider] {names} must be finite numbers >= 0")
        return cls(
            lateral_mps2=float(table["lateral_mps2"]), brake_mps2=float(table["brake_mps2"]),
            accel_mps2=float(table["accel_mps2"]), curves=int(evidence["curves"]),
            braking_runs=int(evidence["braking_runs"]), accel_runs=int(evidence["accel_runs"]),
            minutes=float(evidence["minutes"]),
        )  # fmt: skip


def rider_settings(
    rider: RiderProfile | None, warning: Mapping[str, Any], vehicle: Vehicle, weights: CostWeights
) -> tuple[dict[str, Any], CostWeights]:
    """What a rider's profile changes (``analyze --rider``, ``live --rider``): the warning settings
    ``warning`` with his brake floor where they set none (:meth:`RiderProfile.brake_floor_mps2`),
    and the planner's ``weights`` with his price on g-g usage (:meth:`RiderProfile.cost_weights`,
    for ``vehicle``); without a profile, both as given. The vehicle's limits stay its own."""
    given = dict(warning)
    if rider is None:
        return given, weights
    given.setdefault("brake_floor_mps2", rider.brake_floor_mps2())
    return given, rider.cost_weights(vehicle, weights)


def density_mode(values: NDArray[np.float64]) -> float:
    """The mode of a Gaussian kernel density of ``values`` (Scott's bandwidth), on a 0.01 grid."""
    from scipy.stats import gaussian_kde

    v = np.asarray(values, float)
    if v.size < 2 or np.ptp(v) == 0:
        return float(np.median(v))
    grid = np.arange(v.min(), v.max() + 0.01, 0.01)
    return float(grid[int(np.argmax(gaussian_kde(v)(grid)))])


def curve_laterals(timeline: Mapping[str, NDArray[Any]], curves: Sequence[Curve]) -> list[float]:
    """The lateral acceleration of each curve that slowed the rider (module docstring), m/s²."""
    s = np.asarray(timeline["s"], float)
    u = np.asarray(timeline["speed"], float)
    k = np.abs(np.asarray(timeline["curvature"], float))
    known = np.isfinite(s) & np.isfinite(u) & np.isfinite(k)
    share = np.full(s.size, np.nan)
    if "speed_limit" in timeline:
        limit = np.asarray(timeline["speed_limit"], float)
        with np.errstate(invalid="ignore", divide="ignore"):
            share = np.where(np.isfinite(limit) & (limit > 0), u / limit, np.nan)
    straight = known & np.isfinite(share) & (k < 1e-3) & (u > 5.0)
    usual = float(np.median(share[straight])) if straight.sum() >= 10 else math.nan
    out = []
    for c in curves:
        inside = known & (s >= c.start_m) & (s <= c.end_m)
        before = known & (s >= c.start_m - APPROACH_M) & (s < c.start_m)
        if inside.sum() < 3 or before.sum() < 3:
            continue
        if np.min(u[inside]) >= SLOWED_SHARE * np.max(u[before]):
            continue
        if math.isfinite(usual) and np.nanmax(share[inside], initial=0.0) >= AT_LIMIT_SHARE * usual:
            continue
        out.append(float(np.percentile(u[inside] ** 2 * k[inside], LATERAL_PERCENTILE)))
    return out


def run_levels(time_s: NDArray[Any], accel_mps2: NDArray[Any], sign: float, threshold: float) -> list[float]:
    """Each run of at least ``MIN_RUN_S`` with ``sign``·u̇ above ``threshold``: its median |u̇|."""
    t = np.asarray(time_s, float)
    a = sign * np.asarray(accel_mps2, float)
    on = np.isfinite(a) & (a > threshold)
    edges = np.diff(np.concatenate([[0], on.astype(np.int8), [0]]))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    return [
        float(np.median(a[i:j])) for i, j in zip(starts, ends, strict=True) if t[j - 1] - t[i] >= MIN_RUN_S
    ]


def estimate_rider_profile(
    rides: Sequence[tuple[Mapping[str, NDArray[Any]], Sequence[Curve]]],
) -> RiderProfile:
    """The profile from rides, each (its timeline, the curves of its route); too little riding to
    tell one of the three is an :class:`InputError` saying which."""
    lateral: list[float] = []
    brake: list[float] = []
    accel: list[float] = []
    minutes = 0.0
    for timeline, curves in rides:
        t = np.asarray(timeline["time"], float)
        lateral += curve_laterals(timeline, curves)
        brake += run_levels(t, timeline["accel"], -1.0, BRAKE_MPS2)
        accel += run_levels(t, timeline["accel"], 1.0, ACCEL_MPS2)
        minutes += float(np.ptp(t)) / 60 if t.size else 0.0
    for name, values in (
        ("curves that slowed the rider", lateral),
        ("braking runs", brake),
        ("acceleration runs", accel),
    ):
        if len(values) < MIN_VALUES:
            raise InputError(
                f"too little riding for a rider profile: {len(values)} {name} in {minutes:.0f} min "
                f"(at least {MIN_VALUES}; give more rides)"
            )
    return RiderProfile(
        lateral_mps2=density_mode(np.array(lateral)), brake_mps2=density_mode(np.array(brake)),
        accel_mps2=density_mode(np.array(accel)), curves=len(lateral), braking_runs=len(brake),
        accel_runs=len(accel), minutes=minutes,
    )  # fmt: skip


TIMELINE_COLUMNS = ("time", "s", "speed", "accel", "curvature", "speed_limit")
"""The columns of an analysis's ``timeline.parquet`` the estimate reads."""


def timeline_curves(timeline: Mapping[str, NDArray[Any]], vehicle: Vehicle) -> list[Curve]:
    """The curves a timeline passes through, read from its own (s, κ) samples where known."""
    s = np.asarray(timeline["s"], float)
    k = np.asarray(timeline["curvature"], float)
    ok = np.isfinite(s) & np.isfinite(k)
    s_sorted, first = np.unique(s[ok], return_index=True)
    return curves_along(s_sorted, k[ok][first], vehicle)


def profile_from_timelines(timelines: Sequence[Mapping[str, NDArray[Any]]], vehicle: Vehicle) -> RiderProfile:
    """:func:`estimate_rider_profile` of analyses' timelines, the curves read from each."""
    return estimate_rider_profile([(tl, timeline_curves(tl, vehicle)) for tl in timelines])


def relative_error(estimate: float, truth: float) -> float:
    """(estimate − truth) / truth; NaN where the truth is 0."""
    return (estimate - truth) / truth if truth else math.nan
