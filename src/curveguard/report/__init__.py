"""Reports: figures and pages people look at, and the analysis outputs written as one set
(matplotlib and PyAV imported on first use)."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "write_report": "html",
    "ANALYSIS_OUTPUTS": "outputs",
    "analysis_folder": "outputs",
    "write_outputs": "outputs",
    "save_analysis": "outputs",
    "overlay_to": "overlay",
    "OverlayWriter": "overlay",
    "plan_figure": "plots",
    "profile_figure": "plots",
    "ride_figure": "plots",
    "route_map_figure": "plots",
    "save_figure": "plots",
    "analyze_season": "batch",
    "write_season_page": "season",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
