"""Warning level from the optimal longitudinal jerk now, j_x*(0) (paper §III-E, DESIGN §3).

A plan that asks for a sharp deceleration *now* means the rider arrives too fast at what lies ahead.
Levels: safe if j_x*(0) ≥ caution threshold (−0.1 m/s³), danger if j_x*(0) ≤ danger threshold
(−0.5 m/s³), caution between. A solve that did not reach an optimum, or an optimum that only exists
by breaking a limit (start over the speed limit, outside the lane, beyond the tyres' grip), is danger:
a failed or violated plan is never reported as safe.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.params import WarningThresholds


class Level(StrEnum):
    SAFE = "safe"
    CAUTION = "caution"
    DANGER = "danger"


def level_codes(
    jerk_now_mps3: ArrayLike, thresholds: WarningThresholds = WarningThresholds()
) -> NDArray[np.int8]:
    """Vectorised levels as codes 0 (safe), 1 (caution), 2 (danger); NaN jerk (no plan) is danger.

    >>> level_codes([0.0, -0.1, -0.2, -0.5, float("nan")]).tolist()
    [0, 0, 1, 2, 2]
    """
    j = np.asarray(jerk_now_mps3, dtype=np.float64)
    codes = np.where(j >= thresholds.caution_mps3, 0, np.where(j > thresholds.danger_mps3, 1, 2))
    return np.where(np.isnan(j), 2, codes).astype(np.int8)


def classify(
    jerk_now_mps3: float,
    *,
    solved: bool = True,
    violated: bool = False,
    thresholds: WarningThresholds = WarningThresholds(),
) -> Level:
    """The level of one plan.

    >>> classify(-0.3), classify(0.2, solved=False), classify(0.0, violated=True)
    (<Level.CAUTION: 'caution'>, <Level.DANGER: 'danger'>, <Level.DANGER: 'danger'>)
    """
    if not solved or violated:
        return Level.DANGER
    return list(Level)[int(level_codes(jerk_now_mps3, thresholds))]
