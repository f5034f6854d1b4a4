"""Training, resuming, evaluation and inference on a tiny rendered dataset (a few seconds on a CPU)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from curveguard._filters import LowPass
from curveguard.datasets.manifest import read_manifest
from curveguard.errors import ManifestError
from curveguard.perception.data import FrameDataset
from curveguard.perception.evaluate import evaluate_dataset, metrics
from curveguard.perception.infer import Perception
from curveguard.perception.models import get_spec, load_checkpoint
from curveguard.perception.train import TrainConfig, train


def test_rnet_targets_follow_the_protocol_and_the_seed(tiny_dataset: Path) -> None:
    m = read_manifest(tiny_dataset)
    idx = m.select("test")
    a = FrameDataset(m, idx, get_spec("rnet"), train=False, seed=5)
    b = FrameDataset(m, idx, get_spec("rnet"), train=False, seed=5)
    targets = np.array([a.target(k) for k in range(len(a))])
    assert np.array_equal(targets, [b.target(k) for k in range(len(b))])
    assert np.abs(targets).max() <= math.pi / 2
    x, y = a[0]
    assert x.shape == (3, 112, 112) and float(y) == pytest.approx(targets[0])
    with pytest.raises(ManifestError, match="roll_deg"):
        FrameDataset(m, idx, get_spec("rnet"), train=False, as_recorded=True)
    lnet = FrameDataset(m, idx, get_spec("lnet"), train=True)
    assert lnet.target(0) == pytest.approx(m.offset_m[idx[0]])


@pytest.fixture(scope="module")
def trained(tiny_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("train") / "lnet.pt"
    cfg = TrainConfig(model="lnet", epochs=1, batch_size=8, lr=1e-3, workers=0, seed=0)
    result = train(tiny_dataset, out, cfg, progress=False)
    assert len(result["history"]) == 1
    return out


def test_training_writes_best_and_last_and_resumes(tiny_dataset: Path, trained: Path) -> None:
    loaded = load_checkpoint(trained)
    assert loaded.spec.name == "lnet-mobilenetv2"
    assert loaded.checkpoint["config"]["lr"] == 1e-3
    last = trained.with_suffix(".last.pt")
    assert "optimizer" in torch.load(last, weights_only=True)
    cfg = TrainConfig(model="lnet", epochs=2, batch_size=8, lr=1e-3, workers=0, seed=0)
    result = train(tiny_dataset, trained, cfg, resume=True, progress=False)
    assert [h["epoch"] for h in result["history"]] == [1, 2]


def test_evaluation_counts_the_split_and_perfect_scores_are_perfect(
    tiny_dataset: Path, trained: Path
) -> None:
    result = evaluate_dataset(load_checkpoint(trained), tiny_dataset, split="test")
    assert result["n"] == len(read_manifest(tiny_dataset).select("test"))
    assert result["mae_cameras"] == pytest.approx(result["mae_m"] / 0.3)
    perfect = metrics("rnet", np.radians([1.0, -3.0]), np.radians([1.0, -3.0]))
    assert perfect["mae_deg"] == 0 and perfect["auc_1deg"] == pytest.approx(1.0)


def test_onnx_runtime_agrees_with_torch(tiny_dataset: Path, trained: Path, tmp_path: Path) -> None:
    from PIL import Image

    m = read_manifest(tiny_dataset)
    frames = [np.asarray(Image.open(m.image_path(i))) for i in range(5)]
    lnet = load_checkpoint(trained)
    rnet = load_checkpoint(trained)  # any network will do to compare the two runtimes
    object.__setattr__(rnet, "spec", get_spec("rnet"))
    torch_out = Perception(lnet, rnet).predict(frames)
    onnx_out = Perception(lnet, rnet, backend="onnx", onnx_dir=tmp_path).predict(frames)
    for a, b in zip(torch_out, onnx_out, strict=True):
        assert a == pytest.approx(b, abs=1e-4)
    smooth = Perception(lnet, rnet).predict_smoothed(frames, [0.0, 0.1, 0.2, 0.3, 0.4], tau_s=0.2)
    assert smooth[0][0] == pytest.approx(torch_out[0][0], abs=1e-6)  # the first value passes through
    assert np.ptp(smooth[0]) <= np.ptp(torch_out[0]) + 1e-9


def test_the_smoothing_is_a_first_order_lag() -> None:
    sm = LowPass(tau_s=1.0)
    assert sm(0.0, 0.0) == 0.0
    assert sm(1.0, 1.0) == pytest.approx(1 - math.exp(-1))
    through = LowPass(tau_s=0.0)
    assert through(3.0, 0.0) == 3.0 and through(5.0, 0.1) == 5.0  # τ = 0 passes values through
    assert sm(math.nan, 2.0) == pytest.approx(1 - math.exp(-1))  # a missing value keeps the last
