"""``season.html``: a set of rides on one self-contained page (figures embedded as PNG, no tiles, no
scripts: it opens offline): the table of rides, the rider's g-g envelope as ridden, the ten curves
he approached fastest relative to their grip speed, and his warnings on a map."""

from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from matplotlib.figure import Figure

from curveguard._io import atomic_open
from curveguard.pipeline.season import gg_points
from curveguard.report.html import _fmt, _png
from curveguard.report.plots import _LEVEL_COLOURS

TOP_CURVES = 10
ENVELOPE_PERCENTILE = 99.0
"""The envelope as ridden: in each 15° sector of the g-g plane, this percentile of the radius."""


def envelope(lat: np.ndarray, lon: np.ndarray, sectors: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """The ridden g-g envelope: per sector of direction, the 99th percentile of √(a_lat² + a_lon²)
    (NaN where a sector holds fewer than 5 points); returns the sectors' centre angles (rad) and radii."""
    angle = np.arctan2(lon, lat)
    radius = np.hypot(lat, lon)
    edges = np.linspace(-math.pi, math.pi, sectors + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    radii = np.full(sectors, np.nan)
    which = np.clip(np.digitize(angle, edges) - 1, 0, sectors - 1)
    for i in range(sectors):
        r = radius[which == i]
        if r.size >= 5:
            radii[i] = np.percentile(r, ENVELOPE_PERCENTILE)
    return centres, radii


def gg_figure(lat: np.ndarray, lon: np.ndarray, ax_max: float, ay_max: float) -> Figure:
    fig, ax = plt.subplots(figsize=(7, 5.5), constrained_layout=True)
    ax.scatter(lat, lon, s=2, alpha=0.25, color="#1565c0", label="as ridden")
    th = np.linspace(0, 2 * math.pi, 200)
    ax.plot(ay_max * np.cos(th), ax_max * np.sin(th), color="k", lw=1.5, label="the vehicle's limit")
    c, r = envelope(lat, lon)
    ok = np.isfinite(r)
    if ok.sum() >= 3:
        cc, rr = np.append(c[ok], c[ok][0]), np.append(r[ok], r[ok][0])
        ax.plot(
            rr * np.cos(cc),
            rr * np.sin(cc),
            color="#c62828",
            lw=2,
            label=f"envelope (p{ENVELOPE_PERCENTILE:g})",
        )
    ax.set_xlabel("lateral u²κ (m/s², left +)")
    ax.set_ylabel("along-track acceleration (m/s²)")
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    return fig


def warnings_map(tracks: list[dict[str, np.ndarray]]) -> Figure:
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    lats = []
    for tl in tracks:
        ax.plot(tl["lon"], tl["lat"], color="0.6", lw=1.5, zorder=1)
        lats.append(tl["lat"])
    for level in ("caution", "danger"):
        on = [(tl["lon"][tl["level"] == level], tl["lat"][tl["level"] == level]) for tl in tracks]
        x, y = np.concatenate([a for a, _ in on]), np.concatenate([b for _, b in on])
        if x.size:
            ax.scatter(x, y, s=10, color=_LEVEL_COLOURS[level], label=level, zorder=2)
    lat0 = float(np.nanmean(np.concatenate(lats))) if lats else 0.0
    ax.set_aspect(1 / max(math.cos(math.radians(lat0)), 0.1))
    ax.set_xlabel("longitude (°)")
    ax.set_ylabel("latitude (°)")
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    return fig


def _duration(hours: float) -> str:
    return f"{hours:.1f} h" if hours >= 1 else f"{60 * hours:.0f} min"


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


PASS_HEADER = ["ride", "time (s)", "lat", "lon", "radius (m)", "speed (km/h)", "grip speed (km/h)",
               "ratio", "peak usage"]  # fmt: skip


def _n(value: Any, digits: int = 1, scale: float = 1.0) -> str:
    """A number cell; "–" for one unknown (None in ``ride.json``, NaN)."""
    return "–" if value is None else _fmt(scale * float(value), digits)


def _ride_cells(r: dict[str, Any]) -> list[str]:
    return [
        _fmt(r["ride"]), _fmt(r["start_utc"] or "–"), _n(r["km"], 2), _n(r["minutes"]),
        _fmt(r["curves"]), _fmt(r["dangerous"]), _fmt(r["caution"]), _fmt(r["danger"]),
        f"{100 * r['judged_share']:.0f} %", _n(r["fastest_ratio"], 2), _n(r["fastest_radius_m"], 0),
        _n(r["fastest_speed_kmh"], 0),
    ]  # fmt: skip


def _failed_cells(r: dict[str, Any], width: int) -> list[str]:
    return [_fmt(r["ride"]), f"<span class='failed'>failed: {_fmt(r['error'])}</span>"] + [""] * (width - 2)


def _pass_cells(p: dict[str, Any]) -> list[str]:
    return [
        _fmt(p["ride"]), _n(p["time_s"]), _n(p["lat"], 5), _n(p["lon"], 5), _n(p["radius_m"], 0),
        _n(p["speed_mps"], 0, 3.6), _n(p["grip_speed_mps"], 0, 3.6), _n(p["speed_ratio"], 2),
        _n(p["peak_usage"], 2),
    ]  # fmt: skip


def write_season_page(path: Path, rows: list[dict[str, Any]], out_dir: Path) -> Path:
    """Write ``season.html`` from the rides' rows (``batch.write_summary``) and their folders."""
    ok = [r for r in rows if r["status"] == "ok"]
    tracks, passes, limits = [], [], (4.0, 7.0)
    unread: list[str] = []
    for r in ok:
        folder = out_dir / r["ride"]
        cols = ["lat", "lon", "level", "speed", "curvature", "accel"]
        try:
            t = pq.read_table(folder / "timeline.parquet", columns=cols).to_pydict()
            record = json.loads((folder / "ride.json").read_text(encoding="utf-8"))
            vehicle = (float(record["vehicle"]["ax_max_mps2"]), float(record["vehicle"]["ay_max_mps2"]))
            ride_passes = [{**p, "ride": r["ride"]} for p in record["passes"]]
        except (OSError, ValueError, KeyError, TypeError, pa.ArrowException) as exc:  # a damaged folder
            unread.append(f"{r['ride']} ({type(exc).__name__})")
            continue
        tracks.append({k: np.asarray(v, float if k != "level" else object) for k, v in t.items()})
        limits = limits if tracks[:-1] else vehicle  # the first ride's vehicle draws the ellipse
        passes += ride_passes
    km = sum(r["km"] for r in ok)
    hours = sum(r["minutes"] for r in ok) / 60
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>curveguard season</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
        "text-align:right}.failed{background:#ffcdd2}img{max-width:100%}</style></head><body>",
        "<h1>curveguard season</h1>",
        f"<p>{len(rows)} rides ({len(ok)} analysed, {len(rows) - len(ok)} failed): {km:.1f} km, "
        f"{_duration(hours)}. A curve is <em>beyond grip</em> where the speed and acceleration estimated "
        "along it exceed the vehicle's g-g ellipse; <em>speed ratio</em> is the speed over the curve's "
        "grip speed √(a<sub>y,max</sub>/|κ|) at its worst point.</p>",
        "<h2>Rides</h2>",
    ]
    if unread:
        parts.append(
            f"<p class='failed'>Not drawn (their folders could not be read): {_fmt(', '.join(unread))}.</p>"
        )
    header = ["ride", "start (UTC)", "km", "min", "curves", "beyond grip", "caution", "danger", "judged",
              "fastest ratio", "its radius (m)", "its speed (km/h)"]  # fmt: skip
    table_rows = [_ride_cells(r) if r["status"] == "ok" else _failed_cells(r, len(header)) for r in rows]
    parts.append(_table(header, table_rows))
    if tracks:
        lat = np.concatenate([gg_points(tl)[0] for tl in tracks])
        lon = np.concatenate([gg_points(tl)[1] for tl in tracks])
        parts += [
            "<h2>The g-g envelope as ridden</h2>",
            f"<img alt='g-g envelope' src='{_png(gg_figure(lat, lon, *limits))}'>",
        ]
        top = sorted(passes, key=lambda p: -(p["speed_ratio"] or 0.0))[:TOP_CURVES]
        parts.append(f"<h2>The {len(top)} curves approached fastest relative to their grip</h2>")
        parts.append(_table(PASS_HEADER, [_pass_cells(p) for p in top]))
        parts += [
            "<h2>Warnings on the map</h2>",
            f"<img alt='warnings map' src='{_png(warnings_map(tracks))}'>",
        ]
    parts.append("</body></html>")
    with atomic_open(path) as fh:
        fh.write("\n".join(parts))
    return path
