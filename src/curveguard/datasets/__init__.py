"""Learning datasets (DESIGN §5): the manifest that describes one, its train/val/test split by
sequence, and the converter from a real camera rig's recordings. The simulated datasets are drawn by
:mod:`curveguard.sim.dataset` on the same manifest and split. Imported on first use: the manifest
needs pyarrow, the rig converter PyAV."""

from curveguard._lazy import lazy_exports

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
