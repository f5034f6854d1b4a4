"""`RoadProfile`: the road ahead as arrays over arc length s (DESIGN §2, §4).

A profile holds, at increasing stations ``s_m``, the curvature of the reference line (1/m, > 0 for a
right-hand curve), the grade (rise over run, > 0 uphill), the lane width (m) and the speed limit (m/s).
It is validated on construction and never changes; slicing and resampling return new profiles.

Resampling interpolates curvature, grade and width linearly. The speed limit is a step function along
the road, so a resampled station between two samples takes the *lower* of its two neighbours: a
change of limit is never smoothed into a higher value than either side allows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.errors import RoadProfileError

FloatArray = NDArray[np.float64]

_FIELDS = ("curvature", "grade", "width_m", "speed_limit_mps")


def _as_1d(name: str, values: ArrayLike) -> FloatArray:
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise RoadProfileError(f"road {name} must be an array of numbers ({exc})") from None
    if arr.ndim != 1:
        raise RoadProfileError(f"road {name} must be one-dimensional, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise RoadProfileError(
            f"road {name} has {int(bad.sum())} non-finite value(s), first at index {int(np.argmax(bad))}"
        )
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """Road attributes sampled at increasing arc lengths.

    >>> p = RoadProfile.uniform(ds_m=1.0, curvature=[0, 0, 0.01], grade=[0, 0, 0],
    ...                         width_m=[3.5] * 3, speed_limit_mps=[20.0] * 3)
    >>> p.length_m, p.n_samples
    (2.0, 3)
    >>> RoadProfile.uniform(ds_m=1.0, curvature=[0, 1], grade=[0], width_m=[3, 3],
    ...                     speed_limit_mps=[9, 9])
    Traceback (most recent call last):
    ...
    curveguard.errors.RoadProfileError: road grade has 1 sample(s), expected 2 (one per station s)
    """

    s_m: FloatArray
    """Arc length of each station, m, strictly increasing."""
    curvature: FloatArray
    """Curvature κ of the reference line, 1/m, > 0 for a right-hand curve."""
    grade: FloatArray
    """Grade, rise over run, > 0 uphill in the direction of travel (|grade| < 1)."""
    width_m: FloatArray
    """Lane width b_r, m (> 0)."""
    speed_limit_mps: FloatArray
    """Speed limit, m/s (> 0)."""

    def __post_init__(self) -> None:
        s = _as_1d("s", self.s_m)
        object.__setattr__(self, "s_m", s)
        if s.size < 2:
            raise RoadProfileError(f"a road profile needs at least 2 stations, got {s.size}")
        steps = np.diff(s)
        if (steps <= 0).any():
            i = int(np.argmax(steps <= 0))
            raise RoadProfileError(f"road s must increase strictly; it does not at index {i + 1}")
        for name in _FIELDS:
            arr = _as_1d(name.removesuffix("_m").removesuffix("_mps"), getattr(self, name))
            if arr.size != s.size:
                raise RoadProfileError(
                    f"road {name.removesuffix('_m').removesuffix('_mps')} has {arr.size} sample(s), "
                    f"expected {s.size} (one per station s)"
                )
            object.__setattr__(self, name, arr)
        if (self.width_m <= 0).any():
            i = int(np.argmax(self.width_m <= 0))
            raise RoadProfileError(f"road width must be positive; it is {self.width_m[i]} m at index {i}")
        if (self.speed_limit_mps <= 0).any():
            i = int(np.argmax(self.speed_limit_mps <= 0))
            raise RoadProfileError(
                f"road speed limit must be positive; it is {self.speed_limit_mps[i]} m/s at index {i}"
            )
        if (np.abs(self.grade) >= 1).any():
            i = int(np.argmax(np.abs(self.grade) >= 1))
            raise RoadProfileError(
                f"road grade is rise over run and must lie in (-1, 1); got {self.grade[i]}"
            )
        half = 0.5 * self.width_m
        if (np.abs(self.curvature) * half >= 1).any():
            i = int(np.argmax(np.abs(self.curvature) * half >= 1))
            raise RoadProfileError(
                f"road curvature {self.curvature[i]} 1/m at index {i} is tighter than half the lane width"
            )

    # -- construction -------------------------------------------------------------------------------

    @classmethod
    def uniform(
        cls,
        ds_m: float,
        curvature: ArrayLike,
        grade: ArrayLike,
        width_m: ArrayLike,
        speed_limit_mps: ArrayLike,
        s0_m: float = 0.0,
    ) -> RoadProfile:
        """A profile sampled every ``ds_m`` metres from ``s0_m`` (one station per curvature sample)."""
        if not (np.isfinite(ds_m) and ds_m > 0):
            raise RoadProfileError(f"road step ds must be a positive number of metres, got {ds_m!r}")
        n = _as_1d("curvature", curvature).size
        return cls(s0_m + ds_m * np.arange(n), curvature, grade, width_m, speed_limit_mps)  # type: ignore[arg-type]

    # -- queries --------------------------------------------------------------------------------------

    @property
    def n_samples(self) -> int:
        return int(self.s_m.size)

    @property
    def length_m(self) -> float:
        return float(self.s_m[-1] - self.s_m[0])

    def at(self, s_query_m: ArrayLike) -> dict[str, FloatArray]:
        """The attributes at arbitrary stations (inside the profile), interpolated as resampling does."""
        q = np.atleast_1d(np.asarray(s_query_m, dtype=np.float64))
        lo, hi = self.s_m[0], self.s_m[-1]
        tol = 1e-9 * max(1.0, abs(hi))
        if q.size and (q.min() < lo - tol or q.max() > hi + tol):
            raise RoadProfileError(
                f"stations {q.min():.1f}…{q.max():.1f} m reach outside the road profile ({lo:.1f}…{hi:.1f} m)"
            )
        q = np.clip(q, lo, hi)
        out = {
            name: np.interp(q, self.s_m, getattr(self, name)) for name in ("curvature", "grade", "width_m")
        }
        j = np.clip(np.searchsorted(self.s_m, q, side="right"), 1, self.s_m.size - 1)
        limit = self.speed_limit_mps
        exact = np.isclose(q, self.s_m[j - 1], rtol=0, atol=tol)
        exact_hi = np.isclose(q, self.s_m[j], rtol=0, atol=tol)
        out["speed_limit_mps"] = np.where(
            exact, limit[j - 1], np.where(exact_hi, limit[j], np.minimum(limit[j - 1], limit[j]))
        )
        return out

    def resample(self, ds_m: float) -> RoadProfile:
        """The same road every ``ds_m`` metres from its first station (the last station may be dropped
        where the length is not a whole number of steps).

        >>> p = RoadProfile.uniform(2.0, [0, 0.02], [0, 0], [3, 3], [20, 10])
        >>> q = p.resample(1.0)
        >>> q.curvature.tolist(), q.speed_limit_mps.tolist()
        ([0.0, 0.01, 0.02], [20.0, 10.0, 10.0])
        """
        if not (np.isfinite(ds_m) and ds_m > 0):
            raise RoadProfileError(f"resampling step must be a positive number of metres, got {ds_m!r}")
        n = int(np.floor(self.length_m / ds_m + 1e-9))
        if n < 1:
            raise RoadProfileError(f"the road ({self.length_m:.2f} m) is shorter than one step of {ds_m} m")
        s = np.asarray(self.s_m[0] + ds_m * np.arange(n + 1), dtype=np.float64)
        return RoadProfile(s, **self.at(s))

    def ahead(self, s_from_m: float, length_m: float, ds_m: float, *, pad: bool = False) -> RoadProfile:
        """The stretch ``[s_from_m, s_from_m + length_m]`` every ``ds_m`` metres, stations relative
        to ``s_from_m`` (the rider's position is s = 0).

        With ``pad=True`` a stretch reaching past the end of the profile holds the last station's
        values (the road is assumed to go on as it ends); otherwise that is an error.
        """
        if not (np.isfinite(length_m) and length_m > 0):
            raise RoadProfileError(f"look-ahead length must be a positive number of metres, got {length_m!r}")
        if not (np.isfinite(ds_m) and ds_m > 0):
            raise RoadProfileError(f"look-ahead step must be a positive number of metres, got {ds_m!r}")
        n = round(length_m / ds_m)
        if n < 1 or abs(n * ds_m - length_m) > 1e-6 * length_m:
            raise RoadProfileError(f"look-ahead {length_m} m is not a whole number of {ds_m} m steps")
        s_rel = np.asarray(ds_m * np.arange(n + 1), dtype=np.float64)
        s_abs = s_from_m + s_rel
        if pad:
            s_abs = np.minimum(s_abs, self.s_m[-1])
        return RoadProfile(s_rel, **self.at(s_abs))

    def mirrored(self) -> RoadProfile:
        """The mirror image (κ → −κ): how left-hand traffic maps onto the right-hand model (DESIGN §2)."""
        return RoadProfile(self.s_m, -self.curvature, self.grade, self.width_m, self.speed_limit_mps)

    def with_(self, **arrays: ArrayLike) -> RoadProfile:
        """A copy with some attribute arrays replaced (for example ``grade=0`` to drop the slope)."""
        values = {name: getattr(self, name) for name in _FIELDS}
        for name, value in arrays.items():
            if name not in values:
                raise RoadProfileError(f"unknown road attribute {name!r}; known: {', '.join(_FIELDS)}")
            values[name] = np.broadcast_to(np.asarray(value, dtype=np.float64), self.s_m.shape).copy()
        return RoadProfile(self.s_m, **values)
