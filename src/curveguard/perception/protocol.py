"""What the pipeline asks of a perception: forward-camera frames in, the lane offset and the roll
out. The shipped LNet and RNet (:class:`curveguard.perception.infer.Perception`) are one; anything
with these two methods (a test's or a benchmark's oracle) is another. Needs no torch."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray


@runtime_checkable
class FramePerception(Protocol):
    """Frames (RGB uint8 arrays (H, W, 3) of any size) in, per frame the lane offset and the roll
    out: what :func:`~curveguard.pipeline.analyze.analyze_ride`,
    :meth:`~curveguard.pipeline.stream.RideStream.push_frame` and the alignment by roll
    (:mod:`curveguard.pipeline.align`) call."""

    def predict(
        self, frames: Sequence[NDArray[np.uint8]], batch_size: int = 32
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Lane offset of the camera from the lane centre (m, positive right) and roll (rad, positive
        leaning right) of each frame, run ``batch_size`` frames at a time."""
        ...

    def predict_roll(self, frames: Sequence[NDArray[np.uint8]], batch_size: int = 32) -> NDArray[np.float64]:
        """The roll alone (rad, positive leaning right) of each frame."""
        ...
