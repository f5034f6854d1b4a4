"""Simulated learning datasets: the manifest contract, splits by sequence, determinism, bad options."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from curveguard.datasets.manifest import read_manifest
from curveguard.errors import InputError
from curveguard.sim.dataset import RIG_OFFSETS_M, DatasetOptions, sequence_rows


def test_manifest_has_the_design_columns_and_rig_offsets(tiny_dataset: Path) -> None:
    m = read_manifest(tiny_dataset)
    assert len(m) == 4 * 2 * 7
    assert set(m.camera.tolist()) == set(range(7))
    # Offsets of one frame's cameras are the rig's, 0.3 m apart, shifted by the common drift.
    one = (m.sequence == 0) & (m.frame == 0)
    steps = np.diff(m.offset_m[one][np.argsort(m.camera[one])])
    assert steps == pytest.approx(np.full(6, 0.3))
    assert np.isnan(m.roll_deg).all()  # an upright rig records no roll
    assert ((m.lane_width_m >= 2.75) & (m.lane_width_m <= 3.75)).all()
    for i in range(0, len(m), 13):
        with Image.open(m.image_path(i)) as img:
            assert img.size == (160, 90)


def test_splits_share_no_sequence(tiny_dataset: Path) -> None:
    m = read_manifest(tiny_dataset)
    owners: dict[int, set[str]] = {}
    for seq, split in zip(m.sequence.tolist(), m.split.tolist(), strict=True):
        owners.setdefault(seq, set()).add(split)
    assert all(len(v) == 1 for v in owners.values())
    assert {next(iter(v)) for v in owners.values()} == {"train", "val", "test"}


def test_same_seed_same_rows_and_rolled_rows_record_roll() -> None:
    opts = DatasetOptions(sequences=1, frames_per_sequence=3, max_roll_rad=math.radians(40))
    rows = [list(sequence_rows(0, "train", opts, np.random.default_rng(9), None)) for _ in range(2)]
    assert rows[0] == rows[1]
    rolls = np.array([r["roll_deg"] for r in rows[0]])
    assert np.isfinite(rolls).all() and np.abs(rolls).max() <= 40
    assert len(RIG_OFFSETS_M) == 7 and RIG_OFFSETS_M[0] == -0.9 and RIG_OFFSETS_M[-1] == 0.9


def test_bad_options_are_refused() -> None:
    with pytest.raises(InputError, match="split"):
        DatasetOptions(split=(0.5, 0.5, 0.5))
    with pytest.raises(InputError, match="image format"):
        DatasetOptions(image_format="gif")
