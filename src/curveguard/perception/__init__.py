"""Perception: LNet (lane offset) and RNet (roll) from a forward camera — the model registry with
each model's preprocessing, training, evaluation, inference (PyTorch or ONNX Runtime) and the
camera's geometry, and what the pipeline asks of a perception (``FramePerception``). Imported on
first use: the camera geometry and the protocol need no torch."""

from curveguard._lazy import lazy_exports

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
