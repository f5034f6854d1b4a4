"""Reports: figures and pages people look at, and the analysis outputs written as one set
(matplotlib and PyAV imported on first use)."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.report.batch import analyze_season as analyze_season
    from curveguard.report.html import write_report as write_report
    from curveguard.report.outputs import ANALYSIS_OUTPUTS as ANALYSIS_OUTPUTS
    from curveguard.report.outputs import analysis_folder as analysis_folder
    from curveguard.report.outputs import save_analysis as save_analysis
    from curveguard.report.outputs import write_outputs as write_outputs
    from curveguard.report.overlay import OverlayWriter as OverlayWriter
    from curveguard.report.overlay import overlay_to as overlay_to
    from curveguard.report.plots import plan_figure as plan_figure
    from curveguard.report.plots import profile_figure as profile_figure
    from curveguard.report.plots import ride_figure as ride_figure
    from curveguard.report.plots import route_map_figure as route_map_figure
    from curveguard.report.plots import save_figure as save_figure
    from curveguard.report.season import write_season_page as write_season_page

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
