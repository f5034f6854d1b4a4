"""Learning datasets (DESIGN §5): the manifest that describes one, its train/val/test split by
sequence, and the converter from a real camera rig's recordings. The simulated datasets are drawn by
:mod:`curveguard.sim.dataset` on the same manifest and split. Imported on first use: the manifest
needs pyarrow, the rig converter PyAV."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.datasets.manifest import Manifest as Manifest
    from curveguard.datasets.manifest import find_manifest as find_manifest
    from curveguard.datasets.manifest import read_manifest as read_manifest
    from curveguard.datasets.manifest import write_manifest as write_manifest
    from curveguard.datasets.rig import RigOptions as RigOptions
    from curveguard.datasets.rig import RigSummary as RigSummary
    from curveguard.datasets.rig import Sync as Sync
    from curveguard.datasets.rig import synchronise as synchronise
    from curveguard.datasets.rig import write_rig_dataset as write_rig_dataset
    from curveguard.datasets.split import PAPER_SPLIT as PAPER_SPLIT
    from curveguard.datasets.split import SPLITS as SPLITS
    from curveguard.datasets.split import assign_splits as assign_splits
    from curveguard.datasets.split import check_split as check_split

_WHERE = {
    "Manifest": "manifest",
    "find_manifest": "manifest",
    "read_manifest": "manifest",
    "write_manifest": "manifest",
    "PAPER_SPLIT": "split",
    "SPLITS": "split",
    "assign_splits": "split",
    "check_split": "split",
    "RigOptions": "rig",
    "RigSummary": "rig",
    "Sync": "rig",
    "synchronise": "rig",
    "write_rig_dataset": "rig",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
