"""A forward camera, live: a V4L2 device (``/dev/video0``), an RTSP or HTTP stream, or a video file,
decoded by PyAV on its own thread at the camera's own rate, keeping only the newest frame — the
analysis takes the newest at each of its frames (at most 10 Hz) and drops the rest, so it never
falls behind the camera.

A file is delivered at its own pace (each frame at its time in the file over ``speed``, from
:meth:`CameraSource.start` or from the instant ``begin`` gives: a replay's start), as a camera would
deliver it. A device or stream that fails or ends is reopened every ``reconnect_s``; a file that
ends stays ended (the camera is then lost, which the live path says and rides on without).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import LiveError


@dataclass(frozen=True)
class CameraFrame:
    arrival_s: float
    """Host monotonic time the frame was decoded (a file: delivered), s."""
    index: int
    """Frames decoded so far, this one included."""
    rgb: NDArray[np.uint8]


def _kind(spec: str) -> str:
    if spec.startswith("/dev/video"):
        return "v4l2"
    if spec.split("://", 1)[0] in ("rtsp", "rtsps", "http", "https", "udp", "tcp", "rtmp"):
        return "stream"
    return "file"


class CameraSource:
    """The newest frame of a camera (module docstring)."""

    def __init__(
        self,
        spec: str,
        *,
        speed: float = 1.0,
        begin: Callable[[], float | None] | None = None,
        reconnect_s: float = 1.0,
    ) -> None:
        if not spec:
            raise LiveError("--camera needs a device (/dev/video0), a stream URL or a video file")
        self.spec, self.kind, self.speed, self.reconnect_s = spec, _kind(spec), speed, reconnect_s
        self._begin = begin
        self._latest: CameraFrame | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.decoded = 0
        self.last_error = ""
        self.ended = False
        """A file has been delivered to its end."""
        self._thread = threading.Thread(target=self._run, name="curveguard-camera", daemon=True)

    def start(self) -> CameraSource:
        if self.kind == "file":
            import os

            if not os.path.isfile(self.spec):
                raise LiveError(f"camera video not found: {self.spec}")
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)

    def latest(self) -> CameraFrame | None:
        """The newest frame, or None before the first."""
        with self._lock:
            return self._latest

    def _open(self):  # type: ignore[no-untyped-def]
        import av

        if self.kind == "v4l2":
            return av.open(self.spec, format="v4l2")
        if self.kind == "stream":
            return av.open(self.spec, options={"rtsp_transport": "tcp", "timeout": "5000000"})
        return av.open(self.spec)

    def _run(self) -> None:
        import av

        while not self._stop.is_set():
            try:
                with self._open() as container:
                    self._decode(container)
            except (av.error.FFmpegError, OSError, ValueError) as exc:
                self.last_error = f"camera {self.spec}: {exc}"
            if self.kind == "file":
                self.ended = True
                return
            self._stop.wait(self.reconnect_s)

    def _decode(self, container) -> None:  # type: ignore[no-untyped-def]
        start = None
        for frame in container.decode(video=0):
            if self._stop.is_set():
                return
            if self.kind == "file":
                if start is None:
                    start = self._wait_begin()
                    if start is None:
                        return
                due = start + float(frame.time or 0.0) / self.speed
                while not self._stop.is_set() and time.monotonic() < due:
                    self._stop.wait(min(due - time.monotonic(), 0.05))
            rgb = np.asarray(frame.to_ndarray(format="rgb24"), dtype=np.uint8)
            self.decoded += 1
            with self._lock:
                self._latest = CameraFrame(time.monotonic(), self.decoded, rgb)

    def _wait_begin(self) -> float | None:
        """When the file's time 0 is due: ``begin``'s instant once it gives one, else now."""
        if self._begin is None:
            return time.monotonic()
        while not self._stop.is_set():
            at = self._begin()
            if at is not None:
                return at
            self._stop.wait(0.02)
        return None
