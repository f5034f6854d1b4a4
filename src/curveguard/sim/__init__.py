"""The simulated world: procedural and map roads, riders, camera rigs and rides with ground truth.
A user of the library, never used by it; imported on first use."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "RideOptions": "ride",
    "SimRideSummary": "ride",
    "write_ride": "ride",
    "RiderStyle": "rider",
    "RIDER_PROFILES": "rider",
    "DatasetOptions": "dataset",
    "write_sim_dataset": "dataset",
    "ReactingRider": "closed_loop",
    "ride_closed_loop": "closed_loop",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
