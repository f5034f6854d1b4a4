"""``report.html``: one self-contained page (figures embedded as PNG), viewable offline."""

from __future__ import annotations

import base64
import html
import io
import math
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from curveguard._io import atomic_open

MAX_CURVE_FIGURES = 12


def _png(fig: Figure) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _fmt(value: Any, digits: int = 1) -> str:
    if isinstance(value, float):
        return "–" if not math.isfinite(value) else f"{value:.{digits}f}"
    return html.escape(str(value))


def write_report(path: str | Path, analysis: Any, title: str = "curveguard ride report") -> Path:
    """Write the report of an :class:`~curveguard.pipeline.analyze.Analysis`."""
    from curveguard.report.plots import plan_figure, ride_figure, route_map_figure

    timeline = analysis.timeline()
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
        ".danger{background:#ffcdd2}.caution{background:#fff3c4}img{max-width:100%}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
    ]
    t = timeline["time"]
    levels = timeline["level"]
    # the mean rate: frames picked from a video at another rate are unevenly spaced
    dt = float((t[-1] - t[0]) / (t.size - 1)) if t.size > 1 else 0.0
    share = {name: float((levels == name).mean()) for name in ("safe", "caution", "danger", "unknown")}
    parts.append(
        f"<p>{t[-1] - t[0]:.0f} s analysed at {1 / dt if dt else 0:.0f} Hz, "
        f"{analysis.route.profile.length_m / 1000:.2f} km of matched route. Time at each level: "
        + ", ".join(f"{k} {100 * v:.0f} %" for k, v in share.items())
        + ".</p>"
    )
    lean_from, lane_from = getattr(analysis, "sources", ("RNet", "LNet"))
    parts.append(f"<p>Lean from {html.escape(lean_from)}; lane position from {html.escape(lane_from)}.</p>")
    cov = getattr(analysis, "coverage", None)
    if cov is not None:
        style = " class='danger'" if cov.mostly_unknown else ""
        parts.append(f"<p{style}><b>{html.escape(cov.line()[0].upper() + cov.line()[1:])}.</b>"
                     + (" Its warnings do not say that the rest was safe." if cov.mostly_unknown else "")
                     + "</p>")  # fmt: skip
    if analysis.notes:
        parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in analysis.notes) + "</ul>")
    parts.append("<h2>Warnings</h2>")
    if analysis.warnings:
        head = [
            "time (s)",
            "level",
            "lat",
            "lon",
            "s (m)",
            "speed (km/h)",
            "j*(0) (m/s³)",
            "curve radius (m)",
            "lead time (s)",
        ]
        parts.append("<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>")
        for w in analysis.warnings:
            cells = [
                _fmt(w["time"]), w["level"], _fmt(w["lat"], 5), _fmt(w["lon"], 5), _fmt(w["s"], 0),
                _fmt(w["speed_kmh"], 0), _fmt(w["jerk_now"], 2), _fmt(w["curve_radius_m"], 0),
                _fmt(w["lead_time_s"]),
            ]  # fmt: skip
            parts.append(f"<tr class='{w['level']}'>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
        parts.append("</table>")
    else:
        parts.append("<p>No warnings on this ride.</p>")
    parts.append("<h2>The ride</h2>")
    thresholds = analysis.warning.thresholds
    parts.append(f"<img alt='ride over time' src='{_png(ride_figure(timeline, thresholds))}'>")
    parts.append("<h2>Route</h2>")
    route_png = _png(route_map_figure(timeline, analysis.route.lat, analysis.route.lon))
    parts.append(f"<img alt='route by level' src='{route_png}'>")
    shown = 0
    frames = sorted(analysis.plans)
    for w in analysis.warnings:
        if shown >= MAX_CURVE_FIGURES:
            break
        near = [f for f in frames if abs(f - w["frame"]) <= 2]
        if not near:
            continue
        plan = analysis.plans[near[0]]
        s0 = float(timeline["s"][near[0]])
        ahead = (timeline["s"] >= s0) & (timeline["s"] <= s0 + plan.s_m[-1])
        rider = {
            "s": timeline["s"][ahead] - s0,
            "speed": timeline["speed"][ahead],
            "roll": timeline["roll"][ahead],
            "n": timeline["n"][ahead],
        }
        title = f"{w['level']} at t = {w['time']:.1f} s"
        fig = plan_figure(plan, thresholds=thresholds, title=title, rider=rider)
        parts.append(f"<h3>{html.escape(str(w['level']).capitalize())} at t = {w['time']:.1f} s</h3>")
        parts.append(f"<img alt='plan at the warning' src='{_png(fig)}'>")
        shown += 1
    timing = ", ".join(f"{k} {v:.1f} s" for k, v in analysis.timings_s.items())
    parts.append(f"<h2>Processing time</h2><p>{html.escape(timing)}</p>")
    parts.append(
        "<p><small>Map data © OpenStreetMap contributors where an OSM map was used.</small></p></body></html>"
    )
    with atomic_open(path) as fh:
        fh.write("\n".join(parts))
    return Path(path)
