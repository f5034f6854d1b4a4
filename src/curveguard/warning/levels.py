"""The warning levels and the paper's jerk rule (§III-E): safe if j_x*(0) ≥ the caution threshold
(−0.1 m/s³), danger if j_x*(0) ≤ the danger threshold (−0.5 m/s³), caution between."""

from __future__ import annotations

from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from curveguard.params import WarningThresholds


class Level(StrEnum):
    """A plan's warning level, in rising order: safe, caution, danger (what could not be judged is
    :data:`UNKNOWN`, never a level)."""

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


UNKNOWN = "unknown"
"""What a frame shows that could not be judged (no position yet, a GPS gap, a start state the model
cannot plan from, a plan cut short by its deadline or iteration bound) where no warning was being
shown; a warning already shown stays (``WarningState.unjudged``). Never safe."""
