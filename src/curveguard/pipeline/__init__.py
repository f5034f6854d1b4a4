"""The chain of a ride: the live path (:class:`RideStream`), the offline analysis of a ride folder,
its outputs and how much of it was judged; imported on first use."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.pipeline.analyze import Analysis as Analysis
    from curveguard.pipeline.analyze import AnalyzeOptions as AnalyzeOptions
    from curveguard.pipeline.analyze import analyze_ride as analyze_ride
    from curveguard.pipeline.coverage import Coverage as Coverage
    from curveguard.pipeline.coverage import ride_coverage as ride_coverage
    from curveguard.pipeline.demo import run_demo as run_demo
    from curveguard.pipeline.season import CurvePass as CurvePass
    from curveguard.pipeline.season import RideSummary as RideSummary
    from curveguard.pipeline.season import curve_passes as curve_passes
    from curveguard.pipeline.season import summarise_ride as summarise_ride
    from curveguard.pipeline.stream import FrameResult as FrameResult
    from curveguard.pipeline.stream import QueuedFeed as QueuedFeed
    from curveguard.pipeline.stream import RideStream as RideStream
    from curveguard.pipeline.stream import SensorFeed as SensorFeed
    from curveguard.pipeline.stream import StreamOptions as StreamOptions
    from curveguard.pipeline.stream import live_planner as live_planner
    from curveguard.pipeline.stream import offline_planner as offline_planner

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
