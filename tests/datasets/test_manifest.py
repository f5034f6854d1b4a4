"""The manifest (read back as written, malformed ones refused) and the split by sequence (counts by
the shares, drawn by the seed, bad shares refused by the simulated and the rig datasets alike)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from curveguard.datasets.manifest import read_manifest, write_manifest
from curveguard.datasets.rig import RigOptions
from curveguard.datasets.split import PAPER_SPLIT, assign_splits, check_split
from curveguard.errors import InputError, ManifestError
from curveguard.sim.dataset import DatasetOptions


def _row(**changes: object) -> dict[str, object]:
    row: dict[str, object] = {
        "path": "a.jpg", "camera": 0, "offset_m": -0.3, "sequence": 0, "frame": 0, "time": 0.0,
        "split": "train",
    }  # fmt: skip
    return {**row, **changes}


@pytest.mark.parametrize("name", ["manifest.parquet", "manifest.csv"])
def test_a_manifest_reads_back_as_written(tmp_path: Path, name: str) -> None:
    rows = [_row(), _row(path="b.jpg", camera=1, offset_m=0.3, frame=1, time=0.1, split="test")]
    write_manifest([{**r, "lane_width_m": 3.5} for r in rows], tmp_path / name)
    m = read_manifest(tmp_path)
    assert m.path.tolist() == ["a.jpg", "b.jpg"] and m.split.tolist() == ["train", "test"]
    assert m.offset_m.tolist() == [-0.3, 0.3] and m.time.tolist() == [0.0, 0.1]
    assert m.lane_width_m.tolist() == [3.5, 3.5] and all(math.isnan(v) for v in m.roll_deg)
    assert m.select("test").tolist() == [1] and m.image_path(0) == tmp_path / "a.jpg"


def test_malformed_manifests_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ManifestError, match="no manifest"):
        read_manifest(tmp_path)
    (tmp_path / "manifest.csv").write_text("path,camera\nimg.jpg,0\n")
    with pytest.raises(ManifestError, match="missing column"):
        read_manifest(tmp_path)
    write_manifest([_row(split="dev")], tmp_path / "manifest.csv")
    with pytest.raises(ManifestError, match="unknown split"):
        read_manifest(tmp_path)
    (tmp_path / "manifest.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(ManifestError, match="cannot read"):
        read_manifest(tmp_path)


def test_split_counts_follow_the_shares_and_seed() -> None:
    a = assign_splits(200, (0.75, 0.05, 0.2), seed=1)
    assert (a.count("train"), a.count("val"), a.count("test")) == (150, 10, 40)
    assert a == assign_splits(200, (0.75, 0.05, 0.2), seed=1)
    assert a != assign_splits(200, (0.75, 0.05, 0.2), seed=2)
    assert sorted(set(assign_splits(5, PAPER_SPLIT, 0))) == ["test", "train", "val"]


@pytest.mark.parametrize("shares", [(0.5, 0.5, 0.5), (1.2, -0.1, -0.1), (0.5, 0.5)])
def test_bad_shares_are_refused_by_every_dataset(shares: tuple[float, ...]) -> None:
    with pytest.raises(InputError, match="three shares"):
        check_split(shares)
    with pytest.raises(InputError, match="three shares"):
        DatasetOptions(split=shares)
    with pytest.raises(InputError, match="three shares"):
        RigOptions(split=shares)
