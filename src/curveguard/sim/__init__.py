"""The simulated world: procedural and map roads, riders, camera rigs and rides with ground truth.
A user of the library, never used by it; imported on first use."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.sim.closed_loop import ReactingRider as ReactingRider
    from curveguard.sim.closed_loop import ride_closed_loop as ride_closed_loop
    from curveguard.sim.dataset import DatasetOptions as DatasetOptions
    from curveguard.sim.dataset import write_sim_dataset as write_sim_dataset
    from curveguard.sim.ride import RideOptions as RideOptions
    from curveguard.sim.ride import SimRideSummary as SimRideSummary
    from curveguard.sim.ride import write_ride as write_ride
    from curveguard.sim.rider import RIDER_PROFILES as RIDER_PROFILES
    from curveguard.sim.rider import RiderStyle as RiderStyle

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
