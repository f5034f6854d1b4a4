"""The chain of a ride: the live path (:class:`RideStream`), the offline analysis of a ride folder,
its outputs and how much of it was judged; imported on first use."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "RideStream": "stream",
    "StreamOptions": "stream",
    "FrameResult": "stream",
    "SensorFeed": "stream",
    "QueuedFeed": "stream",
    "offline_planner": "stream",
    "live_planner": "stream",
    "Analysis": "analyze",
    "AnalyzeOptions": "analyze",
    "analyze_ride": "analyze",
    "Coverage": "coverage",
    "ride_coverage": "coverage",
    "run_demo": "demo",
    "CurvePass": "season",
    "RideSummary": "season",
    "curve_passes": "season",
    "summarise_ride": "season",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
