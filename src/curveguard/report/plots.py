"""Figures of a plan, as the paper's Fig. 6 shows them: speed against the limit, roll, the lateral
position between the roll-dependent lane limits, and the longitudinal jerk against the thresholds."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from curveguard._io import atomic_path
from curveguard.params import GRAVITY_MPS2, WarningThresholds
from curveguard.planning.solver import PlanSolution
from curveguard.road.route import RouteProfile

_LEVEL_COLOURS = {"safe": "#2e7d32", "caution": "#f9a825", "danger": "#c62828"}


def plan_figure(
    sol: PlanSolution,
    level: str | None = None,
    thresholds: WarningThresholds = WarningThresholds(),
    title: str | None = None,
    others: dict[str, PlanSolution] | None = None,
    rider: dict[str, np.ndarray] | None = None,
) -> Figure:
    """The four panels of a plan over s; ``others`` adds further plans (ablations) as thin lines;
    ``rider`` (arrays ``s`` relative to the plan's start, ``speed`` m/s, ``roll`` rad, ``n`` m) adds
    what the rider actually did, to compare with the optimum. ``level``: the plan's warning level
    (``curveguard.warning.assess``), named in the title where given."""
    road = sol.problem.road
    s = sol.s_m
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True, constrained_layout=True)
    plans = {"optimal": sol, **(others or {})}
    for i, (label, p) in enumerate(plans.items()):
        lw, alpha = (2.0, 1.0) if i == 0 else (1.0, 0.8)
        axes[0].plot(p.s_m, p.state("speed") * 3.6, lw=lw, alpha=alpha, label=label)
        axes[1].plot(p.s_m, np.degrees(p.state("roll")), lw=lw, alpha=alpha, label=label)
        axes[2].plot(p.s_m, p.state("n"), lw=lw, alpha=alpha, label=label)
        axes[3].plot(p.s_m[:-1], p.inputs[:, 0], lw=lw, alpha=alpha, label=label)
    if rider is not None:
        style = {"color": "black", "ls": ":", "lw": 1.8, "label": "rider"}
        axes[0].plot(rider["s"], rider["speed"] * 3.6, **style)
        axes[1].plot(rider["s"], np.degrees(rider["roll"]), **style)
        axes[2].plot(rider["s"], rider["n"], **style)
    axes[0].plot(s, road.speed_limit_mps * 3.6, "k--", lw=1, label="speed limit")
    axes[0].set_ylabel("speed (km/h)")
    ax_k = axes[1].twinx()
    ax_k.fill_between(s, 0, road.curvature, color="0.85", zorder=0)
    ax_k.set_ylabel("curvature (1/m)", color="0.5")
    axes[1].set_zorder(ax_k.get_zorder() + 1)
    axes[1].patch.set_visible(False)
    axes[1].set_ylabel("roll (deg, + right)")
    h_r = sol.problem.vehicle.rider_height
    phi = sol.state("roll")
    lower = np.maximum(0.0, -phi * h_r)
    upper = np.minimum(road.width_m, road.width_m - phi * h_r)
    axes[2].fill_between(s, lower, upper, color="#bbdefb", alpha=0.6, label="lane limits at this roll")
    axes[2].plot(s, np.zeros_like(s), "k-", lw=1)
    axes[2].plot(s, road.width_m, "k-", lw=1)
    axes[2].set_ylabel("n (m, + right)")
    axes[2].invert_yaxis()
    axes[3].axhline(thresholds.caution_mps3, color=_LEVEL_COLOURS["caution"], ls="--", label="caution")
    axes[3].axhline(thresholds.danger_mps3, color=_LEVEL_COLOURS["danger"], ls="--", label="danger")
    axes[3].set_ylabel("jerk j_x (m/s³)")
    axes[3].set_xlabel("s (m)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    head = title or "optimal plan"
    fig.suptitle(
        f"{head}: {sol.status}, j_x*(0) = {sol.jerk_now_mps3:+.2f} m/s³" + (f" → {level}" if level else ""),
        color=_LEVEL_COLOURS.get(level or "", "black"),
    )
    return fig


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` atomically (format from the suffix) and close it."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    plt.close(fig)
    return path


def profile_figure(route: RouteProfile, title: str = "road profile") -> Figure:
    """A route on its map (coloured by curvature) and its curvature, grade and limit against s."""
    p = route.profile
    fig = plt.figure(figsize=(12, 7), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, width_ratios=[1, 1.4])
    ax_map = fig.add_subplot(grid[:, 0])
    lim = max(float(np.abs(p.curvature).max()), 1e-3)
    points = ax_map.scatter(route.lon, route.lat, c=p.curvature, s=4, cmap="coolwarm", vmin=-lim, vmax=lim)
    ax_map.plot(route.lon[0], route.lat[0], "k^", ms=8, label="start")
    ax_map.plot(route.lon[-1], route.lat[-1], "ks", ms=7, label="end")
    ax_map.set_aspect(1 / np.cos(np.radians(float(np.mean(route.lat)))))
    ax_map.set_xlabel("longitude (°)")
    ax_map.set_ylabel("latitude (°)")
    ax_map.legend(fontsize=8)
    fig.colorbar(points, ax=ax_map, label="curvature (1/m, + right)", shrink=0.6)
    ax_k = fig.add_subplot(grid[0, 1])
    ax_k.plot(p.s_m, p.curvature, lw=1)
    ax_k.set_ylabel("curvature (1/m)")
    ax_g = fig.add_subplot(grid[1, 1], sharex=ax_k)
    ax_g.plot(p.s_m, 100 * p.grade, lw=1, color="tab:brown")
    ax_g.set_ylabel(f"grade (%, {route.grade_source})")
    ax_v = fig.add_subplot(grid[2, 1], sharex=ax_k)
    ax_v.plot(p.s_m, p.speed_limit_mps * 3.6, lw=1, color="k", label="speed limit")
    ax_v.set_ylabel("limit (km/h)")
    ax_w = ax_v.twinx()
    ax_w.plot(p.s_m, p.width_m, lw=1, color="tab:green")
    ax_w.set_ylabel("lane width (m)", color="tab:green")
    ax_v.set_xlabel("s (m)")
    for ax in (ax_k, ax_g, ax_v):
        ax.grid(True, alpha=0.3)
    fig.suptitle(
        f"{title}: {p.length_m / 1000:.2f} km" + (" (left-hand traffic, mirrored)" if route.mirrored else "")
    )
    return fig


def sweep_figure(truth: np.ndarray, pred: np.ndarray, kind: str) -> Figure:
    """Prediction against truth along a perception sweep (``lane``: offset in m; ``roll``: degrees),
    as the paper's real-world lane-crossing and roll tests are shown."""
    unit = "m" if kind == "lane" else "°"
    label = "camera offset from lane centre" if kind == "lane" else "roll"
    fig, (ax, ax_err) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    frames = np.arange(truth.size)
    ax.plot(frames, truth, "k-", label="true")
    ax.plot(frames, pred, "o", ms=3, color="tab:blue", label="predicted")
    ax.set_xlabel("frame")
    ax.set_ylabel(f"{label} [{unit}]")
    ax.legend()
    ax.grid(alpha=0.3)
    ax_err.plot(truth, pred - truth, "o", ms=3, color="tab:red")
    ax_err.axhline(0.0, color="k", lw=0.8)
    ax_err.set_xlabel(f"true {label} [{unit}]")
    ax_err.set_ylabel(f"error [{unit}]")
    ax_err.set_title(f"MAE {np.mean(np.abs(pred - truth)):.3g} {unit}")
    ax_err.grid(alpha=0.3)
    return fig


def ride_figure(
    timeline: dict[str, np.ndarray], thresholds: WarningThresholds = WarningThresholds()
) -> Figure:
    """A whole ride over time: speed against the limit, roll, lane offset and the optimal jerk now
    with the thresholds; the shown warning level as coloured bands."""
    t = timeline["time"]
    fig, axes = plt.subplots(4, 1, figsize=(11, 9), sharex=True, constrained_layout=True)
    axes[0].plot(t, timeline["speed"] * 3.6, label="speed")
    axes[0].plot(t, timeline["speed_limit"] * 3.6, "k--", lw=1, label="speed limit")
    axes[0].set_ylabel("km/h")
    axes[1].plot(t, np.degrees(timeline["roll"]), label="roll (RNet, filtered)")
    # the steady-turn lean at the estimated speed on the matched road: off in time from RNet's roll
    # where the video and the GPS are not on one clock
    steady = np.arctan(timeline["speed"] ** 2 * timeline["curvature"] / GRAVITY_MPS2)
    axes[1].plot(t, np.degrees(steady), lw=1, alpha=0.8, label="lean the road asks for, atan(v²κ/g)")
    axes[1].set_ylabel("roll (deg)")
    axes[2].plot(t, timeline["lane_offset"], label="camera offset from lane centre (LNet)")
    axes[2].set_ylabel("offset (m)")
    axes[3].plot(t, timeline["jerk_now"], label="j_x*(0)")
    axes[3].axhline(thresholds.caution_mps3, color=_LEVEL_COLOURS["caution"], ls="--", label="caution")
    axes[3].axhline(thresholds.danger_mps3, color=_LEVEL_COLOURS["danger"], ls="--", label="danger")
    jerk = timeline["jerk_now"][np.isfinite(timeline["jerk_now"])]
    if jerk.size:
        axes[3].set_ylim(max(float(jerk.min()), -5.0) - 0.2, max(float(jerk.max()), 0.2) + 0.2)
    axes[3].set_ylabel("m/s³")
    axes[3].set_xlabel("time (s)")
    level = timeline["level"]
    for name in ("caution", "danger"):
        on = level == name
        for ax in axes:
            ax.fill_between(
                t,
                0,
                1,
                where=on,
                color=_LEVEL_COLOURS[name],
                alpha=0.2,
                transform=ax.get_xaxis_transform(),
                step="mid",
            )
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    return fig


def route_map_figure(timeline: dict[str, np.ndarray], route_lat: np.ndarray, route_lon: np.ndarray) -> Figure:
    """The matched route and the ride on it, coloured by warning level (no map tiles: offline)."""
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    ax.plot(route_lon, route_lat, color="0.7", lw=4, label="matched route", zorder=1)
    colours = {**_LEVEL_COLOURS, "unknown": "#9e9e9e"}
    for name, colour in colours.items():
        on = timeline["level"] == name
        if on.any():
            ax.scatter(timeline["lon"][on], timeline["lat"][on], s=8, color=colour, label=name, zorder=2)
    ax.set_aspect(1 / np.cos(np.radians(float(np.nanmean(route_lat)))))
    ax.set_xlabel("longitude (°)")
    ax.set_ylabel("latitude (°)")
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return fig
