"""The learning-dataset manifest (DESIGN §5): one row per image, read and written as Parquet or CSV.

Columns: ``path`` (relative to the manifest's folder), ``camera`` (rig index), ``offset_m`` (camera
offset from the lane centre, positive right), ``sequence``, ``frame``, ``time`` (s), ``split``
(train|val|test), and optional ``roll_deg`` (true camera roll where the image was recorded rolled;
NaN or absent otherwise), ``lane_width_m``, ``camera_height_m``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
from numpy.typing import NDArray

from curveguard._io import atomic_path
from curveguard.datasets.split import SPLITS
from curveguard.errors import ManifestError

REQUIRED = ("path", "camera", "offset_m", "sequence", "frame", "time", "split")
OPTIONAL = ("roll_deg", "lane_width_m", "camera_height_m")


@dataclass(frozen=True, eq=False)
class Manifest:
    """A learning dataset: its folder and its columns as arrays (optional ones NaN where absent)."""

    root: Path
    path: NDArray[np.str_]
    camera: NDArray[np.int64]
    offset_m: NDArray[np.float64]
    sequence: NDArray[np.int64]
    frame: NDArray[np.int64]
    time: NDArray[np.float64]
    split: NDArray[np.str_]
    roll_deg: NDArray[np.float64]
    lane_width_m: NDArray[np.float64]
    camera_height_m: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.path.size)

    def select(self, split: str | None) -> NDArray[np.int64]:
        """Row indices of one split (all rows for None)."""
        if split is None:
            return np.arange(len(self))
        if split not in SPLITS:
            raise ManifestError(f"unknown split {split!r}; one of {', '.join(SPLITS)}")
        return np.nonzero(self.split == split)[0]

    def image_path(self, i: int) -> Path:
        """The image file of row ``i``."""
        return self.root / str(self.path[i])


def find_manifest(data: str | Path) -> Path:
    """The manifest file of a dataset folder (``manifest.parquet``, else ``manifest.csv``), or the file."""
    data = Path(data)
    if data.is_file():
        return data
    for name in ("manifest.parquet", "manifest.csv"):
        if (data / name).is_file():
            return data / name
    raise ManifestError(f"{data}: no manifest.parquet or manifest.csv (DESIGN §5 learning dataset)")


def read_manifest(data: str | Path) -> Manifest:
    """Read and check a manifest; ``data`` is the dataset folder or the manifest file."""
    file = find_manifest(data)
    try:
        table = pq.read_table(file) if file.suffix == ".parquet" else pacsv.read_csv(file)
    except (OSError, pa.ArrowInvalid) as exc:
        raise ManifestError(f"{file}: cannot read the manifest ({str(exc).splitlines()[0]})") from None
    missing = [c for c in REQUIRED if c not in table.column_names]
    if missing:
        raise ManifestError(f"{file}: missing column(s) {', '.join(missing)}")
    if table.num_rows == 0:
        raise ManifestError(f"{file}: the manifest has no rows")
    cols: dict[str, np.ndarray] = {}
    try:
        for name in ("camera", "sequence", "frame"):
            cols[name] = np.asarray(table.column(name).to_numpy(zero_copy_only=False), dtype=np.int64)
        for name in ("offset_m", "time", *OPTIONAL):
            if name in table.column_names:
                values = table.column(name).to_numpy(zero_copy_only=False)
                cols[name] = np.asarray([np.nan if v is None else v for v in values], dtype=np.float64)
            else:
                cols[name] = np.full(table.num_rows, np.nan)
    except (TypeError, ValueError, pa.ArrowInvalid) as exc:
        raise ManifestError(f"{file}: a numeric column holds something else ({exc})") from None
    paths = np.asarray([str(p) for p in table.column("path").to_pylist()])
    split = np.asarray([str(s) for s in table.column("split").to_pylist()])
    bad = sorted(set(split.tolist()) - set(SPLITS))
    if bad:
        raise ManifestError(f"{file}: unknown split value(s) {', '.join(bad)}; allowed: {', '.join(SPLITS)}")
    if not np.isfinite(cols["offset_m"]).all():
        raise ManifestError(f"{file}: offset_m must be a finite number on every row")
    return Manifest(root=file.parent, path=paths, split=split, **cols)


def write_manifest(rows: Iterable[Mapping[str, object]], target: str | Path) -> Path:
    """Write rows (mappings with the manifest's columns) atomically as Parquet or CSV by suffix."""
    target = Path(target)
    rows = list(rows)
    if not rows:
        raise ManifestError("no rows to write")
    columns = [c for c in (*REQUIRED, *OPTIONAL) if c in rows[0]]
    table = pa.table({c: [r[c] for r in rows] for c in columns})
    with atomic_path(target) as tmp:
        if target.suffix == ".csv":
            pacsv.write_csv(table, tmp)
        else:
            pq.write_table(table, tmp)
    return target
