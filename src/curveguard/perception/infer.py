"""Inference: frames in, (lane offset, roll) out, batched, with optional temporal smoothing; the same
networks through ONNX Runtime.

Frames are RGB uint8 arrays (H, W, 3) of any size; each model resizes and crops them as its
checkpoint's preprocessing says.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from PIL import Image

from curveguard._filters import LowPass
from curveguard._io import atomic_path
from curveguard.perception.augment import to_input
from curveguard.perception.models import LoadedModel, ModelError, load_checkpoint, shipped_model_path


def batch_inputs(frames: Sequence[NDArray[np.uint8]], loaded: LoadedModel) -> torch.Tensor:
    """A (B, 3, H, W) input batch for ``loaded`` from RGB frames."""
    return torch.stack([to_input(Image.fromarray(np.asarray(f)), loaded.spec.preprocess) for f in frames])


class OnnxModel:
    """An exported network run by ONNX Runtime on the CPU."""

    def __init__(self, path: str | Path, loaded: LoadedModel, threads: int = 0) -> None:
        import onnxruntime as ort

        opts = ort.SessionOptions()
        if threads:
            opts.intra_op_num_threads = threads
        self.session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
        self.loaded = loaded

    def __call__(self, x: torch.Tensor) -> NDArray[np.float32]:
        out = self.session.run(None, {"frames": x.numpy()})[0]
        return np.asarray(out, dtype=np.float32).ravel()


def export_onnx(loaded: LoadedModel, path: str | Path) -> Path:
    """Export a network to ONNX (dynamic batch), atomically."""
    pre = loaded.spec.preprocess
    dummy = torch.zeros(1, 3, pre.height_px, pre.width_px)
    path = Path(path)
    # The TorchScript exporter (dynamo=False) needs no extra package (the torch.export one needs
    # onnxscript) and handles these plain CNNs; its deprecation notice is not ours to show.
    with atomic_path(path) as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(
            loaded.model.cpu().eval(),
            (dummy,),
            str(tmp),
            input_names=["frames"],
            output_names=["value"],
            dynamic_axes={"frames": {0: "batch"}, "value": {0: "batch"}},
            opset_version=17,
            dynamo=False,
        )
    return path


class Perception:
    """LNet and RNet together: ``predict(frames)`` → (offset_m, roll_rad) arrays."""

    def __init__(
        self,
        lnet: LoadedModel,
        rnet: LoadedModel,
        *,
        backend: str = "torch",
        onnx_dir: str | Path | None = None,
        threads: int = 0,
    ) -> None:
        if lnet.spec.task != "lnet" or rnet.spec.task != "rnet":
            raise ModelError("Perception needs an LNet and an RNet checkpoint, in that order")
        if backend not in ("torch", "onnx"):
            raise ModelError(f"backend must be torch or onnx, got {backend!r}")
        self.lnet, self.rnet, self.backend = lnet, rnet, backend
        self._onnx: dict[str, OnnxModel] = {}
        if backend == "onnx":
            folder = Path(onnx_dir) if onnx_dir is not None else None
            if folder is None:
                import tempfile

                folder = Path(tempfile.mkdtemp(prefix="curveguard-onnx-"))
            for name, loaded in (("lnet", lnet), ("rnet", rnet)):
                path = folder / f"{name}.onnx"
                if not path.is_file():
                    export_onnx(loaded, path)
                self._onnx[name] = OnnxModel(path, loaded, threads)

    @classmethod
    def from_files(
        cls, lnet_path: str | Path | None = None, rnet_path: str | Path | None = None, **kwargs: object
    ) -> Perception:
        """The given checkpoints, or the trained defaults that ship with the package."""
        lnet = load_checkpoint(lnet_path or shipped_model_path("lnet"))
        rnet = load_checkpoint(rnet_path or shipped_model_path("rnet"))
        return cls(lnet, rnet, **kwargs)  # type: ignore[arg-type]

    def _run(
        self, name: str, loaded: LoadedModel, frames: Sequence[NDArray[np.uint8]]
    ) -> NDArray[np.float64]:
        x = batch_inputs(frames, loaded)
        if self.backend == "onnx":
            return self._onnx[name](x).astype(np.float64)
        with torch.inference_mode():
            return loaded.model(x).float().numpy().ravel().astype(np.float64)

    def predict(
        self, frames: Sequence[NDArray[np.uint8]], batch_size: int = 32
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Lane offset of the camera from the lane centre (m, positive right) and roll (rad,
        positive leaning right) for each frame."""
        offsets, rolls = [], []
        for i in range(0, len(frames), batch_size):
            chunk = frames[i : i + batch_size]
            offsets.append(self._run("lnet", self.lnet, chunk))
            rolls.append(self._run("rnet", self.rnet, chunk))
        if not offsets:
            return np.zeros(0), np.zeros(0)
        return np.concatenate(offsets), np.concatenate(rolls)

    def predict_roll(self, frames: Sequence[NDArray[np.uint8]], batch_size: int = 32) -> NDArray[np.float64]:
        """RNet alone: the roll (rad, positive leaning right) of each frame."""
        steps = range(0, len(frames), batch_size)
        rolls = [self._run("rnet", self.rnet, frames[i : i + batch_size]) for i in steps]
        return np.concatenate(rolls) if rolls else np.zeros(0)

    def predict_smoothed(
        self,
        frames: Sequence[NDArray[np.uint8]],
        times_s: Sequence[float],
        tau_s: float = 0.2,
        batch_size: int = 32,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`predict` over consecutive frames, each series then low-passed causally with time
        constant ``tau_s`` (:class:`curveguard._filters.LowPass`; τ = 0 passes values through)."""
        offsets, rolls = self.predict(frames, batch_size)
        so, sr = LowPass(tau_s), LowPass(tau_s)
        t = [float(x) for x in times_s]
        if len(t) != len(frames):
            raise ModelError("give one time per frame")
        return (
            np.array([so(float(v), ti) for v, ti in zip(offsets, t, strict=True)]),
            np.array([sr(float(v), ti) for v, ti in zip(rolls, t, strict=True)]),
        )
