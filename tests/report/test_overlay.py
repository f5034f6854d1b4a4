"""The overlay's drawing of the planned path on frames planned and between plans."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from curveguard.params import Camera
from curveguard.pipeline.stream import HELD, FrameResult
from curveguard.report.overlay import OverlayWriter


def _frame(plan: Any, status: str, level: str = "safe") -> FrameResult:
    values = dict(
        time_s=0.0, s_m=0.0, speed_mps=22.0, accel_mps2=0.0, lane_offset_m=0.0, roll_rad=0.0, n_m=1.75,
        lat=45.0, lon=6.1, way_id=1, curvature=0.0, grade=0.0, lane_width_m=3.5, speed_limit_mps=22.2,
        level=level, raw_level=level, jerk_now_mps3=0.0, status=status, solve_ms=0.0, gps_valid=True,
        vision_valid=True,
    )  # fmt: skip
    return FrameResult(**values, plan=plan)  # type: ignore[arg-type]


def test_frames_between_plans_show_the_last_plan(case80: Any, tmp_path: Path) -> None:
    writer = OverlayWriter(tmp_path / "o.mp4", 320, 180, 10.0, Camera(width_px=320, height_px=180))
    blank = np.zeros((180, 320, 3), np.uint8)
    planned = writer.draw(blank, _frame(case80, "Solve_Succeeded"))
    held = writer.draw(blank, _frame(None, HELD))
    unjudged = writer.draw(blank, _frame(None, "no position", level="unknown"))
    writer.close()
    # the path is drawn on the planned frame and again, unchanged, on the frame between plans ...
    assert (planned != blank).sum() > (unjudged != blank).sum() + 200
    assert np.array_equal(held, planned)
    # ... but not on a frame that was not judged
    assert not np.array_equal(unjudged, planned)
