"""Perception: LNet (lane offset) and RNet (roll) from a forward camera — the model registry with
each model's preprocessing, training, evaluation, inference (PyTorch or ONNX Runtime) and the
camera's geometry, and what the pipeline asks of a perception (``FramePerception``). Imported on
first use: the camera geometry and the protocol need no torch."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.perception.evaluate import evaluate_dataset as evaluate_dataset
    from curveguard.perception.infer import Perception as Perception
    from curveguard.perception.infer import export_onnx as export_onnx
    from curveguard.perception.models import LoadedModel as LoadedModel
    from curveguard.perception.models import ModelSpec as ModelSpec
    from curveguard.perception.models import get_spec as get_spec
    from curveguard.perception.models import load_checkpoint as load_checkpoint
    from curveguard.perception.models import shipped_model_path as shipped_model_path
    from curveguard.perception.protocol import FramePerception as FramePerception
    from curveguard.perception.train import TrainConfig as TrainConfig

_WHERE = {
    "FramePerception": "protocol",
    "Perception": "infer",
    "export_onnx": "infer",
    "ModelSpec": "models",
    "LoadedModel": "models",
    "get_spec": "models",
    "load_checkpoint": "models",
    "shipped_model_path": "models",
    "TrainConfig": "train",
    "evaluate_dataset": "evaluate",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
