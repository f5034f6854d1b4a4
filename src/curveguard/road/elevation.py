"""Elevation along a road from a digital elevation model, and the grade it gives.

The DEM is any raster GDAL reads (GeoTIFF, ESRI ASCII grid, SRTM ``.hgt``), in any CRS: points are
transformed with pyproj into the raster's CRS and interpolated bilinearly between cell centres.
Raw DEM elevations along a road carry cell-size steps and noise of a metre or more, and their
derivative would be fake grades; the elevation profile is therefore smoothed along the road with a
smoothing spline over about three cells (Reinsch 1967; scipy's ``make_smoothing_spline``) before
differentiating: grade = dz/ds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import make_smoothing_spline

from curveguard.errors import DemError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Dem:
    """An elevation raster held in memory (elevations m, NaN where the raster has no data)."""

    z: FloatArray
    """Elevations, m, row 0 at the top."""
    transform: tuple[float, float, float, float, float, float]
    """Affine (a, b, c, d, e, f): x = a·col + b·row + c, y = d·col + e·row + f (cell corners)."""
    crs_wkt: str
    cell_m: float
    """Cell size, in the raster's units (m for projected rasters; degrees × 111 km for geographic)."""

    @classmethod
    def read(cls, path: str | Path) -> Dem:
        import rasterio

        p = Path(path)
        if not p.is_file():
            raise DemError(f"elevation model not found: {p}")
        try:
            with rasterio.open(p) as ds:
                z = ds.read(1, masked=True).astype(np.float64).filled(np.nan)
                t = ds.transform
                crs = ds.crs
        except rasterio.errors.RasterioError as exc:
            raise DemError(f"cannot read elevation model {p}: {str(exc).splitlines()[0]}") from None
        if crs is None:
            raise DemError(f"elevation model {p} has no coordinate reference system")
        crs_py = pyproj.CRS.from_wkt(crs.to_wkt())
        cell = float(np.hypot(t.a, t.d))
        if crs_py.is_geographic:
            cell *= 111_320.0
        if not np.isfinite(z).any():
            raise DemError(f"elevation model {p} holds no data")
        return cls(z=z, transform=(t.a, t.b, t.c, t.d, t.e, t.f), crs_wkt=crs_py.to_wkt(), cell_m=cell)

    def sample(self, lon: ArrayLike, lat: ArrayLike) -> FloatArray:
        """Elevation, m, at WGS84 points (bilinear between cell centres; NaN outside the raster)."""
        to_dem = pyproj.Transformer.from_crs("EPSG:4326", pyproj.CRS.from_wkt(self.crs_wkt), always_xy=True)
        x, y = to_dem.transform(np.asarray(lon, dtype=np.float64), np.asarray(lat, dtype=np.float64))
        a, b, c, d, e, f = self.transform
        det = a * e - b * d
        col = (e * (x - c) - b * (y - f)) / det - 0.5
        row = (-d * (x - c) + a * (y - f)) / det - 0.5
        return bilinear(self.z, np.asarray(row), np.asarray(col))


def bilinear(z: FloatArray, row: FloatArray, col: FloatArray) -> FloatArray:
    """Bilinear interpolation of grid ``z`` at fractional (row, col) of cell centres; NaN outside.

    >>> bilinear(np.array([[0.0, 1.0], [2.0, 3.0]]), np.array([0.5]), np.array([0.5])).tolist()
    [1.5]
    """
    r0, c0 = np.floor(row).astype(np.int64), np.floor(col).astype(np.int64)
    fr, fc = row - r0, col - c0
    ok = (r0 >= 0) & (c0 >= 0) & (r0 + 1 < z.shape[0]) & (c0 + 1 < z.shape[1])
    out = np.full(row.shape, np.nan)
    r, c, u, v = r0[ok], c0[ok], fr[ok], fc[ok]
    out[ok] = (
        z[r, c] * (1 - u) * (1 - v)
        + z[r, c + 1] * (1 - u) * v
        + z[r + 1, c] * u * (1 - v)
        + z[r + 1, c + 1] * u * v
    )
    return out


def smoothed_grade(s_m: FloatArray, z_m: FloatArray, smoothing_m: float) -> tuple[FloatArray, FloatArray]:
    """Smoothed elevation and grade (dz/ds) along a road sampled at stations ``s_m``.

    A smoothing spline with smoothing length ``smoothing_m`` (penalty λ = h⁴ per metre of road).
    """
    s = np.asarray(s_m, dtype=np.float64)
    z = np.asarray(z_m, dtype=np.float64)
    if s.size < 5:
        g = np.gradient(z, s) if s.size > 1 else np.zeros_like(z)
        return z, g
    ds = float(np.median(np.diff(s)))
    spline = make_smoothing_spline(s, z, w=np.full(s.size, ds), lam=smoothing_m**4)
    return np.asarray(spline(s), dtype=np.float64), np.asarray(spline(s, 1), dtype=np.float64)


def grade_from_dem(
    dem: Dem, lon: FloatArray, lat: FloatArray, s_m: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Elevation (m) and grade along a road of stations ``s_m`` at (lon, lat), smoothed over three
    DEM cells (at least 15 m). Raises :class:`DemError` where the DEM does not cover the road."""
    z = dem.sample(lon, lat)
    bad = ~np.isfinite(z)
    if bad.all():
        raise DemError("the elevation model does not cover the road")
    if bad.mean() > 0.05:
        raise DemError(f"the elevation model covers only {100 * (1 - bad.mean()):.0f} % of the road")
    if bad.any():
        z = np.interp(s_m, s_m[~bad], z[~bad])
    return smoothed_grade(s_m, z, max(3.0 * dem.cell_m, 15.0))
