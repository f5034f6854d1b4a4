"""The shipped models on renders they have not seen (roads and looks of another seed): loose bars
well above their measured test errors (MODEL_CARD.md), so a broken checkpoint or preprocessing fails."""

from __future__ import annotations

from pathlib import Path

from curveguard.perception.evaluate import evaluate_dataset
from curveguard.perception.infer import Perception
from curveguard.perception.models import load_checkpoint, shipped_model_path
from curveguard.perception.protocol import FramePerception


def test_shipped_models_load_with_their_preprocessing() -> None:
    lnet, rnet = load_checkpoint(shipped_model_path("lnet")), load_checkpoint(shipped_model_path("rnet"))
    assert (lnet.spec.task, rnet.spec.task) == ("lnet", "rnet")
    assert isinstance(Perception(lnet, rnet), FramePerception)  # what the pipeline asks of one
    assert rnet.spec.preprocess.crop == "rotation_safe"
    size = shipped_model_path("lnet").stat().st_size + shipped_model_path("rnet").stat().st_size
    assert size < 25e6


def test_shipped_models_read_fresh_renders(tiny_dataset: Path) -> None:
    lnet = evaluate_dataset(load_checkpoint(shipped_model_path("lnet")), tiny_dataset, split=None)
    rnet = evaluate_dataset(load_checkpoint(shipped_model_path("rnet")), tiny_dataset, split=None)
    assert lnet["n"] == 56 and lnet["mae_m"] < 0.25
    assert rnet["protocol"].startswith("rotation") and rnet["mae_deg"] < 4.0
