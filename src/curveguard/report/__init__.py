"""Reports: figures and pages people look at (matplotlib, imported on first use)."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "write_report": "html",
    "plan_figure": "plots",
    "profile_figure": "plots",
    "ride_figure": "plots",
    "route_map_figure": "plots",
    "save_figure": "plots",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
